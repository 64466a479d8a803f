//! Training DexGraspNet 2.0* with the project's optimiser (`odg_train::optimizer::GroupedAdamW`:
//! AdamW, global-norm clipping), its warmup + cosine schedule, and a resumable checkpoint:
//!
//! | file | content |
//! |---|---|
//! | `model.safetensors` | every parameter, f32, by module path |
//! | `dgn2.json` | [`Dgn2Meta`]: format tag, model config, pose statistics, joint limits |
//! | `optimizer.safetensors` | AdamW moments `m.<path>`, `v.<path>` |
//! | `train_state.json` | [`Dgn2TrainState`]: step, per-parameter update counts, training config, data fingerprint |
//!
//! `L = w_g L_graspness + w_p L_pose + w_q L_joints`: the project's affordance loss (focal +
//! Dice) between the graspness logits and the grasp's contact labels; the DDPM denoising MSE (x₀) of the
//! wrist pose at the example's seed; the joint MSE (each joint over its range) of the joint MLP
//! fed the ground-truth wrist pose (teacher forcing, as in DexGraspNet 2.0).
//!
//! Every random draw of step `s` (batch, seeds, diffusion steps and noise) comes from
//! generators seeded with `(seed, s)`, so a resumed run equals the uninterrupted one.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use burn::optim::GradientsParams;
use burn::prelude::*;
use burn::tensor::TensorData;
use odg_model::data::ActionNormalizer;
use odg_model::training::loss::affordance_loss;
use odg_train::optimizer::{GroupedAdamW, MomentState, ParamGroup};
use odg_train::params::{HostTensor, load_into, load_safetensors, save_safetensors, snapshot};
use odg_train::schedule::WarmupCosine;
use rand::Rng;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::config::{Dgn2Config, Dgn2TrainConfig, NUM_JOINTS, POSE_DIM};
use super::data::{Dgn2Example, SentenceEncoder};
use super::diffusion::{NoiseSchedule, diffusion_loss, draw_noise};
use super::error::{Dgn2Error, Result};
use super::model::Dgn2Model;

/// Format tag of `dgn2.json`.
pub const FORMAT: &str = "opendexgrasp.dgn2/1";
/// Model weights file.
pub const WEIGHTS_FILE: &str = "model.safetensors";
/// Metadata file.
pub const META_FILE: &str = "dgn2.json";
/// Optimiser moments.
pub const OPTIMIZER_FILE: &str = "optimizer.safetensors";
/// Training state.
pub const STATE_FILE: &str = "train_state.json";

/// What inference needs beside the weights (`dgn2.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dgn2Meta {
    /// [`FORMAT`].
    pub format: String,
    /// The model configuration.
    pub config: Dgn2Config,
    /// Mean / std of the 9-D wrist pose `[t − p_seed (m), rot6d]` (seed = each training
    /// grasp's highest-contact point).
    pub pose_normalizer: ActionNormalizer,
    /// Joint limits `(lo, hi)` in radians, MJCF order (the hand the data was made with).
    pub joint_limits_rad: Vec<(f64, f64)>,
}

/// `train_state.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dgn2TrainState {
    /// Steps done.
    pub step: u64,
    /// AdamW updates per parameter path.
    pub param_steps: BTreeMap<String, u64>,
    /// The training configuration.
    pub train_config: Dgn2TrainConfig,
    /// Fingerprint of the examples (grasps, instructions, labels).
    pub data_fingerprint: String,
}

/// Where the run goes and how it reports.
#[derive(Debug, Clone)]
pub struct Dgn2TrainOptions {
    /// Output folder: `checkpoint/`, `metrics.jsonl`.
    pub out_dir: PathBuf,
    /// Continue from `out_dir/checkpoint` when it exists.
    pub resume: bool,
    /// Stop (after saving) once this many steps are done (tests of resume).
    pub stop_after: Option<u64>,
    /// Show a progress bar.
    pub progress: bool,
    /// all-MiniLM-L6-v2 folder.
    pub minilm_dir: PathBuf,
}

/// Losses of one step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Dgn2Losses {
    /// Weighted total.
    pub total: f64,
    /// Focal + Dice graspness loss.
    pub graspness: f64,
    /// DDPM denoising MSE (x₀-prediction) of the wrist pose.
    pub pose: f64,
    /// Joint MSE over the joint ranges.
    pub joints: f64,
}

/// One line of `metrics.jsonl`.
#[derive(Debug, Clone, Serialize)]
pub struct Dgn2MetricsLine {
    /// Steps done after this one.
    pub step: u64,
    /// Its losses.
    pub loss: Dgn2Losses,
    /// Learning rate of the heads.
    pub lr_heads: f64,
    /// Global gradient norm before clipping.
    pub grad_norm: f64,
    /// Clip factor applied.
    pub clip_scale: f64,
    /// Seconds of the step.
    pub seconds: f64,
}

/// What [`train_dgn2`] returns.
#[derive(Debug)]
pub struct Dgn2TrainOutcome {
    /// The trained model (on the autodiff device).
    pub model: Dgn2Model,
    /// Its metadata.
    pub meta: Dgn2Meta,
    /// Steps done.
    pub steps: u64,
    /// Losses of every step run in this call, in order.
    pub losses: Vec<Dgn2Losses>,
    /// The checkpoint folder.
    pub checkpoint_dir: PathBuf,
}

fn mix(a: u64, b: u64, c: u64) -> u64 {
    // splitmix64 over the three words: distinct streams per (seed, step, purpose).
    let mut z = a ^ b.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ c.wrapping_mul(0xD1B5_4A32_D192_ED03);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Example indices of step `step`: epoch-wise shuffles seeded by `(seed, epoch)`.
fn batch_indices(seed: u64, step: u64, batch: usize, n: usize) -> Vec<usize> {
    let mut out = Vec::with_capacity(batch);
    let mut cached: Option<(u64, Vec<usize>)> = None;
    for i in 0..batch as u64 {
        let k = step * batch as u64 + i;
        let epoch = k / n as u64;
        if cached.as_ref().is_none_or(|(e, _)| *e != epoch) {
            let mut perm: Vec<usize> = (0..n).collect();
            perm.shuffle(&mut ChaCha8Rng::seed_from_u64(mix(seed, epoch, 1000)));
            cached = Some((epoch, perm));
        }
        out.push(cached.as_ref().expect("set above").1[(k % n as u64) as usize]);
    }
    out
}

/// Indices of the `k` highest contact labels (ties → lower index); empty if every label is 0.
fn top_contacts(contact: &[f32], k: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..contact.len()).filter(|&i| contact[i] > 0.0).collect();
    order.sort_by(|&a, &b| contact[b].total_cmp(&contact[a]).then(a.cmp(&b)));
    order.truncate(k);
    order
}

fn point_xyz(points: &[f32], i: usize) -> [f64; 3] {
    [
        points[i * 6] as f64,
        points[i * 6 + 1] as f64,
        points[i * 6 + 2] as f64,
    ]
}

fn nearest_point(points: &[f32], p: [f64; 3]) -> usize {
    let n = points.len() / 6;
    (0..n)
        .min_by(|&a, &b| {
            let d = |i: usize| {
                let q = point_xyz(points, i);
                (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2) + (q[2] - p[2]).powi(2)
            };
            d(a).total_cmp(&d(b))
        })
        .expect("validated: clouds are non-empty")
}

/// The seed of a training example: drawn among its `top_k` highest-contact points, or (no
/// contact at all) the point nearest the hand root.
fn training_seed(e: &Dgn2Example, top_k: usize, rng: &mut ChaCha8Rng) -> usize {
    let top = top_contacts(&e.contact, top_k);
    if top.is_empty() {
        nearest_point(&e.points, e.grasp.translation_m)
    } else {
        top[rng.random_range(0..top.len())]
    }
}

/// The 9-D wrist pose `[t − p_seed, rot6d]` of `e` at point `seed` (canonical 6D rotation).
pub fn relative_pose(e: &Dgn2Example, seed: usize) -> Vec<f64> {
    let p = point_xyz(&e.points, seed);
    let g = e.grasp.try_canonical().unwrap_or(e.grasp);
    let mut v = Vec::with_capacity(POSE_DIM);
    for k in 0..3 {
        v.push(g.translation_m[k] - p[k]);
    }
    v.extend_from_slice(&g.rot6d.0);
    v
}

/// Pose statistics over the examples, each at its highest-contact point.
pub fn pose_normalizer(examples: &[Dgn2Example]) -> Result<ActionNormalizer> {
    let poses: Vec<Vec<f64>> = examples
        .iter()
        .map(|e| {
            let top = top_contacts(&e.contact, 1);
            let seed = top
                .first()
                .copied()
                .unwrap_or_else(|| nearest_point(&e.points, e.grasp.translation_m));
            relative_pose(e, seed)
        })
        .collect();
    Ok(ActionNormalizer::try_from_actions(&poses)?)
}

/// The loss of one batch (the model on an autodiff device for training; any device to
/// evaluate). `rng` draws the seeds and the diffusion steps and noise.
pub fn batch_loss(
    model: &Dgn2Model,
    meta: &Dgn2Meta,
    schedule: &NoiseSchedule,
    batch: &[&Dgn2Example],
    text: &mut SentenceEncoder,
    rng: &mut ChaCha8Rng,
    device: &Device,
) -> Result<(Tensor<1>, Dgn2Losses)> {
    let c = &meta.config;
    let b = batch.len();
    let n = c.num_points;
    let points: Vec<f32> = batch
        .iter()
        .flat_map(|e| e.points.iter().copied())
        .collect();
    let labels: Vec<f32> = batch
        .iter()
        .flat_map(|e| e.contact.iter().copied())
        .collect();
    let seeds: Vec<usize> = batch
        .iter()
        .map(|e| training_seed(e, c.train_seed_top_k, rng))
        .collect();
    let poses: Vec<f32> = batch
        .iter()
        .zip(&seeds)
        .flat_map(|(e, &s)| meta.pose_normalizer.normalize(&relative_pose(e, s)))
        .map(|v| v as f32)
        .collect();
    let joints: Vec<f32> = batch
        .iter()
        .flat_map(|e| e.grasp.joints_rad.iter().map(|&q| q as f32))
        .collect();
    let draw = draw_noise(schedule, b, rng);
    let texts: Vec<&str> = batch.iter().map(|e| e.instruction.as_str()).collect();
    let text_emb = text.batch(&texts, device);
    let points = Tensor::<3>::from_data(TensorData::new(points, [b, n, 6]), device);
    let enc = model.encode(c, points, text_emb)?;
    let labels = Tensor::<2>::from_data(TensorData::new(labels, [b, n]), device);
    let l_grasp = affordance_loss(
        enc.graspness_logits,
        labels,
        c.loss.focal_alpha,
        c.loss.focal_gamma,
        c.loss.dice,
    );
    let cond = model.seed_condition(enc.fused, &seeds, 1);
    let x0 = Tensor::<2>::from_data(TensorData::new(poses, [b, POSE_DIM]), device);
    let l_pose = diffusion_loss(
        &model.dit.denoiser,
        schedule,
        x0.clone(),
        cond.clone(),
        &draw,
    );
    let q_hat = model.dit.joints.forward(cond, x0, &meta.joint_limits_rad);
    let q = Tensor::<2>::from_data(TensorData::new(joints, [b, NUM_JOINTS]), device);
    let (_, range) = super::joints::limit_tensors(&meta.joint_limits_rad, device);
    let l_joints = ((q_hat - q) / range.clamp_min(1e-6)).powi_scalar(2).mean();
    let total = l_grasp.clone().mul_scalar(c.loss.graspness)
        + l_pose.clone().mul_scalar(c.loss.pose)
        + l_joints.clone().mul_scalar(c.loss.joints);
    let scalar = |t: &Tensor<1>| -> f64 {
        t.clone()
            .into_data()
            .convert::<f64>()
            .try_to_vec::<f64>()
            .expect("f64")[0]
    };
    let losses = Dgn2Losses {
        total: scalar(&total),
        graspness: scalar(&l_grasp),
        pose: scalar(&l_pose),
        joints: scalar(&l_joints),
    };
    Ok((total, losses))
}

fn fingerprint(examples: &[Dgn2Example]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |x: u64| h = mix(h, x, 1);
    eat(examples.len() as u64);
    for e in examples {
        for a in e.grasp.to_vec() {
            eat(a.to_bits());
        }
        for b in e.instruction.bytes() {
            eat(b as u64);
        }
        for (i, v) in e.contact.iter().enumerate().step_by(17) {
            eat(i as u64 ^ v.to_bits() as u64);
        }
        for v in e.points.iter().step_by(31) {
            eat(v.to_bits() as u64);
        }
    }
    format!("{h:016x}")
}

/// Saves weights and metadata (what inference needs) into `dir`.
pub fn save_model(dir: &Path, model: &Dgn2Model, meta: &Dgn2Meta) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(Dgn2Error::io(dir))?;
    save_safetensors(&dir.join(WEIGHTS_FILE), &snapshot(model), None)?;
    let path = dir.join(META_FILE);
    let json = serde_json::to_string_pretty(meta).expect("meta serialises");
    std::fs::write(&path, json).map_err(Dgn2Error::io(&path))
}

/// Loads a checkpoint folder's `dgn2.json` and `model.safetensors` onto `device`.
///
/// Errors: [`Dgn2Error::Checkpoint`] naming the file when one is missing, not of this format,
/// or holds weights of another configuration.
pub fn load_model(dir: &Path, device: &Device) -> Result<(Dgn2Meta, Dgn2Model)> {
    let path = dir.join(META_FILE);
    let text = std::fs::read_to_string(&path).map_err(|e| Dgn2Error::Checkpoint {
        path: path.clone(),
        reason: format!(
            "cannot read ({e}): pass a folder written by `baseline train --method dgn2`"
        ),
    })?;
    let meta: Dgn2Meta = serde_json::from_str(&text).map_err(|e| Dgn2Error::Checkpoint {
        path: path.clone(),
        reason: format!("not a DexGraspNet 2.0* metadata file: {e}"),
    })?;
    if meta.format != FORMAT {
        return Err(Dgn2Error::Checkpoint {
            path,
            reason: format!("format {:?}, expected {FORMAT:?}", meta.format),
        });
    }
    if meta.pose_normalizer.dim() != POSE_DIM || meta.joint_limits_rad.len() != NUM_JOINTS {
        return Err(Dgn2Error::Checkpoint {
            path,
            reason: format!(
                "pose statistics of {} dimensions and {} joint limits, expected {POSE_DIM} and {NUM_JOINTS}",
                meta.pose_normalizer.dim(),
                meta.joint_limits_rad.len()
            ),
        });
    }
    let model = Dgn2Model::try_new(&meta.config, device)?;
    let wpath = dir.join(WEIGHTS_FILE);
    if !wpath.is_file() {
        return Err(Dgn2Error::Checkpoint {
            path: wpath,
            reason: "missing".into(),
        });
    }
    let tensors = load_safetensors(&wpath)?;
    let model = load_into(model, &tensors, &wpath)?;
    Ok((meta, model))
}

fn save_training(
    dir: &Path,
    model: &Dgn2Model,
    meta: &Dgn2Meta,
    optimizer: &GroupedAdamW,
    state: &Dgn2TrainState,
) -> Result<()> {
    save_model(dir, model, meta)?;
    let mut moments = BTreeMap::new();
    for (k, s) in &optimizer.state {
        let shape = vec![s.m.len()];
        moments.insert(
            format!("m.{k}"),
            HostTensor {
                shape: shape.clone(),
                values: s.m.clone(),
            },
        );
        moments.insert(
            format!("v.{k}"),
            HostTensor {
                shape,
                values: s.v.clone(),
            },
        );
    }
    save_safetensors(&dir.join(OPTIMIZER_FILE), &moments, None)?;
    let path = dir.join(STATE_FILE);
    let tmp = path.with_extension("json.tmp");
    std::fs::write(
        &tmp,
        serde_json::to_string_pretty(state).expect("state serialises"),
    )
    .map_err(Dgn2Error::io(&tmp))?;
    std::fs::rename(&tmp, &path).map_err(Dgn2Error::io(&path))
}

fn load_optimizer(
    dir: &Path,
    state: &Dgn2TrainState,
    tc: &Dgn2TrainConfig,
) -> Result<GroupedAdamW> {
    let path = dir.join(OPTIMIZER_FILE);
    let moments = load_safetensors(&path)?;
    let mut opt = GroupedAdamW::new(tc.adamw);
    for (k, &t) in &state.param_steps {
        let (Some(m), Some(v)) = (
            moments.get(&format!("m.{k}")),
            moments.get(&format!("v.{k}")),
        ) else {
            return Err(Dgn2Error::Checkpoint {
                path,
                reason: format!("no AdamW moments for {k}"),
            });
        };
        opt.state.insert(
            k.clone(),
            MomentState {
                m: m.values.clone(),
                v: v.values.clone(),
                t,
            },
        );
    }
    Ok(opt)
}

/// Trains on `examples` and writes `out_dir/checkpoint` and `out_dir/metrics.jsonl`.
/// `joint_limits_rad`: the hand's 22 joint limits (`odg_hand::HandModel::joint_limits_rad`).
///
/// Errors: invalid configs (field named), a bad example (index and field named), MiniLM
/// missing (run `bash scripts/setup`), a resume with other settings or data.
pub fn train_dgn2(
    config: &Dgn2Config,
    tc: &Dgn2TrainConfig,
    examples: &[Dgn2Example],
    joint_limits_rad: &[(f64, f64)],
    options: &Dgn2TrainOptions,
) -> Result<Dgn2TrainOutcome> {
    config.validate()?;
    tc.validate()?;
    if examples.is_empty() {
        return Err(Dgn2Error::NoTrainingData {
            path: options.out_dir.clone(),
            reason: "no training examples were given".into(),
        });
    }
    if joint_limits_rad.len() != NUM_JOINTS
        || joint_limits_rad
            .iter()
            .any(|(lo, hi)| !(lo.is_finite() && hi.is_finite() && lo <= hi))
    {
        return Err(Dgn2Error::BadInput {
            what: "joint_limits_rad".into(),
            reason: format!("{joint_limits_rad:?}, expected {NUM_JOINTS} finite (lo <= hi) pairs"),
        });
    }
    for (i, e) in examples.iter().enumerate() {
        e.validate(i, config.num_points)?;
    }
    let device = Device::flex().autodiff();
    let fp = fingerprint(examples);
    let ckpt_dir = options.out_dir.join("checkpoint");
    std::fs::create_dir_all(&options.out_dir).map_err(Dgn2Error::io(&options.out_dir))?;
    let resuming = options.resume && ckpt_dir.join(STATE_FILE).is_file();
    let (meta, mut model, mut optimizer, mut step) = if resuming {
        let (meta, model) = load_model(&ckpt_dir, &device)?;
        let spath = ckpt_dir.join(STATE_FILE);
        let text = std::fs::read_to_string(&spath).map_err(Dgn2Error::io(&spath))?;
        let state: Dgn2TrainState =
            serde_json::from_str(&text).map_err(|e| Dgn2Error::Checkpoint {
                path: spath.clone(),
                reason: e.to_string(),
            })?;
        let mismatch = |reason: &str| Dgn2Error::ResumeMismatch {
            path: ckpt_dir.clone(),
            reason: reason.into(),
        };
        if meta.config != *config {
            return Err(mismatch(
                "the checkpoint's model config differs from the requested one",
            ));
        }
        if state.train_config != *tc {
            return Err(mismatch(
                "the checkpoint's training config differs from the requested one",
            ));
        }
        if state.data_fingerprint != fp {
            return Err(mismatch("the checkpoint was trained on other data"));
        }
        let opt = load_optimizer(&ckpt_dir, &state, tc)?;
        (meta, model, opt, state.step)
    } else {
        let meta = Dgn2Meta {
            format: FORMAT.into(),
            config: config.clone(),
            pose_normalizer: pose_normalizer(examples)?,
            joint_limits_rad: joint_limits_rad.to_vec(),
        };
        // Parameter init draws from burn's device generator: seed it for a reproducible start.
        device.seed(mix(tc.seed, 0, 7));
        let model = Dgn2Model::try_new(config, &device)?;
        (meta, model, GroupedAdamW::new(tc.adamw), 0)
    };
    let metrics_path = options.out_dir.join("metrics.jsonl");
    let kept: Vec<String> = std::fs::read_to_string(&metrics_path)
        .unwrap_or_default()
        .lines()
        .filter(|l| {
            serde_json::from_str::<serde_json::Value>(l)
                .ok()
                .and_then(|v| v["step"].as_u64())
                .is_some_and(|s| s <= step)
        })
        .map(str::to_string)
        .collect();
    let mut metrics = std::fs::File::create(&metrics_path).map_err(Dgn2Error::io(&metrics_path))?;
    for l in kept {
        writeln!(metrics, "{l}").map_err(Dgn2Error::io(&metrics_path))?;
    }
    let mut text = SentenceEncoder::load(&options.minilm_dir)?;
    let schedule = NoiseSchedule::cosine(config.diffusion.train_steps);
    let lr_schedule = WarmupCosine {
        warmup_steps: tc.warmup_steps,
        total_steps: tc.steps,
        min_ratio: tc.min_lr_ratio,
    };
    let bar = indicatif::ProgressBar::new(tc.steps);
    if !options.progress {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "dgn2 {bar:30} {pos}/{len} steps  {msg}  eta {eta}",
        )
        .expect("static template"),
    );
    bar.set_position(step);
    let save = |model: &Dgn2Model, optimizer: &GroupedAdamW, step: u64| -> Result<()> {
        let state = Dgn2TrainState {
            step,
            param_steps: optimizer
                .state
                .iter()
                .map(|(k, s)| (k.clone(), s.t))
                .collect(),
            train_config: tc.clone(),
            data_fingerprint: fp.clone(),
        };
        save_training(&ckpt_dir, model, &meta, optimizer, &state)
    };
    let mut losses = Vec::new();
    while step < tc.steps {
        if options.stop_after.is_some_and(|s| step >= s) {
            break;
        }
        let started = Instant::now();
        let idx = batch_indices(tc.seed, step, tc.batch_size, examples.len());
        let picked: Vec<&Dgn2Example> = idx.iter().map(|&i| &examples[i]).collect();
        let mut rng = ChaCha8Rng::seed_from_u64(mix(tc.seed, step, 3));
        let (total, values) = batch_loss(
            &model, &meta, &schedule, &picked, &mut text, &mut rng, &device,
        )?;
        let grads = GradientsParams::from_grads(total.backward(), &model);
        let factor = lr_schedule.factor(step);
        let (m, stats) = optimizer.step(
            model,
            &grads,
            |g| match g {
                ParamGroup::PointNet => tc.lr_backbone * factor,
                _ => tc.lr_heads * factor,
            },
            &[],
            tc.grad_clip_global_norm,
        );
        model = m;
        step += 1;
        let line = Dgn2MetricsLine {
            step,
            loss: values,
            lr_heads: tc.lr_heads * factor,
            grad_norm: stats.grad_norm,
            clip_scale: stats.clip_scale,
            seconds: started.elapsed().as_secs_f64(),
        };
        writeln!(
            metrics,
            "{}",
            serde_json::to_string(&line).expect("metrics serialise")
        )
        .map_err(Dgn2Error::io(&metrics_path))?;
        bar.set_position(step);
        bar.set_message(format!(
            "loss {:.4} (grasp {:.3} pose {:.3} joints {:.4})",
            values.total, values.graspness, values.pose, values.joints
        ));
        losses.push(values);
        if step % tc.checkpoint_every == 0 {
            save(&model, &optimizer, step)?;
        }
    }
    save(&model, &optimizer, step)?;
    bar.finish_and_clear();
    Ok(Dgn2TrainOutcome {
        model,
        meta,
        steps: step,
        losses,
        checkpoint_dir: ckpt_dir,
    })
}
