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
pub fn approach_grasp(
    hand: &HandContext,
    object: &ObjectContext,
    approach: Vector3<f64>,
    roll_rad: f64,
    flexion: f64,
    clearance_m: f64,
) -> GraspAction {
    let a = approach.normalize();
    let n = hand.palm_normal_in_root.normalize();
    let f = (hand.finger_direction_in_root - n * n.dot(&hand.finger_direction_in_root)).normalize();
    let source = Matrix3::from_columns(&[n, f, n.cross(&f)]);
    let helper = if a.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let u0 = (helper - a * a.dot(&helper)).normalize();
    let u = UnitQuaternion::from_axis_angle(&Unit::new_normalize(a), roll_rad) * u0;
    let target = Matrix3::from_columns(&[a, u, a.cross(&u)]);
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
        target * source.transpose(),
    ));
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
        let pose = hand
            .model
            .forward(&at(s))
            .expect("a unit rotation and limit-bounded joints pose the hand");
        object
            .solid
            .signed_distances_m(&hand.surface.posed(&pose))
            .into_iter()
            .fold(f64::INFINITY, f64::min)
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

/// Five fixture grasps of `object` (approach directions −x, +y, −z, −x rolled, oblique;
/// flexions 0.25–0.6; 2 mm clearance) as Scale rows with `seed`; energies and simulation
/// fields are placeholders (0 / success), since nothing was optimised or simulated.
pub fn fixture_records(
    hand: &HandContext,
    object: &ObjectContext,
    seed: u64,
) -> Vec<odg_synth::shard::GraspRecord> {
    let dirs = [
        (Vector3::new(-1.0, 0.0, 0.0), 0.0, 0.45),
        (Vector3::new(0.0, 1.0, 0.0), 0.5, 0.35),
        (Vector3::new(0.0, 0.0, -1.0), 1.0, 0.5),
        (Vector3::new(-1.0, 0.0, 0.0), 1.57, 0.6),
        (Vector3::new(-0.3, 0.0, -1.0), 0.3, 0.25),
    ];
    dirs.iter()
        .enumerate()
        .map(|(i, (d, roll, flex))| {
            let v: [f64; odg_core::ACTION_DIM] =
                approach_grasp(hand, object, *d, *roll, *flex, 0.002)
                    .to_vec()
                    .try_into()
                    .expect("an action has ACTION_DIM numbers");
            odg_synth::shard::GraspRecord {
                object_id: object.asset.id.clone(),
                category: object.asset.category.clone(),
                grasp_index: i as u32,
                seed,
                grasp: v,
                pregrasp: v,
                squeeze: v,
                energy_total: 0.0,
                energy_force_closure: 0.0,
                energy_distance_m: 0.0,
                energy_penetration_object_m: 0.0,
                energy_penetration_hand_m: 0.0,
                energy_self_penetration_m: 0.0,
                energy_joint_limits_rad: 0.0,
                penetration_depth_m: 0.0,
                contact_links: vec![],
                contact_parts: vec![],
                contact_shares: vec![],
                sim_paper_success: true,
                sim_paper_displacement_m: 0.0,
                sim_six_success: false,
                sim_six_directions_passed: 0,
                source: Some(odg_synth::shard::GraspSource::Scale),
            }
        })
        .collect()
}

/// Writes `records` of one object as a Scale shard + summary in `dir` (the layout
/// `opendexgrasp synth` writes).
pub fn write_scale_shard(
    dir: &std::path::Path,
    records: &[odg_synth::shard::GraspRecord],
) -> Result<(), crate::DataError> {
    let first = records.first().ok_or_else(|| crate::DataError::BadInput {
        path: dir.to_path_buf(),
        reason: "no records to write".into(),
    })?;
    let summary = odg_synth::shard::ObjectSummary {
        object_id: first.object_id.clone(),
        category: first.category.clone(),
        seed: first.seed,
        candidates: records.len(),
        passed_energy: records.len(),
        passed_depth: records.len(),
        passed_sim: records.len(),
        kept: records.len(),
        yield_fraction: 1.0,
        six_direction_success_rate: None,
        mean_penetration_depth_m: None,
        seconds: 0.0,
        no_grasp_reason: Some("fixture grasps (odg_data::fixtures), not synthesised".into()),
        stage_seconds: Default::default(),
        failures: Default::default(),
    };
    std::fs::create_dir_all(dir).map_err(crate::DataError::io(dir))?;
    odg_synth::shard::write_object(dir, records, &summary, || {}).map_err(|e| {
        crate::DataError::BadInput {
            path: dir.to_path_buf(),
            reason: e.to_string(),
        }
    })
}
