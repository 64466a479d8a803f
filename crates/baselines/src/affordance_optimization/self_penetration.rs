//! E_self: overlap of the hand's collision spheres on different, non-adjacent links.
//!
//! `E_self = Σ_{(a,b)} relu(r_a + r_b − ‖c_a − c_b‖)` (metres) over the hand's self-collision
//! pairs; `∂/∂c_a = −(c_a − c_b)/‖c_a − c_b‖` for an overlapping pair (and the opposite for b).

use odg_core::math::Point3;
use odg_synth::kinematics::{HandGeometry, LinkGradient};

pub(crate) fn add(
    geom: &HandGeometry,
    centers: &[Point3],
    weight: f64,
    lg: &mut LinkGradient,
) -> f64 {
    let mut e = 0.0;
    for &(a, b) in &geom.self_collision_pairs {
        let (sa, sb) = (&geom.spheres[a], &geom.spheres[b]);
        let d = centers[a] - centers[b];
        let dist = d.norm();
        let overlap = sa.radius_m + sb.radius_m - dist;
        if overlap > 0.0 && dist > 1e-12 {
            e += overlap;
            let u = d / dist;
            lg.add(sa.link, &sa.center_in_link, &(u * -weight));
            lg.add(sb.link, &sb.center_in_link, &(u * weight));
        }
    }
    e
}
