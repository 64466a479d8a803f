//! E_joints: hinge penalty outside the joint limits.

use odg_core::NUM_FINGER_JOINTS;

/// `Σ relu(q − upper) + relu(lower − q)` (radians); adds `weight · ∂/∂q` into the joint part of
/// the action gradient (entries 9..31).
pub fn add(
    limits: &[[f64; 2]; NUM_FINGER_JOINTS],
    q: &[f64; NUM_FINGER_JOINTS],
    weight: f64,
    grad: &mut [f64; 31],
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
