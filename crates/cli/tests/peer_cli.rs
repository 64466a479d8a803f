//! End-to-end tests of `opendexgrasp peer eval`.

use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_opendexgrasp"))
}

fn peer_dir() -> Option<PathBuf> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/peer/dexgraspbench-example");
    if p.join("grasps.jsonl").is_file() {
        Some(p)
    } else {
        eprintln!(
            "SKIP: {} is absent (the shared peer data is not beside this checkout)",
            p.display()
        );
        None
    }
}

/// Four grasps (one per stride of 100: bottle, can, piano, toy figure) as JSON: the report has
/// the confusion matrix, rates, per-object rows and one detail per grasp.
#[test]
fn peer_eval_json_reports_agreement() {
    let Some(dir) = peer_dir() else { return };
    let out = bin()
        .args(["peer", "eval", "--data"])
        .arg(&dir)
        .args(["--limit", "4", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["grasps"], 4);
    let c = &v["confusion"];
    let total: u64 = [
        "both_success",
        "ours_success_peer_failure",
        "ours_failure_peer_success",
        "both_failure",
    ]
    .iter()
    .map(|k| c[k].as_u64().unwrap())
    .sum();
    assert_eq!(total, 4);
    let agreement = v["agreement"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&agreement));
    assert!(agreement >= 0.75, "agreement {agreement} on 4 grasps: {c}");
    assert_eq!(v["details"].as_array().unwrap().len(), 4);
    assert!(v["grasps_per_s"].as_f64().unwrap() > 0.0);
    assert!(!v["per_object"].as_object().unwrap().is_empty());
}

/// Bad input names the folder or the flag.
#[test]
fn peer_eval_bad_input_is_named() {
    let out = bin()
        .args(["peer", "eval", "--data", "/nonexistent/peer-folder"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("/nonexistent/peer-folder"), "{e}");

    // An empty folder: no grasps.jsonl.
    let dir = std::env::temp_dir().join(format!("odg_peer_cli_empty_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = bin()
        .args(["peer", "eval", "--data"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("grasps.jsonl"), "{e}");

    let out = bin()
        .args(["peer", "eval", "--data"])
        .arg(&dir)
        .args(["--limit", "0"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--limit 0"));
    std::fs::remove_dir_all(&dir).ok();
}
