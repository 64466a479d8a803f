//! PointNet's shared MLP: `Linear → LayerNorm → ReLU` per width, on the last axis.
//!
//! LayerNorm stands in for the original BatchNorm so that a batch's statistics never couple
//! its examples (and training and inference behave the same).

use burn::nn::{LayerNorm, LayerNormConfig, Linear, LinearConfig};
use burn::prelude::*;
use burn::tensor::activation::relu;

/// One `Linear → LayerNorm → ReLU` layer.
#[derive(Module, Debug)]
pub struct SharedLayer {
    linear: Linear,
    norm: LayerNorm,
}

/// A stack of [`SharedLayer`]s.
#[derive(Module, Debug)]
pub struct SharedMlp {
    layers: Vec<SharedLayer>,
}

impl SharedMlp {
    /// Builds layers of the given widths after an input of `d_in` channels.
    pub fn init(d_in: usize, widths: &[usize], device: &Device) -> Self {
        let mut layers = Vec::with_capacity(widths.len());
        let mut c = d_in;
        for &w in widths {
            layers.push(SharedLayer {
                linear: LinearConfig::new(c, w).init(device),
                norm: LayerNormConfig::new(w).init(device),
            });
            c = w;
        }
        Self { layers }
    }

    /// `[.., d_in] → [.., widths.last()]`.
    pub fn forward<const D: usize>(&self, mut x: Tensor<D>) -> Tensor<D> {
        for layer in &self.layers {
            x = relu(layer.norm.forward(layer.linear.forward(x)));
        }
        x
    }
}
