//! Per-dimension action normalisation `a_norm = (a − mean) / std`, with statistics computed
//! from the training actions and saved with the checkpoint (see [`crate::training::Checkpoint`]).

use serde::{Deserialize, Serialize};

use crate::error::{ModelError, Result};

/// Smallest std used; a constant dimension (e.g. a locked joint) is then centred, not blown up.
pub const MIN_STD: f64 = 1e-6;

/// Mean and standard deviation of every action dimension.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActionNormalizer {
    /// Mean per dimension (units of the action: metres, 6D rotation entries, radians).
    pub mean: Vec<f64>,
    /// Population standard deviation per dimension, floored at [`MIN_STD`].
    pub std: Vec<f64>,
}

impl ActionNormalizer {
    /// Computes statistics from actions, each of the same length.
    ///
    /// Errors: [`ModelError::EmptyActionSet`]; [`ModelError::BadInputShape`] for a ragged set;
    /// [`ModelError::BadInputValue`] for a non-finite value.
    pub fn try_from_actions(actions: &[Vec<f64>]) -> Result<Self> {
        let first = actions.first().ok_or(ModelError::EmptyActionSet)?;
        let dim = first.len();
        let mut mean = vec![0.0; dim];
        for (i, a) in actions.iter().enumerate() {
            if a.len() != dim {
                return Err(ModelError::BadInputShape {
                    name: format!("actions[{i}]"),
                    found: vec![a.len()],
                    expected: format!("[{dim}] like actions[0]"),
                });
            }
            for (k, v) in a.iter().enumerate() {
                if !v.is_finite() {
                    return Err(ModelError::BadInputValue {
                        name: format!("actions[{i}]"),
                        index: k,
                        value: *v,
                        expected: "a finite number".into(),
                    });
                }
                mean[k] += v;
            }
        }
        let n = actions.len() as f64;
        mean.iter_mut().for_each(|m| *m /= n);
        let mut var = vec![0.0; dim];
        for a in actions {
            for k in 0..dim {
                var[k] += (a[k] - mean[k]).powi(2);
            }
        }
        let std = var.iter().map(|v| (v / n).sqrt().max(MIN_STD)).collect();
        Ok(Self { mean, std })
    }

    /// The identity normaliser of `dim` dimensions.
    pub fn identity(dim: usize) -> Self {
        Self {
            mean: vec![0.0; dim],
            std: vec![1.0; dim],
        }
    }

    /// Action dimension.
    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// Normalises one action (panics on a length mismatch: the caller checked shapes).
    pub fn normalize(&self, action: &[f64]) -> Vec<f64> {
        assert_eq!(
            action.len(),
            self.dim(),
            "normalize: action of {} values, normaliser of {}",
            action.len(),
            self.dim()
        );
        action
            .iter()
            .zip(self.mean.iter().zip(&self.std))
            .map(|(a, (m, s))| (a - m) / s)
            .collect()
    }

    /// Inverse of [`Self::normalize`].
    pub fn denormalize(&self, action: &[f64]) -> Vec<f64> {
        assert_eq!(
            action.len(),
            self.dim(),
            "denormalize: action of {} values, normaliser of {}",
            action.len(),
            self.dim()
        );
        action
            .iter()
            .zip(self.mean.iter().zip(&self.std))
            .map(|(a, (m, s))| a * s + m)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistics_normalise_to_zero_mean_unit_std_and_invert() {
        let actions = vec![
            vec![1.0, 5.0, 2.0],
            vec![3.0, 5.0, 4.0],
            vec![5.0, 5.0, 9.0],
        ];
        let n = ActionNormalizer::try_from_actions(&actions).unwrap();
        assert!((n.mean[0] - 3.0).abs() < 1e-12);
        assert!((n.std[0] - (8.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert_eq!(n.std[1], MIN_STD);
        let normed: Vec<Vec<f64>> = actions.iter().map(|a| n.normalize(a)).collect();
        for k in [0, 2] {
            let m: f64 = normed.iter().map(|a| a[k]).sum::<f64>() / 3.0;
            let v: f64 = normed.iter().map(|a| a[k] * a[k]).sum::<f64>() / 3.0;
            assert!(m.abs() < 1e-12 && (v - 1.0).abs() < 1e-12);
        }
        for a in &actions {
            let back = n.denormalize(&n.normalize(a));
            assert!(a.iter().zip(&back).all(|(x, y)| (x - y).abs() < 1e-12));
        }
    }

    #[test]
    fn bad_action_sets_are_rejected_with_names() {
        assert!(matches!(
            ActionNormalizer::try_from_actions(&[]),
            Err(ModelError::EmptyActionSet)
        ));
        let err = ActionNormalizer::try_from_actions(&[vec![1.0, 2.0], vec![1.0]])
            .unwrap_err()
            .to_string();
        assert!(err.contains("actions[1]"), "{err}");
        let err = ActionNormalizer::try_from_actions(&[vec![1.0, f64::NAN]])
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("actions[0]") && err.contains("finite"),
            "{err}"
        );
    }
}
