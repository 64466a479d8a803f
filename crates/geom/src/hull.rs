//! Convex hulls (parry's quickhull), returned as closed outward meshes.

use crate::error::GeomError;
use odg_core::Mesh;
use odg_core::math::Point3;
use parry3d_f64::math::Vector as PVec;

/// The convex hull of `points` as a closed, outward-wound mesh. `what` names the point set
/// in errors (fewer than 4 points, all coplanar, non-finite).
pub fn convex_hull(points: &[Point3], what: &str) -> Result<Mesh, GeomError> {
    if let Some(p) = points
        .iter()
        .find(|p| !p.coords.iter().all(|c| c.is_finite()))
    {
        return Err(GeomError::ConvexHull {
            what: what.into(),
            reason: format!("non-finite point {p:?}"),
        });
    }
    let pts: Vec<PVec> = points.iter().map(|p| PVec::new(p.x, p.y, p.z)).collect();
    let (v, f) =
        parry3d_f64::transformation::try_convex_hull(&pts).map_err(|e| GeomError::ConvexHull {
            what: what.into(),
            reason: format!("{e:?}"),
        })?;
    let mut mesh = Mesh {
        vertices: v.iter().map(|p| [p.x, p.y, p.z]).collect(),
        faces: f,
    };
    let diag = mesh.aabb().map_or(0.0, |(lo, hi)| (hi - lo).norm());
    if mesh.faces.len() < 4 || mesh.signed_volume().abs() <= 1e-12 * diag.powi(3) {
        return Err(GeomError::ConvexHull {
            what: what.into(),
            reason: format!(
                "{} points span no volume (coplanar or collinear)",
                points.len()
            ),
        });
    }
    if mesh.signed_volume() < 0.0 {
        mesh = crate::validate::flip_faces(&mesh);
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives::icosphere;
    use crate::validate::validate;

    #[test]
    fn hull_of_a_sphere_is_a_closed_outward_solid() {
        let s = icosphere(0.03, 2);
        let pts: Vec<Point3> = s.vertices.iter().map(|v| Point3::from(*v)).collect();
        let h = convex_hull(&pts, "sphere points").unwrap();
        let r = validate(&h);
        assert!(r.check_solid("hull").is_ok(), "{r:?}");
        assert!((h.signed_volume() - s.signed_volume()).abs() < 1e-9);
        let flat = [
            Point3::origin(),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(1.0, 1.0, 0.0),
        ];
        assert!(convex_hull(&flat, "flat").is_err());
        assert!(convex_hull(&flat[..2], "two").is_err());
    }
}
