//! The optimiser: DexGraspNet's annealed, RMSProp-preconditioned Langevin-style descent with
//! contact resampling and Metropolis acceptance, run per candidate, batched on all cores.
//!
//! Each iteration proposes `a' = a − s_k · scale ⊙ g / (√v + ε)` (v: running mean of g²,
//! decay `rmsprop_decay`), resamples each contact index with probability `switch_probability`,
//! and accepts with probability `min(1, exp((E − E')/T_k))`. Step size and temperature decay
//! geometrically. Every candidate has its own ChaCha8 stream derived from (seed, object,
//! candidate index), so results do not depend on the number of threads.

use crate::energy::{EnergyTerms, EnergyWeights, Evaluation, SynthHand, SynthObject, evaluate};
use crate::error::SynthError;
use crate::init::{Hull, InitConfig, sample_initial_action};
use crate::kinematics::Kinematics;
use odg_core::{ACTION_DIM, GraspAction};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// How the contact points of E_fc and E_dis are chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ContactMode {
    /// DexGraspNet: `num_contacts` random candidates, each redrawn with `switch_probability`
    /// per proposal, kept by the Metropolis test.
    Random,
    /// One contact per fingertip: every `reselect_every` iterations, each fingertip's
    /// candidate nearest to the surface (converges in far fewer iterations).
    NearestPerFinger,
}

/// Settings of the optimiser (defaults measured in `docs/SYNTH.md`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OptimizerConfig {
    /// Iterations per candidate (default 800; DexGraspNet runs 6000). With the decays below
    /// the step has shrunk to ~3e-5 of its start by the end: more iterations at the same
    /// decay periods change nothing, slower decay over more iterations converges more
    /// candidates (measured in `docs/SYNTH.md`).
    pub iterations: usize,
    /// How contacts are chosen (default nearest-per-finger).
    pub contact_mode: ContactMode,
    /// Number of contact points E_fc and E_dis act on in random mode (default 4, DexGraspNet's).
    pub num_contacts: usize,
    /// Iterations between re-selections in nearest-per-finger mode (default 10).
    pub reselect_every: usize,
    /// Initial step size (default 0.005, DexGraspNet's).
    pub step_size: f64,
    /// Step multipliers for translation, rotation (6D) and joints (default 1, 1, 1).
    pub step_scale: [f64; 3],
    /// Step decay factor and period in iterations (default 0.95 every 8; DexGraspNet: every 50
    /// of 6000).
    pub step_decay: f64,
    pub step_decay_every: usize,
    /// Initial temperature of the Metropolis test, decay and period (default 18, 0.95 every 4;
    /// DexGraspNet: every 30 of 6000).
    pub temperature: f64,
    pub temperature_decay: f64,
    pub temperature_decay_every: usize,
    /// Decay of the running mean of squared gradients (default 0.98).
    pub rmsprop_decay: f64,
    /// Probability of redrawing each contact index per proposal (default 0.5).
    pub switch_probability: f64,
    /// E_dis pulls contacts to this signed distance until `target_until_fraction` of the run,
    /// then to 0 (BODex: 1 cm until 60%; default 0 cm, i.e. off).
    pub contact_target_m: f64,
    pub target_until_fraction: f64,
    /// Restart of stuck candidates: at this fraction of the iterations, a candidate whose
    /// E_fc is still above `restart_above_force_closure` starts over from a fresh initial pose
    /// (drawn from its own stream, so still deterministic), its step and temperature schedule
    /// restarted, for the remaining iterations (default 0: never).
    pub restart_at_fraction: f64,
    pub restart_above_force_closure: f64,
}

impl Default for OptimizerConfig {
    fn default() -> Self {
        OptimizerConfig {
            iterations: 800,
            contact_mode: ContactMode::NearestPerFinger,
            num_contacts: 4,
            reselect_every: 10,
            step_size: 0.005,
            step_scale: [1.0, 1.0, 1.0],
            step_decay: 0.95,
            step_decay_every: 8,
            temperature: 18.0,
            temperature_decay: 0.95,
            temperature_decay_every: 4,
            rmsprop_decay: 0.98,
            switch_probability: 0.5,
            contact_target_m: 0.0,
            target_until_fraction: 0.6,
            restart_at_fraction: 0.0,
            restart_above_force_closure: 5.0,
        }
    }
}

impl OptimizerConfig {
    /// Rejects values the optimiser cannot use.
    pub fn try_validate(&self) -> Result<(), SynthError> {
        let bad = |field, value: String, expected| {
            Err(SynthError::BadConfig {
                field,
                value,
                expected,
            })
        };
        if self.num_contacts == 0 {
            return bad("num_contacts", "0".into(), "at least 1");
        }
        if !(self.step_size > 0.0) {
            return bad("step_size", self.step_size.to_string(), "a positive number");
        }
        if !(self.temperature > 0.0) {
            return bad(
                "temperature",
                self.temperature.to_string(),
                "a positive number",
            );
        }
        if !(0.0..=1.0).contains(&self.switch_probability) {
            return bad(
                "switch_probability",
                self.switch_probability.to_string(),
                "a probability in [0, 1]",
            );
        }
        if self.step_decay_every == 0
            || self.temperature_decay_every == 0
            || self.reselect_every == 0
        {
            return bad(
                "step_decay_every/temperature_decay_every",
                "0".into(),
                "at least 1 iteration",
            );
        }
        Ok(())
    }
}

/// One optimised candidate.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    /// Index of the candidate within its object (0-based).
    pub index: usize,
    /// The seed of the candidate's own random stream.
    pub stream_seed: u64,
    /// The initial pose the final result started from (the fresh one after a restart).
    pub initial: GraspAction,
    pub action: GraspAction,
    /// The contact candidate indices at the end.
    pub contacts: Vec<usize>,
    /// Energies at the end (contact target 0).
    pub terms: EnergyTerms,
    /// Accepted proposals / iterations.
    pub acceptance_rate: f64,
}

/// The seed of candidate `index` of object `object_id` under run seed `seed` (FNV-1a of the
/// id mixed with SplitMix64), so streams differ per object and candidate.
pub fn candidate_stream_seed(seed: u64, object_id: &str, index: usize) -> u64 {
    let h = odg_core::digest::fnv1a_bytes(object_id.as_bytes());
    let mut z = seed ^ h.rotate_left(17) ^ (index as u64).wrapping_mul(0x9E3779B97F4A7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
    z ^ (z >> 31)
}

fn draw_contacts(n_candidates: usize, k: usize, rng: &mut impl Rng) -> Vec<usize> {
    (0..k).map(|_| rng.random_range(0..n_candidates)).collect()
}

/// For each fingertip group, the candidate whose signed distance is nearest `target_m`.
fn nearest_contacts<K: Kinematics>(
    hand: &SynthHand<K>,
    object: &SynthObject<'_>,
    action: &GraspAction,
    target_m: f64,
) -> Result<Vec<usize>, SynthError> {
    let pose = hand.kinematics.forward(action)?;
    let geom = &hand.geometry;
    Ok(geom
        .fingertip_groups
        .iter()
        .map(|group| {
            let mut best = (f64::INFINITY, group[0]);
            for &i in group {
                let c = &geom.contact_candidates[i];
                let x = hand.kinematics.object_from_link(&pose, c.link) * c.point_in_link;
                let d = (object.surface.query(&x).signed_distance_m - target_m).abs();
                if d < best.0 {
                    best = (d, i);
                }
            }
            best.1
        })
        .collect())
}

/// Optimises one candidate from an initial action drawn on the hull.
pub fn optimize_candidate<K: Kinematics>(
    hand: &SynthHand<K>,
    object: &SynthObject<'_>,
    hull: &Hull,
    weights: &EnergyWeights,
    init: &InitConfig,
    config: &OptimizerConfig,
    stream_seed: u64,
    index: usize,
) -> Result<Candidate, SynthError> {
    let mut rng = ChaCha8Rng::seed_from_u64(stream_seed);
    let initial = sample_initial_action(&hand.geometry, hull, init, &mut rng);
    descend(
        hand,
        object,
        weights,
        config,
        initial,
        &mut rng,
        Some((hull, init)),
        stream_seed,
        index,
    )
}

/// Refines a given grasp (a learned model's sample, a retrieved grasp) with the same
/// annealed descent, from `initial` instead of a pose drawn on the hull; restarts are never
/// taken (there is no hull to draw a fresh pose from, and a refinement must stay near its
/// seed). `stream_seed` drives the Metropolis test and the contact draws.
pub fn refine_action<K: Kinematics>(
    hand: &SynthHand<K>,
    object: &SynthObject<'_>,
    weights: &EnergyWeights,
    config: &OptimizerConfig,
    initial: GraspAction,
    stream_seed: u64,
) -> Result<Candidate, SynthError> {
    config.try_validate()?;
    let mut rng = ChaCha8Rng::seed_from_u64(stream_seed);
    descend(
        hand,
        object,
        weights,
        config,
        initial,
        &mut rng,
        None,
        stream_seed,
        0,
    )
}

/// The descent of one candidate from `initial`; `restart_from` is where a stuck candidate's
/// fresh pose is drawn (None: no restart).
#[allow(clippy::too_many_arguments)]
fn descend<K: Kinematics>(
    hand: &SynthHand<K>,
    object: &SynthObject<'_>,
    weights: &EnergyWeights,
    config: &OptimizerConfig,
    mut initial: GraspAction,
    rng: &mut ChaCha8Rng,
    restart_from: Option<(&Hull, &InitConfig)>,
    stream_seed: u64,
    index: usize,
) -> Result<Candidate, SynthError> {
    let n_cand = hand.geometry.contact_candidates.len();
    let nearest = config.contact_mode == ContactMode::NearestPerFinger
        && !hand.geometry.fingertip_groups.is_empty();
    let mut contacts = if nearest {
        nearest_contacts(hand, object, &initial, 0.0)?
    } else {
        draw_contacts(n_cand, config.num_contacts, rng)
    };
    let target_at = |it: usize| {
        if (it as f64) < config.target_until_fraction * config.iterations as f64 {
            config.contact_target_m
        } else {
            0.0
        }
    };
    let mut action = initial;
    let mut current: Evaluation =
        evaluate(hand, object, weights, &action, &contacts, target_at(0))?;
    let mut mean_sq = [0.0f64; ACTION_DIM];
    let mut accepted = 0usize;
    let restart_at =
        (config.restart_at_fraction.clamp(0.0, 1.0) * config.iterations as f64).round() as usize;
    // Iteration at which the current schedule started (moves on a restart).
    let mut schedule_start = 0usize;
    for it in 0..config.iterations {
        if let Some((hull, init)) = restart_from
            && restart_at > 0
            && it == restart_at
            && current.terms.force_closure > config.restart_above_force_closure
        {
            initial = sample_initial_action(&hand.geometry, hull, init, rng);
            action = initial;
            contacts = if nearest {
                nearest_contacts(hand, object, &action, target_at(it))?
            } else {
                draw_contacts(n_cand, config.num_contacts, rng)
            };
            current = evaluate(hand, object, weights, &action, &contacts, target_at(it))?;
            mean_sq = [0.0; ACTION_DIM];
            schedule_start = it;
        }
        let k = it - schedule_start;
        let step = config.step_size * config.step_decay.powi((k / config.step_decay_every) as i32);
        let temperature = config.temperature
            * config
                .temperature_decay
                .powi((k / config.temperature_decay_every) as i32);
        let target = target_at(it);
        let reselect = nearest && it > 0 && it % config.reselect_every == 0;
        if reselect {
            contacts = nearest_contacts(hand, object, &action, target)?;
        }
        if reselect || (it > 0 && target != target_at(it - 1)) {
            current = evaluate(hand, object, weights, &action, &contacts, target)?;
        }
        let g = &current.gradient;
        let mut proposal = action.to_vec();
        for k in 0..ACTION_DIM {
            mean_sq[k] =
                config.rmsprop_decay * mean_sq[k] + (1.0 - config.rmsprop_decay) * g[k] * g[k];
            let group = if k < 3 {
                0
            } else if k < 9 {
                1
            } else {
                2
            };
            proposal[k] -= step * config.step_scale[group] * g[k] / (mean_sq[k].sqrt() + 1e-6);
        }
        let Ok(proposal) =
            GraspAction::try_from_slice(&proposal, "proposal").and_then(|a| a.try_canonical())
        else {
            continue;
        };
        let mut new_contacts = contacts.clone();
        if !nearest {
            for c in new_contacts.iter_mut() {
                if rng.random::<f64>() < config.switch_probability {
                    *c = rng.random_range(0..n_cand);
                }
            }
        }
        let candidate = evaluate(hand, object, weights, &proposal, &new_contacts, target)?;
        let accept_p = ((current.terms.total - candidate.terms.total) / temperature).exp();
        if rng.random::<f64>() < accept_p {
            action = proposal;
            contacts = new_contacts;
            current = candidate;
            accepted += 1;
        }
    }
    let terms = evaluate(hand, object, weights, &action, &contacts, 0.0)?.terms;
    Ok(Candidate {
        index,
        stream_seed,
        initial,
        action,
        contacts,
        terms,
        acceptance_rate: accepted as f64 / config.iterations.max(1) as f64,
    })
}

/// Optimises candidates `first..first + count` of `object` in parallel (rayon). The result is
/// in index order and identical for any thread count.
pub fn optimize_batch<K: Kinematics>(
    hand: &SynthHand<K>,
    object: &SynthObject<'_>,
    hull: &Hull,
    weights: &EnergyWeights,
    init: &InitConfig,
    config: &OptimizerConfig,
    seed: u64,
    first: usize,
    count: usize,
) -> Result<Vec<Candidate>, SynthError> {
    config.try_validate()?;
    (first..first + count)
        .into_par_iter()
        .map(|i| {
            optimize_candidate(
                hand,
                object,
                hull,
                weights,
                init,
                config,
                candidate_stream_seed(seed, &object.id, i),
                i,
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface::{PointGrid, SphereSolid};
    use crate::test_hand::TestHand;
    use odg_core::math::Point3;

    fn sphere_setup(solid: &SphereSolid) -> (SynthObject<'_>, Hull) {
        let mut pts = Vec::new();
        let n = 400;
        for i in 0..n {
            // Fibonacci sphere.
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let phi = i as f64 * 2.399963229728653;
            pts.push(
                solid.center
                    + odg_core::math::Vec3::new(r * phi.cos(), r * phi.sin(), z) * solid.radius_m,
            );
        }
        let hull = Hull::try_from_points(&pts, "sphere").unwrap();
        (
            SynthObject {
                id: "sphere".into(),
                surface: solid,
                surface_points: PointGrid::new(pts, 0.01),
                bounds: None,
                task_points: Vec::new(),
            },
            hull,
        )
    }

    #[test]
    fn optimisation_lowers_the_energy_and_is_deterministic_across_threads() {
        let hand = SynthHand {
            kinematics: TestHand::new(),
            geometry: TestHand::new().geometry(),
        };
        let solid = SphereSolid {
            center: Point3::origin(),
            radius_m: 0.035,
        };
        let (object, hull) = sphere_setup(&solid);
        let w = EnergyWeights::default();
        let init = InitConfig::default();
        let config = OptimizerConfig {
            iterations: 200,
            ..Default::default()
        };
        let batch = optimize_batch(&hand, &object, &hull, &w, &init, &config, 5, 0, 6).unwrap();
        let one_thread = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let again = one_thread.install(|| {
            optimize_batch(&hand, &object, &hull, &w, &init, &config, 5, 0, 6).unwrap()
        });
        assert_eq!(batch, again, "thread count changed the result");
        let mut lowered = 0;
        for c in &batch {
            let e0 = evaluate(&hand, &object, &w, &c.initial, &c.contacts, 0.0)
                .unwrap()
                .terms
                .total;
            if c.terms.total < e0 {
                lowered += 1;
            }
            assert!(
                c.acceptance_rate > 0.0,
                "candidate {} accepted nothing",
                c.index
            );
        }
        assert!(
            lowered >= 5,
            "only {lowered}/6 candidates lowered their energy"
        );
        let mean_dis: f64 = batch.iter().map(|c| c.terms.distance_m).sum::<f64>() / 6.0;
        let mean_dis0: f64 = batch
            .iter()
            .map(|c| {
                evaluate(&hand, &object, &w, &c.initial, &c.contacts, 0.0)
                    .unwrap()
                    .terms
                    .distance_m
            })
            .sum::<f64>()
            / 6.0;
        assert!(
            mean_dis < 0.5 * mean_dis0,
            "contact distance {mean_dis} m did not halve from {mean_dis0} m"
        );
    }

    #[test]
    fn stuck_candidates_restart_from_a_fresh_pose_deterministically() {
        let hand = SynthHand {
            kinematics: TestHand::new(),
            geometry: TestHand::new().geometry(),
        };
        let solid = SphereSolid {
            center: Point3::origin(),
            radius_m: 0.035,
        };
        let (object, hull) = sphere_setup(&solid);
        let (w, init) = (EnergyWeights::default(), InitConfig::default());
        let base = OptimizerConfig {
            iterations: 60,
            ..Default::default()
        };
        let run =
            |c: &OptimizerConfig| optimize_batch(&hand, &object, &hull, &w, &init, c, 3, 0, 4);
        let plain = run(&base).unwrap();
        // A threshold nobody exceeds changes nothing.
        let never = OptimizerConfig {
            restart_at_fraction: 0.5,
            restart_above_force_closure: f64::INFINITY,
            ..base
        };
        assert_eq!(plain, run(&never).unwrap());
        // Everyone restarts: fresh initial poses, the same ones on every run.
        let always = OptimizerConfig {
            restart_at_fraction: 0.5,
            restart_above_force_closure: -1.0,
            ..base
        };
        let restarted = run(&always).unwrap();
        assert_eq!(restarted, run(&always).unwrap());
        for (p, r) in plain.iter().zip(&restarted) {
            assert_ne!(
                p.initial, r.initial,
                "candidate {} did not restart",
                p.index
            );
        }
    }

    #[test]
    fn bad_config_is_rejected_by_name() {
        let e = OptimizerConfig {
            switch_probability: 1.5,
            ..Default::default()
        }
        .try_validate()
        .unwrap_err()
        .to_string();
        assert!(e.contains("switch_probability"), "{e}");
    }

    #[test]
    fn stream_seeds_differ_by_object_and_index() {
        let a = candidate_stream_seed(1, "mug/001", 0);
        assert_ne!(a, candidate_stream_seed(1, "mug/001", 1));
        assert_ne!(a, candidate_stream_seed(1, "mug/002", 0));
        assert_ne!(a, candidate_stream_seed(2, "mug/001", 0));
        assert_eq!(a, candidate_stream_seed(1, "mug/001", 0));
    }
}
