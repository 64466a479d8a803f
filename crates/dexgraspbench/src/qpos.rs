//! The 29-number DexGraspBench hand qpos and its mapping to and from this project's 31-D
//! [`GraspAction`].
//!
//! qpos layout: `[0..3]` position (m) and `[3..7]` `wxyz` quaternion of the hand's root frame
//! (the `<worldbody>` of the Menagerie `right_hand.xml`) in MuJoCo's world; `[7..29]` the finger
//! joints in [`DGB_JOINT_ORDER`] (radians). DexGraspBench places the object at `obj_pose` in
//! the same world, so the action's `object_from_hand_root` is
//! `inverse(world_from_object) * world_from_hand_root` (the identity object pose of the example
//! data makes the two frames coincide). The action's joints are in the hand MJCF's joint order.

use crate::error::DgbError;
use nalgebra::{Quaternion, Translation3, UnitQuaternion};
use odg_core::math::{Iso3, Mat3, Vec3};
use odg_core::{GraspAction, NUM_FINGER_JOINTS, Rot6d};

/// Length of a DexGraspBench hand qpos.
pub const QPOS_DIM: usize = 7 + NUM_FINGER_JOINTS;

/// The finger-joint order of DexGraspBench's Shadow Hand qpos `[7..29]` (names without the
/// `rh_` prefix).
pub const DGB_JOINT_ORDER: [&str; NUM_FINGER_JOINTS] = [
    "FFJ4", "FFJ3", "FFJ2", "FFJ1", "MFJ4", "MFJ3", "MFJ2", "MFJ1", "RFJ4", "RFJ3", "RFJ2", "RFJ1",
    "LFJ5", "LFJ4", "LFJ3", "LFJ2", "LFJ1", "THJ5", "THJ4", "THJ3", "THJ2", "THJ1",
];

/// Maps between the qpos joint order and a hand model's MJCF joint order.
#[derive(Clone, Debug, PartialEq)]
pub struct QposMapping {
    /// `qpos_index_of_mjcf_joint[i]` = index into `qpos[7..]` of the hand's `i`-th MJCF joint.
    qpos_index_of_mjcf_joint: [usize; NUM_FINGER_JOINTS],
    /// The hand's finger-joint names in MJCF order (as given).
    mjcf_joint_names: Vec<String>,
    /// Pose of the action's root frame (the hand model's root link) in the frame the qpos root
    /// pose places (the MJCF `<worldbody>`); identity when built from names only.
    handworld_from_root: Iso3,
}

impl QposMapping {
    /// Builds the mapping from the hand's 22 finger-joint names in MJCF order. Each name must
    /// end with one of [`DGB_JOINT_ORDER`] after removing `prefix` (`"rh_"` for the Menagerie
    /// hand), each exactly once.
    pub fn try_from_mjcf_joint_names(
        names: &[String],
        prefix: &str,
        what: &str,
    ) -> Result<Self, DgbError> {
        let bad = |reason: String| DgbError::Hand {
            path: what.into(),
            reason,
        };
        if names.len() != NUM_FINGER_JOINTS {
            return Err(bad(format!(
                "expected {NUM_FINGER_JOINTS} finger joints, found {}: {names:?}",
                names.len()
            )));
        }
        let mut idx = [usize::MAX; NUM_FINGER_JOINTS];
        let mut used = [false; NUM_FINGER_JOINTS];
        for (i, n) in names.iter().enumerate() {
            let short = n
                .strip_prefix(prefix)
                .ok_or_else(|| bad(format!("joint {n:?} lacks the prefix {prefix:?}")))?;
            let k = DGB_JOINT_ORDER
                .iter()
                .position(|d| *d == short)
                .ok_or_else(|| {
                    bad(format!(
                        "joint {n:?} is not one of DexGraspBench's {DGB_JOINT_ORDER:?}"
                    ))
                })?;
            if used[k] {
                return Err(bad(format!("joint {short:?} appears twice")));
            }
            used[k] = true;
            idx[i] = k;
        }
        Ok(QposMapping {
            qpos_index_of_mjcf_joint: idx,
            mjcf_joint_names: names.to_vec(),
            handworld_from_root: Iso3::identity(),
        })
    }

    /// The mapping for a hand loaded by `odg-hand` (e.g.
    /// `HandModel::try_load_menagerie_shadow`): joints by name (`prefix` stripped), and the
    /// action's root = the model's root link (`rh_palm`, 3.4 cm above the Menagerie file's
    /// `<worldbody>` origin that DexGraspBench's qpos places), so that `odg-hand`'s forward
    /// kinematics of the action put every link where MuJoCo puts it for the qpos.
    pub fn try_from_hand(hand: &odg_hand::HandModel, prefix: &str) -> Result<Self, DgbError> {
        let what = hand.source_path().display().to_string();
        let mut m = Self::try_from_mjcf_joint_names(hand.joint_names(), prefix, &what)?;
        m.handworld_from_root = hand.world_from_root_at_qpos0();
        Ok(m)
    }

    /// The hand's finger-joint names in MJCF order.
    pub fn mjcf_joint_names(&self) -> &[String] {
        &self.mjcf_joint_names
    }

    /// qpos (world frame) → action (object frame, joints in MJCF order).
    /// `obj_pose` is `[x, y, z, qw, qx, qy, qz]`; quaternions need not be normalised.
    pub fn qpos_to_action(&self, qpos: &[f64; QPOS_DIM], obj_pose: &[f64; 7]) -> GraspAction {
        let world_from_root = iso_from_xyz_wxyz(&qpos[0..7]);
        let world_from_object = iso_from_xyz_wxyz(&obj_pose[..]);
        let object_from_root =
            world_from_object.inverse() * world_from_root * self.handworld_from_root;
        let mut joints = [0.0; NUM_FINGER_JOINTS];
        for (i, j) in joints.iter_mut().enumerate() {
            *j = qpos[7 + self.qpos_index_of_mjcf_joint[i]];
        }
        let t = object_from_root.translation.vector;
        let r: Mat3 = *object_from_root.rotation.to_rotation_matrix().matrix();
        GraspAction {
            translation_m: [t.x, t.y, t.z],
            rot6d: Rot6d::from_matrix(&r),
            joints_rad: joints,
        }
    }

    /// action (object frame) → qpos (world frame). The quaternion is unit with `w ≥ 0`.
    pub fn try_action_to_qpos(
        &self,
        action: &GraspAction,
        obj_pose: &[f64; 7],
    ) -> Result<[f64; QPOS_DIM], odg_core::CoreError> {
        let object_from_root = action.try_root_pose()?;
        let world_from_root = iso_from_xyz_wxyz(&obj_pose[..])
            * object_from_root
            * self.handworld_from_root.inverse();
        let mut q = [0.0; QPOS_DIM];
        q[0..7].copy_from_slice(&xyz_wxyz_from_iso(&world_from_root));
        for i in 0..NUM_FINGER_JOINTS {
            q[7 + self.qpos_index_of_mjcf_joint[i]] = action.joints_rad[i];
        }
        Ok(q)
    }
}

/// `[x, y, z, qw, qx, qy, qz]` (quaternion normalised here) → isometry.
pub fn iso_from_xyz_wxyz(p: &[f64]) -> Iso3 {
    let q = UnitQuaternion::from_quaternion(Quaternion::new(p[3], p[4], p[5], p[6]));
    Iso3::from_parts(Translation3::new(p[0], p[1], p[2]), q)
}

/// isometry → `[x, y, z, qw, qx, qy, qz]` with `qw ≥ 0`.
pub fn xyz_wxyz_from_iso(iso: &Iso3) -> [f64; 7] {
    let t: Vec3 = iso.translation.vector;
    let mut q = *iso.rotation.quaternion();
    if q.w < 0.0 {
        q = -q;
    }
    [t.x, t.y, t.z, q.w, q.i, q.j, q.k]
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn names_shuffled() -> Vec<String> {
        // A hand whose MJCF lists the thumb first (a different order than the qpos).
        let mut v: Vec<String> = DGB_JOINT_ORDER.iter().map(|n| format!("rh_{n}")).collect();
        v.rotate_left(17);
        v
    }

    #[test]
    fn qpos_action_round_trip_with_a_reordered_hand_and_object_pose() {
        let m = QposMapping::try_from_mjcf_joint_names(&names_shuffled(), "rh_", "test").unwrap();
        let mut q = [0.0; QPOS_DIM];
        let qr = UnitQuaternion::from_euler_angles(0.3, -0.7, 1.9);
        q[0..3].copy_from_slice(&[0.05, -0.1, 0.2]);
        q[3..7].copy_from_slice(&[qr.w, qr.i, qr.j, qr.k]);
        for i in 0..NUM_FINGER_JOINTS {
            q[7 + i] = 0.01 * i as f64;
        }
        let obj = xyz_wxyz_from_iso(&Iso3::new(
            Vec3::new(0.1, 0.2, 0.3),
            Vec3::new(0.2, 0.1, -0.4),
        ));
        let a = m.qpos_to_action(&q, &obj);
        // The first MJCF joint is THJ5 = qpos[7 + 17].
        assert_relative_eq!(a.joints_rad[0], q[7 + 17], epsilon = 0.0);
        let back = m.try_action_to_qpos(&a, &obj).unwrap();
        for i in 0..QPOS_DIM {
            assert_relative_eq!(back[i], q[i], epsilon = 1e-12);
        }
    }

    #[test]
    fn identity_object_pose_keeps_the_root_pose() {
        let names: Vec<String> = DGB_JOINT_ORDER.iter().map(|n| format!("rh_{n}")).collect();
        let m = QposMapping::try_from_mjcf_joint_names(&names, "rh_", "t").unwrap();
        let mut q = [0.2; QPOS_DIM];
        q[3..7].copy_from_slice(&[0.0, 0.0, 0.0, 1.0]); // 180° about z
        let a = m.qpos_to_action(&q, &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
        assert_eq!(a.translation_m, [0.2, 0.2, 0.2]);
        let r = a.try_rotation().unwrap();
        assert_relative_eq!(
            r,
            Mat3::new(-1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0),
            epsilon = 1e-12
        );
    }

    #[test]
    fn wrong_joint_names_are_named() {
        let mut names: Vec<String> = DGB_JOINT_ORDER.iter().map(|n| format!("rh_{n}")).collect();
        names[3] = "rh_WRJ1".into();
        let e = QposMapping::try_from_mjcf_joint_names(&names, "rh_", "hand.xml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("rh_WRJ1") && e.contains("hand.xml"), "{e}");
        names[3] = "rh_FFJ4".into();
        let e = QposMapping::try_from_mjcf_joint_names(&names, "rh_", "h")
            .unwrap_err()
            .to_string();
        assert!(e.contains("twice"), "{e}");
        let e = QposMapping::try_from_mjcf_joint_names(&names[..21], "rh_", "h")
            .unwrap_err()
            .to_string();
        assert!(e.contains("expected 22"), "{e}");
    }
}
