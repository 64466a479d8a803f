//! Training settings (`train.json` beside each checkpoint). Defaults are the paper's table where
//! it applies; [`TrainConfig::small`] is the CPU-sized run (documented in docs/TRAINING.md).

use serde::{Deserialize, Serialize};

use crate::error::{Result, TrainError};

/// Peak learning rate of each parameter group.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroupLearningRates {
    /// The vision-language interface (`OdgModel::encoder`: view patches + fusion transformer;
    /// paper: the Qwen-VL interface, 5e-7).
    pub vl_interface: f64,
    /// PointNet++ (paper 3e-5).
    pub pointnet: f64,
    /// DiT action head (paper 3e-5).
    pub action_head: f64,
    /// Affordance decoder (paper 3e-5).
    pub affordance_decoder: f64,
}

/// AdamW constants.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdamWSettings {
    /// β1 (0.9).
    pub beta_1: f64,
    /// β2 (0.999).
    pub beta_2: f64,
    /// ε (1e-8).
    pub epsilon: f64,
    /// Decoupled weight decay (1e-4), applied as `p ← p (1 − lr·wd)`.
    pub weight_decay: f64,
}

impl Default for AdamWSettings {
    fn default() -> Self {
        Self {
            beta_1: 0.9,
            beta_2: 0.999,
            epsilon: 1e-8,
            weight_decay: 1e-4,
        }
    }
}

/// One C2A stage.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StageConfig {
    /// Optimisation steps of the stage (0 skips it).
    pub steps: u64,
    /// Warmup steps at its start.
    pub warmup_steps: u64,
    /// Minimum learning rate as a fraction of each group's peak (paper 3e-7 / 3e-5 = 0.01).
    pub min_lr_ratio: f64,
}

/// Everything that decides a training run (with the model config and the data).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainConfig {
    /// Seed of every random draw (batches, flow noise and times, dropout).
    pub seed: u64,
    /// Examples per step (paper: 16 per GPU).
    pub batch_size: usize,
    /// Coverage stage (OpenDex-Scale).
    pub coverage: StageConfig,
    /// Alignment stage (OpenDex-Align).
    pub alignment: StageConfig,
    /// Peak learning rates per group.
    pub learning_rates: GroupLearningRates,
    /// AdamW constants.
    pub adamw: AdamWSettings,
    /// Clip the global L2 norm of all trained gradients to this (1.0).
    pub grad_clip_global_norm: f64,
    /// The vision-language interface stays frozen for this many steps at the start of the
    /// coverage stage (paper: 1k).
    pub frozen_steps: u64,
    /// Write a checkpoint every this many steps (and at the end of each stage).
    pub checkpoint_every: u64,
    /// Flow diagnostics (loss per action group and time bin, the conditioning gap;
    /// `odg_model::training::diagnostics`) on the step's batch every this many steps, in
    /// `metrics.jsonl`; 0 turns them off. They cost about one step's forward passes each.
    #[serde(default = "default_diagnostics_every")]
    pub diagnostics_every: u64,
}

fn default_diagnostics_every() -> u64 {
    10
}

impl TrainConfig {
    /// The paper's table: 200k steps, warmup 1k, min lr 3e-7, lrs 5e-7 / 3e-5, batch 16,
    /// frozen 1k steps. (The paper gives no split of the 200k between the stages; we put
    /// 180k on coverage and 20k on alignment.)
    pub fn paper() -> Self {
        Self {
            seed: 0,
            batch_size: 16,
            coverage: StageConfig {
                steps: 180_000,
                warmup_steps: 1_000,
                min_lr_ratio: 0.01,
            },
            alignment: StageConfig {
                steps: 20_000,
                warmup_steps: 1_000,
                min_lr_ratio: 0.01,
            },
            learning_rates: GroupLearningRates {
                vl_interface: 5e-7,
                pointnet: 3e-5,
                action_head: 3e-5,
                affordance_decoder: 3e-5,
            },
            adamw: AdamWSettings::default(),
            grad_clip_global_norm: 1.0,
            frozen_steps: 1_000,
            checkpoint_every: 5_000,
            diagnostics_every: 100,
        }
    }

    /// The CPU run for `OdgModelConfig::default()`: rates rescaled to 1e-3 for the heads and
    /// 1e-4 for the interface. The paper's 5e-7 suits a pretrained 4B VLM; our interface
    /// (patch encoder + fusion transformer) starts from random weights and barely moves at
    /// 5e-7 in a few thousand steps, and 3e-5 heads do not fit in the CPU budget (the model
    /// crate's overfit test uses 1e-3). Steps scaled down, same shape of schedule.
    pub fn small() -> Self {
        Self {
            seed: 0,
            batch_size: 8,
            coverage: StageConfig {
                steps: 400,
                warmup_steps: 20,
                min_lr_ratio: 0.01,
            },
            alignment: StageConfig {
                steps: 100,
                warmup_steps: 10,
                min_lr_ratio: 0.01,
            },
            learning_rates: GroupLearningRates {
                vl_interface: 1e-4,
                pointnet: 1e-3,
                action_head: 1e-3,
                affordance_decoder: 1e-3,
            },
            adamw: AdamWSettings::default(),
            grad_clip_global_norm: 1.0,
            frozen_steps: 20,
            checkpoint_every: 100,
            diagnostics_every: default_diagnostics_every(),
        }
    }

    /// Total steps of both stages.
    pub fn total_steps(&self) -> u64 {
        self.coverage.steps + self.alignment.steps
    }

    /// Checks ranges; the error names the field.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, value: String, expected: &str| TrainError::InvalidConfig {
            field: field.into(),
            value,
            expected: expected.into(),
        };
        if self.batch_size == 0 {
            return Err(bad("batch_size", "0".into(), "at least 1"));
        }
        if !(self.grad_clip_global_norm > 0.0 && self.grad_clip_global_norm.is_finite()) {
            return Err(bad(
                "grad_clip_global_norm",
                self.grad_clip_global_norm.to_string(),
                "a positive finite norm",
            ));
        }
        if self.checkpoint_every == 0 {
            return Err(bad("checkpoint_every", "0".into(), "at least 1"));
        }
        for (name, s) in [("coverage", &self.coverage), ("alignment", &self.alignment)] {
            if !(0.0..=1.0).contains(&s.min_lr_ratio) {
                return Err(bad(
                    &format!("{name}.min_lr_ratio"),
                    s.min_lr_ratio.to_string(),
                    "a fraction in [0, 1]",
                ));
            }
        }
        let lr = &self.learning_rates;
        for (name, v) in [
            ("learning_rates.vl_interface", lr.vl_interface),
            ("learning_rates.pointnet", lr.pointnet),
            ("learning_rates.action_head", lr.action_head),
            ("learning_rates.affordance_decoder", lr.affordance_decoder),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(bad(name, v.to_string(), "a finite learning rate >= 0"));
            }
        }
        let a = &self.adamw;
        if !(0.0..1.0).contains(&a.beta_1) || !(0.0..1.0).contains(&a.beta_2) || a.epsilon <= 0.0 {
            return Err(bad(
                "adamw",
                format!("{a:?}"),
                "beta_1, beta_2 in [0, 1) and epsilon > 0",
            ));
        }
        Ok(())
    }
}
