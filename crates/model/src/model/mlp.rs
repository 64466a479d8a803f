//! Two-layer GELU MLP with dropout, and small normalisation helpers.

use burn::nn::{Dropout, DropoutConfig, Linear, LinearConfig};
use burn::prelude::*;
use burn::tensor::activation::gelu;

/// `Linear(d, r d) → GELU → Dropout → Linear(r d, d)`.
#[derive(Module, Debug)]
pub struct Mlp {
    up: Linear,
    down: Linear,
    dropout: Dropout,
}

impl Mlp {
    /// Builds an MLP of width `d` and expansion `ratio`.
    pub fn init(d: usize, ratio: usize, dropout: f64, device: &Device) -> Self {
        Self {
            up: LinearConfig::new(d, d * ratio).init(device),
            down: LinearConfig::new(d * ratio, d).init(device),
            dropout: DropoutConfig::new(dropout).init(),
        }
    }

    /// `[.., d] → [.., d]`.
    pub fn forward<const D: usize>(&self, x: Tensor<D>) -> Tensor<D> {
        self.down
            .forward(self.dropout.forward(gelu(self.up.forward(x))))
    }
}

/// LayerNorm over the last axis without learned scale or shift (adaLN supplies them).
pub fn layer_norm_no_affine<const D: usize>(x: Tensor<D>, epsilon: f64) -> Tensor<D> {
    let (var, mean) = x.clone().var_mean_bias(D - 1);
    (x - mean).div(var.add_scalar(epsilon).sqrt())
}
