//! E_pen: hand surface points inside the object, by their signed projection on the object
//! normal at the closest surface point.
//!
//! `E_pen = Σ_i relu(−(x_i − p_i)·n_i)` (metres) over the hand's surface points `x_i`, with
//! `p_i`, `n_i` the closest object surface point and its outward normal; `∂/∂x_i = −n_i` for a
//! point inside (closest point and normal held fixed: piecewise constant on a mesh face).

use odg_core::math::Iso3;
use odg_synth::kinematics::{LinkGradient, LinkPoint};
use odg_synth::surface::distance_to_aabb;

use super::object::AffordanceObject;

pub(crate) fn add(
    hand_points: &[LinkPoint],
    object_from_link: &[Iso3],
    object: &AffordanceObject<'_>,
    weight: f64,
    lg: &mut LinkGradient,
) -> f64 {
    let mut e = 0.0;
    for p in hand_points {
        let x = object_from_link[p.link] * p.point_in_link;
        if let Some(b) = &object.bounds
            && distance_to_aabb(&x, b) > 0.0
        {
            continue;
        }
        let q = object.surface.query(&x);
        let s = (x - q.closest_point).dot(&q.normal);
        if s < 0.0 {
            e -= s;
            lg.add(p.link, &p.point_in_link, &(q.normal * -weight));
        }
    }
    e
}
