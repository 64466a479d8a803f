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

/// The folder given relative to the working directory, as the README writes it
/// (`--data ../shared/...` from the repository root): MuJoCo must still find the hand's meshes.
#[test]
fn peer_eval_accepts_a_relative_data_path() {
    let Some(_) = peer_dir() else { return };
    let repo = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let out = bin()
        .current_dir(&repo)
        .args([
            "peer",
            "eval",
            "--data",
            "../shared/peer/dexgraspbench-example",
            "--limit",
            "1",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["grasps"], 1);
}

/// `peer import` of the 400 JSONL records, then `peer export` of every file it wrote, gives back
/// the same records: object, scale, pose, and the three qpos within 1e-9 (quaternion up to sign).
#[test]
fn import_then_export_gives_back_the_records() {
    let Some(dir) = peer_dir() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let files_dir = tmp.path().join("grasps");
    let out = bin()
        .args(["peer", "import", "--from"])
        .arg(dir.join("grasps.jsonl"))
        .arg("--out")
        .arg(&files_dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "import stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut files: Vec<PathBuf> = std::fs::read_dir(&files_dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(files.len() >= 5, "one file per object, scale and pose");
    let first: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&files[0]).unwrap()).unwrap();
    assert!(first["hand"].as_str().unwrap().ends_with("right_hand.xml"));
    assert!(first["object_scale"].as_f64().unwrap() > 0.0);
    assert_eq!(first["grasps"][0]["action"].as_array().unwrap().len(), 31);
    assert!(first["grasps"][0]["pregrasp"].is_array());

    let jsonl = tmp.path().join("back.jsonl");
    let out = bin()
        .args(["peer", "export", "--grasps"])
        .args(&files)
        .arg("--out")
        .arg(&jsonl)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "export stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let read = |p: &std::path::Path| -> Vec<serde_json::Value> {
        std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .filter(|l| !l.trim().is_empty())
            .map(|l| serde_json::from_str(l).unwrap())
            .collect()
    };
    let originals = read(&dir.join("grasps.jsonl"));
    let back = read(&jsonl);
    assert_eq!(back.len(), originals.len());
    let key = |v: &serde_json::Value| {
        (
            v["object"].as_str().unwrap().to_string(),
            v["obj_scale"].as_f64().unwrap().to_bits(),
            v["grasp_qpos"].as_array().unwrap()[7..]
                .iter()
                .map(|x| x.as_f64().unwrap().to_bits())
                .collect::<Vec<u64>>(),
        )
    };
    let mut by_key = std::collections::HashMap::new();
    for o in &originals {
        by_key.insert(key(o), o);
    }
    assert_eq!(
        by_key.len(),
        originals.len(),
        "the key tells the records apart"
    );
    for b in &back {
        let o = by_key
            .get(&key(b))
            .unwrap_or_else(|| panic!("exported record {} matches no original", b["id"]));
        assert_eq!(o["obj_pose_xyz_wxyz"], b["obj_pose_xyz_wxyz"]);
        for field in ["pregrasp_qpos", "grasp_qpos", "squeeze_qpos"] {
            let (qo, qb) = (o[field].as_array().unwrap(), b[field].as_array().unwrap());
            let dot: f64 = (3..7)
                .map(|k| qo[k].as_f64().unwrap() * qb[k].as_f64().unwrap())
                .sum();
            // The stored quaternions are f32 values, unit to ~1e-8; export writes them unit.
            let norm = (3..7)
                .map(|k| qo[k].as_f64().unwrap().powi(2))
                .sum::<f64>()
                .sqrt();
            for k in 0..29 {
                let (sign, scale) = if (3..7).contains(&k) {
                    (if dot < 0.0 { -1.0 } else { 1.0 }, norm)
                } else {
                    (1.0, 1.0)
                };
                let x = qo[k].as_f64().unwrap() / scale;
                let y = sign * qb[k].as_f64().unwrap();
                assert!((x - y).abs() < 1e-9, "{field}[{k}]: {x} became {y}");
            }
        }
    }
}

/// A folder with no `.npy` files is refused with a message naming it.
#[test]
fn import_refuses_a_folder_without_records() {
    let tmp = tempfile::tempdir().unwrap();
    let out = bin()
        .args(["peer", "import", "--from"])
        .arg(tmp.path())
        .args(["--hand", "x.xml", "--out"])
        .arg(tmp.path().join("o"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no .npy files"), "{err}");
}
