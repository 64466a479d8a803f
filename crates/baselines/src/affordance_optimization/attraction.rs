//! E_attr: finger anchors pulled to the nearest high-affordance point under the
//! alignment-aware distance.
//!
//! For anchor `f` at `x_f` with palmar unit normal `u_f` and object point `o_j` with outward
//! normal `n_j`: `c_fj = clamp(−u_f·n_j, 0, 1)` (1 when the pad faces the surface head on) and
//! `D_fj = ‖x_f − o_j‖ (1 + γ (1 − c_fj))`, so a grazing approach counts as farther.
//! `E_attr = (1/F) Σ_f min_{j ∈ high} D_fj` (metres). Gradient through the minimiser:
//! `∂D/∂x_f = (1 + γ(1 − c)) (x_f − o_j)/‖x_f − o_j‖`, `∂D/∂u_f = γ ‖x_f − o_j‖ n_j` while
//! `0 < c < 1`.

use odg_synth::kinematics::LinkGradient;

use super::energy::PosedAnchor;
use super::object::AffordanceObject;

pub(crate) fn add(
    anchors: &[PosedAnchor],
    object: &AffordanceObject<'_>,
    gamma: f64,
    weight: f64,
    lg: &mut LinkGradient,
) -> f64 {
    if anchors.is_empty() || object.high.is_empty() {
        return 0.0;
    }
    let w = weight / anchors.len() as f64;
    let mut e = 0.0;
    for a in anchors {
        let mut best = (f64::INFINITY, 0usize, 0.0, 0.0);
        for &j in &object.high {
            let dist = (a.point - object.points[j]).norm();
            let c = (-a.normal.dot(&object.normals[j])).clamp(0.0, 1.0);
            let d = dist * (1.0 + gamma * (1.0 - c));
            if d < best.0 {
                best = (d, j, dist, c);
            }
        }
        let (d, j, dist, c) = best;
        e += d;
        if dist > 1e-12 {
            let gx = (a.point - object.points[j]) / dist * ((1.0 + gamma * (1.0 - c)) * w);
            lg.add(a.link, &a.point_in_link, &gx);
        }
        if c > 0.0 && c < 1.0 {
            let gu = object.normals[j] * (gamma * dist * w);
            a.add_direction_gradient(lg, &gu);
        }
    }
    e / anchors.len() as f64
}
