//! [`Simulator`]: the scenes of one object with the Shadow Hand, and the protocols over them.

use crate::config::SimConfig;
use crate::error::SimError;
use crate::hand_mjcf::ShadowHandMjcf;
use crate::object::ObjectShape;
use crate::result::{
    Direction, DirectionOutcome, GraspEvaluation, PaperOutcome, Protocol, SixDirOutcome,
};
use crate::rollout::{Rollout, lerp_joints, lerp_pose};
use crate::scene::{ObjectMotion, Scene};
use odg_core::grasp_file::ParsedGrasp;
use odg_core::math::{Iso3, Vec3};
use odg_core::{GraspAction, Mesh, NUM_FINGER_JOINTS};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The compiled scenes of one object: gravity on (paper), gravity off (six-direction), object
/// fixed (settling). Immutable and `Sync`: share it across threads; each worker makes its own
/// MuJoCo data.
#[derive(Debug)]
pub struct Simulator {
    config: SimConfig,
    object: ObjectShape,
    paper: Scene,
    six_dir: Scene,
    settle: Scene,
}

/// A grasp ready to simulate: root poses decoded, joints clamped into their limits.
#[derive(Clone, Debug)]
struct PreparedGrasp {
    pre_root: Iso3,
    pre_joints: [f64; NUM_FINGER_JOINTS],
    grasp_root: Iso3,
    grasp_joints: [f64; NUM_FINGER_JOINTS],
    squeeze_root: Iso3,
    squeeze_joints: [f64; NUM_FINGER_JOINTS],
    has_squeeze: bool,
    warnings: Vec<String>,
}

/// The result of settling one pose.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SettleOutcome {
    /// The settled grasp: the root unchanged, the joints where the drives came to rest.
    pub settled: GraspAction,
    /// Deepest hand–object penetration after settling, metres.
    pub penetration_m: f64,
    /// Deepest hand–object penetration before settling, metres.
    pub initial_penetration_m: f64,
    /// Joints clamped into their limits on input.
    pub warnings: Vec<String>,
}

impl Simulator {
    /// Builds the scenes of `object` (metres, object frame) with the Shadow Hand installed
    /// by `bash scripts/setup`.
    pub fn try_new(object: &Mesh, config: &SimConfig) -> Result<Self, SimError> {
        let hand = ShadowHandMjcf::try_load_default()?;
        Self::try_with_hand(&hand, object, config)
    }

    /// Builds the scenes of `object` with an already loaded hand.
    pub fn try_with_hand(
        hand: &ShadowHandMjcf,
        object: &Mesh,
        config: &SimConfig,
    ) -> Result<Self, SimError> {
        config.validate()?;
        let shape = ObjectShape::try_from_mesh(object, &config.object)?;
        let g = config.paper.gravity_mps2;
        let paper = Scene::try_build(
            "paper",
            Some(hand),
            &shape,
            ObjectMotion::Free { gravity_mps2: g },
            config,
        )?;
        let six_dir = Scene::try_build(
            "six-direction",
            Some(hand),
            &shape,
            ObjectMotion::Free { gravity_mps2: 0.0 },
            config,
        )?;
        let settle = Scene::try_build("settle", Some(hand), &shape, ObjectMotion::Fixed, config)?;
        Ok(Simulator {
            config: config.clone(),
            object: shape,
            paper,
            six_dir,
            settle,
        })
    }

    /// The settings the scenes were built with.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// The object's collision pieces and mass properties.
    pub fn object(&self) -> &ObjectShape {
        &self.object
    }

    /// The scene of the paper's protocol (gravity on).
    pub fn paper_scene(&self) -> &Scene {
        &self.paper
    }

    /// The scene of the six-direction protocol (gravity off).
    pub fn six_dir_scene(&self) -> &Scene {
        &self.six_dir
    }

    /// The scene of settling (object fixed).
    pub fn settle_scene(&self) -> &Scene {
        &self.settle
    }

    /// Evaluates one grasp under `protocol`. Never panics on bad numbers: an invalid grasp or
    /// a diverged simulation is a failed [`GraspEvaluation`] with `error` set.
    pub fn evaluate(
        &self,
        index: usize,
        grasp: &ParsedGrasp,
        protocol: Protocol,
    ) -> GraspEvaluation {
        let mut paper = protocol.runs_paper().then(|| Rollout::new(&self.paper));
        let mut six = protocol.runs_six_dir().then(|| Rollout::new(&self.six_dir));
        self.evaluate_with(index, grasp, paper.as_mut(), six.as_mut())
    }

    /// Evaluates many grasps on all rayon threads (one MuJoCo data per worker). The result
    /// is the same for any number of threads: every grasp starts from a full reset.
    pub fn evaluate_batch(
        &self,
        grasps: &[ParsedGrasp],
        protocol: Protocol,
    ) -> Vec<GraspEvaluation> {
        grasps
            .par_iter()
            .enumerate()
            .map_init(
                || {
                    (
                        protocol.runs_paper().then(|| Rollout::new(&self.paper)),
                        protocol.runs_six_dir().then(|| Rollout::new(&self.six_dir)),
                    )
                },
                |(paper, six), (i, g)| self.evaluate_with(i, g, paper.as_mut(), six.as_mut()),
            )
            .collect()
    }

    /// [`Simulator::evaluate_batch`] with a progress bar on stderr (`label` before it; hidden
    /// when stderr is not a terminal).
    pub fn evaluate_batch_with_progress(
        &self,
        grasps: &[ParsedGrasp],
        protocol: Protocol,
        label: &str,
    ) -> Vec<GraspEvaluation> {
        let bar = indicatif::ProgressBar::new(grasps.len() as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{msg} [{bar:30}] {pos}/{len} grasps, {per_sec}, eta {eta}",
            )
            .expect("the template is valid")
            .progress_chars("=> "),
        );
        bar.set_message(label.to_string());
        let out = grasps
            .par_iter()
            .enumerate()
            .map_init(
                || {
                    (
                        protocol.runs_paper().then(|| Rollout::new(&self.paper)),
                        protocol.runs_six_dir().then(|| Rollout::new(&self.six_dir)),
                    )
                },
                |(paper, six), (i, g)| {
                    let e = self.evaluate_with(i, g, paper.as_mut(), six.as_mut());
                    bar.inc(1);
                    e
                },
            )
            .collect();
        bar.finish_and_clear();
        out
    }

    fn evaluate_with(
        &self,
        index: usize,
        grasp: &ParsedGrasp,
        paper: Option<&mut Rollout>,
        six: Option<&mut Rollout>,
    ) -> GraspEvaluation {
        let prepared = match self.prepare(grasp) {
            Ok(p) => p,
            Err(e) => return GraspEvaluation::from_error(index, e.to_string()),
        };
        let mut out = GraspEvaluation {
            index,
            initial_penetration_m: None,
            paper: None,
            six_dir: None,
            warnings: prepared.warnings.clone(),
            error: None,
        };
        if let Some(r) = paper {
            match self.run_paper(r, &prepared) {
                Ok((o, pen)) => {
                    out.paper = Some(o);
                    out.initial_penetration_m.get_or_insert(pen);
                }
                Err(e) => {
                    out.error = Some(e.to_string());
                    return out;
                }
            }
        }
        if let Some(r) = six {
            match self.run_six_dir(r, &prepared) {
                Ok((o, pen)) => {
                    out.six_dir = Some(o);
                    // The six-direction protocol starts at the pregrasp: report that one.
                    out.initial_penetration_m = Some(pen);
                }
                Err(e) => {
                    out.six_dir = None;
                    out.error = Some(e.to_string());
                }
            }
        }
        out
    }

    /// Validates numbers and rotations, fills a missing pregrasp / squeeze with the grasp, and
    /// clamps joints into their limits with a warning each.
    fn prepare(&self, g: &ParsedGrasp) -> Result<PreparedGrasp, SimError> {
        let limits = &self.paper.finger_range_rad;
        let names = &self.paper.finger_names;
        let mut warnings = Vec::new();
        let mut decode =
            |a: &GraspAction, what: &str| -> Result<(Iso3, [f64; NUM_FINGER_JOINTS]), SimError> {
                let v = a.to_vec();
                if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                    return Err(SimError::InvalidGrasp {
                        what: what.into(),
                        reason: format!("entry {i} of the 31 action numbers is not finite ({x})"),
                    });
                }
                let root = a.try_root_pose().map_err(|e| SimError::InvalidGrasp {
                    what: what.into(),
                    reason: e.to_string(),
                })?;
                let joints = clamp_joints(&a.joints_rad, limits, names, what, &mut warnings);
                Ok((root, joints))
            };
        let (grasp_root, grasp_joints) = decode(&g.grasp, "grasp")?;
        let (pre_root, pre_joints) = match &g.pregrasp {
            Some(p) => decode(p, "pregrasp")?,
            None => (grasp_root, grasp_joints),
        };
        let (squeeze_root, squeeze_joints) = match &g.squeeze {
            Some(s) => decode(s, "squeeze")?,
            None => (grasp_root, grasp_joints),
        };
        Ok(PreparedGrasp {
            pre_root,
            pre_joints,
            grasp_root,
            grasp_joints,
            squeeze_root,
            squeeze_joints,
            has_squeeze: g.squeeze.is_some(),
            warnings,
        })
    }

    fn steps_for(&self, seconds: f64) -> u32 {
        (seconds / self.config.physics.timestep_s).round().max(1.0) as u32
    }

    /// The paper's protocol. Returns the outcome and the initial penetration.
    fn run_paper(
        &self,
        r: &mut Rollout,
        g: &PreparedGrasp,
    ) -> Result<(PaperOutcome, f64), SimError> {
        let c = &self.config.paper;
        r.reset(&g.grasp_root, &g.grasp_joints)?;
        let penetration = r.hand_object_penetration_m();
        let start = r.object_state();
        let total = self.steps_for(c.duration_s);
        let mut done = 0u32;
        if c.use_squeeze && g.has_squeeze {
            // The same linear ramp as DexGraspBench's grasp → squeeze stage, inside the 2 s.
            for w in 1..=c.squeeze_waypoints {
                if done >= total {
                    break;
                }
                let t = w as f64 / c.squeeze_waypoints as f64;
                r.set_root(&lerp_pose(&g.grasp_root, &g.squeeze_root, t));
                r.set_targets(&lerp_joints(&g.grasp_joints, &g.squeeze_joints, t));
                let n = c.steps_per_waypoint.min(total - done);
                r.step_n(n, "the paper protocol's squeeze ramp")?;
                done += n;
            }
        }
        if c.stop_when_dropped {
            // Same steps as below, in chunks, stopping once the object has dropped.
            let chunk = c.steps_per_waypoint.max(1);
            while done < total {
                let n = chunk.min(total - done);
                r.step_n(n, "the paper protocol's rollout")?;
                done += n;
                if r.object_state().displacement_m(&start) >= c.max_displacement_m {
                    break;
                }
            }
        } else {
            r.step_n(total - done, "the paper protocol's rollout")?;
        }
        let end = r.object_state();
        let displacement_m = end.displacement_m(&start);
        Ok((
            PaperOutcome {
                success: displacement_m < c.max_displacement_m,
                displacement_m,
                rotation_deg: end.rotation_deg(&start),
                final_contacts: r.hand_object_contacts(),
            },
            penetration,
        ))
    }

    /// The six-direction protocol. Returns the outcome and the initial penetration.
    fn run_six_dir(
        &self,
        r: &mut Rollout,
        g: &PreparedGrasp,
    ) -> Result<(SixDirOutcome, f64), SimError> {
        let c = &self.config.six_dir;
        r.reset(&g.pre_root, &g.pre_joints)?;
        let penetration = r.hand_object_penetration_m();
        if penetration > c.max_initial_penetration_m {
            return Ok((
                SixDirOutcome {
                    success: false,
                    rejected_for_penetration: true,
                    displacement_m: 0.0,
                    rotation_deg: 0.0,
                    directions: Vec::new(),
                },
                penetration,
            ));
        }
        let force_n = c.force_per_kg_n * self.object.mass.mass_kg;
        let checks = self.steps_for(c.duration_s).div_ceil(c.check_every_steps);
        let mut directions = Vec::with_capacity(6);
        for dir in Direction::ALL {
            r.reset(&g.pre_root, &g.pre_joints)?;
            // Two separate linear stages, as DexGraspBench (merging them lowers success).
            for (from_root, from_q, to_root, to_q) in [
                (&g.pre_root, &g.pre_joints, &g.grasp_root, &g.grasp_joints),
                (
                    &g.grasp_root,
                    &g.grasp_joints,
                    &g.squeeze_root,
                    &g.squeeze_joints,
                ),
            ] {
                for w in 1..=c.waypoints {
                    let t = w as f64 / c.waypoints as f64;
                    r.set_root(&lerp_pose(from_root, to_root, t));
                    r.set_targets(&lerp_joints(from_q, to_q, t));
                    r.step_n(c.steps_per_waypoint, "the six-direction approach")?;
                }
            }
            let start = r.object_state();
            r.set_object_force(Vec3::from(dir.unit()) * force_n);
            let mut outcome = DirectionOutcome {
                direction: dir,
                success: true,
                displacement_m: 0.0,
                rotation_deg: 0.0,
            };
            for _ in 0..checks {
                r.step_n(c.check_every_steps, "the six-direction hold")?;
                let now = r.object_state();
                outcome.displacement_m = outcome.displacement_m.max(now.displacement_m(&start));
                outcome.rotation_deg = outcome.rotation_deg.max(now.rotation_deg(&start));
                if outcome.displacement_m >= c.max_displacement_m
                    || outcome.rotation_deg >= c.max_rotation_deg
                {
                    outcome.success = false;
                    break;
                }
            }
            r.set_object_force(Vec3::zeros());
            let failed = !outcome.success;
            directions.push(outcome);
            if failed && c.stop_at_first_failure {
                break;
            }
        }
        Ok((
            SixDirOutcome {
                success: directions.iter().all(|d| d.success),
                rejected_for_penetration: false,
                displacement_m: directions
                    .iter()
                    .map(|d| d.displacement_m)
                    .fold(0.0, f64::max),
                rotation_deg: directions
                    .iter()
                    .map(|d| d.rotation_deg)
                    .fold(0.0, f64::max),
                directions,
            },
            penetration,
        ))
    }

    /// Settles one pose: the object fixed, the root held at `pose`'s root, the fingers started
    /// at and driven to `pose`'s joints for [`crate::config::SettleConfig::steps`] steps
    /// (300). Contacts push penetrating links out until drive torque and contact force
    /// balance. Returns the settled joints (root unchanged) and the remaining penetration.
    pub fn settle(&self, pose: &GraspAction) -> Result<SettleOutcome, SimError> {
        let mut r = Rollout::new(&self.settle);
        self.settle_with(&mut r, pose)
    }

    /// [`Simulator::settle`] over many poses on all rayon threads; per-pose results.
    pub fn settle_batch(&self, poses: &[GraspAction]) -> Vec<Result<SettleOutcome, SimError>> {
        poses
            .par_iter()
            .map_init(|| Rollout::new(&self.settle), |r, p| self.settle_with(r, p))
            .collect()
    }

    /// Drives the fingers towards `targets` from `pose` in the fixed-object scene for `steps`
    /// steps and returns the joints reached: used to close a hand onto the object.
    pub fn drive_to_targets(
        &self,
        pose: &GraspAction,
        targets_rad: &[f64; NUM_FINGER_JOINTS],
        steps: u32,
    ) -> Result<SettleOutcome, SimError> {
        let parsed = ParsedGrasp {
            grasp: *pose,
            pregrasp: None,
            squeeze: None,
        };
        let g = self.prepare(&parsed)?;
        let mut warnings = g.warnings;
        let targets = clamp_joints(
            targets_rad,
            &self.settle.finger_range_rad,
            &self.settle.finger_names,
            "targets",
            &mut warnings,
        );
        let mut r = Rollout::new(&self.settle);
        r.reset(&g.grasp_root, &g.grasp_joints)?;
        let initial_penetration_m = r.hand_object_penetration_m();
        r.set_targets(&targets);
        r.step_n(steps, "driving to targets")?;
        r.forward("driving to targets")?;
        Ok(SettleOutcome {
            settled: GraspAction {
                joints_rad: r.finger_joints(),
                ..*pose
            },
            penetration_m: r.hand_object_penetration_m(),
            initial_penetration_m,
            warnings,
        })
    }

    /// Closes the hand onto the (fixed) object: starting at `pose`, every finger joint's drive
    /// target moves towards `closing_targets_rad` by `step_rad` every `steps_per_increment`
    /// steps, and stops (holding the angle it has reached) once the link it moves, or any link
    /// beyond it, touches the object. Runs until every joint has stopped or reached its target
    /// (at most `max_increments` increments), then lets the hand rest 50 steps.
    ///
    /// Returns the pose at contact (root unchanged) and, per joint, whether contact stopped it.
    pub fn close_until_contact(
        &self,
        pose: &GraspAction,
        closing_targets_rad: &[f64; NUM_FINGER_JOINTS],
        step_rad: f64,
        steps_per_increment: u32,
        max_increments: u32,
    ) -> Result<(SettleOutcome, [bool; NUM_FINGER_JOINTS]), SimError> {
        let parsed = ParsedGrasp {
            grasp: *pose,
            pregrasp: None,
            squeeze: None,
        };
        let g = self.prepare(&parsed)?;
        let mut warnings = g.warnings;
        let scene = &self.settle;
        let goal = clamp_joints(
            closing_targets_rad,
            &scene.finger_range_rad,
            &scene.finger_names,
            "targets",
            &mut warnings,
        );
        let model = &scene.model;
        let parent = model.body_parentid();
        let joint_body: Vec<i32> = scene
            .finger_joint_ids
            .iter()
            .map(|&j| model.jnt_bodyid()[j])
            .collect();
        // Is `body` the joint's body or below it?
        let moved_by = |body: i32, k: usize| {
            let mut b = body;
            while b > 0 {
                if b == joint_body[k] {
                    return true;
                }
                b = parent[b as usize];
            }
            false
        };
        let mut r = Rollout::new(scene);
        r.reset(&g.grasp_root, &g.grasp_joints)?;
        let initial_penetration_m = r.hand_object_penetration_m();
        let mut targets = g.grasp_joints;
        let mut stopped = [false; NUM_FINGER_JOINTS];
        let geom_body = model.geom_bodyid();
        let object = scene.object_body as i32;
        for _ in 0..max_increments {
            let touching: Vec<i32> = r
                .data
                .contact()
                .iter()
                .filter(|c| c.dist < 0.0)
                .filter_map(|c| {
                    let (b1, b2) = (geom_body[c.geom1 as usize], geom_body[c.geom2 as usize]);
                    if b1 == object && b2 != object {
                        Some(b2)
                    } else if b2 == object && b1 != object {
                        Some(b1)
                    } else {
                        None
                    }
                })
                .collect();
            let now = r.finger_joints();
            let mut moving = false;
            for k in 0..NUM_FINGER_JOINTS {
                if stopped[k] {
                    continue;
                }
                if touching.iter().any(|&b| moved_by(b, k)) {
                    stopped[k] = true;
                    targets[k] = now[k];
                    continue;
                }
                let d = goal[k] - targets[k];
                if d.abs() > 1e-12 {
                    targets[k] += d.clamp(-step_rad, step_rad);
                    moving = true;
                }
            }
            r.set_targets(&targets);
            if !moving {
                break;
            }
            r.step_n(steps_per_increment, "closing onto the object")?;
        }
        r.step_n(50, "resting after closing")?;
        r.forward("resting after closing")?;
        let settled = clamp_joints(
            &r.finger_joints(),
            &scene.finger_range_rad,
            &scene.finger_names,
            "settled",
            &mut Vec::new(),
        );
        Ok((
            SettleOutcome {
                settled: GraspAction {
                    joints_rad: settled,
                    ..*pose
                },
                penetration_m: r.hand_object_penetration_m(),
                initial_penetration_m,
                warnings,
            },
            stopped,
        ))
    }

    fn settle_with(&self, r: &mut Rollout, pose: &GraspAction) -> Result<SettleOutcome, SimError> {
        let parsed = ParsedGrasp {
            grasp: *pose,
            pregrasp: None,
            squeeze: None,
        };
        let g = self.prepare(&parsed)?;
        r.reset(&g.grasp_root, &g.grasp_joints)?;
        let initial_penetration_m = r.hand_object_penetration_m();
        r.step_n(self.config.settle.steps, "settling")?;
        r.forward("settling")?;
        Ok(SettleOutcome {
            // MuJoCo's joint limits are soft: a settled joint may sit a hair outside them.
            settled: GraspAction {
                joints_rad: clamp_joints(
                    &r.finger_joints(),
                    &self.settle.finger_range_rad,
                    &self.settle.finger_names,
                    "settled",
                    &mut Vec::new(),
                ),
                ..*pose
            },
            penetration_m: r.hand_object_penetration_m(),
            initial_penetration_m,
            warnings: g.warnings,
        })
    }
}

/// Clamps joints into `[lo, hi]`, adding one warning per clamped joint (beyond 1e-9 rad).
fn clamp_joints(
    joints: &[f64; NUM_FINGER_JOINTS],
    limits: &[[f64; 2]],
    names: &[String],
    what: &str,
    warnings: &mut Vec<String>,
) -> [f64; NUM_FINGER_JOINTS] {
    std::array::from_fn(|k| {
        let [lo, hi] = limits[k];
        let q = joints[k];
        let c = q.clamp(lo, hi);
        if (c - q).abs() > 1e-9 {
            warnings.push(format!(
                "{what}: joint {k} ({}) = {q:.4} rad is outside [{lo}, {hi}]; clamped to {c}",
                names[k]
            ));
        }
        c
    })
}
