//! Multi-head scaled dot-product attention with an additive mask and a key/value cache.
//!
//! Written out (projections, `softmax(q kᵀ / √d_h + bias) v`) rather than taken from
//! `burn::nn::attention` so that the cross-attention keys and values of the conditioning can be
//! computed once and reused for every Euler step ([`KeyValue`]).

use burn::nn::{Linear, LinearConfig};
use burn::prelude::*;
use burn::tensor::activation::softmax;

/// Settings of a [`MultiHeadAttention`].
#[derive(Debug, Clone)]
pub struct MultiHeadAttentionConfig {
    /// Model width `d` (queries are projected to it; output has it).
    pub d_model: usize,
    /// Width of the query input.
    pub d_query_in: usize,
    /// Width of the key/value input (the context for cross-attention).
    pub d_context_in: usize,
    /// Heads; must divide `d_model`.
    pub num_heads: usize,
}

impl MultiHeadAttentionConfig {
    /// Builds the projections (burn's default Linear initialisation).
    pub fn init(&self, device: &Device) -> MultiHeadAttention {
        assert!(
            self.num_heads > 0 && self.d_model.is_multiple_of(self.num_heads),
            "attention: num_heads {} must divide d_model {} (validate the config first)",
            self.num_heads,
            self.d_model
        );
        MultiHeadAttention {
            query: LinearConfig::new(self.d_query_in, self.d_model).init(device),
            key: LinearConfig::new(self.d_context_in, self.d_model).init(device),
            value: LinearConfig::new(self.d_context_in, self.d_model).init(device),
            output: LinearConfig::new(self.d_model, self.d_model).init(device),
            num_heads: self.num_heads,
        }
    }
}

/// Multi-head attention. Parameters: `q`, `k`, `v`, `out` projections with biases.
#[derive(Module, Debug)]
pub struct MultiHeadAttention {
    query: Linear,
    key: Linear,
    value: Linear,
    output: Linear,
    num_heads: usize,
}

/// Projected keys and values, split into heads: both `[B, heads, S, d_head]`.
#[derive(Debug, Clone)]
pub struct KeyValue {
    /// Keys `[B, heads, S, d_head]`.
    pub key: Tensor<4>,
    /// Values `[B, heads, S, d_head]`.
    pub value: Tensor<4>,
}

impl MultiHeadAttention {
    fn split_heads(&self, x: Tensor<3>) -> Tensor<4> {
        let [b, s, d] = x.dims();
        x.reshape([b, s, self.num_heads, d / self.num_heads])
            .swap_dims(1, 2)
    }

    /// Projects a context `[B, S, d_context_in]` into keys and values (cacheable).
    pub fn key_value(&self, context: Tensor<3>) -> KeyValue {
        KeyValue {
            key: self.split_heads(self.key.forward(context.clone())),
            value: self.split_heads(self.value.forward(context)),
        }
    }

    /// Attends queries `[B, L, d_query_in]` to cached keys/values; returns `[B, L, d_model]`.
    ///
    /// `bias`, broadcastable to `[B, heads, L, S]`, is added to the logits: 0 where attention
    /// is allowed, a large negative number where it is not (see [`causal_bias`], [`padding_bias`]).
    ///
    /// Shared context: when `kv` has batch 1 and `x` has batch `B > 1` (one observation, `B`
    /// samples), the `B · L` queries are folded into one sequence that attends to the single
    /// copy of the keys/values, so nothing is replicated; each query row attends on its own,
    /// so this equals attending to `B` copies. `bias` must then have batch 1 as well.
    pub fn forward_key_value(
        &self,
        x: Tensor<3>,
        kv: &KeyValue,
        bias: Option<Tensor<4>>,
    ) -> Tensor<3> {
        let [b, l, d_in] = x.dims();
        let kv_batch = kv.key.dims()[0];
        if kv_batch == 1 && b > 1 {
            let folded = self.forward_key_value(x.reshape([1, b * l, d_in]), kv, bias);
            let d = folded.dims()[2];
            return folded.reshape([b, l, d]);
        }
        assert!(
            kv_batch == b,
            "attention: keys/values of batch {kv_batch} for queries of batch {b} (expected equal, or 1 to share)"
        );
        let q = self.split_heads(self.query.forward(x));
        let d_head = q.dims()[3];
        let logits = q
            .matmul(kv.key.clone().swap_dims(2, 3))
            .div_scalar((d_head as f64).sqrt());
        let logits = match bias {
            Some(bias) => logits + bias,
            None => logits,
        };
        let weights = softmax(logits, 3);
        let out = weights.matmul(kv.value.clone()); // [B, h, L, d_head]
        let out = out.swap_dims(1, 2).reshape([b, l, d_head * self.num_heads]);
        self.output.forward(out)
    }

    /// Attention of `x` `[B, L, d_query_in]` over `context` `[B, S, d_context_in]`.
    pub fn forward(&self, x: Tensor<3>, context: Tensor<3>, bias: Option<Tensor<4>>) -> Tensor<3> {
        let kv = self.key_value(context);
        self.forward_key_value(x, &kv, bias)
    }
}

/// Logit bias that hides the masked positions (finite so fully masked rows stay finite).
pub const MASKED_LOGIT: f32 = -1.0e9;

/// Causal bias `[1, 1, L, L]`: query `i` may attend to keys `j <= i` only.
pub fn causal_bias(len: usize, device: &Device) -> Tensor<4> {
    let mut values = vec![0.0f32; len * len];
    for i in 0..len {
        for j in (i + 1)..len {
            values[i * len + j] = MASKED_LOGIT;
        }
    }
    Tensor::<1>::from_floats(values.as_slice(), device).reshape([1, 1, len, len])
}

/// Key-padding bias `[B, 1, 1, S]` from a validity mask `[B, S]` (1 = real token, 0 = padding).
pub fn padding_bias(valid: Tensor<2>) -> Tensor<4> {
    let [b, s] = valid.dims();
    (valid.neg().add_scalar(1.0))
        .mul_scalar(MASKED_LOGIT)
        .reshape([b, 1, 1, s])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn causal_bias_hides_later_tokens_and_only_them() {
        let device = Device::flex();
        device.seed(3);
        let attn = MultiHeadAttentionConfig {
            d_model: 8,
            d_query_in: 8,
            d_context_in: 8,
            num_heads: 2,
        }
        .init(&device);
        let x = Tensor::<3>::random(
            [1, 5, 8],
            burn::tensor::Distribution::Normal(0.0, 1.0),
            &device,
        );
        let bias = causal_bias(5, &device);
        let out = attn.forward(x.clone(), x.clone(), Some(bias.clone()));
        // Change the last two tokens: outputs 0..3 must not move, outputs 3..5 must.
        let later = Tensor::<3>::random(
            [1, 2, 8],
            burn::tensor::Distribution::Normal(0.0, 1.0),
            &device,
        );
        let x2 = Tensor::cat(vec![x.narrow(1, 0, 3), later], 1);
        let out2 = attn.forward(x2.clone(), x2, Some(bias));
        let before: Vec<f32> = (out.clone().narrow(1, 0, 3) - out2.clone().narrow(1, 0, 3))
            .abs()
            .max()
            .into_data()
            .try_to_vec()
            .unwrap();
        let after: Vec<f32> = (out.narrow(1, 3, 2) - out2.narrow(1, 3, 2))
            .abs()
            .max()
            .into_data()
            .try_to_vec()
            .unwrap();
        assert!(before[0] < 1e-6, "earlier outputs moved by {}", before[0]);
        assert!(after[0] > 1e-3, "later outputs did not move ({})", after[0]);
    }

    #[test]
    fn padding_bias_ignores_padded_keys() {
        let device = Device::flex();
        device.seed(4);
        let attn = MultiHeadAttentionConfig {
            d_model: 8,
            d_query_in: 8,
            d_context_in: 4,
            num_heads: 2,
        }
        .init(&device);
        let q = Tensor::<3>::random(
            [1, 2, 8],
            burn::tensor::Distribution::Normal(0.0, 1.0),
            &device,
        );
        let ctx = Tensor::<3>::random(
            [1, 3, 4],
            burn::tensor::Distribution::Normal(0.0, 1.0),
            &device,
        );
        let valid = Tensor::<2>::from_floats([[1.0, 1.0, 0.0]], &device);
        let out_masked = attn.forward(q.clone(), ctx.clone(), Some(padding_bias(valid)));
        let out_short = attn.forward(q, ctx.narrow(1, 0, 2), None);
        let diff: Vec<f32> = (out_masked - out_short)
            .abs()
            .max()
            .into_data()
            .try_to_vec()
            .unwrap();
        assert!(
            diff[0] < 1e-5,
            "masked attention differs from attention over the valid keys by {}",
            diff[0]
        );
    }
}
