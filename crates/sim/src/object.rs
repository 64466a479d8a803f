//! The simulated object: convex collision pieces plus mass properties from the mesh's solid.

use crate::config::ObjectConfig;
use crate::decompose::{self, ConvexPiece};
use crate::error::SimError;
use odg_core::Mesh;
use odg_core::math::{Mat3, Vec3};

/// Mass properties of a uniform solid, in the object frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassProperties {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Centre of mass in the object frame, metres.
    pub com_in_object: Vec3,
    /// Inertia tensor about the centre of mass, axes of the object frame, kg·m².
    pub inertia_about_com_kgm2: Mat3,
}

/// An object ready for a scene: its collision pieces and its mass properties.
#[derive(Clone, Debug)]
pub struct ObjectShape {
    /// Convex pieces (MuJoCo collides with each piece's convex hull).
    pub pieces: Vec<ConvexPiece>,
    /// Whether the mesh was found convex and simulated as one piece.
    pub is_single_convex_piece: bool,
    /// Solid volume of the mesh, m³.
    pub volume_m3: f64,
    /// Mass properties from the mesh's solid at [`ObjectConfig::mass_kg`].
    pub mass: MassProperties,
}

impl ObjectShape {
    /// Builds the collision pieces and mass properties of `mesh` (metres, object frame).
    ///
    /// Mass properties come from the mesh's closed solid (divergence theorem), so the mesh
    /// should be closed; an inward-wound mesh is accepted (its volume is negative and is
    /// flipped). A convex mesh becomes one piece; a non-convex one is cut by
    /// [`decompose::decompose_grid`].
    ///
    /// # Errors
    /// [`SimError::ObjectMesh`] when the mesh is empty, non-finite, or encloses (almost) no
    /// volume (an open surface or a flat mesh), or when decomposition yields no usable piece.
    pub fn try_from_mesh(mesh: &Mesh, config: &ObjectConfig) -> Result<Self, SimError> {
        let bad = |reason: String| SimError::ObjectMesh { reason };
        if mesh.faces.is_empty() || mesh.vertices.len() < 4 {
            return Err(bad(format!(
                "{} vertices and {} faces; a solid needs at least 4 vertices and 4 faces",
                mesh.vertices.len(),
                mesh.faces.len()
            )));
        }
        let mesh = Mesh::try_new(mesh.vertices.clone(), mesh.faces.clone())
            .map_err(|e| bad(e.to_string()))?;
        let (lo, hi) = mesh.aabb().expect("checked non-empty above");
        let diagonal_m = (hi - lo).norm();
        let (signed_volume, first_moment, second_moment) = volume_integrals(&mesh);
        let volume = signed_volume.abs();
        // A closed solid of this bounding box has a volume well above diag³·1e-6; an open
        // surface or a flat sheet does not.
        if !volume.is_finite() || volume <= 1e-6 * diagonal_m.powi(3) || diagonal_m < 1e-4 {
            return Err(bad(format!(
                "the mesh encloses a volume of {volume:.3e} m³ within a bounding box of diagonal {diagonal_m:.3e} m: \
                 it is open, flat or tiny; pass a closed triangle mesh in metres"
            )));
        }
        let sign = signed_volume.signum();
        let com = first_moment * sign / volume;
        let density = config.mass_kg / volume;
        // Second moment about the origin → about the COM, then inertia = tr(C) I − C.
        let c_origin = second_moment * sign;
        let c_com = c_origin - com * com.transpose() * volume;
        let inertia = (Mat3::identity() * c_com.trace() - c_com) * density;
        let mass = MassProperties {
            mass_kg: config.mass_kg,
            com_in_object: com,
            inertia_about_com_kgm2: inertia,
        };

        let tol = config.decomposition.convex_tolerance_m;
        let (pieces, single) = if decompose::max_concavity_m(&mesh, tol) <= tol {
            (
                vec![ConvexPiece {
                    points: mesh.vertices.iter().map(|v| Vec3::from(*v)).collect(),
                }],
                true,
            )
        } else {
            (
                decompose::decompose_grid(&mesh, &config.decomposition),
                false,
            )
        };
        if pieces.is_empty() {
            return Err(bad(
                "convex decomposition produced no piece thicker than the minimum".into(),
            ));
        }
        Ok(ObjectShape {
            pieces,
            is_single_convex_piece: single,
            volume_m3: volume,
            mass,
        })
    }
}

/// `(signed volume, first moment ∫x dV, second moment ∫x xᵀ dV)` of a closed mesh, by
/// summing signed tetrahedra from the origin.
fn volume_integrals(mesh: &Mesh) -> (f64, Vec3, Mat3) {
    let s = Mat3::new(2.0, 1.0, 1.0, 1.0, 2.0, 1.0, 1.0, 1.0, 2.0);
    let mut v = 0.0;
    let mut m1 = Vec3::zeros();
    let mut m2 = Mat3::zeros();
    for f in 0..mesh.faces.len() {
        let [a, b, c] = mesh.triangle(f);
        let a_mat = Mat3::from_columns(&[a.coords, b.coords, c.coords]);
        let det = a_mat.determinant();
        v += det / 6.0;
        m1 += (a.coords + b.coords + c.coords) * det / 24.0;
        m2 += a_mat * s * a_mat.transpose() * (det / 120.0);
    }
    (v, m1, m2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::demo::cylinder_mesh;
    use approx::assert_relative_eq;

    #[test]
    fn cylinder_mass_properties_match_the_closed_form() {
        let (r, h) = (0.03, 0.12);
        let mesh = cylinder_mesh(r, h, 256);
        let shape = ObjectShape::try_from_mesh(&mesh, &ObjectConfig::default()).unwrap();
        assert!(shape.is_single_convex_piece);
        assert_relative_eq!(
            shape.volume_m3,
            std::f64::consts::PI * r * r * h,
            max_relative = 1e-3
        );
        assert_relative_eq!(shape.mass.com_in_object.norm(), 0.0, epsilon = 1e-9);
        let m = 0.1;
        let i = shape.mass.inertia_about_com_kgm2;
        assert_relative_eq!(i[(2, 2)], 0.5 * m * r * r, max_relative = 2e-3);
        assert_relative_eq!(
            i[(0, 0)],
            m * (3.0 * r * r + h * h) / 12.0,
            max_relative = 2e-3
        );
        assert_relative_eq!(i[(0, 1)], 0.0, epsilon = 1e-9);
    }

    #[test]
    fn flat_and_tiny_meshes_are_rejected_with_a_reason() {
        let flat = Mesh::try_new(
            vec![
                [0.0, 0.0, 0.0],
                [0.1, 0.0, 0.0],
                [0.0, 0.1, 0.0],
                [0.1, 0.1, 0.0],
            ],
            vec![[0, 1, 2], [1, 3, 2], [0, 2, 1], [1, 2, 3]],
        )
        .unwrap();
        let e = ObjectShape::try_from_mesh(&flat, &ObjectConfig::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("open, flat or tiny"), "{e}");
        let e = ObjectShape::try_from_mesh(&Mesh::default(), &ObjectConfig::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("0 vertices"), "{e}");
    }
}
