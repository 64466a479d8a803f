//! End-to-end tests of `opendexgrasp eval` and `eval report` on a tiny checkpoint trained here
//! by odg-train (1 sample, 2 trials: the harness, not the model's quality).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

mod common;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_opendexgrasp"))
}

/// A 3-step tiny checkpoint shared by the tests of this file.
fn tiny_checkpoint() -> &'static Path {
    static DIR: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    &DIR.get_or_init(|| common::train_tiny_checkpoint("cut vegetables"))
        .1
}

fn eval(args: &[&str]) -> std::process::Output {
    bin()
        .arg("eval")
        .arg("--model")
        .arg(tiny_checkpoint())
        .args(args)
        .output()
        .expect("runs")
}

fn records(dir: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(dir.join("results.jsonl"))
        .expect("results.jsonl")
        .lines()
        .map(|l| serde_json::from_str(l).expect("a JSON line"))
        .collect()
}

#[test]
fn eval_writes_one_record_per_sample_with_every_metric_and_resumes() {
    let out = tempfile::tempdir().expect("tempdir");
    let o = out.path().to_str().expect("utf8");
    let r = eval(&[
        "--split",
        "func-seen",
        "--trials",
        "2",
        "--max-samples",
        "1",
        "--out",
        o,
    ]);
    assert!(
        r.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&r.stderr)
    );
    let recs = records(out.path());
    assert_eq!(recs.len(), 1);
    let rec = &recs[0];
    assert!(rec["error"].is_null(), "{rec}");
    assert_eq!(
        rec["group"],
        serde_json::json!({"functional": true, "seen": true})
    );
    let grasps = rec["grasps"].as_array().expect("grasps");
    assert_eq!(grasps.len(), 2);
    for g in grasps {
        assert_eq!(g["action"].as_array().expect("action").len(), 31);
        let geo = &g["geometry"];
        assert!(geo["penetration_depth_cm"].as_f64().expect("pd") >= 0.0);
        assert!(geo["intersection_volume_cm3"].as_f64().expect("siv") >= 0.0);
        assert!(g["paper_displacement_cm"].as_f64().expect("displacement") >= 0.0);
    }
    assert!(
        rec["style_diversity"].as_f64().expect("diversity") > 0.0,
        "two sampled grasps differ"
    );
    assert!(rec["seconds_per_grasp"].as_f64().expect("time") > 0.0);
    let md = std::fs::read_to_string(out.path().join("results.md")).expect("results.md");
    assert!(
        md.contains("### func-seen") && md.contains("SIV cm³"),
        "{md}"
    );

    let again = eval(&[
        "--split",
        "func-seen",
        "--trials",
        "2",
        "--max-samples",
        "1",
        "--out",
        o,
    ]);
    assert!(
        again.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&again.stderr)
    );
    assert!(String::from_utf8_lossy(&again.stderr).contains("0 samples evaluated, 1 already done"));
    assert_eq!(records(out.path()).len(), 1);

    let other = eval(&[
        "--split",
        "func-seen",
        "--trials",
        "3",
        "--max-samples",
        "1",
        "--out",
        o,
    ]);
    assert!(!other.status.success());
    assert!(String::from_utf8_lossy(&other.stderr).contains("run.json"));
}

/// Issue 10 item 6: a simulator crash is a recorded failure, not an aborted run. A 16 KiB
/// arena lets the scene compile, but MuJoCo raises its fatal stack overflow in the first
/// forward pass of every grasp with the hand on the object (its default handler would `exit(1)`
/// the whole run at the first). affopt's grasps touch the object.
#[test]
fn a_mujoco_fatal_error_is_each_grasps_recorded_failure_and_the_run_finishes() {
    let out = tempfile::tempdir().expect("tempdir");
    let o = out.path().join("run");
    let config = out.path().join("tiny_arena.json");
    std::fs::write(&config, r#"{"physics": {"arena_kib": 16}}"#).expect("write config");
    let args = [
        "--method",
        "affopt",
        "--affopt-steps",
        "20",
        "--split",
        "func-seen",
        "--trials",
        "2",
        "--max-samples",
        "2",
        "--sim-config",
        config.to_str().expect("utf8"),
        "--out",
        o.to_str().expect("utf8"),
    ];
    let r = eval(&args);
    assert!(
        r.status.success(),
        "the run finishes: {}",
        String::from_utf8_lossy(&r.stderr)
    );
    let recs = records(&o);
    assert_eq!(recs.len(), 2, "both samples are recorded");
    for rec in &recs {
        let grasps = rec["grasps"].as_array().expect("grasps");
        assert_eq!(grasps.len(), 2, "{rec}");
        for g in grasps {
            let error = g["error"].as_str().unwrap_or_default();
            assert!(
                error.contains("MuJoCo fatal error") && error.contains("stack overflow"),
                "the grasp carries MuJoCo's message: {g}"
            );
            assert_eq!(g["paper_success"], false, "{g}");
            assert_eq!(g["six_dir_success"], false, "{g}");
        }
    }
    let run_json = std::fs::read_to_string(o.join("run.json")).expect("run.json");
    assert!(
        run_json.contains("\"arena_kib\":16"),
        "recorded: {run_json}"
    );
    // A resume without the same simulation settings is refused.
    let mut default_sim: Vec<&str> = args.to_vec();
    default_sim.drain(10..12);
    let again = eval(&default_sim);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("run.json"));
}

#[test]
fn instructions_file_is_evaluated_on_that_categorys_test_instances() {
    let out = tempfile::tempdir().expect("tempdir");
    let f = out.path().join("held_out.jsonl");
    std::fs::write(&f, "{\"category\": \"knife\", \"instruction\": \"slice a tomato\", \"target_role\": \"use\"}\n").expect("write");
    let res = out.path().join("res");
    let r = eval(&[
        "--instructions",
        f.to_str().expect("utf8"),
        "--trials",
        "2",
        "--max-samples",
        "1",
        "--out",
        res.to_str().expect("utf8"),
    ]);
    assert!(
        r.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&r.stderr)
    );
    let recs = records(&res);
    assert_eq!(recs.len(), 1);
    assert_eq!(recs[0]["instruction"], "slice a tomato");
    assert_eq!(recs[0]["category"], "knife");
    assert!(
        recs[0]["object_id"]
            .as_str()
            .expect("id")
            .starts_with("knife/")
    );

    let rep = out.path().join("tables");
    let r = bin()
        .args(["eval", "report"])
        .arg(&res)
        .arg(&res)
        .arg("--out")
        .arg(&rep)
        .output()
        .expect("runs");
    assert!(
        r.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&r.stderr)
    );
    let tex = std::fs::read_to_string(rep.join("results.tex")).expect("results.tex");
    assert!(
        tex.contains("Functional seen") && tex.contains("\\midrule"),
        "{tex}"
    );
    assert_eq!(
        tex.matches("res & ").count(),
        8,
        "two rows in each of the two main blocks, the ablation and the pose-generation table: {tex}"
    );
    let md = std::fs::read_to_string(rep.join("results.md")).expect("results.md");
    assert!(
        md.contains("## Ablation") && md.contains("## Pose generation") && md.contains("Time s"),
        "{md}"
    );
}

#[test]
fn affopt_baseline_is_evaluated_over_the_checkpoints_affordance() {
    let out = tempfile::tempdir().expect("tempdir");
    let o = out.path().to_str().expect("utf8");
    let r = eval(&[
        "--method",
        "affopt",
        "--affopt-steps",
        "20",
        "--split",
        "func-seen",
        "--trials",
        "2",
        "--max-samples",
        "1",
        "--out",
        o,
    ]);
    assert!(
        r.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&r.stderr)
    );
    let recs = records(out.path());
    assert_eq!(recs.len(), 1);
    assert!(recs[0]["error"].is_null(), "{}", recs[0]);
    let grasps = recs[0]["grasps"].as_array().expect("grasps");
    assert_eq!(grasps.len(), 2);
    for g in grasps {
        assert!(g["error"].is_null(), "{g}");
        assert!(g["geometry"]["penetration_depth_cm"].as_f64().expect("pd") >= 0.0);
    }
    assert_ne!(
        grasps[0]["action"], grasps[1]["action"],
        "seeded trials differ"
    );
    let run = std::fs::read_to_string(out.path().join("run.json")).expect("run.json");
    assert!(run.contains("affopt(steps=20)"), "{run}");
    let md = std::fs::read_to_string(out.path().join("results.md")).expect("results.md");
    assert!(md.contains("## Pose generation"), "{md}");
}

#[test]
fn bad_method_settings_are_named() {
    let out = tempfile::tempdir().expect("tempdir");
    let o = out.path().to_str().expect("utf8");
    let r = eval(&["--method", "magic", "--out", o]);
    assert!(!r.status.success());
    assert!(
        String::from_utf8_lossy(&r.stderr).contains(
            "--method \"magic\": expected ours, affopt, dgn2, retrieval or retrieval-scaled"
        ),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    // Options of one method given to another are named.
    for (args, expected) in [
        (
            vec!["--method", "dgn2", "--refine"],
            "--refine and --validate apply to --method ours",
        ),
        (
            vec!["--data", "/tmp"],
            "--data applies to --method retrieval",
        ),
        (
            vec!["--refine-config", "/tmp/x.json"],
            "--refine-config needs --refine",
        ),
        (
            vec!["--retrieval", "4"],
            "--retrieval K adds validated candidates: it needs --method ours and --validate N",
        ),
        (
            vec!["--method", "dgn2", "--retrieval", "4", "--validate", "8"],
            "--refine and --validate apply to --method ours",
        ),
    ] {
        let mut a = args.clone();
        a.extend(["--out", o]);
        let r = eval(&a);
        assert!(!r.status.success(), "{args:?}");
        let stderr = String::from_utf8_lossy(&r.stderr);
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
    }
    // A retrieval folder without grasps of training objects is named.
    let empty = tempfile::tempdir().expect("tempdir");
    let r = eval(&[
        "--method",
        "retrieval",
        "--data",
        empty.path().to_str().expect("utf8"),
        "--out",
        o,
    ]);
    assert!(!r.status.success());
    assert!(
        String::from_utf8_lossy(&r.stderr).contains("no grasps of training objects"),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    let r = eval(&["--affopt-steps", "5", "--out", o]);
    assert!(!r.status.success());
    assert!(
        String::from_utf8_lossy(&r.stderr).contains("--affopt-steps applies to --method affopt")
    );
    let r = eval(&["--method", "affopt", "--affopt-steps", "0", "--out", o]);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("max_steps"));
    let r = bin()
        .args([
            "eval",
            "--method",
            "dgn2",
            "--model",
            "/nonexistent/dgn2",
            "--out",
            o,
        ])
        .output()
        .expect("runs");
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("/nonexistent/dgn2"));
}

#[test]
fn bad_input_is_named() {
    let out = tempfile::tempdir().expect("tempdir");
    let o = out.path().to_str().expect("utf8");
    let r = eval(&["--split", "seen", "--out", o]);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("unknown split \"seen\""));

    let f = out.path().join("bad.jsonl");
    std::fs::write(
        &f,
        "{\"category\": \"knife\", \"instruction\": \"cut\", \"target_part\": \"wheel\"}\n",
    )
    .expect("write");
    let r = eval(&["--instructions", f.to_str().expect("utf8"), "--out", o]);
    assert!(!r.status.success());
    let e = String::from_utf8_lossy(&r.stderr);
    assert!(
        e.contains("bad.jsonl: line 1") && e.contains("wheel"),
        "{e}"
    );

    let r = bin().args(["eval", "report", o]).output().expect("runs");
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("no results.jsonl"));

    let r = eval(&["--max-samples", "0", "--out", o]);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("--max-samples 0"));
    let r = eval(&["--sample-every", "0", "--out", o]);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("--sample-every 0"));

    let r = eval(&["--trials", "0", "--out", o]);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("--trials 0"));
}

#[test]
fn the_vlm_judge_scores_every_grasp_and_the_tables_get_its_column() {
    use odg_annotate::test_server::{Reply, ScriptedServer};
    let server = ScriptedServer::start(vec![
        Reply::Content("not a score".into()),
        Reply::Content("{\"score\": 7, \"reason\": \"holds the handle\"}".into()),
    ])
    .expect("server");
    let out = tempfile::tempdir().expect("tempdir");
    let o = out.path().to_str().expect("utf8");
    let judged = [
        "--split",
        "func-seen",
        "--trials",
        "2",
        "--max-samples",
        "1",
        "--vlm-judge",
        "--vlm-url",
        server.base_url.as_str(),
        "--vlm-model",
        "judge-model",
        "--vlm-backoff-s",
        "0.01",
        "--vlm-view-px",
        "64",
        "--out",
        o,
    ];
    let r = eval(&judged);
    assert!(
        r.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&r.stderr)
    );
    // One invalid answer retried, then one request per grasp.
    assert_eq!(server.requests(), 3);
    let body: serde_json::Value = serde_json::from_str(&server.bodies()[2]).expect("json");
    let parts = body["messages"][0]["content"].as_array().expect("parts");
    assert_eq!(parts.len(), 7, "prompt + six views");
    let recs = records(out.path());
    let rec = &recs[0];
    assert!(
        parts[0]["text"]
            .as_str()
            .is_some_and(|t| t.contains(rec["instruction"].as_str().expect("instruction"))),
        "{}",
        parts[0]
    );
    for g in rec["grasps"].as_array().expect("grasps") {
        assert_eq!(g["judge_score"], 7.0, "{g}");
    }
    let run: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.path().join("run.json")).expect("run.json"),
    )
    .expect("json");
    assert_eq!(
        run["judge"],
        format!("vlm:judge-model @ {}", server.base_url)
    );
    let md = std::fs::read_to_string(out.path().join("results.md")).expect("results.md");
    assert!(md.contains("VLM 0–10 ↑") && md.contains("| 7.00 |"), "{md}");
    // The judge is off by default; a resume without it into this folder is refused, and
    // --vlm-judge without an endpoint is named.
    let r = eval(
        &judged[..6]
            .iter()
            .copied()
            .chain(["--out", o])
            .collect::<Vec<_>>(),
    );
    assert!(!r.status.success());
    assert!(
        String::from_utf8_lossy(&r.stderr).contains("run.json"),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    let r = bin()
        .env_remove("OPENDEXGRASP_VLM_BASE_URL")
        .env_remove("OPENDEXGRASP_VLM_MODEL")
        .args(["eval", "--vlm-judge", "--out", o])
        .output()
        .expect("runs");
    assert!(!r.status.success());
    assert!(
        String::from_utf8_lossy(&r.stderr).contains("--vlm-judge needs --vlm-url"),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
}

/// `--split all` is the paper's test set: 243 instances over 25 / 5 / 46 / 5 categories;
/// `--split reserve` the real-robot objects, none of them a test instance.
#[test]
fn the_split_all_covers_the_papers_243_test_instances_and_reserve_the_robot_objects() {
    let list = |split: &str, extra: &[&str]| -> Vec<serde_json::Value> {
        let o = bin()
            .args(["eval", "--list-samples", "--split", split])
            .args(extra)
            .output()
            .expect("runs");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout)
            .lines()
            .map(|l| serde_json::from_str(l).expect("a JSON line"))
            .collect()
    };
    let all = list("all", &[]);
    let objects = |v: &[serde_json::Value], group: Option<&str>| {
        v.iter()
            .filter(|s| group.is_none_or(|g| s["group"] == g))
            .map(|s| s["object"].as_str().expect("object").to_string())
            .collect::<std::collections::BTreeSet<String>>()
    };
    let categories = |v: &[serde_json::Value], group: &str| {
        v.iter()
            .filter(|s| s["group"] == group)
            .map(|s| s["category"].as_str().expect("category").to_string())
            .collect::<std::collections::BTreeSet<String>>()
            .len()
    };
    assert_eq!(objects(&all, None).len(), 243);
    assert_eq!(
        [
            categories(&all, "func-seen"),
            categories(&all, "func-unseen"),
            categories(&all, "nonfunc-seen"),
            categories(&all, "nonfunc-unseen")
        ],
        [25, 5, 46, 5]
    );
    assert!(all.iter().any(|s| s["category"] == "hair_dryer"));
    assert!(
        !all.iter().any(|s| s["category"] == "kettle"),
        "kettle trains only: the paper does not test it"
    );
    let reserve = list("reserve", &[]);
    let reserve_objects = objects(&reserve, None);
    assert_eq!(reserve_objects.len(), 20);
    assert!(reserve_objects.is_disjoint(&objects(&all, None)));
    assert!(reserve.iter().any(|s| s["category"] == "pitcher"));
    // An instruction file's category may be written as people write it.
    let d = tempfile::tempdir().expect("tempdir");
    let f = d.path().join("i.jsonl");
    std::fs::write(
        &f,
        "{\"category\": \"Table tennis-bat\", \"instruction\": \"hit the ball\", \"target_role\": \"use\"}\n",
    )
    .expect("write");
    let bat = list("all", &["--instructions", f.to_str().expect("utf8")]);
    assert_eq!(bat.len(), 3, "{bat:?}");
    assert!(bat.iter().all(|s| s["category"] == "table_tennis_bat"));
    // --categories keeps those categories' samples, written as people write them.
    let two = list("all", &["--categories", "Hair dryer,mug"]);
    assert_eq!(objects(&two, None).len(), 6, "{two:?}");
    assert_eq!(
        two.len(),
        all.iter()
            .filter(|s| s["category"] == "hair_dryer" || s["category"] == "mug")
            .count()
    );
    let o = bin()
        .args(["eval", "--list-samples", "--categories", "mugg"])
        .output()
        .expect("runs");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(err.contains("mugg") && err.contains("mug"), "{err}");
}

/// `--validate N --retrieval K`: retrieved training grasps are checked beside the model's; every
/// grasp records its source, and the report counts them by source.
#[test]
fn retrieval_candidates_are_recorded_per_grasp_and_counted_by_source() {
    let out = tempfile::tempdir().expect("tempdir");
    let o = out.path().to_str().expect("utf8");
    let r = eval(&[
        "--split",
        "func-seen",
        "--categories",
        "bottle",
        "--trials",
        "3",
        "--max-samples",
        "1",
        "--validate",
        "3",
        "--retrieval",
        "6",
        "--out",
        o,
    ]);
    let stdout = String::from_utf8_lossy(&r.stdout);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let recs = records(out.path());
    assert_eq!(recs.len(), 1);
    let grasps = recs[0]["grasps"].as_array().expect("grasps");
    assert_eq!(grasps.len(), 3);
    for g in grasps {
        let source = g["source"].as_str().expect("a source per grasp");
        assert!(
            source == "model" || source.starts_with("retrieval:bottle/"),
            "{source}"
        );
    }
    assert!(stdout.contains("## Grasps by source"), "{stdout}");
}
