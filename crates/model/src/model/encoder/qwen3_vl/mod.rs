//! Qwen3-VL ported to burn: loads Hugging Face Qwen3-VL safetensors (names as Hugging Face
//! saves them) and returns the text model's hidden states, the conditioning `{H^l}` of the
//! paper (18 layers of Qwen3-VL-4B-Instruct).
//!
//! Reference: Hugging Face transformers `models/qwen3_vl/modeling_qwen3_vl.py` (5.27.1);
//! parity with it is tested on a tiny random configuration (`tests/fixtures/qwen3_vl_tiny`,
//! made by `scripts/qwen3_vl_fixture.py`).
//!
//! ```text
//! pixel_values [N, C*T*P*P] ─► VisionModel ─► image tokens [N/m², d] ─┐   DeepStack [N/m², d] × K
//!                                                                     ▼          │ (+ after layer k)
//! input_ids [B, S] ─► embed ─► scatter at image tokens ─► TextModel (L layers, M-RoPE, causal) ─► {H^l} [B, S, d]
//!                     rope_index (T, H, W ids) ───────────────────────┘
//! ```
//!
//! Files: [`config`] (config.json → architecture, check against the model config),
//! [`loader`] (safetensors by HF name), [`rope`] (M-RoPE, `get_rope_index`, 2-D vision RoPE),
//! [`vision`], [`merger`] (patch and DeepStack mergers), [`text`], [`processor`] (RGB image →
//! normalised patches, the HF processor's layout), [`error`].
//!
//! Not ported: videos (`pixel_values_videos`), the LM head and generation (only hidden states
//! are needed), KV caching.

pub mod config;
pub mod error;
pub mod loader;
pub mod merger;
pub mod processor;
pub mod prompt;
pub mod rope;
pub mod text;
pub mod vision;

use std::path::{Path, PathBuf};

use burn::prelude::*;
use burn::tensor::{Int, TensorData};

use super::Conditioning;
use crate::config::Qwen3VlConfig;
pub use config::Qwen3VlArch;
pub use error::Qwen3VlError;
use loader::WeightFiles;
use processor::ImagePatcher;
pub use prompt::{Qwen3VlPrompt, Qwen3VlPrompter};
use rope::{MropePositions, mrope_cos_sin, rope_index};
use text::{DeepstackInput, TextModel, causal_bias, scatter_rows};
use vision::VisionModel;

/// One batch for Qwen3-VL, as the Hugging Face processor produces it.
#[derive(Debug, Clone)]
pub struct Qwen3VlInput {
    /// Token ids `[B][S]` (all rows one length). Each image is a run of
    /// `t * h * w / merge²` image tokens (`image_token_id`), usually between
    /// `<|vision_start|>` and `<|vision_end|>`.
    pub input_ids: Vec<Vec<u32>>,
    /// Token validity `[B][S]` (false = padding), or `None` if every token is real.
    pub valid: Option<Vec<Vec<bool>>>,
    /// Image patches `[N, C * T * P * P]` in the processor's layout (images concatenated in the
    /// order their token runs appear, row by row), or `None` for text only.
    pub pixel_values: Option<Tensor<2>>,
    /// Each image's grid `[t, h, w]` in patches (`image_grid_thw`).
    pub image_grid_thw: Vec<[usize; 3]>,
}

/// The frozen Qwen3-VL backbone (vision tower + text decoder).
#[derive(Module, Debug)]
pub struct Qwen3Vl {
    vision: VisionModel,
    text: TextModel,
    #[module(skip)]
    arch: Qwen3VlArch,
}

/// The Qwen3-VL encoder of the OpenDexGrasp model: the backbone and how many of its layers'
/// outputs are the conditioning. A module, so that [`crate::model::OdgModel`] trains it when
/// the config says `trainable` (its parameters then require gradients) and saves it.
#[derive(Module, Debug)]
pub struct Qwen3VlEncoder {
    /// The backbone.
    pub backbone: Qwen3Vl,
    /// Conditioning hidden states: the outputs of text layers `1..=num_conditioning_layers`.
    pub num_conditioning_layers: usize,
}

impl Qwen3Vl {
    /// Loads a Hugging Face Qwen3-VL folder (`config.json` + `model.safetensors` or the
    /// sharded `model.safetensors.index.json`), frozen (no gradients).
    ///
    /// Errors ([`Qwen3VlError`]): unreadable or unsupported `config.json` (naming the field),
    /// no weights, a missing tensor (naming it), a tensor of the wrong shape or dtype.
    pub fn load(dir: &Path, device: &Device) -> Result<Self, Qwen3VlError> {
        Ok(Self::load_trainable(dir, device)?.no_grad())
    }

    /// [`Qwen3Vl::load`] with every parameter requiring gradients (on an autodiff device),
    /// for fine-tuning.
    pub fn load_trainable(dir: &Path, device: &Device) -> Result<Self, Qwen3VlError> {
        let arch = Qwen3VlArch::from_file(&dir.join("config.json"))?;
        let files = WeightFiles::open(dir)?;
        Ok(Self {
            vision: VisionModel::load(&files, &arch.vision, device)?,
            text: TextModel::load(&files, &arch.text, device)?,
            arch,
        })
    }

    /// The architecture read from `config.json`.
    pub fn arch(&self) -> &Qwen3VlArch {
        &self.arch
    }

    /// The M-RoPE position ids of `input` (Hugging Face `get_rope_index`).
    pub fn rope_index(&self, input: &Qwen3VlInput) -> Result<MropePositions, Qwen3VlError> {
        rope_index(
            &input.input_ids,
            input.valid.as_deref(),
            &input.image_grid_thw,
            self.arch.image_token_id,
            self.arch.vision.spatial_merge_size,
        )
    }

    /// All `L + 1` hidden states `[B, S, d]` of the text model, as Hugging Face's
    /// `output_hidden_states` returns them: index 0 the input embeddings (image features
    /// scattered in), index `l` in `1..L` the output of text layer `l` (before its DeepStack
    /// addition), index `L` the last layer's output after the final RMSNorm.
    ///
    /// Errors: [`Qwen3VlError::BadInput`] naming the input: token ids outside the vocabulary,
    /// video tokens, image tokens that do not match `image_grid_thw`, `pixel_values` of the
    /// wrong shape or missing while images are listed.
    pub fn hidden_states(&self, input: &Qwen3VlInput) -> Result<Vec<Tensor<3>>, Qwen3VlError> {
        let arch = &self.arch;
        let bad = |name: &str, reason: String| Qwen3VlError::BadInput {
            name: name.into(),
            reason,
        };
        let positions = self.rope_index(input)?;
        let (b, s) = (positions.batch, positions.seq);
        let mut flat = Vec::with_capacity(b * s);
        for (r, row) in input.input_ids.iter().enumerate() {
            for (c, &id) in row.iter().enumerate() {
                if id as usize >= arch.text.vocab_size {
                    return Err(bad(
                        "input_ids",
                        format!(
                            "token {id} at [{r}, {c}] is outside the vocabulary of {}",
                            arch.text.vocab_size
                        ),
                    ));
                }
                if id == arch.video_token_id {
                    return Err(bad(
                        "input_ids",
                        format!(
                            "video token {id} at [{r}, {c}]: videos are not supported by this port"
                        ),
                    ));
                }
                flat.push(id as i64);
            }
        }
        let device = self.text_device();
        let ids = Tensor::<2, Int>::from_data(TensorData::new(flat.clone(), [b, s]), &device);
        let mut embeds = self.text.embed(ids);
        let mut deepstack = None;
        if !input.image_grid_thw.is_empty() {
            let Some(pixels) = &input.pixel_values else {
                return Err(bad(
                    "pixel_values",
                    format!(
                        "missing, but image_grid_thw lists {} images",
                        input.image_grid_thw.len()
                    ),
                ));
            };
            let vision = self.vision.forward(pixels.clone(), &input.image_grid_thw)?;
            // Image token k (row-major) takes merged image feature k.
            let mut next = 0i64;
            let gather: Vec<i64> = flat
                .iter()
                .map(|&id| {
                    if id == arch.image_token_id as i64 {
                        next += 1;
                        next
                    } else {
                        0
                    }
                })
                .collect();
            let gather =
                Tensor::<1, Int>::from_data(TensorData::new(gather.clone(), [b * s]), &device);
            let image_mask = gather.clone().greater_elem(0).float().reshape([b, s, 1]);
            embeds = embeds * (image_mask.neg() + 1.0)
                + scatter_rows(
                    vision.image_embeds,
                    gather.clone(),
                    [b, s, arch.text.hidden_size],
                );
            deepstack = Some(DeepstackInput {
                gather_index: gather,
                embeds: vision.deepstack_embeds,
            });
        } else if input.pixel_values.is_some() {
            return Err(bad(
                "image_grid_thw",
                "empty, but pixel_values are given".into(),
            ));
        }
        let (cos, sin) = mrope_cos_sin(
            &positions,
            arch.text.head_dim,
            arch.text.rope_theta,
            arch.text.mrope_section,
            &device,
        );
        let bias = causal_bias(input.valid.as_deref(), b, s, &device);
        Ok(self
            .text
            .forward(embeds, cos, sin, bias, deepstack.as_ref()))
    }

    fn text_device(&self) -> Device {
        self.text.devices()[0].clone()
    }
}

impl Qwen3VlEncoder {
    /// Loads the backbone named by `config.weights_dir` and checks `config` against its
    /// `config.json`.
    ///
    /// Errors: [`Qwen3VlError::BadInput`] (`weights_dir` unset), [`Qwen3VlError::ConfigMismatch`]
    /// naming the differing field, and every error of [`Qwen3Vl::load`].
    pub fn try_from_config(config: &Qwen3VlConfig, device: &Device) -> Result<Self, Qwen3VlError> {
        let Some(dir) = &config.weights_dir else {
            return Err(Qwen3VlError::BadInput {
                name: "encoder.weights_dir".into(),
                reason: "unset: point it at a Hugging Face Qwen3-VL folder (config.json + safetensors), \
                         e.g. a download of Qwen/Qwen3-VL-4B-Instruct"
                    .into(),
            });
        };
        let config_path = dir.join("config.json");
        let arch = Qwen3VlArch::from_file(&config_path)?;
        arch.check(config, &config_path)?;
        let backbone = if config.trainable {
            Qwen3Vl::load_trainable(dir, device)?
        } else {
            Qwen3Vl::load(dir, device)?
        };
        Ok(Self {
            backbone,
            num_conditioning_layers: config.num_conditioning_layers,
        })
    }

    /// The prompt builder for `config` (`weights_dir/tokenizer.json`, `num_views` views of
    /// `image_size` pixels, `max_text_tokens`).
    ///
    /// Errors: `weights_dir` unset, the tokenizer's errors ([`Qwen3VlPrompter::from_dir`]).
    pub fn prompter(&self, config: &Qwen3VlConfig) -> Result<Qwen3VlPrompter, Qwen3VlError> {
        let Some(dir) = &config.weights_dir else {
            return Err(Qwen3VlError::BadInput {
                name: "encoder.weights_dir".into(),
                reason: "unset: the tokenizer is read from weights_dir/tokenizer.json".into(),
            });
        };
        let vision = &self.backbone.arch().vision;
        let grid = config.image_size / vision.patch_size;
        let per_view = grid * grid / (vision.spatial_merge_size * vision.spatial_merge_size);
        Qwen3VlPrompter::from_dir(
            dir,
            config.num_views,
            per_view,
            config.max_text_tokens,
            self.backbone.arch().image_token_id,
        )
    }

    /// The vision tower's input for views `[B, V, 3, H, W]` (RGB in [0, 1]): the patches of
    /// every view, batch-major then view order (the order of the prompt's image runs), and
    /// one grid `[1, H/p, W/p]` per view. The views are read back to the host (they carry no
    /// gradient).
    ///
    /// Errors: a side that is not a multiple of patch × merge, a non-finite value.
    pub fn view_patches(
        &self,
        views: Tensor<5>,
    ) -> Result<(Tensor<2>, Vec<[usize; 3]>), Qwen3VlError> {
        let [b, v, c, h, w] = views.dims();
        if c != 3 {
            return Err(Qwen3VlError::BadInput {
                name: "views".into(),
                reason: format!("{c} channels, expected 3 (RGB)"),
            });
        }
        let device = views.device();
        let values: Vec<f32> = views
            .into_data()
            .convert::<f32>()
            .try_to_vec::<f32>()
            .map_err(|e| Qwen3VlError::BadInput {
                name: "views".into(),
                reason: format!("cannot read: {e:?}"),
            })?;
        let patcher = ImagePatcher::for_vision(&self.backbone.arch().vision);
        let image = 3 * h * w;
        let mut patches = Vec::with_capacity(values.len() * patcher.temporal_patch_size);
        let mut grids = Vec::with_capacity(b * v);
        for k in 0..b * v {
            let (p, grid) = patcher.patchify(&values[k * image..(k + 1) * image], h, w)?;
            patches.extend(p);
            grids.push(grid);
        }
        let patch_len = 3 * patcher.temporal_patch_size * patcher.patch_size.pow(2);
        let rows = patches.len() / patch_len;
        Ok((
            Tensor::from_data(TensorData::new(patches, [rows, patch_len]), &device),
            grids,
        ))
    }

    /// The conditioning of an observation batch: `prompt` (from [`Self::prompter`]) and its
    /// views `[B, V, 3, H, W]`.
    pub fn condition(
        &self,
        prompt: &Qwen3VlPrompt,
        views: Tensor<5>,
    ) -> Result<Conditioning, Qwen3VlError> {
        let (pixel_values, image_grid_thw) = self.view_patches(views)?;
        let padded = prompt.valid.iter().flatten().any(|v| !v);
        self.encode(&Qwen3VlInput {
            input_ids: prompt.input_ids.clone(),
            valid: padded.then(|| prompt.valid.clone()),
            pixel_values: Some(pixel_values),
            image_grid_thw,
        })
    }

    /// Loads `dir` and takes the model config from its `config.json`.
    pub fn try_from_dir(
        dir: &Path,
        num_conditioning_layers: usize,
        device: &Device,
    ) -> Result<Self, Qwen3VlError> {
        let arch = Qwen3VlArch::from_file(&dir.join("config.json"))?;
        let config = arch.to_model_config(num_conditioning_layers, Some(PathBuf::from(dir)));
        Self::try_from_config(&config, device)
    }

    /// The conditioning: the outputs of text layers `1..=num_conditioning_layers`, each
    /// `[B, S, d]` (see [`Qwen3Vl::hidden_states`]), and the token validity `[B, S]`.
    pub fn encode(&self, input: &Qwen3VlInput) -> Result<Conditioning, Qwen3VlError> {
        let mut states = self.backbone.hidden_states(input)?;
        states.truncate(self.num_conditioning_layers + 1);
        states.remove(0);
        let valid = input.valid.as_ref().map(|v| {
            let (b, s) = (v.len(), v[0].len());
            let flat: Vec<f32> = v
                .iter()
                .flatten()
                .map(|&x| if x { 1.0 } else { 0.0 })
                .collect();
            Tensor::<2>::from_data(TensorData::new(flat, [b, s]), &states[0].device())
        });
        Ok(Conditioning {
            hidden_states: states,
            valid,
        })
    }
}

#[cfg(test)]
mod tests;
