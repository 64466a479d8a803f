//! End-to-end test of `opendexgrasp pipeline` (the README's main job) at its tiny scale
//! (needs `bash scripts/setup`).

use std::path::Path;
use std::process::Command;

fn pipeline(out: &Path, seed: &str) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_opendexgrasp"))
        .args(["pipeline", "--scale", "tiny", "--seed", seed, "--out"])
        .arg(out)
        .output()
        .unwrap()
}

const STAGES: [&str; 8] = [
    "objects",
    "synthesis",
    "annotation",
    "align",
    "dataset",
    "training",
    "grasps",
    "evaluation",
];

fn files_under(dir: &Path, ext: &str) -> usize {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return 0;
    };
    rd.filter_map(|e| e.ok().map(|e| e.path()))
        .map(|p| {
            if p.is_dir() {
                files_under(&p, ext)
            } else {
                p.extension().is_some_and(|x| x == ext) as usize
            }
        })
        .sum()
}

#[test]
fn the_tiny_pipeline_runs_every_stage_reports_them_and_a_rerun_skips_them() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("pipeline");
    let t = std::time::Instant::now();
    let o = pipeline(&out, "0");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    eprintln!("tiny pipeline: {:.1} s", t.elapsed().as_secs_f64());

    // Every stage left its record with a one-line result, and the report lists them all.
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    for stage in STAGES {
        let record: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join("stages").join(format!("{stage}.json"))).unwrap(),
        )
        .unwrap();
        assert_eq!(record["stage"], stage);
        assert!(record["seconds"].as_f64().unwrap() >= 0.0, "{record}");
        let summary = record["summary"].as_str().unwrap();
        assert!(!summary.is_empty(), "{record}");
        // (The report's table writes `|` as `/`.)
        assert!(
            report.contains(&summary.replace('|', "/")),
            "{stage}'s summary missing from report.md"
        );
    }
    // The stand-ins are named in the report.
    assert!(report.contains("offline stand-in"), "{report}");
    assert!(report.contains("curated synthetic"), "{report}");
    // What the stages made: synthesised and annotated shards, a checkpoint, grasp files with
    // their renders, evaluation results.
    assert!(files_under(&out.join("scale"), "parquet") >= 1);
    assert!(
        out.join("train/checkpoint").is_dir(),
        "no checkpoint under {}",
        out.display()
    );
    assert!(
        files_under(&out.join("grasps"), "png") >= 1,
        "no grasp render"
    );
    assert!(
        files_under(&out.join("grasps"), "json") >= 1,
        "no grasp file"
    );
    assert!(
        files_under(&out.join("eval"), "jsonl") >= 1,
        "no evaluation results"
    );

    // A rerun skips every finished stage and writes the same report.
    let o = pipeline(&out, "0");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    for stage in STAGES {
        assert!(
            err.contains(&format!("[pipeline] {stage}: done before")),
            "{stage} not skipped: {err}"
        );
    }
    assert_eq!(
        std::fs::read_to_string(out.join("report.md")).unwrap(),
        report
    );

    // Another seed into the same folder is refused, naming what the folder was made with.
    let o = pipeline(&out, "1");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(err.contains("made with --seed 0 --scale tiny"), "{err}");
}
