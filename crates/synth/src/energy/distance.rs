//! E_dis: how far the chosen contact points are from the object surface.

use super::{EvaluatedContact, push};
use crate::kinematics::LinkGradient;

/// `Σ |sd(x_c) − target|` (metres); adds `weight · ∂/∂x_c` into `lg`.
pub(crate) fn add(
    contacts: &[EvaluatedContact],
    target_m: f64,
    weight: f64,
    lg: &mut LinkGradient,
) -> f64 {
    let mut e = 0.0;
    for c in contacts {
        let d = c.sample.signed_distance_m - target_m;
        e += d.abs();
        push(
            lg,
            c.link,
            &c.point_in_link,
            weight * d.signum(),
            c.sample.gradient,
        );
    }
    e
}
