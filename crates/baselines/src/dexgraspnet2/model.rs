//! The DexGraspNet 2.0* network: backbone → fused language-aware point features → graspness;
//! seed features → diffusion wrist-pose generator and joint MLP.
//!
//! The top-level field names are the parameter groups of `odg_train`'s optimiser, which keys
//! groups by the first path segment (`odg_train::optimizer::ParamGroup::of`): `pointnet` = the
//! backbone, `affordance` = the graspness head (a per-point, language-conditioned map trained
//! from contact labels), `dit` = the grasp generator (the action head: seed projection,
//! diffusion denoiser, joint MLP). The generator is an MLP denoiser, not a DiT.

use burn::nn::{Linear, LinearConfig};
use burn::prelude::*;
use burn::tensor::activation::silu;
use odg_model::model::pointnet::gather::gather_points;
use odg_model::model::pointnet::propagation::broadcast_to_points;

use super::backbone::PointBackbone;
use super::config::{Dgn2Config, TEXT_EMBEDDING_DIM};
use super::diffusion::PoseDenoiser;
use super::error::{Dgn2Error, Result};
use super::graspness::GraspnessHead;
use super::joints::JointMlp;

/// The grasp generator: seed projection, pose denoiser, joint MLP.
#[derive(Module, Debug)]
pub struct GraspGenerator {
    /// Fused seed feature `[B, F]` → condition `[B, D]` (Linear + SiLU).
    pub seed_proj: Linear,
    /// The diffusion denoiser.
    pub denoiser: PoseDenoiser,
    /// The joint-angle MLP.
    pub joints: JointMlp,
}

/// DexGraspNet 2.0* (see the module docs for the field names).
#[derive(Module, Debug)]
pub struct Dgn2Model {
    /// The point backbone (PointNet++ in place of ResUNet14).
    pub pointnet: PointBackbone,
    /// The graspness head.
    pub affordance: GraspnessHead,
    /// The grasp generator.
    pub dit: GraspGenerator,
}

/// What [`Dgn2Model::encode`] returns.
#[derive(Debug, Clone)]
pub struct Encoded {
    /// Host xyz of the points (metres), per example.
    pub xyz_host: Vec<Vec<[f32; 3]>>,
    /// Fused features `[B, N, F]` (point feature ‖ sentence embedding).
    pub fused: Tensor<3>,
    /// Graspness logits `[B, N]`.
    pub graspness_logits: Tensor<2>,
}

impl Dgn2Model {
    /// Builds a model after validating `config`.
    pub fn try_new(config: &Dgn2Config, device: &Device) -> Result<Self> {
        config.validate()?;
        let f = config.fused_dim();
        Ok(Self {
            pointnet: PointBackbone::init(config, device),
            affordance: GraspnessHead::init(f, &config.graspness_widths, device),
            dit: GraspGenerator {
                seed_proj: LinearConfig::new(f, config.seed_dim).init(device),
                denoiser: PoseDenoiser::init(&config.diffusion, config.seed_dim, device),
                joints: JointMlp::init(config.seed_dim, &config.joint_widths, device),
            },
        })
    }

    /// `points` `[B, N, 6]` (xyz metres in the object frame, RGB in [0, 1]) and sentence
    /// embeddings `text` `[B, 384]` → fused features and graspness logits.
    ///
    /// Errors: [`Dgn2Error::BadInput`] naming `points` or `text` for a wrong shape, too few
    /// points for the backbone, or a non-finite coordinate.
    pub fn encode(
        &self,
        config: &Dgn2Config,
        points: Tensor<3>,
        text: Tensor<2>,
    ) -> Result<Encoded> {
        let [b, n, c] = points.dims();
        let min_points = config.backbone.stage1.num_centres;
        if c != 6 || n < min_points || b == 0 {
            return Err(Dgn2Error::BadInput {
                what: "points".into(),
                reason: format!(
                    "shape [{b}, {n}, {c}], expected [B >= 1, N >= {min_points}, 6] (xyz metres + RGB)"
                ),
            });
        }
        if text.dims() != [b, TEXT_EMBEDDING_DIM] {
            return Err(Dgn2Error::BadInput {
                what: "text".into(),
                reason: format!(
                    "shape {:?}, expected [{b}, {TEXT_EMBEDDING_DIM}] (one MiniLM sentence embedding per cloud)",
                    text.dims()
                ),
            });
        }
        let host: Vec<f32> = points
            .clone()
            .into_data()
            .convert::<f32>()
            .try_to_vec()
            .expect("float tensor converts to f32");
        if let Some(i) = host.iter().position(|v| !v.is_finite()) {
            return Err(Dgn2Error::BadInput {
                what: "points".into(),
                reason: format!(
                    "value {} of point {} of cloud {} is {}",
                    i % 6,
                    (i / 6) % n,
                    i / (6 * n),
                    host[i]
                ),
            });
        }
        let pf = self.pointnet.forward(points);
        let fused = Tensor::cat(vec![pf.features, broadcast_to_points(text, n)], 2);
        let graspness_logits = self.affordance.forward(fused.clone());
        Ok(Encoded {
            xyz_host: pf.xyz_host,
            fused,
            graspness_logits,
        })
    }

    /// The seed condition `[B·S, D]` of `seeds` (per example `S` point indices, row-major
    /// `B × S`) from the fused features `[B, N, F]`.
    pub fn seed_condition(
        &self,
        fused: Tensor<3>,
        seeds: &[usize],
        per_example: usize,
    ) -> Tensor<2> {
        let [b, _, f] = fused.dims();
        let gathered = gather_points(fused, seeds, per_example).reshape([b * per_example, f]);
        silu(self.dit.seed_proj.forward(gathered))
    }
}
