//! E_task: how far the contacts are from the region the task asks the hand to hold (the
//! instructed part, or a model's predicted affordance). Off in synthesis (weight 0); test-time
//! refinement (`odg-infer`) turns it on so that making a grasp stable does not move it off the
//! part the instruction names.

use super::{EvaluatedContact, push};
use crate::kinematics::LinkGradient;
use odg_core::math::Point3;

/// `Σ_i relu(‖x_i − p_i*‖ − radius_m)` over the contacts, `p_i*` the task point nearest to
/// contact `i` (metres); adds `weight · ∂/∂x_i` into `lg`. Zero when there are no task points.
pub(crate) fn add(
    contacts: &[EvaluatedContact],
    task_points: &[Point3],
    radius_m: f64,
    weight: f64,
    lg: &mut LinkGradient,
) -> f64 {
    if task_points.is_empty() {
        return 0.0;
    }
    let mut e = 0.0;
    for c in contacts {
        let x = c.point_in_object;
        let nearest = task_points
            .iter()
            .map(|p| (p - x).norm_squared())
            .zip(task_points)
            .min_by(|a, b| a.0.total_cmp(&b.0));
        let Some((d2, p)) = nearest else { continue };
        let d = d2.sqrt();
        if d <= radius_m || d < 1e-12 {
            continue;
        }
        e += d - radius_m;
        push(lg, c.link, &c.point_in_link, weight, (x - p) / d);
    }
    e
}
