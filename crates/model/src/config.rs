//! Configuration of the whole model: the paper's values ([`OdgModelConfig::paper`]) and a
//! small CPU configuration ([`OdgModelConfig::default`]).
//!
//! Configs nest (one struct per module), reject unknown keys, and are saved with every
//! checkpoint (see [`crate::training::Checkpoint`]). [`OdgModelConfig::validate`] checks the
//! cross-field rules; [`OdgModelConfig::param_count`] counts parameters from the config alone,
//! without allocating a weight, so the 4B-parameter paper configuration can be sized on a laptop.

use serde::{Deserialize, Serialize};

use crate::error::{ModelError, Result};

/// Action dimension of a Shadow Hand grasp: translation 3 + 6D rotation 6 + joints 22.
pub const ACTION_DIM: usize = odg_core::action::ACTION_DIM;

/// The full model: encoder, PointNet++, DiT action head, affordance head, flow and loss settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OdgModelConfig {
    /// Action dimension (31 for the Shadow Hand: 3 + 6 + 22).
    pub action_dim: usize,
    /// Points per cloud the model is meant for (paper: 2048). Inputs must hold at least
    /// `pointnet.stage1.num_centres` points; this value is documentation and a validation bound.
    pub num_points: usize,
    /// The vision-language encoder.
    pub encoder: EncoderConfig,
    /// The PointNet++ MSG point-cloud encoder.
    pub pointnet: PointNetConfig,
    /// The flow-matching DiT action head.
    pub dit: DitConfig,
    /// The affordance head.
    pub affordance: AffordanceConfig,
    /// Flow-matching time distribution and sampler.
    pub flow: FlowConfig,
    /// Loss weights.
    pub loss: LossConfig,
}

/// Which vision-language encoder produces the conditioning hidden states `{H^l}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum EncoderConfig {
    /// Frozen pretrained all-MiniLM-L6-v2 over the instruction, a trainable patch encoder over
    /// the views, and a small trainable fusion transformer whose layers' outputs are `{H^l}`.
    /// The CPU default; a stand-in for Qwen3-VL that keeps real pretrained language weights.
    MinilmViews(MinilmViewsConfig),
    /// The paper's Qwen3-VL backbone, ported in [`crate::model::encoder::qwen3_vl`], loaded
    /// from `weights_dir` (a Hugging Face folder: `config.json`, safetensors, `tokenizer.json`).
    /// Observations carry the chat prompt's token ids
    /// ([`crate::model::encoder::qwen3_vl::Qwen3VlPrompter`]) and the views; the outputs of
    /// text layers `1..=num_conditioning_layers` are `{H^l}`.
    Qwen3Vl(Qwen3VlConfig),
}

/// The `minilm-views` encoder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MinilmViewsConfig {
    /// Hidden size of the frozen MiniLM token states (384 for all-MiniLM-L6-v2).
    pub text_hidden_size: usize,
    /// Number of rendered views (paper: 3).
    pub num_views: usize,
    /// Side of each square view, pixels. Must be a multiple of `patch_size`.
    pub image_size: usize,
    /// Side of a square patch, pixels.
    pub patch_size: usize,
    /// Width of the fusion transformer = width `d_vl` of every hidden state.
    pub fusion_width: usize,
    /// Attention heads of the fusion transformer.
    pub fusion_heads: usize,
    /// Fusion layers; each layer's output is one hidden state, so this must equal `dit.depth`
    /// (block `i` cross-attends to hidden state `i`).
    pub fusion_layers: usize,
    /// MLP expansion ratio of the fusion transformer.
    pub mlp_ratio: usize,
    /// Longest instruction, in WordPiece tokens including `[CLS]`/`[SEP]`; longer ones are cut.
    pub max_text_tokens: usize,
    /// Where the frozen MiniLM's weights come from: `"pretrained"` (the safetensors; the
    /// default, and what configs without this key get) or `{"random": {"seed": 7}}` (the same
    /// BERT architecture from seeded random weights: the paper's "without the pretrained text
    /// encoder" ablation). Read by [`crate::model::encoder::text::InstructionEncoder::from_config`].
    #[serde(default)]
    pub text_init: TextInit,
}

/// Initial weights of the `minilm-views` text encoder.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub enum TextInit {
    /// all-MiniLM-L6-v2's pretrained weights (`model.safetensors`).
    #[default]
    Pretrained,
    /// BERT's own initialisation (weights and embeddings `N(0, 0.02)`, zero biases, unit
    /// LayerNorm), drawn from a ChaCha8 generator seeded with `seed`: the same weights for the
    /// same seed on every machine. Only the tokenizer is read from the MiniLM folder.
    Random {
        /// Seed of the weight generator.
        seed: u64,
    },
}

/// Qwen3-VL (paper backbone: Qwen3-VL-4B-Instruct). Values of its Hugging Face `config.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Qwen3VlConfig {
    /// Text vocabulary size.
    pub vocab_size: usize,
    /// Text hidden size (`d_vl`).
    pub hidden_size: usize,
    /// Text MLP intermediate size.
    pub intermediate_size: usize,
    /// Text decoder layers.
    pub num_hidden_layers: usize,
    /// Query heads.
    pub num_attention_heads: usize,
    /// Key/value heads (grouped-query attention).
    pub num_key_value_heads: usize,
    /// Head dimension.
    pub head_dim: usize,
    /// Whether the LM head is tied to the embeddings (no separate weight).
    pub tie_word_embeddings: bool,
    /// Vision transformer depth.
    pub vision_depth: usize,
    /// Vision hidden size.
    pub vision_hidden_size: usize,
    /// Vision MLP intermediate size.
    pub vision_intermediate_size: usize,
    /// Vision patch side, pixels.
    pub vision_patch_size: usize,
    /// Frames per temporal patch.
    pub vision_temporal_patch_size: usize,
    /// Side of the patch merge window.
    pub vision_spatial_merge_size: usize,
    /// Learned vision position embeddings.
    pub vision_num_position_embeddings: usize,
    /// Vision layers whose outputs are injected into the text model (DeepStack).
    pub deepstack_visual_indexes: Vec<usize>,
    /// Hidden states taken for DiT conditioning (paper: 18): the outputs of text layers
    /// `1..=num_conditioning_layers`.
    pub num_conditioning_layers: usize,
    /// A Hugging Face Qwen3-VL folder (`config.json` + safetensors), e.g. a download of
    /// `Qwen/Qwen3-VL-4B-Instruct`, loaded by
    /// [`crate::model::encoder::qwen3_vl::Qwen3VlEncoder::try_from_config`], which checks the
    /// fields above against its `config.json`. Default: unset (the config only sizes the model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weights_dir: Option<std::path::PathBuf>,
    /// Rendered views per observation fed to the vision tower (paper: 3).
    #[serde(default = "default_num_views")]
    pub num_views: usize,
    /// Side of each square view, pixels: a multiple of `vision_patch_size *
    /// vision_spatial_merge_size` (32 for Qwen3-VL-4B), as the port does not resize. Each view
    /// becomes `(image_size / 32)²` image tokens at 4B (224 px: 49).
    #[serde(default = "default_qwen_image_size")]
    pub image_size: usize,
    /// Longest instruction, in BPE tokens (the chat template's own tokens not counted);
    /// longer ones are cut.
    #[serde(default = "default_max_text_tokens")]
    pub max_text_tokens: usize,
    /// Whether the backbone's weights train with the rest (the paper fine-tunes it at a low
    /// learning rate after its first 1k steps); `false`: frozen, no gradients.
    #[serde(default)]
    pub trainable: bool,
}

fn default_num_views() -> usize {
    3
}
fn default_qwen_image_size() -> usize {
    224
}
fn default_max_text_tokens() -> usize {
    64
}

/// One multi-scale-grouping set-abstraction stage of PointNet++.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SetAbstractionConfig {
    /// Centres chosen by farthest point sampling.
    pub num_centres: usize,
    /// Ball radius of each scale, metres.
    pub radii_m: Vec<f32>,
    /// Neighbours gathered per centre at each scale.
    pub num_neighbours: Vec<usize>,
    /// Shared-MLP widths of each scale (Linear + LayerNorm + ReLU per width).
    pub mlp_widths: Vec<Vec<usize>>,
}

impl SetAbstractionConfig {
    /// Channels out of the stage: the sum of the last width of each scale.
    pub fn out_channels(&self) -> usize {
        self.mlp_widths
            .iter()
            .map(|w| *w.last().unwrap_or(&0))
            .sum()
    }
}

/// PointNet++ with multi-scale grouping, global abstraction and feature propagation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointNetConfig {
    /// First set abstraction (paper: 512 centres, radii 0.1/0.2/0.4 m, 32/64/128 neighbours).
    pub stage1: SetAbstractionConfig,
    /// Second set abstraction (paper: 128 centres, radii 0.4/0.8 m, 64/128 neighbours).
    pub stage2: SetAbstractionConfig,
    /// Global abstraction widths; the last is the global point-token dimension (paper: 1024).
    pub global_mlp_widths: Vec<usize>,
    /// Feature propagation from the global token to stage-2 points.
    pub fp3_widths: Vec<usize>,
    /// Feature propagation from stage-2 to stage-1 points.
    pub fp2_widths: Vec<usize>,
    /// Feature propagation from stage-1 to the input points.
    pub fp1_widths: Vec<usize>,
}

impl PointNetConfig {
    /// Dimension of the global point token `z_P`.
    pub fn token_dim(&self) -> usize {
        *self.global_mlp_widths.last().unwrap_or(&0)
    }
}

/// The flow-matching DiT action head.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DitConfig {
    /// Token width `d` (paper: 1024).
    pub hidden_size: usize,
    /// Blocks (paper: 18). Even blocks cross-attend, odd blocks self-attend causally.
    pub depth: usize,
    /// Attention heads (paper: 16).
    pub num_heads: usize,
    /// MLP expansion ratio.
    pub mlp_ratio: usize,
    /// Dropout probability on attention and MLP outputs (paper: 0.1).
    pub dropout: f64,
    /// Learned future-query tokens `z_F` (paper: 8).
    pub num_future_queries: usize,
    /// Sine–cosine frequencies of the time embedding (the embedding has this many values).
    pub time_embedding_dim: usize,
    /// Local geometry in the head's context: the stage-2 PointNet++ centres (their features
    /// and xyz, projected to the hidden-state width) are extra keys/values of every
    /// cross-attention block, beside the hidden states. `false` is the paper's layout (the
    /// geometry reaches the head only as the global point token); docs/MODEL.md measures both.
    #[serde(default)]
    pub point_context: bool,
}

/// The affordance head.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AffordanceConfig {
    /// Width of the fused geometry–language feature (paper: 1024).
    pub fusion_dim: usize,
    /// Heads of the token-to-hidden-state cross-attention.
    pub num_heads: usize,
    /// Width of the point-embedding head (paper: 512).
    pub point_embedding_dim: usize,
}

/// Flow-matching time distribution `t ~ Beta(alpha, beta)` and Euler sampler.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlowConfig {
    /// Beta distribution `alpha` (paper: 2.0; with `beta` = 1 the density is `2t`).
    pub time_beta_alpha: f64,
    /// Beta distribution `beta` (paper: 1.0).
    pub time_beta_beta: f64,
    /// Euler steps `K` from `t = 0` (noise) to `t = 1` (action) (paper: 32).
    pub num_euler_steps: usize,
    /// Multiplier of `t` before the sine–cosine embedding (1000, as in DiT).
    pub time_embedding_scale: f64,
}

/// Loss weights (paper values).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LossConfig {
    /// Focal loss `alpha` (paper: 0.5).
    pub focal_alpha: f64,
    /// Focal loss `gamma` (paper: 2.0).
    pub focal_gamma: f64,
    /// Dice loss weight `lambda_dice` (paper: 1.0).
    pub dice_weight: f64,
    /// Affordance loss weight `lambda_aff` in `L = L_act + lambda_aff L_aff` (paper: 0.3).
    pub affordance_weight: f64,
}

impl Default for FlowConfig {
    fn default() -> Self {
        Self {
            time_beta_alpha: 2.0,
            time_beta_beta: 1.0,
            num_euler_steps: 32,
            time_embedding_scale: 1000.0,
        }
    }
}

impl Default for LossConfig {
    fn default() -> Self {
        Self {
            focal_alpha: 0.5,
            focal_gamma: 2.0,
            dice_weight: 1.0,
            affordance_weight: 0.3,
        }
    }
}

impl Qwen3VlConfig {
    /// Qwen3-VL-4B-Instruct (its Hugging Face `config.json`), 18 conditioning layers.
    pub fn qwen3_vl_4b() -> Self {
        Self {
            vocab_size: 151_936,
            hidden_size: 2560,
            intermediate_size: 9728,
            num_hidden_layers: 36,
            num_attention_heads: 32,
            num_key_value_heads: 8,
            head_dim: 128,
            tie_word_embeddings: true,
            vision_depth: 24,
            vision_hidden_size: 1024,
            vision_intermediate_size: 4096,
            vision_patch_size: 16,
            vision_temporal_patch_size: 2,
            vision_spatial_merge_size: 2,
            vision_num_position_embeddings: 2304,
            deepstack_visual_indexes: vec![5, 11, 17],
            num_conditioning_layers: 18,
            weights_dir: None,
            num_views: default_num_views(),
            image_size: default_qwen_image_size(),
            max_text_tokens: default_max_text_tokens(),
            trainable: false,
        }
    }
}

impl Default for MinilmViewsConfig {
    fn default() -> Self {
        Self {
            text_hidden_size: 384,
            num_views: 3,
            image_size: 64,
            patch_size: 16,
            fusion_width: 128,
            fusion_heads: 4,
            fusion_layers: 6,
            mlp_ratio: 4,
            max_text_tokens: 64,
            text_init: TextInit::Pretrained,
        }
    }
}

impl Default for OdgModelConfig {
    /// The small CPU configuration (3.5 M trainable parameters): DiT width 128, 6 blocks,
    /// 4 heads; PointNet++ keeps the paper's radii and the two-stage MSG layout with half the
    /// centres (256 / 64) and a quarter of the neighbours and widths; global token 256.
    fn default() -> Self {
        Self {
            action_dim: ACTION_DIM,
            num_points: 2048,
            encoder: EncoderConfig::MinilmViews(MinilmViewsConfig::default()),
            pointnet: PointNetConfig {
                stage1: SetAbstractionConfig {
                    num_centres: 256,
                    radii_m: vec![0.1, 0.2, 0.4],
                    num_neighbours: vec![8, 16, 32],
                    mlp_widths: vec![vec![16, 32], vec![16, 32], vec![32, 64]],
                },
                stage2: SetAbstractionConfig {
                    num_centres: 64,
                    radii_m: vec![0.4, 0.8],
                    num_neighbours: vec![16, 32],
                    mlp_widths: vec![vec![64, 64], vec![64, 128]],
                },
                global_mlp_widths: vec![128, 256],
                fp3_widths: vec![128],
                fp2_widths: vec![128],
                fp1_widths: vec![64],
            },
            dit: DitConfig {
                hidden_size: 128,
                depth: 6,
                num_heads: 4,
                mlp_ratio: 4,
                dropout: 0.1,
                num_future_queries: 8,
                time_embedding_dim: 128,
                point_context: false,
            },
            affordance: AffordanceConfig {
                fusion_dim: 128,
                num_heads: 4,
                point_embedding_dim: 128,
            },
            flow: FlowConfig::default(),
            loss: LossConfig::default(),
        }
    }
}

impl OdgModelConfig {
    /// The paper's configuration (its hyperparameter table): Qwen3-VL-4B with 18 conditioning
    /// hidden states, 2048 points, PointNet++ MSG 512/128 centres, radii 0.1/0.2/0.4 and
    /// 0.4/0.8 m, 32/64/128 and 64/128 neighbours, a 1024-d global token; DiT width 1024,
    /// 18 blocks, 16 heads, dropout 0.1, 8 future queries; affordance fusion 1024, point
    /// embedding 512. Set-abstraction and propagation widths, which the paper does not list,
    /// are those of the original PointNet++ MSG segmentation network.
    pub fn paper() -> Self {
        Self {
            action_dim: ACTION_DIM,
            num_points: 2048,
            encoder: EncoderConfig::Qwen3Vl(Qwen3VlConfig::qwen3_vl_4b()),
            pointnet: PointNetConfig {
                stage1: SetAbstractionConfig {
                    num_centres: 512,
                    radii_m: vec![0.1, 0.2, 0.4],
                    num_neighbours: vec![32, 64, 128],
                    mlp_widths: vec![vec![32, 32, 64], vec![64, 64, 128], vec![64, 96, 128]],
                },
                stage2: SetAbstractionConfig {
                    num_centres: 128,
                    radii_m: vec![0.4, 0.8],
                    num_neighbours: vec![64, 128],
                    mlp_widths: vec![vec![128, 128, 256], vec![128, 196, 256]],
                },
                global_mlp_widths: vec![256, 512, 1024],
                fp3_widths: vec![256, 256],
                fp2_widths: vec![256, 128],
                fp1_widths: vec![128, 128],
            },
            dit: DitConfig {
                hidden_size: 1024,
                depth: 18,
                num_heads: 16,
                mlp_ratio: 4,
                dropout: 0.1,
                num_future_queries: 8,
                time_embedding_dim: 256,
                point_context: false,
            },
            affordance: AffordanceConfig {
                fusion_dim: 1024,
                num_heads: 16,
                point_embedding_dim: 512,
            },
            flow: FlowConfig::default(),
            loss: LossConfig::default(),
        }
    }

    /// A tiny configuration for unit tests (seconds on a CPU in a debug build).
    pub fn tiny_for_tests() -> Self {
        Self {
            action_dim: ACTION_DIM,
            num_points: 64,
            encoder: EncoderConfig::MinilmViews(MinilmViewsConfig {
                text_hidden_size: 384,
                num_views: 3,
                image_size: 16,
                patch_size: 8,
                fusion_width: 32,
                fusion_heads: 2,
                fusion_layers: 2,
                mlp_ratio: 2,
                max_text_tokens: 16,
                text_init: TextInit::Pretrained,
            }),
            pointnet: PointNetConfig {
                stage1: SetAbstractionConfig {
                    num_centres: 16,
                    radii_m: vec![0.05, 0.1],
                    num_neighbours: vec![4, 8],
                    mlp_widths: vec![vec![8], vec![8, 16]],
                },
                stage2: SetAbstractionConfig {
                    num_centres: 4,
                    radii_m: vec![0.1],
                    num_neighbours: vec![8],
                    mlp_widths: vec![vec![16]],
                },
                global_mlp_widths: vec![32],
                fp3_widths: vec![16],
                fp2_widths: vec![16],
                fp1_widths: vec![16],
            },
            dit: DitConfig {
                hidden_size: 32,
                depth: 2,
                num_heads: 2,
                mlp_ratio: 2,
                dropout: 0.0,
                num_future_queries: 2,
                time_embedding_dim: 16,
                point_context: false,
            },
            affordance: AffordanceConfig {
                fusion_dim: 16,
                num_heads: 2,
                point_embedding_dim: 16,
            },
            flow: FlowConfig::default(),
            loss: LossConfig::default(),
        }
    }

    /// Width `d_vl` of the conditioning hidden states.
    pub fn conditioning_width(&self) -> usize {
        match &self.encoder {
            EncoderConfig::MinilmViews(c) => c.fusion_width,
            EncoderConfig::Qwen3Vl(c) => c.hidden_size,
        }
    }

    /// Number `L` of conditioning hidden states the encoder returns.
    pub fn num_hidden_states(&self) -> usize {
        match &self.encoder {
            EncoderConfig::MinilmViews(c) => c.fusion_layers,
            EncoderConfig::Qwen3Vl(c) => c.num_conditioning_layers,
        }
    }

    /// Checks the cross-field rules; the error names the field and what was expected.
    pub fn validate(&self) -> Result<()> {
        fn bad(field: &str, value: impl std::fmt::Debug, expected: &str) -> ModelError {
            ModelError::InvalidConfig {
                field: field.to_string(),
                value: format!("{value:?}"),
                expected: expected.to_string(),
            }
        }
        if self.action_dim == 0 {
            return Err(bad(
                "action_dim",
                self.action_dim,
                "a positive number (31 for the Shadow Hand)",
            ));
        }
        let d = &self.dit;
        if d.hidden_size == 0 || d.num_heads == 0 || !d.hidden_size.is_multiple_of(d.num_heads) {
            return Err(bad(
                "dit.num_heads",
                d.num_heads,
                "a positive divisor of dit.hidden_size",
            ));
        }
        if d.depth == 0 {
            return Err(bad("dit.depth", d.depth, "at least 1 block"));
        }
        if !(0.0..1.0).contains(&d.dropout) {
            return Err(bad("dit.dropout", d.dropout, "a probability in [0, 1)"));
        }
        if d.time_embedding_dim < 2 || !d.time_embedding_dim.is_multiple_of(2) {
            return Err(bad(
                "dit.time_embedding_dim",
                d.time_embedding_dim,
                "an even number >= 2",
            ));
        }
        if self.num_hidden_states() < d.depth {
            return Err(bad(
                "encoder hidden states",
                self.num_hidden_states(),
                "at least dit.depth hidden states (block i cross-attends to hidden state i)",
            ));
        }
        if let EncoderConfig::MinilmViews(e) = &self.encoder {
            if e.patch_size == 0 || !e.image_size.is_multiple_of(e.patch_size) {
                return Err(bad(
                    "encoder.patch_size",
                    e.patch_size,
                    "a positive divisor of encoder.image_size",
                ));
            }
            if e.fusion_heads == 0 || !e.fusion_width.is_multiple_of(e.fusion_heads) {
                return Err(bad(
                    "encoder.fusion_heads",
                    e.fusion_heads,
                    "a positive divisor of encoder.fusion_width",
                ));
            }
            if e.num_views == 0 {
                return Err(bad("encoder.num_views", e.num_views, "at least 1 view"));
            }
            if e.max_text_tokens < 2 {
                return Err(bad(
                    "encoder.max_text_tokens",
                    e.max_text_tokens,
                    "at least 2 ([CLS] and [SEP])",
                ));
            }
        }
        if let EncoderConfig::Qwen3Vl(q) = &self.encoder {
            let unit = q.vision_patch_size * q.vision_spatial_merge_size;
            if unit == 0 || q.image_size == 0 || !q.image_size.is_multiple_of(unit) {
                return Err(bad(
                    "encoder.image_size",
                    q.image_size,
                    &format!(
                        "a positive multiple of vision_patch_size * vision_spatial_merge_size = {unit}"
                    ),
                ));
            }
            if q.num_views == 0 {
                return Err(bad("encoder.num_views", q.num_views, "at least 1 view"));
            }
            if q.num_conditioning_layers == 0 || q.num_conditioning_layers > q.num_hidden_layers {
                return Err(bad(
                    "encoder.num_conditioning_layers",
                    q.num_conditioning_layers,
                    &format!("1..={} (encoder.num_hidden_layers)", q.num_hidden_layers),
                ));
            }
            if q.max_text_tokens == 0 {
                return Err(bad(
                    "encoder.max_text_tokens",
                    q.max_text_tokens,
                    "at least 1",
                ));
            }
        }
        let a = &self.affordance;
        if a.num_heads == 0 || !a.fusion_dim.is_multiple_of(a.num_heads) {
            return Err(bad(
                "affordance.num_heads",
                a.num_heads,
                "a positive divisor of affordance.fusion_dim",
            ));
        }
        for (name, s) in [
            ("pointnet.stage1", &self.pointnet.stage1),
            ("pointnet.stage2", &self.pointnet.stage2),
        ] {
            let scales = s.radii_m.len();
            if scales == 0 || s.num_neighbours.len() != scales || s.mlp_widths.len() != scales {
                return Err(bad(
                    &format!("{name}.radii_m/num_neighbours/mlp_widths"),
                    (s.radii_m.len(), s.num_neighbours.len(), s.mlp_widths.len()),
                    "one radius, one neighbour count and one width list per scale (at least one scale)",
                ));
            }
            if s.radii_m.iter().any(|r| !(r.is_finite() && *r > 0.0)) {
                return Err(bad(
                    &format!("{name}.radii_m"),
                    &s.radii_m,
                    "positive finite radii in metres",
                ));
            }
            if s.num_neighbours.contains(&0)
                || s.mlp_widths.iter().any(|w| w.is_empty() || w.contains(&0))
            {
                return Err(bad(
                    name,
                    s,
                    "positive neighbour counts and non-empty positive widths",
                ));
            }
            if s.num_centres == 0 {
                return Err(bad(
                    &format!("{name}.num_centres"),
                    s.num_centres,
                    "at least 1",
                ));
            }
        }
        if self.pointnet.stage2.num_centres > self.pointnet.stage1.num_centres {
            return Err(bad(
                "pointnet.stage2.num_centres",
                self.pointnet.stage2.num_centres,
                "at most pointnet.stage1.num_centres",
            ));
        }
        if self.num_points < self.pointnet.stage1.num_centres {
            return Err(bad(
                "num_points",
                self.num_points,
                "at least pointnet.stage1.num_centres",
            ));
        }
        let p = &self.pointnet;
        for (name, w) in [
            ("pointnet.global_mlp_widths", &p.global_mlp_widths),
            ("pointnet.fp3_widths", &p.fp3_widths),
            ("pointnet.fp2_widths", &p.fp2_widths),
            ("pointnet.fp1_widths", &p.fp1_widths),
        ] {
            if w.is_empty() || w.contains(&0) {
                return Err(bad(name, w, "a non-empty list of positive widths"));
            }
        }
        if !(self.flow.time_beta_alpha > 0.0 && self.flow.time_beta_beta > 0.0) {
            return Err(bad(
                "flow.time_beta_alpha/beta",
                (self.flow.time_beta_alpha, self.flow.time_beta_beta),
                "positive Beta parameters",
            ));
        }
        if self.flow.num_euler_steps == 0 {
            return Err(bad(
                "flow.num_euler_steps",
                self.flow.num_euler_steps,
                "at least 1",
            ));
        }
        Ok(())
    }

    /// Parameter counts from the config alone (no weight is allocated).
    pub fn param_count(&self) -> ParamCount {
        let d_vl = self.conditioning_width();
        let (encoder_frozen, encoder_trainable) = match &self.encoder {
            EncoderConfig::MinilmViews(c) => (count::minilm_l6(), count::minilm_views_trainable(c)),
            EncoderConfig::Qwen3Vl(c) if c.trainable => (0, count::qwen3_vl(c)),
            EncoderConfig::Qwen3Vl(c) => (count::qwen3_vl(c), 0),
        };
        ParamCount {
            encoder_frozen,
            encoder_trainable,
            pointnet: count::pointnet(&self.pointnet, self.affordance.fusion_dim),
            dit: count::dit(
                &self.dit,
                self.action_dim,
                self.pointnet.token_dim(),
                self.pointnet.stage2.out_channels(),
                d_vl,
            ),
            affordance: count::affordance(&self.affordance, &self.pointnet, d_vl),
        }
    }
}

/// Parameter counts per part.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct ParamCount {
    /// The pretrained vision-language weights (frozen MiniLM, or the whole Qwen3-VL, which the
    /// paper fine-tunes at a low learning rate after its first 1k steps).
    pub encoder_frozen: usize,
    /// Trainable encoder parts (patch encoder and fusion transformer of `minilm-views`).
    pub encoder_trainable: usize,
    /// PointNet++ (set abstraction, global abstraction, feature propagation).
    pub pointnet: usize,
    /// The DiT action head.
    pub dit: usize,
    /// The affordance head (fusion cross-attention and point-embedding head).
    pub affordance: usize,
}

impl ParamCount {
    /// All parameters.
    pub fn total(&self) -> usize {
        self.encoder_frozen + self.encoder_trainable + self.pointnet + self.dit + self.affordance
    }

    /// Parameters of [`crate::model::OdgModel`] (everything but the pretrained encoder weights).
    pub fn odg_model(&self) -> usize {
        self.encoder_trainable + self.pointnet + self.dit + self.affordance
    }
}

/// Closed-form parameter counts of every module, mirroring their `init`.
pub(crate) mod count {
    use super::*;

    pub fn linear(d_in: usize, d_out: usize) -> usize {
        d_in * d_out + d_out
    }
    pub fn layer_norm(d: usize) -> usize {
        2 * d
    }
    /// [`crate::model::attention::MultiHeadAttention`]: q from `d_q`, k/v from `d_kv`, out.
    pub fn attention(d: usize, d_q: usize, d_kv: usize) -> usize {
        linear(d_q, d) + 2 * linear(d_kv, d) + linear(d, d)
    }
    /// [`crate::model::mlp::Mlp`].
    pub fn mlp(d: usize, ratio: usize) -> usize {
        linear(d, d * ratio) + linear(d * ratio, d)
    }
    /// A stack of Linear + LayerNorm layers.
    pub fn shared_mlp(d_in: usize, widths: &[usize]) -> usize {
        let mut n = 0;
        let mut c = d_in;
        for &w in widths {
            n += linear(c, w) + layer_norm(w);
            c = w;
        }
        n
    }

    pub fn minilm_l6() -> usize {
        let (v, h, i, layers) = (30_522, 384, 1536, 6);
        let embeddings = v * h + 512 * h + 2 * h + layer_norm(h);
        let layer = 4 * linear(h, h) + layer_norm(h) + linear(h, i) + linear(i, h) + layer_norm(h);
        embeddings + layers * layer
    }

    pub fn minilm_views_trainable(c: &MinilmViewsConfig) -> usize {
        let w = c.fusion_width;
        let patches = (c.image_size / c.patch_size).pow(2);
        let patch = linear(3 * c.patch_size * c.patch_size, w) + patches * w + c.num_views * w;
        let text = linear(c.text_hidden_size, w);
        let layer = 2 * layer_norm(w) + attention(w, w, w) + mlp(w, c.mlp_ratio);
        patch + text + c.fusion_layers * layer
    }

    pub fn qwen3_vl(c: &Qwen3VlConfig) -> usize {
        let h = c.hidden_size;
        let q = c.num_attention_heads * c.head_dim;
        let kv = c.num_key_value_heads * c.head_dim;
        // Text: no biases; RMSNorm on q and k per head; SwiGLU MLP; tied LM head.
        let text_layer =
            h * q + 2 * h * kv + q * h + 2 * c.head_dim + 3 * h * c.intermediate_size + 2 * h;
        let lm_head = if c.tie_word_embeddings {
            0
        } else {
            c.vocab_size * h
        };
        let text = c.vocab_size * h + c.num_hidden_layers * text_layer + h + lm_head;
        // Vision: Conv3d patch embedding, learned positions, LayerNorm blocks with biases.
        let vh = c.vision_hidden_size;
        let patch_embed = 3 * c.vision_temporal_patch_size * c.vision_patch_size.pow(2) * vh + vh;
        let block = 2 * layer_norm(vh)
            + linear(vh, 3 * vh)
            + linear(vh, vh)
            + linear(vh, c.vision_intermediate_size)
            + linear(c.vision_intermediate_size, vh);
        let merged = vh * c.vision_spatial_merge_size.pow(2);
        let merger = layer_norm(vh) + linear(merged, merged) + linear(merged, h);
        let deepstack_merger = layer_norm(merged) + linear(merged, merged) + linear(merged, h);
        let vision = patch_embed
            + c.vision_num_position_embeddings * vh
            + c.vision_depth * block
            + merger
            + c.deepstack_visual_indexes.len() * deepstack_merger;
        text + vision
    }

    fn set_abstraction(s: &SetAbstractionConfig, c_in: usize) -> usize {
        s.mlp_widths.iter().map(|w| shared_mlp(c_in + 3, w)).sum()
    }

    pub fn pointnet(p: &PointNetConfig, fusion_dim: usize) -> usize {
        let c1 = p.stage1.out_channels();
        let c2 = p.stage2.out_channels();
        let token = p.token_dim();
        let fp3_out = *p.fp3_widths.last().unwrap_or(&0);
        let fp2_out = *p.fp2_widths.last().unwrap_or(&0);
        set_abstraction(&p.stage1, 3)
            + set_abstraction(&p.stage2, c1)
            + shared_mlp(3 + c2, &p.global_mlp_widths)
            + layer_norm(token)
            + shared_mlp(c2 + token + fusion_dim, &p.fp3_widths)
            + shared_mlp(fp3_out + c1 + fusion_dim, &p.fp2_widths)
            + shared_mlp(fp2_out + 6 + fusion_dim, &p.fp1_widths)
    }

    pub fn dit(
        d: &DitConfig,
        action_dim: usize,
        token_dim: usize,
        centre_channels: usize,
        d_vl: usize,
    ) -> usize {
        let h = d.hidden_size;
        let seq = 2 + d.num_future_queries;
        let point_context = if d.point_context {
            linear(centre_channels + 3, d_vl)
        } else {
            0
        };
        let inputs = linear(action_dim, h)
            + linear(token_dim, h)
            + d.num_future_queries * h
            + seq * h
            + point_context;
        let time = linear(d.time_embedding_dim, h) + linear(h, h);
        let mut blocks = 0;
        for i in 0..d.depth {
            let attention = if i % 2 == 0 {
                layer_norm(d_vl) + attention(h, h, d_vl)
            } else {
                attention(h, h, h)
            };
            blocks += linear(h, 4 * h) + attention + mlp(h, d.mlp_ratio);
        }
        let head = linear(h, 2 * h) + linear(h, h) + linear(h, action_dim);
        inputs + time + blocks + head
    }

    pub fn affordance(a: &AffordanceConfig, p: &PointNetConfig, d_vl: usize) -> usize {
        let f = a.fusion_dim;
        let fusion = linear(p.token_dim(), f)
            + layer_norm(d_vl)
            + attention(f, f, d_vl)
            + layer_norm(f)
            + mlp(f, 4);
        let fp1_out = *p.fp1_widths.last().unwrap_or(&0);
        let head = linear(fp1_out, a.point_embedding_dim) + linear(a.point_embedding_dim, 1);
        fusion + head
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_and_paper_and_tiny_configs_validate() {
        OdgModelConfig::default().validate().unwrap();
        OdgModelConfig::paper().validate().unwrap();
        OdgModelConfig::tiny_for_tests().validate().unwrap();
    }

    #[test]
    fn paper_config_holds_the_hyperparameter_table() {
        let c = OdgModelConfig::paper();
        assert_eq!(c.num_points, 2048);
        assert_eq!(c.action_dim, 31);
        assert_eq!(c.pointnet.stage1.num_centres, 512);
        assert_eq!(c.pointnet.stage1.radii_m, vec![0.1, 0.2, 0.4]);
        assert_eq!(c.pointnet.stage1.num_neighbours, vec![32, 64, 128]);
        assert_eq!(c.pointnet.stage2.num_centres, 128);
        assert_eq!(c.pointnet.stage2.radii_m, vec![0.4, 0.8]);
        assert_eq!(c.pointnet.stage2.num_neighbours, vec![64, 128]);
        assert_eq!(c.pointnet.token_dim(), 1024);
        assert_eq!(
            (c.dit.depth, c.dit.hidden_size, c.dit.num_heads),
            (18, 1024, 16)
        );
        assert_eq!(c.dit.dropout, 0.1);
        assert_eq!(c.dit.num_future_queries, 8);
        assert_eq!(c.num_hidden_states(), 18);
        assert_eq!(
            (
                c.flow.time_beta_alpha,
                c.flow.time_beta_beta,
                c.flow.num_euler_steps
            ),
            (2.0, 1.0, 32)
        );
        assert_eq!(
            (c.affordance.fusion_dim, c.affordance.point_embedding_dim),
            (1024, 512)
        );
        assert_eq!(
            (
                c.loss.focal_alpha,
                c.loss.focal_gamma,
                c.loss.dice_weight,
                c.loss.affordance_weight
            ),
            (0.5, 2.0, 1.0, 0.3)
        );
    }

    #[test]
    fn paper_config_parameter_count_is_about_four_billion_without_allocating() {
        let count = OdgModelConfig::paper().param_count();
        // Qwen3-VL-4B-Instruct is published as 4.44 B parameters (tied embeddings).
        let backbone = count.encoder_frozen as f64;
        assert!(
            (4.3e9..4.6e9).contains(&backbone),
            "Qwen3-VL-4B count {backbone}"
        );
        // A 1024-wide, 18-block DiT with cross-attention: 12 h^2 per block ~ 0.2-0.3 B.
        let dit = count.dit as f64;
        assert!((1.8e8..3.5e8).contains(&dit), "DiT count {dit}");
        assert!(count.total() > count.encoder_frozen + count.dit);
        println!(
            "paper config parameters: {count:?}, total {}",
            count.total()
        );
    }

    #[test]
    fn default_config_matches_the_pytorch_benchmark_model_in_size() {
        // `scripts/model_bench_torch.py` re-implements the default architecture in PyTorch;
        // its `sum(p.numel())` is 3_522_912. The same number here means the same layers.
        let count = OdgModelConfig::default().param_count();
        println!(
            "default config parameters: {count:?}, odg_model {}",
            count.odg_model()
        );
        assert_eq!(count.odg_model(), 3_522_912);
    }

    #[test]
    fn config_round_trips_through_json_and_rejects_unknown_keys() {
        let c = OdgModelConfig::default();
        let text = serde_json::to_string_pretty(&c).unwrap();
        let back: OdgModelConfig = serde_json::from_str(&text).unwrap();
        assert_eq!(back, c);
        let with_typo = text.replacen("\"depth\"", "\"deepth\"", 1);
        let err = serde_json::from_str::<OdgModelConfig>(&with_typo)
            .unwrap_err()
            .to_string();
        assert!(err.contains("deepth"), "{err}");
    }

    #[test]
    fn validate_names_the_bad_field() {
        let mut c = OdgModelConfig::default();
        c.dit.num_heads = 5;
        let err = c.validate().unwrap_err().to_string();
        assert!(err.contains("dit.num_heads"), "{err}");
        let mut c = OdgModelConfig::default();
        c.pointnet.stage1.num_neighbours.pop();
        let err = c.validate().unwrap_err().to_string();
        assert!(err.contains("pointnet.stage1"), "{err}");
        let mut c = OdgModelConfig::default();
        c.dit.depth = 8;
        let err = c.validate().unwrap_err().to_string();
        assert!(err.contains("hidden states"), "{err}");
    }
}
