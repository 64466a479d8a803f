//! Generate: a loaded checkpoint samples grasps by Euler integration of the flow and predicts
//! the per-point affordance; stage timings and the sampling FLOP count for benchmarks.

use crate::input::{ObjectInput, check_points};
use crate::{InferError, Result};
use burn::prelude::*;
use burn::tensor::TensorData;
use burn::tensor::activation::sigmoid;
use odg_core::GraspAction;
use odg_model::config::OdgModelConfig;
use odg_model::model::encoder::qwen3_vl::Qwen3VlPrompter;
use odg_model::model::encoder::text::InstructionEncoder;
use odg_model::model::{EncodedObservation, Observation, OdgModel};
use odg_model::training::Checkpoint;
use rayon::prelude::*;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How a generator turns an instruction into model input.
pub(crate) enum InstructionInput {
    /// `minilm-views`: frozen MiniLM token states.
    MiniLm(InstructionEncoder),
    /// `qwen3-vl`: the chat prompt's token ids (the backbone runs inside the model).
    Qwen3Vl(Qwen3VlPrompter),
}

/// A loaded checkpoint and the frozen instruction encoder (or the Qwen3-VL prompt builder).
pub struct Generator {
    /// Config + action statistics.
    pub checkpoint: Checkpoint,
    pub(crate) model: OdgModel,
    pub(crate) text: InstructionInput,
    pub(crate) device: Device,
    /// The checkpoint folder.
    pub dir: PathBuf,
    /// Row chunks the Euler loop is split into, run on rayon's pool (default: rayon's thread
    /// count, i.e. the cores). burn-flex runs matmuls this small on one thread, so without
    /// the split a request uses one core. 1 = no split.
    pub sampling_threads: usize,
}

impl std::fmt::Debug for Generator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Generator")
            .field("dir", &self.dir)
            .finish_non_exhaustive()
    }
}

/// What [`Generator::generate`] returns.
#[derive(Debug, Clone)]
pub struct Generated {
    /// The grasps, object frame.
    pub actions: Vec<GraspAction>,
    /// Per-point affordance `m̂ ∈ [0, 1]`, in `ObjectInput::points` order.
    pub affordance: Vec<f32>,
}

impl Generator {
    /// Loads a checkpoint folder and MiniLM (`odg_core::paths::minilm_dir()`).
    pub fn load(dir: &Path) -> Result<Generator> {
        let device = Device::flex();
        let (checkpoint, model) = odg_train::checkpoint::load_model(dir, &device)?;
        let text = match &checkpoint.config.encoder {
            // `from_config` honours the checkpoint's `text_init` (pretrained or seeded random).
            odg_model::config::EncoderConfig::MinilmViews(e) => InstructionInput::MiniLm(
                InstructionEncoder::from_config(e, &odg_core::paths::minilm_dir(), &device)?,
            ),
            odg_model::config::EncoderConfig::Qwen3Vl(_) => {
                InstructionInput::Qwen3Vl(model.prompter(&checkpoint.config)?)
            }
        };
        Ok(Generator {
            checkpoint,
            model,
            text,
            device,
            dir: dir.into(),
            sampling_threads: rayon::current_num_threads(),
        })
    }

    /// The views' side in pixels this model takes.
    pub fn view_size_px(&self) -> u32 {
        self.model.expected_view_shape()[2] as u32
    }

    /// Points the model takes.
    pub fn num_points(&self) -> usize {
        self.checkpoint.config.num_points
    }

    /// `n` grasps for `instruction` on `object` (seeded), with `views` from [`render_views`]
    /// or [`load_views`]; 32 (the config's) Euler steps.
    ///
    /// The observation is encoded once (MiniLM, views, PointNet++, DiT keys/values) and shared
    /// by the `n` samples; the same seed gives the same grasps whatever
    /// [`Generator::sampling_threads`] is.
    pub fn generate(
        &self,
        object: &ObjectInput,
        views: &[f32],
        instruction: &str,
        n: usize,
        seed: u64,
    ) -> Result<Generated> {
        Ok(self.generate_timed(object, views, instruction, n, seed)?.0)
    }

    /// [`Generator::generate`] and the wall time of each stage.
    pub fn generate_timed(
        &self,
        object: &ObjectInput,
        views: &[f32],
        instruction: &str,
        n: usize,
        seed: u64,
    ) -> Result<(Generated, StageTimes)> {
        odg_train::batch::check_instruction(instruction).map_err(InferError::BadInstruction)?;
        if n == 0 || n > 256 {
            return Err(InferError::BadCount(n));
        }
        check_points(&object.id, &object.points)?;
        let np = self.num_points();
        if object.points.len() != np {
            return Err(InferError::Model(odg_model::ModelError::BadInputShape {
                name: "points".into(),
                found: vec![object.points.len(), 6],
                expected: format!("[{np}, 6]"),
            }));
        }
        let [v, c, h, w] = self.model.expected_view_shape();
        if views.len() != v * c * h * w {
            return Err(InferError::Views {
                path: PathBuf::from("<views>"),
                reason: format!("{} values, expected {v}×{c}×{h}×{w}", views.len()),
            });
        }
        let started = Instant::now();
        let mut times = StageTimes::default();
        // One observation (batch 1): MiniLM, the view encoder and fusion, PointNet++ and the
        // DiT keys/values run once per request and are shared by the n samples.
        let points = Tensor::from_data(
            TensorData::new(
                object
                    .points
                    .iter()
                    .flatten()
                    .copied()
                    .collect::<Vec<f32>>(),
                [1, np, 6],
            ),
            &self.device,
        );
        let views = Tensor::from_data(
            TensorData::new(views.to_vec(), [1, v, c, h, w]),
            &self.device,
        );
        let obs = match &self.text {
            InstructionInput::MiniLm(encoder) => {
                let (text_hidden, text_valid) = encoder.encode(&[instruction], &self.device);
                Observation {
                    points,
                    views,
                    text_hidden,
                    text_valid,
                    qwen3_vl_prompt: None,
                }
            }
            InstructionInput::Qwen3Vl(prompter) => {
                Observation::with_prompt(points, views, prompter.prompt(&[instruction]))
            }
        };
        times.text_s = lap(&started, 0.0);
        let conditioning = self.model.encode_conditioning(&obs)?;
        sync(&conditioning.hidden_states[conditioning.hidden_states.len() - 1]);
        times.encoder_s = lap(&started, times.text_s);
        let points = self.model.pointnet.encode(obs.points.clone());
        sync(&points.token);
        times.pointnet_s = lap(&started, times.text_s + times.encoder_s);
        let dit_context = self.model.dit.context(
            &conditioning.hidden_states,
            conditioning.valid.clone(),
            (points.level2.xyz.clone(), points.level2.features.clone()),
        );
        for kv in dit_context.key_values.iter().flatten() {
            sync(&kv.value);
        }
        let encoded = EncodedObservation {
            conditioning,
            points,
            dit_context,
        };
        times.context_tokens = encoded.conditioning.hidden_states[0].dims()[1];
        let before_sampling = started.elapsed().as_secs_f64();
        times.dit_context_s = before_sampling - (times.text_s + times.encoder_s + times.pointnet_s);

        let steps = self.checkpoint.config.flow.num_euler_steps;
        let noise = odg_model::inference::initial_noise(
            n,
            self.checkpoint.action_normalizer.dim(),
            seed,
            &self.device,
        );
        let normalized = self.integrate(&encoded, noise, steps)?;
        let raw =
            odg_model::inference::denormalize_rows(normalized, &self.checkpoint.action_normalizer);
        let after_sampling = started.elapsed().as_secs_f64();
        times.sampling_s = after_sampling - before_sampling;
        let actions = raw
            .iter()
            .enumerate()
            .map(|(i, a)| {
                GraspAction::try_from_slice(a, &format!("sampled grasp {i}"))
                    .and_then(|g| g.try_canonical())
                    .map_err(|e| InferError::Hand(e.to_string()))
            })
            .collect::<Result<Vec<_>>>()?;
        let affordance = sigmoid(self.model.affordance_logits(&encoded))
            .into_data()
            .convert::<f32>()
            .try_into_vec::<f32>()
            .expect("affordance to f32");
        times.affordance_s = started.elapsed().as_secs_f64() - after_sampling;
        times.total_s = started.elapsed().as_secs_f64();
        Ok((
            Generated {
                actions,
                affordance,
            },
            times,
        ))
    }

    /// The Euler loop over `noise` rows, split into [`Generator::sampling_threads`] contiguous
    /// chunks run in parallel (rows are independent, so the split does not change them).
    fn integrate(
        &self,
        encoded: &EncodedObservation,
        noise: Tensor<2>,
        steps: usize,
    ) -> Result<Tensor<2>> {
        let [n, _] = noise.dims();
        let chunks = self.sampling_threads.clamp(1, n);
        if chunks == 1 {
            return Ok(odg_model::inference::integrate_shared(
                &self.model,
                encoded,
                noise,
                steps,
            )?);
        }
        let bounds: Vec<(usize, usize)> = (0..chunks)
            .map(|i| (i * n / chunks, (i + 1) * n / chunks))
            .collect();
        let parts = bounds
            .par_iter()
            .map(|&(lo, hi)| {
                odg_model::inference::integrate_shared(
                    &self.model,
                    encoded,
                    noise.clone().narrow(0, lo, hi - lo),
                    steps,
                )
            })
            .collect::<std::result::Result<Vec<_>, _>>()?;
        Ok(Tensor::cat(parts, 0))
    }
}

/// Seconds since `started` minus the stages already counted.
fn lap(started: &Instant, counted_s: f64) -> f64 {
    started.elapsed().as_secs_f64() - counted_s
}

/// Waits until a tensor is computed (flex is eager; this keeps stage timers honest on a lazy
/// backend too).
fn sync<const D: usize>(t: &Tensor<D>) {
    let _ = t.clone().narrow(0, 0, 1).into_data();
}

/// Wall time of each stage of one [`Generator::generate_timed`] call, seconds.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct StageTimes {
    /// Tokenizer + frozen MiniLM on the instruction (once).
    pub text_s: f64,
    /// Patch encoder + fusion transformer (once).
    pub encoder_s: f64,
    /// PointNet++ encoding to the global token (once).
    pub pointnet_s: f64,
    /// DiT cross-attention keys/values of the hidden states (once).
    pub dit_context_s: f64,
    /// The Euler loop: all steps for all samples, plus denormalisation.
    pub sampling_s: f64,
    /// Affordance map: fusion, feature propagation, point head, sigmoid (once).
    pub affordance_s: f64,
    /// The whole call.
    pub total_s: f64,
    /// Conditioning tokens `S` the DiT cross-attends to (instruction tokens + view patches).
    pub context_tokens: usize,
}

/// Floating-point operations (2 per multiply–add) of the matrix products of the Euler loop
/// for `n` samples of one observation with a conditioning of `context_tokens` tokens:
/// `config.flow.num_euler_steps` steps, each with the per-sample products (action
/// projection; per block the query/key/value/output projections, attention logits and
/// weighted values, the MLP; the decoder) and the per-step products computed once for all
/// samples (time MLP, point-token projection, adaLN modulations). Element-wise work
/// (LayerNorm, softmax, GELU, residuals) is not counted.
pub fn sampling_matmul_flops(config: &OdgModelConfig, n: usize, context_tokens: usize) -> u64 {
    let h = config.dit.hidden_size as u64;
    let l = config.dit.num_future_queries as u64 + 2;
    let s = context_tokens as u64;
    let a = config.action_dim as u64;
    let r = config.dit.mlp_ratio as u64;
    let mlp = 2 * 2 * l * h * (r * h);
    let mut per_sample = 2 * a * h; // action_in
    let mut per_step = 2 * config.dit.time_embedding_dim as u64 * h + 2 * h * h; // time MLP
    per_step += 2 * config.pointnet.token_dim() as u64 * h; // point_in
    for i in 0..config.dit.depth {
        per_step += 2 * h * 4 * h; // modulation
        per_sample += if i % 2 == 0 {
            // cross: q and out projections (k/v are cached), logits and weighted values over S
            2 * 2 * l * h * h + 2 * 2 * l * s * h + mlp
        } else {
            // causal self-attention: q, k, v, out projections, logits and values over L
            4 * 2 * l * h * h + 2 * 2 * l * l * h + mlp
        };
    }
    per_step += 2 * h * 2 * h; // final modulation
    per_sample += 2 * h * h + 2 * h * a; // decoder
    config.flow.num_euler_steps as u64 * (per_step + n as u64 * per_sample)
}
