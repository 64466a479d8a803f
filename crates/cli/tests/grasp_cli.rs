//! End-to-end tests of `opendexgrasp grasp` on a tiny checkpoint trained here by odg-train.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use odg_model::config::OdgModelConfig;

mod common;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_opendexgrasp"))
}

/// A 3-step tiny checkpoint shared by the tests of this file.
fn tiny_checkpoint() -> &'static Path {
    static DIR: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    &DIR.get_or_init(|| common::train_tiny_checkpoint("pour water from the mug"))
        .1
}

fn grasp(args: &[&str]) -> std::process::Output {
    bin()
        .arg("grasp")
        .arg("--model")
        .arg(tiny_checkpoint())
        .args(args)
        .output()
        .expect("runs")
}

#[test]
fn grasp_writes_n_grasps_with_qpos_affordance_and_pngs() {
    let out_dir = tempfile::tempdir().expect("tempdir");
    let o = out_dir.path().to_str().expect("utf8");
    let r = grasp(&[
        "--object",
        "mug/000",
        "--instruction",
        "pour water from the mug",
        "-n",
        "3",
        "--seed",
        "5",
        "--out",
        o,
        "--png-px",
        "64",
    ]);
    assert!(
        r.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&r.stderr)
    );
    let v: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out_dir.path().join("grasps.json")).expect("json"),
    )
    .expect("parses");
    let grasps = v["grasps"].as_array().expect("grasps");
    assert_eq!(grasps.len(), 3);
    for g in grasps {
        assert_eq!(g["action"].as_array().expect("action").len(), 31);
        assert!(!g["qpos"].as_array().expect("qpos").is_empty());
        let png = out_dir.path().join(g["png"].as_str().expect("png name"));
        assert!(std::fs::read(&png).expect("png").starts_with(b"\x89PNG"));
    }
    assert_eq!(v["format"], "opendexgrasp.grasps/1");
    assert_eq!(v["generation"]["instruction"], "pour water from the mug");
    let aff = v["generation"]["affordance"]
        .as_array()
        .expect("affordance");
    assert_eq!(aff.len(), OdgModelConfig::tiny_for_tests().num_points);
    assert!(
        aff.iter()
            .all(|a| (0.0..=1.0).contains(&a.as_f64().expect("number")))
    );
    // Same seed, same grasps; squeeze moves joints by at most 0.05 rad.
    let again = tempfile::tempdir().expect("tempdir");
    let r = grasp(&[
        "--object",
        "mug/000",
        "--instruction",
        "pour water from the mug",
        "-n",
        "3",
        "--seed",
        "5",
        "--out",
        again.path().to_str().expect("utf8"),
        "--png-px",
        "0",
        "--squeeze",
    ]);
    assert!(
        r.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&r.stderr)
    );
    let w: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(again.path().join("grasps.json")).expect("json"),
    )
    .expect("parses");
    let mut moved = 0;
    for (a, b) in grasps.iter().zip(w["grasps"].as_array().expect("grasps")) {
        let (a, b) = (
            a["action"].as_array().expect("a"),
            b["action"].as_array().expect("b"),
        );
        for k in 0..9 {
            assert!(
                (a[k].as_f64().expect("f") - b[k].as_f64().expect("f")).abs() < 1e-9,
                "root changed by squeeze"
            );
        }
        for k in 9..31 {
            let d = (a[k].as_f64().expect("f") - b[k].as_f64().expect("f")).abs();
            assert!(d <= 0.05 + 1e-9, "joint {k} moved {d}");
            if d > 1e-6 {
                moved += 1;
            }
        }
    }
    assert!(moved > 0, "squeeze moved no joint");
}

#[test]
fn to_frame_moves_the_root_and_keeps_the_joints() {
    let a = tempfile::tempdir().expect("tempdir");
    let frame = a.path().join("t.json");
    std::fs::write(
        &frame,
        r#"{"translation_m": [0.5, 0.0, 0.2], "rotation_wxyz": [1, 0, 0, 0]}"#,
    )
    .expect("write");
    let base = a.path().join("base");
    let obj = a.path().join("obj");
    for (dir, extra) in [
        (&obj, vec![]),
        (&base, vec!["--to-frame", frame.to_str().expect("utf8")]),
    ] {
        let mut args = vec![
            "--object",
            "mug/000",
            "--instruction",
            "pour water",
            "-n",
            "2",
            "--out",
            dir.to_str().expect("utf8"),
            "--png-px",
            "0",
        ];
        args.extend(extra);
        let r = grasp(&args);
        assert!(
            r.status.success(),
            "stderr: {}",
            String::from_utf8_lossy(&r.stderr)
        );
    }
    let read = |d: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(d.join("grasps.json")).expect("json"))
            .expect("parses")
    };
    let (o, b) = (read(&obj), read(&base));
    assert_eq!(b["frame"], "base");
    let (ga, gb) = (&o["grasps"][0]["action"], &b["grasps"][0]["action"]);
    for (k, off) in [(0usize, 0.5), (1, 0.0), (2, 0.2)] {
        let d = gb[k].as_f64().expect("f") - ga[k].as_f64().expect("f");
        assert!(
            (d - off).abs() < 1e-9,
            "translation {k} moved {d}, expected {off}"
        );
    }
    for k in 3..31 {
        assert!((gb[k].as_f64().expect("f") - ga[k].as_f64().expect("f")).abs() < 1e-9);
    }
}

#[test]
fn bad_inputs_get_clear_errors() {
    let d = tempfile::tempdir().expect("tempdir");
    let o = d.path().join("out");
    let o = o.to_str().expect("utf8");
    let long = "x".repeat(10_000);
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                "--object".into(),
                "mug/000".into(),
                "--instruction".into(),
                "".into(),
            ],
            "instruction is empty",
        ),
        (
            vec![
                "--object".into(),
                "mug/000".into(),
                "--instruction".into(),
                long,
            ],
            "10000 characters",
        ),
        (
            vec![
                "--object".into(),
                "no_such_object".into(),
                "--instruction".into(),
                "lift".into(),
            ],
            "no_such_object",
        ),
    ];
    for (args, needle) in cases {
        let mut all = args.clone();
        all.extend(["--out".to_string(), o.to_string()]);
        let r = grasp(&all.iter().map(String::as_str).collect::<Vec<_>>());
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(
            !r.status.success() && err.contains(needle),
            "{args:?}: {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
    // A mesh with no faces.
    let empty = d.path().join("points_only.obj");
    std::fs::write(&empty, "v 0 0 0\nv 1 0 0\nv 0 1 0\n").expect("write");
    let r = grasp(&[
        "--object",
        empty.to_str().expect("utf8"),
        "--instruction",
        "lift",
        "--out",
        o,
    ]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success() && err.contains("no faces"), "{err}");
    // A mesh whose vertices (hence point cloud) hold NaN.
    let nan = d.path().join("nan.obj");
    std::fs::write(&nan, "v 0 0 0\nv 0.1 0 0\nv 0 nan 0\nf 1 2 3\n").expect("write");
    let r = grasp(&[
        "--object",
        nan.to_str().expect("utf8"),
        "--instruction",
        "lift",
        "--out",
        o,
    ]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        !r.status.success()
            && (err.contains("non-finite") || err.contains("NaN") || err.contains("nan")),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    // A checkpoint whose model.json is another configuration.
    let other = d.path().join("other");
    std::fs::create_dir_all(&other).expect("mkdir");
    std::fs::copy(
        tiny_checkpoint().join("model.safetensors"),
        other.join("model.safetensors"),
    )
    .expect("copy");
    let mut meta: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(tiny_checkpoint().join("model.json")).expect("meta"),
    )
    .expect("json");
    meta["config"]["dit"]["hidden_size"] = serde_json::json!(48);
    std::fs::write(other.join("model.json"), meta.to_string()).expect("write");
    let r = bin()
        .args([
            "grasp",
            "--model",
            other.to_str().expect("utf8"),
            "--object",
            "mug/000",
            "--instruction",
            "lift",
            "--out",
            o,
        ])
        .output()
        .expect("runs");
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        !r.status.success() && err.contains("another model configuration"),
        "{err}"
    );
}

/// What `grasp` writes is what `sim eval` and `metrics` read: piped on a pool object (the
/// file's `object` names it, no `--object` needed) and on a mesh file.
#[test]
fn grasp_output_is_read_by_sim_eval_and_metrics() {
    let d = tempfile::tempdir().expect("tempdir");
    let mesh = d.path().join("cup.obj");
    let r = bin()
        .args(["objects", "export", "cup/001", "--out"])
        .arg(&mesh)
        .output()
        .expect("runs");
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    for (name, object) in [
        ("pool", "mug/000".to_string()),
        ("mesh", mesh.display().to_string()),
    ] {
        let out = d.path().join(name);
        let r = grasp(&[
            "--object",
            &object,
            "--instruction",
            "pick up the cup",
            "-n",
            "2",
            "--png-px",
            "0",
            "--out",
            out.to_str().expect("utf8"),
        ]);
        assert!(
            r.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&r.stderr)
        );
        let file = out.join("grasps.json");
        let sim = bin()
            .args(["sim", "eval", "--protocol", "paper", "--json", "--grasps"])
            .arg(&file)
            .output()
            .expect("runs");
        assert!(
            sim.status.success(),
            "{name}: sim eval: {}",
            String::from_utf8_lossy(&sim.stderr)
        );
        let doc: serde_json::Value = serde_json::from_slice(&sim.stdout).expect("sim eval JSON");
        assert_eq!(
            doc["results"].as_array().expect("results").len(),
            2,
            "{name}"
        );
        assert!(
            doc["results"][0]["paper"]["success"].is_boolean(),
            "{name}: {doc}"
        );
        let m = bin()
            .args(["metrics", "--json", "--grasp"])
            .arg(&file)
            .output()
            .expect("runs");
        assert!(
            m.status.success(),
            "{name}: metrics: {}",
            String::from_utf8_lossy(&m.stderr)
        );
        let doc: serde_json::Value = serde_json::from_slice(&m.stdout).expect("metrics JSON");
        let grasps = doc["grasps"].as_array().expect("grasps");
        assert_eq!(grasps.len(), 2, "{name}");
        assert!(
            grasps[0]["penetration_depth_cm"]
                .as_f64()
                .is_some_and(f64::is_finite),
            "{name}: {}",
            grasps[0]
        );
    }
}

/// `--refine --validate --candidates`: the file holds only grasps that passed both MuJoCo
/// protocols, each with its verdicts, and says how many were tried and passed (the checks run
/// eight at a time and stop once `-n` have passed); `sim eval` on the returned grasps (with the
/// pregrasp and squeeze the checks ran) agrees.
#[test]
fn validated_grasps_all_pass_and_say_so() {
    let d = tempfile::tempdir().expect("tempdir");
    let out = d.path().join("checked");
    let r = grasp(&[
        "--object",
        "bottle/005",
        "--instruction",
        "hold the bottle",
        "--refine",
        "--validate",
        "--candidates",
        "24",
        "-n",
        "3",
        "--png-px",
        "0",
        "--out",
        out.to_str().expect("utf8"),
    ]);
    let stdout = String::from_utf8_lossy(&r.stdout);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("grasps.json")).expect("file"))
            .expect("json");
    let generation = &file["generation"];
    assert_eq!(generation["refined"], true);
    let tried = generation["candidates_tried"].as_u64().expect("tried");
    let passed = generation["candidates_passed"].as_u64().expect("passed");
    assert!(
        stdout.contains(&format!("validated {tried} candidates")),
        "{stdout}"
    );
    // Staged: whole chunks of eight until 3 passed, or all 24.
    assert!(
        tried == 24 || (tried % 8 == 0 && passed >= 3),
        "tried {tried}, passed {passed}: {stdout}"
    );
    let grasps = file["grasps"].as_array().expect("grasps");
    assert_eq!(grasps.len() as u64, passed.min(3), "{file}");
    if (passed as usize) < 3 {
        assert!(
            stdout.contains(&format!("only {passed} of the 3")),
            "{stdout}"
        );
    }
    let failed: u64 = generation["failed_checks"]
        .as_object()
        .map(|m| m.values().map(|v| v.as_u64().unwrap_or(0)).sum())
        .unwrap_or(0);
    assert_eq!(failed + passed, tried, "{generation}");
    for g in grasps {
        assert_eq!(g["source"], "model+refine");
        assert_eq!(g["check"]["verdict"], "kept");
        assert_eq!(g["check"]["paper_success"], true);
        assert_eq!(g["check"]["six_direction_success"], true);
        assert!(g["squeeze"].is_array() && g["pregrasp"].is_array(), "{g}");
    }
    if passed > 0 {
        let sim = bin()
            .args(["sim", "eval", "--protocol", "paper", "--json", "--grasps"])
            .arg(out.join("grasps.json"))
            .output()
            .expect("runs");
        assert!(
            sim.status.success(),
            "{}",
            String::from_utf8_lossy(&sim.stderr)
        );
        let doc: serde_json::Value = serde_json::from_slice(&sim.stdout).expect("sim JSON");
        for r in doc["results"].as_array().expect("results") {
            assert_eq!(r["paper"]["success"], true, "{r}");
        }
    }
    // --candidates without --validate, or fewer than -n, is refused.
    let r = grasp(&[
        "--object",
        "bottle/005",
        "--instruction",
        "hold the bottle",
        "--candidates",
        "8",
        "--out",
        out.to_str().expect("utf8"),
    ]);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("needs --validate"));
    let r = grasp(&[
        "--object",
        "bottle/005",
        "--instruction",
        "hold the bottle",
        "--validate-all",
        "--out",
        out.to_str().expect("utf8"),
    ]);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("--validate-all needs --validate"));
}

/// A mesh file with a parts sidecar (`objects export`, `objects import --out-dir`) brings its
/// category and part table: the instruction is matched to its parts and the file says which;
/// the same geometry without the sidecar has no part table.
#[test]
fn a_labelled_mesh_file_names_the_instructions_parts() {
    let d = tempfile::tempdir().expect("tempdir");
    let mesh = d.path().join("mug.obj");
    let exported = bin()
        .args(["objects", "export", "mug/003", "--out"])
        .arg(&mesh)
        .output()
        .expect("runs");
    assert!(exported.status.success());
    let run = |mesh: &Path, out: &Path| {
        let r = grasp(&[
            "--object",
            mesh.to_str().expect("utf8"),
            "--instruction",
            "pour some water out of the mug",
            "-n",
            "2",
            "--png-px",
            "0",
            "--out",
            out.to_str().expect("utf8"),
        ]);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let file: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("grasps.json")).expect("file"))
                .expect("json");
        (String::from_utf8_lossy(&r.stdout).into_owned(), file)
    };
    let (stdout, file) = run(&mesh, &d.path().join("labelled"));
    assert!(
        stdout.contains("instruction's parts on a mug: hold handle"),
        "{stdout}"
    );
    assert_eq!(
        file["generation"]["target_parts"],
        serde_json::json!(["handle"])
    );
    let bare = d.path().join("bare.obj");
    std::fs::copy(&mesh, &bare).expect("copy");
    let (stdout, file) = run(&bare, &d.path().join("bare"));
    assert!(!stdout.contains("instruction's parts"), "{stdout}");
    assert!(file["generation"].get("target_parts").is_none());
}

/// `--retrieval K --validate`: candidates copied from the nearest training objects' synthesised
/// grasps (the committed data/opendex-scale) are validated beside the model's; each returned
/// grasp names its source, and the ones that pass are training grasps of the same category.
#[test]
fn retrieval_candidates_are_validated_beside_the_models_and_name_their_source() {
    let d = tempfile::tempdir().expect("tempdir");
    let out = d.path().join("retrieved");
    let r = grasp(&[
        "--object",
        "bottle/005",
        "--instruction",
        "hold the bottle",
        "--validate",
        "--retrieval",
        "8",
        "-n",
        "3",
        "--png-px",
        "0",
        "--out",
        out.to_str().expect("utf8"),
    ]);
    let stdout = String::from_utf8_lossy(&r.stdout);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(stdout.contains("retrieved 8 candidates"), "{stdout}");
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("grasps.json")).expect("file"))
            .expect("json");
    // The 8 retrieved candidates are checked first (one chunk); the 3 model samples only when
    // fewer than 3 of those passed.
    let tried = file["generation"]["candidates_tried"]
        .as_u64()
        .expect("tried");
    let passed = file["generation"]["candidates_passed"]
        .as_u64()
        .expect("passed");
    assert!(
        (tried == 8 && passed >= 3) || tried == 11,
        "tried {tried}, passed {passed}: {stdout}"
    );
    assert!(
        stdout.contains(&format!("validated {tried} candidates")),
        "{stdout}"
    );
    let grasps = file["grasps"].as_array().expect("grasps");
    let pool = odg_objects::ObjectPool::builtin();
    let mut from_retrieval = 0;
    for g in grasps {
        assert_eq!(g["check"]["verdict"], "kept", "{g}");
        let source = g["source"].as_str().expect("source");
        if let Some(id) = source.strip_prefix("retrieval:") {
            let info = pool.info(id).expect("a pool id");
            assert_eq!(info.category, "bottle", "{source}");
            assert!(
                info.split.is_trainable(),
                "{source} is not a training object"
            );
            from_retrieval += 1;
        } else {
            assert_eq!(source, "model", "{g}");
            assert_eq!(
                tried, 11,
                "a model grasp checked after 3 retrieved ones passed"
            );
        }
    }
    assert!(
        from_retrieval > 0,
        "no retrieved bottle grasp held on bottle/005: {stdout}"
    );

    // Retrieval options without --retrieval, or --category on a pool object, are refused.
    for extra in [
        &["--data", "data/opendex-scale"][..],
        &["--retrieval", "2", "--category", "mug"],
    ] {
        let mut args = vec![
            "--object",
            "bottle/005",
            "--instruction",
            "hold the bottle",
            "--out",
            out.to_str().expect("utf8"),
        ];
        args.extend_from_slice(extra);
        let r = grasp(&args);
        assert!(!r.status.success(), "{extra:?} was accepted");
        let e = String::from_utf8_lossy(&r.stderr);
        assert!(e.contains("--retrieval") || e.contains("--category"), "{e}");
    }
}

/// A training bottle's mesh moved to a random pose: retrieval aligns the training objects onto
/// it, its own grasps come back in the mesh's frame, and they hold there (`sim eval` on the
/// file agrees with the verdicts).
#[test]
fn retrieval_on_a_mesh_in_a_random_pose_returns_grasps_in_its_frame_that_hold() {
    use odg_core::math::{Iso3, Point3, UnitQuat, Vec3};
    let pool = odg_objects::ObjectPool::builtin();
    let mut mesh = pool.asset("bottle/003").expect("asset").mesh.clone();
    let pose = Iso3::from_parts(
        Vec3::new(0.4, -0.25, 0.9).into(),
        UnitQuat::from_euler_angles(1.9, -0.8, 2.6),
    );
    for v in mesh.vertices.iter_mut() {
        *v = (pose * Point3::from(*v)).coords.into();
    }
    let d = tempfile::tempdir().expect("tempdir");
    let mesh_path = d.path().join("moved_bottle.obj");
    odg_geom::save_mesh(&mesh_path, &mesh).expect("save");
    let out = d.path().join("out");
    let r = grasp(&[
        "--object",
        mesh_path.to_str().expect("utf8"),
        "--instruction",
        "hold the bottle",
        "--validate",
        "--retrieval",
        "6",
        "--category",
        "Bottle",
        "-n",
        "3",
        "--png-px",
        "0",
        "--out",
        out.to_str().expect("utf8"),
    ]);
    let stdout = String::from_utf8_lossy(&r.stdout);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("grasps.json")).expect("file"))
            .expect("json");
    let own: Vec<&serde_json::Value> = file["grasps"]
        .as_array()
        .expect("grasps")
        .iter()
        .filter(|g| g["source"] == "retrieval:bottle/003")
        .collect();
    assert!(
        !own.is_empty(),
        "none of bottle/003's own grasps held: {stdout}"
    );
    let sim = bin()
        .args(["sim", "eval", "--protocol", "paper", "--json", "--grasps"])
        .arg(out.join("grasps.json"))
        .output()
        .expect("runs");
    assert!(
        sim.status.success(),
        "{}",
        String::from_utf8_lossy(&sim.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&sim.stdout).expect("sim JSON");
    for r in doc["results"].as_array().expect("results") {
        assert_eq!(r["paper"]["success"], true, "{r}");
    }
}
