//! Scalar and pose aliases, chosen once. All lengths in metres, angles in radians.

use serde::{Deserialize, Serialize};

/// The scalar used for geometry, kinematics and simulation.
pub type Real = f64;
/// A 3-vector (metres unless the name says otherwise).
pub type Vec3 = nalgebra::Vector3<Real>;
/// A point in 3-D space (metres).
pub type Point3 = nalgebra::Point3<Real>;
/// A 3×3 matrix (rotation matrices are orthonormal with determinant +1).
pub type Mat3 = nalgebra::Matrix3<Real>;
/// A rigid transform. `Iso3` values are named `<to>_from_<from>`.
pub type Iso3 = nalgebra::Isometry3<Real>;
/// A unit quaternion (nalgebra stores it as `xyzw` internally; use [`QuatWxyz`] at edges).
pub type UnitQuat = nalgebra::UnitQuaternion<Real>;

/// A quaternion stored scalar-first `[w, x, y, z]`, as MuJoCo and DexGraspBench store it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct QuatWxyz(pub [Real; 4]);

impl QuatWxyz {
    /// Converts to a unit quaternion, normalising. Returns `None` for a zero or non-finite input.
    pub fn to_unit(self) -> Option<UnitQuat> {
        let [w, x, y, z] = self.0;
        let q = nalgebra::Quaternion::new(w, x, y, z);
        let n = q.norm();
        if !n.is_finite() || n < 1e-12 {
            return None;
        }
        Some(UnitQuat::from_quaternion(q))
    }

    /// Stores a unit quaternion scalar-first.
    pub fn from_unit(q: &UnitQuat) -> Self {
        QuatWxyz([q.w, q.i, q.j, q.k])
    }
}

/// Builds an isometry from a translation and a rotation matrix (assumed orthonormal).
pub fn iso_from_parts(translation: Vec3, rotation: Mat3) -> Iso3 {
    let rot = nalgebra::Rotation3::from_matrix_unchecked(rotation);
    Iso3::from_parts(translation.into(), UnitQuat::from_rotation_matrix(&rot))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn wxyz_round_trip_keeps_scalar_first() {
        let q = UnitQuat::from_euler_angles(0.3, -0.2, 1.1);
        let stored = QuatWxyz::from_unit(&q);
        assert_relative_eq!(stored.0[0], q.w, epsilon = 1e-15);
        let back = stored.to_unit().unwrap();
        assert_relative_eq!(back.angle_to(&q), 0.0, epsilon = 1e-12);
    }

    #[test]
    fn zero_quaternion_is_rejected() {
        assert!(QuatWxyz([0.0; 4]).to_unit().is_none());
        assert!(QuatWxyz([f64::NAN, 0.0, 0.0, 1.0]).to_unit().is_none());
    }
}
