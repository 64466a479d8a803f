//! The model, one module per file. Start at [`OdgModel`].
//!
//! ```text
//! views [B,3,3,H,W] ─┐
//! instruction ─► MiniLM (frozen) ─► ViewTextFusion ─► {H^l} [B,S,d_vl] × L ──┐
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
use encoder::views::ViewTextFusion;
use pointnet::{PointEncoding, PointNet};

/// The trainable OpenDexGrasp model (everything but the frozen MiniLM).
#[derive(Module, Debug)]
pub struct OdgModel {
    /// Patch encoder and fusion transformer (`minilm-views`).
    pub encoder: ViewTextFusion,
    /// PointNet++ MSG.
    pub pointnet: PointNet,
    /// The DiT action head.
    pub dit: Dit,
    /// The affordance head.
    pub affordance: AffordanceHead,
    stage1_centres: usize,
}

/// One observation batch, as the model reads it.
#[derive(Debug, Clone)]
pub struct Observation {
    /// Coloured points `[B, N, 6]`: xyz in metres (object frame), RGB in [0, 1].
    pub points: Tensor<3>,
    /// Rendered views `[B, V, 3, H, W]`, RGB in [0, 1].
    pub views: Tensor<5>,
    /// Frozen MiniLM token states of the instruction `[B, T, 384]`
    /// ([`encoder::minilm::MiniLm::forward`]; computed once per instruction, no gradient).
    pub text_hidden: Tensor<3>,
    /// Token validity `[B, T]` (1 = token, 0 = padding).
    pub text_valid: Tensor<2>,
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
    /// Builds the model after [`OdgModelConfig::validate`].
    ///
    /// Errors: the config's own [`ModelError::InvalidConfig`]; also for `qwen3-vl`, whose burn
    /// port does not exist yet.
    pub fn try_new(config: &OdgModelConfig, device: &Device) -> Result<Self> {
        config.validate()?;
        let EncoderConfig::MinilmViews(enc) = &config.encoder else {
            return Err(ModelError::InvalidConfig {
                field: "encoder.kind".into(),
                value: "\"qwen3-vl\"".into(),
                expected: "\"minilm-views\": the Qwen3-VL port is not implemented yet (its config only sizes the paper model)".into(),
            });
        };
        let d_vl = config.conditioning_width();
        let token = config.pointnet.token_dim();
        let fp1_out = *config.pointnet.fp1_widths.last().expect("validated");
        Ok(Self {
            encoder: ViewTextFusion::init(enc, device),
            pointnet: PointNet::init(&config.pointnet, config.affordance.fusion_dim, device),
            dit: Dit::init(
                &config.dit,
                config.action_dim,
                token,
                d_vl,
                config.flow.time_embedding_scale,
                device,
            ),
            affordance: AffordanceHead::init(&config.affordance, token, d_vl, fp1_out, device),
            stage1_centres: config.pointnet.stage1.num_centres,
        })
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
        let [v, ch, h, w] = self.encoder.expected_view_shape();
        if views != [b, v, ch, h, w] {
            return Err(ModelError::BadInputShape {
                name: "views".into(),
                found: views.to_vec(),
                expected: format!("[{b}, {v}, {ch}, {h}, {w}]"),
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

    /// Encodes an observation once: hidden states, PointNet++ levels, DiT keys/values.
    pub fn encode(&self, obs: &Observation) -> Result<EncodedObservation> {
        self.check_observation(obs)?;
        let conditioning = self.encoder.forward(
            obs.text_hidden.clone(),
            obs.text_valid.clone(),
            obs.views.clone(),
        );
        let points = self.pointnet.encode(obs.points.clone());
        let dit_context = self
            .dit
            .context(&conditioning.hidden_states, conditioning.valid.clone());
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
