//! Language-conditioned graspness: a per-point MLP on the fused (point feature ‖ sentence
//! embedding) features, and seed-point selection (top graspness, then farthest point sampling
//! among the candidates, as DexGraspNet 2.0 selects seeds).

use burn::nn::{Linear, LinearConfig};
use burn::prelude::*;
use burn::tensor::activation::relu;
use odg_model::model::pointnet::sampling::farthest_point_sample;

/// Per-point graspness logits.
#[derive(Module, Debug)]
pub struct GraspnessHead {
    hidden: Vec<Linear>,
    out: Linear,
}

impl GraspnessHead {
    /// `Linear + ReLU` for each of `widths` after `d_in` channels, then `Linear → 1`.
    pub fn init(d_in: usize, widths: &[usize], device: &Device) -> Self {
        let mut hidden = Vec::with_capacity(widths.len());
        let mut c = d_in;
        for &w in widths {
            hidden.push(LinearConfig::new(c, w).init(device));
            c = w;
        }
        Self {
            hidden,
            out: LinearConfig::new(c, 1).init(device),
        }
    }

    /// Fused features `[B, N, F]` → logits `[B, N]` (graspness = sigmoid of a logit).
    pub fn forward(&self, fused: Tensor<3>) -> Tensor<2> {
        let [b, n, _] = fused.dims();
        let mut x = fused;
        for l in &self.hidden {
            x = relu(l.forward(x));
        }
        self.out.forward(x).reshape([b, n])
    }
}

/// Seed points of one cloud: the `candidates` points of highest `graspness` (ties → lower
/// index), then `num_seeds` of them by farthest point sampling starting from the best one.
/// Returns point indices into `xyz`, best first. `num_seeds` is capped at `candidates`.
///
/// # Panics
/// If `graspness` and `xyz` differ in length or are empty (callers pass one cloud's outputs).
pub fn select_seeds(
    graspness: &[f32],
    xyz: &[[f32; 3]],
    candidates: usize,
    num_seeds: usize,
) -> Vec<usize> {
    assert!(
        !xyz.is_empty() && graspness.len() == xyz.len(),
        "select_seeds: {} graspness values for {} points",
        graspness.len(),
        xyz.len()
    );
    let mut order: Vec<usize> = (0..xyz.len()).collect();
    // NaN never comes out of a sigmoid of finite logits; treat it as lowest anyway.
    order.sort_by(|&a, &b| {
        let (ga, gb) = (graspness[a], graspness[b]);
        gb.partial_cmp(&ga)
            .unwrap_or_else(|| ga.is_nan().cmp(&gb.is_nan()))
            .then(a.cmp(&b))
    });
    order.truncate(candidates.clamp(1, xyz.len()));
    let cand_xyz: Vec<[f32; 3]> = order.iter().map(|&i| xyz[i]).collect();
    farthest_point_sample(&cand_xyz, num_seeds.clamp(1, order.len()))
        .into_iter()
        .map(|k| order[k])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_come_from_the_top_candidates_and_spread_out() {
        // 10 points on a line; graspness highest at the right end.
        let xyz: Vec<[f32; 3]> = (0..10).map(|i| [i as f32 * 0.01, 0.0, 0.0]).collect();
        let g: Vec<f32> = (0..10).map(|i| i as f32 / 10.0).collect();
        let s = select_seeds(&g, &xyz, 4, 2);
        // Candidates 9, 8, 7, 6; FPS from the best (9) picks the farthest candidate (6).
        assert_eq!(s, vec![9, 6]);
        let s = select_seeds(&g, &xyz, 4, 10);
        assert_eq!(s.len(), 4, "capped at the candidates");
        assert!(s.iter().all(|i| *i >= 6));
    }
}
