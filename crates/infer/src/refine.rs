//! Refine and validate: the steps after sampling. Each sample goes through a short run of the
//! synthesis optimiser seeded by it (`refine`), and through the synthesis's own checks —
//! energies, penetration depth, both MuJoCo protocols (`validate`) — so that what `grasp
//! --refine --validate` hands out passed what a synthesised training grasp passed.
//!
//! The energies are odg-synth's (force closure, contact distance, penetration both ways, self
//! penetration, joint limits) plus its task term: contacts are pulled onto the task region (the
//! points the affordance head predicts for the instruction, or the instructed part), so that
//! refinement does not trade the task for stability. Defaults and their measurement:
//! `docs/MODEL.md` (§ Refinement).

use crate::{InferError, ObjectInput, Result};
use odg_core::GraspAction;
use odg_core::math::Point3;
use odg_hand::HandModel;
use odg_synth::SynthHand;
use odg_synth::optimize::{Candidate, OptimizerConfig, refine_action};
use odg_synth::pipeline::{
    CheckedCandidate, PreparedObject, StageSeconds, SynthConfig, Verdict, check_candidates,
    nearest_fingertip_contacts,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Settings of the refinement.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RefineConfig {
    /// The optimiser's schedule: a short, cool run from the sample (default 200 iterations,
    /// step 0.002 decaying 0.95 every 8, temperature 2 decaying 0.95 every 4), where synthesis
    /// runs 800 from a pose on the hull at temperature 18.
    pub optimizer: OptimizerConfig,
    /// Weight of the task term, per metre of contact distance beyond `task_radius_m` from the
    /// task region (default 50; the contact-distance term has 100).
    pub task_weight: f64,
    /// A contact within this distance of a task point counts as on the region, metres
    /// (default 0.015).
    pub task_radius_m: f64,
    /// Object points whose predicted affordance is at least this form the task region
    /// (default 0.5); when fewer than `min_task_points` pass, the `min_task_points` highest.
    pub affordance_threshold: f32,
    pub min_task_points: usize,
}

impl Default for RefineConfig {
    fn default() -> Self {
        RefineConfig {
            optimizer: OptimizerConfig {
                iterations: 200,
                step_size: 0.002,
                temperature: 2.0,
                ..OptimizerConfig::default()
            },
            task_weight: 50.0,
            task_radius_m: 0.015,
            affordance_threshold: 0.5,
            min_task_points: 32,
        }
    }
}

/// The task region from a per-point affordance map: the points at or above the threshold, or
/// the `min_task_points` highest when fewer pass (object frame, metres).
pub fn task_region(points: &[[f32; 6]], affordance: &[f32], config: &RefineConfig) -> Vec<Point3> {
    let point = |i: usize| {
        let p = points[i];
        Point3::new(p[0] as f64, p[1] as f64, p[2] as f64)
    };
    let n = points.len().min(affordance.len());
    let above: Vec<usize> = (0..n)
        .filter(|&i| affordance[i] >= config.affordance_threshold)
        .collect();
    if above.len() >= config.min_task_points {
        return above.into_iter().map(point).collect();
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| affordance[b].total_cmp(&affordance[a]).then(a.cmp(&b)));
    order
        .into_iter()
        .take(config.min_task_points)
        .map(point)
        .collect()
}

/// The synthesis settings refinement and validation use: OpenDex-Scale's energy and filters
/// (`configs/opendex-scale.json`: the friction-cone E_fc with μ = 1, the simulator's
/// friction), so that a returned grasp passed what a synthesised training grasp passed. With
/// the frictionless E_fc ≤ 1 of the synthesis defaults nearly every sample of the model failed
/// the energy check before simulation (57–64 of 64 on a mug, a hammer and a bottle). The
/// synthesis's settling in MuJoCo (`post.settle_in_simulator`) is off here: applied to every
/// grasp it broke grasps that held as they were (a training bottle's own grasps,
/// `retrieval_on_a_mesh_in_a_random_pose_returns_grasps_in_its_frame_that_hold`);
/// [`GraspChecker::validate`] settles only the grasps that fail as they are.
pub fn validation_config() -> SynthConfig {
    let mut config = SynthConfig::default();
    config.weights.force_closure_friction = 1.0;
    config
}

/// One grasp after validation: the grasp (snapped onto the surface as synthesis snaps), what
/// each check found, and whether it passed.
#[derive(Clone, Debug)]
pub struct Checked {
    pub action: GraspAction,
    pub verdict: Verdict,
    pub pregrasp: Option<GraspAction>,
    pub squeeze: Option<GraspAction>,
    /// Penetration depth of the hand surface points, metres (None: stopped at the energies).
    pub penetration_depth_m: Option<f64>,
    /// Object displacement under the paper's protocol, metres (None: not simulated).
    pub paper_displacement_m: Option<f64>,
    pub paper_success: bool,
    pub six_direction_success: bool,
    /// Contact summary (link, part, share of the link's points within 3 mm).
    pub contacts: Vec<(String, String, f64)>,
    pub force_closure: f64,
    pub contact_distance_m: f64,
}

impl Checked {
    fn from_synth(c: CheckedCandidate) -> Checked {
        let sim = c.sim.as_ref();
        Checked {
            action: c.candidate.action,
            verdict: c.verdict,
            pregrasp: c.pregrasp,
            squeeze: c.squeeze,
            penetration_depth_m: c.depth_m,
            paper_displacement_m: sim.and_then(|s| s.paper.as_ref().map(|p| p.displacement_m)),
            paper_success: sim.is_some_and(|s| s.paper_success()),
            six_direction_success: sim.is_some_and(|s| s.six_dir_success()),
            contacts: c.contacts,
            force_closure: c.candidate.terms.force_closure,
            contact_distance_m: c.candidate.terms.distance_m,
        }
    }
}

/// The object as refinement and validation see it: the Shadow Hand's synthesis view, the
/// object's solid, surface samples, signed-distance grid and MuJoCo scenes (built once per
/// request: about a second for a hand-sized object).
pub struct GraspChecker {
    hand: SynthHand<HandModel>,
    object: PreparedObject,
    config: SynthConfig,
}

impl std::fmt::Debug for GraspChecker {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GraspChecker")
            .field("object", &self.object.id)
            .finish_non_exhaustive()
    }
}

fn stage(stage: &'static str, e: impl std::fmt::Display) -> InferError {
    InferError::Check {
        stage,
        reason: e.to_string(),
    }
}

impl GraspChecker {
    /// Prepares `object` with the synthesis's filters (`config`; [`validation_config`] is
    /// OpenDex-Scale's: friction-cone E_fc ≤ 1, E_dis ≤ 25 mm, depth ≤ 2 mm, both protocols must
    /// hold).
    /// `face_parts` / `part_names` label the mesh's faces (empty: one part).
    pub fn new(
        object: &ObjectInput,
        face_parts: &[u16],
        part_names: &[String],
        config: SynthConfig,
    ) -> Result<GraspChecker> {
        let hand = HandModel::try_shadow_default().map_err(|e| stage("loading the hand", e))?;
        let hand = odg_synth::adapters::hand::synth_hand(config.hand_surface.hand(hand))
            .map_err(|e| stage("hand", e))?;
        // The size limits are synthesis's choice of what to spend candidates on; a user's
        // object is checked whatever its size.
        let config = SynthConfig {
            max_graspable_width_m: f64::INFINITY,
            min_graspable_width_m: 0.0,
            ..config
        };
        let prepared = PreparedObject::try_new(
            &object.id,
            "object",
            &object.mesh,
            face_parts,
            part_names,
            &config,
            0,
        )
        .map_err(|e| stage("preparing the object", e))?;
        Ok(GraspChecker {
            hand,
            object: prepared,
            config,
        })
    }

    /// Refines each grasp (in parallel; the result is in input order and the same for any
    /// thread count): `refine.optimizer`'s schedule on the synthesis energies plus the task term
    /// towards `task_points` (empty: no task term).
    pub fn refine(
        &self,
        actions: &[GraspAction],
        task_points: &[Point3],
        refine: &RefineConfig,
        seed: u64,
    ) -> Result<Vec<GraspAction>> {
        let surface = self.object.energy_surface();
        let mut object = self.object.synth_object(&surface);
        object.task_points = task_points.to_vec();
        let weights = odg_synth::EnergyWeights {
            task_contact: if task_points.is_empty() {
                0.0
            } else {
                refine.task_weight
            },
            task_radius_m: refine.task_radius_m,
            ..self.config.weights
        };
        actions
            .par_iter()
            .enumerate()
            .map(|(i, a)| {
                let stream = odg_synth::optimize::candidate_stream_seed(seed, &self.object.id, i);
                refine_action(&self.hand, &object, &weights, &refine.optimizer, *a, stream)
                    .map(|c| c.action)
                    .map_err(|e| stage("refining", e))
            })
            .collect()
    }

    /// Runs each grasp through the synthesis's checks (snap, energies, depth, pregrasp and
    /// squeeze, both MuJoCo protocols), in input order. A grasp that passes the energies but
    /// fails later is checked a second time settled in MuJoCo first (`post.settle_in_simulator`:
    /// the energies see the hand's visual meshes, MuJoCo its capsules, ~1.5 mm apart) and
    /// returned settled when that passes. Settling every grasp broke some that held as they
    /// were; settling only the failures keeps both (docs/MODEL.md).
    pub fn validate(&self, actions: &[GraspAction]) -> Result<Vec<Checked>> {
        let mut checked = self.check(actions, &self.config)?;
        let retry: Vec<usize> = (0..checked.len())
            .filter(|&i| !matches!(checked[i].verdict, Verdict::Kept | Verdict::Energy))
            .collect();
        if retry.is_empty() || self.config.post.settle_in_simulator {
            return Ok(checked);
        }
        let mut settling = self.config.clone();
        settling.post.settle_in_simulator = true;
        let again: Vec<GraspAction> = retry.iter().map(|&i| actions[i]).collect();
        for (i, settled) in retry.into_iter().zip(self.check(&again, &settling)?) {
            if settled.verdict == Verdict::Kept {
                checked[i] = settled;
            }
        }
        Ok(checked)
    }

    /// Validates `actions` in the order `order` (indices into `actions`), `chunk` at a time,
    /// until `wanted` have passed or the order is exhausted; the result has one entry per
    /// action, `None` for those never reached. A request for ten passing grasps then simulates
    /// only as many candidates as it takes (docs/MODEL.md), the same grasps as [`validate`]
    /// would find for those reached.
    ///
    /// [`validate`]: GraspChecker::validate
    pub fn validate_until(
        &self,
        actions: &[GraspAction],
        order: &[usize],
        wanted: usize,
        chunk: usize,
    ) -> Result<Vec<Option<Checked>>> {
        if let Some(&bad) = order.iter().find(|&&i| i >= actions.len()) {
            return Err(stage(
                "validating",
                format!("order names candidate {bad} of {}", actions.len()),
            ));
        }
        let mut out: Vec<Option<Checked>> = vec![None; actions.len()];
        let mut passed = 0;
        for indices in order.chunks(chunk.max(1)) {
            if passed >= wanted {
                break;
            }
            let batch: Vec<GraspAction> = indices.iter().map(|&i| actions[i]).collect();
            for (&i, checked) in indices.iter().zip(self.validate(&batch)?) {
                passed += usize::from(checked.verdict == Verdict::Kept);
                out[i] = Some(checked);
            }
        }
        Ok(out)
    }

    /// One pass of the synthesis's checks under `config`, in input order.
    fn check(&self, actions: &[GraspAction], config: &SynthConfig) -> Result<Vec<Checked>> {
        let surface = self.object.energy_surface();
        let object = self.object.synth_object(&surface);
        let candidates: Vec<Candidate> = actions
            .par_iter()
            .enumerate()
            .map(|(i, a)| -> Result<Candidate> {
                let contacts = nearest_fingertip_contacts(&self.hand, &self.object, a)
                    .map_err(|e| stage("contacts", e))?;
                let terms =
                    odg_synth::evaluate(&self.hand, &object, &config.weights, a, &contacts, 0.0)
                        .map_err(|e| stage("energies", e))?
                        .terms;
                Ok(Candidate {
                    index: i,
                    stream_seed: 0,
                    initial: *a,
                    action: *a,
                    contacts,
                    terms,
                    acceptance_rate: 0.0,
                })
            })
            .collect::<Result<_>>()?;
        let mut stages = StageSeconds::default();
        let checked = check_candidates(
            &self.hand,
            &self.object,
            &object,
            config,
            candidates,
            &mut stages,
        )
        .map_err(|e| stage("validating", e))?;
        Ok(checked.into_iter().map(Checked::from_synth).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A training bottle with six of its own synthesised grasps (the committed data).
    fn bottle_and_its_grasps() -> (GraspChecker, Vec<GraspAction>) {
        let object = ObjectInput::from_pool("bottle/003", 256).expect("pool object");
        let shard = odg_core::paths::repo_root().join("data/opendex-scale/bottle__003.parquet");
        let records = odg_synth::shard::read_parquet(&shard).expect("the committed shard");
        let actions: Vec<GraspAction> = records
            .iter()
            .take(6)
            .map(|r| GraspAction::try_from_slice(&r.grasp, "grasp").expect("a grasp"))
            .collect();
        assert_eq!(actions.len(), 6, "bottle/003 has fewer than 6 grasps");
        let checker = GraspChecker::new(
            &object,
            &object.face_parts,
            &object.part_names,
            validation_config(),
        )
        .expect("checker");
        (checker, actions)
    }

    #[test]
    fn staged_validation_stops_after_the_chunk_that_reaches_the_wanted_passes() {
        let (checker, actions) = bottle_and_its_grasps();
        let all = checker.validate(&actions).expect("validate");
        let kept = |c: &Checked| c.verdict == Verdict::Kept;
        assert!(
            all.iter().filter(|c| kept(c)).count() >= 2,
            "fewer than 2 of its own grasps hold"
        );
        // Backwards, two at a time, until 2 have passed.
        let order: Vec<usize> = (0..actions.len()).rev().collect();
        let staged = checker
            .validate_until(&actions, &order, 2, 2)
            .expect("validate_until");
        let mut passed = 0;
        let mut reached = 0;
        for chunk in order.chunks(2) {
            if passed >= 2 {
                assert!(
                    chunk.iter().all(|&i| staged[i].is_none()),
                    "checked past the stop"
                );
                continue;
            }
            for &i in chunk {
                let c = staged[i]
                    .as_ref()
                    .expect("a reached candidate has its check");
                assert_eq!(c.verdict, all[i].verdict, "candidate {i}");
                passed += usize::from(kept(c));
                reached += 1;
            }
        }
        assert!(passed >= 2 && reached <= actions.len());
        // Nothing wanted: nothing checked; an index outside the candidates is refused.
        let none = checker.validate_until(&actions, &order, 0, 2).expect("ok");
        assert!(none.iter().all(Option::is_none));
        let err = checker
            .validate_until(&actions, &[0, 9], 1, 2)
            .unwrap_err()
            .to_string();
        assert!(err.contains("candidate 9 of 6"), "{err}");
    }

    #[test]
    fn task_region_takes_the_points_above_the_threshold_or_the_highest() {
        let points: Vec<[f32; 6]> = (0..100)
            .map(|i| [i as f32, 0.0, 0.0, 0.5, 0.5, 0.5])
            .collect();
        let mut affordance = vec![0.1f32; 100];
        for a in affordance.iter_mut().skip(60) {
            *a = 0.9;
        }
        let config = RefineConfig {
            min_task_points: 10,
            ..RefineConfig::default()
        };
        let region = task_region(&points, &affordance, &config);
        assert_eq!(region.len(), 40);
        assert!(region.iter().all(|p| p.x >= 60.0));
        // A flat map: the 10 highest (ties broken by index).
        let flat: Vec<f32> = (0..100).map(|i| i as f32 / 1000.0).collect();
        let region = task_region(&points, &flat, &config);
        assert_eq!(region.len(), 10);
        assert!(region.iter().all(|p| p.x >= 90.0), "{region:?}");
    }
}
