//! Solid intersection volume (SIV): the volume inside both the hand and the object.
//!
//! Both are voxelised on the same global lattice (voxel `(i, j, k)` centred at
//! `((i + ½)h, (j + ½)h, (k + ½)h)`, h = 1 mm by default, as in the paper) with the exact
//! column-crossing voxeliser of [`crate::voxel`]; SIV = (number of centres inside both) × h³.
//! The hand is the union of its link solids (overlapping links are counted once: the
//! non-zero winding rule). The object grid is computed once per object; per grasp only the
//! columns under the hand are voxelised.
//!
//! Hand link meshes are often not closed (of the gymnasium-robotics Shadow Hand STLs, F3,
//! TH1_z, palm and wrist have holes), and a volume needs a closed surface. [`LinkSolid`]
//! therefore uses a link's own mesh when it is a closed, outward solid and otherwise the
//! convex hull of its vertices, and records which it used.

use crate::error::GeomError;
use crate::hull::convex_hull;
use crate::validate::validate;
use crate::voxel::{VoxelGrid, voxelise_closed_meshes};
use odg_core::Mesh;
use odg_core::math::{Iso3, Point3};
use serde::Serialize;

/// Result of [`solid_intersection_volume`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct IntersectionVolume {
    /// Overlap volume, m³.
    pub volume_m3: f64,
    /// Number of voxel centres inside both.
    pub voxel_count: u64,
    /// The voxel edge used, metres.
    pub voxel_size_m: f64,
}

/// SIV of the union of `hand_solids_in_object` (closed, outward meshes in the object frame,
/// such as [`LinkSolid::posed`]) with the object voxelised in `object_voxels`.
pub fn solid_intersection_volume(
    object_voxels: &VoxelGrid,
    hand_solids_in_object: &[&Mesh],
) -> IntersectionVolume {
    let h = object_voxels.voxel_size_m();
    let hand = voxelise_closed_meshes(hand_solids_in_object, h, Some(object_voxels.window()));
    let voxel_count = hand.intersection_count(object_voxels);
    IntersectionVolume {
        volume_m3: voxel_count as f64 * h.powi(3),
        voxel_count,
        voxel_size_m: h,
    }
}

/// Which surface a [`LinkSolid`] uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum LinkSolidSource {
    /// The link's own mesh (it is closed, consistently wound and outward).
    OwnMesh,
    /// The convex hull of the link mesh's vertices (the mesh is not a closed solid).
    ConvexHull,
}

/// A closed solid standing for one hand link, in the link frame.
#[derive(Clone, Debug)]
pub struct LinkSolid {
    pub link: String,
    pub mesh_in_link: Mesh,
    pub source: LinkSolidSource,
}

impl LinkSolid {
    /// The link's mesh if it is a solid ([`crate::validate::MeshReport::check_solid`]), else
    /// its convex hull. Fails only when the hull cannot be built (flat or tiny meshes).
    pub fn try_new(link: &str, mesh_in_link: &Mesh) -> Result<Self, GeomError> {
        if !mesh_in_link.faces.is_empty() && validate(mesh_in_link).check_solid(link).is_ok() {
            return Ok(LinkSolid {
                link: link.into(),
                mesh_in_link: mesh_in_link.clone(),
                source: LinkSolidSource::OwnMesh,
            });
        }
        let pts: Vec<Point3> = mesh_in_link
            .vertices
            .iter()
            .map(|v| Point3::from(*v))
            .collect();
        Ok(LinkSolid {
            link: link.into(),
            mesh_in_link: convex_hull(&pts, &format!("link {link}"))?,
            source: LinkSolidSource::ConvexHull,
        })
    }

    /// The solid moved into the object frame (a rigid motion keeps it closed and outward).
    pub fn posed(&self, object_from_link: &Iso3) -> Mesh {
        self.mesh_in_link.map_vertices(|p| object_from_link * p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives::{box_mesh, cube, icosphere};
    use crate::solid::try_solid;
    use crate::voxel::voxelise;
    use odg_core::math::Vec3;
    use std::f64::consts::PI;

    fn object_grid(m: &Mesh) -> VoxelGrid {
        voxelise(&try_solid(m, "object").unwrap(), 1e-3).unwrap()
    }

    fn assert_within_3_percent(got: f64, exact: f64, what: &str) {
        assert!(
            (got / exact - 1.0).abs() < 0.03,
            "{what}: {got:e} m³ vs exact {exact:e} m³"
        );
    }

    #[test]
    fn box_box_overlap_matches_the_analytic_volume() {
        // Object: 10 cm cube. Hand: 3 × 2.2 × 4.7 cm box, not lattice-aligned, sunk into a corner.
        let obj = object_grid(&box_mesh(
            Point3::new(-0.05, -0.05, -0.05),
            Point3::new(0.05, 0.05, 0.05),
        ));
        let hand = box_mesh(
            Point3::new(0.0337, -0.0213, 0.0291),
            Point3::new(0.0637, 0.0007, 0.0761),
        );
        let exact = (0.05 - 0.0337) * 0.022 * (0.05 - 0.0291);
        let siv = solid_intersection_volume(&obj, &[&hand]);
        assert_within_3_percent(siv.volume_m3, exact, "box-box");
        assert_eq!(siv.voxel_size_m, 1e-3);
        // Disjoint: zero.
        let away = box_mesh(Point3::new(0.06, 0.0, 0.0), Point3::new(0.08, 0.02, 0.02));
        assert_eq!(solid_intersection_volume(&obj, &[&away]).voxel_count, 0);
    }

    #[test]
    fn sphere_box_overlap_is_the_spherical_cap() {
        // Object: slab z ≤ 0. A sphere of radius 2 cm pushed d into it: cap π d² (3r − d) / 3.
        let obj = object_grid(&box_mesh(
            Point3::new(-0.1, -0.1, -0.1),
            Point3::new(0.1, 0.1, 0.0),
        ));
        let r = 0.02;
        let sphere = icosphere(r, 4);
        for d in [0.008, 0.015, 0.03] {
            let centre = Vec3::new(0.0031, -0.0017, r - d);
            let posed = sphere.map_vertices(|p| p + centre);
            let exact = PI * d * d * (3.0 * r - d) / 3.0;
            let siv = solid_intersection_volume(&obj, &[&posed]);
            assert_within_3_percent(siv.volume_m3, exact, &format!("sphere cap d = {d}"));
        }
    }

    #[test]
    fn overlapping_links_count_once() {
        let obj = object_grid(&box_mesh(
            Point3::new(-0.05, -0.05, -0.05),
            Point3::new(0.05, 0.05, 0.05),
        ));
        let a = box_mesh(Point3::new(0.0, 0.0, 0.0), Point3::new(0.02, 0.02, 0.02));
        let b = box_mesh(Point3::new(0.01, 0.0, 0.0), Point3::new(0.03, 0.02, 0.02));
        let siv = solid_intersection_volume(&obj, &[&a, &b]);
        assert_eq!(siv.voxel_count, 30 * 20 * 20);
    }

    #[test]
    fn link_solid_uses_own_mesh_or_hull() {
        let closed = LinkSolid::try_new("f", &cube(0.02)).unwrap();
        assert_eq!(closed.source, LinkSolidSource::OwnMesh);
        let mut open = cube(0.02);
        open.faces.truncate(10);
        let hulled = LinkSolid::try_new("g", &open).unwrap();
        assert_eq!(hulled.source, LinkSolidSource::ConvexHull);
        assert!(validate(&hulled.mesh_in_link).check_solid("hull").is_ok());
        assert!((hulled.mesh_in_link.signed_volume() - 8e-6).abs() < 1e-15);
        let posed = closed.posed(&Iso3::translation(1.0, 0.0, 0.0));
        assert_eq!(posed.vertices[0], [1.0, 0.0, 0.0]);
        let flat = Mesh {
            vertices: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            faces: vec![[0, 1, 2]],
        };
        assert!(
            LinkSolid::try_new("flat", &flat)
                .unwrap_err()
                .to_string()
                .contains("link flat")
        );
    }
}
