//! Hand–object penetration, both ways, through the hand's collision spheres.
//!
//! - object inside hand: `Σ_o Σ_s relu(r_s − ‖o − c_s‖)` over object surface samples `o`;
//! - hand inside object: `Σ_s relu(r_s − sd(c_s))`, the depth of each sphere in the solid.

use super::push;
use crate::kinematics::{HandGeometry, LinkGradient};
use crate::surface::{PointGrid, SurfaceQuery};
use odg_core::math::Point3;

pub(crate) fn add_object_in_hand(
    geom: &HandGeometry,
    centers: &[Point3],
    object_points: &PointGrid,
    weight: f64,
    lg: &mut LinkGradient,
) -> f64 {
    let mut e = 0.0;
    for (s, c) in geom.spheres.iter().zip(centers) {
        object_points.for_each_within(c, s.radius_m, |_, o| {
            let d = o - c;
            let dist = d.norm();
            if dist < 1e-12 {
                return;
            }
            e += s.radius_m - dist;
            // ∂(r − ‖o − c‖)/∂c = (o − c)/‖o − c‖
            push(lg, s.link, &s.center_in_link, weight, d / dist);
        });
    }
    e
}

pub(crate) fn add_hand_in_object(
    geom: &HandGeometry,
    centers: &[Point3],
    surface: &dyn SurfaceQuery,
    bounds: Option<&(Point3, Point3)>,
    weight: f64,
    lg: &mut LinkGradient,
) -> f64 {
    let mut e = 0.0;
    for (s, c) in geom.spheres.iter().zip(centers) {
        if bounds.is_some_and(|b| crate::surface::distance_to_aabb(c, b) >= s.radius_m) {
            continue;
        }
        let q = surface.query(c);
        let depth = s.radius_m - q.signed_distance_m;
        if depth > 0.0 {
            e += depth;
            push(lg, s.link, &s.center_in_link, -weight, q.gradient);
        }
    }
    e
}
