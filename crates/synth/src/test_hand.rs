//! A small serial hand for unit tests: a palm and three fingers of three revolute links.
//!
//! Its forward kinematics and Jacobians are written independently of `odg-hand`, so the energy
//! gradients can be checked against finite differences without the Shadow Hand model.

use crate::error::SynthError;
use crate::kinematics::{
    HandGeometry, Kinematics, LinkPoint, LinkSphere, PalmFrame, PointJacobian,
};
use nalgebra::{Translation3, Unit};
use odg_core::math::{Iso3, Point3, UnitQuat, Vec3, iso_from_parts};
use odg_core::{GraspAction, NUM_FINGER_JOINTS};

pub(crate) struct TestHand {
    /// Per link: parent, joint index, parent_from_joint offset, joint axis (link frame).
    links: Vec<(Option<usize>, Option<usize>, Vec3, Vec3)>,
}

pub(crate) struct TestPose {
    object_from_link: Vec<Iso3>,
    translation: Vec3,
    rotation: odg_core::math::Mat3,
    drot: [odg_core::math::Mat3; 6],
}

impl TestHand {
    pub(crate) fn new() -> Self {
        let mut links = vec![(None, None, Vec3::zeros(), Vec3::zeros())];
        // Fingers along +x, flexing towards +z (the palm normal) about −y.
        for (f, y) in [-0.025, 0.0, 0.025].into_iter().enumerate() {
            let mut parent = 0;
            for k in 0..3 {
                let offset = if k == 0 {
                    Vec3::new(0.05, y, 0.0)
                } else {
                    Vec3::new(0.03, 0.0, 0.0)
                };
                links.push((Some(parent), Some(4 * f + k), offset, -Vec3::y()));
                parent = links.len() - 1;
            }
        }
        TestHand { links }
    }

    pub(crate) fn geometry(&self) -> HandGeometry {
        let n = self.links.len();
        let mut contact_candidates = vec![LinkPoint {
            link: 0,
            point_in_link: Point3::new(0.02, 0.0, 0.01),
            normal_in_link: Vec3::z(),
        }];
        let mut spheres = vec![
            LinkSphere {
                link: 0,
                center_in_link: Point3::new(0.0, 0.0, 0.0),
                radius_m: 0.02,
            },
            LinkSphere {
                link: 0,
                center_in_link: Point3::new(0.03, 0.0, 0.0),
                radius_m: 0.02,
            },
        ];
        for l in 1..n {
            contact_candidates.push(LinkPoint {
                link: l,
                point_in_link: Point3::new(0.015, 0.0, 0.008),
                normal_in_link: Vec3::z(),
            });
            contact_candidates.push(LinkPoint {
                link: l,
                point_in_link: Point3::new(0.025, 0.003, 0.007),
                normal_in_link: Vec3::z(),
            });
            spheres.push(LinkSphere {
                link: l,
                center_in_link: Point3::new(0.015, 0.0, 0.0),
                radius_m: 0.014,
            });
        }
        let parents: Vec<Option<usize>> = self.links.iter().map(|l| l.0).collect();
        let self_collision_pairs = HandGeometry::non_adjacent_sphere_pairs(&spheres, &parents);
        let mut joint_limits_rad = [[-0.3, 1.5]; NUM_FINGER_JOINTS];
        joint_limits_rad[0] = [0.0, 1.2];
        let fingertip_groups = HandGeometry::leaf_link_groups(&contact_candidates, &parents);
        HandGeometry {
            fingertip_groups,
            link_names: (0..n).map(|l| format!("link{l}")).collect(),
            surface_points: contact_candidates.clone(),
            contact_candidates,
            self_collision_index: crate::energy::self_penetration::SelfCollisionIndex::new(
                &spheres,
                &self_collision_pairs,
                n,
            ),
            spheres,
            self_collision_pairs,
            joint_limits_rad,
            palm: PalmFrame {
                center_in_root: Point3::new(0.02, 0.0, 0.01),
                normal_in_root: Vec3::z(),
                finger_direction_in_root: Vec3::x(),
            },
        }
    }
}

impl Kinematics for TestHand {
    type Pose = TestPose;
    fn num_links(&self) -> usize {
        self.links.len()
    }
    fn forward(&self, action: &GraspAction) -> Result<TestPose, SynthError> {
        let err = |e: odg_core::CoreError| SynthError::Kinematics {
            what: "test hand".into(),
            reason: e.to_string(),
        };
        let rotation = action.rot6d.try_to_matrix().map_err(err)?;
        let drot = action.rot6d.try_matrix_jacobian().map_err(err)?;
        let translation = Vec3::from(action.translation_m);
        let mut object_from_link = vec![iso_from_parts(translation, rotation)];
        for (parent, joint, offset, axis) in &self.links[1..] {
            let q = action.joints_rad[joint.unwrap()];
            let local = Iso3::from_parts(
                Translation3::from(*offset),
                UnitQuat::from_axis_angle(&Unit::new_normalize(*axis), q),
            );
            object_from_link.push(object_from_link[parent.unwrap()] * local);
        }
        Ok(TestPose {
            object_from_link,
            translation,
            rotation,
            drot,
        })
    }
    fn object_from_link(&self, pose: &TestPose, link: usize) -> Iso3 {
        pose.object_from_link[link]
    }
    fn point_jacobian(
        &self,
        pose: &TestPose,
        link: usize,
        point_in_link: &Point3,
    ) -> PointJacobian {
        let x = pose.object_from_link[link] * point_in_link;
        let mut j = PointJacobian::zeros();
        for k in 0..3 {
            j[(k, k)] = 1.0;
        }
        let in_root = pose.rotation.transpose() * (x.coords - pose.translation);
        for k in 0..6 {
            j.set_column(3 + k, &(pose.drot[k] * in_root));
        }
        let mut l = link;
        while let (Some(parent), Some(joint)) = (self.links[l].0, self.links[l].1) {
            let frame = pose.object_from_link[l];
            let axis = frame.rotation * Unit::new_normalize(self.links[l].3).into_inner();
            j.set_column(
                9 + joint,
                &axis.cross(&(x - Point3::from(frame.translation.vector))),
            );
            l = parent;
        }
        j
    }
}
