//! End-to-end tests of `opendexgrasp transfer` (needs `bash scripts/setup`).

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_opendexgrasp"))
}

#[test]
fn bad_demonstration_inputs_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let missing = dir.path().join("nope");
    let o = bin()
        .args(["transfer", "--demos"])
        .arg(&missing)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("nope") && err.contains("not a folder"),
        "{err}"
    );

    let demos = dir.path().join("demos");
    std::fs::create_dir_all(&demos).unwrap();
    std::fs::write(
        demos.join("bad.json"),
        r#"{"format":"opendexgrasp-demos/1","demonstrations":[{"object_id":"can/005","pose":{"action":[1,2,3]},"provenance":"teleoperation"}]}"#,
    )
    .unwrap();
    let o = bin()
        .args(["transfer", "--demos"])
        .arg(&demos)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success()
            && err.contains("bad.json")
            && err.contains("demonstrations[0].pose")
            && err.contains("31"),
        "{err}"
    );

    std::fs::write(
        demos.join("bad.json"),
        r#"{"format":"other/1","demonstrations":[]}"#,
    )
    .unwrap();
    let o = bin()
        .args(["transfer", "--demos"])
        .arg(&demos)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("`format`"), "{err}");

    let o = bin()
        .args(["transfer", "demos", "--out"])
        .arg(&out)
        .args(["--pairs", "teapot/huge"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("teapot/huge"), "{err}");

    let o = bin()
        .args(["transfer", "demos", "--out"])
        .arg(&out)
        .args(["--pairs", "can/small", "--init", "sideways"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("sideways") && err.contains("use-part-normal"),
        "{err}"
    );
}

#[test]
fn demos_then_transfer_writes_align_shards_and_resumes() {
    let t0 = std::time::Instant::now();
    let lap = |what: &str| eprintln!("{what}: {:.1} s", t0.elapsed().as_secs_f64());
    let dir = tempfile::tempdir().unwrap();
    let demos = dir.path().join("demos");
    let out = dir.path().join("align");
    // One round of 8 candidates (odg-synth's settings through --synth-config).
    let synth_cfg = dir.path().join("synth.json");
    std::fs::write(
        &synth_cfg,
        r#"{"max_candidates_per_grasp": 8, "batch_size": 8}"#,
    )
    .unwrap();
    let demos_run = |extra: &[&str]| {
        bin()
            .args(["transfer", "demos", "--out"])
            .arg(&demos)
            .args([
                "--pairs",
                "can/small",
                "--per-pair",
                "1",
                "--extra-rounds-when-empty",
                "0",
                "--synth-config",
            ])
            .arg(&synth_cfg)
            .args(extra)
            .output()
            .unwrap()
    };
    let o = demos_run(&["--max-rounds", "1"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // `transfer demos` writes the pair's file and its yield; whether this small run (8
    // candidates) keeps any depends on the synthesis, so the transfer below does not rely on it.
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(demos.join("can__small.json")).unwrap())
            .unwrap();
    let yielded: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(demos.join("can__small.yield.json")).unwrap(),
    )
    .unwrap();
    let curated = file["demonstrations"].as_array().unwrap();
    let small_can_rep = odg_objects::ObjectPool::builtin()
        .category("can")
        .unwrap()
        .pairs[0]
        .representative_id
        .clone();
    assert_eq!(yielded["kept"].as_u64().unwrap() as usize, curated.len());
    assert_eq!(yielded["candidates"], 8);
    assert_eq!(yielded["synth_config"]["max_candidates_per_grasp"], 8);
    assert_eq!(yielded["rounds"], 1);
    // The yield says where the candidates were dropped (each once, at its first filter) and,
    // when none was kept, why.
    let f = &yielded["funnel"];
    let n_of = |k: &str| f[k].as_u64().unwrap_or_else(|| panic!("funnel.{k}: {f}"));
    assert_eq!(n_of("candidates"), 8);
    assert_eq!(n_of("passed_energy"), n_of("depth") + n_of("passed_depth"));
    assert_eq!(
        n_of("passed_depth"),
        n_of("use_part_share") + n_of("simulated")
    );
    assert_eq!(
        n_of("simulated"),
        n_of("sim_error") + n_of("paper") + n_of("six_direction") + n_of("passed_all")
    );
    assert_eq!(
        yielded["kept"].as_u64().unwrap(),
        n_of("passed_all").min(1),
        "{yielded}"
    );
    assert_eq!(yielded["no_demo_reason"].is_string(), curated.is_empty());
    assert!(
        yielded["approach_sites"].as_u64().unwrap() >= 8,
        "{yielded}"
    );
    assert!(
        curated
            .iter()
            .all(|d| d["provenance"] == "curated-synthetic" && d["object_id"] == small_can_rep)
    );
    // A rerun with a second round continues the pair from candidate 8 when it kept none
    // (the same settings otherwise), and skips it when it kept its one; other settings
    // are refused, naming the field.
    let o = demos_run(&["--max-rounds", "2"]);
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let again: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(demos.join("can__small.yield.json")).unwrap(),
    )
    .unwrap();
    if curated.is_empty() {
        assert!(said.contains("(continued:"), "{said}");
        assert_eq!(again["candidates"], 16, "{again}");
        assert_eq!(again["rounds"], 2);
        assert_eq!(again["runs"], 2);
        assert_eq!(again["force_closure_values"].as_array().unwrap().len(), 16);
        let file: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(demos.join("can__small.json")).unwrap())
                .unwrap();
        assert_eq!(
            file["demonstrations"].as_array().unwrap().len() as u64,
            again["kept"].as_u64().unwrap()
        );
    } else {
        assert!(
            said.contains("written earlier (1 of 1 in 1 rounds), skipped"),
            "{said}"
        );
        assert_eq!(again, yielded);
    }
    let o = demos_run(&["--max-rounds", "3", "--seed", "5"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("can__small.json") && err.contains("seed 5 (earlier 0)"),
        "{err}"
    );

    // The transfer runs on an imported file: two hand poses placed against can/005
    // (odg-data's fixtures, labelled as such), through the import format.
    lap("transfer demos");
    let hand = odg_data::HandContext::try_shadow_default()
        .expect("the Shadow Hand: run bash scripts/setup");
    let object = odg_data::ObjectContext::try_new(
        odg_objects::ObjectPool::builtin().asset("can/005").unwrap(),
    )
    .unwrap();
    // Two of odg-data's fixture approaches (−x and +y; flexion 0.45 and 0.35; 2 mm clearance).
    let poses: Vec<serde_json::Value> = [
        (odg_core::math::Vec3::new(-1.0, 0.0, 0.0), 0.0, 0.45),
        (odg_core::math::Vec3::new(0.0, 1.0, 0.0), 0.5, 0.35),
    ]
    .into_iter()
    .map(|(d, roll, flex)| {
        let a = odg_data::fixtures::approach_grasp(&hand, &object, d, roll, flex, 0.002);
        serde_json::json!({"object_id": "can/005", "pose": {"action": a.to_vec()},
            "provenance": "test-fixture"})
    })
    .collect();
    lap("fixture poses");
    let n = poses.len();
    assert!(n >= 1);
    let demos = dir.path().join("imported");
    std::fs::create_dir_all(&demos).unwrap();
    std::fs::write(
        demos.join("can__small.json"),
        serde_json::json!({"format": "opendexgrasp-demos/1", "demonstrations": poses}).to_string(),
    )
    .unwrap();
    let cfg = dir.path().join("cfg.json");
    // Small settings (what is asserted is the bookkeeping, not the reconstruction quality):
    // a narrower DeepSDF on fewer samples for fewer steps, a coarser reconstruction check,
    // a shorter refinement; still Tink's 10 interpolation steps.
    std::fs::write(
        &cfg,
        r#"{"samples": {"count": 2000}, "deepsdf": {"steps": 120, "batch": 1024, "hidden": 64, "layers": 3},
            "reconstruction_cell_m": 0.008, "chamfer_points": 400, "refine": {"iterations": 60}}"#,
    )
    .unwrap();
    let run = || {
        bin()
            .args(["transfer", "--demos"])
            .arg(&demos)
            .arg("--out")
            .arg(&out)
            .args(["--pairs", "can/small", "--max-targets", "1", "--config"])
            .arg(&cfg)
            .output()
            .unwrap()
    };
    let o = run();
    lap("transfer");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("align_manifest.json")).unwrap())
            .unwrap();
    assert_eq!(m["demonstrations"].as_u64().unwrap() as usize, n);
    assert_eq!(m["transfer_attempts"].as_u64().unwrap() as usize, n);
    assert!(
        out.join("demo").join("can__005.parquet").exists()
            || std::fs::read_dir(out.join("demo")).unwrap().any(|e| e
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "parquet"))
    );
    assert!(out.join("pairs").join("can__small.json").exists());
    // Every row says its source: `demo` in demo/, `transfer` in transfer/.
    for (sub, source) in [
        ("demo", odg_synth::shard::GraspSource::Demo),
        ("transfer", odg_synth::shard::GraspSource::Transfer),
    ] {
        for e in std::fs::read_dir(out.join(sub)).into_iter().flatten() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "parquet") {
                let rows = odg_synth::shard::read_parquet(&p).unwrap();
                assert!(
                    rows.iter().all(|r| r.source == Some(source)),
                    "{}",
                    p.display()
                );
            }
        }
    }
    // The pair's decoder and latents are saved (safetensors + JSON).
    let dec = out.join("decoders");
    assert!(dec.join("can__small.safetensors").is_file());
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dec.join("can__small.json")).unwrap())
            .unwrap();
    assert_eq!(meta["format"], "opendexgrasp-deepsdf/1");
    assert!(meta["instance_ids"].as_array().unwrap().len() >= 2);
    let report = |out: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(
            &std::fs::read_to_string(out.join("pairs").join("can__small.json")).unwrap(),
        )
        .unwrap()
    };
    let first = report(&out);
    assert_eq!(first["deepsdf_reused"], false);

    // `dataset stats` on the Align folder: the demonstrations / attempts / successes / ratio
    // of the manifest, in total and per pair.
    let o = bin().args(["dataset", "stats"]).arg(&out).output().unwrap();
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let kept = m["transfer_successes"].as_u64().unwrap();
    assert!(table.contains("transfer ratio"), "{table}");
    assert!(
        table.contains(&format!("| can/small | {n} | 1 | {n} | {kept} |")),
        "{table}"
    );
    assert!(
        table.contains(&format!("{:.3}", m["transfer_ratio"].as_f64().unwrap())),
        "{table}"
    );
    let o = bin()
        .args(["dataset", "stats", "--json"])
        .arg(&out)
        .output()
        .unwrap();
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["align"]["demonstrations"].as_u64().unwrap() as usize, n);
    assert_eq!(j["align"]["transfer_successes"], m["transfer_successes"]);
    assert_eq!(j["align"]["per_pair"][0]["pair"], "can/small");
    assert_eq!(
        j["align"]["per_pair"][0]["transfer_attempts"]
            .as_u64()
            .unwrap() as usize,
        n
    );
    let o = bin()
        .args(["dataset", "stats"])
        .arg(dir.path().join("nowhere"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("nowhere"), "{err}");

    let o = run();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success() && stdout.contains("skipped"),
        "rerun did not resume: {stdout}"
    );

    // A run killed after training (pair report not yet written) reuses the saved decoder and
    // the finished target, and reaches the same counts.
    std::fs::remove_file(out.join("pairs").join("can__small.json")).unwrap();
    let o = run();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    lap("reruns");
    let again = report(&out);
    assert_eq!(again["deepsdf_reused"], true);
    assert_eq!(again["transfer_successes"], first["transfer_successes"]);
    assert_eq!(again["chamfer_m"], first["chamfer_m"]);
    assert!(again["demo_digest"].is_string(), "{again}");

    // Other demonstrations for a finished pair (here: the first pose only) are transferred
    // again, not skipped, and its finished target is redone.
    std::fs::write(
        demos.join("can__small.json"),
        serde_json::json!({"format": "opendexgrasp-demos/1", "demonstrations": [poses[0]]})
            .to_string(),
    )
    .unwrap();
    let o = run();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        stdout
            .contains("can__small: finished earlier with other demonstrations; transferring again"),
        "{stdout}"
    );
    let changed = report(&out);
    assert_eq!(changed["demonstrations"], 1);
    assert_eq!(changed["transfer_attempts"], 1);
    assert_ne!(changed["demo_digest"], again["demo_digest"]);
}

#[test]
fn a_demos_run_killed_mid_pair_resumes_from_its_checkpoint_and_ends_as_one_unkilled_run() {
    let dir = tempfile::tempdir().unwrap();
    // Rounds of 10 short candidates (few iterations): what is compared is the bookkeeping.
    let synth_cfg = dir.path().join("synth.json");
    std::fs::write(
        &synth_cfg,
        r#"{"max_candidates_per_grasp": 1, "batch_size": 4, "optimizer": {"iterations": 60}}"#,
    )
    .unwrap();
    let demos_run = |out: &std::path::Path| {
        let mut c = bin();
        c.args(["transfer", "demos", "--out"])
            .arg(out)
            .args([
                "--pairs",
                "can/small",
                "--per-pair",
                "10",
                "--max-rounds",
                "6",
            ])
            .args([
                "--extra-rounds-when-empty",
                "0",
                "--checkpoint-every-rounds",
                "1",
            ])
            .arg("--synth-config")
            .arg(&synth_cfg);
        c
    };
    let straight = dir.path().join("straight");
    let o = demos_run(&straight).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    // Killed (SIGKILL) once a checkpoint after round 2 is on disk.
    let killed = dir.path().join("killed");
    let yield_path = killed.join("can__small.yield.json");
    let mut child = demos_run(&killed)
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let checkpoint = loop {
        let y: Option<serde_json::Value> = std::fs::read_to_string(&yield_path)
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok());
        if let Some(y) = y.filter(|y| y["rounds"].as_u64() >= Some(2)) {
            break y;
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before a checkpoint after round 2 was seen"
        );
        std::thread::sleep(std::time::Duration::from_millis(10));
    };
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(checkpoint["in_progress"], true, "{checkpoint}");
    let at = checkpoint["rounds"].as_u64().unwrap();
    assert!(at < 6, "killed after the last round: {checkpoint}");

    // The rerun resumes from the checkpoint (or one written after it, before the kill landed).
    let o = demos_run(&killed).output().unwrap();
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        said.contains("resumed from the checkpoint at round"),
        "{said}"
    );
    let read = |p: std::path::PathBuf| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    let mut resumed = read(yield_path.clone());
    let mut unkilled = read(straight.join("can__small.yield.json"));
    assert_eq!(resumed["in_progress"], false);
    assert!(resumed["runs"].as_u64() >= Some(2), "{resumed}");
    for y in [&mut resumed, &mut unkilled] {
        let y = y.as_object_mut().unwrap();
        y.remove("seconds");
        y.remove("runs");
    }
    assert_eq!(resumed, unkilled);
    assert_eq!(resumed["candidates"], 60);
    assert_eq!(
        read(killed.join("can__small.json")),
        read(straight.join("can__small.json"))
    );
}
