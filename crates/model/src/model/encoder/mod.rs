//! Vision-language encoders: the interface ([`Conditioning`], `L` hidden states `[B, S, d_vl]`)
//! and the `minilm-views` implementation (frozen [`minilm::MiniLm`] + trainable
//! [`views::ViewTextFusion`]); and [`qwen3_vl`], the burn port of the paper's Qwen3-VL backbone
//! ([`qwen3_vl::Qwen3VlEncoder::encode`] returns the same [`Conditioning`]).

pub mod minilm;
pub mod qwen3_vl;
pub mod text;
pub mod views;

use burn::prelude::*;

/// The conditioning `{H^l}` the DiT and the affordance head attend to.
#[derive(Debug, Clone)]
pub struct Conditioning {
    /// `L` hidden states, each `[B, S, d_vl]`.
    pub hidden_states: Vec<Tensor<3>>,
    /// Validity of each position `[B, S]` (1 = real, 0 = padding), or `None` if all are real.
    pub valid: Option<Tensor<2>>,
}
