//! The C2A loop: coverage stage on OpenDex-Scale examples, then alignment on OpenDex-Align
//! examples, same model and objectives (`L_act + λ_aff L_aff`).
//!
//! Every random draw of step `s` comes from generators seeded by `(seed, s)`: the batch (an
//! epoch-wise shuffle seeded by `(seed, stage, epoch)`), the flow noise and times, and burn's
//! device generator (dropout). A resumed run therefore draws exactly what the uninterrupted run
//! would have drawn.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use burn::optim::GradientsParams;
use burn::prelude::*;
use odg_model::config::{EncoderConfig, OdgModelConfig};
use odg_model::data::ActionNormalizer;
use odg_model::model::OdgModel;
use odg_model::model::encoder::text::InstructionEncoder;
use odg_model::training::{
    Checkpoint, FlowDiagnostics, LossValues, flow_diagnostics, pool_diagnostics, training_loss,
};
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::batch::{ExampleShape, TextCache, TrainingExample, training_batch};
use crate::checkpoint::{TrainState, load_checkpoint, save_checkpoint};
use crate::config::{StageConfig, TrainConfig};
use crate::error::{Result, TrainError};
use crate::optimizer::{GroupedAdamW, ParamGroup, StepStats};
use crate::schedule::WarmupCosine;

/// The examples of the two stages.
#[derive(Debug, Clone, Default)]
pub struct TrainData {
    /// Coverage (OpenDex-Scale).
    pub coverage: Vec<TrainingExample>,
    /// Alignment (OpenDex-Align).
    pub alignment: Vec<TrainingExample>,
}

/// How to run.
#[derive(Debug, Clone)]
pub struct TrainOptions {
    /// Output folder: `checkpoint/`, `metrics.jsonl`.
    pub out_dir: PathBuf,
    /// Continue from `out_dir/checkpoint` when it exists.
    pub resume: bool,
    /// Stop (with a checkpoint) once this many global steps are done: an interruption.
    pub stop_after: Option<u64>,
    /// Show the progress bar.
    pub progress: bool,
    /// The MiniLM folder (`odg_core::paths::minilm_dir()`).
    pub minilm_dir: PathBuf,
}

/// One line of `metrics.jsonl`.
#[derive(Debug, Clone, Serialize)]
pub struct MetricsLine {
    /// Global step (1-based: the step just done).
    pub step: u64,
    /// `coverage` or `alignment`.
    pub stage: &'static str,
    /// Losses.
    pub loss: LossValues,
    /// Learning rate of the heads (PointNet++, action head, affordance decoder) this step.
    pub lr_heads: f64,
    /// Learning rate of the vision-language interface (0 while frozen).
    pub lr_interface: f64,
    /// Optimiser statistics.
    pub optimizer: StepStats,
    /// Seconds of wall time this step (with the diagnostics, when they ran).
    pub seconds: f64,
    /// Flow diagnostics of this step's batch, before the update (every
    /// `diagnostics_every` steps).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub diagnostics: Option<FlowDiagnostics>,
}

/// What a run produced.
#[derive(Debug)]
pub struct TrainOutcome {
    /// The trained model (on the autodiff device).
    pub model: OdgModel,
    /// Its metadata.
    pub checkpoint: Checkpoint,
    /// Steps done.
    pub global_step: u64,
    /// Losses of the last step, if any ran in this call.
    pub last: Option<MetricsLine>,
    /// The diagnostics of the last tenth of this call's steps, pooled (see
    /// [`odg_model::training::pool_diagnostics`]); `None` when none ran.
    pub recent_diagnostics: Option<FlowDiagnostics>,
    /// Where the checkpoint is.
    pub checkpoint_dir: PathBuf,
}

fn mix(a: u64, b: u64, c: u64) -> u64 {
    // splitmix64 over the three words: distinct streams per (seed, step, purpose).
    let mut z = a ^ b.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ c.wrapping_mul(0xD1B5_4A32_D192_ED03);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn fingerprint(data: &TrainData) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |x: u64| h = mix(h, x, 1);
    for set in [&data.coverage, &data.alignment] {
        eat(set.len() as u64);
        for e in set.iter() {
            for a in &e.action {
                eat(a.to_bits());
            }
            for b in e.instruction.bytes() {
                eat(b as u64);
            }
        }
    }
    format!(
        "coverage={} alignment={} hash={h:016x}",
        data.coverage.len(),
        data.alignment.len()
    )
}

/// Indices of the batch of stage step `step`: walks epoch-wise shuffles of `0..n`.
fn batch_indices(seed: u64, stage: u64, step: u64, batch: usize, n: usize) -> Vec<usize> {
    let mut out = Vec::with_capacity(batch);
    let mut cached: Option<(u64, Vec<usize>)> = None;
    for i in 0..batch as u64 {
        let k = step * batch as u64 + i;
        let epoch = k / n as u64;
        if cached.as_ref().is_none_or(|(e, _)| *e != epoch) {
            let mut perm: Vec<usize> = (0..n).collect();
            perm.shuffle(&mut ChaCha8Rng::seed_from_u64(mix(
                seed,
                stage,
                1000 + epoch,
            )));
            cached = Some((epoch, perm));
        }
        out.push(cached.as_ref().expect("set").1[(k % n as u64) as usize]);
    }
    out
}

/// Trains (or resumes) and returns the final model; writes `out_dir/checkpoint/` every
/// `checkpoint_every` steps, at the end of each stage and at `stop_after`, and appends one
/// [`MetricsLine`] per step to `out_dir/metrics.jsonl`.
///
/// Errors: an invalid config, a malformed example (named), an empty stage with steps, a resume
/// from a checkpoint of other settings/data, file errors.
pub fn train(
    model_config: &OdgModelConfig,
    config: &TrainConfig,
    data: &TrainData,
    options: &TrainOptions,
) -> Result<TrainOutcome> {
    config.validate()?;
    model_config.validate()?;
    let device = Device::flex().autodiff();
    let plain = Device::flex();
    let fresh = OdgModel::try_new(model_config, &device)?;
    let shape = ExampleShape {
        num_points: model_config.num_points,
        views: fresh.expected_view_shape(),
        action_dim: model_config.action_dim,
    };
    let mut text = match &model_config.encoder {
        // `from_config` honours the config's `text_init` (pretrained or seeded random MiniLM).
        EncoderConfig::MinilmViews(minilm_views) => TextCache::new(
            InstructionEncoder::from_config(minilm_views, &options.minilm_dir, &plain)?,
            plain.clone(),
        ),
        // The backbone runs inside the model on the prompts' token ids and the views.
        EncoderConfig::Qwen3Vl(_) => TextCache::qwen3_vl(fresh.prompter(model_config)?),
    };
    // Only the shapes and the prompter were needed: free it (a 4B backbone is ~18 GB).
    drop(fresh);
    for (name, set, stage) in [
        ("coverage", &data.coverage, &config.coverage),
        ("alignment", &data.alignment, &config.alignment),
    ] {
        if stage.steps > 0 && set.is_empty() {
            return Err(TrainError::InvalidConfig {
                field: format!("{name}.steps"),
                value: stage.steps.to_string(),
                expected: format!("0 when the {name} stage has no examples"),
            });
        }
        for (i, e) in set.iter().enumerate() {
            e.validate(i, name, &shape)?;
        }
    }
    let all_actions: Vec<Vec<f64>> = data
        .coverage
        .iter()
        .chain(&data.alignment)
        .map(|e| e.action.clone())
        .collect();
    let fp = fingerprint(data);
    let ckpt_dir = options.out_dir.join("checkpoint");
    std::fs::create_dir_all(&options.out_dir).map_err(TrainError::io(&options.out_dir))?;

    let (meta, mut model, mut optimizer, mut global_step) = if options.resume
        && ckpt_dir.join(crate::checkpoint::STATE_FILE).exists()
    {
        let (meta, model, optimizer, state) = load_checkpoint(&ckpt_dir, &device, config.adamw)?;
        if meta.config != *model_config {
            return Err(TrainError::ResumeMismatch {
                path: ckpt_dir,
                reason: "the checkpoint's model config differs from the requested one".into(),
            });
        }
        if state.train_config != *config {
            return Err(TrainError::ResumeMismatch {
                path: ckpt_dir,
                reason: "the checkpoint's training config differs from the requested one".into(),
            });
        }
        if state.data_fingerprint != fp {
            return Err(TrainError::ResumeMismatch {
                path: ckpt_dir,
                reason: format!(
                    "the checkpoint was trained on other data ({} vs now {fp})",
                    state.data_fingerprint
                ),
            });
        }
        (meta, model, optimizer, state.global_step)
    } else {
        let meta = Checkpoint {
            config: model_config.clone(),
            action_normalizer: if all_actions.is_empty() {
                ActionNormalizer::identity(model_config.action_dim)
            } else {
                ActionNormalizer::try_from_actions(&all_actions)?
            },
        };
        // Parameter init draws from burn's device generator: seed it for a reproducible start.
        device.seed(mix(config.seed, 0, 7));
        let model = OdgModel::try_new(model_config, &device)?;
        (meta, model, GroupedAdamW::new(config.adamw), 0)
    };

    // metrics.jsonl: drop lines past the checkpoint so a resumed log reads as one run.
    let metrics_path = options.out_dir.join("metrics.jsonl");
    let kept: Vec<String> = std::fs::read_to_string(&metrics_path)
        .unwrap_or_default()
        .lines()
        .filter(|l| {
            serde_json::from_str::<serde_json::Value>(l)
                .ok()
                .and_then(|v| v["step"].as_u64())
                .is_some_and(|s| s <= global_step)
        })
        .map(str::to_string)
        .collect();
    let mut metrics =
        std::fs::File::create(&metrics_path).map_err(TrainError::io(&metrics_path))?;
    for l in kept {
        writeln!(metrics, "{l}").map_err(TrainError::io(&metrics_path))?;
    }

    let total = config.total_steps();
    let bar = indicatif::ProgressBar::new(total);
    if !options.progress {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} steps  {msg}  eta {eta}")
            .expect("static template"),
    );
    bar.set_position(global_step);

    let stages: [(&'static str, &StageConfig, &Vec<TrainingExample>, u64); 2] = [
        ("coverage", &config.coverage, &data.coverage, 0),
        (
            "alignment",
            &config.alignment,
            &data.alignment,
            config.coverage.steps,
        ),
    ];
    let save = |model: &OdgModel, optimizer: &GroupedAdamW, step: u64| -> Result<()> {
        let state = TrainState {
            global_step: step,
            param_steps: optimizer
                .state
                .iter()
                .map(|(k, s)| (k.clone(), s.t))
                .collect(),
            train_config: config.clone(),
            data_fingerprint: fp.clone(),
        };
        save_checkpoint(&ckpt_dir, model, &meta, optimizer, &state)
    };
    let mut last = None;
    let mut diagnosed: Vec<(u64, FlowDiagnostics)> = Vec::new();
    let first_step = global_step;
    'stages: for (stage_index, (name, stage, examples, offset)) in stages.into_iter().enumerate() {
        let schedule = WarmupCosine {
            warmup_steps: stage.warmup_steps,
            total_steps: stage.steps,
            min_ratio: stage.min_lr_ratio,
        };
        while global_step < offset + stage.steps {
            if options.stop_after.is_some_and(|s| global_step >= s) {
                break 'stages;
            }
            let started = Instant::now();
            let stage_step = global_step - offset;
            let idx = batch_indices(
                config.seed,
                stage_index as u64,
                stage_step,
                config.batch_size,
                examples.len(),
            );
            let picked: Vec<&TrainingExample> = idx.iter().map(|&i| &examples[i]).collect();
            let batch =
                training_batch(&picked, &shape, &meta.action_normalizer, &mut text, &device);
            let diagnostics = if config.diagnostics_every > 0
                && (global_step + 1) % config.diagnostics_every == 0
                && batch.actions.dims()[0] >= 2
            {
                let mut rng = ChaCha8Rng::seed_from_u64(mix(config.seed, global_step, 4));
                let d = flow_diagnostics(&model, model_config, &batch, &mut rng)?;
                diagnosed.push((global_step + 1, d.clone()));
                Some(d)
            } else {
                None
            };
            // (Seeded after the diagnostics: the step draws the same with them or without.)
            device.seed(mix(config.seed, global_step, 2));
            let mut rng = ChaCha8Rng::seed_from_u64(mix(config.seed, global_step, 3));
            let losses = training_loss(&model, model_config, &batch, &mut rng)?;
            let values = losses.values();
            let grads = GradientsParams::from_grads(losses.total.backward(), &model);
            let factor = schedule.factor(stage_step);
            let frozen_now = stage_index == 0 && stage_step < config.frozen_steps;
            let frozen: &[ParamGroup] = if frozen_now {
                &[ParamGroup::VlInterface]
            } else {
                &[]
            };
            let lrs = config.learning_rates;
            let (m, stats) = optimizer.step(
                model,
                &grads,
                |g| g.rate(&lrs) * factor,
                frozen,
                config.grad_clip_global_norm,
            );
            model = m;
            global_step += 1;
            let line = MetricsLine {
                step: global_step,
                stage: name,
                loss: values,
                lr_heads: lrs.action_head * factor,
                lr_interface: if frozen_now {
                    0.0
                } else {
                    lrs.vl_interface * factor
                },
                optimizer: stats,
                seconds: started.elapsed().as_secs_f64(),
                diagnostics,
            };
            let json = serde_json::to_string(&line).expect("metrics serialise");
            writeln!(metrics, "{json}").map_err(TrainError::io(&metrics_path))?;
            bar.set_position(global_step);
            bar.set_message(format!(
                "{name} loss {:.4} lr {:.2e}",
                values.total, line.lr_heads
            ));
            last = Some(line);
            if global_step % config.checkpoint_every == 0 || global_step == offset + stage.steps {
                save(&model, &optimizer, global_step)?;
            }
        }
    }
    save(&model, &optimizer, global_step)?;
    bar.finish_and_clear();
    let tail_from = global_step - (global_step - first_step) / 10;
    let recent: Vec<FlowDiagnostics> = diagnosed
        .iter()
        .filter(|(s, _)| *s >= tail_from)
        .map(|(_, d)| d.clone())
        .collect();
    let recent = if recent.is_empty() {
        diagnosed
            .last()
            .map(|(_, d)| d.clone())
            .into_iter()
            .collect()
    } else {
        recent
    };
    Ok(TrainOutcome {
        model,
        checkpoint: meta,
        global_step,
        last,
        recent_diagnostics: pool_diagnostics(&recent),
        checkpoint_dir: ckpt_dir,
    })
}

/// Path of the checkpoint a run in `out_dir` writes.
pub fn checkpoint_dir(out_dir: &Path) -> PathBuf {
    out_dir.join("checkpoint")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::snapshot;
    use rand::Rng;
    use std::sync::Arc;

    fn minilm() -> PathBuf {
        let dir = odg_core::paths::minilm_dir();
        assert!(
            dir.join("model.safetensors").exists(),
            "MiniLM not found in {}: run bash scripts/setup",
            dir.display()
        );
        dir
    }

    fn examples(
        config: &OdgModelConfig,
        count: usize,
        seed: u64,
        with_aff: bool,
    ) -> Vec<TrainingExample> {
        let view_shape = OdgModel::try_new(config, &Device::flex())
            .expect("tiny config builds")
            .expected_view_shape();
        let nv: usize = view_shape.iter().product();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let instructions = [
            "pour water from the mug",
            "hand over the knife",
            "lift the box",
        ];
        (0..count)
            .map(|i| TrainingExample {
                object_id: format!("obj_{i}"),
                points: Arc::new(
                    (0..config.num_points * 6)
                        .map(|_| rng.random_range(-0.05f32..0.05))
                        .collect(),
                ),
                views: Arc::new((0..nv).map(|_| rng.random_range(0f32..1.0)).collect()),
                instruction: instructions[i % 3].to_string(),
                action: (0..31).map(|_| rng.random_range(-0.5..0.5)).collect(),
                affordance: with_aff.then(|| {
                    (0..config.num_points)
                        .map(|_| rng.random_range(0f32..1.0))
                        .collect()
                }),
            })
            .collect()
    }

    fn tiny_train_config() -> TrainConfig {
        let mut c = TrainConfig::small();
        c.batch_size = 2;
        c.coverage = StageConfig {
            steps: 4,
            warmup_steps: 1,
            min_lr_ratio: 0.01,
        };
        c.alignment = StageConfig {
            steps: 2,
            warmup_steps: 1,
            min_lr_ratio: 0.01,
        };
        c.frozen_steps = 2;
        c.checkpoint_every = 100;
        c
    }

    fn options(dir: &Path, resume: bool, stop_after: Option<u64>) -> TrainOptions {
        TrainOptions {
            out_dir: dir.to_path_buf(),
            resume,
            stop_after,
            progress: false,
            minilm_dir: minilm(),
        }
    }

    #[test]
    fn resume_after_an_interruption_matches_the_uninterrupted_run() {
        let mc = OdgModelConfig::tiny_for_tests();
        let tc = tiny_train_config();
        let data = TrainData {
            coverage: examples(&mc, 5, 1, true),
            alignment: examples(&mc, 3, 2, false),
        };
        let a = tempfile::tempdir().expect("tempdir");
        let b = tempfile::tempdir().expect("tempdir");
        let whole = train(&mc, &tc, &data, &options(a.path(), false, None)).expect("whole run");
        assert_eq!(whole.global_step, 6);
        let part = train(&mc, &tc, &data, &options(b.path(), false, Some(3))).expect("first part");
        assert_eq!(part.global_step, 3);
        let rest = train(&mc, &tc, &data, &options(b.path(), true, None)).expect("resumed part");
        assert_eq!(rest.global_step, 6);
        let wa = snapshot(&whole.model);
        let wb = snapshot(&rest.model);
        assert_eq!(wa.len(), wb.len());
        let mut max_diff = 0f32;
        for (k, ta) in &wa {
            let tb = &wb[k];
            for (x, y) in ta.values.iter().zip(&tb.values) {
                max_diff = max_diff.max((x - y).abs());
            }
        }
        assert!(max_diff <= 1e-6, "resumed weights differ by {max_diff}");
        // The run changed the weights at all (else equality would be trivial).
        let c = tempfile::tempdir().expect("tempdir");
        let init = snapshot(
            &train(&mc, &tc, &data, &options(c.path(), false, Some(0)))
                .expect("init")
                .model,
        );
        let moved = wa.iter().any(|(k, t)| {
            t.values
                .iter()
                .zip(&init[k].values)
                .any(|(x, y)| (x - y).abs() > 1e-5)
        });
        assert!(moved, "training did not change any weight");
        let interface_moved = wa
            .iter()
            .filter(|(k, _)| k.starts_with("encoder."))
            .any(|(k, t)| {
                t.values
                    .iter()
                    .zip(&init[k].values)
                    .any(|(x, y)| (x - y).abs() > 1e-7)
            });
        assert!(
            interface_moved,
            "the interface never trained after the frozen stage"
        );
        // metrics.jsonl of the resumed run has steps 1..=6 once each.
        let text = std::fs::read_to_string(b.path().join("metrics.jsonl")).expect("metrics");
        let steps: Vec<u64> = text
            .lines()
            .map(|l| {
                serde_json::from_str::<serde_json::Value>(l).expect("json")["step"]
                    .as_u64()
                    .expect("step")
            })
            .collect();
        assert_eq!(steps, vec![1, 2, 3, 4, 5, 6]);
    }

    #[test]
    fn frozen_stage_keeps_the_interface_and_clipping_bounds_the_global_norm() {
        let mc = OdgModelConfig::tiny_for_tests();
        let mut tc = tiny_train_config();
        tc.coverage.steps = 2;
        tc.alignment.steps = 0;
        tc.frozen_steps = 2;
        tc.grad_clip_global_norm = 1e-3;
        let data = TrainData {
            coverage: examples(&mc, 4, 3, true),
            alignment: vec![],
        };
        let dir = tempfile::tempdir().expect("tempdir");
        // Step 0 checkpoint = the initial weights; the resumed run starts from exactly them.
        let start = train(&mc, &tc, &data, &options(dir.path(), false, Some(0))).expect("init");
        let init = snapshot(&start.model);
        let out = train(&mc, &tc, &data, &options(dir.path(), true, None)).expect("run");
        let now = snapshot(&out.model);
        let changed = |prefix: &str| {
            now.iter()
                .filter(|(k, _)| k.starts_with(prefix))
                .any(|(k, t)| t.values.iter().zip(&init[k].values).any(|(x, y)| x != y))
        };
        assert!(!changed("encoder."), "the interface moved while frozen");
        assert!(changed("dit."), "the action head did not move");
        assert!(changed("pointnet."), "PointNet++ did not move");
        let last = out.last.expect("a step ran");
        assert!(
            last.optimizer.grad_norm > 1e-3,
            "gradient too small to test clipping"
        );
        let clipped = last.optimizer.grad_norm * last.optimizer.clip_scale;
        assert!(
            (clipped - 1e-3).abs() < 1e-5,
            "clipped global norm {clipped}"
        );
        assert_eq!(last.lr_interface, 0.0);
    }

    #[test]
    fn bad_examples_and_foreign_checkpoints_are_named() {
        let mc = OdgModelConfig::tiny_for_tests();
        let mut tc = tiny_train_config();
        tc.coverage.steps = 1;
        tc.alignment.steps = 0;
        let mut data = TrainData {
            coverage: examples(&mc, 2, 4, false),
            alignment: vec![],
        };
        let dir = tempfile::tempdir().expect("tempdir");
        let mut pts = (*data.coverage[1].points).clone();
        pts[7] = f32::NAN;
        data.coverage[1].points = Arc::new(pts);
        let e = train(&mc, &tc, &data, &options(dir.path(), false, None))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("example 1") && e.contains("points") && e.contains("NaN"),
            "{e}"
        );
        data.coverage[1].points = data.coverage[0].points.clone();
        data.coverage[0].instruction = "   ".into();
        let e = train(&mc, &tc, &data, &options(dir.path(), false, None))
            .unwrap_err()
            .to_string();
        assert!(e.contains("instruction is empty"), "{e}");
        data.coverage[0].instruction = "x".repeat(10_000);
        let e = train(&mc, &tc, &data, &options(dir.path(), false, None))
            .unwrap_err()
            .to_string();
        assert!(e.contains("10000 characters"), "{e}");
        data.coverage[0].instruction = "lift it".into();
        let out = train(&mc, &tc, &data, &options(dir.path(), false, None)).expect("run");
        // Same weights under another configuration's model.json: refused, naming a tensor.
        let other = dir.path().join("other");
        std::fs::create_dir_all(&other).expect("mkdir");
        std::fs::copy(
            out.checkpoint_dir.join("model.safetensors"),
            other.join("model.safetensors"),
        )
        .expect("copy");
        let mut meta = out.checkpoint.clone();
        meta.config.dit.hidden_size = 48;
        std::fs::write(
            other.join("model.json"),
            serde_json::to_string(&meta).expect("json"),
        )
        .expect("write");
        let e = crate::checkpoint::load_model(&other, &Device::flex())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("another model configuration") && e.contains("dit."),
            "{e}"
        );
        // The checkpoint itself loads.
        crate::checkpoint::load_model(&out.checkpoint_dir, &Device::flex())
            .expect("own checkpoint loads");
    }

    #[test]
    fn the_trainer_trains_a_qwen3_vl_model_and_its_backbone_in_the_interface_group() {
        let tc = tiny_train_config();
        for trainable in [true, false] {
            let mc = crate::fixture::tiny_qwen3_vl_config(trainable).expect("fixture config");
            let data = TrainData {
                coverage: examples(&mc, 4, 5, true),
                alignment: examples(&mc, 2, 6, false),
            };
            let dir = tempfile::tempdir().expect("tempdir");
            let out = train(&mc, &tc, &data, &options(dir.path(), false, None))
                .expect("qwen3-vl training run");
            assert_eq!(out.global_step, 6);
            let last = out.last.as_ref().expect("steps ran");
            assert!(last.loss.total.is_finite(), "loss {}", last.loss.total);
            // The fixture's weights as loaded, against what training left.
            let before = snapshot(&OdgModel::try_new(&mc, &Device::flex()).expect("builds"));
            let after = snapshot(&out.model);
            let backbone_changed = before
                .iter()
                .filter(|(k, _)| k.starts_with("qwen3_vl."))
                .filter(|(k, v)| after[*k].values != v.values)
                .count();
            if trainable {
                assert!(backbone_changed > 0, "a trainable backbone was not updated");
            } else {
                assert_eq!(backbone_changed, 0, "a frozen backbone was updated");
            }
            let reloaded = crate::checkpoint::load_model(&out.checkpoint_dir, &Device::flex())
                .expect("checkpoint loads");
            assert_eq!(reloaded.0.config, mc);
        }
    }
}
