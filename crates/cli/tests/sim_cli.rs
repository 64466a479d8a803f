//! End-to-end tests of `opendexgrasp sim` (issue 4): the built-in cylinder grasp succeeds
//! under both protocols, the open hand fails, bad grasps are per-grasp errors.

use std::path::PathBuf;
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_opendexgrasp"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("odg-sim-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run(args: &[&str]) -> Output {
    let out = bin().args(args).output().expect("the binary runs");
    if !out.status.success() {
        eprintln!(
            "stderr of {args:?}:\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    out
}

fn demo_grasp(dir: &std::path::Path, open: bool) -> PathBuf {
    let path = dir.join(if open { "open.json" } else { "closed.json" });
    let mut args = vec!["sim", "demo-grasp", "--out", path.to_str().unwrap()];
    if open {
        args.push("--open");
    }
    assert!(run(&args).status.success());
    path
}

fn eval_json(args: &[&str]) -> serde_json::Value {
    let out = run(args);
    assert!(out.status.success());
    serde_json::from_slice(&out.stdout).expect("--json prints one JSON document")
}

#[test]
fn demo_cylinder_grasp_succeeds_under_both_protocols_and_the_open_hand_fails() {
    let dir = scratch("demo");
    let closed = demo_grasp(&dir, false);
    let doc = eval_json(&[
        "sim",
        "eval",
        "--grasps",
        closed.to_str().unwrap(),
        "--protocol",
        "both",
        "--json",
    ]);
    let r = &doc["results"][0];
    assert_eq!(r["paper"]["success"], true, "{r}");
    assert_eq!(r["six_dir"]["success"], true, "{r}");
    assert_eq!(r["six_dir"]["directions"].as_array().unwrap().len(), 6);
    assert_eq!(doc["summary"]["paper_success_rate"], 1.0);
    assert_eq!(doc["summary"]["six_dir_success_rate"], 1.0);
    assert!(
        doc["summary"]["paper_mean_displacement_cm"]
            .as_f64()
            .unwrap()
            < 2.0
    );

    let open = demo_grasp(&dir, true);
    let doc = eval_json(&[
        "sim",
        "eval",
        "--object",
        "demo-cylinder",
        "--grasps",
        open.to_str().unwrap(),
        "--json",
    ]);
    let r = &doc["results"][0];
    assert_eq!(r["paper"]["success"], false, "{r}");
    assert_eq!(r["six_dir"]["success"], false, "{r}");
    assert!(r["paper"]["displacement_m"].as_f64().unwrap() > 0.2);
    assert_eq!(
        doc["summary"]["paper_mean_displacement_cm"],
        serde_json::Value::Null
    );
}

#[test]
fn table_output_names_both_protocols() {
    let dir = scratch("table");
    let closed = demo_grasp(&dir, false);
    let out = run(&[
        "sim",
        "eval",
        "--grasps",
        closed.to_str().unwrap(),
        "--protocol",
        "paper",
    ]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("paper success") && text.contains("paper protocol: success rate 100.0%"),
        "{text}"
    );
    assert!(
        !text.contains("six-dir"),
        "--protocol paper runs only the paper protocol: {text}"
    );
}

#[test]
fn a_bad_grasp_is_an_error_for_that_grasp_and_the_others_still_run() {
    let dir = scratch("bad");
    let closed = demo_grasp(&dir, false);
    let mut file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&closed).unwrap()).unwrap();
    let good = file["grasps"][0].clone();
    let mut null_joint = good.clone();
    null_joint["action"][12] = serde_json::Value::Null;
    let mut short = good.clone();
    short["action"].as_array_mut().unwrap().pop();
    let mut far_joint = good.clone();
    far_joint["action"][10] = serde_json::json!(3.0); // FFJ2 = 3 rad, limit 1.571
    file["grasps"] = serde_json::json!([null_joint, good, short, far_joint]);
    let path = dir.join("mixed.json");
    std::fs::write(&path, file.to_string()).unwrap();
    let doc = eval_json(&[
        "sim",
        "eval",
        "--grasps",
        path.to_str().unwrap(),
        "--protocol",
        "paper",
        "--json",
    ]);
    let results = doc["results"].as_array().unwrap();
    assert_eq!(results.len(), 4);
    let e0 = results[0]["error"].as_str().unwrap();
    assert!(e0.contains("grasps[0]") && e0.contains("null"), "{e0}");
    assert_eq!(results[1]["paper"]["success"], true);
    let e2 = results[2]["error"].as_str().unwrap();
    assert!(e2.contains("grasps[2].action") && e2.contains("31"), "{e2}");
    let w3 = results[3]["warnings"][0].as_str().unwrap();
    assert!(w3.contains("robot0:FFJ2") && w3.contains("clamped"), "{w3}");
    assert_eq!(doc["summary"]["errors"], 2);
}

#[test]
fn mesh_file_object_and_settle_write_a_grasp_file() {
    let dir = scratch("mesh");
    let closed = demo_grasp(&dir, false);
    // The same cylinder as an OBJ file (radius 3 cm, height 12 cm, 48 facets).
    let n = 48;
    let mut obj = String::new();
    for z in [-0.06, 0.06] {
        for i in 0..n {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            obj += &format!("v {} {} {}\n", 0.03 * a.cos(), 0.03 * a.sin(), z);
        }
    }
    obj += "v 0 0 -0.06\nv 0 0 0.06\n";
    for i in 0..n {
        let j = (i + 1) % n;
        let (a, b, c, d) = (i + 1, j + 1, n + j + 1, n + i + 1);
        obj += &format!(
            "f {a} {b} {c}\nf {a} {c} {d}\nf {} {b} {a}\nf {} {d} {c}\n",
            2 * n + 1,
            2 * n + 2
        );
    }
    let mesh = dir.join("cylinder.obj");
    std::fs::write(&mesh, obj).unwrap();
    let doc = eval_json(&[
        "sim",
        "eval",
        "--object",
        mesh.to_str().unwrap(),
        "--grasps",
        closed.to_str().unwrap(),
        "--protocol",
        "paper",
        "--json",
    ]);
    assert_eq!(
        doc["results"][0]["paper"]["success"], true,
        "{}",
        doc["results"][0]
    );

    let settled = dir.join("settled.json");
    let out = run(&[
        "sim",
        "settle",
        "--object",
        mesh.to_str().unwrap(),
        "--grasps",
        closed.to_str().unwrap(),
        "--out",
        settled.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&settled).unwrap()).unwrap();
    let before: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&closed).unwrap()).unwrap();
    assert_eq!(file["grasps"].as_array().unwrap().len(), 1);
    // Root unchanged.
    assert_eq!(
        file["grasps"][0]["action"].as_array().unwrap()[..9],
        before["grasps"][0]["action"].as_array().unwrap()[..9]
    );
}

#[test]
fn a_built_in_pool_object_is_decomposed_and_simulated() {
    let dir = scratch("pool");
    let closed = demo_grasp(&dir, false);
    let out = run(&[
        "sim",
        "eval",
        "--object",
        "mug/003",
        "--grasps",
        closed.to_str().unwrap(),
        "--protocol",
        "paper",
    ]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    let pieces: usize = text
        .split_once("object mug/003: ")
        .and_then(|(_, rest)| rest.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no piece count in {text}"));
    assert!(pieces > 1, "a mug is not convex: {text}");
    assert!(text.contains("grasp    0: paper"), "{text}");
}

#[test]
fn missing_inputs_and_bad_flags_are_clear_errors() {
    let out = run(&[
        "sim",
        "eval",
        "--object",
        "demo-cylinder",
        "--grasps",
        "/nonexistent/g.json",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("/nonexistent/g.json"), "{err}");

    let dir = scratch("flags");
    let closed = demo_grasp(&dir, false);
    let out = run(&[
        "sim",
        "eval",
        "--object",
        "/nonexistent/object.obj",
        "--grasps",
        closed.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("/nonexistent/object.obj") && err.contains("not found"),
        "{err}"
    );

    let out = run(&[
        "sim",
        "eval",
        "--grasps",
        closed.to_str().unwrap(),
        "--protocol",
        "sideways",
    ]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "clap rejects an unknown protocol"
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("paper") && err.contains("six-dir"), "{err}");

    let cfg = dir.join("bad_config.json");
    std::fs::write(&cfg, r#"{"paper": {"duration": 1}}"#).unwrap();
    let out = run(&[
        "sim",
        "eval",
        "--grasps",
        closed.to_str().unwrap(),
        "--config",
        cfg.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("duration"));
}
