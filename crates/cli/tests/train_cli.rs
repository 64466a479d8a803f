//! `opendexgrasp train` end to end on a real (tiny) dataset: five fixture grasps of mug/000
//! (hand poses placed against the object by `odg_data::fixtures`, not synthesised), offline
//! annotations, `build_dataset` with 16 px object views, the `tiny` configuration.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn odg(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_opendexgrasp"))
        .args(args)
        .output()
        .expect("run opendexgrasp")
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn build_dataset(dir: &Path) -> PathBuf {
    let minilm = odg_core::paths::minilm_dir();
    assert!(
        minilm.join("model.safetensors").exists(),
        "{} missing: run bash scripts/setup",
        minilm.display()
    );
    let hand = odg_data::HandContext::try_shadow_default()
        .expect("the Shadow Hand: run bash scripts/setup");
    let pool = odg_objects::ObjectPool::builtin();
    let object =
        odg_data::ObjectContext::try_new(pool.asset("mug/000").expect("mug/000")).expect("object");
    let records = odg_data::fixtures::fixture_records(&hand, &object, 5);
    let scale = dir.join("scale");
    odg_data::fixtures::write_scale_shard(&scale, &records).expect("shard");
    let opts = odg_data::AnnotateOptions::new(odg_data::Annotator::Offline(
        odg_annotate::OfflineAnnotator::default(),
    ));
    odg_data::annotate_scale(&scale, &pool, &hand, &opts).expect("annotate");
    let ds = dir.join("dataset");
    let build = odg_data::BuildOptions {
        grasp_view_px: 16,
        object_view_px: 16,
        ..odg_data::BuildOptions::default()
    };
    odg_data::build_dataset(&scale, &ds, &pool, &hand, &build).expect("build");
    ds
}

fn metric_steps(dir: &Path) -> Vec<(u64, String)> {
    std::fs::read_to_string(dir.join("metrics.jsonl"))
        .expect("metrics.jsonl")
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).expect("json line");
            (
                v["step"].as_u64().expect("step"),
                v["stage"].as_str().expect("stage").to_string(),
            )
        })
        .collect()
}

fn weights(dir: &Path) -> std::collections::BTreeMap<String, odg_train::params::HostTensor> {
    odg_train::params::load_safetensors(&dir.join("checkpoint/model.safetensors")).expect("weights")
}

#[test]
fn train_runs_on_a_built_dataset_resumes_exactly_and_refuses_bad_input() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let ds = build_dataset(tmp.path());
    let ds_s = ds.to_str().expect("utf-8 path");
    let a = tmp.path().join("a");
    let b = tmp.path().join("b");
    let (a_s, b_s) = (a.to_str().expect("path"), b.to_str().expect("path"));
    let common = [
        "train", "--scale", ds_s, "--align", ds_s, "--config", "tiny", "--seed", "3",
    ];

    // Uninterrupted: 6 coverage + 2 alignment steps.
    let o = odg(&[&common[..], &["--out", a_s]].concat());
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("step 8 / 8"), "{}", text(&o));
    let steps = metric_steps(&a);
    assert_eq!(
        steps.iter().map(|s| s.0).collect::<Vec<_>>(),
        (1..=8).collect::<Vec<_>>()
    );
    assert_eq!(steps[5].1, "coverage");
    assert_eq!(steps[6].1, "alignment");
    for f in [
        "model.safetensors",
        "model.json",
        "optimizer.safetensors",
        "train_state.json",
    ] {
        assert!(a.join("checkpoint").join(f).exists(), "{f} missing");
    }
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("run.json")).expect("run.json"))
            .expect("json");
    assert!(run["scale"]["examples"].as_u64().expect("examples") >= 5);

    // Interrupted after 3 steps, then resumed: continues from step 3, same final weights.
    let o = odg(&[&common[..], &["--out", b_s, "--stop-after", "3"]].concat());
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(metric_steps(&b).len(), 3);
    let o = odg(&[&common[..], &["--out", b_s, "--resume"]].concat());
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("resuming from step 3 of 8"),
        "{}",
        text(&o)
    );
    assert_eq!(
        metric_steps(&b).iter().map(|s| s.0).collect::<Vec<_>>(),
        (1..=8).collect::<Vec<_>>()
    );
    let (wa, wb) = (weights(&a), weights(&b));
    assert_eq!(wa.len(), wb.len());
    let mut max_diff = 0f32;
    for (k, t) in &wa {
        for (x, y) in t.values.iter().zip(&wb[k].values) {
            max_diff = max_diff.max((x - y).abs());
        }
    }
    assert!(max_diff <= 1e-6, "resumed weights differ by {max_diff}");

    // A second run into a folder with a checkpoint needs --resume.
    let o = odg(&[&common[..], &["--out", a_s]].concat());
    assert!(!o.status.success());
    assert!(text(&o).contains("pass --resume"), "{}", text(&o));
    // Resuming under another configuration is refused.
    let o = odg(&[&common[..], &["--out", a_s, "--resume", "--batch", "3"]].concat());
    assert!(!o.status.success());
    assert!(
        text(&o).contains("cannot resume") && text(&o).contains("training config differs"),
        "{}",
        text(&o)
    );
    // Bad input, named.
    let nowhere = tmp.path().join("nowhere");
    let o = odg(&[
        "train",
        "--scale",
        nowhere.to_str().expect("path"),
        "--config",
        "tiny",
        "--out",
        tmp.path().join("c").to_str().expect("path"),
    ]);
    assert!(!o.status.success());
    assert!(text(&o).contains("no manifest.json"), "{}", text(&o));
    let o = odg(&["train", "--scale", ds_s, "--config", "huge", "--out", a_s]);
    assert!(!o.status.success());
    assert!(
        text(&o).contains("\"huge\"") && text(&o).contains("small, paper, tiny"),
        "{}",
        text(&o)
    );
    let o = odg(&[
        "train",
        "--scale",
        ds_s,
        "--config",
        "tiny",
        "--steps-align",
        "2",
        "--out",
        tmp.path().join("d").to_str().expect("path"),
    ]);
    assert!(!o.status.success());
    assert!(text(&o).contains("needs --align"), "{}", text(&o));
    let o = odg(&[
        "train",
        "--scale",
        ds_s,
        "--config",
        "paper",
        "--out",
        tmp.path().join("e").to_str().expect("path"),
    ]);
    assert!(!o.status.success());
    assert!(text(&o).to_lowercase().contains("qwen"), "{}", text(&o));
}

#[test]
fn ablations_change_their_setting_are_recorded_and_label_the_eval_row() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let ds = build_dataset(tmp.path());
    let ds_s = ds.to_str().expect("utf-8 path");
    let run = |name: &str, ablation: &str| -> (Output, PathBuf) {
        let out = tmp.path().join(name);
        let o = odg(&[
            "train",
            "--scale",
            ds_s,
            "--config",
            "tiny",
            "--steps-scale",
            "1",
            "--seed",
            "5",
            "--ablation",
            ablation,
            "--out",
            out.to_str().expect("path"),
        ]);
        (o, out)
    };
    let json = |p: PathBuf| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(&p).expect("read")).expect("json")
    };

    // reduced-scale:0.5 keeps a seeded half of the coverage examples.
    let (o, r) = run("reduced", "reduced-scale:0.5");
    assert!(o.status.success(), "{}", text(&o));
    let rec = json(r.join("run.json"));
    let (kept, loaded) = (
        rec["ablation"]["coverage_examples_kept"]
            .as_u64()
            .expect("kept"),
        rec["ablation"]["coverage_examples_loaded"]
            .as_u64()
            .expect("loaded"),
    );
    assert!(
        loaded >= 5 && kept == (loaded as f64 * 0.5).round() as u64,
        "{rec}"
    );
    assert_eq!(rec["ablation"]["ablation"], "reduced-scale");
    let label = json(r.join("checkpoint/ablation.json"));
    assert_eq!(
        label["label"], "reduced OpenDex-Scale scale (50% of the examples)",
        "{label}"
    );

    // no-affordance: affordance loss weight and decoder learning rate 0, in the saved configs.
    let (o, n) = run("noaff", "no-affordance");
    assert!(o.status.success(), "{}", text(&o));
    let model = json(n.join("checkpoint/model.json"));
    assert_eq!(model["config"]["loss"]["affordance_weight"], 0.0, "{model}");
    let rec = json(n.join("run.json"));
    assert_eq!(
        rec["config"]["train"]["learning_rates"]["affordance_decoder"], 0.0,
        "{rec}"
    );

    // no-pretrained-text: the text encoder from random weights seeded by the run seed.
    let (o, t) = run("notext", "no-pretrained-text");
    assert!(o.status.success(), "{}", text(&o));
    let model = json(t.join("checkpoint/model.json"));
    assert_eq!(
        model["config"]["encoder"]["text_init"],
        serde_json::json!({"random": {"seed": 5}}),
        "{model}"
    );

    // eval records the checkpoint's ablation and the report labels the row with it.
    let ev = tmp.path().join("eval-noaff");
    let o = odg(&[
        "eval",
        "--model",
        n.join("checkpoint").to_str().expect("path"),
        "--split",
        "nonfunc-unseen",
        "--trials",
        "2",
        "--max-samples",
        "1",
        "--out",
        ev.to_str().expect("path"),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(
        json(ev.join("run.json"))["ablation"],
        "w/o affordance grounding"
    );
    let md = std::fs::read_to_string(ev.join("results.md")).expect("results.md");
    assert!(
        md.contains("| eval-noaff (w/o affordance grounding) | 1 |"),
        "{md}"
    );

    // Bad names and fractions are named.
    for (bad, needle) in [
        ("no-vlm", "unknown ablation \"no-vlm\""),
        ("reduced-scale:2", "outside (0, 1]"),
        ("no-align:0.5", "only reduced-scale"),
    ] {
        let (o, _) = run("bad", bad);
        assert!(!o.status.success(), "{bad}");
        assert!(text(&o).contains(needle), "{bad}: {}", text(&o));
    }
}

#[test]
fn grasp_with_the_default_model_returns_ten_finite_grasps() {
    let model = odg_core::paths::repo_root().join("models/default");
    assert!(
        model.join("model.json").exists() && model.join("model.safetensors").exists(),
        "{} lacks model.json / model.safetensors (the committed default model)",
        model.display()
    );
    let tmp = tempfile::tempdir().expect("tempdir");
    let out = tmp.path().join("g");
    let o = odg(&[
        "grasp",
        "--object",
        "mug/000",
        "--instruction",
        "pour water from the mug",
        "-n",
        "10",
        "--png-px",
        "0",
        "--out",
        out.to_str().expect("path"),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("grasps.json")).expect("json"))
            .expect("parse");
    let grasps = v["grasps"].as_array().expect("grasps");
    assert_eq!(grasps.len(), 10);
    for g in grasps {
        let a = g["action"].as_array().expect("action");
        assert_eq!(a.len(), 31);
        assert!(
            a.iter().all(|x| x.as_f64().is_some_and(f64::is_finite)),
            "{a:?}"
        );
    }
    assert!(
        v["generation"]["model"]
            .as_str()
            .expect("model")
            .ends_with("models/default")
    );
}
