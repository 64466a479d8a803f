//! The joint-angle MLP: seed condition `[B, D]` ‖ normalised wrist pose `[B, 9]` → the 22
//! finger joints. The output passes through `lo + (hi − lo) σ(·)` per joint, so every
//! prediction lies inside the hand's joint limits by construction.

use burn::nn::{Linear, LinearConfig};
use burn::prelude::*;
use burn::tensor::TensorData;
use burn::tensor::activation::{sigmoid, silu};

use super::config::{NUM_JOINTS, POSE_DIM};

/// Joint prediction.
#[derive(Module, Debug)]
pub struct JointMlp {
    hidden: Vec<Linear>,
    out: Linear,
}

impl JointMlp {
    /// `Linear + SiLU` per width after `cond_dim + 9` inputs, then `Linear → 22`.
    pub fn init(cond_dim: usize, widths: &[usize], device: &Device) -> Self {
        let mut hidden = Vec::with_capacity(widths.len());
        let mut c = cond_dim + POSE_DIM;
        for &w in widths {
            hidden.push(LinearConfig::new(c, w).init(device));
            c = w;
        }
        Self {
            hidden,
            out: LinearConfig::new(c, NUM_JOINTS).init(device),
        }
    }

    /// `cond` `[B, D]`, `pose` `[B, 9]` (normalised) → joints `[B, 22]` in radians, each inside
    /// `limits_rad[j] = (lo, hi)`.
    pub fn forward(
        &self,
        cond: Tensor<2>,
        pose: Tensor<2>,
        limits_rad: &[(f64, f64)],
    ) -> Tensor<2> {
        let device = cond.device();
        let mut x = Tensor::cat(vec![cond, pose], 1);
        for l in &self.hidden {
            x = silu(l.forward(x));
        }
        let (lo, range) = limit_tensors(limits_rad, &device);
        lo + sigmoid(self.out.forward(x)) * range
    }
}

/// `(lo [1, 22], hi − lo [1, 22])` of the joint limits.
pub fn limit_tensors(limits_rad: &[(f64, f64)], device: &Device) -> (Tensor<2>, Tensor<2>) {
    assert_eq!(
        limits_rad.len(),
        NUM_JOINTS,
        "JointMlp: {} joint limits, the Shadow Hand has {NUM_JOINTS}",
        limits_rad.len()
    );
    let lo: Vec<f32> = limits_rad.iter().map(|l| l.0 as f32).collect();
    let range: Vec<f32> = limits_rad.iter().map(|l| (l.1 - l.0) as f32).collect();
    (
        Tensor::from_data(TensorData::new(lo, [1, NUM_JOINTS]), device),
        Tensor::from_data(TensorData::new(range, [1, NUM_JOINTS]), device),
    )
}
