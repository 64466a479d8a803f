//! `opendexgrasp pipeline`: the README's main command. Every stage of the system, real and at
//! small size, on the built-in pool, into one folder with `report.md` and PNGs:
//!
//! objects → OpenDex-Scale synthesis (optimisation + MuJoCo validation) → offline annotation
//! (the stand-in for a VLM) → OpenDex-Align (curated demonstrations + DeepSDF transfer on one
//! category-size pair) → dataset build (Scale and Align) → C2A training (coverage, then
//! alignment) → grasps for a few instructions on a seen and an unseen object → a short
//! evaluation → `report.md`.
//!
//! Each stage calls the stage's library (annotation, dataset build, training) or, where the
//! stage's orchestration lives in its CLI module (synthesis, transfer, grasp, evaluation), that
//! module's `run` with parsed flags. A finished stage leaves `stages/<name>.json` (its wall
//! time and what it produced); a rerun skips finished stages, and the stages themselves resume
//! their own partial work.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::Parser;
use serde::{Deserialize, Serialize};

/// Flags of `pipeline`.
#[derive(clap::Args, Debug)]
#[command(
    long_about = "Run the whole system at small size on the built-in object pool and \
    write OUT/report.md with PNGs: objects, OpenDex-Scale synthesis (energy optimisation and \
    MuJoCo validation under the paper's protocol), offline annotation (a deterministic \
    rule-based STAND-IN for the paper's VLM annotator), OpenDex-Align (curated synthetic \
    demonstrations and DeepSDF transfer on one category-size pair), dataset build, C2A training \
    (coverage then alignment, the small model), grasps for a few instructions on a seen and an \
    unseen object, and a short evaluation (odg-eval on a couple of test samples). Stages that \
    finished (OUT/stages/<stage>.json) are skipped on a rerun; a rerun with another --seed or \
    --scale into the same folder is refused.\n\n\
    --scale small: 251 s on 2 idle cores (dev-profile binary, measured 2026-12-14; \
    docs/BENCHMARKS.md, pipeline). --scale tiny: one object, one grasp, a tiny model (a smoke run; its model is \
    not useful)."
)]
pub struct Args {
    /// Output folder.
    #[arg(long, default_value = "out/pipeline")]
    pub out: PathBuf,
    /// Seed of every stage.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// `small` (the main command) or `tiny` (a smoke run).
    #[arg(long, default_value = "small")]
    pub scale: String,
}

/// Sizes of one pipeline scale.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PipelineScale {
    /// Name (`small`, `tiny`).
    pub name: String,
    /// Seen (train-split) pool objects synthesised for OpenDex-Scale.
    pub synth_objects: Vec<String>,
    /// Kept grasps wanted per object.
    pub grasps_per_object: usize,
    /// Optimiser iterations per candidate (None: the synthesis default, 400).
    pub synth_iterations: Option<usize>,
    /// The Align pair (`category/size`).
    pub align_pair: String,
    /// Curated demonstrations wanted for the pair.
    pub demos_per_pair: usize,
    /// Transfer targets of the pair.
    pub transfer_targets: usize,
    /// `train --config` preset.
    pub train_config: String,
    /// Coverage steps.
    pub coverage_steps: u64,
    /// Alignment steps.
    pub alignment_steps: u64,
    /// Batch size.
    pub batch: usize,
    /// Objects and instructions for `grasp`: (object, seen?, instruction).
    pub grasp_queries: Vec<(String, bool, String)>,
    /// Grasps per query.
    pub grasps_per_query: usize,
    /// Evaluation samples and trials per sample.
    pub eval_samples: usize,
    /// Grasps per evaluation sample.
    pub eval_trials: usize,
}

impl PipelineScale {
    /// A named scale.
    pub fn named(name: &str) -> Result<PipelineScale> {
        let queries = |obj_seen: &str, obj_unseen: &str| {
            vec![
                (
                    obj_seen.to_string(),
                    true,
                    "pour water from the mug".to_string(),
                ),
                (
                    obj_seen.to_string(),
                    true,
                    "hold the mug by its handle".to_string(),
                ),
                (
                    obj_unseen.to_string(),
                    false,
                    "drink from the cup".to_string(),
                ),
                (
                    obj_unseen.to_string(),
                    false,
                    "hand over the cup".to_string(),
                ),
            ]
        };
        Ok(match name {
            "small" => PipelineScale {
                name: name.into(),
                synth_objects: ["mug/000", "ball/000", "lemon/000", "egg/000"]
                    .map(String::from)
                    .to_vec(),
                grasps_per_object: 3,
                synth_iterations: None,
                align_pair: "can/small".into(),
                demos_per_pair: 3,
                transfer_targets: 2,
                train_config: "small".into(),
                coverage_steps: 200,
                alignment_steps: 50,
                batch: 4,
                grasp_queries: queries("mug/000", "cup/000"),
                grasps_per_query: 4,
                eval_samples: 2,
                eval_trials: 2,
            },
            "tiny" => PipelineScale {
                name: name.into(),
                synth_objects: vec!["ball/000".into()],
                grasps_per_object: 1,
                synth_iterations: Some(150),
                align_pair: "can/small".into(),
                demos_per_pair: 1,
                transfer_targets: 1,
                train_config: "tiny".into(),
                coverage_steps: 6,
                alignment_steps: 2,
                batch: 2,
                grasp_queries: queries("mug/000", "cup/000")[1..3].to_vec(),
                grasps_per_query: 2,
                eval_samples: 1,
                eval_trials: 1,
            },
            other => bail!("--scale {other:?}: expected small or tiny"),
        })
    }
}

/// `OUT/pipeline.json`: what the folder was made with (a rerun must match).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct PipelineRecord {
    format: String,
    seed: u64,
    scale: PipelineScale,
}

/// `OUT/stages/<name>.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct StageRecord {
    stage: String,
    seconds: f64,
    /// One-line result for the report.
    summary: String,
}

/// Parses `argv` (without the program name) into the flags of a CLI module.
macro_rules! flags {
    ($ty:ty, $argv:expr) => {{
        #[derive(clap::Parser)]
        #[command(no_binary_name = true)]
        struct Wrapped {
            #[command(flatten)]
            inner: $ty,
        }
        let argv: Vec<String> = $argv;
        Wrapped::try_parse_from(&argv)
            .map(|w| w.inner)
            .with_context(|| format!("internal flags {argv:?}"))
    }};
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

struct Runner {
    out: PathBuf,
    stages: Vec<StageRecord>,
}

impl Runner {
    /// Runs `f` unless the stage finished before; records its wall time and summary.
    fn stage(&mut self, name: &str, f: impl FnOnce() -> Result<String>) -> Result<()> {
        let marker = self.out.join("stages").join(format!("{name}.json"));
        if let Ok(text) = std::fs::read_to_string(&marker) {
            if let Ok(r) = serde_json::from_str::<StageRecord>(&text) {
                eprintln!(
                    "[pipeline] {name}: done before ({:.1} s), skipped",
                    r.seconds
                );
                self.stages.push(r);
                return Ok(());
            }
        }
        eprintln!("[pipeline] {name} ...");
        let started = Instant::now();
        let summary = f().with_context(|| format!("pipeline stage {name}"))?;
        let r = StageRecord {
            stage: name.into(),
            seconds: started.elapsed().as_secs_f64(),
            summary,
        };
        eprintln!("[pipeline] {name}: {:.1} s — {}", r.seconds, r.summary);
        std::fs::create_dir_all(marker.parent().expect("stages dir"))?;
        std::fs::write(&marker, serde_json::to_string_pretty(&r)?)
            .with_context(|| format!("writing {}", marker.display()))?;
        self.stages.push(r);
        Ok(())
    }
}

fn query_dir(out: &Path, i: usize, object: &str) -> PathBuf {
    out.join("grasps")
        .join(format!("{i}_{}", object.replace('/', "_")))
}

/// Runs `pipeline`.
pub fn run(a: Args) -> Result<()> {
    let scale = PipelineScale::named(&a.scale)?;
    let out = a.out.clone();
    std::fs::create_dir_all(&out).with_context(|| format!("creating --out {}", out.display()))?;
    let record = PipelineRecord {
        format: "opendexgrasp-pipeline-v1".into(),
        seed: a.seed,
        scale: scale.clone(),
    };
    let record_path = out.join("pipeline.json");
    if let Ok(text) = std::fs::read_to_string(&record_path) {
        let old: PipelineRecord = serde_json::from_str(&text).with_context(|| {
            format!(
                "{}: not a pipeline record; use another --out",
                record_path.display()
            )
        })?;
        if old != record {
            bail!(
                "{} was made with --seed {} --scale {}; rerun with those, or choose another --out",
                out.display(),
                old.seed,
                old.scale.name
            );
        }
    } else {
        std::fs::write(&record_path, serde_json::to_string_pretty(&record)?)
            .with_context(|| format!("writing {}", record_path.display()))?;
    }
    let seed = a.seed.to_string();
    let scale_dir = out.join("scale");
    let align_dir = out.join("align");
    let ds_scale = out.join("dataset/scale");
    let ds_align = out.join("dataset/align");
    let train_dir = out.join("train");
    let eval_dir = out.join("eval");
    let mut r = Runner {
        out: out.clone(),
        stages: vec![],
    };

    r.stage("objects", || {
        let pool = odg_objects::ObjectPool::builtin();
        let dir = out.join("objects");
        std::fs::create_dir_all(&dir)?;
        let mut lines = vec![];
        let mut ids = scale.synth_objects.clone();
        ids.extend(scale.grasp_queries.iter().map(|q| q.0.clone()));
        ids.sort();
        ids.dedup();
        for id in &ids {
            let asset = pool
                .asset(id)
                .with_context(|| format!("pool object {id}"))?;
            let split = asset.split;
            let views = odg_data::ObjectContext::try_new(asset)
                .with_context(|| format!("object {id}"))?
                .object_views(&odg_render::RenderConfig::with_size(192))?;
            let png = dir.join(format!("{}.png", id.replace('/', "_")));
            views[0]
                .save_png(&png)
                .map_err(|e| anyhow::anyhow!("{}: {e}", png.display()))?;
            let split = split
                .map(|x| x.as_str().to_string())
                .unwrap_or_else(|| "?".into());
            lines.push(format!("{id} ({split})"));
        }
        Ok(format!("{} pool objects: {}", ids.len(), lines.join(", ")))
    })?;

    r.stage("synthesis", || {
        let cfg = out.join("synth_config.json");
        // The paper keeps grasps that pass its simulation protocol; the six-direction protocol
        // is still run and recorded for every grasp (the default synthesis also requires it,
        // at a quarter of the yield).
        std::fs::write(&cfg, r#"{"filters": {"require_six_direction_success": false}}"#)?;
        let mut argv: Vec<String> = vec!["--objects".into()];
        argv.extend(scale.synth_objects.iter().cloned());
        argv.extend([
            "--per-object".into(),
            scale.grasps_per_object.to_string(),
            "--seed".into(),
            seed.clone(),
            "--out".into(),
            s(&scale_dir),
            "--config".into(),
            s(&cfg),
        ]);
        if let Some(it) = scale.synth_iterations {
            argv.extend(["--iterations".into(), it.to_string()]);
        }
        super::synth::run(flags!(super::synth::Args, argv)?)?;
        let (kept, candidates) = synth_counts(&scale_dir)?;
        if kept == 0 {
            bail!("synthesis kept no grasp on {:?}", scale.synth_objects);
        }
        Ok(format!(
            "{kept} grasps kept of {candidates} candidates (MuJoCo-validated, paper protocol) on {} objects",
            scale.synth_objects.len()
        ))
    })?;

    r.stage("annotation", || {
        annotate_offline(&scale_dir, a.seed)?;
        Ok(
            "offline stand-in annotator (rule-based, from measured contacts and part roles; not a VLM)"
                .into(),
        )
    })?;

    r.stage("align", || {
        let demos = align_dir.join("demos");
        let argv = vec![
            "demos".into(),
            "--out".into(),
            s(&demos),
            "--pairs".into(),
            scale.align_pair.clone(),
            "--per-pair".into(),
            scale.demos_per_pair.to_string(),
            "--seed".into(),
            seed.clone(),
        ];
        super::transfer::run(flags!(super::transfer::Args, argv)?)?;
        let kept = count_demos(&demos)?;
        if kept == 0 {
            // Nothing to transfer from: the training stage then skips alignment (0 steps).
            return Ok(format!(
                "pair {}: no curated demonstration passed its filters; Align skipped",
                scale.align_pair
            ));
        }
        let argv = vec![
            "--demos".into(),
            s(&demos),
            "--out".into(),
            s(&align_dir.join("out")),
            "--pairs".into(),
            scale.align_pair.clone(),
            "--max-targets".into(),
            scale.transfer_targets.to_string(),
            "--seed".into(),
            seed.clone(),
        ];
        super::transfer::run(flags!(super::transfer::Args, argv)?)?;
        let m = std::fs::read_to_string(align_dir.join("out/align_manifest.json"))
            .context("align_manifest.json")?;
        let v: serde_json::Value = serde_json::from_str(&m)?;
        Ok(format!(
            "pair {}: {} demonstrations, {} of {} transfers kept",
            scale.align_pair, v["demonstrations"], v["transfer_successes"], v["transfer_attempts"]
        ))
    })?;

    r.stage("dataset", || {
        let pool = odg_objects::ObjectPool::builtin();
        let hand = odg_data::HandContext::try_shadow_default()
            .context("loading the Shadow Hand (run bash scripts/setup)")?;
        let view_px = match scale.train_config.as_str() {
            "tiny" => 16,
            _ => 64,
        };
        let options = odg_data::BuildOptions {
            grasp_view_px: 128,
            object_view_px: view_px,
            ..odg_data::BuildOptions::default()
        };
        let rs = odg_data::build_dataset(&scale_dir, &ds_scale, &pool, &hand, &options)
            .context("building the Scale dataset")?;
        // Align: the transferred grasps and the demonstrations themselves (both Scale-schema
        // shard folders, annotated by `transfer`), one dataset each; training reads both.
        let mut align_counts = vec![];
        for sub in ["transfer", "demo"] {
            let d = align_dir.join("out").join(sub);
            if !d.is_dir() || !has_parquet(&d) {
                align_counts.push(format!("{sub} 0"));
                continue;
            }
            let ra = odg_data::build_dataset(&d, &ds_align.join(sub), &pool, &hand, &options)
                .with_context(|| format!("building the Align dataset from {}", d.display()))?;
            if ra.manifest.stats.grasps == 0 {
                // Nothing to train on: leave no dataset the training stage would read.
                std::fs::remove_dir_all(ds_align.join(sub))?;
            }
            align_counts.push(format!("{sub} {}", ra.manifest.stats.grasps));
        }
        Ok(format!(
            "Scale: {} grasps ({} functional) on {} objects; Align: {} grasps",
            rs.manifest.stats.grasps,
            rs.manifest.stats.functional_poses,
            rs.manifest.stats.instances,
            align_counts.join(", ")
        ))
    })?;

    let ckpt = train_dir.join("checkpoint");
    r.stage("training", || {
        let align: Vec<PathBuf> = ["transfer", "demo"]
            .iter()
            .map(|sub| ds_align.join(sub))
            .filter(|d| d.join("manifest.json").exists())
            .collect();
        let args = super::train::Args {
            scale: ds_scale.clone(),
            steps_align: Some(if align.is_empty() {
                0
            } else {
                scale.alignment_steps
            }),
            align,
            config: scale.train_config.clone(),
            out: train_dir.clone(),
            seed: a.seed,
            steps_scale: Some(scale.coverage_steps),
            batch: Some(scale.batch),
            resume: true,
            stop_after: None,
            splits: vec!["train".into()],
            ablation: None,
        };
        super::train::train_run(&args)?;
        Ok(last_losses(&train_dir.join("metrics.jsonl"))?)
    })?;

    r.stage("grasps", || {
        let mut lines = vec![];
        for (i, (object, seen, instruction)) in scale.grasp_queries.iter().enumerate() {
            let dir = query_dir(&out, i, object);
            let argv = vec![
                "--object".into(),
                object.clone(),
                "--instruction".into(),
                instruction.clone(),
                "-n".into(),
                scale.grasps_per_query.to_string(),
                "--seed".into(),
                seed.clone(),
                "--out".into(),
                s(&dir),
                "--model".into(),
                s(&ckpt),
                "--squeeze".into(),
            ];
            super::grasp::run(flags!(super::grasp::Args, argv)?)?;
            lines.push(format!(
                "{object} ({}) \"{instruction}\"",
                if *seen { "seen" } else { "unseen" }
            ));
        }
        Ok(format!("{} queries: {}", lines.len(), lines.join("; ")))
    })?;

    r.stage("evaluation", || {
        let argv = vec![
            "--model".into(),
            s(&ckpt),
            "--split".into(),
            "all".into(),
            "--trials".into(),
            scale.eval_trials.to_string(),
            "--out".into(),
            s(&eval_dir),
            "--seed".into(),
            seed.clone(),
            "--max-samples".into(),
            scale.eval_samples.to_string(),
        ];
        super::eval::run(flags!(super::eval::Args, argv)?)?;
        let argv = vec!["report".into(), s(&eval_dir)];
        super::eval::run(flags!(super::eval::Args, argv)?)?;
        Ok(format!(
            "{} test samples × {} grasps (odg-eval, both MuJoCo protocols)",
            scale.eval_samples, scale.eval_trials
        ))
    })?;

    write_report(&out, &record, &r.stages)?;
    println!("report: {}", out.join("report.md").display());
    Ok(())
}

fn has_parquet(dir: &Path) -> bool {
    std::fs::read_dir(dir).is_ok_and(|rd| {
        rd.filter_map(|e| e.ok())
            .any(|e| e.path().extension().is_some_and(|x| x == "parquet"))
    })
}

/// Kept grasps and candidates over the `*.summary.json` files of a synthesis folder.
fn synth_counts(dir: &Path) -> Result<(usize, usize)> {
    let (mut kept, mut candidates) = (0, 0);
    for e in std::fs::read_dir(dir).with_context(|| format!("reading {}", dir.display()))? {
        let p = e?.path();
        if p.to_string_lossy().ends_with(".summary.json") {
            let sum: odg_synth::shard::ObjectSummary =
                serde_json::from_str(&std::fs::read_to_string(&p)?)
                    .with_context(|| format!("{}: not an object summary", p.display()))?;
            kept += sum.kept;
            candidates += sum.candidates;
        }
    }
    Ok((kept, candidates))
}

/// The offline annotator (the stand-in for the paper's VLM) over a Scale folder.
fn annotate_offline(dir: &Path, seed: u64) -> Result<()> {
    let hand = odg_data::HandContext::try_shadow_default()
        .context("loading the Shadow Hand (run bash scripts/setup)")?;
    let pool = odg_objects::ObjectPool::builtin();
    let options = odg_data::AnnotateOptions::new(odg_data::Annotator::Offline(
        odg_annotate::OfflineAnnotator {
            seed,
            ..Default::default()
        },
    ));
    let report = odg_data::annotate_scale(dir, &pool, &hand, &options)
        .with_context(|| format!("annotating {}", dir.display()))?;
    for s in &report.skipped {
        eprintln!("skipped {}: {}", s.what, s.reason);
    }
    Ok(())
}

/// The last metrics line of each stage, as text.
fn last_losses(metrics: &Path) -> Result<String> {
    let text = std::fs::read_to_string(metrics)
        .with_context(|| format!("reading {}", metrics.display()))?;
    let mut last: std::collections::BTreeMap<String, serde_json::Value> = Default::default();
    for l in text.lines() {
        let v: serde_json::Value = serde_json::from_str(l)?;
        last.insert(v["stage"].as_str().unwrap_or("?").to_string(), v);
    }
    let parts: Vec<String> = last
        .iter()
        .map(|(stage, v)| {
            format!(
                "{stage} step {}: loss {:.4} (action {:.4}, affordance {})",
                v["step"],
                v["loss"]["total"].as_f64().unwrap_or(f64::NAN),
                v["loss"]["action"].as_f64().unwrap_or(f64::NAN),
                v["loss"]["affordance"]
                    .as_f64()
                    .map_or("-".into(), |x| format!("{x:.4}"))
            )
        })
        .collect();
    Ok(parts.join("; "))
}

/// `OUT/report.md`.
fn write_report(out: &Path, record: &PipelineRecord, stages: &[StageRecord]) -> Result<()> {
    use std::fmt::Write as _;
    let mut md = String::new();
    let scale = &record.scale;
    writeln!(
        md,
        "# opendexgrasp pipeline report\n\nMade by `opendexgrasp pipeline --out {} --seed {} --scale {}`. \
         Every stage is the real one at small size; the annotation is the **offline stand-in** \
         for the paper's VLM (rule-based, from measured contacts and part roles), the Align \
         demonstrations are **curated synthetic** grasps (not teleoperation), and the \
         vision-language interface is MiniLM + a view patch encoder (not Qwen3-VL).\n",
        out.display(),
        record.seed,
        scale.name
    )?;
    writeln!(
        md,
        "## Stages\n\n| stage | wall time (s) | result |\n|---|---:|---|"
    )?;
    let mut total = 0.0;
    for st in stages {
        total += st.seconds;
        writeln!(
            md,
            "| {} | {:.1} | {} |",
            st.stage,
            st.seconds,
            st.summary.replace('|', "/")
        )?;
    }
    writeln!(md, "| **total** | **{total:.1}** | |\n")?;
    writeln!(
        md,
        "Stage times are those of the run that did each stage (a rerun skips finished stages).\n"
    )?;

    writeln!(md, "## Objects\n")?;
    let mut ids = scale.synth_objects.clone();
    ids.extend(scale.grasp_queries.iter().map(|q| q.0.clone()));
    ids.sort();
    ids.dedup();
    for id in &ids {
        let png = format!("objects/{}.png", id.replace('/', "_"));
        writeln!(md, "![{id}]({png})")?;
    }
    writeln!(md)?;

    writeln!(
        md,
        "## OpenDex-Scale synthesis\n\n| object | candidates | kept | seconds |\n|---|---:|---:|---:|"
    )?;
    let mut sums = vec![];
    if let Ok(rd) = std::fs::read_dir(out.join("scale")) {
        for e in rd.filter_map(|e| e.ok()) {
            let p = e.path();
            if p.to_string_lossy().ends_with(".summary.json") {
                if let Ok(sum) = serde_json::from_str::<odg_synth::shard::ObjectSummary>(
                    &std::fs::read_to_string(&p).unwrap_or_default(),
                ) {
                    sums.push(sum);
                }
            }
        }
    }
    sums.sort_by(|a, b| a.object_id.cmp(&b.object_id));
    for sum in &sums {
        writeln!(
            md,
            "| {} | {} | {} | {:.1} |",
            sum.object_id, sum.candidates, sum.kept, sum.seconds
        )?;
    }
    writeln!(md)?;

    for (name, dir) in [
        ("OpenDex-Scale dataset", out.join("dataset/scale")),
        (
            "OpenDex-Align dataset (transferred)",
            out.join("dataset/align/transfer"),
        ),
        (
            "OpenDex-Align dataset (demonstrations)",
            out.join("dataset/align/demo"),
        ),
    ] {
        if let Ok(ds) = odg_data::Dataset::open(&dir) {
            writeln!(
                md,
                "## {name} (Table 1 columns)\n\n```\n{}```\n",
                ds.stats().table()
            )?;
        }
    }

    writeln!(md, "## C2A training\n")?;
    if let Ok(l) = last_losses(&out.join("train/metrics.jsonl")) {
        writeln!(
            md,
            "`--config {}`, {} coverage + {} alignment steps of batch {}. Last step of each stage: {l}. \
             Per-step losses: `train/metrics.jsonl`; checkpoint: `train/checkpoint/`.\n",
            scale.train_config, scale.coverage_steps, scale.alignment_steps, scale.batch
        )?;
    }

    writeln!(md, "## Grasps\n")?;
    for (i, (object, seen, instruction)) in scale.grasp_queries.iter().enumerate() {
        let dir = query_dir(out, i, object);
        let rel = dir.strip_prefix(out).unwrap_or(&dir).display().to_string();
        let secs = std::fs::read_to_string(dir.join("grasps.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .and_then(|v| v["generation"]["model_seconds"].as_f64());
        writeln!(
            md,
            "### {object} ({}), \"{instruction}\"\n\n{} grasps in {} s (model); `{rel}/grasps.json`\n",
            if *seen {
                "seen category"
            } else {
                "unseen category"
            },
            scale.grasps_per_query,
            secs.map_or("?".into(), |s| format!("{s:.2}"))
        )?;
        for k in 0..scale.grasps_per_query {
            writeln!(md, "![grasp {k}]({rel}/grasp_{k:02}.png)")?;
        }
        writeln!(md)?;
    }

    writeln!(md, "## Evaluation (odg-eval)\n")?;
    match std::fs::read_to_string(out.join("eval/results.md")) {
        Ok(t) => writeln!(md, "{t}\n")?,
        Err(_) => writeln!(md, "(no eval/results.md)\n")?,
    }
    writeln!(
        md,
        "At this size (a few grasps on four objects, a few hundred steps) the model is not \
         expected to be good: this run shows that every stage works end to end. The default \
         model (`models/default`, docs/TRAINING.md) is trained on more data for longer.\n"
    )?;
    let path = out.join("report.md");
    std::fs::write(&path, md).with_context(|| format!("writing {}", path.display()))
}

/// Demonstrations in the `*.json` files of a `transfer demos` folder (not `*.yield.json`).
fn count_demos(dir: &Path) -> Result<usize> {
    let mut n = 0;
    for e in std::fs::read_dir(dir).with_context(|| format!("reading {}", dir.display()))? {
        let p = e?.path();
        let name = p.to_string_lossy().into_owned();
        if name.ends_with(".json") && !name.ends_with(".yield.json") {
            let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&p)?)
                .with_context(|| format!("{}: not JSON", p.display()))?;
            n += v["demonstrations"].as_array().map_or(0, Vec::len);
        }
    }
    Ok(n)
}
