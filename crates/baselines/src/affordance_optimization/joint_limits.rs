//! E_joint: hinge penalty outside the joint limits.
//!
//! `E_joint = Σ_j relu(q_j − upper_j) + relu(lower_j − q_j)` (radians); `∂/∂q_j = ±1` outside.

use odg_core::{ACTION_DIM, NUM_FINGER_JOINTS};

pub(crate) fn add(
    limits: &[[f64; 2]; NUM_FINGER_JOINTS],
    q: &[f64; NUM_FINGER_JOINTS],
    weight: f64,
    grad: &mut [f64; ACTION_DIM],
) -> f64 {
    let mut e = 0.0;
    for j in 0..NUM_FINGER_JOINTS {
        let [lo, hi] = limits[j];
        if q[j] > hi {
            e += q[j] - hi;
            grad[9 + j] += weight;
        } else if q[j] < lo {
            e += lo - q[j];
            grad[9 + j] -= weight;
        }
    }
    e
}
