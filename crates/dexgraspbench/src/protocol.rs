//! DexGraspBench's six-direction evaluation of one grasp (its `fcMocapEval`).
//!
//! 1. Reset to the pregrasp (hand qpos, object at `obj_pose`, actuator targets and mocap pose
//!    at the pregrasp) and reject the grasp when a hand–object or hand–hand contact is deeper
//!    than `max_penetration_m` (verdict: failure with Δ = 100, 100, as DexGraspBench reports).
//! 2. For each direction −x, +x, −y, +y, −z, +z: from the reset state, move the mocap pose
//!    (linear position, slerp rotation) and the actuator targets (linear) pregrasp → grasp in
//!    `interp_waypoints` waypoints of `steps_per_waypoint` steps, then grasp → squeeze the same
//!    way; apply `force_per_kg · obj_mass_kg` on the object along the direction
//!    (`xfrc_applied`); run `checks` × `steps_per_check` steps, and stop as soon as the object
//!    moved ≥ `trans_threshold_m` or turned ≥ `angle_threshold_deg` from its initial pose.
//! 3. Success: no direction failed. The reported Δ is that of the last simulated state.

use crate::config::{ApproachMode, ProtocolConfig};
use crate::qpos::QPOS_DIM;
use crate::record::GraspRecord;
use crate::scene::DgbScene;
use mujoco_rs::prelude::*;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde::Serialize;
use std::sync::Arc;

/// The six force directions, in DexGraspBench's order.
pub const DIRECTIONS: [[f64; 3]; 6] = [
    [-1.0, 0.0, 0.0],
    [1.0, 0.0, 0.0],
    [0.0, -1.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, 0.0, -1.0],
    [0.0, 0.0, 1.0],
];
/// Names of [`DIRECTIONS`].
pub const DIRECTION_NAMES: [&str; 6] = ["-x", "+x", "-y", "+y", "-z", "+z"];

/// Δ reported when the initial-penetration check rejects a grasp (DexGraspBench's value).
pub const REJECTED_DELTA: f64 = 100.0;

/// This crate's verdict on one grasp.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Verdict {
    /// No direction failed (and the pregrasp passed the penetration check).
    pub success: bool,
    /// Object displacement from its initial pose at the end of the last simulated direction, m.
    pub delta_pos_m: f64,
    /// Object rotation from its initial pose at the same moment, degrees (DexGraspBench's
    /// `2·acos(w)` of `q_now · q_initial⁻¹`, in [0, 360]).
    pub delta_angle_deg: f64,
    /// The pregrasp was rejected for penetrating more than `max_penetration_m`.
    pub rejected_for_penetration: bool,
    /// Deepest pregrasp hand–object penetration, m (≥ 0).
    pub pregrasp_hand_object_penetration_m: f64,
    /// Deepest pregrasp hand self-penetration, m (≥ 0).
    pub pregrasp_self_penetration_m: f64,
    /// Index into [`DIRECTIONS`] of the direction that failed, if any.
    pub failed_direction: Option<usize>,
    /// MuJoCo steps this evaluation simulated.
    pub steps: usize,
}

/// `(|p − p0|, 2·acos(w(q·q0⁻¹)))` exactly as DexGraspBench's `np_get_delta_qpos` (no sign
/// canonicalisation; `w` above 1 in magnitude clamps to 1). Poses are `[x y z qw qx qy qz]`.
pub fn delta_pose(initial: &[f64; 7], now: &[f64; 7]) -> (f64, f64) {
    let dp = Vector3::new(
        now[0] - initial[0],
        now[1] - initial[1],
        now[2] - initial[2],
    )
    .norm();
    let q0 = Quaternion::new(initial[3], initial[4], initial[5], initial[6]);
    let q1 = Quaternion::new(now[3], now[4], now[5], now[6]);
    // transforms3d's qinverse: conjugate / squared norm.
    let q0_inv = q0.conjugate() / q0.norm_squared();
    let rel = q1 * q0_inv;
    let mut w = rel.w;
    if w.abs() > 1.0 {
        w = 1.0;
    }
    (dp, (2.0 * w.acos()).to_degrees())
}

/// `k`-th of `n` waypoints (k = 1..=n) from pose `a` to pose `b` (`[x y z qw qx qy qz]`):
/// linear position, shortest-arc slerp rotation (as SciPy's `Slerp`).
fn interp_pose(a: &[f64], b: &[f64], t: f64) -> ([f64; 3], [f64; 4]) {
    let pos = [
        a[0] + (b[0] - a[0]) * t,
        a[1] + (b[1] - a[1]) * t,
        a[2] + (b[2] - a[2]) * t,
    ];
    let qa = UnitQuaternion::from_quaternion(Quaternion::new(a[3], a[4], a[5], a[6]));
    let qb = UnitQuaternion::from_quaternion(Quaternion::new(b[3], b[4], b[5], b[6]));
    let mut rel = qa.inverse() * qb;
    if rel.w < 0.0 {
        rel = UnitQuaternion::new_unchecked(-rel.into_inner());
    }
    let q = qa * UnitQuaternion::from_scaled_axis(rel.scaled_axis() * t);
    (pos, [q.w, q.i, q.j, q.k])
}

type Data = MjData<Arc<MjModel>>;

/// Evaluates grasps in one scene.
#[derive(Debug)]
pub struct Evaluator<'a> {
    scene: &'a DgbScene,
    cfg: &'a ProtocolConfig,
}

impl<'a> Evaluator<'a> {
    /// An evaluator for `scene` with `cfg` (validate `cfg` first with `try_validate`).
    pub fn new(scene: &'a DgbScene, cfg: &'a ProtocolConfig) -> Self {
        Evaluator { scene, cfg }
    }

    fn object_pose(&self, d: &Data) -> [f64; 7] {
        let a = self.scene.object_qpos_adr;
        let mut p = [0.0; 7];
        p.copy_from_slice(&d.qpos()[a..a + 7]);
        p
    }

    /// DexGraspBench's `reset_pose_qpos`: reset the data, set qpos, ctrl and mocap, forward.
    fn reset(&self, d: &mut Data, hand: &[f64; QPOS_DIM], obj_pose: &[f64; 7]) {
        d.reset();
        {
            let q = d.qpos_mut();
            q[..QPOS_DIM].copy_from_slice(hand);
            let a = self.scene.object_qpos_adr;
            q[a..a + 7].copy_from_slice(obj_pose);
        }
        let ctrl = self.scene.ctrl_of(hand);
        d.ctrl_mut().copy_from_slice(&ctrl);
        d.mocap_pos_mut()[0] = [hand[0], hand[1], hand[2]];
        d.mocap_quat_mut()[0] = [hand[3], hand[4], hand[5], hand[6]];
        d.forward();
    }

    /// Deepest (hand–object, hand–hand) penetration among the current contacts, m (≥ 0).
    fn penetrations(&self, d: &Data) -> (f64, f64) {
        let m = self.scene.model();
        let bodyid = m.geom_bodyid();
        let (obj, hand_end) = (self.scene.object_body as i32, self.scene.mocap_body as i32);
        let (mut ho, mut hh) = (0.0f64, 0.0f64);
        for c in d.contact() {
            let (b1, b2) = (bodyid[c.geom[0] as usize], bodyid[c.geom[1] as usize]);
            let in_hand = |b: i32| b >= 0 && b < hand_end;
            if (in_hand(b1) && b2 == obj) || (in_hand(b2) && b1 == obj) {
                ho = ho.max(-c.dist);
            } else if in_hand(b1) && in_hand(b2) {
                hh = hh.max(-c.dist);
            }
        }
        (ho, hh)
    }

    /// One interpolation stage from `a` to `b`.
    fn interp_stage(
        &self,
        d: &mut Data,
        a: &[f64; QPOS_DIM],
        b: &[f64; QPOS_DIM],
        steps: &mut usize,
    ) {
        let n = self.cfg.interp_waypoints;
        let (ca, cb) = (self.scene.ctrl_of(a), self.scene.ctrl_of(b));
        for j in 1..=n {
            let t = j as f64 / n as f64;
            let (pos, quat) = interp_pose(&a[..7], &b[..7], t);
            d.mocap_pos_mut()[0] = pos;
            d.mocap_quat_mut()[0] = quat;
            for (c, (x, y)) in d.ctrl_mut().iter_mut().zip(ca.iter().zip(&cb)) {
                *c = x + (y - x) * t;
            }
            // DexGraspBench calls mj_forward after setting the targets; kept for fidelity.
            d.forward();
            for _ in 0..self.cfg.steps_per_waypoint {
                d.step();
            }
            *steps += self.cfg.steps_per_waypoint;
        }
    }

    /// Applies one direction's force and runs the checks. Returns (failed, Δpos, Δangle).
    fn hold(
        &self,
        d: &mut Data,
        dir: usize,
        initial: &[f64; 7],
        steps: &mut usize,
    ) -> (bool, f64, f64) {
        let f = self.cfg.force_per_kg * self.cfg.obj_mass_kg;
        let dv = DIRECTIONS[dir];
        d.xfrc_applied_mut()[self.scene.object_body] =
            [f * dv[0], f * dv[1], f * dv[2], 0.0, 0.0, 0.0];
        let (mut dp, mut da) = (0.0, 0.0);
        for _ in 0..self.cfg.checks {
            for _ in 0..self.cfg.steps_per_check {
                d.step();
            }
            *steps += self.cfg.steps_per_check;
            (dp, da) = delta_pose(initial, &self.object_pose(d));
            if !(dp < self.cfg.trans_threshold_m && da < self.cfg.angle_threshold_deg) {
                return (true, dp, da);
            }
        }
        (false, dp, da)
    }

    /// Runs the whole protocol on one grasp.
    pub fn evaluate(&self, g: &GraspRecord) -> Verdict {
        let mut d: Data = MjData::new(self.scene.model.clone());
        self.reset(&mut d, &g.pregrasp_qpos, &g.obj_pose);
        let (ho, hh) = self.penetrations(&d);
        let mut v = Verdict {
            success: false,
            delta_pos_m: REJECTED_DELTA,
            delta_angle_deg: REJECTED_DELTA,
            rejected_for_penetration: false,
            pregrasp_hand_object_penetration_m: ho,
            pregrasp_self_penetration_m: hh,
            failed_direction: None,
            steps: 0,
        };
        if ho > self.cfg.max_penetration_m || hh > self.cfg.max_penetration_m {
            v.rejected_for_penetration = true;
            return v;
        }
        let initial = self.object_pose(&d);
        let mut steps = 0;
        let approach = |d: &mut Data, steps: &mut usize| {
            self.reset(d, &g.pregrasp_qpos, &g.obj_pose);
            self.interp_stage(d, &g.pregrasp_qpos, &g.grasp_qpos, steps);
            self.interp_stage(d, &g.grasp_qpos, &g.squeeze_qpos, steps);
        };
        let approached = match self.cfg.approach {
            ApproachMode::Shared => {
                approach(&mut d, &mut steps);
                Some(d.clone())
            }
            ApproachMode::PerDirection => None,
        };
        let (mut dp, mut da) = (0.0, 0.0);
        for dir in 0..DIRECTIONS.len() {
            match &approached {
                Some(a) => a
                    .copy_to(&mut d)
                    .expect("the branch copy has the scene's own model"),
                None => approach(&mut d, &mut steps),
            }
            let (failed, p, a) = self.hold(&mut d, dir, &initial, &mut steps);
            (dp, da) = (p, a);
            if failed {
                v.failed_direction = Some(dir);
                break;
            }
        }
        v.success = v.failed_direction.is_none()
            && dp < self.cfg.trans_threshold_m
            && da < self.cfg.angle_threshold_deg;
        v.delta_pos_m = dp;
        v.delta_angle_deg = da;
        v.steps = steps;
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn delta_pose_matches_hand_computed_values() {
        let i = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0];
        let h = (10f64.to_radians() / 2.0).sin();
        let c = (10f64.to_radians() / 2.0).cos();
        let (dp, da) = delta_pose(&i, &[0.03, 0.04, 0.0, c, 0.0, 0.0, h]);
        assert_relative_eq!(dp, 0.05, epsilon = 1e-12);
        assert_relative_eq!(da, 10.0, epsilon = 1e-9);
        // No sign canonicalisation: -q reads as 350°, as DexGraspBench computes it.
        let (_, da) = delta_pose(&i, &[0.0, 0.0, 0.0, -c, 0.0, 0.0, -h]);
        assert_relative_eq!(da, 350.0, epsilon = 1e-9);
    }

    #[test]
    fn slerp_waypoints_end_at_the_target_and_take_the_short_arc() {
        let a = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0];
        let h = (100f64.to_radians() / 2.0).sin();
        let c = (100f64.to_radians() / 2.0).cos();
        // The target given with the negated sign: still a 100° turn, not 260°.
        let b = [0.1, 0.0, 0.0, -c, 0.0, 0.0, -h];
        let (p, q) = interp_pose(&a, &b, 0.5);
        assert_relative_eq!(p[0], 0.05, epsilon = 1e-12);
        let (_, ang) = delta_pose(&a, &[0.0, 0.0, 0.0, q[0], q[1], q[2], q[3]]);
        assert_relative_eq!(ang, 50.0, epsilon = 1e-9);
        let (_, q) = interp_pose(&a, &b, 1.0);
        let dot = q[0] * -c + q[3] * -h;
        assert_relative_eq!(dot.abs(), 1.0, epsilon = 1e-12);
    }
}
