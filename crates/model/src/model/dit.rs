//! The flow-matching DiT action head `F_θ(a_t, t, z_P, {H^l})`.
//!
//! The action-side sequence is `[z_P, z_F (learned future queries), z_A]` (length `Q + 2`):
//! `z_P` is the projected global point token, `z_A` the projected noisy action `a_t`.
//! Every block is modulated by adaptive LayerNorm on the time embedding (shift and scale from
//! `SiLU(c)`; no zero-initialised gates, so every parameter learns from the first step).
//! Even blocks `i` cross-attend to hidden state `H^i` (block `i` ↔ hidden state `i`); odd
//! blocks run causal self-attention over the action-side sequence. The last token's final
//! state is decoded to the velocity `v̂ ∈ R^31`.
//!
//! With `point_context` ([`DitConfig::point_context`]) the cross-attention blocks also attend
//! to the stage-2 PointNet++ centres (features and xyz projected to the hidden-state width),
//! so local geometry reaches the action tokens.
//!
//! Time convention: `t = 0` is noise, `t = 1` is data (the paper's; openpi flips it).

use burn::module::Param;
use burn::nn::{Dropout, DropoutConfig, LayerNorm, LayerNormConfig, Linear, LinearConfig};
use burn::prelude::*;
use burn::tensor::activation::silu;

use super::attention::{
    KeyValue, MultiHeadAttention, MultiHeadAttentionConfig, causal_bias, padding_bias,
};
use super::mlp::{Mlp, layer_norm_no_affine};
use crate::config::DitConfig;

const ADA_LN_EPS: f64 = 1e-6;

/// Sine–cosine embedding of `t` `[B]` (already scaled) → `[B, dim]`: `[cos(t ω_k), sin(t ω_k)]`
/// with `ω_k = 10000^(-k / (dim/2))`.
pub fn timestep_embedding(t: Tensor<1>, dim: usize) -> Tensor<2> {
    let [b] = t.dims();
    let half = dim / 2;
    let freqs: Vec<f32> = (0..half)
        .map(|k| (-(10000f64.ln()) * k as f64 / half as f64).exp() as f32)
        .collect();
    let freqs = Tensor::<1>::from_floats(freqs.as_slice(), &t.device()).reshape([1, half]);
    let args = t.reshape([b, 1]) * freqs;
    Tensor::cat(vec![args.clone().cos(), args.sin()], 1)
}

/// Time embedding MLP: sine–cosine → Linear → SiLU → Linear.
#[derive(Module, Debug)]
pub struct TimeEmbedding {
    fc1: Linear,
    fc2: Linear,
    dim: usize,
    scale: f64,
}

impl TimeEmbedding {
    /// `t ∈ [0, 1]` `[B]` → `c` `[B, d]`.
    pub fn forward(&self, t: Tensor<1>) -> Tensor<2> {
        let e = timestep_embedding(t.mul_scalar(self.scale), self.dim);
        self.fc2.forward(silu(self.fc1.forward(e)))
    }
}

/// One DiT block (cross-attention when `cross`, else causal self-attention), then an MLP.
#[derive(Module, Debug)]
pub struct DitBlock {
    modulation: Linear,
    context_norm: Option<LayerNorm>,
    attention: MultiHeadAttention,
    mlp: Mlp,
    dropout: Dropout,
    cross: bool,
}

/// Per-block conditioning prepared once per observation: cross-attention keys/values of
/// `H^i` for even blocks (reused across Euler steps), nothing for odd blocks.
#[derive(Debug, Clone)]
pub struct DitContext {
    /// `Some` for even (cross-attention) blocks.
    pub key_values: Vec<Option<KeyValue>>,
    /// Key-padding bias of the hidden states `[B, 1, 1, S]`.
    pub context_bias: Option<Tensor<4>>,
}

fn modulate(x: Tensor<3>, shift: Tensor<2>, scale: Tensor<2>) -> Tensor<3> {
    let [b, d] = shift.dims();
    x * (scale.reshape([b, 1, d]).add_scalar(1.0)) + shift.reshape([b, 1, d])
}

impl DitBlock {
    fn forward(
        &self,
        x: Tensor<3>,
        c: Tensor<2>,
        kv: Option<&KeyValue>,
        context_bias: Option<Tensor<4>>,
        causal: Tensor<4>,
    ) -> Tensor<3> {
        // `c` has batch `B` or 1 (one time shared by every sample); the shifts and scales
        // broadcast over `x`'s batch in `modulate`.
        let [_, _, d] = x.dims();
        let [bc, _] = c.dims();
        let m = self.modulation.forward(silu(c)).reshape([bc, 4, d]);
        let chunk = |i: usize| m.clone().narrow(1, i, 1).reshape([bc, d]);
        let h = modulate(
            layer_norm_no_affine(x.clone(), ADA_LN_EPS),
            chunk(0),
            chunk(1),
        );
        let attended = if self.cross {
            let kv =
                kv.expect("DitBlock: a cross-attention block needs its hidden state's keys/values");
            self.attention.forward_key_value(h, kv, context_bias)
        } else {
            let kv = self.attention.key_value(h.clone());
            self.attention.forward_key_value(h, &kv, Some(causal))
        };
        let x = x + self.dropout.forward(attended);
        let h = modulate(
            layer_norm_no_affine(x.clone(), ADA_LN_EPS),
            chunk(2),
            chunk(3),
        );
        x.clone() + self.dropout.forward(self.mlp.forward(h))
    }
}

/// The action head.
#[derive(Module, Debug)]
pub struct Dit {
    action_in: Linear,
    point_in: Linear,
    /// Stage-2 centre `[features, xyz]` → hidden-state width (`point_context` only).
    point_context_in: Option<Linear>,
    future_queries: Param<Tensor<2>>,
    positions: Param<Tensor<2>>,
    time: TimeEmbedding,
    blocks: Vec<DitBlock>,
    final_modulation: Linear,
    decoder_hidden: Linear,
    decoder_out: Linear,
}

impl Dit {
    /// Builds the head for actions of `action_dim`, point tokens of `token_dim`, stage-2
    /// centres of `centre_channels` features (used with `point_context`) and hidden states of
    /// width `d_vl`.
    pub fn init(
        config: &DitConfig,
        action_dim: usize,
        token_dim: usize,
        centre_channels: usize,
        d_vl: usize,
        time_scale: f64,
        device: &Device,
    ) -> Self {
        let h = config.hidden_size;
        let seq = config.num_future_queries + 2;
        let normal = |shape: [usize; 2]| {
            Param::from_tensor(Tensor::<2>::random(
                shape,
                burn::tensor::Distribution::Normal(0.0, 0.02),
                device,
            ))
        };
        let blocks = (0..config.depth)
            .map(|i| {
                let cross = i % 2 == 0;
                DitBlock {
                    modulation: LinearConfig::new(h, 4 * h).init(device),
                    context_norm: cross.then(|| LayerNormConfig::new(d_vl).init(device)),
                    attention: MultiHeadAttentionConfig {
                        d_model: h,
                        d_query_in: h,
                        d_context_in: if cross { d_vl } else { h },
                        num_heads: config.num_heads,
                    }
                    .init(device),
                    mlp: Mlp::init(h, config.mlp_ratio, config.dropout, device),
                    dropout: DropoutConfig::new(config.dropout).init(),
                    cross,
                }
            })
            .collect();
        Self {
            action_in: LinearConfig::new(action_dim, h).init(device),
            point_in: LinearConfig::new(token_dim, h).init(device),
            point_context_in: config
                .point_context
                .then(|| LinearConfig::new(centre_channels + 3, d_vl).init(device)),
            future_queries: normal([config.num_future_queries, h]),
            positions: normal([seq, h]),
            time: TimeEmbedding {
                fc1: LinearConfig::new(config.time_embedding_dim, h).init(device),
                fc2: LinearConfig::new(h, h).init(device),
                dim: config.time_embedding_dim,
                scale: time_scale,
            },
            blocks,
            final_modulation: LinearConfig::new(h, 2 * h).init(device),
            decoder_hidden: LinearConfig::new(h, h).init(device),
            decoder_out: LinearConfig::new(h, action_dim).init(device),
        }
    }

    /// Prepares the conditioning: `hidden_states[i]` `[B, S, d_vl]` for every block `i`
    /// (only even ones are used), `valid` `[B, S]` (1 = real token) or `None`, and the stage-2
    /// centres `(xyz [B, M, 3], features [B, M, C])` (read only with `point_context`, whose
    /// `M` tokens follow the hidden states in every cross-attention block).
    pub fn context(
        &self,
        hidden_states: &[Tensor<3>],
        valid: Option<Tensor<2>>,
        centres: (Tensor<3>, Tensor<3>),
    ) -> DitContext {
        assert!(
            hidden_states.len() >= self.blocks.len(),
            "Dit::context: {} hidden states for {} blocks",
            hidden_states.len(),
            self.blocks.len()
        );
        let point_tokens = self
            .point_context_in
            .as_ref()
            .map(|proj| proj.forward(Tensor::cat(vec![centres.1, centres.0], 2)));
        let key_values = self
            .blocks
            .iter()
            .zip(hidden_states)
            .map(|(block, hs)| {
                block.context_norm.as_ref().map(|norm| {
                    let tokens = match &point_tokens {
                        Some(p) => Tensor::cat(vec![hs.clone(), p.clone()], 1),
                        None => hs.clone(),
                    };
                    block.attention.key_value(norm.forward(tokens))
                })
            })
            .collect();
        let valid = match (&point_tokens, valid) {
            // The centres are always real tokens.
            (Some(p), Some(v)) => {
                let [b, m, _] = p.dims();
                Some(Tensor::cat(
                    vec![v.clone(), Tensor::ones([b, m], &v.device())],
                    1,
                ))
            }
            (_, v) => v,
        };
        DitContext {
            key_values,
            context_bias: valid.map(padding_bias),
        }
    }

    /// Velocity `v̂` `[B, A]` for noisy actions `a_t` `[B, A]` at times `t` `[B]` (in [0, 1]),
    /// point tokens `z_P` `[B, D_P]` and a prepared [`DitContext`] of batch `B`.
    ///
    /// Sampling many grasps for one observation: `t` `[1]`, `z_P` `[1, D_P]` and a context of
    /// batch 1 are shared by all `B` samples (broadcast, never copied; see
    /// [`MultiHeadAttention::forward_key_value`]); the result equals the replicated inputs'.
    pub fn forward(
        &self,
        action_t: Tensor<2>,
        t: Tensor<1>,
        point_token: Tensor<2>,
        context: &DitContext,
    ) -> Tensor<2> {
        let [b, _] = action_t.dims();
        let [q, h] = self.future_queries.dims();
        let device = action_t.device();
        let [bp, _] = point_token.dims();
        let z_p = self.point_in.forward(point_token).reshape([bp, 1, h]);
        let z_p = if bp == b { z_p } else { z_p.expand([b, 1, h]) };
        let z_f = self
            .future_queries
            .val()
            .reshape([1, q, h])
            .expand([b, q, h]);
        let z_a = self.action_in.forward(action_t).reshape([b, 1, h]);
        let seq = q + 2;
        let mut x = Tensor::cat(vec![z_p, z_f, z_a], 1) + self.positions.val().reshape([1, seq, h]);
        let c = self.time.forward(t);
        let causal = causal_bias(seq, &device);
        for (block, kv) in self.blocks.iter().zip(&context.key_values) {
            x = block.forward(
                x,
                c.clone(),
                kv.as_ref(),
                context.context_bias.clone(),
                causal.clone(),
            );
        }
        let [bt, _] = c.dims();
        let m = self.final_modulation.forward(silu(c)).reshape([bt, 2, h]);
        let shift = m.clone().narrow(1, 0, 1).reshape([bt, h]);
        let scale = m.narrow(1, 1, 1).reshape([bt, h]);
        let last = x.narrow(1, seq - 1, 1);
        let last = modulate(layer_norm_no_affine(last, ADA_LN_EPS), shift, scale).reshape([b, h]);
        self.decoder_out
            .forward(silu(self.decoder_hidden.forward(last)))
    }
}
