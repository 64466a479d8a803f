//! One training step: `L = L_act + λ_aff L_aff`, backward, AdamW.

use burn::grad_clipping::GradientClippingConfig;
use burn::optim::{AdamWConfig, GradientsParams, ModuleOptimizer};
use burn::prelude::*;
use burn::tensor::Int;
use burn::tensor::activation::sigmoid;
use rand::Rng;
use serde::{Deserialize, Serialize};

use super::flow::flow_sample;
use super::loss::{affordance_loss, flow_matching_loss};
use crate::config::OdgModelConfig;
use crate::error::{ModelError, Result};
use crate::model::{Observation, OdgModel};

/// A supervised batch.
#[derive(Debug, Clone)]
pub struct TrainingBatch {
    /// The observation.
    pub observation: Observation,
    /// Normalised target actions `a1` `[B, A]` ([`crate::data::ActionNormalizer::normalize`]).
    pub actions: Tensor<2>,
    /// Point-level affordance labels `m ∈ [0, 1]` `[B, N]`, when the data has them.
    pub affordance: Option<Tensor<2>>,
}

/// The loss and its parts, as graph tensors `[1]`.
#[derive(Debug, Clone)]
pub struct LossBreakdown {
    /// `L = L_act + λ_aff L_aff`.
    pub total: Tensor<1>,
    /// `L_act`.
    pub action: Tensor<1>,
    /// `L_aff` (when labels were given).
    pub affordance: Option<Tensor<1>>,
}

/// Scalar values of a [`LossBreakdown`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LossValues {
    /// Total loss.
    pub total: f64,
    /// Flow-matching loss.
    pub action: f64,
    /// Affordance loss.
    pub affordance: Option<f64>,
}

fn scalar(t: &Tensor<1>) -> f64 {
    t.clone()
        .into_data()
        .convert::<f64>()
        .try_to_vec::<f64>()
        .expect("scalar loss")[0]
}

impl LossBreakdown {
    /// Reads the values (a device sync).
    pub fn values(&self) -> LossValues {
        LossValues {
            total: scalar(&self.total),
            action: scalar(&self.action),
            affordance: self.affordance.as_ref().map(scalar),
        }
    }
}

/// Computes the training loss of a batch, drawing noise and times from `rng`.
///
/// Errors: [`ModelError::BadInputShape`] naming the input whose shape is wrong.
pub fn training_loss<R: Rng>(
    model: &OdgModel,
    config: &OdgModelConfig,
    batch: &TrainingBatch,
    rng: &mut R,
) -> Result<LossBreakdown> {
    let b = model.check_observation(&batch.observation)?;
    let [ab, ad] = batch.actions.dims();
    if ab != b || ad != config.action_dim {
        return Err(ModelError::BadInputShape {
            name: "actions".into(),
            found: vec![ab, ad],
            expected: format!("[{b}, {}]", config.action_dim),
        });
    }
    let n = batch.observation.points.dims()[1];
    if let Some(m) = &batch.affordance
        && m.dims() != [b, n]
    {
        return Err(ModelError::BadInputShape {
            name: "affordance".into(),
            found: m.dims().to_vec(),
            expected: format!("[{b}, {n}]"),
        });
    }
    if let Some(m) = &batch.affordance {
        check_unit_interval(m)?;
    }
    let encoded = model.encode(&batch.observation)?;
    let flow = flow_sample(batch.actions.clone(), &config.flow, rng);
    let velocity = model.velocity(&encoded, flow.action_t, flow.t);
    let action = flow_matching_loss(velocity, flow.target_velocity);
    let affordance = batch.affordance.as_ref().map(|labels| {
        let logits = model.affordance_logits(&encoded);
        affordance_loss(
            logits,
            labels.clone(),
            config.loss.focal_alpha,
            config.loss.focal_gamma,
            config.loss.dice_weight,
        )
    });
    let total = match &affordance {
        Some(l) => action.clone() + l.clone().mul_scalar(config.loss.affordance_weight),
        None => action.clone(),
    };
    Ok(LossBreakdown {
        total,
        action,
        affordance,
    })
}

/// Rejects affordance labels outside [0, 1] or not finite (one small device read).
fn check_unit_interval(labels: &Tensor<2>) -> Result<()> {
    let [b, n] = labels.dims();
    let flat: Tensor<1> = labels.clone().reshape([b * n]);
    let bad = flat
        .clone()
        .lower_elem(0.0)
        .bool_or(flat.clone().greater_elem(1.0))
        .bool_or(flat.clone().is_nan());
    if bad.clone().any().into_scalar::<bool>() {
        let index = bad.int().argmax(0).into_scalar::<i64>() as usize;
        let value = flat
            .select(
                0,
                Tensor::<1, Int>::from_ints([index as i64], &labels.device()),
            )
            .into_scalar::<f32>() as f64;
        return Err(ModelError::BadInputValue {
            name: format!("affordance[{}][{}]", index / n, index % n),
            index,
            value,
            expected: "a label in [0, 1]".into(),
        });
    }
    Ok(())
}

/// Affordance map `m̂ = sigmoid(logits)` `[B, N]` for an observation.
pub fn predict_affordance(model: &OdgModel, observation: &Observation) -> Result<Tensor<2>> {
    let encoded = model.encode(observation)?;
    Ok(sigmoid(model.affordance_logits(&encoded)))
}

/// Optimiser settings (paper: AdamW β 0.9/0.999, ε 1e-8, weight decay 1e-4, clip 1.0,
/// learning rate 3e-5; the small CPU model trains at 1e-3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptimizerConfig {
    /// Learning rate.
    pub learning_rate: f64,
    /// AdamW β1.
    pub beta_1: f32,
    /// AdamW β2.
    pub beta_2: f32,
    /// AdamW ε.
    pub epsilon: f32,
    /// Decoupled weight decay.
    pub weight_decay: f32,
    /// Gradient-norm clip (burn clips each parameter tensor's norm), or `None`.
    pub grad_clip_norm: Option<f32>,
}

impl Default for OptimizerConfig {
    fn default() -> Self {
        Self {
            learning_rate: 1e-3,
            beta_1: 0.9,
            beta_2: 0.999,
            epsilon: 1e-8,
            weight_decay: 1e-4,
            grad_clip_norm: Some(1.0),
        }
    }
}

/// Holds the optimiser state across steps.
pub struct Trainer {
    optimizer: ModuleOptimizer,
    /// The settings.
    pub config: OptimizerConfig,
}

impl std::fmt::Debug for Trainer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Trainer")
            .field("config", &self.config)
            .finish_non_exhaustive()
    }
}

impl Trainer {
    /// Builds AdamW with the given settings.
    pub fn new(config: OptimizerConfig) -> Self {
        let adamw = AdamWConfig::new()
            .with_beta_1(config.beta_1)
            .with_beta_2(config.beta_2)
            .with_epsilon(config.epsilon)
            .with_weight_decay(config.weight_decay)
            .with_grad_clipping(config.grad_clip_norm.map(GradientClippingConfig::Norm));
        Self {
            optimizer: adamw.init(),
            config,
        }
    }

    /// One step: loss, backward, update. The model must live on an autodiff device.
    pub fn step<R: Rng>(
        &mut self,
        model: OdgModel,
        config: &OdgModelConfig,
        batch: &TrainingBatch,
        rng: &mut R,
    ) -> Result<(OdgModel, LossValues)> {
        let losses = training_loss(&model, config, batch, rng)?;
        let values = losses.values();
        let grads = GradientsParams::from_grads(losses.total.backward(), &model);
        let model = self.optimizer.step(self.config.learning_rate, model, grads);
        Ok((model, values))
    }
}
