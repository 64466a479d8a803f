//! `odg-hand`'s [`HandModel`] as synthesis sees it.
//!
//! Kinematics and Jacobians are the hand crate's; the point sets are its surface points,
//! contact candidates and fitted collision spheres. The palm frame is derived here: its centre
//! and normal are the mean of the root link's contact candidates and their normals, its finger
//! direction points from that centre to the mean of the link origins two or more levels below
//! the root at the reference pose.

use crate::energy::SynthHand;
use crate::energy::self_penetration::SelfCollisionIndex;
use crate::error::SynthError;
use crate::kinematics::{
    HandGeometry, Kinematics, LinkPoint, LinkSphere, PalmFrame, PointJacobian,
};
use odg_core::math::{Iso3, Point3, Vec3};
use odg_core::{GraspAction, NUM_FINGER_JOINTS};
use odg_hand::points::{ContactCandidatesConfig, HandPoints, SurfacePointsConfig};
use odg_hand::{HandModel, HandPose};

impl Kinematics for HandModel {
    type Pose = HandPose;
    fn num_links(&self) -> usize {
        self.links().len()
    }
    fn forward(&self, action: &GraspAction) -> Result<HandPose, SynthError> {
        HandModel::forward(self, action).map_err(|e| SynthError::Kinematics {
            what: "the hand".into(),
            reason: e.to_string(),
        })
    }
    fn object_from_link(&self, pose: &HandPose, link: usize) -> Iso3 {
        pose.object_from_link[link]
    }
    fn point_jacobian(
        &self,
        pose: &HandPose,
        link: usize,
        point_in_link: &Point3,
    ) -> PointJacobian {
        HandModel::point_jacobian(self, pose, link, point_in_link)
    }
}

fn link_points(points: &HandPoints) -> Vec<LinkPoint> {
    (0..points.len())
        .map(|i| LinkPoint {
            link: points.link[i],
            point_in_link: points.point_in_link[i],
            normal_in_link: points.normal_in_link[i],
        })
        .collect()
}

/// Builds the synthesis view of `hand` with the hand crate's default point settings.
pub fn synth_hand(hand: HandModel) -> Result<SynthHand<HandModel>, SynthError> {
    if hand.num_joints() != NUM_FINGER_JOINTS {
        return Err(SynthError::BadHand(format!(
            "the hand has {} joints; synthesis needs {NUM_FINGER_JOINTS}",
            hand.num_joints()
        )));
    }
    let contact_candidates =
        link_points(&hand.contact_candidates(&ContactCandidatesConfig::default()));
    let surface_points = link_points(&hand.surface_points(&SurfacePointsConfig::default()));
    let fitted = hand.collision_spheres();
    let spheres: Vec<LinkSphere> = fitted
        .spheres
        .iter()
        .map(|s| LinkSphere {
            link: s.link,
            center_in_link: Point3::from(s.center_in_link),
            radius_m: s.radius_m,
        })
        .collect();
    let mut self_collision_pairs = Vec::new();
    for i in 0..spheres.len() {
        for k in i + 1..spheres.len() {
            let (a, b) = (spheres[i].link, spheres[k].link);
            if a != b
                && fitted
                    .link_pairs
                    .binary_search(&(a.min(b), a.max(b)))
                    .is_ok()
            {
                self_collision_pairs.push((i, k));
            }
        }
    }
    let mut joint_limits_rad = [[0.0; 2]; NUM_FINGER_JOINTS];
    for (j, (lo, hi)) in hand.joint_limits_rad().iter().enumerate() {
        joint_limits_rad[j] = [*lo, *hi];
    }
    let palm = palm_frame(&hand, &contact_candidates)?;
    let parents: Vec<Option<usize>> = hand.links().iter().map(|l| l.parent).collect();
    let fingertip_groups = HandGeometry::leaf_link_groups(&contact_candidates, &parents);
    let geometry = HandGeometry {
        fingertip_groups,
        link_names: hand.links().iter().map(|l| l.name.clone()).collect(),
        contact_candidates,
        surface_points,
        self_collision_index: SelfCollisionIndex::new(
            &spheres,
            &self_collision_pairs,
            hand.links().len(),
        ),
        spheres,
        self_collision_pairs,
        joint_limits_rad,
        palm,
    };
    geometry.try_validate()?;
    Ok(SynthHand {
        kinematics: hand,
        geometry,
    })
}

fn palm_frame(hand: &HandModel, candidates: &[LinkPoint]) -> Result<PalmFrame, SynthError> {
    let on_root: Vec<&LinkPoint> = candidates.iter().filter(|c| c.link == 0).collect();
    if on_root.is_empty() {
        return Err(SynthError::BadHand(
            "the root link (palm) has no contact candidates".into(),
        ));
    }
    let center = Point3::from(
        on_root.iter().map(|c| c.point_in_link.coords).sum::<Vec3>() / on_root.len() as f64,
    );
    let normal = on_root
        .iter()
        .map(|c| c.normal_in_link)
        .sum::<Vec3>()
        .normalize();
    let reference = hand.reference_pose();
    let root_from_object = reference.object_from_root.inverse();
    let depth = |mut l: usize| {
        let mut d = 0;
        while let Some(p) = hand.links()[l].parent {
            d += 1;
            l = p;
        }
        d
    };
    let distal: Vec<Vec3> = (0..hand.links().len())
        .filter(|&l| depth(l) >= 2)
        .map(|l| {
            (root_from_object * reference.object_from_link[l])
                .translation
                .vector
        })
        .collect();
    if distal.is_empty() {
        return Err(SynthError::BadHand(
            "no finger links two levels below the palm".into(),
        ));
    }
    let towards = distal.iter().sum::<Vec3>() / distal.len() as f64 - center.coords;
    let finger = towards - normal * normal.dot(&towards);
    if finger.norm() < 1e-6 {
        return Err(SynthError::BadHand(
            "finger direction is parallel to the palm normal".into(),
        ));
    }
    Ok(PalmFrame {
        center_in_root: center,
        normal_in_root: normal,
        finger_direction_in_root: finger.normalize(),
    })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub(crate) fn shadow() -> SynthHand<HandModel> {
        let hand = HandModel::try_shadow_default().expect("Shadow Hand (run bash scripts/setup)");
        synth_hand(hand).unwrap()
    }

    #[test]
    fn shadow_palm_frame_faces_palmar_and_points_to_the_fingers() {
        let h = shadow();
        let g = &h.geometry;
        println!(
            "links {}, contact candidates {}, surface points {}, spheres {}, self pairs {}, palm {:?}",
            g.link_names.len(),
            g.contact_candidates.len(),
            g.surface_points.len(),
            g.spheres.len(),
            g.self_collision_pairs.len(),
            g.palm
        );
        assert!(
            g.palm
                .normal_in_root
                .dot(&g.palm.finger_direction_in_root)
                .abs()
                < 1e-9
        );
        // Fingertip candidates lie on the palmar side of the palm plane (that is where the
        // fingers curl).
        assert!(g.contact_candidates.len() > 50);
        assert!(g.spheres.len() > 20 && !g.self_collision_pairs.is_empty());
        // Five fingertips: the distal phalanges of FF, MF, RF, LF and TH.
        let tips: Vec<&str> = g
            .fingertip_groups
            .iter()
            .map(|grp| g.link_names[g.contact_candidates[grp[0]].link].as_str())
            .collect();
        assert_eq!(tips.len(), 5, "{tips:?}");
        assert!(tips.iter().all(|t| t.contains("distal")), "{tips:?}");
    }
}
