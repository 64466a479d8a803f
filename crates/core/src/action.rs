//! The 31-D grasp action `a = [translation 3, rot6d 6, joints 22]` (paper, Sec. 4).
//!
//! `translation_m` and `rot6d` place the hand's root frame in the object frame
//! (`object_from_hand_root`); `joints_rad` are the 22 finger joints in MJCF order.

use crate::error::CoreError;
use crate::math::{Iso3, Mat3, Real, Vec3, iso_from_parts};
use crate::rotation::Rot6d;
use serde::{Deserialize, Serialize};

/// Number of finger joints in `q` (Shadow Hand without WRJ1/WRJ0).
pub const NUM_FINGER_JOINTS: usize = 22;
/// Length of the action vector.
pub const ACTION_DIM: usize = 3 + 6 + NUM_FINGER_JOINTS;

/// A grasp: hand root pose in the object frame plus finger joint angles.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GraspAction {
    /// Position of the hand root frame in the object frame, metres.
    pub translation_m: [Real; 3],
    /// Orientation of the hand root frame in the object frame, 6D form.
    pub rot6d: Rot6d,
    /// Finger joint angles in MJCF order, radians.
    #[serde(with = "joints_serde")]
    pub joints_rad: [Real; NUM_FINGER_JOINTS],
}

mod joints_serde {
    use super::NUM_FINGER_JOINTS;
    use serde::{Deserialize, Deserializer, Serialize, Serializer, de::Error};
    pub fn serialize<S: Serializer>(v: &[f64; NUM_FINGER_JOINTS], s: S) -> Result<S::Ok, S::Error> {
        v.as_slice().serialize(s)
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(
        d: D,
    ) -> Result<[f64; NUM_FINGER_JOINTS], D::Error> {
        let v = Vec::<f64>::deserialize(d)?;
        v.try_into().map_err(|v: Vec<f64>| {
            D::Error::custom(format!(
                "expected {NUM_FINGER_JOINTS} joints, got {}",
                v.len()
            ))
        })
    }
}

impl GraspAction {
    /// Builds an action from a root pose and joint angles.
    pub fn from_pose(object_from_hand_root: &Iso3, joints_rad: [Real; NUM_FINGER_JOINTS]) -> Self {
        let t = object_from_hand_root.translation.vector;
        let r = *object_from_hand_root.rotation.to_rotation_matrix().matrix();
        GraspAction {
            translation_m: [t.x, t.y, t.z],
            rot6d: Rot6d::from_matrix(&r),
            joints_rad,
        }
    }

    /// Parses the flat 31-vector `[t 3, r6d 6, q 22]`, rejecting wrong lengths, NaN and a
    /// degenerate rotation. `what` names the source in errors (a file and index, say).
    pub fn try_from_slice(values: &[Real], what: &str) -> Result<Self, CoreError> {
        if values.len() != ACTION_DIM {
            return Err(CoreError::WrongLength {
                what: what.into(),
                expected: ACTION_DIM,
                got: values.len(),
            });
        }
        for (index, v) in values.iter().enumerate() {
            if !v.is_finite() {
                return Err(CoreError::NotFinite {
                    what: what.into(),
                    index,
                    value: *v,
                });
            }
        }
        let mut a = GraspAction {
            translation_m: [values[0], values[1], values[2]],
            rot6d: Rot6d([
                values[3], values[4], values[5], values[6], values[7], values[8],
            ]),
            joints_rad: [0.0; NUM_FINGER_JOINTS],
        };
        a.joints_rad.copy_from_slice(&values[9..]);
        a.rot6d.try_to_matrix()?;
        Ok(a)
    }

    /// The flat 31-vector `[t 3, r6d 6, q 22]`.
    pub fn to_vec(&self) -> Vec<Real> {
        let mut v = Vec::with_capacity(ACTION_DIM);
        v.extend_from_slice(&self.translation_m);
        v.extend_from_slice(&self.rot6d.0);
        v.extend_from_slice(&self.joints_rad);
        v
    }

    /// Rotation matrix of the root frame (Gram–Schmidt of the 6D columns).
    pub fn try_rotation(&self) -> Result<Mat3, CoreError> {
        self.rot6d.try_to_matrix()
    }

    /// `object_from_hand_root` as an isometry.
    pub fn try_root_pose(&self) -> Result<Iso3, CoreError> {
        let r = self.try_rotation()?;
        Ok(iso_from_parts(Vec3::from(self.translation_m), r))
    }

    /// The same action with its 6D rotation re-orthonormalised (canonical form).
    pub fn try_canonical(&self) -> Result<Self, CoreError> {
        let r = self.try_rotation()?;
        Ok(GraspAction {
            rot6d: Rot6d::from_matrix(&r),
            ..*self
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn flat_round_trip() {
        let mut v: Vec<f64> = (0..ACTION_DIM).map(|i| i as f64 * 0.01).collect();
        v[3..9].copy_from_slice(&[1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
        let a = GraspAction::try_from_slice(&v, "test").unwrap();
        assert_eq!(a.to_vec(), v);
    }

    #[test]
    fn wrong_length_and_nan_are_named() {
        let e = GraspAction::try_from_slice(&[0.0; 30], "grasp 3").unwrap_err();
        assert!(
            e.to_string().contains("grasp 3") && e.to_string().contains("31"),
            "{e}"
        );
        let mut v = vec![0.0; ACTION_DIM];
        v[3] = 1.0;
        v[7] = 1.0;
        v[12] = f64::NAN;
        let e = GraspAction::try_from_slice(&v, "g").unwrap_err();
        assert!(matches!(e, CoreError::NotFinite { index: 12, .. }), "{e}");
    }

    #[test]
    fn pose_round_trip() {
        let pose = Iso3::new(Vec3::new(0.1, -0.2, 0.3), Vec3::new(0.3, 0.5, -0.7));
        let a = GraspAction::from_pose(&pose, [0.1; NUM_FINGER_JOINTS]);
        let back = a.try_root_pose().unwrap();
        assert_relative_eq!(
            back.to_homogeneous(),
            pose.to_homogeneous(),
            epsilon = 1e-12
        );
    }

    #[test]
    fn json_uses_flat_joint_list() {
        let a = GraspAction::from_pose(&Iso3::identity(), [0.0; NUM_FINGER_JOINTS]);
        let s = serde_json::to_string(&a).unwrap();
        let back: GraspAction = serde_json::from_str(&s).unwrap();
        assert_eq!(a, back);
        let bad = s.replace("[0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0]", "[0.0]");
        assert!(serde_json::from_str::<GraspAction>(&bad).is_err());
    }
}
