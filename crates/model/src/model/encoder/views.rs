//! The trainable half of `minilm-views`: a patch encoder over the rendered views and a small
//! fusion transformer over `[text tokens, view tokens]` whose layers' outputs are the
//! conditioning hidden states `{H^l}`.

use burn::module::Param;
use burn::nn::{LayerNorm, LayerNormConfig, Linear, LinearConfig};
use burn::prelude::*;

use super::Conditioning;
use crate::config::MinilmViewsConfig;
use crate::model::attention::{MultiHeadAttention, MultiHeadAttentionConfig, padding_bias};
use crate::model::mlp::Mlp;

/// Patchify `[B, V, 3, H, W]` into non-overlapping `p × p` patches and project each.
#[derive(Module, Debug)]
pub struct PatchEncoder {
    projection: Linear,
    patch_positions: Param<Tensor<2>>,
    view_embeddings: Param<Tensor<2>>,
    patch_size: usize,
}

impl PatchEncoder {
    /// `views` `[B, V, 3, H, W]` (RGB in [0, 1]) → tokens `[B, V · (H/p)(W/p), d]`.
    pub fn forward(&self, views: Tensor<5>) -> Tensor<3> {
        let [b, v, c, h, w] = views.dims();
        let p = self.patch_size;
        let (gh, gw) = (h / p, w / p);
        let d = self.patch_positions.dims()[1];
        // [B, V, C, gh, p, gw, p] → [B, V, gh, gw, C, p, p]
        let x: Tensor<7> = views.reshape([b, v, c, gh, p, gw, p]);
        let x = x
            .permute([0, 1, 3, 5, 2, 4, 6])
            .reshape([b, v, gh * gw, c * p * p]);
        let x = self.projection.forward(x)
            + self.patch_positions.val().reshape([1, 1, gh * gw, d])
            + self.view_embeddings.val().reshape([1, v, 1, d]);
        x.reshape([b, v * gh * gw, d])
    }
}

/// A pre-LayerNorm transformer encoder layer.
#[derive(Module, Debug)]
pub struct FusionLayer {
    norm1: LayerNorm,
    attention: MultiHeadAttention,
    norm2: LayerNorm,
    mlp: Mlp,
}

impl FusionLayer {
    fn forward(&self, x: Tensor<3>, bias: Option<Tensor<4>>) -> Tensor<3> {
        let h = self.norm1.forward(x.clone());
        let x = x + self.attention.forward(h.clone(), h, bias);
        x.clone() + self.mlp.forward(self.norm2.forward(x))
    }
}

/// Patch encoder + text projection + fusion transformer.
#[derive(Module, Debug)]
pub struct ViewTextFusion {
    patches: PatchEncoder,
    text_projection: Linear,
    layers: Vec<FusionLayer>,
    num_views: usize,
    image_size: usize,
}

impl ViewTextFusion {
    /// Builds it from the `minilm-views` config.
    pub fn init(config: &MinilmViewsConfig, device: &Device) -> Self {
        let w = config.fusion_width;
        let p = config.patch_size;
        let patches = (config.image_size / p).pow(2);
        let normal = |shape: [usize; 2]| {
            Param::from_tensor(Tensor::<2>::random(
                shape,
                burn::tensor::Distribution::Normal(0.0, 0.02),
                device,
            ))
        };
        Self {
            patches: PatchEncoder {
                projection: LinearConfig::new(3 * p * p, w).init(device),
                patch_positions: normal([patches, w]),
                view_embeddings: normal([config.num_views, w]),
                patch_size: p,
            },
            text_projection: LinearConfig::new(config.text_hidden_size, w).init(device),
            layers: (0..config.fusion_layers)
                .map(|_| FusionLayer {
                    norm1: LayerNormConfig::new(w).init(device),
                    attention: MultiHeadAttentionConfig {
                        d_model: w,
                        d_query_in: w,
                        d_context_in: w,
                        num_heads: config.fusion_heads,
                    }
                    .init(device),
                    norm2: LayerNormConfig::new(w).init(device),
                    mlp: Mlp::init(w, config.mlp_ratio, 0.0, device),
                })
                .collect(),
            num_views: config.num_views,
            image_size: config.image_size,
        }
    }

    /// Expected views shape `[V, 3, H, W]` (without the batch axis).
    pub fn expected_view_shape(&self) -> [usize; 4] {
        [self.num_views, 3, self.image_size, self.image_size]
    }

    /// Shapes: `text_hidden` `[B, T, 384]` (frozen MiniLM token states), `text_valid` `[B, T]`
    /// (1 = token, 0 = padding), `views` `[B, V, 3, H, W]` → `L` hidden states `[B, T + V·P, d]`.
    pub fn forward(
        &self,
        text_hidden: Tensor<3>,
        text_valid: Tensor<2>,
        views: Tensor<5>,
    ) -> Conditioning {
        let text = self.text_projection.forward(text_hidden);
        let view_tokens = self.patches.forward(views);
        let [b, s_view, _] = view_tokens.dims();
        let valid = Tensor::cat(
            vec![
                text_valid,
                Tensor::<2>::ones([b, s_view], &view_tokens.device()),
            ],
            1,
        );
        let bias = padding_bias(valid.clone());
        let mut x = Tensor::cat(vec![text, view_tokens], 1);
        let mut hidden_states = Vec::with_capacity(self.layers.len());
        for layer in &self.layers {
            x = layer.forward(x, Some(bias.clone()));
            hidden_states.push(x.clone());
        }
        Conditioning {
            hidden_states,
            valid: Some(valid),
        }
    }
}
