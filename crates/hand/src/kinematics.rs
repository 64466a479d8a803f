//! Forward kinematics of every link from the 31-D action, and analytic Jacobians of
//! link-attached points with respect to all 31 action numbers.
//!
//! A body's frame follows MuJoCo's `mj_kinematics`: `object_from_link =
//! object_from_parent · parent_from_link · J₁(q₁) · J₂(q₂) …` where a hinge `J` rotates by
//! `q − ref` about its axis through its anchor and a slide translates by `(q − ref)·axis`.

use crate::error::HandError;
use crate::mjcf::JointKind;
use crate::model::HandModel;
use nalgebra::{DMatrix, SMatrix, Translation3, Unit};
use odg_core::math::{Iso3, Mat3, Point3, UnitQuat, Vec3};
use odg_core::{ACTION_DIM, GraspAction, NUM_FINGER_JOINTS, Rot6d};

/// The posed hand: every link frame in the object frame, plus what the Jacobians need.
#[derive(Clone, Debug)]
pub struct HandPose {
    /// The root frame in the object frame (the action's translation and decoded rotation).
    pub object_from_root: Iso3,
    /// The raw 6D rotation the Jacobian's rotation columns differentiate against.
    pub rot6d: Rot6d,
    /// `∂R/∂rot6d[k]`, k = 0..6.
    pub drotation_drot6d: [Mat3; 6],
    /// Joint values of `q`, radians (metres for slides).
    pub joints_rad: Vec<f64>,
    /// `object_from_link` for every link, in [`HandModel::links`] order.
    pub object_from_link: Vec<Iso3>,
    /// Unit axis of every joint of `q`, object frame.
    pub joint_axis_in_object: Vec<Vec3>,
    /// Anchor of every joint of `q`, object frame, metres.
    pub joint_anchor_in_object: Vec<Point3>,
}

impl HandPose {
    /// `object_from_link` of link `link`.
    pub fn link_pose(&self, link: usize) -> &Iso3 {
        &self.object_from_link[link]
    }
}

impl HandModel {
    /// Poses every link for a 31-D action (`object_from_hand_root` and the 22 joints).
    ///
    /// Fails when the hand does not have 22 joints, or on NaN or a degenerate rotation.
    pub fn forward(&self, action: &GraspAction) -> Result<HandPose, HandError> {
        if self.num_joints() != NUM_FINGER_JOINTS {
            return Err(HandError::JointCountMismatch {
                hand: self.num_joints(),
                given: NUM_FINGER_JOINTS,
            });
        }
        let root = action.try_root_pose()?;
        let d = action.rot6d.try_matrix_jacobian()?;
        let mut pose = self.empty_pose();
        pose.rot6d = action.rot6d;
        pose.drotation_drot6d = d;
        self.pose_into(&root, &action.joints_rad, &mut pose)?;
        Ok(pose)
    }

    /// Poses every link for a root pose and joint values (any joint count). The Jacobian's
    /// rotation columns then refer to `Rot6d::from_matrix` of the root rotation.
    pub fn forward_with_root(
        &self,
        object_from_root: &Iso3,
        joints: &[f64],
    ) -> Result<HandPose, HandError> {
        let mut pose = self.empty_pose();
        self.forward_into(object_from_root, joints, &mut pose)?;
        Ok(pose)
    }

    /// Like [`HandModel::forward_with_root`], reusing `pose`'s buffers (no allocation once
    /// sized): the inner loop of grasp synthesis.
    pub fn forward_into(
        &self,
        object_from_root: &Iso3,
        joints: &[f64],
        pose: &mut HandPose,
    ) -> Result<(), HandError> {
        let r = object_from_root.rotation.to_rotation_matrix();
        pose.rot6d = Rot6d::from_matrix(r.matrix());
        pose.drotation_drot6d = pose.rot6d.try_matrix_jacobian()?;
        self.pose_into(object_from_root, joints, pose)
    }

    /// A pose buffer sized for this hand (identity frames).
    pub fn empty_pose(&self) -> HandPose {
        HandPose {
            object_from_root: Iso3::identity(),
            rot6d: Rot6d::IDENTITY,
            drotation_drot6d: [Mat3::zeros(); 6],
            joints_rad: vec![0.0; self.num_joints()],
            object_from_link: vec![Iso3::identity(); self.links.len()],
            joint_axis_in_object: vec![Vec3::zeros(); self.num_joints()],
            joint_anchor_in_object: vec![Point3::origin(); self.num_joints()],
        }
    }

    fn pose_into(
        &self,
        object_from_root: &Iso3,
        joints: &[f64],
        pose: &mut HandPose,
    ) -> Result<(), HandError> {
        if joints.len() != self.num_joints() {
            return Err(HandError::JointCountMismatch {
                hand: self.num_joints(),
                given: joints.len(),
            });
        }
        if let Some((i, v)) = joints.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(HandError::InvalidInput(format!(
                "joint {i} ({}) is not finite: {v}",
                self.joint_names[i]
            )));
        }
        let t = object_from_root.translation.vector;
        let q = object_from_root.rotation;
        if !(t.iter().all(|c| c.is_finite()) && q.coords.iter().all(|c| c.is_finite())) {
            return Err(HandError::InvalidInput(format!(
                "root pose is not finite: {object_from_root}"
            )));
        }
        if pose.object_from_link.len() != self.links.len() || pose.joints_rad.len() != joints.len()
        {
            *pose = HandPose {
                rot6d: pose.rot6d,
                drotation_drot6d: pose.drotation_drot6d,
                ..self.empty_pose()
            };
        }
        pose.object_from_root = *object_from_root;
        pose.joints_rad.copy_from_slice(joints);
        for (l, link) in self.links.iter().enumerate() {
            let mut frame = match link.parent {
                Some(p) => pose.object_from_link[p] * link.parent_from_link,
                None => *object_from_root,
            };
            for &j in &link.joints {
                let joint = &self.joints[j];
                let axis = Vec3::from(joint.axis_in_link);
                let anchor = Point3::from(joint.anchor_in_link_m);
                let value = joints[j] - joint.reference;
                pose.joint_axis_in_object[j] = frame.rotation * axis;
                pose.joint_anchor_in_object[j] = frame * anchor;
                match joint.kind {
                    JointKind::Hinge => {
                        let rot = UnitQuat::from_axis_angle(&Unit::new_unchecked(axis), value);
                        if anchor.coords == Vec3::zeros() {
                            // The usual case (both Shadow MJCFs): the translation is unchanged.
                            frame.rotation *= rot;
                        } else {
                            // Rotation about the anchor: T(a) R T(−a), as MuJoCo's off-centre correction.
                            frame *= Iso3::from_parts(
                                Translation3::from(anchor.coords - rot * anchor.coords),
                                rot,
                            );
                        }
                    }
                    _ => frame *= Translation3::from(axis * value),
                }
            }
            pose.object_from_link[l] = frame;
        }
        Ok(())
    }

    /// Object-frame position of a point fixed in link `link`.
    pub fn point_in_object(&self, pose: &HandPose, link: usize, point_in_link: &Point3) -> Point3 {
        pose.object_from_link[link] * point_in_link
    }

    /// Analytic Jacobian `∂p/∂a` (3 × 31) of a point fixed in link `link`, with respect to the
    /// action `a = [translation 3, rot6d 6, joints 22]`.
    ///
    /// # Panics
    /// If the hand does not have 22 joints (use [`HandModel::point_jacobian_dyn`]).
    pub fn point_jacobian(
        &self,
        pose: &HandPose,
        link: usize,
        point_in_link: &Point3,
    ) -> SMatrix<f64, 3, ACTION_DIM> {
        assert_eq!(
            self.num_joints(),
            NUM_FINGER_JOINTS,
            "point_jacobian needs a hand with {NUM_FINGER_JOINTS} joints, this one has {}",
            self.num_joints()
        );
        let mut jac = SMatrix::<f64, 3, ACTION_DIM>::zeros();
        self.fill_jacobian(pose, link, point_in_link, |r, c, v| jac[(r, c)] = v);
        jac
    }

    /// [`HandModel::point_jacobian`] for any joint count: 3 × (9 + n).
    pub fn point_jacobian_dyn(
        &self,
        pose: &HandPose,
        link: usize,
        point_in_link: &Point3,
    ) -> DMatrix<f64> {
        let mut jac = DMatrix::zeros(3, 9 + self.num_joints());
        self.fill_jacobian(pose, link, point_in_link, |r, c, v| jac[(r, c)] = v);
        jac
    }

    fn fill_jacobian(
        &self,
        pose: &HandPose,
        link: usize,
        point_in_link: &Point3,
        mut set: impl FnMut(usize, usize, f64),
    ) {
        let p = pose.object_from_link[link] * point_in_link;
        for k in 0..3 {
            set(k, k, 1.0);
        }
        // p = t + R p_root, so ∂p/∂a_k = (∂R/∂a_k) p_root.
        let p_root = pose.object_from_root.inverse_transform_point(&p).coords;
        for k in 0..6 {
            let col = pose.drotation_drot6d[k] * p_root;
            for r in 0..3 {
                set(r, 3 + k, col[r]);
            }
        }
        for &j in &self.link_driving_joints[link] {
            let axis = pose.joint_axis_in_object[j];
            let col = match self.joints[j].kind {
                JointKind::Hinge => axis.cross(&(p - pose.joint_anchor_in_object[j])),
                _ => axis,
            };
            for r in 0..3 {
                set(r, 9 + j, col[r]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random_action(hand: &HandModel, rng: &mut ChaCha8Rng) -> GraspAction {
        let mut v = vec![0.0; ACTION_DIM];
        for k in 0..3 {
            v[k] = rng.random_range(-0.2..0.2);
        }
        // Raw (not orthonormal) 6D numbers, so the Gram–Schmidt derivative is exercised.
        for k in 3..9 {
            v[k] = rng.random_range(-1.0..1.0);
        }
        v[3] += 1.5;
        v[7] += 1.5;
        for (j, &(lo, hi)) in hand.joint_limits_rad().iter().enumerate() {
            v[9 + j] = rng.random_range(lo..=hi);
        }
        GraspAction::try_from_slice(&v, "random action").unwrap()
    }

    #[test]
    fn point_jacobian_matches_central_differences() {
        let hand = HandModel::try_shadow_default().expect("run bash scripts/setup");
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let h = 1e-6;
        let mut worst = 0.0f64;
        for _ in 0..20 {
            let action = random_action(&hand, &mut rng);
            let pose = hand.forward(&action).unwrap();
            let link = rng.random_range(0..hand.links().len());
            let point = Point3::new(
                rng.random_range(-0.02..0.02),
                rng.random_range(-0.02..0.02),
                rng.random_range(0.0..0.04),
            );
            let jac = hand.point_jacobian(&pose, link, &point);
            let base = action.to_vec();
            for k in 0..ACTION_DIM {
                let mut plus = base.clone();
                plus[k] += h;
                let mut minus = base.clone();
                minus[k] -= h;
                let pp = hand
                    .forward(&GraspAction::try_from_slice(&plus, "plus").unwrap())
                    .unwrap();
                let pm = hand
                    .forward(&GraspAction::try_from_slice(&minus, "minus").unwrap())
                    .unwrap();
                let fd = (hand.point_in_object(&pp, link, &point)
                    - hand.point_in_object(&pm, link, &point))
                    / (2.0 * h);
                let err = (jac.column(k) - fd).norm();
                worst = worst.max(err);
                assert!(
                    err < 1e-7,
                    "column {k} (link {}): analytic {} vs finite difference {}",
                    hand.links()[link].name,
                    jac.column(k),
                    fd
                );
            }
            // Joints that do not drive the link have zero columns.
            for j in 0..hand.num_joints() {
                if !hand.driving_joints(link).contains(&j) {
                    assert_eq!(jac.column(9 + j).norm(), 0.0);
                }
            }
        }
        assert!(worst > 0.0);
    }

    #[test]
    fn forward_into_reuses_buffers_and_agrees_with_forward() {
        let hand = HandModel::try_shadow_default().expect("run bash scripts/setup");
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let action = random_action(&hand, &mut rng).try_canonical().unwrap();
        let a = hand.forward(&action).unwrap();
        let mut b = hand.empty_pose();
        hand.forward_into(&action.try_root_pose().unwrap(), &action.joints_rad, &mut b)
            .unwrap();
        for (x, y) in a.object_from_link.iter().zip(&b.object_from_link) {
            assert!((x.translation.vector - y.translation.vector).norm() < 1e-12);
            assert!(x.rotation.angle_to(&y.rotation) < 1e-9);
        }
    }

    #[test]
    fn bad_joint_inputs_are_errors() {
        let hand = HandModel::try_shadow_default().expect("run bash scripts/setup");
        let e = hand
            .forward_with_root(&Iso3::identity(), &[0.0; 3])
            .unwrap_err();
        assert!(
            matches!(e, HandError::JointCountMismatch { hand: 22, given: 3 }),
            "{e}"
        );
        let mut q = vec![0.0; 22];
        q[4] = f64::NAN;
        let e = hand.forward_with_root(&Iso3::identity(), &q).unwrap_err();
        assert!(e.to_string().contains("robot0:MFJ3"), "{e}");
    }
}
