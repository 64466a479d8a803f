//! Fixture grasps for tests and demos: the hand placed against an object along a chosen
//! approach direction, fingers at a chosen flexion, backed off until its nearest surface
//! point is a chosen clearance from the object. These are **not** synthesised grasps (no
//! force closure, no simulation); they exist so the annotation and dataset stages can be
//! exercised without running synthesis.

use crate::scene::{HandContext, ObjectContext};
use nalgebra::{Matrix3, Rotation3, Unit, UnitQuaternion, Vector3};
use odg_core::GraspAction;
use odg_core::math::{Iso3, Point3};

/// The grasp action with the palm facing the object's box centre from `approach` (the
/// direction the hand moves in, object frame), rolled by `roll_rad` about it, every joint at
/// `flexion` ∈ [0, 1] of the way from its lower to its upper limit, and the hand backed off
/// along `approach` until its nearest surface point is `clearance_m` outside the object
/// (bisection, 40 steps).
pub fn approach_grasp(hand: &HandContext, object: &ObjectContext, approach: Vector3<f64>, roll_rad: f64, flexion: f64, clearance_m: f64) -> GraspAction {
    let a = approach.normalize();
    let n = hand.palm_normal_in_root.normalize();
    let f = (hand.finger_direction_in_root - n * n.dot(&hand.finger_direction_in_root)).normalize();
    let source = Matrix3::from_columns(&[n, f, n.cross(&f)]);
    let helper = if a.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    let u0 = (helper - a * a.dot(&helper)).normalize();
    let u = UnitQuaternion::from_axis_angle(&Unit::new_normalize(a), roll_rad) * u0;
    let target = Matrix3::from_columns(&[a, u, a.cross(&u)]);
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(target * source.transpose()));
    let joints: [f64; 22] = std::array::from_fn(|j| {
        let (lo, hi) = hand.model.joint_limits_rad()[j];
        lo + (hi - lo) * flexion.clamp(0.0, 1.0)
    });
    let (lo, hi) = object.solid.aabb();
    let centre = Point3::from((lo.coords + hi.coords) / 2.0);
    let at = |s: f64| -> GraspAction {
        let iso = Iso3::from_parts((centre - a * s).coords.into(), rotation);
        GraspAction::from_pose(&iso, joints)
    };
    let clearance = |s: f64| -> f64 {
        let pose = hand.model.forward(&at(s)).expect("a unit rotation and limit-bounded joints pose the hand");
        object.solid.signed_distances_m(&hand.surface.posed(&pose)).into_iter().fold(f64::INFINITY, f64::min)
    };
    let (mut near, mut far) = (0.0, (hi - lo).norm() + 0.4);
    for _ in 0..40 {
        let mid = 0.5 * (near + far);
        if clearance(mid) < clearance_m {
            near = mid;
        } else {
            far = mid;
        }
    }
    at(far)
}
