//! The action ↔ MuJoCo `qpos` mapping for the same MJCF file.
//!
//! `q[i]` is `qpos[joints()[i].mujoco_qpos_adr]`; MuJoCo orders qpos by body (depth-first,
//! file order) and by joint within a body, which is also the order of `q` for the hand's
//! own joints. The root pose is not in `qpos` (the hand's mount is fixed in the MJCF); a
//! simulation places the hand by moving its mount body, see [`HandModel::world_from_root_at_qpos0`].

use crate::error::HandError;
use crate::model::HandModel;

impl HandModel {
    /// Length of MuJoCo's `qpos` for the MJCF this hand came from (`nq`).
    pub fn mujoco_nq(&self) -> usize {
        self.mujoco_nq
    }

    /// MuJoCo's `qpos0` (every joint at its reference; free joints at their written pose).
    pub fn mujoco_qpos0(&self) -> &[f64] {
        &self.mujoco_qpos0
    }

    /// The qpos address of each joint of `q`, in `q` order.
    pub fn qpos_indices(&self) -> Vec<usize> {
        self.joints.iter().map(|j| j.mujoco_qpos_adr).collect()
    }

    /// Body names of the full MJCF model in MuJoCo's body order (0 = `world`).
    pub fn mujoco_body_names(&self) -> &[String] {
        &self.mujoco_body_names
    }

    /// Writes joint values `q` into a MuJoCo `qpos` vector; other entries are left as they are.
    pub fn write_qpos(&self, joints: &[f64], qpos: &mut [f64]) -> Result<(), HandError> {
        if joints.len() != self.num_joints() {
            return Err(HandError::JointCountMismatch {
                hand: self.num_joints(),
                given: joints.len(),
            });
        }
        if qpos.len() != self.mujoco_nq {
            return Err(HandError::InvalidInput(format!(
                "qpos has {} entries, the model has nq = {}",
                qpos.len(),
                self.mujoco_nq
            )));
        }
        for (j, v) in self.joints.iter().zip(joints) {
            qpos[j.mujoco_qpos_adr] = *v;
        }
        Ok(())
    }

    /// `qpos0` with the hand's joints set to `joints`.
    pub fn qpos_from_joints(&self, joints: &[f64]) -> Result<Vec<f64>, HandError> {
        let mut qpos = self.mujoco_qpos0.clone();
        self.write_qpos(joints, &mut qpos)?;
        Ok(qpos)
    }

    /// Splits a 31-D action into MuJoCo terms: the root pose `object_from_hand_root` (placed
    /// by the caller, e.g. on a mocap body) and `qpos` (`qpos0` with the 22 joints written).
    pub fn action_to_mujoco(
        &self,
        action: &odg_core::GraspAction,
    ) -> Result<(odg_core::math::Iso3, Vec<f64>), HandError> {
        let root = action.try_root_pose()?;
        Ok((root, self.qpos_from_joints(&action.joints_rad)?))
    }

    /// Reads the hand's joints `q` out of a MuJoCo `qpos` vector.
    pub fn joints_from_qpos(&self, qpos: &[f64]) -> Result<Vec<f64>, HandError> {
        if qpos.len() != self.mujoco_nq {
            return Err(HandError::InvalidInput(format!(
                "qpos has {} entries, the model has nq = {}",
                qpos.len(),
                self.mujoco_nq
            )));
        }
        Ok(self
            .joints
            .iter()
            .map(|j| qpos[j.mujoco_qpos_adr])
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shadow_qpos_map_skips_the_wrist_and_round_trips() {
        let hand = HandModel::try_shadow_default().expect("run bash scripts/setup");
        assert_eq!(hand.mujoco_nq(), 24);
        assert_eq!(
            hand.qpos_indices(),
            (2..24).collect::<Vec<_>>(),
            "qpos[0..2] are WRJ1, WRJ0"
        );
        let q: Vec<f64> = (0..22).map(|i| 0.01 * i as f64).collect();
        let qpos = hand.qpos_from_joints(&q).unwrap();
        assert_eq!(&qpos[..2], &[0.0, 0.0]);
        assert_eq!(hand.joints_from_qpos(&qpos).unwrap(), q);
        assert!(matches!(
            hand.write_qpos(&q, &mut [0.0; 5]),
            Err(HandError::InvalidInput(_))
        ));
        assert!(matches!(
            hand.joints_from_qpos(&[0.0; 3]),
            Err(HandError::InvalidInput(_))
        ));
        assert!(matches!(
            hand.qpos_from_joints(&q[..5]),
            Err(HandError::JointCountMismatch { .. })
        ));
        let action = odg_core::GraspAction::from_pose(
            &odg_core::math::Iso3::translation(0.1, 0.0, 0.0),
            q.clone().try_into().unwrap(),
        );
        let (root, qpos2) = hand.action_to_mujoco(&action).unwrap();
        assert!((root.translation.vector.x - 0.1).abs() < 1e-15);
        assert_eq!(qpos2, qpos);
    }
}
