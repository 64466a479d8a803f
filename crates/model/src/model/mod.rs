//! The model, one module per file. Start at [`OdgModel`].
//!
//! ```text
//! minilm-views:
//! views [B,3,3,H,W] ─┐
//! instruction ─► MiniLM (frozen) ─► ViewTextFusion ─► {H^l} [B,S,d_vl] × L ──┐
//! qwen3-vl:                                                                 │
//! views + chat prompt ids ─► Qwen3-VL (frozen or trainable) ─► {H^l} ───────┤
//! points [B,N,6] ─► PointNet++ ─► z_P [B,D_P] ──┬──► DiT F(a_t, t, z_P, {H^l}) ─► v̂ [B,31]
//!                                              └──► AffordanceHead (z_P ⟂ H^L) ─► fused [B,F]
//!                               feature propagation (+ fused) ─► point head ─► m̂ [B,N]
//! ```

pub mod affordance;
pub mod attention;
pub mod dit;
pub mod encoder;
pub mod mlp;
pub mod pointnet;

use burn::prelude::*;

use crate::config::{EncoderConfig, OdgModelConfig};
use crate::error::{ModelError, Result};
use affordance::AffordanceHead;
use dit::{Dit, DitContext};
use encoder::Conditioning;
use encoder::qwen3_vl::{Qwen3VlEncoder, Qwen3VlPrompt, Qwen3VlPrompter};
use encoder::views::ViewTextFusion;
use pointnet::{PointEncoding, PointNet};

/// The trainable OpenDexGrasp model (everything but the frozen MiniLM; with `qwen3-vl`, the
/// backbone too, frozen or trainable as its config says).
#[derive(Module, Debug)]
pub struct OdgModel {
    /// `minilm-views`: the patch encoder and fusion transformer; `None` for `qwen3-vl`.
    /// (An `Option` keeps the checkpoint names `encoder.*` of earlier checkpoints.)
    pub encoder: Option<ViewTextFusion>,
    /// `qwen3-vl`: the backbone and its conditioning layers; `None` for `minilm-views`.
    pub qwen3_vl: Option<Qwen3VlEncoder>,
    /// PointNet++ MSG.
    pub pointnet: PointNet,
    /// The DiT action head.
    pub dit: Dit,
    /// The affordance head.
    pub affordance: AffordanceHead,
    stage1_centres: usize,
    #[module(skip)]
    view_shape: [usize; 4],
}

/// One observation batch, as the model reads it.
#[derive(Debug, Clone)]
pub struct Observation {
    /// Coloured points `[B, N, 6]`: xyz in metres (object frame), RGB in [0, 1].
    pub points: Tensor<3>,
    /// Rendered views `[B, V, 3, H, W]`, RGB in [0, 1].
    pub views: Tensor<5>,
    /// `minilm-views`: frozen MiniLM token states of the instruction `[B, T, 384]`
    /// ([`encoder::minilm::MiniLm::forward`]; computed once per instruction, no gradient).
    /// Not read by `qwen3-vl` ([`Observation::with_prompt`] leaves it `[B, 0, 384]`).
    pub text_hidden: Tensor<3>,
    /// Token validity `[B, T]` (1 = token, 0 = padding), `minilm-views` only.
    pub text_valid: Tensor<2>,
    /// `qwen3-vl`: the chat prompt's token ids ([`Qwen3VlPrompter::prompt`]); `None` for
    /// `minilm-views`.
    pub qwen3_vl_prompt: Option<Qwen3VlPrompt>,
}

impl Observation {
    /// A `qwen3-vl` observation: points `[B, N, 6]`, views `[B, V, 3, H, W]` and the prompts
    /// of the `B` instructions (no MiniLM states).
    pub fn with_prompt(points: Tensor<3>, views: Tensor<5>, prompt: Qwen3VlPrompt) -> Self {
        let b = points.dims()[0];
        let device = points.device();
        Self {
            text_hidden: Tensor::zeros([b, 0, 384], &device),
            text_valid: Tensor::zeros([b, 0], &device),
            points,
            views,
            qwen3_vl_prompt: Some(prompt),
        }
    }
}

/// Everything computed from an observation that does not depend on `(a_t, t)`: run once per
/// observation, reused by every Euler step.
#[derive(Debug, Clone)]
pub struct EncodedObservation {
    /// Conditioning hidden states.
    pub conditioning: Conditioning,
    /// PointNet++ levels and the global token.
    pub points: PointEncoding,
    /// DiT cross-attention keys/values.
    pub dit_context: DitContext,
}

impl EncodedObservation {
    /// Observations encoded (the batch of the point token).
    pub fn batch_size(&self) -> usize {
        self.points.token.dims()[0]
    }
}

impl OdgModel {
    /// Builds the model after [`OdgModelConfig::validate`]; for `qwen3-vl`, loads the
    /// backbone from `encoder.weights_dir` (frozen unless `encoder.trainable`).
    ///
    /// Errors: the config's own [`ModelError::InvalidConfig`]; for `qwen3-vl`, the loader's
    /// (converted from [`encoder::qwen3_vl::Qwen3VlError`]): unset `weights_dir`, a
    /// `config.json` that differs from the config, missing or misshapen tensors.
    pub fn try_new(config: &OdgModelConfig, device: &Device) -> Result<Self> {
        config.validate()?;
        let (encoder, qwen3_vl, view_shape) = match &config.encoder {
            EncoderConfig::MinilmViews(enc) => (
                Some(ViewTextFusion::init(enc, device)),
                None,
                [enc.num_views, 3, enc.image_size, enc.image_size],
            ),
            EncoderConfig::Qwen3Vl(q) => (
                None,
                Some(Qwen3VlEncoder::try_from_config(q, device)?),
                [q.num_views, 3, q.image_size, q.image_size],
            ),
        };
        let d_vl = config.conditioning_width();
        let token = config.pointnet.token_dim();
        let fp1_out = *config.pointnet.fp1_widths.last().expect("validated");
        Ok(Self {
            encoder,
            qwen3_vl,
            pointnet: PointNet::init(&config.pointnet, config.affordance.fusion_dim, device),
            dit: Dit::init(
                &config.dit,
                config.action_dim,
                token,
                config.pointnet.stage2.out_channels(),
                d_vl,
                config.flow.time_embedding_scale,
                device,
            ),
            affordance: AffordanceHead::init(&config.affordance, token, d_vl, fp1_out, device),
            stage1_centres: config.pointnet.stage1.num_centres,
            view_shape,
        })
    }

    /// Expected views shape `[V, 3, H, W]` (without the batch axis).
    pub fn expected_view_shape(&self) -> [usize; 4] {
        self.view_shape
    }

    /// The prompt builder of a `qwen3-vl` model (`config` is the one it was built from).
    ///
    /// Errors: [`ModelError::InvalidConfig`] for `minilm-views`; the tokenizer's errors.
    pub fn prompter(&self, config: &OdgModelConfig) -> Result<Qwen3VlPrompter> {
        match (&self.qwen3_vl, &config.encoder) {
            (Some(q), EncoderConfig::Qwen3Vl(c)) => Ok(q.prompter(c)?),
            _ => Err(ModelError::InvalidConfig {
                field: "encoder.kind".into(),
                value: "\"minilm-views\"".into(),
                expected:
                    "\"qwen3-vl\" (minilm-views observations carry MiniLM states, not prompts)"
                        .into(),
            }),
        }
    }

    /// Checks an observation's shapes; the error names the input.
    pub fn check_observation(&self, obs: &Observation) -> Result<usize> {
        let [b, n, c] = obs.points.dims();
        if c != 6 || n < self.stage1_centres || b == 0 {
            return Err(ModelError::BadInputShape {
                name: "points".into(),
                found: vec![b, n, c],
                expected: format!(
                    "[B >= 1, N >= {}, 6] (xyz metres + RGB)",
                    self.stage1_centres
                ),
            });
        }
        let views = obs.views.dims();
        let [v, ch, h, w] = self.view_shape;
        if views != [b, v, ch, h, w] {
            return Err(ModelError::BadInputShape {
                name: "views".into(),
                found: views.to_vec(),
                expected: format!("[{b}, {v}, {ch}, {h}, {w}]"),
            });
        }
        if self.qwen3_vl.is_some() {
            let Some(prompt) = &obs.qwen3_vl_prompt else {
                return Err(ModelError::BadInputShape {
                    name: "qwen3_vl_prompt".into(),
                    found: vec![],
                    expected: format!(
                        "{b} prompt rows (Observation::with_prompt): this model's encoder is qwen3-vl"
                    ),
                });
            };
            let s = prompt.input_ids.first().map_or(0, Vec::len);
            let rows_ok = prompt.input_ids.len() == b
                && prompt.valid.len() == b
                && prompt.input_ids.iter().all(|r| r.len() == s)
                && prompt.valid.iter().all(|r| r.len() == s);
            if !rows_ok || s == 0 {
                return Err(ModelError::BadInputShape {
                    name: "qwen3_vl_prompt".into(),
                    found: vec![prompt.input_ids.len(), s],
                    expected: format!("{b} rows of one positive length (ids and validity alike)"),
                });
            }
            return Ok(b);
        }
        if obs.qwen3_vl_prompt.is_some() {
            return Err(ModelError::BadInputShape {
                name: "qwen3_vl_prompt".into(),
                found: vec![
                    obs.qwen3_vl_prompt
                        .as_ref()
                        .map_or(0, Qwen3VlPrompt::batch_size),
                ],
                expected: "none: this model's encoder is minilm-views (pass MiniLM states)".into(),
            });
        }
        let [tb, t, d] = obs.text_hidden.dims();
        if tb != b || d != 384 || t == 0 {
            return Err(ModelError::BadInputShape {
                name: "text_hidden".into(),
                found: vec![tb, t, d],
                expected: format!("[{b}, T >= 1, 384] (MiniLM token states)"),
            });
        }
        if obs.text_valid.dims() != [b, t] {
            return Err(ModelError::BadInputShape {
                name: "text_valid".into(),
                found: obs.text_valid.dims().to_vec(),
                expected: format!("[{b}, {t}]"),
            });
        }
        Ok(b)
    }

    /// The conditioning `{H^l}` of an observation (after [`Self::check_observation`]).
    pub fn encode_conditioning(&self, obs: &Observation) -> Result<Conditioning> {
        self.check_observation(obs)?;
        match (&self.encoder, &self.qwen3_vl) {
            (Some(fusion), _) => Ok(fusion.forward(
                obs.text_hidden.clone(),
                obs.text_valid.clone(),
                obs.views.clone(),
            )),
            (None, Some(qwen)) => {
                let prompt = obs.qwen3_vl_prompt.as_ref().expect("checked");
                Ok(qwen.condition(prompt, obs.views.clone())?)
            }
            (None, None) => Err(ModelError::InvalidConfig {
                field: "encoder".into(),
                value: "none".into(),
                expected: "a minilm-views or qwen3-vl encoder (OdgModel::try_new builds one)"
                    .into(),
            }),
        }
    }

    /// Encodes an observation once: hidden states, PointNet++ levels, DiT keys/values.
    pub fn encode(&self, obs: &Observation) -> Result<EncodedObservation> {
        let conditioning = self.encode_conditioning(obs)?;
        let points = self.pointnet.encode(obs.points.clone());
        let dit_context = self.dit.context(
            &conditioning.hidden_states,
            conditioning.valid.clone(),
            (points.level2.xyz.clone(), points.level2.features.clone()),
        );
        Ok(EncodedObservation {
            conditioning,
            points,
            dit_context,
        })
    }

    /// Velocity `v̂` `[B, A]` at noisy normalised actions `a_t` `[B, A]` and times `t` `[B]`.
    ///
    /// `encoded` of batch 1 with `t` `[1]` shares one observation and one time across the `B`
    /// rows of `a_t` (see [`dit::Dit::forward`]).
    pub fn velocity(
        &self,
        encoded: &EncodedObservation,
        action_t: Tensor<2>,
        t: Tensor<1>,
    ) -> Tensor<2> {
        self.dit.forward(
            action_t,
            t,
            encoded.points.token.clone(),
            &encoded.dit_context,
        )
    }

    /// Affordance logits `[B, N]` (apply `sigmoid` for the map `m̂`).
    pub fn affordance_logits(&self, encoded: &EncodedObservation) -> Tensor<2> {
        let fused = self
            .affordance
            .fuse(encoded.points.token.clone(), &encoded.conditioning);
        let features = self.pointnet.propagate(&encoded.points, fused);
        self.affordance.logits(features)
    }
}

#[cfg(test)]
mod tests;
