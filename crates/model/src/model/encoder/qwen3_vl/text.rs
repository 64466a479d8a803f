//! The Qwen3 text decoder of Qwen3-VL: token embeddings, pre-RMSNorm decoder layers
//! (grouped-query attention with per-head q/k RMSNorm and interleaved M-RoPE, causal mask;
//! SwiGLU MLP), DeepStack injection of visual features after the first layers, final RMSNorm.
//!
//! Shapes: hidden states `[B, S, d]`; cos/sin `[B, 1, S, head_dim]`; attention bias
//! `[B, 1, S, S]` (0 = may attend, `-inf` = hidden).

use burn::module::Param;
use burn::nn::{Embedding, Linear};
use burn::prelude::*;
use burn::tensor::Int;
use burn::tensor::activation::{silu, softmax};

use super::config::TextArch;
use super::error::Qwen3VlError;
use super::loader::{Part, WeightFiles};
use super::rope::apply_rotary;

/// RMSNorm: `w * x / sqrt(mean(x²) + eps)` over the last dimension.
#[derive(Module, Debug)]
pub struct RmsNorm {
    weight: Param<Tensor<1>>,
    eps: f64,
}

impl RmsNorm {
    fn load(
        files: &WeightFiles,
        name: &str,
        d: usize,
        eps: f64,
        device: &Device,
    ) -> Result<Self, Qwen3VlError> {
        Ok(Self {
            weight: Param::from_tensor(files.vector(Part::Text, name, d, device)?),
            eps,
        })
    }

    /// Normalises the last dimension of `x`.
    pub fn forward<const D: usize>(&self, x: Tensor<D>) -> Tensor<D> {
        let d = x.dims()[D - 1];
        let rms = x
            .clone()
            .powi_scalar(2)
            .mean_dim(D - 1)
            .add_scalar(self.eps)
            .sqrt();
        let mut shape = [1usize; D];
        shape[D - 1] = d;
        x / rms * self.weight.val().reshape(shape)
    }
}

/// One decoder layer.
#[derive(Module, Debug)]
pub struct DecoderLayer {
    input_layernorm: RmsNorm,
    post_attention_layernorm: RmsNorm,
    q_proj: Linear,
    k_proj: Linear,
    v_proj: Linear,
    o_proj: Linear,
    q_norm: RmsNorm,
    k_norm: RmsNorm,
    gate_proj: Linear,
    up_proj: Linear,
    down_proj: Linear,
}

/// The text decoder.
#[derive(Module, Debug)]
pub struct TextModel {
    embed_tokens: Embedding,
    layers: Vec<DecoderLayer>,
    norm: RmsNorm,
    num_heads: usize,
    num_kv_heads: usize,
    head_dim: usize,
}

/// Visual features to inject: positions of the image tokens and the DeepStack features.
#[derive(Debug, Clone)]
pub struct DeepstackInput {
    /// For each of the `B * S` positions, `0` if it is not an image token, else `1 + k` for the
    /// `k`-th image token (row-major over the batch).
    pub gather_index: Tensor<1, Int>,
    /// One `[num_image_tokens, d]` per DeepStack merger; feature `k` is added after layer `k`.
    pub embeds: Vec<Tensor<2>>,
}

/// Rows `gather_index` of `[0; features]`: zero for text positions, the feature for image ones.
pub fn scatter_rows(
    features: Tensor<2>,
    gather_index: Tensor<1, Int>,
    shape: [usize; 3],
) -> Tensor<3> {
    let d = features.dims()[1];
    let zero = Tensor::<2>::zeros([1, d], &features.device());
    Tensor::cat(vec![zero, features], 0)
        .select(0, gather_index)
        .reshape(shape)
}

impl TextModel {
    /// Loads the text decoder (`model.language_model.*`) described by `arch`.
    pub fn load(
        files: &WeightFiles,
        arch: &TextArch,
        device: &Device,
    ) -> Result<Self, Qwen3VlError> {
        let d = arch.hidden_size;
        let q = arch.num_attention_heads * arch.head_dim;
        let kv = arch.num_key_value_heads * arch.head_dim;
        let eps = arch.rms_norm_eps;
        let bias = arch.attention_bias;
        let lin = |name: String, i: usize, o: usize, b: bool| {
            files.linear(Part::Text, &name, i, o, b, device)
        };
        let layers = (0..arch.num_hidden_layers)
            .map(|i| {
                let l = format!("layers.{i}");
                Ok(DecoderLayer {
                    input_layernorm: RmsNorm::load(
                        files,
                        &format!("{l}.input_layernorm.weight"),
                        d,
                        eps,
                        device,
                    )?,
                    post_attention_layernorm: RmsNorm::load(
                        files,
                        &format!("{l}.post_attention_layernorm.weight"),
                        d,
                        eps,
                        device,
                    )?,
                    q_proj: lin(format!("{l}.self_attn.q_proj"), d, q, bias)?,
                    k_proj: lin(format!("{l}.self_attn.k_proj"), d, kv, bias)?,
                    v_proj: lin(format!("{l}.self_attn.v_proj"), d, kv, bias)?,
                    o_proj: lin(format!("{l}.self_attn.o_proj"), q, d, bias)?,
                    q_norm: RmsNorm::load(
                        files,
                        &format!("{l}.self_attn.q_norm.weight"),
                        arch.head_dim,
                        eps,
                        device,
                    )?,
                    k_norm: RmsNorm::load(
                        files,
                        &format!("{l}.self_attn.k_norm.weight"),
                        arch.head_dim,
                        eps,
                        device,
                    )?,
                    gate_proj: lin(
                        format!("{l}.mlp.gate_proj"),
                        d,
                        arch.intermediate_size,
                        false,
                    )?,
                    up_proj: lin(format!("{l}.mlp.up_proj"), d, arch.intermediate_size, false)?,
                    down_proj: lin(
                        format!("{l}.mlp.down_proj"),
                        arch.intermediate_size,
                        d,
                        false,
                    )?,
                })
            })
            .collect::<Result<Vec<_>, Qwen3VlError>>()?;
        Ok(Self {
            embed_tokens: files.embedding(
                Part::Text,
                "embed_tokens.weight",
                arch.vocab_size,
                d,
                device,
            )?,
            layers,
            norm: RmsNorm::load(files, "norm.weight", d, eps, device)?,
            num_heads: arch.num_attention_heads,
            num_kv_heads: arch.num_key_value_heads,
            head_dim: arch.head_dim,
        })
    }

    /// Token embeddings `[B, S, d]` of `ids` `[B, S]`.
    pub fn embed(&self, ids: Tensor<2, Int>) -> Tensor<3> {
        self.embed_tokens.forward(ids)
    }

    /// Runs the decoder on `inputs_embeds` `[B, S, d]` and returns the `L + 1` hidden states
    /// Hugging Face's `output_hidden_states` gives: index 0 the input embeddings; index
    /// `l` in `1..L` the output of layer `l` (before its DeepStack addition, if any); index `L`
    /// the last layer's output after the final RMSNorm.
    pub fn forward(
        &self,
        inputs_embeds: Tensor<3>,
        cos: Tensor<4>,
        sin: Tensor<4>,
        bias: Tensor<4>,
        deepstack: Option<&DeepstackInput>,
    ) -> Vec<Tensor<3>> {
        let shape = inputs_embeds.dims();
        let mut x = inputs_embeds;
        let mut states = vec![x.clone()];
        for (i, layer) in self.layers.iter().enumerate() {
            x = layer.forward(
                x,
                &cos,
                &sin,
                &bias,
                self.num_heads,
                self.num_kv_heads,
                self.head_dim,
            );
            states.push(x.clone());
            if let Some(ds) = deepstack
                && let Some(feat) = ds.embeds.get(i)
            {
                x = x + scatter_rows(feat.clone(), ds.gather_index.clone(), shape);
            }
        }
        let last = states.pop().expect("at least the embeddings");
        states.push(self.norm.forward(last));
        states
    }
}

impl DecoderLayer {
    fn forward(
        &self,
        x: Tensor<3>,
        cos: &Tensor<4>,
        sin: &Tensor<4>,
        bias: &Tensor<4>,
        num_heads: usize,
        num_kv_heads: usize,
        head_dim: usize,
    ) -> Tensor<3> {
        let [b, s, d] = x.dims();
        let h = self.input_layernorm.forward(x.clone());
        let heads = |y: Tensor<3>, n: usize| y.reshape([b, s, n, head_dim]);
        // q/k RMSNorm over each head, then [B, heads, S, dh] and M-RoPE.
        let q = self
            .q_norm
            .forward(heads(self.q_proj.forward(h.clone()), num_heads))
            .swap_dims(1, 2);
        let k = self
            .k_norm
            .forward(heads(self.k_proj.forward(h.clone()), num_kv_heads))
            .swap_dims(1, 2);
        let v = heads(self.v_proj.forward(h), num_kv_heads).swap_dims(1, 2);
        let q = apply_rotary(q, cos.clone(), sin.clone());
        let k = apply_rotary(k, cos.clone(), sin.clone());
        // Grouped-query attention: each key/value head serves num_heads / num_kv_heads queries.
        let rep = num_heads / num_kv_heads;
        let repeat = |t: Tensor<4>| {
            t.unsqueeze_dim::<5>(2)
                .expand([b, num_kv_heads, rep, s, head_dim])
                .reshape([b, num_heads, s, head_dim])
        };
        let (k, v) = (repeat(k), repeat(v));
        let scores = q
            .matmul(k.swap_dims(2, 3))
            .div_scalar((head_dim as f64).sqrt())
            + bias.clone();
        let ctx =
            softmax(scores, 3)
                .matmul(v)
                .swap_dims(1, 2)
                .reshape([b, s, num_heads * head_dim]);
        let x = x + self.o_proj.forward(ctx);
        let h = self.post_attention_layernorm.forward(x.clone());
        let mlp = self
            .down_proj
            .forward(silu(self.gate_proj.forward(h.clone())) * self.up_proj.forward(h));
        debug_assert_eq!(mlp.dims()[2], d);
        x + mlp
    }
}

/// Causal attention bias `[B, 1, S, S]`: query `i` sees keys `j <= i` that are valid; a padding
/// query sees only itself (its output is garbage and masked by the caller, but finite).
pub fn causal_bias(
    valid: Option<&[Vec<bool>]>,
    batch: usize,
    seq: usize,
    device: &Device,
) -> Tensor<4> {
    let mut bias = vec![0f32; batch * seq * seq];
    for b in 0..batch {
        let ok = |j: usize| valid.is_none_or(|v| v[b][j]);
        for i in 0..seq {
            for j in 0..seq {
                let visible = if ok(i) { j <= i && ok(j) } else { j == i };
                if !visible {
                    bias[(b * seq + i) * seq + j] = f32::NEG_INFINITY;
                }
            }
        }
    }
    Tensor::from_data(
        burn::tensor::TensorData::new(bias, [batch, 1, seq, seq]),
        device,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn causal_bias_hides_later_tokens_and_padding() {
        let device = Device::flex();
        let valid = vec![vec![true, true, false]];
        let v = causal_bias(Some(&valid), 1, 3, &device)
            .into_data()
            .try_to_vec::<f32>()
            .unwrap();
        let inf = f32::NEG_INFINITY;
        // Row i = query i: later keys and the padding key are hidden.
        assert_eq!(v, vec![0.0, inf, inf, 0.0, 0.0, inf, inf, inf, 0.0]);
    }
}
