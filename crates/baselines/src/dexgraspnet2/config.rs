//! Configuration of DexGraspNet 2.0*: the model ([`Dgn2Config`]) and its training
//! ([`Dgn2TrainConfig`]). Both reject unknown keys and are saved with every checkpoint.

use odg_model::config::{OdgModelConfig, PointNetConfig};
use serde::{Deserialize, Serialize};

use super::error::{Dgn2Error, Result};

/// Width of the all-MiniLM-L6-v2 sentence embedding.
pub const TEXT_EMBEDDING_DIM: usize = 384;
/// Wrist (hand-root) pose dimension the diffusion generates: translation relative to the seed
/// point (3, metres before normalisation) + 6D rotation (6).
pub const POSE_DIM: usize = 9;
/// Finger joints the joint MLP predicts (Shadow Hand, MJCF order).
pub const NUM_JOINTS: usize = odg_core::action::NUM_FINGER_JOINTS;

/// The model. Shapes (`B` batch, `N` points, `C` backbone width, `F = C + 384`, `D` `seed_dim`):
/// points `[B, N, 6]` → point features `[B, N, C]` → fused `[B, N, F]` (sentence embedding
/// concatenated to every point) → graspness logits `[B, N]`; seed features `[B, F]` → condition
/// `[B, D]` → noise prediction `[B, 9]` and joints `[B, 22]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dgn2Config {
    /// Points per cloud (the dataset's objects table has 2048).
    pub num_points: usize,
    /// The point backbone: the project's PointNet++ MSG with feature propagation, in place of
    /// the original's ResUNet14 sparse-convolution network.
    pub backbone: PointNetConfig,
    /// Hidden widths of the graspness head (Linear + ReLU each, then Linear → 1 logit).
    pub graspness_widths: Vec<usize>,
    /// Points with the highest predicted graspness kept as seed candidates at sampling time.
    pub seed_candidates: usize,
    /// Training: the seed of an example is drawn among this many points with the highest
    /// contact label of its grasp.
    pub train_seed_top_k: usize,
    /// Width `D` of the seed condition (the fused seed feature through a Linear + SiLU).
    pub seed_dim: usize,
    /// The diffusion wrist-pose generator.
    pub diffusion: DiffusionConfig,
    /// Hidden widths of the joint-angle MLP (Linear + SiLU each, then Linear → 22).
    pub joint_widths: Vec<usize>,
    /// Loss weights.
    pub loss: Dgn2LossConfig,
}

/// The DDPM wrist-pose generator (x₀-prediction, cosine noise schedule, DDIM sampling).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiffusionConfig {
    /// Diffusion steps `T` of the forward process (training draws `k ∈ 1..=T`).
    pub train_steps: usize,
    /// DDIM steps (η = 0) at sampling time, `<= train_steps`.
    pub sample_steps: usize,
    /// Width of the denoiser's residual blocks.
    pub hidden: usize,
    /// Residual blocks (each FiLM-modulated by the condition and the time embedding).
    pub depth: usize,
    /// Sine–cosine time-embedding width (even).
    pub time_embedding_dim: usize,
    /// The predicted clean pose is clipped to `±x0_clip` (normalised units) during DDIM.
    pub x0_clip: f64,
}

/// Weights of `L = w_g L_graspness + w_p L_pose + w_q L_joints`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dgn2LossConfig {
    /// Graspness (focal + Dice on the contact labels, the project's affordance loss).
    pub graspness: f64,
    /// Diffusion noise-prediction MSE.
    pub pose: f64,
    /// Joint MSE, each joint divided by its range.
    pub joints: f64,
    /// Focal α of the graspness loss.
    pub focal_alpha: f64,
    /// Focal γ of the graspness loss.
    pub focal_gamma: f64,
    /// Dice weight of the graspness loss.
    pub dice: f64,
}

impl Default for Dgn2LossConfig {
    fn default() -> Self {
        Self {
            graspness: 1.0,
            pose: 1.0,
            joints: 1.0,
            focal_alpha: 0.5,
            focal_gamma: 2.0,
            dice: 1.0,
        }
    }
}

impl Default for Dgn2Config {
    /// The small CPU configuration: the backbone of `OdgModelConfig::default()` (2048 points,
    /// 256 / 64 centres, 64-d point features), 64 seed candidates, a 256-wide 3-block denoiser
    /// with 100 training / 20 DDIM steps, a 256-256 joint MLP.
    fn default() -> Self {
        Self {
            num_points: 2048,
            backbone: OdgModelConfig::default().pointnet,
            graspness_widths: vec![128, 64],
            seed_candidates: 64,
            train_seed_top_k: 16,
            seed_dim: 256,
            diffusion: DiffusionConfig {
                train_steps: 100,
                sample_steps: 20,
                hidden: 256,
                depth: 3,
                time_embedding_dim: 64,
                x0_clip: 5.0,
            },
            joint_widths: vec![256, 256],
            loss: Dgn2LossConfig::default(),
        }
    }
}

impl Dgn2Config {
    /// A tiny configuration for tests (64 points, the tiny backbone of `odg-model`).
    pub fn tiny_for_tests() -> Self {
        Self {
            num_points: 64,
            backbone: OdgModelConfig::tiny_for_tests().pointnet,
            graspness_widths: vec![32],
            seed_candidates: 16,
            train_seed_top_k: 4,
            seed_dim: 32,
            diffusion: DiffusionConfig {
                train_steps: 50,
                sample_steps: 10,
                hidden: 64,
                depth: 2,
                time_embedding_dim: 16,
                x0_clip: 5.0,
            },
            joint_widths: vec![64],
            loss: Dgn2LossConfig::default(),
        }
    }

    /// Per-point feature width `C` of the backbone.
    pub fn point_feature_dim(&self) -> usize {
        *self.backbone.fp1_widths.last().unwrap_or(&0)
    }

    /// Width `F` of the fused (point ‖ sentence) feature.
    pub fn fused_dim(&self) -> usize {
        self.point_feature_dim() + TEXT_EMBEDDING_DIM
    }

    /// Checks the cross-field rules; the error names the field.
    pub fn validate(&self) -> Result<()> {
        fn bad(field: &str, value: impl std::fmt::Debug, expected: &str) -> Dgn2Error {
            Dgn2Error::InvalidConfig {
                field: field.into(),
                value: format!("{value:?}"),
                expected: expected.into(),
            }
        }
        let b = &self.backbone;
        if b.stage1.num_centres == 0 || b.stage1.num_centres > self.num_points {
            return Err(bad(
                "backbone.stage1.num_centres",
                b.stage1.num_centres,
                &format!("1 to num_points ({})", self.num_points),
            ));
        }
        if b.stage2.num_centres == 0 || b.stage2.num_centres > b.stage1.num_centres {
            return Err(bad(
                "backbone.stage2.num_centres",
                b.stage2.num_centres,
                "1 to backbone.stage1.num_centres",
            ));
        }
        for (name, s) in [("stage1", &b.stage1), ("stage2", &b.stage2)] {
            if s.radii_m.is_empty()
                || s.radii_m.len() != s.num_neighbours.len()
                || s.radii_m.len() != s.mlp_widths.len()
            {
                return Err(bad(
                    &format!("backbone.{name}.radii_m"),
                    &s.radii_m,
                    "one radius per scale, as many as num_neighbours and mlp_widths (>= 1)",
                ));
            }
            if s.mlp_widths.iter().any(|w| w.is_empty() || w.contains(&0)) {
                return Err(bad(
                    &format!("backbone.{name}.mlp_widths"),
                    &s.mlp_widths,
                    "non-empty lists of positive widths",
                ));
            }
            if s.radii_m.iter().any(|r| !(r.is_finite() && *r > 0.0)) {
                return Err(bad(
                    &format!("backbone.{name}.radii_m"),
                    &s.radii_m,
                    "positive finite radii in metres",
                ));
            }
            if s.num_neighbours.contains(&0) {
                return Err(bad(
                    &format!("backbone.{name}.num_neighbours"),
                    &s.num_neighbours,
                    "positive counts",
                ));
            }
        }
        for (name, w) in [
            ("backbone.global_mlp_widths", &b.global_mlp_widths),
            ("backbone.fp3_widths", &b.fp3_widths),
            ("backbone.fp2_widths", &b.fp2_widths),
            ("backbone.fp1_widths", &b.fp1_widths),
            ("graspness_widths", &self.graspness_widths),
            ("joint_widths", &self.joint_widths),
        ] {
            if w.is_empty() || w.contains(&0) {
                return Err(bad(name, w, "a non-empty list of positive widths"));
            }
        }
        if self.seed_candidates == 0 || self.seed_candidates > self.num_points {
            return Err(bad(
                "seed_candidates",
                self.seed_candidates,
                &format!("1 to num_points ({})", self.num_points),
            ));
        }
        if self.train_seed_top_k == 0 || self.train_seed_top_k > self.num_points {
            return Err(bad(
                "train_seed_top_k",
                self.train_seed_top_k,
                &format!("1 to num_points ({})", self.num_points),
            ));
        }
        if self.seed_dim == 0 {
            return Err(bad("seed_dim", self.seed_dim, "a positive width"));
        }
        let d = &self.diffusion;
        if d.train_steps < 2 {
            return Err(bad("diffusion.train_steps", d.train_steps, "at least 2"));
        }
        if d.sample_steps == 0 || d.sample_steps > d.train_steps {
            return Err(bad(
                "diffusion.sample_steps",
                d.sample_steps,
                &format!("1 to diffusion.train_steps ({})", d.train_steps),
            ));
        }
        if d.hidden == 0 || d.depth == 0 {
            return Err(bad(
                "diffusion.hidden/depth",
                (d.hidden, d.depth),
                "positive width and depth",
            ));
        }
        if d.time_embedding_dim < 2 || d.time_embedding_dim % 2 != 0 {
            return Err(bad(
                "diffusion.time_embedding_dim",
                d.time_embedding_dim,
                "an even number >= 2",
            ));
        }
        if !(d.x0_clip.is_finite() && d.x0_clip > 0.0) {
            return Err(bad("diffusion.x0_clip", d.x0_clip, "a positive number"));
        }
        let l = &self.loss;
        for (name, v) in [
            ("loss.graspness", l.graspness),
            ("loss.pose", l.pose),
            ("loss.joints", l.joints),
            ("loss.dice", l.dice),
            ("loss.focal_gamma", l.focal_gamma),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(name, v, "a finite number >= 0"));
            }
        }
        if !(0.0..=1.0).contains(&l.focal_alpha) {
            return Err(bad("loss.focal_alpha", l.focal_alpha, "a number in [0, 1]"));
        }
        Ok(())
    }
}

/// Training settings (saved as `train_state.json` with the checkpoint). The optimiser is
/// `odg_train`'s AdamW with global-norm clipping, the schedule its warmup + cosine.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dgn2TrainConfig {
    /// Seed of every random draw (parameter init, batches, seeds, diffusion noise and steps).
    pub seed: u64,
    /// Examples per step.
    pub batch_size: usize,
    /// Optimisation steps.
    pub steps: u64,
    /// Linear warmup steps.
    pub warmup_steps: u64,
    /// Final learning rate as a fraction of the peak.
    pub min_lr_ratio: f64,
    /// Peak learning rate of the backbone (`pointnet.*`).
    pub lr_backbone: f64,
    /// Peak learning rate of the graspness head and the grasp generator.
    pub lr_heads: f64,
    /// AdamW constants (β 0.9/0.999, ε 1e-8, decay 1e-4).
    pub adamw: odg_train::config::AdamWSettings,
    /// Global L2 norm the gradients are clipped to.
    pub grad_clip_global_norm: f64,
    /// Save a checkpoint every this many steps (and at the end).
    pub checkpoint_every: u64,
}

impl Default for Dgn2TrainConfig {
    /// The CPU run: batch 8, 400 steps (20 warmup), lr 1e-3 for every group (the rate the
    /// project's small trainer uses for PointNet++ and the heads), clip 1.0.
    fn default() -> Self {
        Self {
            seed: 0,
            batch_size: 8,
            steps: 400,
            warmup_steps: 20,
            min_lr_ratio: 0.01,
            lr_backbone: 1e-3,
            lr_heads: 1e-3,
            adamw: Default::default(),
            grad_clip_global_norm: 1.0,
            checkpoint_every: 100,
        }
    }
}

impl Dgn2TrainConfig {
    /// Checks the ranges; the error names the field.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, value: String, expected: &str| Dgn2Error::InvalidConfig {
            field: field.into(),
            value,
            expected: expected.into(),
        };
        if self.batch_size == 0 {
            return Err(bad("batch_size", "0".into(), "at least 1"));
        }
        if self.steps == 0 {
            return Err(bad("steps", "0".into(), "at least 1"));
        }
        if self.checkpoint_every == 0 {
            return Err(bad("checkpoint_every", "0".into(), "at least 1"));
        }
        for (name, v) in [
            ("lr_backbone", self.lr_backbone),
            ("lr_heads", self.lr_heads),
            ("grad_clip_global_norm", self.grad_clip_global_norm),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(name, v.to_string(), "a positive number"));
            }
        }
        if !(0.0..=1.0).contains(&self.min_lr_ratio) {
            return Err(bad(
                "min_lr_ratio",
                self.min_lr_ratio.to_string(),
                "a number in [0, 1]",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_bad_fields_are_named() {
        Dgn2Config::default().validate().unwrap();
        Dgn2Config::tiny_for_tests().validate().unwrap();
        Dgn2TrainConfig::default().validate().unwrap();
        let mut c = Dgn2Config::tiny_for_tests();
        c.diffusion.sample_steps = 500;
        let e = c.validate().unwrap_err().to_string();
        assert!(
            e.contains("diffusion.sample_steps") && e.contains("500"),
            "{e}"
        );
        let mut c = Dgn2Config::tiny_for_tests();
        c.seed_candidates = 0;
        assert!(
            c.validate()
                .unwrap_err()
                .to_string()
                .contains("seed_candidates")
        );
        let mut t = Dgn2TrainConfig::default();
        t.lr_heads = f64::NAN;
        assert!(t.validate().unwrap_err().to_string().contains("lr_heads"));
        let json = serde_json::to_string(&Dgn2Config::default()).unwrap();
        let back: Dgn2Config = serde_json::from_str(&json).unwrap();
        assert_eq!(back, Dgn2Config::default());
        let with_unknown = json.replacen('{', "{\"extra\":1,", 1);
        assert!(serde_json::from_str::<Dgn2Config>(&with_unknown).is_err());
    }
}
