//! PointNet++ with multi-scale grouping (Qi et al. 2017), as the paper configures it.
//!
//! Input: a coloured cloud `[B, N, 6]` = xyz in metres (kept at metric scale so object size
//! stays observable) + RGB in [0, 1]. [`PointNet::encode`] runs two MSG set abstractions and a
//! global abstraction to the layer-normalised global token `z_P` `[B, D_P]`;
//! [`PointNet::propagate`] runs feature propagation back to per-point features `[B, N, C]`,
//! with a fused affordance feature `[B, F]` concatenated into every propagation stage.
//!
//! Farthest point sampling, ball query and 3-NN interpolation weights are plain Rust on host
//! copies of the coordinates ([`sampling`]); gathers and MLPs run in burn.

pub mod gather;
pub mod propagation;
pub mod sampling;
pub mod set_abstraction;
pub mod shared_mlp;

use burn::nn::{LayerNorm, LayerNormConfig};
use burn::prelude::*;

use crate::config::PointNetConfig;
use gather::host_xyz;
use propagation::{FeaturePropagation, broadcast_to_points, interpolate};
use set_abstraction::{GlobalAbstraction, SampledPoints, SetAbstractionMsg};

/// The point-cloud encoder.
#[derive(Module, Debug)]
pub struct PointNet {
    stage1: SetAbstractionMsg,
    stage2: SetAbstractionMsg,
    global: GlobalAbstraction,
    token_norm: LayerNorm,
    fp3: FeaturePropagation,
    fp2: FeaturePropagation,
    fp1: FeaturePropagation,
}

/// What [`PointNet::encode`] keeps for the action head and for feature propagation.
#[derive(Debug, Clone)]
pub struct PointEncoding {
    /// Layer-normalised global token `z_P` `[B, D_P]`.
    pub token: Tensor<2>,
    /// Input points `[B, N, 6]`.
    pub points: Tensor<3>,
    /// Host xyz of the input points.
    pub xyz_host: Vec<Vec<[f32; 3]>>,
    /// Stage-1 centres and features `[B, M1, C1]`.
    pub level1: SampledPoints,
    /// Stage-2 centres and features `[B, M2, C2]`.
    pub level2: SampledPoints,
}

impl PointNet {
    /// Builds the encoder; `fusion_dim` is the width of the affordance feature concatenated
    /// into the propagation stages.
    pub fn init(config: &PointNetConfig, fusion_dim: usize, device: &Device) -> Self {
        let c1 = config.stage1.out_channels();
        let c2 = config.stage2.out_channels();
        let token = config.token_dim();
        let fp3_out = *config
            .fp3_widths
            .last()
            .expect("validated: fp3_widths non-empty");
        let fp2_out = *config
            .fp2_widths
            .last()
            .expect("validated: fp2_widths non-empty");
        Self {
            stage1: SetAbstractionMsg::init(&config.stage1, 3, device),
            stage2: SetAbstractionMsg::init(&config.stage2, c1, device),
            global: GlobalAbstraction::init(c2, &config.global_mlp_widths, device),
            token_norm: LayerNormConfig::new(token).init(device),
            fp3: FeaturePropagation::init(c2 + token + fusion_dim, &config.fp3_widths, device),
            fp2: FeaturePropagation::init(fp3_out + c1 + fusion_dim, &config.fp2_widths, device),
            fp1: FeaturePropagation::init(fp2_out + 6 + fusion_dim, &config.fp1_widths, device),
        }
    }

    /// `points` `[B, N, 6]` (xyz metres, RGB) → global token and kept levels.
    /// The caller has checked `N >= stage1 centres` ([`crate::model::OdgModel`] does).
    pub fn encode(&self, points: Tensor<3>) -> PointEncoding {
        let [b, n, c] = points.dims();
        assert_eq!(
            c, 6,
            "PointNet::encode: points must be [B, N, 6], got [{b}, {n}, {c}]"
        );
        let xyz_host = host_xyz(&points);
        let xyz = points.clone().narrow(2, 0, 3);
        let rgb = points.clone().narrow(2, 3, 3);
        let level1 = self.stage1.forward(&xyz_host, xyz, rgb);
        let level2 = self.stage2.forward(
            &level1.xyz_host,
            level1.xyz.clone(),
            level1.features.clone(),
        );
        let global = self
            .global
            .forward(level2.xyz.clone(), level2.features.clone());
        let token = self.token_norm.forward(global);
        PointEncoding {
            token,
            points,
            xyz_host,
            level1,
            level2,
        }
    }

    /// Feature propagation with the fused affordance feature `fused` `[B, F]` → `[B, N, C]`.
    pub fn propagate(&self, enc: &PointEncoding, fused: Tensor<2>) -> Tensor<3> {
        let m2 = enc.level2.xyz_host[0].len();
        let m1 = enc.level1.xyz_host[0].len();
        let n = enc.xyz_host[0].len();
        let f3 = self.fp3.forward(Tensor::cat(
            vec![
                enc.level2.features.clone(),
                broadcast_to_points(enc.token.clone(), m2),
                broadcast_to_points(fused.clone(), m2),
            ],
            2,
        ));
        let up2 = interpolate(f3, &enc.level2.xyz_host, &enc.level1.xyz_host);
        let f2 = self.fp2.forward(Tensor::cat(
            vec![
                up2,
                enc.level1.features.clone(),
                broadcast_to_points(fused.clone(), m1),
            ],
            2,
        ));
        let up1 = interpolate(f2, &enc.level1.xyz_host, &enc.xyz_host);
        self.fp1.forward(Tensor::cat(
            vec![up1, enc.points.clone(), broadcast_to_points(fused, n)],
            2,
        ))
    }
}
