//! Hand–object metrics of the paper (appendix "Metric Calculation", "Text Description
//! Generation"), written over plain inputs so that any hand model can feed them:
//!
//! - [`penetration_depth`]: the largest distance by which hand points lie inside the object
//!   (metres; the CLI reports cm).
//! - [`solid_intersection_volume`]: hand and object solids voxelised on the same 1 mm
//!   lattice, the volume of the voxel centres inside both (m³; the CLI reports cm³).
//! - [`contact_summary`]: per object part and hand link, the share of the link's keypoints
//!   within a contact threshold, and its text form
//!   `"Grasp on <object>: <part>: contacted by <link>(<percentage>%), ..."`.
//!
//! [`MetricsObject`] holds what is computed once per object (the solid, its voxels, its part
//! labels); [`HandGeometry`] is one posed hand in the object frame; [`grasp_metrics`] runs all
//! three. [`LinkSolid`] turns a hand link's mesh into a closed solid for the volume
//! (the link's own mesh when it is one, else its convex hull).

pub mod contact;
pub mod intersection;
pub mod penetration;

pub use contact::{
    ContactConfig, ContactSummary, LinkContact, LinkKeypoints, PartContacts, contact_summary,
};
pub use intersection::{IntersectionVolume, LinkSolid, LinkSolidSource, solid_intersection_volume};
pub use penetration::{PenetrationDepth, penetration_depth};

use crate::error::GeomError;
use crate::parts::PartLabels;
use crate::solid::{Solid, try_solid};
use crate::voxel::{VoxelGrid, voxelise};
use odg_core::Mesh;
use odg_core::math::Point3;
use serde::{Deserialize, Serialize};

/// Settings of [`grasp_metrics`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetricsConfig {
    /// Voxel edge for the intersection volume, metres. Default 0.001 (the paper's 1 mm).
    #[serde(default = "default_voxel_size_m")]
    pub voxel_size_m: f64,
    /// Contact threshold for the contact summary (see [`ContactConfig`]).
    #[serde(default)]
    pub contact: ContactConfig,
}

fn default_voxel_size_m() -> f64 {
    1e-3
}

impl Default for MetricsConfig {
    fn default() -> Self {
        MetricsConfig {
            voxel_size_m: default_voxel_size_m(),
            contact: ContactConfig::default(),
        }
    }
}

/// An object prepared for metrics: its solid, its voxel grid, its part labels.
#[derive(Clone, Debug)]
pub struct MetricsObject {
    /// Name used in the contact text (`Grasp on <name>: ...`).
    pub name: String,
    pub solid: Solid,
    pub voxels: VoxelGrid,
    pub parts: PartLabels,
}

impl MetricsObject {
    /// Builds the solid ([`try_solid`]: refuses non-watertight meshes) and voxelises it.
    /// `parts` defaults to one part named `"object"`.
    pub fn try_new(
        mesh: &Mesh,
        name: &str,
        parts: Option<PartLabels>,
        voxel_size_m: f64,
    ) -> Result<Self, GeomError> {
        let solid = try_solid(mesh, name)?;
        let parts = match parts {
            Some(p) => PartLabels::try_new(p.names, p.face_part, mesh.faces.len())?,
            None => PartLabels::whole_object(mesh.faces.len()),
        };
        let voxels = voxelise(&solid, voxel_size_m)?;
        Ok(MetricsObject {
            name: name.into(),
            solid,
            voxels,
            parts,
        })
    }
}

/// One posed hand, everything in the object frame (metres).
#[derive(Clone, Debug, Default)]
pub struct HandGeometry {
    /// Points on the hand surface for the penetration depth (dense surface samples and/or
    /// mesh vertices).
    pub surface_points: Vec<Point3>,
    /// Closed, outward solids of the links for the intersection volume.
    pub solids: Vec<Mesh>,
    /// Keypoints per link for the contact summary.
    pub link_keypoints: Vec<(String, Vec<Point3>)>,
}

/// All three metrics of one grasp.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GraspMetrics {
    pub penetration: PenetrationDepth,
    pub intersection: IntersectionVolume,
    pub contacts: ContactSummary,
}

/// Penetration depth, intersection volume and contact summary of `hand` against `object`.
pub fn grasp_metrics(
    object: &MetricsObject,
    hand: &HandGeometry,
    config: &MetricsConfig,
) -> GraspMetrics {
    let solids: Vec<&Mesh> = hand.solids.iter().collect();
    let keypoints: Vec<LinkKeypoints> = hand
        .link_keypoints
        .iter()
        .map(|(l, p)| LinkKeypoints {
            link: l,
            points_in_object: p,
        })
        .collect();
    GraspMetrics {
        penetration: penetration_depth(&object.solid, &hand.surface_points),
        intersection: solid_intersection_volume(&object.voxels, &solids),
        contacts: contact_summary(&object.solid, &object.parts, &keypoints, &config.contact),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives::box_mesh;

    #[test]
    fn config_defaults_and_unknown_keys() {
        let c: MetricsConfig = serde_json::from_str("{}").unwrap();
        assert_eq!(c, MetricsConfig::default());
        assert_eq!(c.voxel_size_m, 1e-3);
        assert_eq!(c.contact.threshold_m, 5e-3);
        assert!(serde_json::from_str::<MetricsConfig>("{\"voxel\": 1}").is_err());
    }

    #[test]
    fn grasp_metrics_on_a_box_in_a_box() {
        let obj = MetricsObject::try_new(
            &box_mesh(
                Point3::new(-0.05, -0.05, -0.05),
                Point3::new(0.05, 0.05, 0.05),
            ),
            "cube",
            None,
            1e-3,
        )
        .unwrap();
        // A 2 cm cube hand link pushed 1 cm through the top face.
        let link = box_mesh(
            Point3::new(-0.01, -0.01, 0.04),
            Point3::new(0.01, 0.01, 0.06),
        );
        let hand = HandGeometry {
            surface_points: link.vertices.iter().map(|v| Point3::from(*v)).collect(),
            solids: vec![link.clone()],
            link_keypoints: vec![(
                "finger".into(),
                link.vertices.iter().map(|v| Point3::from(*v)).collect(),
            )],
        };
        let m = grasp_metrics(&obj, &hand, &MetricsConfig::default());
        assert!((m.penetration.depth_m - 0.01).abs() < 1e-12, "{m:?}");
        assert!(
            (m.intersection.volume_m3 - 0.02 * 0.02 * 0.01).abs() / 4e-6 < 0.03,
            "{m:?}"
        );
        assert_eq!(
            m.contacts.to_text("cube"),
            "Grasp on cube: object: contacted by finger(50%)"
        );
        let e = MetricsObject::try_new(
            &Mesh {
                vertices: vec![[0.0; 3]; 3],
                faces: vec![[0, 1, 2]],
            },
            "flat.obj",
            None,
            1e-3,
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("flat.obj") && e.contains("not a closed solid"),
            "{e}"
        );
    }
}
