//! End-to-end tests of `opendexgrasp annotate` (offline and VLM against a local scripted
//! server) on fixture grasps of a built-in mug with the real Shadow Hand.

use odg_annotate::test_server::{Reply, ScriptedServer};
use odg_data::fixtures::{fixture_records, write_scale_shard};
use odg_data::{HandContext, ObjectContext, read_annotations};
use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_opendexgrasp"))
}

fn temp(name: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("odg-annotate-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&p);
    std::fs::create_dir_all(&p).unwrap();
    p
}

fn scale_dir(name: &str, n: usize) -> PathBuf {
    let hand = HandContext::try_shadow_default().expect("the Shadow Hand: run bash scripts/setup");
    let object =
        ObjectContext::try_new(odg_objects::ObjectPool::builtin().asset("mug/000").unwrap())
            .unwrap();
    let dir = temp(name);
    let records: Vec<_> = fixture_records(&hand, &object, 3)
        .into_iter()
        .take(n)
        .collect();
    write_scale_shard(&dir, &records).unwrap();
    dir
}

fn store(dir: &Path) -> Vec<odg_data::StoredAnnotation> {
    read_annotations(&dir.join("annotations/mug__000.jsonl"))
        .unwrap()
        .0
}

#[test]
fn offline_annotation_is_resumable_and_says_it_is_a_stand_in() {
    let dir = scale_dir("offline", 5);
    let out = bin()
        .args(["annotate", "--in"])
        .arg(&dir)
        .args(["--annotator", "offline", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rep: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let n = rep["annotated"].as_u64().unwrap() as usize;
    assert!(n >= 4, "{rep}");
    let s = store(&dir);
    assert_eq!(s.len(), n);
    assert!(
        s.iter()
            .all(|a| a.record.annotator == "offline-v1" && a.record.instruction_parts.len() == 5)
    );
    let again = bin()
        .args(["annotate", "--in"])
        .arg(&dir)
        .args(["--annotator", "offline"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&again.stdout);
    assert!(
        text.contains("annotated 0 grasp(s)") && text.contains(&format!("{n} already annotated")),
        "{text}"
    );
    let help = bin().args(["annotate", "--help"]).output().unwrap();
    let help = String::from_utf8_lossy(&help.stdout)
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
        .to_lowercase();
    assert!(help.contains("offline stand-in for a vlm"), "{help}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn vlm_annotation_against_a_local_server_retries_and_fills_the_schema() {
    let dir = scale_dir("vlm", 2);
    let valid = serde_json::json!({
        "functional": false,
        "descriptions": [
            "The palm rests flat against the mug body in a support pose.",
            "Only the palm touches the side of the mug body.",
            "An open hand braces the body of the mug from one side.",
            "The mug body leans on the palm with the fingers open.",
            "Palm contact on the body, no finger wraps around the mug.",
        ],
        "instructions": [
            "Slide the mug across the table to the left.",
            "Push the mug closer to the edge of the counter.",
            "Nudge the mug towards the person opposite.",
            "Steady the mug while someone else fills it.",
            "Move the mug out of the way of the laptop.",
        ]
    })
    .to_string();
    let server = ScriptedServer::start(vec![
        Reply::Status(500),
        Reply::Content("not json at all".into()),
        Reply::Content(valid),
    ])
    .unwrap();
    let out = bin()
        .args(["annotate", "--in"])
        .arg(&dir)
        .args([
            "--annotator",
            "vlm",
            "--vlm-base-url",
            &server.base_url,
            "--vlm-model",
            "scripted-vlm",
            "--vlm-backoff-s",
            "0.01",
            "--vlm-view-px",
            "32",
            "--concurrency",
            "1",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    let s = store(&dir);
    assert_eq!(s.len(), 2, "{err}");
    assert_eq!(
        server.requests(),
        2 + 2,
        "one 500 and one malformed answer were retried"
    );
    assert!(
        s.iter().all(|a| a.record.annotator == "vlm:scripted-vlm"
            && a.record.annotation.descriptions.len() == 5)
    );
    assert_eq!(s.iter().map(|a| a.record.attempts).max(), Some(3));
    // A missing model is a clear error, not a silent fallback.
    let bad = bin()
        .args(["annotate", "--in"])
        .arg(&dir)
        .args(["--annotator", "vlm", "--vlm-base-url", &server.base_url])
        .env_remove("OPENDEXGRASP_VLM_MODEL")
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--vlm-model"));
    std::fs::remove_dir_all(&dir).ok();
}
