//! The continuous 6D rotation representation (Zhou et al., CVPR 2019).
//!
//! Layout: `[c0x, c0y, c0z, c1x, c1y, c1z]`, the first two **columns** of the rotation matrix.
//! Decoding orthonormalises by Gram–Schmidt: `b0 = c0/|c0|`, `b1 = normalize(c1 − (b0·c1) b0)`,
//! `b2 = b0 × b1`.

use crate::error::CoreError;
use crate::math::{Mat3, Real, Vec3};
use serde::{Deserialize, Serialize};

/// A rotation in 6D form: the first two columns of `R`, column after column.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Rot6d(pub [Real; 6]);

impl Rot6d {
    /// The identity rotation.
    pub const IDENTITY: Rot6d = Rot6d([1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);

    /// Takes the first two columns of a rotation matrix.
    pub fn from_matrix(r: &Mat3) -> Self {
        Rot6d([
            r[(0, 0)],
            r[(1, 0)],
            r[(2, 0)],
            r[(0, 1)],
            r[(1, 1)],
            r[(2, 1)],
        ])
    }

    /// The two raw (not yet orthonormalised) columns.
    pub fn columns(&self) -> (Vec3, Vec3) {
        let a = self.0;
        (Vec3::new(a[0], a[1], a[2]), Vec3::new(a[3], a[4], a[5]))
    }

    /// Decodes to a rotation matrix by Gram–Schmidt.
    ///
    /// Fails with [`CoreError::DegenerateRotation`] when a column is (near) zero or the two are
    /// (near) parallel, and [`CoreError::NotFinite`] on NaN.
    pub fn try_to_matrix(&self) -> Result<Mat3, CoreError> {
        for (index, v) in self.0.iter().enumerate() {
            if !v.is_finite() {
                return Err(CoreError::NotFinite {
                    what: "rot6d".into(),
                    index,
                    value: *v,
                });
            }
        }
        let (c0, c1) = self.columns();
        let n0 = c0.norm();
        if n0 < 1e-9 {
            return Err(CoreError::DegenerateRotation);
        }
        let b0 = c0 / n0;
        let u1 = c1 - b0 * b0.dot(&c1);
        let n1 = u1.norm();
        if n1 < 1e-9 {
            return Err(CoreError::DegenerateRotation);
        }
        let b1 = u1 / n1;
        let b2 = b0.cross(&b1);
        Ok(Mat3::from_columns(&[b0, b1, b2]))
    }

    /// Jacobian of the decoded matrix's columns with respect to the 6 raw numbers.
    ///
    /// Returns `d[k]` = ∂R/∂a_k for k in 0..6 (each a 3×3 matrix). Used for analytic gradients
    /// of link points with respect to the action.
    pub fn try_matrix_jacobian(&self) -> Result<[Mat3; 6], CoreError> {
        self.try_to_matrix()?;
        let (c0, c1) = self.columns();
        let n0 = c0.norm();
        let b0 = c0 / n0;
        // ∂b0/∂c0 = (I − b0 b0ᵀ)/n0
        let db0_dc0 = (Mat3::identity() - b0 * b0.transpose()) / n0;
        let d = b0.dot(&c1);
        let u1 = c1 - b0 * d;
        let n1 = u1.norm();
        let b1 = u1 / n1;
        let p1 = (Mat3::identity() - b1 * b1.transpose()) / n1;
        // u1 = c1 − b0 (b0·c1): ∂u1/∂b0 = −(b0·c1) I − b0 c1ᵀ ; ∂u1/∂c1 = I − b0 b0ᵀ
        let du1_db0 = -Mat3::identity() * d - b0 * c1.transpose();
        let du1_dc0 = du1_db0 * db0_dc0;
        let du1_dc1 = Mat3::identity() - b0 * b0.transpose();
        let db1_dc0 = p1 * du1_dc0;
        let db1_dc1 = p1 * du1_dc1;
        let mut out = [Mat3::zeros(); 6];
        for k in 0..3 {
            // derivative wrt c0[k]
            let db0 = db0_dc0.column(k).into_owned();
            let db1 = db1_dc0.column(k).into_owned();
            let db2 = db0.cross(&b1) + b0.cross(&db1);
            out[k] = Mat3::from_columns(&[db0, db1, db2]);
            // derivative wrt c1[k]
            let db1 = db1_dc1.column(k).into_owned();
            let db2 = b0.cross(&db1);
            out[3 + k] = Mat3::from_columns(&[Vec3::zeros(), db1, db2]);
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::Rotation3;

    #[test]
    fn round_trip_of_a_rotation_matrix() {
        let r = *Rotation3::from_euler_angles(0.4, -1.2, 2.5).matrix();
        let back = Rot6d::from_matrix(&r).try_to_matrix().unwrap();
        assert_relative_eq!(back, r, epsilon = 1e-12);
    }

    #[test]
    fn gram_schmidt_orthonormalises_raw_columns() {
        let r = Rot6d([2.0, 0.1, 0.0, 0.5, 3.0, 0.2])
            .try_to_matrix()
            .unwrap();
        assert_relative_eq!(r.transpose() * r, Mat3::identity(), epsilon = 1e-12);
        assert_relative_eq!(r.determinant(), 1.0, epsilon = 1e-12);
        // The first column keeps the direction of the first raw column.
        assert_relative_eq!(
            r.column(0).into_owned(),
            Vec3::new(2.0, 0.1, 0.0).normalize(),
            epsilon = 1e-12
        );
    }

    #[test]
    fn parallel_columns_are_rejected() {
        assert!(matches!(
            Rot6d([1.0, 0.0, 0.0, 2.0, 0.0, 0.0]).try_to_matrix(),
            Err(CoreError::DegenerateRotation)
        ));
        assert!(matches!(
            Rot6d([f64::NAN, 0.0, 0.0, 0.0, 1.0, 0.0]).try_to_matrix(),
            Err(CoreError::NotFinite { .. })
        ));
    }

    #[test]
    fn matrix_jacobian_matches_finite_differences() {
        let a = Rot6d([0.9, 0.3, -0.2, -0.1, 1.1, 0.4]);
        let jac = a.try_matrix_jacobian().unwrap();
        let h = 1e-6;
        for k in 0..6 {
            let mut p = a;
            p.0[k] += h;
            let mut m = a;
            m.0[k] -= h;
            let fd = (p.try_to_matrix().unwrap() - m.try_to_matrix().unwrap()) / (2.0 * h);
            assert_relative_eq!(jac[k], fd, epsilon = 1e-6);
        }
    }
}
