//! E_spen: overlap of collision spheres on different, non-adjacent links.

use super::push;
use crate::kinematics::{HandGeometry, LinkGradient};
use odg_core::math::Point3;

/// `Σ relu(r_a + r_b − ‖c_a − c_b‖)` over `geom.self_collision_pairs` (metres).
pub fn add(geom: &HandGeometry, centers: &[Point3], weight: f64, lg: &mut LinkGradient) -> f64 {
    let mut e = 0.0;
    for &(a, b) in &geom.self_collision_pairs {
        let (sa, sb) = (&geom.spheres[a], &geom.spheres[b]);
        let d = centers[a] - centers[b];
        let dist = d.norm();
        let overlap = sa.radius_m + sb.radius_m - dist;
        if overlap > 0.0 && dist > 1e-12 {
            e += overlap;
            let u = d / dist;
            push(lg, sa.link, &sa.center_in_link, -weight, u);
            push(lg, sb.link, &sb.center_in_link, weight, u);
        }
    }
    e
}
