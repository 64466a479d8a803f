//! The patch merger and the DeepStack mergers: `merge²` neighbouring patch features (one merge
//! window, consecutive in the vision tower's order) are concatenated and projected to the
//! text width by `Linear -> GELU (exact) -> Linear`.
//!
//! The final merger normalises each patch before concatenating (`LayerNorm(d_v)`); the
//! DeepStack mergers normalise after (`LayerNorm(merge² d_v)`, "post-shuffle"). Their outputs
//! are added to the image-token hidden states after text layers `0, 1, …`.

use burn::nn::{LayerNorm, Linear};
use burn::prelude::*;
use burn::tensor::activation::gelu;

use super::config::VisionArch;
use super::error::Qwen3VlError;
use super::loader::{Part, WeightFiles};

/// One patch merger (`merger` or `deepstack_merger_list.{k}`).
#[derive(Module, Debug)]
pub struct PatchMerger {
    norm: LayerNorm,
    linear_fc1: Linear,
    linear_fc2: Linear,
    /// `merge² * d_v`.
    merged_width: usize,
    /// Normalise after concatenating (DeepStack) instead of before.
    post_shuffle_norm: bool,
}

impl PatchMerger {
    /// Loads `prefix` (`merger` or `deepstack_merger_list.{k}`) of the vision tower.
    pub fn load(
        files: &WeightFiles,
        prefix: &str,
        arch: &VisionArch,
        post_shuffle_norm: bool,
        device: &Device,
    ) -> Result<Self, Qwen3VlError> {
        let merged = arch.hidden_size * arch.spatial_merge_size * arch.spatial_merge_size;
        let norm_width = if post_shuffle_norm {
            merged
        } else {
            arch.hidden_size
        };
        Ok(Self {
            norm: files.layer_norm(
                Part::Vision,
                &format!("{prefix}.norm"),
                norm_width,
                1e-6,
                device,
            )?,
            linear_fc1: files.linear(
                Part::Vision,
                &format!("{prefix}.linear_fc1"),
                merged,
                merged,
                true,
                device,
            )?,
            linear_fc2: files.linear(
                Part::Vision,
                &format!("{prefix}.linear_fc2"),
                merged,
                arch.out_hidden_size,
                true,
                device,
            )?,
            merged_width: merged,
            post_shuffle_norm,
        })
    }

    /// Patch features `[N, d_v]` (N a multiple of `merge²`) to tokens `[N / merge², d_text]`.
    pub fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        let [n, d] = x.dims();
        let groups = n * d / self.merged_width;
        let x = if self.post_shuffle_norm {
            self.norm.forward(x.reshape([groups, self.merged_width]))
        } else {
            self.norm.forward(x).reshape([groups, self.merged_width])
        };
        self.linear_fc2.forward(gelu(self.linear_fc1.forward(x)))
    }
}
