//! Per-object and per-grasp geometry: contacts, views, affordance inputs.

use crate::affordance::{AffordanceConfig, contact_map};
use crate::error::DataError;
use nalgebra::Vector3;
use odg_annotate::{GraspFacts, LinkContactFact, PartFact, PartRoleFact};
use odg_core::math::Point3;
use odg_core::{GraspAction, Mesh};
use odg_geom::metrics::{ContactConfig, ContactSummary, LinkKeypoints, contact_summary};
use odg_geom::{PartLabels, Solid, try_solid};
use odg_hand::HandModel;
use odg_hand::points::{HandPoints, SurfacePointsConfig};
use odg_objects::{Functionality, ObjectAsset, PartRole, PointCloud};
use odg_render::{
    ColouredMesh, GraspFrame, GraspView, Image, ObjectView, RenderConfig, grasp_view, object_view,
};

/// Colour of the hand in grasp views (a neutral blue-grey, unlike every part colour).
pub const HAND_RGB: [u8; 3] = [120, 140, 170];

/// Why a grasp was skipped (logged and reported; never written as a record).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SkipReason {
    /// What was skipped: `object#grasp@seed`, a shard path, an object id.
    pub what: String,
    /// Why.
    pub reason: String,
}

/// The hand, loaded once: model, dense surface points (contacts and affordance), palm frame.
#[derive(Debug)]
pub struct HandContext {
    pub model: HandModel,
    /// Dense surface points per link; a link's points are its keypoints for contacts.
    pub surface: HandPoints,
    /// Link names by index.
    pub link_names: Vec<String>,
    /// Out of the palm, root frame.
    pub palm_normal_in_root: Vector3<f64>,
    /// Wrist → fingertips, root frame.
    pub finger_direction_in_root: Vector3<f64>,
}

impl HandContext {
    /// The project's Shadow Hand ([`HandModel::try_shadow_default`]).
    pub fn try_shadow_default() -> Result<HandContext, DataError> {
        let model = HandModel::try_shadow_default().map_err(|e| DataError::Hand(e.to_string()))?;
        Ok(Self::from_model(model))
    }

    /// Any 22-joint hand.
    pub fn from_model(model: HandModel) -> HandContext {
        let surface = model.surface_points(&SurfacePointsConfig::default());
        let link_names: Vec<String> = model.links().iter().map(|l| l.name.clone()).collect();
        let pose = model.reference_pose();
        // Palm normal: the root link's palmar direction (from the flexion sense of the
        // joints); the finger direction: root origin → mean fingertip (leaf link) origin.
        let palmar = model.palmar_directions(0.1);
        let palm_normal_in_root = palmar
            .first()
            .copied()
            .flatten()
            .unwrap_or_else(|| -Vector3::y());
        let leaves: Vec<usize> = (0..model.links().len())
            .filter(|&l| !model.links().iter().any(|c| c.parent == Some(l)))
            .collect();
        let mut tip = Vector3::zeros();
        for &l in &leaves {
            tip += pose.object_from_link[l].translation.vector;
        }
        let finger_direction_in_root = if leaves.is_empty() {
            Vector3::z()
        } else {
            tip / leaves.len() as f64
        };
        HandContext {
            model,
            surface,
            link_names,
            palm_normal_in_root,
            finger_direction_in_root,
        }
    }
}

/// One object, prepared once for all its grasps.
#[derive(Debug)]
pub struct ObjectContext {
    pub asset: ObjectAsset,
    pub solid: Solid,
    pub parts: PartLabels,
    /// The model's 2048-point cloud (seed 0).
    pub cloud: PointCloud,
    /// The name used in prompts: the category with `_` as spaces.
    pub name: String,
}

impl ObjectContext {
    /// Builds the solid and the cloud of `asset`.
    pub fn try_new(asset: ObjectAsset) -> Result<ObjectContext, DataError> {
        let bad = |reason: String| DataError::Object {
            object: asset.id.clone(),
            reason,
        };
        let solid = try_solid(&asset.mesh, &asset.id).map_err(|e| bad(e.to_string()))?;
        let parts = PartLabels::try_new(
            asset.parts.iter().map(|p| p.name.clone()).collect(),
            asset.face_parts.clone(),
            asset.mesh.faces.len(),
        )
        .map_err(|e| bad(e.to_string()))?;
        let cloud = asset.default_point_cloud();
        let name = asset.category.replace('_', " ");
        Ok(ObjectContext {
            asset,
            solid,
            parts,
            cloud,
            name,
        })
    }

    /// The object-only views (front, side, top) in part colours.
    pub fn object_views(&self, config: &RenderConfig) -> Result<Vec<Image>, DataError> {
        let meshes = [ColouredMesh {
            mesh: &self.asset.mesh,
            face_colours: self.asset.face_colours(),
        }];
        ObjectView::ALL
            .iter()
            .map(|&v| {
                object_view(&meshes, v, config).map_err(|e| DataError::Object {
                    object: self.asset.id.clone(),
                    reason: format!("{} view: {e}", v.name()),
                })
            })
            .collect()
    }

    /// The annotator's part facts.
    pub fn part_facts(&self) -> Vec<PartFact> {
        self.asset
            .parts
            .iter()
            .map(|p| PartFact {
                name: p.name.clone(),
                role: match p.role {
                    PartRole::Use => PartRoleFact::Use,
                    PartRole::Avoid => PartRoleFact::Avoid,
                    PartRole::Neutral => PartRoleFact::Neutral,
                },
                affords: p.affords.clone(),
            })
            .collect()
    }
}

/// One posed grasp on one object.
#[derive(Debug)]
pub struct GraspScene {
    /// `object#grasp@seed`.
    pub key: String,
    /// Posed link meshes, object frame.
    pub link_meshes: Vec<Mesh>,
    /// Posed dense hand surface points, object frame.
    pub hand_points: Vec<Point3>,
    /// Measured contacts (5 mm threshold, keypoints = each link's dense surface points).
    pub contacts: ContactSummary,
    /// The views' frame.
    pub frame: GraspFrame,
}

/// The grasp key `object_id#grasp_index@seed`.
pub fn grasp_key(object_id: &str, grasp_index: u32, seed: u64) -> String {
    format!("{object_id}#{grasp_index}@{seed}")
}

impl GraspScene {
    /// Poses the hand for `action` and measures the contacts. Errors name the grasp.
    pub fn try_new(
        hand: &HandContext,
        object: &ObjectContext,
        key: &str,
        action: &[f64],
    ) -> Result<GraspScene, SkipReason> {
        let skip = |reason: String| SkipReason {
            what: key.to_string(),
            reason,
        };
        if let Some(i) = action.iter().position(|v| !v.is_finite()) {
            return Err(skip(format!(
                "grasp value {i} is {}, expected a finite number",
                action[i]
            )));
        }
        let a = GraspAction::try_from_slice(action, "grasp").map_err(|e| skip(e.to_string()))?;
        let pose = hand
            .model
            .forward(&a)
            .map_err(|e| skip(format!("hand kinematics: {e}")))?;
        let hand_points = hand.surface.posed(&pose);
        let mut per_link: Vec<Vec<Point3>> = vec![Vec::new(); hand.link_names.len()];
        for (&l, p) in hand.surface.link.iter().zip(&hand_points) {
            per_link[l].push(*p);
        }
        let keypoints: Vec<LinkKeypoints> = per_link
            .iter()
            .enumerate()
            .filter(|(_, p)| !p.is_empty())
            .map(|(l, p)| LinkKeypoints {
                link: &hand.link_names[l],
                points_in_object: p,
            })
            .collect();
        let contacts = contact_summary(
            &object.solid,
            &object.parts,
            &keypoints,
            &ContactConfig::default(),
        );
        let link_meshes = hand
            .model
            .posed_link_meshes(&pose)
            .into_iter()
            .map(|(_, m)| m)
            .collect();
        let r = pose.object_from_root.rotation;
        let frame = GraspFrame {
            palm_normal_in_object: r * hand.palm_normal_in_root,
            finger_direction_in_object: r * hand.finger_direction_in_root,
        };
        Ok(GraspScene {
            key: key.to_string(),
            link_meshes,
            hand_points,
            contacts,
            frame,
        })
    }

    /// The grasp views (palm, back, finger): the object in part colours and the hand.
    pub fn grasp_views(
        &self,
        object: &ObjectContext,
        config: &RenderConfig,
    ) -> Result<Vec<Image>, SkipReason> {
        let mut meshes = vec![ColouredMesh {
            mesh: &object.asset.mesh,
            face_colours: object.asset.face_colours(),
        }];
        for m in &self.link_meshes {
            meshes.push(ColouredMesh::uniform(m, HAND_RGB));
        }
        GraspView::ALL
            .iter()
            .map(|&v| {
                grasp_view(&meshes, &self.frame, v, config).map_err(|e| SkipReason {
                    what: self.key.clone(),
                    reason: format!("{} view failed: {e}", v.name()),
                })
            })
            .collect()
    }

    /// The affordance map on the object's cloud.
    pub fn affordance(&self, object: &ObjectContext, config: &AffordanceConfig) -> Vec<f32> {
        contact_map(&object.cloud.points, &self.hand_points, config)
    }

    /// What the annotator is told.
    pub fn facts(&self, object: &ObjectContext) -> GraspFacts {
        GraspFacts {
            grasp_key: self.key.clone(),
            object_name: object.name.clone(),
            functional_category: object.asset.functionality == Functionality::Functional,
            parts: object.part_facts(),
            contacts: self
                .contacts
                .parts
                .iter()
                .flat_map(|p| {
                    p.links.iter().map(move |l| LinkContactFact {
                        link: l.link.clone(),
                        part: p.part.clone(),
                        contacting: l.contacting,
                        total: l.total,
                    })
                })
                .collect(),
            contact_text: self.contacts.to_text(&object.name),
        }
    }
}
