//! Learning-rate schedule: linear warmup from 0, then cosine decay to a minimum.

use serde::{Deserialize, Serialize};

/// Warmup + cosine, per stage. `lr(s)` for stage step `s` (0-based):
/// `s < warmup`: `peak · (s + 1) / warmup`; after: `min + (peak − min) · ½(1 + cos(π p))` with
/// `p = (s − warmup) / max(1, total − warmup)` clamped to [0, 1]. `min = peak · min_ratio`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WarmupCosine {
    /// Warmup steps (paper: 1k of 200k).
    pub warmup_steps: u64,
    /// Steps of the stage.
    pub total_steps: u64,
    /// `min_lr / peak_lr` (paper: 3e-7 / 3e-5 = 0.01).
    pub min_ratio: f64,
}

impl WarmupCosine {
    /// The multiplier of the peak learning rate at stage step `step`, in (0, 1].
    pub fn factor(&self, step: u64) -> f64 {
        if step < self.warmup_steps {
            return (step + 1) as f64 / self.warmup_steps as f64;
        }
        let span = self.total_steps.saturating_sub(self.warmup_steps).max(1) as f64;
        let p = ((step - self.warmup_steps) as f64 / span).clamp(0.0, 1.0);
        self.min_ratio + (1.0 - self.min_ratio) * 0.5 * (1.0 + (std::f64::consts::PI * p).cos())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warmup_rises_linearly_then_cosine_reaches_the_minimum() {
        let s = WarmupCosine {
            warmup_steps: 10,
            total_steps: 110,
            min_ratio: 0.01,
        };
        assert!((s.factor(0) - 0.1).abs() < 1e-12);
        assert!((s.factor(4) - 0.5).abs() < 1e-12);
        assert!((s.factor(9) - 1.0).abs() < 1e-12);
        assert!((s.factor(10) - 1.0).abs() < 1e-12);
        assert!((s.factor(60) - (0.01 + 0.99 * 0.5)).abs() < 1e-12);
        assert!((s.factor(110) - 0.01).abs() < 1e-12);
        assert!((s.factor(500) - 0.01).abs() < 1e-12);
        for k in 10..110 {
            assert!(
                s.factor(k + 1) <= s.factor(k) + 1e-15,
                "not monotone at {k}"
            );
        }
    }
}
