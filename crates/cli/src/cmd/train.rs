//! `opendexgrasp train`: C2A training (coverage on an OpenDex-Scale dataset, then alignment on an
//! OpenDex-Align dataset) from dataset folders, with a progress bar, metrics JSONL, checkpoints
//! and exact `--resume` (docs/TRAINING.md).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use odg_baselines::ablation::AblationSpec;
use odg_train::config::{StageConfig, TrainConfig};
use odg_train::data::{LoadOptions, LoadReport, load_examples};
use odg_train::odg_model::config::OdgModelConfig;
use odg_train::trainer::{TrainData, TrainOptions, train};
use serde::{Deserialize, Serialize};

/// Flags of `train`.
#[derive(clap::Args, Debug, Clone)]
#[command(
    long_about = "C2A training of the OpenDexGrasp model. Coverage stage on --scale (an \
    OpenDex-Scale dataset folder written by `dataset build`), then the alignment stage on \
    --align (a dataset built from OpenDex-Align shards: `dataset build --scale ALIGN/transfer`); \
    without --align the alignment stage is skipped (0 steps). Every instruction of a grasp row \
    is one example. Writes OUT/run.json (resolved configuration and what was loaded), \
    OUT/metrics.jsonl (one line per step) and OUT/checkpoint/ (model.safetensors + model.json \
    for `grasp --model OUT/checkpoint`, optimizer.safetensors + train_state.json for --resume).\n\n\
    --config: `small` (the CPU model OdgModelConfig::default() with TrainConfig::small()), \
    `paper` (the paper's model and schedule; its Qwen3-VL encoder is not ported, so this is \
    refused when the model is built), `tiny` (a seconds-long configuration for tests), or a \
    JSON file {\"model\": OdgModelConfig, \"train\": TrainConfig} (unknown keys rejected)."
)]
pub struct Args {
    /// OpenDex-Scale dataset folder (coverage stage).
    #[arg(long, value_name = "DATASET")]
    pub scale: PathBuf,
    /// OpenDex-Align dataset folder(s) (alignment stage; examples of all are pooled); without
    /// it the stage is skipped.
    #[arg(long, value_name = "DATASET", num_args = 1..)]
    pub align: Vec<PathBuf>,
    /// `small`, `paper`, `tiny` or a JSON file {"model": ..., "train": ...}.
    #[arg(long, default_value = "small")]
    pub config: String,
    /// Output folder (run.json, metrics.jsonl, checkpoint/).
    #[arg(long)]
    pub out: PathBuf,
    /// Seed of every random draw (overrides the config's).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Coverage steps (overrides the config's).
    #[arg(long)]
    pub steps_scale: Option<u64>,
    /// Alignment steps (overrides the config's).
    #[arg(long)]
    pub steps_align: Option<u64>,
    /// Examples per step (overrides the config's).
    #[arg(long)]
    pub batch: Option<usize>,
    /// Continue from OUT/checkpoint exactly where it stopped (same configuration and data).
    #[arg(long)]
    pub resume: bool,
    /// Stop with a checkpoint once this many steps are done (an interruption; `--resume`
    /// continues it).
    #[arg(long)]
    pub stop_after: Option<u64>,
    /// Splits of the datasets that are trained on (comma-separated).
    #[arg(long, default_value = "train", value_delimiter = ',')]
    pub splits: Vec<String>,
    /// One of the paper's ablations (Table 3): `no-affordance` (affordance loss weight 0, the
    /// decoder untrained), `no-align` (no alignment stage), `reduced-scale[:FRACTION]` (a
    /// seeded share of the coverage examples, default 0.1), `no-pretrained-text` (the text
    /// encoder from seeded random weights). Recorded in OUT/run.json and
    /// OUT/checkpoint/ablation.json, which `eval` reads to label the row.
    #[arg(long, value_name = "NAME")]
    pub ablation: Option<String>,
}

/// `OUT/checkpoint/ablation.json`: which ablation a checkpoint was trained under (`eval`
/// records it and `eval report` labels the row with it).
pub const ABLATION_FILE: &str = "ablation.json";

/// A `--config FILE.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    /// The model.
    pub model: OdgModelConfig,
    /// The training settings.
    pub train: TrainConfig,
}

/// The `tiny` preset: `OdgModelConfig::tiny_for_tests()` and a 6 + 2 step schedule.
pub fn tiny_config() -> RunConfig {
    let mut t = TrainConfig::small();
    t.batch_size = 2;
    t.coverage = StageConfig {
        steps: 6,
        warmup_steps: 1,
        min_lr_ratio: 0.01,
    };
    t.alignment = StageConfig {
        steps: 2,
        warmup_steps: 1,
        min_lr_ratio: 0.01,
    };
    t.frozen_steps = 2;
    t.checkpoint_every = 2;
    RunConfig {
        model: OdgModelConfig::tiny_for_tests(),
        train: t,
    }
}

/// Resolves `--config`.
pub fn resolve_config(name: &str) -> Result<RunConfig> {
    Ok(match name {
        "small" => RunConfig {
            model: OdgModelConfig::default(),
            train: TrainConfig::small(),
        },
        "paper" => RunConfig {
            model: OdgModelConfig::paper(),
            train: TrainConfig::paper(),
        },
        "tiny" => tiny_config(),
        file => {
            let path = Path::new(file);
            if !path.is_file() {
                bail!(
                    "--config {file:?}: expected small, paper, tiny or a JSON file {{\"model\": ..., \"train\": ...}} (no such file)"
                );
            }
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("reading --config {file}"))?;
            serde_json::from_str(&text).with_context(|| {
                format!("--config {file}: not a {{\"model\": OdgModelConfig, \"train\": TrainConfig}} JSON")
            })?
        }
    })
}

/// `OUT/run.json`.
#[derive(Debug, Serialize)]
struct RunRecord<'a> {
    format: &'static str,
    config_name: &'a str,
    config: &'a RunConfig,
    scale: LoadReport,
    align: Vec<LoadReport>,
    #[serde(skip_serializing_if = "Option::is_none")]
    ablation: Option<AblationRecord>,
}

/// The ablation part of `run.json` and `checkpoint/ablation.json`.
#[derive(Debug, Clone, Serialize)]
struct AblationRecord {
    /// The `--ablation` value.
    spec: String,
    /// The parsed ablation (name and kept share).
    #[serde(flatten)]
    parsed: AblationSpec,
    /// The row label (`eval report`).
    label: String,
    /// Coverage examples trained on / loaded (`reduced-scale`; equal otherwise).
    coverage_examples_kept: usize,
    coverage_examples_loaded: usize,
}

/// Trains as `a` says; returns the checkpoint folder.
pub fn train_run(a: &Args) -> Result<PathBuf> {
    let mut rc = resolve_config(&a.config)?;
    rc.train.seed = a.seed;
    if let Some(s) = a.steps_scale {
        rc.train.coverage.steps = s;
        rc.train.coverage.warmup_steps = rc.train.coverage.warmup_steps.min(s);
    }
    if let Some(s) = a.steps_align {
        rc.train.alignment.steps = s;
        rc.train.alignment.warmup_steps = rc.train.alignment.warmup_steps.min(s);
    }
    if let Some(b) = a.batch {
        if b == 0 {
            bail!("--batch 0: expected at least 1 example per step");
        }
        rc.train.batch_size = b;
    }
    if a.align.is_empty() && rc.train.alignment.steps > 0 {
        if a.steps_align.is_some_and(|s| s > 0) {
            bail!(
                "--steps-align {}: the alignment stage needs --align DATASET (an OpenDex-Align dataset)",
                rc.train.alignment.steps
            );
        }
        eprintln!("train: no --align dataset: the alignment stage is skipped (0 steps)");
        rc.train.alignment.steps = 0;
        rc.train.alignment.warmup_steps = 0;
    }
    let ablation = match &a.ablation {
        Some(spec) => {
            let parsed = AblationSpec::try_parse(spec).context("--ablation")?;
            let setup = parsed.apply(&rc.train, &rc.model).context("--ablation")?;
            rc.train = setup.train;
            rc.model = setup.model;
            Some((spec.clone(), parsed, setup.scale_fraction))
        }
        None => None,
    };
    rc.train.validate().context("--config")?;
    rc.model
        .validate()
        .with_context(|| format!("--config {}: the model configuration", a.config))?;
    let shape = odg_train::data::example_shape(&rc.model)
        .with_context(|| format!("--config {}: building the model", a.config))?;

    let ckpt = odg_train::trainer::checkpoint_dir(&a.out);
    let has_ckpt = ckpt.join(odg_train::checkpoint::STATE_FILE).exists();
    if has_ckpt && !a.resume {
        bail!(
            "{} already holds a checkpoint: pass --resume to continue it, or choose another --out",
            ckpt.display()
        );
    }
    let options = LoadOptions {
        splits: a.splits.clone(),
    };
    let (mut coverage, scale_report) = load_examples(&a.scale, &shape, &options)
        .with_context(|| format!("--scale {}", a.scale.display()))?;
    let loaded = coverage.len();
    let fraction = ablation.as_ref().map_or(1.0, |(_, _, f)| *f);
    if fraction < 1.0 {
        // Seeded by the run seed, so a resume keeps the same examples (and the trainer's
        // data fingerprint refuses a resume that would not).
        let keep = odg_baselines::ablation::subsample(coverage.len(), fraction, rc.train.seed);
        let mut all: Vec<Option<_>> = coverage.into_iter().map(Some).collect();
        coverage = keep.iter().filter_map(|&i| all[i].take()).collect();
        eprintln!(
            "train: --ablation: {} of {} coverage examples kept (share {fraction})",
            coverage.len(),
            loaded
        );
    }
    let ablation_record = ablation.map(|(spec, parsed, _)| AblationRecord {
        label: parsed.label(),
        spec,
        parsed,
        coverage_examples_kept: coverage.len(),
        coverage_examples_loaded: loaded,
    });
    if coverage.is_empty() && rc.train.coverage.steps > 0 {
        bail!(
            "--scale {}: no examples in splits {:?} ({} rows, {} without instructions): annotate the shards before `dataset build`",
            a.scale.display(),
            a.splits,
            scale_report.rows,
            scale_report.rows_without_instructions
        );
    }
    let mut alignment = vec![];
    let mut align_report = vec![];
    for dir in &a.align {
        let (ex, rep) = load_examples(dir, &shape, &options)
            .with_context(|| format!("--align {}", dir.display()))?;
        alignment.extend(ex);
        align_report.push(rep);
    }
    if alignment.is_empty() && rc.train.alignment.steps > 0 {
        bail!(
            "--align {:?}: no examples in splits {:?}",
            a.align,
            a.splits
        );
    }
    eprintln!(
        "train: coverage {} examples ({} objects), alignment {} examples; {} + {} steps of batch {}",
        coverage.len(),
        scale_report.objects,
        alignment.len(),
        rc.train.coverage.steps,
        rc.train.alignment.steps,
        rc.train.batch_size
    );
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let record = RunRecord {
        format: "opendexgrasp-train-run-v1",
        config_name: &a.config,
        config: &rc,
        scale: scale_report,
        align: align_report,
        ablation: ablation_record.clone(),
    };
    let run_path = a.out.join("run.json");
    std::fs::write(&run_path, serde_json::to_string_pretty(&record)?)
        .with_context(|| format!("writing {}", run_path.display()))?;
    if a.resume {
        if has_ckpt {
            let state: odg_train::checkpoint::TrainState = serde_json::from_str(
                &std::fs::read_to_string(ckpt.join(odg_train::checkpoint::STATE_FILE))
                    .with_context(|| format!("reading {}", ckpt.display()))?,
            )
            .with_context(|| format!("{}: not a training state", ckpt.display()))?;
            eprintln!(
                "train: resuming from step {} of {}",
                state.global_step,
                rc.train.total_steps()
            );
        } else {
            eprintln!(
                "train: --resume: no checkpoint in {} yet, starting at step 0",
                a.out.display()
            );
        }
    }
    let outcome = train(
        &rc.model,
        &rc.train,
        &TrainData {
            coverage,
            alignment,
        },
        &TrainOptions {
            out_dir: a.out.clone(),
            resume: a.resume,
            stop_after: a.stop_after,
            progress: std::io::stderr().is_terminal(),
            minilm_dir: odg_core::paths::minilm_dir(),
        },
    )
    .with_context(|| format!("training into {}", a.out.display()))?;
    // The trainer replaces the checkpoint folder at every save, so the label is written after
    // the last one (a killed run gets it when its --resume finishes).
    if let Some(rec) = &ablation_record {
        let path = outcome.checkpoint_dir.join(ABLATION_FILE);
        std::fs::write(&path, serde_json::to_string_pretty(rec)?)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    match &outcome.last {
        Some(l) => println!(
            "step {} / {} ({}): loss {:.4} (action {:.4}, affordance {}) -> {}",
            outcome.global_step,
            rc.train.total_steps(),
            l.stage,
            l.loss.total,
            l.loss.action,
            l.loss
                .affordance
                .map_or("-".to_string(), |v| format!("{v:.4}")),
            outcome.checkpoint_dir.display()
        ),
        None => println!(
            "step {} / {}: nothing left to train -> {}",
            outcome.global_step,
            rc.train.total_steps(),
            outcome.checkpoint_dir.display()
        ),
    }
    if let Some(d) = &outcome.recent_diagnostics {
        let bins: Vec<String> = d
            .time_bins
            .iter()
            .map(|b| {
                format!(
                    "t {:.2}-{:.2}: {}",
                    b.t_lo,
                    b.t_hi,
                    b.loss.map_or("-".to_string(), |v| format!("{v:.3}"))
                )
            })
            .collect();
        println!(
            "diagnostics (last tenth of the steps): action loss {:.4} = translation {:.4}, \
             rotation {:.4}, joints {:.4}; observations shuffled {:.4}, conditioning gap {:.4} \
             (near 0: the head ignores the object); {}",
            d.action,
            d.translation,
            d.rotation,
            d.joints,
            d.shuffled_action,
            d.conditioning_gap,
            bins.join(", ")
        );
    }
    Ok(outcome.checkpoint_dir)
}

/// Runs `train`.
pub fn run(a: Args) -> Result<()> {
    train_run(&a).map(|_| ())
}
