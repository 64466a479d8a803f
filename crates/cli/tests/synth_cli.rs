//! End-to-end tests of `opendexgrasp synth`: a real run on a pool object with the Shadow Hand
//! and MuJoCo, a kill in the middle of a run and its resumption, and bad input.
//! Needs `bash scripts/setup` (the Shadow Hand MJCF and libmujoco).

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_opendexgrasp");

fn require_deps() {
    let mjcf = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../.deps/gymnasium_robotics/assets/hand/reach.xml");
    assert!(
        mjcf.is_file(),
        "the Shadow Hand MJCF is missing at {}: run bash scripts/setup",
        mjcf.display()
    );
}

/// A fresh scratch folder for one test (removed first if a previous run left it).
fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("odg-synth-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn synth(args: &[&str]) -> std::process::Output {
    Command::new(BIN)
        .arg("synth")
        .args(args)
        .output()
        .expect("run opendexgrasp")
}

fn summaries(dir: &Path) -> Vec<serde_json::Value> {
    let mut v: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().ends_with(".summary.json"))
        .collect();
    v.sort();
    v.iter()
        .map(|p| serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap())
        .collect()
}

/// Objects the tests synthesise on: simple convex-ish shapes of the pool.
const SIMPLE: &str = "ball/000";

#[test]
fn synthesised_grasp_on_a_simple_object_passes_simulation() {
    require_deps();
    let dir = scratch("one");
    let out = dir.to_str().unwrap();
    // Keep on the paper's protocol alone (the six-direction result is still recorded), at most
    // 32 candidates for the one grasp asked for, in rounds of 8 (a round of the default 32 at
    // 800 iterations is most of the test's time; ball/000 keeps about a third of them).
    let cfg = dir.join("synth.json");
    std::fs::write(
        &cfg,
        r#"{"filters": {"require_six_direction_success": false}, "max_candidates_per_grasp": 32, "batch_size": 8}"#,
    )
    .unwrap();
    let o = synth(&[
        "--objects",
        SIMPLE,
        "--per-object",
        "1",
        "--seed",
        "1",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        out,
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "synth failed: {stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let s = &summaries(&dir)[0];
    assert_eq!(s["object_id"], SIMPLE);
    let kept = s["kept"].as_u64().unwrap();
    assert!(kept >= 1, "no grasp kept on {SIMPLE}: {s}");
    assert!(s["candidates"].as_u64().unwrap() >= kept);
    // The report reads the shard back through Parquet and checks the row count against the
    // summary; every kept grasp passed the paper's protocol and the depth filter.
    let json = dir.join("report.json");
    let o = synth(&["report", "--out", out, "--json", json.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(r["total"]["kept"].as_u64().unwrap(), kept);
    assert_eq!(r["total"]["paper_success_rate"].as_f64().unwrap(), 1.0);
    assert!(
        r["total"]["max_penetration_depth_m"].as_f64().unwrap() < 0.002,
        "{r}"
    );

    // `synth merge`: a run with other settings (one candidate of one iteration) keeps nothing
    // on the object; merging fills it from this run and records where it came from.
    let empty_dir = scratch("one-empty");
    let empty = empty_dir.to_str().unwrap();
    let o = synth(&[
        "--objects",
        SIMPLE,
        "--per-object",
        "1",
        "--iterations",
        "1",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        empty,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        summaries(&empty_dir)[0]["kept"],
        0,
        "one iteration keeps nothing"
    );
    let o = synth(&["merge", "--from", out, "--into", empty]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        stdout.contains(&format!("merged {SIMPLE}: {kept} grasps")),
        "{stdout}"
    );
    assert_eq!(summaries(&empty_dir)[0]["kept"].as_u64().unwrap(), kept);
    let log: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(empty_dir.join("merged.json")).unwrap())
            .unwrap();
    assert_eq!(log["objects"][0]["object_id"], SIMPLE);
    assert_eq!(log["objects"][0]["run"]["seed"], 1);
    assert_eq!(log["objects"][0]["replaced"]["kept"], 0);
    let o = synth(&["report", "--out", empty]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains(&format!("merged from another run: {SIMPLE}")),
        "{stdout}"
    );
    // Merging back would replace grasps of that run's own: refused, naming the object.
    let o = synth(&["merge", "--from", empty, "--into", out, "--objects", SIMPLE]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && stderr.contains("grasps of its own run"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&empty_dir);
}

#[test]
fn a_killed_run_resumes_without_duplicates_or_truncated_shards() {
    require_deps();
    let dir = scratch("kill");
    let out = dir.to_str().unwrap();
    let objects = ["ball/000", "ball/001", "egg/000", "lemon/000"];
    let args = |extra: &[&str]| {
        let mut a = vec!["synth", "--objects"];
        a.extend(objects);
        a.extend([
            "--per-object",
            "1",
            "--iterations",
            "150",
            "--seed",
            "9",
            "--out",
            out,
        ]);
        a.extend(extra);
        a.into_iter().map(String::from).collect::<Vec<_>>()
    };
    let mut child = Command::new(BIN)
        .args(args(&[]))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Kill it as soon as the first object is finished (mid-way through the list).
    let start = Instant::now();
    while summaries(&dir).is_empty() {
        assert!(
            start.elapsed() < Duration::from_secs(600),
            "no object finished in 10 minutes"
        );
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended before it could be killed: {status}");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let finished_before = summaries(&dir).len();
    assert!(
        finished_before < objects.len(),
        "the kill came after the run ended"
    );
    // Every finished object has a complete shard; anything else is at most a .part file.
    let o = Command::new(BIN).args(args(&[])).output().unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "rerun failed: {stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        stdout.contains(&format!("{finished_before} already finished")),
        "the rerun did not skip the finished objects: {stdout}"
    );
    let s = summaries(&dir);
    assert_eq!(s.len(), objects.len(), "one summary per object");
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        !names.iter().any(|n| n.ends_with(".part")),
        "leftover partial files: {names:?}"
    );
    assert_eq!(
        names.iter().filter(|n| n.ends_with(".parquet")).count(),
        objects.len(),
        "{names:?}"
    );
    // Every row of a synthesis shard says its source is OpenDex-Scale.
    for n in names.iter().filter(|n| n.ends_with(".parquet")) {
        let rows = odg_synth::shard::read_parquet(&dir.join(n)).unwrap();
        assert!(
            rows.iter()
                .all(|r| r.source == Some(odg_synth::shard::GraspSource::Scale)),
            "{n}"
        );
    }
    // The report re-reads every shard: a truncated shard or a row-count mismatch fails it.
    let o = synth(&["report", "--out", out]);
    assert!(
        o.status.success(),
        "report failed on the resumed folder: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    // A rerun with another seed into the same folder is refused (no mixing of runs).
    let o = Command::new(BIN)
        .args(
            args(&[])
                .into_iter()
                .map(|a| if a == "9" { "10".to_string() } else { a }),
        )
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("seed 9"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn bad_input_is_named() {
    let dir = scratch("bad");
    let out = dir.to_str().unwrap();
    let o = synth(&["--objects", "nosuch/001", "--out", out]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("nosuch/001"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let o = synth(&["--objects", "all", "--shard", "2/2", "--out", out]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("--shard"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let o = synth(&["--objects", "all", "--per-object", "0", "--out", out]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("--per-object"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let cfg = dir.join("c.json");
    std::fs::write(&cfg, r#"{"optimizer": {"iterations": 10, "bogus": 1}}"#).unwrap();
    let o = synth(&[
        "--objects",
        "ball/000",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        out,
    ]);
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("c.json") && e.contains("bogus"), "{e}");
}

/// A run split over machines (`--shard i/n`, as a Slurm array or a Kubernetes Indexed Job runs
/// it, docs/SYNTH.md) and merged by copying the shard folders together gives the same grasps
/// and summaries as one run, and the merged folder seals and reports.
#[test]
fn two_shards_merged_by_file_equal_one_run() {
    require_deps();
    let dir = scratch("shards");
    let objects = ["ball/000", "egg/000"];
    let run = |out: &Path, shard: &str| {
        let mut a = vec!["--objects"];
        a.extend(objects);
        a.extend([
            "--per-object",
            "1",
            "--iterations",
            "150",
            "--seed",
            "9",
            "--shard",
            shard,
            "--out",
            out.to_str().unwrap(),
        ]);
        let o = synth(&a);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    let (a, b, whole) = (dir.join("a"), dir.join("b"), dir.join("whole"));
    run(&a, "0/2");
    run(&b, "1/2");
    run(&whole, "0/1");
    assert_eq!(
        std::fs::read(a.join("run.json")).unwrap(),
        std::fs::read(b.join("run.json")).unwrap(),
        "the shards of one run record the same settings"
    );
    // The merge: every object file of b into a (run.json is the same).
    for entry in std::fs::read_dir(&b).unwrap() {
        let p = entry.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        if name != "run.json" {
            assert!(!a.join(&name).exists(), "{name} is in both shards");
            std::fs::copy(&p, a.join(&name)).unwrap();
        }
    }
    let names = |d: &Path| {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    assert_eq!(names(&a), names(&whole));
    // Summaries equal but for wall times; shards equal row for row.
    let timeless = |mut s: serde_json::Value| {
        s.as_object_mut().unwrap().remove("seconds");
        s.as_object_mut().unwrap().remove("stage_seconds");
        s
    };
    let (sa, sw) = (summaries(&a), summaries(&whole));
    assert_eq!(sa.len(), 2);
    for (x, y) in sa.into_iter().zip(sw) {
        assert_eq!(timeless(x), timeless(y));
    }
    for id in objects {
        let (pa, pw) = (
            odg_synth::shard::object_paths(&a, id).0,
            odg_synth::shard::object_paths(&whole, id).0,
        );
        assert_eq!(
            odg_synth::shard::read_parquet(&pa).unwrap(),
            odg_synth::shard::read_parquet(&pw).unwrap(),
            "{id}"
        );
    }
    let o = synth(&["seal", "--out", a.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = synth(&["report", "--out", a.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}
