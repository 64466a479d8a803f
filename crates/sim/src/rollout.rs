//! One simulation state over a shared compiled [`Scene`]: reset to a hand pose, drive, step,
//! read the object's pose and the hand–object penetration.

use crate::error::SimError;
use crate::scene::Scene;
use mujoco_rs::prelude::{MjData, MjtWarning};
use odg_core::NUM_FINGER_JOINTS;
use odg_core::math::{Iso3, UnitQuat, Vec3};

/// The object's pose at one instant (world = object frame at t = 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectState {
    /// Centre of mass in the world, metres.
    pub com_in_world: Vec3,
    /// Orientation of the object body in the world.
    pub orientation: UnitQuat,
}

impl ObjectState {
    /// Distance the centre of mass moved from `from`, metres.
    pub fn displacement_m(&self, from: &ObjectState) -> f64 {
        (self.com_in_world - from.com_in_world).norm()
    }
    /// Angle the object turned from `from`, degrees.
    pub fn rotation_deg(&self, from: &ObjectState) -> f64 {
        self.orientation.angle_to(&from.orientation).to_degrees()
    }
}

/// A state bound to a scene (one per worker thread).
pub struct Rollout<'m> {
    pub(crate) scene: &'m Scene,
    pub(crate) data: MjData<&'m mujoco_rs::prelude::MjModel>,
}

const INSTABILITY_WARNINGS: [(MjtWarning, &str); 3] = [
    (MjtWarning::mjWARN_BADQPOS, "bad qpos"),
    (MjtWarning::mjWARN_BADQVEL, "bad qvel"),
    (MjtWarning::mjWARN_BADQACC, "bad qacc"),
];

impl<'m> Rollout<'m> {
    /// Allocates MuJoCo data for `scene`.
    pub fn new(scene: &'m Scene) -> Self {
        Rollout {
            scene,
            data: MjData::new(&scene.model),
        }
    }

    /// Resets everything (time, velocities, warm start, warnings, applied forces) and puts the
    /// hand root at `world_from_root`, the finger joints at `joints_rad` with the drives
    /// targeting them, the object at the origin at rest.
    pub fn reset(
        &mut self,
        world_from_root: &Iso3,
        joints_rad: &[f64; NUM_FINGER_JOINTS],
    ) -> Result<(), SimError> {
        self.data.reset();
        self.set_root(world_from_root);
        let qpos = self.data.qpos_mut();
        for (k, &adr) in self.scene.finger_qpos_adr.iter().enumerate() {
            qpos[adr] = joints_rad[k];
        }
        self.set_targets(joints_rad);
        let forwarded = crate::fatal::forward(&mut self.data, "the reset to the start pose");
        self.renew_after_fatal(forwarded)
    }

    /// `mj_forward` (positions, contacts, forces of the current state), e.g. before reading
    /// contacts after the last step.
    pub fn forward(&mut self, stage: &str) -> Result<(), SimError> {
        let forwarded = crate::fatal::forward(&mut self.data, stage);
        self.renew_after_fatal(forwarded)
    }

    /// After a MuJoCo fatal error the state is left mid-call (stack marks, arena): replace it
    /// with a fresh one, so the next grasp on this worker does not depend on the failed one.
    fn renew_after_fatal(&mut self, result: Result<(), SimError>) -> Result<(), SimError> {
        if let Err(SimError::MujocoFatal { .. }) = &result {
            self.data = MjData::new(&self.scene.model);
        }
        result
    }

    /// Moves the (mocap) hand root; no-op in a scene without a hand.
    pub fn set_root(&mut self, world_from_root: &Iso3) {
        if let Some(m) = self.scene.hand_mocap {
            let t = world_from_root.translation.vector;
            let q = world_from_root.rotation;
            self.data.mocap_pos_mut()[m] = [t.x, t.y, t.z];
            self.data.mocap_quat_mut()[m] = [q.w, q.i, q.j, q.k];
        }
    }

    /// Sets the 22 drive targets (radians, action order).
    pub fn set_targets(&mut self, joints_rad: &[f64; NUM_FINGER_JOINTS]) {
        if self.scene.hand_mocap.is_some() {
            self.data.ctrl_mut().copy_from_slice(joints_rad);
        }
    }

    /// Sets a constant external force on the object's centre of mass, newtons (world frame).
    pub fn set_object_force(&mut self, force_n: Vec3) {
        self.data.xfrc_applied_mut()[self.scene.object_body] =
            [force_n.x, force_n.y, force_n.z, 0.0, 0.0, 0.0];
    }

    /// Steps `n` times; fails if MuJoCo reports an instability or the state is not finite.
    pub fn step_n(&mut self, n: u32, stage: &str) -> Result<(), SimError> {
        for _ in 0..n {
            let stepped = crate::fatal::step(&mut self.data, stage);
            self.renew_after_fatal(stepped)?;
        }
        let warnings = self.data.warning();
        for (w, what) in INSTABILITY_WARNINGS {
            let count = warnings[w as usize].number;
            if count > 0 {
                return Err(SimError::Diverged {
                    stage: stage.into(),
                    reason: format!(
                        "MuJoCo warned {what} {count} time(s) (time {:.3} s)",
                        self.data.time()
                    ),
                });
            }
        }
        if self.data.qpos().iter().any(|v| !v.is_finite()) {
            return Err(SimError::Diverged {
                stage: stage.into(),
                reason: "qpos is not finite".into(),
            });
        }
        Ok(())
    }

    /// The object's current pose.
    pub fn object_state(&self) -> ObjectState {
        let b = self.scene.object_body;
        let com = self.data.xipos()[b];
        let q = self.data.xquat()[b];
        ObjectState {
            com_in_world: Vec3::from(com),
            orientation: UnitQuat::from_quaternion(nalgebra::Quaternion::new(
                q[0], q[1], q[2], q[3],
            )),
        }
    }

    /// The current finger joint angles, radians, action order.
    pub fn finger_joints(&self) -> [f64; NUM_FINGER_JOINTS] {
        let qpos = self.data.qpos();
        std::array::from_fn(|k| qpos[self.scene.finger_qpos_adr[k]])
    }

    /// The deepest hand–object penetration among the current contacts, metres (0 if none):
    /// the negative of the smallest MuJoCo contact distance, as DexGraspBench measures it.
    /// Call after `forward` or `step` (contacts are those of the last collision pass).
    pub fn hand_object_penetration_m(&self) -> f64 {
        let body = self.scene.model.geom_bodyid();
        let object = self.scene.object_body as i32;
        self.data
            .contact()
            .iter()
            .filter(|c| (body[c.geom1 as usize] == object) != (body[c.geom2 as usize] == object))
            .map(|c| -c.dist)
            .fold(0.0, f64::max)
    }

    /// The current hand–object contacts as `(hand geom name, distance m)`; negative
    /// distance = penetration.
    pub fn hand_object_contact_list(&self) -> Vec<(String, f64)> {
        let model = &self.scene.model;
        let body = model.geom_bodyid();
        let object = self.scene.object_body as i32;
        self.data
            .contact()
            .iter()
            .filter(|c| (body[c.geom1 as usize] == object) != (body[c.geom2 as usize] == object))
            .map(|c| {
                let hand_geom = if body[c.geom1 as usize] == object {
                    c.geom2
                } else {
                    c.geom1
                };
                let name = model
                    .id_to_name(
                        mujoco_rs::prelude::MjtObjBase::mjOBJ_GEOM,
                        hand_geom as usize,
                    )
                    .unwrap_or("?")
                    .to_string();
                (name, c.dist)
            })
            .collect()
    }

    /// Number of hand–object contacts now.
    pub fn hand_object_contacts(&self) -> usize {
        let body = self.scene.model.geom_bodyid();
        let object = self.scene.object_body as i32;
        self.data
            .contact()
            .iter()
            .filter(|c| (body[c.geom1 as usize] == object) != (body[c.geom2 as usize] == object))
            .count()
    }
}

/// Linear interpolation of joints and of the root pose (slerp for the rotation).
pub(crate) fn lerp_pose(a: &Iso3, b: &Iso3, t: f64) -> Iso3 {
    a.lerp_slerp(b, t)
}

pub(crate) fn lerp_joints(
    a: &[f64; NUM_FINGER_JOINTS],
    b: &[f64; NUM_FINGER_JOINTS],
    t: f64,
) -> [f64; NUM_FINGER_JOINTS] {
    std::array::from_fn(|k| a[k] + (b[k] - a[k]) * t)
}
