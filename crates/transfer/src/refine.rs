//! Step 7: refinement on the target from the source pose. Energy
//! `E = w_c · mean‖x_i(a) − y_i‖ + E_pen(hand in object, object in hand) + E_spen + E_joints`
//! where `x_i` are the source's contact points on the hand and `y_i` their tracked targets;
//! the physical terms and their gradients are odg-synth's, the attraction's gradient goes
//! through the hand's analytic point Jacobians. Adam on the 31-D action.

use crate::error::TransferError;
use odg_core::math::Point3;
use odg_core::{ACTION_DIM, GraspAction};
use odg_synth::{EnergyWeights, Kinematics, SynthHand, SynthObject};
use serde::{Deserialize, Serialize};

/// Refinement schedule and weights.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RefineConfig {
    /// Adam iterations (default 400; see `contact_weight`).
    pub iterations: usize,
    /// Weight of the mean contact distance, per metre (default 1000). With 400 iterations
    /// (before: 200 and 150) the transfers kept over the pool's 61 pairs rose from 2,300 to
    /// 2,390 of 3,350, teapot/large from 5 to 10 of 30; 15 pairs kept fewer (docs/BENCHMARKS.md,
    /// odg-transfer, session 8).
    pub contact_weight: f64,
    /// Penetration weight (both directions), per metre (default 100).
    pub penetration_weight: f64,
    /// Self-collision weight, per metre (default 10).
    pub self_penetration_weight: f64,
    /// Joint-limit weight, per radian (default 10).
    pub joint_limit_weight: f64,
    /// Adam step of the translation, metres (default 5e-4).
    pub lr_translation_m: f64,
    /// Adam step of the 6-D rotation (default 3e-3).
    pub lr_rotation: f64,
    /// Adam step of the joints, radians (default 1e-2).
    pub lr_joints_rad: f64,
}

impl Default for RefineConfig {
    fn default() -> Self {
        RefineConfig {
            iterations: 400,
            contact_weight: 1000.0,
            penetration_weight: 100.0,
            self_penetration_weight: 10.0,
            joint_limit_weight: 10.0,
            lr_translation_m: 5e-4,
            lr_rotation: 3e-3,
            lr_joints_rad: 1e-2,
        }
    }
}

/// A refined pose and its final terms.
#[derive(Clone, Debug, PartialEq)]
pub struct Refined {
    /// The refined action.
    pub action: GraspAction,
    /// Mean distance of the hand contact points to their targets at the end, metres.
    pub mean_contact_distance_m: f64,
    /// Mean at the start (the source pose on the target), metres.
    pub initial_contact_distance_m: f64,
}

/// Mean contact distance and its gradient.
fn attraction<K: Kinematics>(
    hand: &SynthHand<K>,
    action: &GraspAction,
    anchors: &[(usize, Point3, Point3)],
) -> Result<(f64, [f64; ACTION_DIM]), TransferError> {
    let pose = hand
        .kinematics
        .forward(action)
        .map_err(|e| TransferError::stage("kinematics", e))?;
    let mut g = [0.0; ACTION_DIM];
    let mut sum = 0.0;
    let n = anchors.len().max(1) as f64;
    for (link, p_link, y) in anchors {
        let x = hand.kinematics.object_from_link(&pose, *link) * p_link;
        let d = x - y;
        let dist = d.norm();
        sum += dist;
        if dist > 1e-9 {
            let j = hand.kinematics.point_jacobian(&pose, *link, p_link);
            let gx = d / (dist * n);
            for c in 0..ACTION_DIM {
                g[c] += j.column(c).dot(&gx);
            }
        }
    }
    Ok((sum / n, g))
}

/// Refines `start` so the hand points `anchors = (link, point_in_link, target_in_object)`
/// reach their targets on `object` without penetration.
pub fn refine<K: Kinematics>(
    hand: &SynthHand<K>,
    object: &SynthObject<'_>,
    start: &GraspAction,
    anchors: &[(usize, Point3, Point3)],
    config: &RefineConfig,
) -> Result<Refined, TransferError> {
    let weights = EnergyWeights {
        force_closure: 0.0,
        distance: 0.0,
        penetration_object: config.penetration_weight,
        penetration_hand: config.penetration_weight,
        self_penetration: config.self_penetration_weight,
        joint_limits: config.joint_limit_weight,
        ..EnergyWeights::default()
    };
    let mut a = start.to_vec();
    let lr: Vec<f64> = (0..ACTION_DIM)
        .map(|c| match c {
            0..3 => config.lr_translation_m,
            3..9 => config.lr_rotation,
            _ => config.lr_joints_rad,
        })
        .collect();
    let (b1, b2, eps) = (0.9, 0.999, 1e-12);
    let mut m = [0.0; ACTION_DIM];
    let mut v = [0.0; ACTION_DIM];
    let action_of = |a: &[f64]| {
        GraspAction::try_from_slice(a, "refined action")
            .map_err(|e| TransferError::stage("refine", e))
    };
    let initial = attraction(hand, start, anchors)?.0;
    for it in 0..config.iterations {
        let act = action_of(&a)?;
        let (_, ga) = attraction(hand, &act, anchors)?;
        let ev = odg_synth::evaluate(hand, object, &weights, &act, &[], 0.0)
            .map_err(|e| TransferError::stage("refine energies", e))?;
        let t = (it + 1) as i32;
        for c in 0..ACTION_DIM {
            let g = config.contact_weight * ga[c] + ev.gradient[c];
            m[c] = b1 * m[c] + (1.0 - b1) * g;
            v[c] = b2 * v[c] + (1.0 - b2) * g * g;
            let mh = m[c] / (1.0 - b1.powi(t));
            let vh = v[c] / (1.0 - b2.powi(t));
            a[c] -= lr[c] * mh / (vh.sqrt() + eps);
        }
    }
    let action = action_of(&a)?
        .try_canonical()
        .map_err(|e| TransferError::stage("refine", e))?;
    let end = attraction(hand, &action, anchors)?.0;
    Ok(Refined {
        action,
        mean_contact_distance_m: end,
        initial_contact_distance_m: initial,
    })
}
