//! Sampling grasps from a trained DexGraspNet 2.0* and its [`GraspSource`] for `odg-eval`.
//!
//! For `n` grasps of one object and instruction: graspness on every point, seeds = the
//! `seed_candidates` highest-graspness points thinned by farthest point sampling to `n`
//! (cycled when `n` exceeds the candidates), one DDIM wrist pose per seed from seeded noise,
//! the joint MLP on the generated pose. The translation is the seed point plus the generated
//! relative translation. Same inputs and seed → the same grasps.

use std::path::Path;

use burn::prelude::*;
use burn::tensor::TensorData;
use burn::tensor::activation::sigmoid;
use odg_core::GraspAction;
use odg_core::grasp_file::ParsedGrasp;
use odg_eval::run::GraspSource;
use odg_eval::samples::Sample;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::config::POSE_DIM;
use super::data::SentenceEncoder;
use super::diffusion::{NoiseSchedule, ddim_sample, initial_noise};
use super::error::{Dgn2Error, Result};
use super::graspness::select_seeds;
use super::model::Dgn2Model;
use super::train::{Dgn2Meta, load_model};

/// Most grasps one call samples.
pub const MAX_GRASPS: usize = 1024;

/// What [`Dgn2Sampler::sample`] returns.
#[derive(Debug, Clone, PartialEq)]
pub struct Dgn2Grasps {
    /// The grasps (object frame, canonical 6D rotation).
    pub actions: Vec<GraspAction>,
    /// The seed point index of each grasp.
    pub seeds: Vec<usize>,
    /// Predicted graspness per input point, in [0, 1].
    pub graspness: Vec<f32>,
}

/// A loaded model with its sentence encoder, on the CPU.
#[derive(Debug)]
pub struct Dgn2Sampler {
    /// Checkpoint metadata.
    pub meta: Dgn2Meta,
    /// The network.
    pub model: Dgn2Model,
    text: SentenceEncoder,
    schedule: NoiseSchedule,
    device: Device,
}

impl Dgn2Sampler {
    /// Loads a checkpoint folder (`dgn2.json` + `model.safetensors`) and MiniLM from `minilm_dir`.
    pub fn load(dir: &Path, minilm_dir: &Path) -> Result<Self> {
        let device = Device::flex();
        let (meta, model) = load_model(dir, &device)?;
        Ok(Self {
            schedule: NoiseSchedule::cosine(meta.config.diffusion.train_steps),
            meta,
            model,
            text: SentenceEncoder::load(minilm_dir)?,
            device,
        })
    }

    /// Points the model takes per cloud.
    pub fn num_points(&self) -> usize {
        self.meta.config.num_points
    }

    /// `n` grasps for the cloud `points` (`[x y z r g b]`, metres in the object frame, RGB in
    /// [0, 1]) and `instruction`, seeded.
    ///
    /// Errors: [`Dgn2Error::BadInput`] for `n` outside `1..=1024`, an empty or over-long
    /// instruction, too few or non-finite points.
    pub fn sample(
        &mut self,
        points: &[[f32; 6]],
        instruction: &str,
        n: usize,
        seed: u64,
    ) -> Result<Dgn2Grasps> {
        if n == 0 || n > MAX_GRASPS {
            return Err(Dgn2Error::BadInput {
                what: "n".into(),
                reason: format!("{n} grasps, expected 1 to {MAX_GRASPS}"),
            });
        }
        odg_train::batch::check_instruction(instruction).map_err(|reason| Dgn2Error::BadInput {
            what: "instruction".into(),
            reason,
        })?;
        let c = &self.meta.config;
        let np = points.len();
        let flat: Vec<f32> = points.iter().flatten().copied().collect();
        let pts = Tensor::<3>::from_data(TensorData::new(flat, [1, np, 6]), &self.device);
        let text = self.text.batch(&[instruction], &self.device);
        let enc = self.model.encode(c, pts, text)?;
        let graspness: Vec<f32> = sigmoid(enc.graspness_logits)
            .into_data()
            .convert::<f32>()
            .try_to_vec()
            .expect("f32");
        let xyz = &enc.xyz_host[0];
        let distinct = select_seeds(&graspness, xyz, c.seed_candidates, n);
        let seeds: Vec<usize> = (0..n).map(|i| distinct[i % distinct.len()]).collect();
        let cond = self.model.seed_condition(enc.fused, &seeds, n);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let noise = initial_noise(n, &mut rng);
        let x0 = ddim_sample(
            &self.model.dit.denoiser,
            &self.schedule,
            c.diffusion.sample_steps,
            c.diffusion.x0_clip,
            cond.clone(),
            noise,
        );
        let joints = self
            .model
            .dit
            .joints
            .forward(cond, x0.clone(), &self.meta.joint_limits_rad);
        let poses: Vec<f32> = x0.into_data().convert::<f32>().try_to_vec().expect("f32");
        let joints: Vec<f32> = joints
            .into_data()
            .convert::<f32>()
            .try_to_vec()
            .expect("f32");
        let mut actions = Vec::with_capacity(n);
        for i in 0..n {
            let norm: Vec<f64> = poses[i * POSE_DIM..(i + 1) * POSE_DIM]
                .iter()
                .map(|&v| v as f64)
                .collect();
            let pose = self.meta.pose_normalizer.denormalize(&norm);
            let p = xyz[seeds[i]];
            let mut v = Vec::with_capacity(31);
            for k in 0..3 {
                v.push(p[k] as f64 + pose[k]);
            }
            v.extend_from_slice(&pose[3..9]);
            v.extend(joints[i * 22..(i + 1) * 22].iter().map(|&q| q as f64));
            let what = format!("DexGraspNet 2.0* grasp {i}");
            let a = GraspAction::try_from_slice(&v, &what)
                .and_then(|a| a.try_canonical())
                .map_err(|e| Dgn2Error::BadInput {
                    what,
                    reason: format!("the generated grasp is unusable: {e}"),
                })?;
            actions.push(a);
        }
        Ok(Dgn2Grasps {
            actions,
            seeds,
            graspness,
        })
    }
}

/// DexGraspNet 2.0* as an evaluation [`GraspSource`]: built-in pool objects with their
/// part-coloured clouds (seed 0, as the main model is evaluated); with `squeeze`, each grasp's
/// simulation squeeze target is the paper's squeezing refinement (`odg_infer::squeeze`), as for
/// the main model.
#[derive(Debug)]
pub struct Dgn2Source {
    /// The sampler.
    pub sampler: Dgn2Sampler,
    /// Give every grasp the squeeze target.
    pub squeeze: bool,
    /// The checkpoint folder (the source's name).
    pub dir: std::path::PathBuf,
    cached: Option<(String, Vec<[f32; 6]>)>,
}

impl Dgn2Source {
    /// Loads the checkpoint in `dir` (MiniLM from `odg_core::paths::minilm_dir()`).
    pub fn load(dir: &Path, squeeze: bool) -> Result<Self> {
        Ok(Self {
            sampler: Dgn2Sampler::load(dir, &odg_core::paths::minilm_dir())?,
            squeeze,
            dir: dir.to_path_buf(),
            cached: None,
        })
    }
}

impl GraspSource for Dgn2Source {
    fn name(&self) -> String {
        format!("dgn2:{}", self.dir.display())
    }

    fn generate(
        &mut self,
        sample: &Sample,
        n: usize,
        seed: u64,
    ) -> std::result::Result<Vec<ParsedGrasp>, String> {
        if self
            .cached
            .as_ref()
            .is_none_or(|(id, _)| id != &sample.object_id)
        {
            let obj =
                odg_infer::ObjectInput::from_pool(&sample.object_id, self.sampler.num_points())
                    .map_err(|e| e.to_string())?;
            self.cached = Some((sample.object_id.clone(), obj.points));
        }
        let (_, points) = self.cached.as_ref().expect("filled above");
        let out = self
            .sampler
            .sample(points, &sample.instruction, n, seed)
            .map_err(|e| e.to_string())?;
        let limits = self.sampler.meta.joint_limits_rad.clone();
        Ok(out
            .actions
            .into_iter()
            .map(|a| ParsedGrasp {
                squeeze: self.squeeze.then(|| odg_infer::squeeze(&a, &limits)),
                grasp: a,
                pregrasp: None,
            })
            .collect())
    }
}
