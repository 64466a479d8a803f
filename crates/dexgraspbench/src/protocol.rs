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
//! 3. Success: no direction failed.
//!
//! The directions are tried in `cfg.direction_order` and a grasp stops at the first that
//! fails. Each direction starts from the same approached state, so the order changes neither
//! the verdict nor, on success, the reported Δ: that is +z's, DexGraspBench's last direction.
//! On failure the reported Δ is that of the failing direction found first in this order
//! (DexGraspBench's own order then reports exactly what it reports).

use crate::config::{ApproachMode, Direction, ProtocolConfig};
use crate::qpos::QPOS_DIM;
use crate::record::GraspRecord;
use crate::scene::DgbScene;
use mujoco_rs::prelude::*;
use nalgebra::{Quaternion, Vector3};
use odg_sim::SimError;
use odg_sim::fatal;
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
    /// Index into [`DIRECTIONS`] of the direction that failed, if any (the first failing one in
    /// `direction_order`).
    pub failed_direction: Option<usize>,
    /// `[Δpos m, Δangle °]` at the end of each direction, indexed like [`DIRECTIONS`]; `None`
    /// for directions not simulated (after a failure, or after a penetration rejection).
    pub direction_deltas: [Option<[f64; 2]>; 6],
    /// MuJoCo steps this evaluation simulated.
    pub steps: usize,
    /// A MuJoCo error that ended this grasp's rollout (naming the stage); the grasp then
    /// counts as a failure and the other grasps still run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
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

/// Rows `1..=n` of NumPy's `np.linspace(a, b, n + 1)` in f64, with NumPy's own arithmetic
/// (`j·step + a`, or `(j/n)·delta + a` when any step is zero; the last row is exactly `b`), so
/// the waypoints are bit-identical to DexGraspBench's.
fn linspace_f64(a: &[f64], b: &[f64], n: usize) -> Vec<Vec<f64>> {
    let delta: Vec<f64> = a.iter().zip(b).map(|(x, y)| y - x).collect();
    let step: Vec<f64> = delta.iter().map(|d| d / n as f64).collect();
    let any_zero = step.iter().any(|s| *s == 0.0);
    (1..=n)
        .map(|j| {
            if j == n {
                return b.to_vec();
            }
            (0..a.len())
                .map(|i| {
                    if any_zero {
                        (j as f64 / n as f64) * delta[i] + a[i]
                    } else {
                        j as f64 * step[i] + a[i]
                    }
                })
                .collect()
        })
        .collect()
}

/// [`linspace_f64`] in f32 arithmetic: NumPy interpolates in the dtype of its inputs, and
/// DexGraspBench interpolates the root position straight from the stored (BODex: float32) qpos.
fn linspace_f32(a: &[f64], b: &[f64], n: usize) -> Vec<Vec<f64>> {
    let a32: Vec<f32> = a.iter().map(|&x| x as f32).collect();
    let b32: Vec<f32> = b.iter().map(|&x| x as f32).collect();
    let delta: Vec<f32> = a32.iter().zip(&b32).map(|(x, y)| y - x).collect();
    let step: Vec<f32> = delta.iter().map(|d| d / n as f32).collect();
    let any_zero = step.iter().any(|s| *s == 0.0);
    (1..=n)
        .map(|j| {
            if j == n {
                return b32.iter().map(|&x| x as f64).collect();
            }
            (0..a.len())
                .map(|i| {
                    (if any_zero {
                        (j as f32 / n as f32) * delta[i] + a32[i]
                    } else {
                        j as f32 * step[i] + a32[i]
                    }) as f64
                })
                .collect()
        })
        .collect()
}

/// Quaternion helpers in SciPy's `Rotation` layout `[x, y, z, w]` and operation order, so the
/// slerp below reproduces `scipy.spatial.transform.Slerp` to the last bit.
mod scipy_rot {
    fn dot3(a: &[f64], b: &[f64]) -> f64 {
        a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    }
    fn norm3(a: &[f64]) -> f64 {
        dot3(a, a).sqrt()
    }
    fn normalize4(mut r: [f64; 4]) -> [f64; 4] {
        let n = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3]).sqrt();
        if n != 0.0 {
            for x in &mut r {
                *x /= n;
            }
        }
        r
    }
    /// `Rotation.from_quat(wxyz, scalar_first=True)` (normalised), as xyzw.
    pub fn from_wxyz(q: &[f64]) -> [f64; 4] {
        normalize4([q[1], q[2], q[3], q[0]])
    }
    /// `p * q` (SciPy normalises the product).
    pub fn compose(p: &[f64; 4], q: &[f64; 4]) -> [f64; 4] {
        let c = [
            p[1] * q[2] - p[2] * q[1],
            p[2] * q[0] - p[0] * q[2],
            p[0] * q[1] - p[1] * q[0],
        ];
        normalize4([
            p[3] * q[0] + q[3] * p[0] + c[0],
            p[3] * q[1] + q[3] * p[1] + c[1],
            p[3] * q[2] + q[3] * p[2] + c[2],
            p[3] * q[3] - p[0] * q[0] - p[1] * q[1] - p[2] * q[2],
        ])
    }
    /// `inv()`: SciPy negates the vector part.
    pub fn inv(q: &[f64; 4]) -> [f64; 4] {
        [-q[0], -q[1], -q[2], q[3]]
    }
    pub fn as_rotvec(q: &[f64; 4]) -> [f64; 3] {
        let q = if q[3] < 0.0 {
            [-q[0], -q[1], -q[2], -q[3]]
        } else {
            *q
        };
        let angle = 2.0 * norm3(&q).atan2(q[3]);
        let scale = if angle <= 1e-3 {
            let a2 = angle * angle;
            2.0 + a2 / 12.0 + 7.0 * a2 * a2 / 2880.0
        } else {
            angle / (angle / 2.0).sin()
        };
        [scale * q[0], scale * q[1], scale * q[2]]
    }
    pub fn from_rotvec(v: &[f64; 3]) -> [f64; 4] {
        let angle = norm3(v);
        let scale = if angle <= 1e-3 {
            let a2 = angle * angle;
            0.5 - a2 / 48.0 + a2 * a2 / 3840.0
        } else {
            (angle / 2.0).sin() / angle
        };
        [
            scale * v[0],
            scale * v[1],
            scale * v[2],
            (angle / 2.0).cos(),
        ]
    }
}

/// Rows `1..=n` of DexGraspBench's `interplote_pose` rotation part: SciPy's `Slerp` between
/// two `wxyz` quaternions at `np.linspace(0, 1, n + 1)[1:]`, returned as `wxyz`.
fn slerp_waypoints(qa_wxyz: &[f64], qb_wxyz: &[f64], n: usize) -> Vec<[f64; 4]> {
    let (qa, qb) = (scipy_rot::from_wxyz(qa_wxyz), scipy_rot::from_wxyz(qb_wxyz));
    let rotvec = scipy_rot::as_rotvec(&scipy_rot::compose(&scipy_rot::inv(&qa), &qb));
    let times = linspace_f64(&[0.0], &[1.0], n);
    times
        .iter()
        .map(|t| {
            let t = t[0];
            let q = scipy_rot::compose(
                &qa,
                &scipy_rot::from_rotvec(&[rotvec[0] * t, rotvec[1] * t, rotvec[2] * t]),
            );
            [q[3], q[0], q[1], q[2]]
        })
        .collect()
}

type Data = MjData<Arc<MjModel>>;

/// What [`Evaluator::hold_trajectories`] records.
#[derive(Clone, Debug, Serialize)]
pub struct HoldTrajectories {
    /// Object pose after the reset to the pregrasp, `[x y z qw qx qy qz]`.
    pub initial: [f64; 7],
    /// Steps of the two interpolation stages.
    pub approach_steps: usize,
    /// Per direction (indexed like [`DIRECTIONS`]), the object pose after each check.
    pub per_direction: Vec<Vec<[f64; 7]>>,
}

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
    fn reset(
        &self,
        d: &mut Data,
        hand: &[f64; QPOS_DIM],
        obj_pose: &[f64; 7],
    ) -> Result<(), SimError> {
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
        fatal::forward(d, "reset to the pregrasp")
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

    /// One interpolation stage from `a` to `b` (DexGraspBench's `control_hand_with_interp`).
    fn interp_stage(
        &self,
        d: &mut Data,
        a: &[f64; QPOS_DIM],
        b: &[f64; QPOS_DIM],
        steps: &mut usize,
    ) -> Result<(), SimError> {
        let n = self.cfg.interp_waypoints;
        let pos = if self.cfg.root_position_interp_f32 {
            linspace_f32(&a[..3], &b[..3], n)
        } else {
            linspace_f64(&a[..3], &b[..3], n)
        };
        let quat = slerp_waypoints(&a[3..7], &b[3..7], n);
        let ctrl = linspace_f64(&self.scene.ctrl_of(a), &self.scene.ctrl_of(b), n);
        for j in 0..n {
            d.mocap_pos_mut()[0] = [pos[j][0], pos[j][1], pos[j][2]];
            d.mocap_quat_mut()[0] = quat[j];
            d.ctrl_mut().copy_from_slice(&ctrl[j]);
            // DexGraspBench calls mj_forward after setting the targets; kept for fidelity.
            fatal::forward(d, "interpolation")?;
            for _ in 0..self.cfg.steps_per_waypoint {
                fatal::step(d, "interpolation")?;
            }
            *steps += self.cfg.steps_per_waypoint;
        }
        Ok(())
    }

    /// Applies one direction's force and runs the checks. Returns (failed, Δpos, Δangle).
    fn hold(
        &self,
        d: &mut Data,
        dir: usize,
        initial: &[f64; 7],
        steps: &mut usize,
    ) -> Result<(bool, f64, f64), SimError> {
        let f = self.cfg.force_per_kg * self.cfg.obj_mass_kg;
        let dv = DIRECTIONS[dir];
        d.xfrc_applied_mut()[self.scene.object_body] =
            [f * dv[0], f * dv[1], f * dv[2], 0.0, 0.0, 0.0];
        let (mut dp, mut da) = (0.0, 0.0);
        let mut previous = *initial;
        for check in 0..self.cfg.checks {
            for _ in 0..self.cfg.steps_per_check {
                fatal::step(d, DIRECTION_NAMES[dir])?;
            }
            *steps += self.cfg.steps_per_check;
            let now = self.object_pose(d);
            (dp, da) = delta_pose(initial, &now);
            if !(dp < self.cfg.trans_threshold_m && da < self.cfg.angle_threshold_deg) {
                return Ok((true, dp, da));
            }
            if let Some(st) = &self.cfg.settled_stop {
                let (creep_m, creep_deg) = delta_pose(&previous, &now);
                // Rotation from delta_pose reads near 360° for a sign-flipped quaternion.
                let creep_deg = creep_deg.min(360.0 - creep_deg);
                let left = (self.cfg.checks - 1 - check) as f64;
                if check + 1 >= st.min_checks
                    && creep_m <= st.max_creep_m
                    && creep_deg <= st.max_creep_deg
                    && dp + left * creep_m < self.cfg.trans_threshold_m
                    && da + left * creep_deg < self.cfg.angle_threshold_deg
                {
                    return Ok((false, dp, da));
                }
            }
            previous = now;
        }
        Ok((false, dp, da))
    }

    /// Diagnostic: the object pose after the reset, each interpolation stage and the first
    /// check of direction −x, with the first waypoint values, for comparing step by step with
    /// another implementation.
    ///
    /// # Errors
    /// A MuJoCo error during the rollout, naming the stage.
    pub fn trace(&self, g: &GraspRecord) -> Result<Vec<(String, Vec<f64>)>, SimError> {
        let mut d: Data = MjData::new(self.scene.model.clone());
        let mut out = Vec::new();
        let mut steps = 0;
        self.reset(&mut d, &g.pregrasp_qpos, &g.obj_pose)?;
        out.push(("ctrl0".into(), d.ctrl().to_vec()));
        let n = self.cfg.interp_waypoints;
        let pos = if self.cfg.root_position_interp_f32 {
            linspace_f32(&g.pregrasp_qpos[..3], &g.grasp_qpos[..3], n)
        } else {
            linspace_f64(&g.pregrasp_qpos[..3], &g.grasp_qpos[..3], n)
        };
        let quat = slerp_waypoints(&g.pregrasp_qpos[3..7], &g.grasp_qpos[3..7], n);
        out.push((
            "pose_interp[2]".into(),
            pos[2].iter().chain(quat[2].iter()).copied().collect(),
        ));
        let ctrl = linspace_f64(
            &self.scene.ctrl_of(&g.pregrasp_qpos),
            &self.scene.ctrl_of(&g.grasp_qpos),
            n,
        );
        for j in 0..n {
            out.push((
                format!("wp{j}"),
                pos[j]
                    .iter()
                    .chain(quat[j].iter())
                    .chain(ctrl[j].iter())
                    .copied()
                    .collect(),
            ));
        }
        self.interp_stage(&mut d, &g.pregrasp_qpos, &g.grasp_qpos, &mut steps)?;
        out.push(("after stage1 obj".into(), self.object_pose(&d).to_vec()));
        out.push(("after stage1 hand".into(), d.qpos()[..3].to_vec()));
        self.interp_stage(&mut d, &g.grasp_qpos, &g.squeeze_qpos, &mut steps)?;
        out.push(("after stage2 obj".into(), self.object_pose(&d).to_vec()));
        let f = self.cfg.force_per_kg * self.cfg.obj_mass_kg;
        d.xfrc_applied_mut()[self.scene.object_body] = [-f, 0.0, 0.0, 0.0, 0.0, 0.0];
        for _ in 0..self.cfg.steps_per_check {
            fatal::step(&mut d, "-x")?;
        }
        out.push(("after 50 obj".into(), self.object_pose(&d).to_vec()));
        Ok(out)
    }

    /// Diagnostic: the object pose at every check of every direction, each run through all
    /// `checks` whatever happens (no threshold or settled stop), from one shared approach.
    /// `None` when the pregrasp is rejected for penetration. From these poses the verdict of any
    /// direction order and any early-stop rule can be worked out without simulating again.
    ///
    /// # Errors
    /// A MuJoCo error during the rollout, naming the stage.
    pub fn hold_trajectories(&self, g: &GraspRecord) -> Result<Option<HoldTrajectories>, SimError> {
        let mut d: Data = MjData::new(self.scene.model.clone());
        self.reset(&mut d, &g.pregrasp_qpos, &g.obj_pose)?;
        let (ho, hh) = self.penetrations(&d);
        if ho > self.cfg.max_penetration_m || hh > self.cfg.max_penetration_m {
            return Ok(None);
        }
        let initial = self.object_pose(&d);
        let mut approach_steps = 0;
        self.interp_stage(&mut d, &g.pregrasp_qpos, &g.grasp_qpos, &mut approach_steps)?;
        self.interp_stage(&mut d, &g.grasp_qpos, &g.squeeze_qpos, &mut approach_steps)?;
        let approached = d.clone();
        let f = self.cfg.force_per_kg * self.cfg.obj_mass_kg;
        let mut per_direction = Vec::with_capacity(DIRECTIONS.len());
        for dv in DIRECTIONS {
            approached
                .copy_to(&mut d)
                .expect("the branch copy has the scene's own model");
            d.xfrc_applied_mut()[self.scene.object_body] =
                [f * dv[0], f * dv[1], f * dv[2], 0.0, 0.0, 0.0];
            let mut poses = Vec::with_capacity(self.cfg.checks);
            for _ in 0..self.cfg.checks {
                for _ in 0..self.cfg.steps_per_check {
                    fatal::step(&mut d, "hold")?;
                }
                poses.push(self.object_pose(&d));
            }
            per_direction.push(poses);
        }
        Ok(Some(HoldTrajectories {
            initial,
            approach_steps,
            per_direction,
        }))
    }

    /// Runs the whole protocol on one grasp. A MuJoCo error during the rollout makes the
    /// verdict a failure carrying the error (the directions simulated before it keep their
    /// deltas); it does not end the process.
    pub fn evaluate(&self, g: &GraspRecord) -> Verdict {
        let mut v = Verdict {
            success: false,
            delta_pos_m: REJECTED_DELTA,
            delta_angle_deg: REJECTED_DELTA,
            rejected_for_penetration: false,
            pregrasp_hand_object_penetration_m: 0.0,
            pregrasp_self_penetration_m: 0.0,
            failed_direction: None,
            direction_deltas: [None; 6],
            steps: 0,
            error: None,
        };
        if let Err(e) = self.run_protocol(g, &mut v) {
            v.success = false;
            v.error = Some(e.to_string());
        }
        v
    }

    /// The protocol's rollout, filling `v` as it goes.
    fn run_protocol(&self, g: &GraspRecord, v: &mut Verdict) -> Result<(), SimError> {
        let mut d: Data = MjData::new(self.scene.model.clone());
        self.reset(&mut d, &g.pregrasp_qpos, &g.obj_pose)?;
        let (ho, hh) = self.penetrations(&d);
        v.pregrasp_hand_object_penetration_m = ho;
        v.pregrasp_self_penetration_m = hh;
        if ho > self.cfg.max_penetration_m || hh > self.cfg.max_penetration_m {
            v.rejected_for_penetration = true;
            return Ok(());
        }
        let initial = self.object_pose(&d);
        let mut steps = 0;
        let approach = |d: &mut Data, steps: &mut usize| -> Result<(), SimError> {
            self.reset(d, &g.pregrasp_qpos, &g.obj_pose)?;
            self.interp_stage(d, &g.pregrasp_qpos, &g.grasp_qpos, steps)?;
            self.interp_stage(d, &g.grasp_qpos, &g.squeeze_qpos, steps)
        };
        let approached = match self.cfg.approach {
            ApproachMode::Shared => {
                approach(&mut d, &mut steps)?;
                Some(d.clone())
            }
            ApproachMode::PerDirection => None,
        };
        for dir in self.cfg.direction_order.map(Direction::index) {
            match &approached {
                Some(a) => a
                    .copy_to(&mut d)
                    .expect("the branch copy has the scene's own model"),
                None => approach(&mut d, &mut steps)?,
            }
            let held = self.hold(&mut d, dir, &initial, &mut steps);
            v.steps = steps;
            let (failed, p, a) = held?;
            v.direction_deltas[dir] = Some([p, a]);
            if failed {
                v.failed_direction = Some(dir);
                break;
            }
        }
        // DexGraspBench reports the last simulated state: on success that of its last
        // direction (+z), on failure that of the failing one.
        let reported = v.failed_direction.unwrap_or(DIRECTIONS.len() - 1);
        let [dp, da] = v.direction_deltas[reported].expect("the reported direction ran");
        v.success = v.failed_direction.is_none()
            && dp < self.cfg.trans_threshold_m
            && da < self.cfg.angle_threshold_deg;
        v.delta_pos_m = dp;
        v.delta_angle_deg = da;
        v.steps = steps;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// A MuJoCo error in one grasp's rollout (here: the data arena of a real peer scene shrunk
    /// to 16 kB) is that grasp's failed verdict naming the stage, and the same thread then
    /// evaluates the grasp normally in the intact scene.
    #[test]
    fn a_mujoco_error_is_a_failed_verdict_and_the_next_grasp_still_runs() {
        use crate::{ObjectAssets, PeerData};
        let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../../shared/peer/dexgraspbench-example");
        let data = PeerData::try_load(&dir).expect("the shared peer data beside the checkout");
        let cfg = ProtocolConfig::default();
        // A grasp the peer judged successful, so that the intact rollout runs every direction.
        let i = (0..data.grasps.len())
            .find(|&i| {
                data.records[i]
                    .dexgraspbench
                    .as_ref()
                    .is_some_and(|v| v.success)
            })
            .expect("the peer data has a successful grasp");
        let g = &data.grasps[i];
        let assets = ObjectAssets::try_load(&g.obj_path, cfg.piece_order).unwrap();
        let scene = DgbScene::try_build(&data.hand_xml, &assets, g.obj_scale, &cfg).unwrap();
        let mut small = (*scene.model).clone();
        // SAFETY: only the arena size the next MjData allocates is changed.
        unsafe { small.ffi_mut().narena = 16 * 1024 };
        let starved = DgbScene {
            model: Arc::new(small),
            ctrl_from_joints: scene.ctrl_from_joints.clone(),
            ..scene
        };
        let v = Evaluator::new(&starved, &cfg).evaluate(g);
        let error = v
            .error
            .clone()
            .expect("16 kB of arena overflows in the rollout");
        eprintln!("{error}");
        assert!(!v.success, "a grasp whose rollout failed is not a success");
        assert!(
            ["reset", "interpolation", "-x", "+x", "-y", "+y", "-z", "+z"]
                .iter()
                .any(|stage| error.contains(stage)),
            "the error names the stage: {error}"
        );
        let scene = DgbScene::try_build(&data.hand_xml, &assets, g.obj_scale, &cfg).unwrap();
        let ok = Evaluator::new(&scene, &cfg).evaluate(g);
        assert_eq!(ok.error, None);
        assert!(
            ok.success,
            "the intact scene gives the peer's verdict: {ok:?}"
        );
    }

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
        let a = [1.0, 0.0, 0.0, 0.0];
        let h = (100f64.to_radians() / 2.0).sin();
        let c = (100f64.to_radians() / 2.0).cos();
        // The target given with the negated sign: still a 100° turn, not 260°.
        let b = [-c, 0.0, 0.0, -h];
        let w = slerp_waypoints(&a, &b, 10);
        assert_eq!(w.len(), 10);
        let i = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0];
        let (_, ang) = delta_pose(&i, &[0.0, 0.0, 0.0, w[4][0], w[4][1], w[4][2], w[4][3]]);
        assert_relative_eq!(ang.min(360.0 - ang), 50.0, epsilon = 1e-9);
        let dot = w[9][0] * -c + w[9][3] * -h;
        assert_relative_eq!(dot.abs(), 1.0, epsilon = 1e-12);
    }

    #[test]
    fn linspace_matches_numpy_rounding() {
        // np.linspace(0, 1, 11)[1:][2] == 0.30000000000000004 (3 * 0.1), not 0.3.
        let t = linspace_f64(&[0.0], &[1.0], 10);
        assert_eq!(t[2][0], 3.0 * 0.1);
        assert_ne!(t[2][0], 0.3);
        assert_eq!(t[9][0], 1.0);
        // Any zero step switches NumPy to (j/n)·delta for every entry.
        let t = linspace_f64(&[0.0, 5.0], &[1.0, 5.0], 10);
        assert_eq!(t[2], vec![(3.0 / 10.0) * 1.0 + 0.0, 5.0]);
        assert_ne!(t[2][0], 3.0 * 0.1);
        // f32 arithmetic: values are f32-representable.
        let t = linspace_f32(&[0.1], &[0.7], 10);
        assert_eq!(
            t[4][0],
            (5.0f32 * ((0.7f32 - 0.1f32) / 10.0) + 0.1f32) as f64
        );
    }
}
