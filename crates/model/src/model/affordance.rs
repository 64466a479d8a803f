//! The affordance head: the global point token, as a query, cross-attends to the last
//! conditioning hidden state; the fused feature `[B, F]` is concatenated into PointNet++'s
//! feature-propagation stages (by [`crate::model::OdgModel`]); a point-embedding head maps the
//! per-point features to one logit per point (`sigmoid` gives the map `m̂ ∈ [0, 1]`).

use burn::nn::{LayerNorm, LayerNormConfig, Linear, LinearConfig};
use burn::prelude::*;
use burn::tensor::activation::relu;

use super::attention::{MultiHeadAttention, MultiHeadAttentionConfig, padding_bias};
use super::encoder::Conditioning;
use super::mlp::Mlp;
use crate::config::AffordanceConfig;

/// Token-to-language fusion and the point-embedding head.
#[derive(Module, Debug)]
pub struct AffordanceHead {
    query_in: Linear,
    context_norm: LayerNorm,
    attention: MultiHeadAttention,
    norm: LayerNorm,
    mlp: Mlp,
    point_embedding: Linear,
    classifier: Linear,
}

impl AffordanceHead {
    /// Builds the head for tokens of `token_dim`, hidden states of `d_vl` and per-point
    /// features of `point_dim`.
    pub fn init(
        config: &AffordanceConfig,
        token_dim: usize,
        d_vl: usize,
        point_dim: usize,
        device: &Device,
    ) -> Self {
        let f = config.fusion_dim;
        Self {
            query_in: LinearConfig::new(token_dim, f).init(device),
            context_norm: LayerNormConfig::new(d_vl).init(device),
            attention: MultiHeadAttentionConfig {
                d_model: f,
                d_query_in: f,
                d_context_in: d_vl,
                num_heads: config.num_heads,
            }
            .init(device),
            norm: LayerNormConfig::new(f).init(device),
            mlp: Mlp::init(f, 4, 0.0, device),
            point_embedding: LinearConfig::new(point_dim, config.point_embedding_dim).init(device),
            classifier: LinearConfig::new(config.point_embedding_dim, 1).init(device),
        }
    }

    /// Fused geometry–language feature `[B, F]` from the point token `[B, D_P]`.
    pub fn fuse(&self, point_token: Tensor<2>, conditioning: &Conditioning) -> Tensor<2> {
        let [b, _] = point_token.dims();
        let context = conditioning
            .hidden_states
            .last()
            .expect("encoder returns at least one hidden state");
        let q = self.query_in.forward(point_token);
        let f = q.dims()[1];
        let q = q.reshape([b, 1, f]);
        let bias = conditioning.valid.clone().map(padding_bias);
        let x = q.clone()
            + self
                .attention
                .forward(q, self.context_norm.forward(context.clone()), bias);
        let x = x.clone() + self.mlp.forward(self.norm.forward(x));
        x.reshape([b, f])
    }

    /// Per-point logits `[B, N]` from propagated features `[B, N, C]`.
    pub fn logits(&self, point_features: Tensor<3>) -> Tensor<2> {
        let [b, n, _] = point_features.dims();
        self.classifier
            .forward(relu(self.point_embedding.forward(point_features)))
            .reshape([b, n])
    }
}
