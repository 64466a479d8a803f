//! Flow-matching diagnostics: where the action loss sits (translation, rotation, joints; time
//! bins) and whether the head reads the observation at all (the conditioning gap).
//!
//! The conditioning gap is the action loss with every observation paired with another
//! example's action (the batch rolled by one; same noise and times) minus the matched loss. A
//! velocity field that ignores the observation scores the same on both, so a trained model
//! must show a large gap; examples of one object next to each other in a batch shrink it a
//! little (their actions are interchangeable).

use burn::prelude::*;
use burn::tensor::{Int, TensorData};
use rand::Rng;
use serde::{Deserialize, Serialize};

use super::flow::{flow_sample, interpolate};
use super::step::TrainingBatch;
use crate::config::OdgModelConfig;
use crate::error::{ModelError, Result};
use crate::model::OdgModel;

/// Action dimensions of each group, in the layout `[t 3, r6d 6, q 22]`.
pub const TRANSLATION_DIMS: std::ops::Range<usize> = 0..3;
/// The 6-D rotation's dimensions.
pub const ROTATION_DIMS: std::ops::Range<usize> = 3..9;
/// Edges of the time bins of [`FlowDiagnostics::time_bins`].
pub const TIME_BIN_EDGES: [f64; 5] = [0.0, 0.25, 0.5, 0.75, 1.0];

/// Mean flow-matching loss of the examples whose time fell in `[t_lo, t_hi)` (the last bin
/// includes 1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TimeBin {
    pub t_lo: f64,
    pub t_hi: f64,
    /// Examples of the batch in the bin.
    pub examples: usize,
    /// Their mean loss (over examples and action dimensions); `None` when the bin is empty.
    pub loss: Option<f64>,
}

/// Diagnostics of one batch (normalised actions, so groups are comparable).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlowDiagnostics {
    /// Flow-matching loss over the translation dimensions.
    pub translation: f64,
    /// Over the 6-D rotation dimensions.
    pub rotation: f64,
    /// Over the joint dimensions.
    pub joints: f64,
    /// The matched loss of this draw (all dimensions).
    pub action: f64,
    /// The loss with the observations rolled by one within the batch, same noise and times.
    pub shuffled_action: f64,
    /// `shuffled_action − action`.
    pub conditioning_gap: f64,
    /// The loss per time bin ([`TIME_BIN_EDGES`]).
    pub time_bins: Vec<TimeBin>,
}

fn host(t: Tensor<2>) -> Vec<f32> {
    t.into_data()
        .convert::<f32>()
        .try_to_vec::<f32>()
        .expect("f32 tensor")
}

/// Computes the diagnostics of `batch` with noise and times from `rng` (no parameter changes;
/// the forward passes are dropped without a backward).
///
/// Errors: a batch of fewer than 2 examples (nothing to pair with), or one whose action
/// dimension is not 31 ([`ModelError::BadInputShape`]); the model's own shape checks.
pub fn flow_diagnostics<R: Rng>(
    model: &OdgModel,
    config: &OdgModelConfig,
    batch: &TrainingBatch,
    rng: &mut R,
) -> Result<FlowDiagnostics> {
    let b = model.check_observation(&batch.observation)?;
    let [ab, ad] = batch.actions.dims();
    if ab != b || ad != odg_core::ACTION_DIM || b < 2 {
        return Err(ModelError::BadInputShape {
            name: "actions (diagnostics)".into(),
            found: vec![ab, ad],
            expected: format!("[{b} ≥ 2, {}]", odg_core::ACTION_DIM),
        });
    }
    let device = batch.actions.device();
    let encoded = model.encode(&batch.observation)?;
    let flow = flow_sample(batch.actions.clone(), &config.flow, rng);
    let matched = host(
        (model.velocity(&encoded, flow.action_t.clone(), flow.t.clone()) - flow.target_velocity)
            .powi_scalar(2),
    );
    // Example i's observation with example i+1's action.
    let rolled: Vec<i64> = (0..b).map(|i| ((i + 1) % b) as i64).collect();
    let other = batch.actions.clone().select(
        0,
        Tensor::<1, Int>::from_data(TensorData::new(rolled, [b]), &device),
    );
    let (other_t, other_target) = interpolate(flow.noise.clone(), other, flow.t.clone());
    let shuffled =
        host((model.velocity(&encoded, other_t, flow.t.clone()) - other_target).powi_scalar(2));
    let mean_over = |values: &[f32], rows: &[usize], dims: std::ops::Range<usize>| -> f64 {
        let mut sum = 0.0f64;
        for &r in rows {
            for d in dims.clone() {
                sum += values[r * ad + d] as f64;
            }
        }
        sum / (rows.len() * dims.len()).max(1) as f64
    };
    let all: Vec<usize> = (0..b).collect();
    let action = mean_over(&matched, &all, 0..ad);
    let shuffled_action = mean_over(&shuffled, &all, 0..ad);
    let time_bins = TIME_BIN_EDGES
        .windows(2)
        .enumerate()
        .map(|(k, w)| {
            let last = k == TIME_BIN_EDGES.len() - 2;
            let rows: Vec<usize> = (0..b)
                .filter(|&i| {
                    let t = flow.times[i] as f64;
                    t >= w[0] && (t < w[1] || (last && t <= w[1]))
                })
                .collect();
            TimeBin {
                t_lo: w[0],
                t_hi: w[1],
                examples: rows.len(),
                loss: (!rows.is_empty()).then(|| mean_over(&matched, &rows, 0..ad)),
            }
        })
        .collect();
    Ok(FlowDiagnostics {
        translation: mean_over(&matched, &all, TRANSLATION_DIMS),
        rotation: mean_over(&matched, &all, ROTATION_DIMS),
        joints: mean_over(&matched, &all, ROTATION_DIMS.end..ad),
        action,
        shuffled_action,
        conditioning_gap: shuffled_action - action,
        time_bins,
    })
}

/// Pools per-batch diagnostics (each weighted equally; time bins by their examples).
pub fn pool_diagnostics(all: &[FlowDiagnostics]) -> Option<FlowDiagnostics> {
    let n = all.len();
    if n == 0 {
        return None;
    }
    let mean = |f: &dyn Fn(&FlowDiagnostics) -> f64| all.iter().map(f).sum::<f64>() / n as f64;
    let time_bins = TIME_BIN_EDGES
        .windows(2)
        .enumerate()
        .map(|(k, w)| {
            let (sum, examples) =
                all.iter()
                    .filter_map(|d| d.time_bins.get(k))
                    .fold((0.0, 0usize), |(s, e), bin| {
                        (
                            s + bin.loss.unwrap_or(0.0) * bin.examples as f64,
                            e + bin.examples,
                        )
                    });
            TimeBin {
                t_lo: w[0],
                t_hi: w[1],
                examples,
                loss: (examples > 0).then(|| sum / examples as f64),
            }
        })
        .collect();
    let action = mean(&|d| d.action);
    let shuffled_action = mean(&|d| d.shuffled_action);
    Some(FlowDiagnostics {
        translation: mean(&|d| d.translation),
        rotation: mean(&|d| d.rotation),
        joints: mean(&|d| d.joints),
        action,
        shuffled_action,
        conditioning_gap: shuffled_action - action,
        time_bins,
    })
}
