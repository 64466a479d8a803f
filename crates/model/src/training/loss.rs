//! Losses: flow matching for the action head, focal + Dice for the affordance head.

use burn::prelude::*;
use burn::tensor::activation::{log_sigmoid, sigmoid};

/// `L_act`: mean over batch and action dimensions of `(v̂ − (a1 − a0))²` (the squared norm
/// of the paper, divided by the action dimension so its scale does not depend on it).
/// `predicted`, `target`: `[B, A]` → scalar `[1]`.
pub fn flow_matching_loss(predicted: Tensor<2>, target: Tensor<2>) -> Tensor<1> {
    (predicted - target).powi_scalar(2).mean()
}

/// Binary focal loss (Lin et al. 2017) on logits `[B, N]` against labels `m ∈ [0, 1]` `[B, N]`:
/// `−α m (1−p)^γ log p − (1−α)(1−m) p^γ log(1−p)`, averaged over points and batch.
/// Computed with `log_sigmoid` for stability at large logits.
pub fn focal_loss(logits: Tensor<2>, labels: Tensor<2>, alpha: f64, gamma: f64) -> Tensor<1> {
    let p = sigmoid(logits.clone());
    let log_p = log_sigmoid(logits.clone());
    let log_not_p = log_sigmoid(logits.neg());
    let positive =
        labels.clone() * p.clone().neg().add_scalar(1.0).powf_scalar(gamma) * log_p * alpha;
    let negative = labels.neg().add_scalar(1.0) * p.powf_scalar(gamma) * log_not_p * (1.0 - alpha);
    (positive + negative).neg().mean()
}

/// Soft Dice loss `1 − (2 Σ p m + 1) / (Σ p + Σ m + 1)` per example, averaged over the batch.
/// `probabilities`, `labels`: `[B, N]`.
pub fn dice_loss(probabilities: Tensor<2>, labels: Tensor<2>) -> Tensor<1> {
    let [b, _] = probabilities.dims();
    let intersection = (probabilities.clone() * labels.clone()).sum_dim(1);
    let total = probabilities.sum_dim(1) + labels.sum_dim(1);
    let dice = intersection.mul_scalar(2.0).add_scalar(1.0) / total.add_scalar(1.0);
    dice.neg().add_scalar(1.0).reshape([b]).mean()
}

/// `L_aff = L_focal + λ_dice L_dice` on logits `[B, N]` and labels `[B, N]`.
pub fn affordance_loss(
    logits: Tensor<2>,
    labels: Tensor<2>,
    alpha: f64,
    gamma: f64,
    dice_weight: f64,
) -> Tensor<1> {
    let focal = focal_loss(logits.clone(), labels.clone(), alpha, gamma);
    focal + dice_loss(sigmoid(logits), labels).mul_scalar(dice_weight)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scalar(t: Tensor<1>) -> f32 {
        t.into_data().try_to_vec::<f32>().unwrap()[0]
    }

    #[test]
    fn focal_loss_matches_the_formula_and_punishes_wrong_confidence() {
        let device = Device::flex();
        let logits = Tensor::<2>::from_floats([[2.0, -1.0]], &device);
        let labels = Tensor::<2>::from_floats([[1.0, 1.0]], &device);
        let got = scalar(focal_loss(logits, labels, 0.5, 2.0));
        let fl = |x: f64| {
            let p = 1.0 / (1.0 + (-x).exp());
            -0.5 * (1.0 - p).powi(2) * p.ln()
        };
        let want = ((fl(2.0) + fl(-1.0)) / 2.0) as f32;
        assert!((got - want).abs() < 1e-6, "{got} vs {want}");
        let confident_right = scalar(focal_loss(
            Tensor::from_floats([[6.0]], &device),
            Tensor::from_floats([[1.0]], &device),
            0.5,
            2.0,
        ));
        let confident_wrong = scalar(focal_loss(
            Tensor::from_floats([[-6.0]], &device),
            Tensor::from_floats([[1.0]], &device),
            0.5,
            2.0,
        ));
        assert!(confident_wrong > 100.0 * confident_right);
    }

    #[test]
    fn dice_loss_is_zero_for_a_perfect_map_and_near_one_for_a_disjoint_one() {
        let device = Device::flex();
        let m = Tensor::<2>::from_floats([[1.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0]], &device);
        assert!(scalar(dice_loss(m.clone(), m.clone())).abs() < 1e-6);
        let disjoint = m.clone().neg().add_scalar(1.0);
        assert!(scalar(dice_loss(disjoint, m)) > 0.8);
    }

    #[test]
    fn flow_loss_is_mean_squared_error() {
        let device = Device::flex();
        let a = Tensor::<2>::from_floats([[1.0, 2.0], [0.0, 0.0]], &device);
        let b = Tensor::<2>::from_floats([[0.0, 0.0], [0.0, 2.0]], &device);
        assert!((scalar(flow_matching_loss(a, b)) - 9.0 / 4.0).abs() < 1e-6);
    }
}
