//! Affordance + Optimization: the paper's "w/o pose generation" baseline (appendix,
//! Table 7).
//!
//! The model's predicted per-point affordance is the only learned input. Each grasp starts
//! along the direction from the object centre to a top-affordance point with the palm facing
//! the centre ([`init`]), then Adam ([`adam`]) minimises five energies (one file each:
//! [`penetration`], [`attraction`], [`coverage`], [`joint_limits`], [`self_penetration`];
//! weighted sum in [`energy`]) over the 28-D configuration of [`parametrization`] for up to
//! `max_steps` steps, the learning rate halving when the energy plateaus ([`optimize`]).
//! Formulas and weights: docs/BASELINES.md. [`source::AffOptSource`] is the
//! [`odg_eval::run::GraspSource`] `opendexgrasp eval --method affopt` uses.

pub mod adam;
pub mod attraction;
pub mod coverage;
pub mod energy;
pub mod init;
pub mod object;
pub mod optimize;
pub mod parametrization;
pub mod penetration;
pub mod source;

pub use energy::{AffOptTerms, AffOptWeights, Anchor, fingertip_anchors};
pub use object::AffordanceObject;
pub use optimize::{OptimizedGrasp, optimize_grasps};
pub use parametrization::{CONFIG_DIM, Parametrization};
pub use source::AffOptSource;

use serde::{Deserialize, Serialize};

use crate::error::{BaselineError, Result};

/// Settings of the baseline (defaults documented in docs/BASELINES.md).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AffOptConfig {
    /// Adam steps per grasp at most (default 300, the paper's).
    pub max_steps: usize,
    /// Initial Adam learning rates for translation (m), rotation (rad) and joints (rad)
    /// (default 0.003, 0.03, 0.05).
    pub learning_rate: [f64; 3],
    /// Adam β1, β2 (default 0.9, 0.999).
    pub adam_betas: [f64; 2],
    /// Plateau schedule: steps without a relative improvement of the best energy by
    /// `plateau_min_improvement` before the rate is multiplied by `plateau_factor` (default
    /// 15, 1e-3, 0.5).
    pub plateau_patience: usize,
    pub plateau_min_improvement: f64,
    pub plateau_factor: f64,
    /// Stop once the rate has been reduced this many times (default 4).
    pub max_reductions: usize,
    /// Points with `a ≥ a_min + f (a_max − a_min)` are high-affordance (default f = 0.5).
    pub high_affordance_fraction: f64,
    /// Farthest-point seeds of the high-affordance clusters are at least this far apart
    /// (default 0.03 m), at most `max_clusters` (default 5, one per finger).
    pub cluster_radius_m: f64,
    pub max_clusters: usize,
    /// γ of the alignment-aware distance (default 1: a grazing contact counts double).
    pub alignment_gamma: f64,
    /// Initial palm distance beyond the top-affordance point along the centre→point ray
    /// (default 0.05 m).
    pub init_standoff_m: f64,
    /// Grasp i > 0 starts at a point drawn (∝ affordance) from the this many highest (default
    /// 16); grasp 0 at the highest.
    pub init_top_k: usize,
    /// Initial joints: 0 clamped into the limits plus Gaussian noise of this fraction of each
    /// joint's range (default 0.05).
    pub init_joint_noise_fraction: f64,
    /// Energy weights.
    pub weights: AffOptWeights,
}

impl Default for AffOptConfig {
    fn default() -> Self {
        AffOptConfig {
            max_steps: 300,
            learning_rate: [0.003, 0.03, 0.05],
            adam_betas: [0.9, 0.999],
            plateau_patience: 15,
            plateau_min_improvement: 1e-3,
            plateau_factor: 0.5,
            max_reductions: 4,
            high_affordance_fraction: 0.5,
            cluster_radius_m: 0.03,
            max_clusters: 5,
            alignment_gamma: 1.0,
            init_standoff_m: 0.05,
            init_top_k: 16,
            init_joint_noise_fraction: 0.05,
            weights: AffOptWeights::default(),
        }
    }
}

impl AffOptConfig {
    /// Rejects values the optimiser cannot use; the error names the field.
    pub fn try_validate(&self) -> Result<()> {
        let bad = |field, value: String, expected| {
            Err(BaselineError::BadConfig {
                field,
                value,
                expected,
            })
        };
        let pos = |v: f64| v.is_finite() && v > 0.0;
        let nonneg = |v: f64| v.is_finite() && v >= 0.0;
        if self.max_steps == 0 || self.max_steps > 100_000 {
            return bad("max_steps", self.max_steps.to_string(), "1 to 100000");
        }
        if !self.learning_rate.iter().all(|&v| pos(v)) {
            return bad(
                "learning_rate",
                format!("{:?}", self.learning_rate),
                "three positive numbers",
            );
        }
        if !self.adam_betas.iter().all(|b| (0.0..1.0).contains(b)) {
            return bad(
                "adam_betas",
                format!("{:?}", self.adam_betas),
                "two numbers in [0, 1)",
            );
        }
        if self.plateau_patience == 0 {
            return bad("plateau_patience", "0".into(), "at least 1 step");
        }
        if !(self.plateau_factor > 0.0 && self.plateau_factor < 1.0) {
            return bad(
                "plateau_factor",
                self.plateau_factor.to_string(),
                "a number in (0, 1)",
            );
        }
        if !nonneg(self.plateau_min_improvement) {
            return bad(
                "plateau_min_improvement",
                self.plateau_min_improvement.to_string(),
                "a non-negative number",
            );
        }
        if !(0.0..=1.0).contains(&self.high_affordance_fraction) {
            return bad(
                "high_affordance_fraction",
                self.high_affordance_fraction.to_string(),
                "a fraction in [0, 1]",
            );
        }
        if !pos(self.cluster_radius_m) {
            return bad(
                "cluster_radius_m",
                self.cluster_radius_m.to_string(),
                "a positive length",
            );
        }
        if self.max_clusters == 0 {
            return bad("max_clusters", "0".into(), "at least 1");
        }
        if !nonneg(self.alignment_gamma) {
            return bad(
                "alignment_gamma",
                self.alignment_gamma.to_string(),
                "a non-negative number",
            );
        }
        if !nonneg(self.init_standoff_m) {
            return bad(
                "init_standoff_m",
                self.init_standoff_m.to_string(),
                "a non-negative length",
            );
        }
        if self.init_top_k == 0 {
            return bad("init_top_k", "0".into(), "at least 1");
        }
        if !nonneg(self.init_joint_noise_fraction) {
            return bad(
                "init_joint_noise_fraction",
                self.init_joint_noise_fraction.to_string(),
                "a non-negative fraction",
            );
        }
        let w = &self.weights;
        for (field, v) in [
            ("weights.penetration", w.penetration),
            ("weights.attraction", w.attraction),
            ("weights.coverage", w.coverage),
            ("weights.joint_limits", w.joint_limits),
            ("weights.self_penetration", w.self_penetration),
        ] {
            if !nonneg(v) {
                return bad(field, v.to_string(), "a non-negative weight");
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
