//! Affordance labels: a soft contact map of a grasp on the object's points.
//!
//! `a_i = exp(−d_i² / (2σ²))` where `d_i` is the distance from object point `i` to the
//! nearest hand surface point (dense link surface samples, ≈ 4.5 mm apart on the Shadow
//! Hand), and `a_i = 0` where `d_i > cutoff`. Defaults σ = 10 mm, cut-off = 30 mm (3σ): a
//! point under a fingertip scores ≈ 1, one 1 cm away ≈ 0.61, 2 cm ≈ 0.14, beyond 3 cm 0.

use nalgebra::Point3;
use serde::{Deserialize, Serialize};

/// Settings of [`contact_map`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AffordanceConfig {
    /// Gaussian width σ, metres. Default 0.01.
    pub sigma_m: f64,
    /// Distance beyond which the map is 0, metres. Default 0.03.
    pub cutoff_m: f64,
}

impl Default for AffordanceConfig {
    fn default() -> Self {
        AffordanceConfig {
            sigma_m: 0.01,
            cutoff_m: 0.03,
        }
    }
}

/// The contact map of `hand_points` (object frame, metres) on `object_points`, in [0, 1].
pub fn contact_map(
    object_points: &[[f64; 3]],
    hand_points: &[Point3<f64>],
    config: &AffordanceConfig,
) -> Vec<f32> {
    // Bucket the hand points on a cut-off-sized grid: only the 27 neighbouring cells can
    // hold a point within the cut-off.
    let cell = config.cutoff_m.max(1e-6);
    let key = |p: &[f64; 3]| {
        [
            (p[0] / cell).floor() as i64,
            (p[1] / cell).floor() as i64,
            (p[2] / cell).floor() as i64,
        ]
    };
    let mut grid: std::collections::HashMap<[i64; 3], Vec<usize>> =
        std::collections::HashMap::new();
    for (i, h) in hand_points.iter().enumerate() {
        grid.entry(key(&[h.x, h.y, h.z])).or_default().push(i);
    }
    let two_s2 = 2.0 * config.sigma_m * config.sigma_m;
    object_points
        .iter()
        .map(|p| {
            let k = key(p);
            let mut best = f64::INFINITY;
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        if let Some(ids) = grid.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) {
                            for &i in ids {
                                let h = hand_points[i];
                                let d2 = (h.x - p[0]).powi(2)
                                    + (h.y - p[1]).powi(2)
                                    + (h.z - p[2]).powi(2);
                                best = best.min(d2);
                            }
                        }
                    }
                }
            }
            if best.sqrt() > config.cutoff_m {
                0.0
            } else {
                (-best / two_s2).exp() as f32
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn map_follows_the_gaussian_of_the_nearest_hand_point_and_cuts_off() {
        let obj = [
            [0.0, 0.0, 0.0],
            [0.01, 0.0, 0.0],
            [0.02, 0.0, 0.0],
            [0.029, 0.0, 0.0],
            [0.031, 0.0, 0.0],
            [-0.5, 0.0, 0.0],
        ];
        let hand = [Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 1.0, 1.0)];
        let m = contact_map(&obj, &hand, &AffordanceConfig::default());
        let g = |d: f64| (-(d * d) / (2.0 * 0.01f64.powi(2))).exp() as f32;
        assert!((m[0] - 1.0).abs() < 1e-6);
        assert!((m[1] - g(0.01)).abs() < 1e-6 && (m[1] - 0.6065).abs() < 1e-3);
        assert!((m[2] - g(0.02)).abs() < 1e-6);
        assert!(
            (m[3] - g(0.029)).abs() < 1e-6,
            "inside the cut-off, across a grid cell"
        );
        assert_eq!(m[4], 0.0);
        assert_eq!(m[5], 0.0);
        assert!(
            contact_map(&obj, &[], &AffordanceConfig::default())
                .iter()
                .all(|v| *v == 0.0)
        );
    }
}
