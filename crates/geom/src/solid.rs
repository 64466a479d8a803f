//! Solids and point queries on meshes.
//!
//! - [`Solid`] (built by [`try_solid`]): a watertight, consistently wound, outward mesh.
//!   Inside tests, **signed distance (negative inside, positive outside, metres)**, closest
//!   point and outward normal, one point or many in parallel (rayon; results do not depend
//!   on the thread count).
//!
//! How: distances and closest points come from parry's `TriMesh` BVH. Inside-ness is the
//! winding number of the vertical line above the point (the same exact column-crossing rule,
//! with simulation of simplicity, that [`crate::voxel`] uses, over a 2-D grid of triangle
//! bins), so depth, contacts and volumes share one definition of "inside". parry's own
//! oriented test (angle-weighted pseudo-normals) was tried first and measured against it: on
//! the YCB MasterChefCan scan it called a point 1.6 mm inside the surface "outside" (the
//! generalised winding number of that point is 1.000), so it is not used for the sign.
//! - [`MeshQuery`]: unsigned closest point on any triangle mesh (open surfaces too).
//!
//! parry uses glamx vectors; conversion happens only inside this module.

use crate::column_index::ColumnIndex;
use crate::error::GeomError;
use crate::validate::{MeshReport, validate};
use odg_core::Mesh;
use odg_core::math::{Point3, Vec3};
use parry3d_f64::math::Vector as PVec;
use parry3d_f64::query::PointQueryWithLocation;
use parry3d_f64::shape::TriMesh;
use rayon::prelude::*;

fn to_parry(p: &Point3) -> PVec {
    PVec::new(p.x, p.y, p.z)
}
fn from_parry(v: PVec) -> Point3 {
    Point3::new(v.x, v.y, v.z)
}

/// The answer to a point query against a surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    /// The closest point on the surface (same frame as the query, metres).
    pub closest_point: Point3,
    /// Signed distance to the surface, metres: negative inside the solid, positive outside,
    /// zero on the surface. For [`MeshQuery`] (no inside) it is the unsigned distance.
    pub signed_distance_m: f64,
    /// Unit outward normal of the surface at `closest_point`: the direction of steepest
    /// increase of the signed distance ((p − c)/|p − c| outside, (c − p)/|c − p| inside),
    /// or the face normal when the query point lies on the surface.
    pub outward_normal: Vec3,
    /// Index of the face the closest point lies on.
    pub face: u32,
}

impl SurfacePoint {
    /// Whether the query point was inside (strictly negative signed distance).
    pub fn is_inside(&self) -> bool {
        self.signed_distance_m < 0.0
    }
}

fn build_trimesh(mesh: &Mesh, what: &str) -> Result<TriMesh, GeomError> {
    let vertices: Vec<PVec> = mesh
        .vertices
        .iter()
        .map(|v| PVec::new(v[0], v[1], v[2]))
        .collect();
    TriMesh::new(vertices, mesh.faces.clone()).map_err(|e| GeomError::Topology {
        what: what.into(),
        reason: e.to_string(),
    })
}

/// A closed, outward-wound triangle mesh with inside tests and signed distances.
#[derive(Clone)]
pub struct Solid {
    name: String,
    mesh: Mesh,
    report: MeshReport,
    trimesh: TriMesh,
    columns: ColumnIndex,
}

impl std::fmt::Debug for Solid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Solid")
            .field("name", &self.name)
            .field("report", &self.report)
            .finish_non_exhaustive()
    }
}

/// Builds a [`Solid`] from `mesh`, refusing what is not one.
///
/// `name` labels the mesh in errors (a file path, an object id). Checks, in order: faces
/// present and vertices finite, every edge shared by exactly two faces
/// ([`GeomError::NotWatertight`], with counts and example edges), consistent winding,
/// outward orientation (signed volume > 0). Degenerate faces and pinched vertices are
/// tolerated (see [`MeshReport::check_solid`]). A triangle soup (STL) must be welded first:
/// the loaders merge identical corners; [`crate::validate::weld_vertices`] merges near ones.
pub fn try_solid(mesh: &Mesh, name: &str) -> Result<Solid, GeomError> {
    if mesh.faces.is_empty() {
        return Err(GeomError::NoFaces { what: name.into() });
    }
    if let Some((index, v)) = mesh
        .vertices
        .iter()
        .enumerate()
        .find(|(_, v)| v.iter().any(|c| !c.is_finite()))
    {
        return Err(GeomError::NonFiniteVertex {
            what: name.into(),
            index,
            value: *v,
        });
    }
    let n = mesh.vertices.len();
    if let Some((face, f)) = mesh
        .faces
        .iter()
        .enumerate()
        .find(|(_, f)| f.iter().any(|&k| k as usize >= n))
    {
        let index = *f.iter().find(|&&k| k as usize >= n).unwrap() as i64;
        return Err(GeomError::IndexOutOfRange {
            what: name.into(),
            face,
            index,
            num_vertices: n,
        });
    }
    let report = validate(mesh);
    report.check_solid(name)?;
    let trimesh = build_trimesh(mesh, name)?;
    Ok(Solid {
        name: name.into(),
        mesh: mesh.clone(),
        report,
        trimesh,
        columns: ColumnIndex::new(mesh),
    })
}

impl Solid {
    /// The label given to [`try_solid`].
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The mesh (as given).
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }
    /// The validation report computed when the solid was built.
    pub fn report(&self) -> &MeshReport {
        &self.report
    }
    /// Enclosed volume, m³.
    pub fn volume_m3(&self) -> f64 {
        self.report.signed_volume_m3
    }

    /// Closest point, signed distance (negative inside) and outward normal for `point`
    /// (metres, in the mesh's frame).
    pub fn query(&self, point: &Point3) -> SurfacePoint {
        let (proj, (face, _)) = self
            .trimesh
            .project_local_point_and_get_location(to_parry(point), false);
        self.signed(point, from_parry(proj.point), face)
    }

    fn signed(&self, point: &Point3, closest: Point3, face: u32) -> SurfacePoint {
        let d = (point - closest).norm();
        let inside = d > 0.0 && self.contains(point);
        let outward_normal = if d > 1e-12 {
            if inside {
                (closest - point) / d
            } else {
                (point - closest) / d
            }
        } else {
            self.mesh.face_normal(face as usize)
        };
        SurfacePoint {
            closest_point: closest,
            signed_distance_m: if inside { -d } else { d },
            outward_normal,
            face,
        }
    }

    /// Like [`Solid::query`], but only when the surface is within `max_distance_m` of the point
    /// (`None` otherwise, found faster: the BVH prunes everything farther). A point inside the
    /// solid deeper than `max_distance_m` also gives `None`.
    pub fn query_within(&self, point: &Point3, max_distance_m: f64) -> Option<SurfacePoint> {
        let (proj, (face, _)) = self
            .trimesh
            .project_local_point_and_get_location_with_max_dist(
                to_parry(point),
                false,
                max_distance_m,
            )?;
        let closest = from_parry(proj.point);
        if (point - closest).norm() > max_distance_m {
            return None;
        }
        Some(self.signed(point, closest, face))
    }

    /// [`Solid::query`] for many points, in parallel; output in input order.
    pub fn query_many(&self, points: &[Point3]) -> Vec<SurfacePoint> {
        points.par_iter().map(|p| self.query(p)).collect()
    }

    /// Signed distance of `point` to the surface, metres (negative inside).
    pub fn signed_distance_m(&self, point: &Point3) -> f64 {
        self.query(point).signed_distance_m
    }

    /// Signed distances of many points, in parallel, input order.
    pub fn signed_distances_m(&self, points: &[Point3]) -> Vec<f64> {
        points
            .par_iter()
            .map(|p| self.signed_distance_m(p))
            .collect()
    }

    /// Whether `point` is inside: the winding number of the surface around it is positive
    /// (exact crossing count along the vertical line above the point; a point exactly on an
    /// upward-facing part of the surface counts as inside, on a downward-facing part as
    /// outside).
    pub fn contains(&self, point: &Point3) -> bool {
        self.columns.winding_number(&self.mesh, point) > 0
    }

    /// Distance from `point` to the surface, metres, ignoring inside/outside.
    pub fn unsigned_distance_m(&self, point: &Point3) -> f64 {
        let (proj, _) = self
            .trimesh
            .project_local_point_and_get_location(to_parry(point), false);
        (point - from_parry(proj.point)).norm()
    }

    /// Inside flags for many points, in parallel, input order.
    pub fn contains_many(&self, points: &[Point3]) -> Vec<bool> {
        points.par_iter().map(|p| self.contains(p)).collect()
    }

    /// Axis-aligned bounds of the mesh `(min, max)`.
    pub fn aabb(&self) -> (Point3, Point3) {
        self.mesh
            .aabb()
            .expect("a solid has faces and therefore vertices")
    }
}

/// Unsigned closest-point queries on any triangle mesh (open, non-manifold, soups).
#[derive(Clone)]
pub struct MeshQuery {
    mesh: Mesh,
    trimesh: TriMesh,
}

impl std::fmt::Debug for MeshQuery {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MeshQuery")
            .field("faces", &self.mesh.faces.len())
            .finish_non_exhaustive()
    }
}

impl MeshQuery {
    /// Builds the BVH. Fails on no faces, non-finite vertices or bad indices.
    pub fn try_new(mesh: &Mesh, name: &str) -> Result<Self, GeomError> {
        crate::io::finish_mesh(
            name,
            mesh.vertices.clone(),
            mesh.faces.iter().map(|f| f.map(i64::from)).collect(),
        )?;
        Ok(MeshQuery {
            mesh: mesh.clone(),
            trimesh: build_trimesh(mesh, name)?,
        })
    }

    /// Closest point; `signed_distance_m` is the unsigned distance, `outward_normal` the
    /// direction from the surface to the point (face normal when on the surface).
    pub fn query(&self, point: &Point3) -> SurfacePoint {
        let (proj, (face, _)) = self
            .trimesh
            .project_local_point_and_get_location(to_parry(point), false);
        let closest = from_parry(proj.point);
        let d = (point - closest).norm();
        SurfacePoint {
            closest_point: closest,
            signed_distance_m: d,
            outward_normal: if d > 1e-12 {
                (point - closest) / d
            } else {
                self.mesh.face_normal(face as usize)
            },
            face,
        }
    }

    /// [`MeshQuery::query`] for many points in parallel, input order.
    pub fn query_many(&self, points: &[Point3]) -> Vec<SurfacePoint> {
        points.par_iter().map(|p| self.query(p)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives::{box_mesh, cube, icosphere};
    use crate::validate::flip_faces;
    use approx::assert_relative_eq;

    #[test]
    fn box_signed_distance_closest_point_and_normal() {
        let s = try_solid(
            &box_mesh(
                Point3::new(-0.1, -0.05, -0.02),
                Point3::new(0.1, 0.05, 0.02),
            ),
            "box",
        )
        .unwrap();
        // Inside, nearest face z = +0.02 at 0.01.
        let q = s.query(&Point3::new(0.03, 0.0, 0.01));
        assert_relative_eq!(q.signed_distance_m, -0.01, epsilon = 1e-12);
        assert_relative_eq!(q.outward_normal, Vec3::z(), epsilon = 1e-12);
        assert_relative_eq!(
            q.closest_point,
            Point3::new(0.03, 0.0, 0.02),
            epsilon = 1e-12
        );
        // Outside a corner: distance to the corner.
        let q = s.query(&Point3::new(0.13, 0.09, 0.02));
        assert_relative_eq!(q.signed_distance_m, 0.05, epsilon = 1e-12);
        assert_relative_eq!(q.outward_normal, Vec3::new(0.6, 0.8, 0.0), epsilon = 1e-12);
        // On the surface: zero distance, face normal.
        let q = s.query(&Point3::new(0.0, 0.0, -0.02));
        assert_relative_eq!(q.signed_distance_m, 0.0, epsilon = 1e-15);
        assert_relative_eq!(q.outward_normal, -Vec3::z(), epsilon = 1e-12);
        assert!(s.contains(&Point3::new(0.09, 0.04, 0.0)));
        assert!(!s.contains(&Point3::new(0.11, 0.0, 0.0)));
    }

    #[test]
    fn sphere_signed_distance_matches_analytic_within_tessellation_error() {
        let r = 0.05;
        let s = try_solid(&icosphere(r, 4), "sphere").unwrap();
        // Icosphere n=4: faces have circumradius ≤ ~0.05 rad, so the surface lies within
        // r(1 − cos 0.05) ≈ 0.06 mm of the sphere; allow 0.08 mm.
        let pts: Vec<Point3> = (0..200)
            .map(|i| {
                let t = i as f64 / 200.0;
                let dir = Vec3::new((t * 37.0).sin(), (t * 17.0).cos(), (t * 5.0).sin() - 0.3)
                    .normalize();
                Point3::from(dir * (0.2 * r + 1.6 * r * t))
            })
            .collect();
        let d = s.signed_distances_m(&pts);
        for (p, d) in pts.iter().zip(&d) {
            let exact = p.coords.norm() - r;
            assert!((d - exact).abs() < 8e-5, "{p:?}: {d} vs {exact}");
        }
        // The bounded query agrees where the surface is near and says None elsewhere.
        for p in &pts {
            let full = s.query(p);
            match s.query_within(p, 0.01) {
                Some(q) => assert_eq!(q, full),
                None => assert!(full.signed_distance_m.abs() > 0.01 - 1e-12, "{full:?}"),
            }
        }
        // Parallel and sequential agree bit for bit.
        let seq: Vec<f64> = pts.iter().map(|p| s.signed_distance_m(p)).collect();
        assert_eq!(seq, d);
    }

    #[test]
    fn non_solids_are_refused_with_reasons() {
        let mut holed = cube(0.1);
        holed.faces.truncate(10);
        let e = try_solid(&holed, "holed.obj").unwrap_err().to_string();
        assert!(
            e.contains("holed.obj") && e.contains("not a closed solid"),
            "{e}"
        );
        assert!(matches!(
            try_solid(&flip_faces(&cube(0.1)), "x"),
            Err(GeomError::InwardOrientation { .. })
        ));
        let nan = Mesh {
            vertices: vec![[f64::NAN, 0.0, 0.0]; 3],
            faces: vec![[0, 1, 2]],
        };
        assert!(matches!(
            try_solid(&nan, "x"),
            Err(GeomError::NonFiniteVertex { .. })
        ));
        assert!(matches!(
            try_solid(&Mesh::default(), "x"),
            Err(GeomError::NoFaces { .. })
        ));
    }

    #[test]
    fn mesh_query_works_on_an_open_surface() {
        let mut open = cube(0.1);
        open.faces.truncate(2); // the z = 0 face only
        let q = MeshQuery::try_new(&open, "open").unwrap();
        let r = q.query(&Point3::new(0.05, 0.05, 0.03));
        assert_relative_eq!(r.signed_distance_m, 0.03, epsilon = 1e-12);
        let r = q.query(&Point3::new(0.05, 0.05, -0.03));
        assert_relative_eq!(r.signed_distance_m, 0.03, epsilon = 1e-12);
    }
}
