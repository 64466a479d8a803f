//! End-to-end test of `opendexgrasp baseline train --method dgn2` and `baseline sample` on a
//! small dataset built from fixture grasps (offline annotation, real dataset build).

use std::path::{Path, PathBuf};
use std::process::Command;

use odg_data::fixtures::{fixture_records, write_scale_shard};
use odg_data::{HandContext, ObjectContext};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_opendexgrasp"))
}

fn temp(name: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("odg-baseline-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&p);
    std::fs::create_dir_all(&p).unwrap();
    p
}

fn ok(out: &std::process::Output) -> String {
    assert!(
        out.status.success(),
        "stdout: {}\nstderr: {}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn failure(out: &std::process::Output) -> String {
    assert!(!out.status.success(), "expected a failure");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn build_dataset(root: &Path) -> PathBuf {
    let hand = HandContext::try_shadow_default().expect("the Shadow Hand: run bash scripts/setup");
    let object =
        ObjectContext::try_new(odg_objects::ObjectPool::builtin().asset("mug/000").unwrap())
            .unwrap();
    let scale = root.join("scale");
    std::fs::create_dir_all(&scale).unwrap();
    write_scale_shard(&scale, &fixture_records(&hand, &object, 2)).unwrap();
    ok(&bin()
        .args(["annotate", "--in"])
        .arg(&scale)
        .args(["--annotator", "offline"])
        .output()
        .unwrap());
    let ds = root.join("ds");
    ok(&bin()
        .args(["dataset", "build", "--scale"])
        .arg(&scale)
        .arg("--out")
        .arg(&ds)
        .args(["--grasp-view-px", "32", "--object-view-px", "32"])
        .output()
        .unwrap());
    ds
}

#[test]
fn dgn2_trains_on_a_dataset_resumes_and_samples_grasps() {
    let root = temp("run");
    let ds = build_dataset(&root);
    // The tiny network on the dataset's 2048 points keeps the test fast.
    let config = root.join("dgn2.json");
    let mut c = odg_baselines::dexgraspnet2::Dgn2Config::tiny_for_tests();
    c.num_points = 2048;
    std::fs::write(&config, serde_json::to_string(&c).unwrap()).unwrap();
    let out = root.join("out");
    let train = |extra: &[&str]| {
        bin()
            .args(["baseline", "train", "--method", "dgn2", "--scale"])
            .arg(&ds)
            .arg("--out")
            .arg(&out)
            .arg("--config")
            .arg(&config)
            .args(["--steps", "3", "--batch-size", "2", "--seed", "1"])
            .args(extra)
            .output()
            .unwrap()
    };
    let text = ok(&train(&[]));
    assert!(text.contains("step 3: loss"), "{text}");
    let ckpt = out.join("checkpoint");
    for f in [
        "model.safetensors",
        "dgn2.json",
        "optimizer.safetensors",
        "train_state.json",
    ] {
        assert!(ckpt.join(f).is_file(), "{f} missing in {}", ckpt.display());
    }
    let metrics = std::fs::read_to_string(out.join("metrics.jsonl")).unwrap();
    assert_eq!(metrics.lines().count(), 3, "{metrics}");
    // A resume of a finished run has nothing left to do and keeps the metrics.
    let text = ok(&train(&["--resume"]));
    assert!(text.contains("nothing left to train"), "{text}");
    assert_eq!(
        std::fs::read_to_string(out.join("metrics.jsonl")).unwrap(),
        metrics
    );

    let grasps = root.join("grasps.json");
    let sample = |seed: &str| {
        bin()
            .args(["baseline", "sample", "--method", "dgn2", "--model"])
            .arg(&ckpt)
            .args([
                "--object",
                "mug/000",
                "--instruction",
                "hold the mug by its handle",
            ])
            .args(["-n", "3", "--seed", seed, "--out"])
            .arg(&grasps)
            .output()
            .unwrap()
    };
    ok(&sample("7"));
    let (_, parsed) = odg_core::grasp_file::GraspFile::read(&grasps).unwrap();
    assert_eq!(parsed.len(), 3);
    let first = std::fs::read_to_string(&grasps).unwrap();
    ok(&sample("7"));
    assert_eq!(
        std::fs::read_to_string(&grasps).unwrap(),
        first,
        "same seed, same file"
    );
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn bad_baseline_input_is_named() {
    let root = temp("bad");
    let e = failure(
        &bin()
            .args(["baseline", "train", "--method", "cvae", "--scale"])
            .arg(&root)
            .arg("--out")
            .arg(root.join("o"))
            .output()
            .unwrap(),
    );
    assert!(e.contains("--method \"cvae\"") && e.contains("dgn2"), "{e}");
    let e = failure(
        &bin()
            .args(["baseline", "train", "--method", "dgn2", "--scale"])
            .arg(&root)
            .arg("--out")
            .arg(root.join("o"))
            .output()
            .unwrap(),
    );
    assert!(e.contains("--scale") && e.contains("manifest.json"), "{e}");
    let e = failure(
        &bin()
            .args(["baseline", "sample", "--method", "dgn2", "--model"])
            .arg(&root)
            .args(["--object", "mug/000", "--instruction", "pour", "--out"])
            .arg(root.join("g.json"))
            .output()
            .unwrap(),
    );
    assert!(e.contains("dgn2.json"), "{e}");
    let _ = std::fs::remove_dir_all(&root);
}
