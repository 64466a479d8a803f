//! Demonstrations: the import format and the built-in curated synthetic source.
//!
//! The built-in source is **not teleoperation** (no rig here): per category-size pair, grasps
//! synthesised by odg-synth on the representative instance with the initial poses drawn
//! around the use part only (its surface samples' hull), kept under stricter filters than the
//! Scale set — six-direction success, penetration depth under 1 mm, at least 70 % of the
//! contacts on the use part. Every such record is labelled `curated-synthetic`.

use crate::error::TransferError;
use odg_core::GraspAction;
use odg_core::grasp_file::ParsedGrasp;
use odg_core::math::{Iso3, Point3, UnitQuat, Vec3};
use odg_sim::Protocol;
use odg_synth::init::{Hull, sample_initial_action};
use odg_synth::optimize::{Candidate, candidate_stream_seed, optimize_batch, optimize_candidate};
use odg_synth::pipeline::{
    PreparedObject, SynthConfig, grasp_contacts, grasp_record, pregrasp_and_squeeze,
};
use odg_synth::shard::{GraspRecord, GraspSource};
use odg_synth::{Kinematics, SynthHand};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The format tag of a demonstration file.
pub const DEMO_FORMAT: &str = "opendexgrasp-demos/1";

/// A demonstrated hand pose: the 31-D action, or MuJoCo-style root pose plus hand qpos.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum DemoPose {
    /// `[t 3, rot6d 6, joints 22]`, object frame.
    Action(Vec<f64>),
    /// Root pose in the object frame and the Shadow Hand's MuJoCo joint positions.
    Qpos {
        translation_m: [f64; 3],
        quat_wxyz: [f64; 4],
        hand_qpos: Vec<f64>,
    },
}

/// One demonstration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Demonstration {
    /// Object id (`category/NNN`).
    pub object_id: String,
    /// The grasp.
    pub pose: DemoPose,
    /// Task instructions, possibly empty (annotated later).
    #[serde(default)]
    pub instructions: Vec<String>,
    /// `teleoperation` or `curated-synthetic`.
    pub provenance: String,
}

/// A demonstration file: `{"format": "opendexgrasp-demos/1", "demonstrations": [...]}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemoFile {
    pub format: String,
    pub demonstrations: Vec<Demonstration>,
}

impl Demonstration {
    /// The 31-D action, checked.
    pub fn try_action(&self, hand: &odg_hand::HandModel) -> Result<GraspAction, String> {
        match &self.pose {
            DemoPose::Action(v) => GraspAction::try_from_slice(v, "action")
                .and_then(|a| a.try_canonical())
                .map_err(|e| e.to_string()),
            DemoPose::Qpos {
                translation_m,
                quat_wxyz,
                hand_qpos,
            } => {
                let [w, x, y, z] = *quat_wxyz;
                let n = (w * w + x * x + y * y + z * z).sqrt();
                if !(n.is_finite() && n > 1e-9) {
                    return Err(format!("quat_wxyz {quat_wxyz:?} is not a rotation"));
                }
                let q = UnitQuat::from_quaternion(nalgebra::Quaternion::new(w, x, y, z));
                let joints = hand
                    .joints_from_qpos(hand_qpos)
                    .map_err(|e| e.to_string())?;
                let joints: [f64; odg_core::NUM_FINGER_JOINTS] = joints
                    .try_into()
                    .map_err(|v: Vec<f64>| format!("{} joints, expected 22", v.len()))?;
                let t = nalgebra::Translation3::new(
                    translation_m[0],
                    translation_m[1],
                    translation_m[2],
                );
                Ok(GraspAction::from_pose(&Iso3::from_parts(t, q), joints))
            }
        }
    }
}

/// Reads and checks a demonstration file (format tag, finite 31-D actions).
pub fn read_demo_file(path: &Path, hand: &odg_hand::HandModel) -> Result<DemoFile, TransferError> {
    let err = |reason: String| TransferError::DemoFile {
        path: path.display().to_string(),
        reason,
    };
    let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
    let file: DemoFile = serde_json::from_str(&text).map_err(|e| err(e.to_string()))?;
    if file.format != DEMO_FORMAT {
        return Err(err(format!(
            "field `format` is {:?}, expected {DEMO_FORMAT:?}",
            file.format
        )));
    }
    for (i, d) in file.demonstrations.iter().enumerate() {
        d.try_action(hand)
            .map_err(|e| err(format!("demonstrations[{i}].pose: {e}")))?;
    }
    Ok(file)
}

/// Where the initial hand poses of the curated demonstrations come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DemoInit {
    /// odg-synth's hull sampler on the convex hull of the use part's surface samples (the
    /// earlier source: a thin handle's hull also has faces towards the rest of the object, so
    /// many palms start inside it).
    UsePartHull,
    /// Per candidate, a use-part surface point with room along its outward normal (nothing of
    /// the object within `approach_clearance_m` along it); the palm faces the point from the
    /// standoff along that normal (odg-synth's cone jitter and roll).
    UsePartNormal,
}

/// Strictness of the curated demonstrations.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DemoConfig {
    /// Demonstrations per pair (default 10).
    pub per_pair: usize,
    /// Largest penetration depth, metres (default 0.001).
    pub max_penetration_depth_m: f64,
    /// Smallest share of contacts on the use part(s) (default 0.7).
    pub min_use_part_share: f64,
    /// Synthesis rounds tried per pair, each `per_pair × max_candidates_per_grasp` candidates
    /// (default 3).
    pub max_rounds: usize,
    /// Further rounds for a pair that has kept none after `max_rounds` (default 1; bounded, and
    /// recorded in [`CuratedDemos::rounds`]).
    pub extra_rounds_when_empty: usize,
    /// Initial poses (default [`DemoInit::UsePartNormal`]).
    pub init: DemoInit,
    /// Free distance required along a use-part point's normal for it to be an approach site,
    /// metres (default 0.03).
    pub approach_clearance_m: f64,
    /// Replaces odg-synth's `init.joint_mean_fraction` for the demonstrations (default 0.35:
    /// fingers half-closed, as around a handle; odg-synth's 0.15 starts them nearly open).
    pub init_joint_mean_fraction: f64,
    /// Replaces odg-synth's `init.standoff_m`, metres (default 0.01–0.025: the palm starts
    /// near the use part; odg-synth's 0.01–0.04).
    pub init_standoff_m: [f64; 2],
}

impl Default for DemoConfig {
    fn default() -> Self {
        DemoConfig {
            per_pair: 10,
            max_penetration_depth_m: 0.001,
            min_use_part_share: 0.7,
            max_rounds: 3,
            extra_rounds_when_empty: 1,
            init: DemoInit::UsePartNormal,
            approach_clearance_m: 0.03,
            init_joint_mean_fraction: 0.35,
            init_standoff_m: [0.01, 0.025],
        }
    }
}

/// The parts a category's demonstrations aim at: its use-role parts, or all of its parts when
/// it has none (the non-functional categories — a ball, a box — have only neutral parts: the
/// whole object is the target, and the 70 % rule holds trivially there).
pub fn demo_target_parts(category: &odg_objects::CategoryInfo) -> Vec<String> {
    let use_parts: Vec<String> = category
        .parts
        .iter()
        .filter(|p| p.role == odg_objects::PartRole::Use)
        .map(|p| p.name.clone())
        .collect();
    if use_parts.is_empty() {
        category.parts.iter().map(|p| p.name.clone()).collect()
    } else {
        use_parts
    }
}

/// Share of a record's contacts on the named parts.
pub fn share_on(record: &GraspRecord, parts: &[String]) -> f64 {
    share_of(&record.contact_parts, &record.contact_shares, parts)
}

fn share_of(contact_parts: &[String], shares: &[f64], parts: &[String]) -> f64 {
    contact_parts
        .iter()
        .zip(shares)
        .filter(|(p, _)| parts.contains(p))
        .map(|(_, s)| s)
        .sum()
}

/// Where the candidates of one pair were dropped, in filter order: energies (E_fc and E_dis,
/// each counted), penetration depth, use-part share (checked before simulation, which is the
/// costly step), then MuJoCo: the paper's protocol, then six-direction on what held. Each
/// candidate is counted at the first filter that drops it (E_fc and E_dis both counted).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DemoFunnel {
    pub candidates: usize,
    /// E_fc above odg-synth's `max_force_closure`.
    pub force_closure: usize,
    /// E_dis above odg-synth's `max_distance_m`.
    pub distance: usize,
    pub passed_energy: usize,
    /// Passed the energies, deeper than `max_penetration_depth_m`.
    pub depth: usize,
    pub passed_depth: usize,
    /// Shallow, but under `min_use_part_share` of the contacts on the use part.
    pub use_part_share: usize,
    /// Reached the simulation.
    pub simulated: usize,
    pub sim_error: usize,
    /// Dropped the object under the paper's protocol (run first).
    pub paper: usize,
    /// Held under the paper's protocol, failed the six-direction one (run on those only).
    pub six_direction: usize,
    /// Passed every filter (may exceed the demonstrations kept: the first `per_pair` are kept).
    pub passed_all: usize,
    /// The largest use-part share among the shallow candidates (how close the share filter is).
    pub best_use_part_share: f64,
    /// Quartiles (25 %, 50 %, 75 %) of E_fc over all candidates (how far the energy filter is).
    pub force_closure_quartiles: [f64; 3],
}

impl DemoFunnel {
    /// Why a pair kept no demonstration: what each filter dropped, in order (the largest
    /// count is the filter to work on).
    pub fn no_demo_reason(&self, config: &DemoConfig) -> Option<String> {
        if self.passed_all > 0 {
            return None;
        }
        if self.candidates == 0 {
            return Some("no candidate was synthesised".into());
        }
        Some(format!(
            "{} of {} candidates above the energy thresholds ({} on E_fc, median E_fc {:.1}; {} on E_dis); \
             of the {} left, {} deeper than {:.1} mm, {} under {:.0} % of contacts on the use part \
             (best {:.0} %), {} dropped under the paper's protocol, {} failed six-direction, {} \
             simulation errors",
            self.candidates - self.passed_energy,
            self.candidates,
            self.force_closure,
            self.force_closure_quartiles[1],
            self.distance,
            self.passed_energy,
            self.depth,
            1e3 * config.max_penetration_depth_m,
            self.use_part_share,
            100.0 * config.min_use_part_share,
            100.0 * self.best_use_part_share,
            self.paper,
            self.six_direction,
            self.sim_error
        ))
    }
}

/// Curated demonstrations of one representative instance and how they were found.
#[derive(Clone, Debug)]
pub struct CuratedDemos {
    /// The demonstrations kept by this call (after `earlier`'s, when it continued a run).
    pub records: Vec<GraspRecord>,
    /// Candidates over the whole run (`earlier`'s included).
    pub candidates: usize,
    /// Rounds run (more than `max_rounds` when the extra rounds for an empty pair ran).
    pub rounds: usize,
    pub funnel: DemoFunnel,
    /// E_fc of the candidates whose value is known (`earlier`'s, when recorded, and this
    /// call's), in candidate order.
    pub force_closures: Vec<f64>,
    /// Approach sites found on the use part ([`DemoInit::UsePartNormal`]; 0 otherwise).
    pub approach_sites: usize,
    /// Set when no demonstration was kept.
    pub no_demo_reason: Option<String>,
}

/// Where an earlier run of [`curate_demos`] on the same pair, seed and settings stopped: a
/// later call with a larger round budget continues from here and ends where one run with
/// that budget would have (candidates are indexed, rounds restart batches at their bounds).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DemoProgress {
    /// Demonstrations kept so far.
    pub kept: usize,
    pub rounds: usize,
    pub funnel: DemoFunnel,
    /// E_fc of the earlier candidates, when recorded (older yield files lack them; the
    /// quartiles then cover the candidates whose value is known).
    pub force_closures: Vec<f64>,
}

/// A pair's `<pair>.yield.json`: how its candidates fared, the settings, and (with
/// `force_closure_values`) what a later run with a larger budget continues from.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct DemoYield {
    pub pair: String,
    pub representative_id: String,
    pub kept: usize,
    pub wanted: usize,
    pub candidates: usize,
    pub rounds: usize,
    pub use_parts: Vec<String>,
    pub config: DemoConfig,
    /// odg-synth's resolved settings (kept as JSON: compared, not interpreted, on resume).
    pub synth_config: serde_json::Value,
    pub approach_sites: usize,
    pub funnel: DemoFunnel,
    pub no_demo_reason: Option<String>,
    pub seed: u64,
    /// Wall time over every run of the pair, seconds.
    pub seconds: f64,
    /// E_fc of each candidate whose value is known, in candidate order (absent in files
    /// written before session 6).
    #[serde(default)]
    pub force_closure_values: Vec<f64>,
    /// Runs that wrote this pair (1, plus one per continuation or resume after a kill).
    #[serde(default = "one")]
    pub runs: usize,
    /// Written at a round's end while the run went on (a checkpoint): a rerun with the same
    /// settings resumes from it; false once the run has ended.
    #[serde(default)]
    pub in_progress: bool,
}

fn one() -> usize {
    1
}

impl DemoYield {
    /// Why a run with `config`, `synth` and `seed` may not continue this pair's earlier run
    /// (None when it may): everything but the round budget must match.
    pub fn resume_mismatch(
        &self,
        config: &DemoConfig,
        synth: &serde_json::Value,
        seed: u64,
    ) -> Option<String> {
        if self.seed != seed {
            return Some(format!("seed {} (earlier {})", seed, self.seed));
        }
        if synth != &self.synth_config {
            return Some(
                "odg-synth settings (--synth-config) differ from the earlier run's".into(),
            );
        }
        let budgetless = |c: &DemoConfig| DemoConfig {
            max_rounds: 0,
            extra_rounds_when_empty: 0,
            ..*c
        };
        if budgetless(config) != budgetless(&self.config) {
            return Some(format!(
                "demonstration settings {:?} differ from the earlier run's {:?} (only \
                 --max-rounds and --extra-rounds-when-empty may change)",
                config, self.config
            ));
        }
        None
    }

    /// The earlier run's state, to continue from.
    pub fn progress(&self) -> DemoProgress {
        DemoProgress {
            kept: self.kept,
            rounds: self.rounds,
            funnel: self.funnel,
            force_closures: self.force_closure_values.clone(),
        }
    }
}

/// Whether `config`'s budget allows rounds beyond the `rounds` run so far, for a pair that
/// has kept `kept` of `config.per_pair`.
pub fn budget_left(config: &DemoConfig, kept: usize, rounds: usize) -> bool {
    let limit = if kept == 0 {
        config.max_rounds + config.extra_rounds_when_empty
    } else {
        config.max_rounds
    };
    kept < config.per_pair && rounds < limit
}

/// A use-part surface point and its outward normal, with room for the hand along it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ApproachSite {
    pub point: Point3,
    pub normal: Vec3,
}

/// The use part's surface samples of `object`.
pub fn use_part_points(object: &PreparedObject, use_parts: &[String]) -> Vec<Point3> {
    object
        .surface_points
        .points()
        .iter()
        .filter(|p| {
            let q = object.solid.query(p);
            use_parts
                .contains(&object.parts.names[object.parts.face_part[q.face as usize] as usize])
        })
        .copied()
        .collect()
}

/// Use-part surface points from which the palm can come in along the outward normal: the
/// object's signed distance at `point + d·normal` stays above `0.7 d` for d up to
/// `clearance_m` (a handle's side that faces the body, or a bowl's inside, is not a site).
pub fn approach_sites(
    object: &PreparedObject,
    use_parts: &[String],
    clearance_m: f64,
) -> Vec<ApproachSite> {
    use_part_points(object, use_parts)
        .into_iter()
        .filter_map(|p| {
            let q = object.solid.query(&p);
            let n = q.outward_normal;
            let free = [0.25, 0.5, 0.75, 1.0].iter().all(|f| {
                let d = f * clearance_m;
                object.solid.signed_distance_m(&(p + n * d)) >= 0.7 * d
            });
            free.then_some(ApproachSite {
                point: q.closest_point,
                normal: n,
            })
        })
        .collect()
}

/// A thin slab (±0.1 mm along the normal, ±4 mm across) at `site`: odg-synth's hull sampler
/// on it returns the site and its normal for about half the draws (the slab's top face).
fn site_hull(site: &ApproachSite, id: &str) -> Result<Hull, TransferError> {
    let n = site.normal;
    let u = odg_core::math::Vec3::new(n.y - n.z, n.z - n.x, n.x - n.y);
    let u = if u.norm() > 1e-6 {
        u.normalize()
    } else {
        n.cross(&Vec3::x()).normalize()
    };
    let w = n.cross(&u);
    let mut corners = Vec::with_capacity(8);
    for a in [-1.0, 1.0] {
        for b in [-1.0, 1.0] {
            for c in [-1.0, 1.0] {
                corners.push(site.point + n * (1e-4 * a) + u * (4e-3 * b) + w * (4e-3 * c));
            }
        }
    }
    Hull::try_from_points(&corners, id).map_err(|e| TransferError::stage("approach site", e))
}

/// Candidate `index` aimed at an approach site: its stream seed, the site's hull and the
/// initial pose odg-synth's optimiser will start from. Sites and draws are tried in a fixed
/// order until that pose (drawn, as `optimize_candidate` draws it, first from the stream)
/// has the palm facing the site within 60° of its inward normal; after 32 draws the first one
/// is used.
pub fn aimed_candidate<K: Kinematics>(
    hand: &SynthHand<K>,
    sites: &[ApproachSite],
    init: &odg_synth::init::InitConfig,
    id: &str,
    seed: u64,
    index: usize,
) -> Result<(u64, Hull, GraspAction), TransferError> {
    let geom = &hand.geometry;
    let mut fallback = None;
    for attempt in 0..32usize {
        let stream = candidate_stream_seed(seed, &format!("{id}#aimed"), index * 32 + attempt);
        let mut pick = ChaCha8Rng::seed_from_u64(stream ^ 0x5eed_5173);
        let site = &sites[pick.random_range(0..sites.len())];
        let hull = site_hull(site, id)?;
        let a = sample_initial_action(geom, &hull, init, &mut ChaCha8Rng::seed_from_u64(stream));
        let palm = a
            .try_root_pose()
            .map_err(|e| TransferError::stage("approach site", e))?
            .rotation
            * geom.palm.normal_in_root;
        if palm.dot(&-site.normal) > 0.5 {
            return Ok((stream, hull, a));
        }
        fallback.get_or_insert((stream, hull, a));
    }
    Ok(fallback.expect("32 attempts were made"))
}

/// Synthesises the curated demonstrations of `object` whose use parts are `use_parts`.
///
/// `synth` is odg-synth's configuration; its initial joint flexion and standoff are replaced
/// by `config`'s (measured in docs/BENCHMARKS.md: on knife/all, 64 candidates, E_fc and E_dis
/// passes rose from 12 to 27 and 4 demonstrations were kept instead of 0).
/// Candidates (odg-synth's optimiser from initial poses aimed at the use part, see
/// [`DemoInit`]) go through odg-synth's energy thresholds, then the strict filters: depth
/// under `max_penetration_depth_m`, `min_use_part_share` of the contacts on the use part, and
/// success under both MuJoCo protocols. Rounds of `per_pair × max_candidates_per_grasp`
/// candidates run until `per_pair` are kept, for at most `max_rounds` rounds, plus
/// `extra_rounds_when_empty` when none was kept. With `earlier`, the run continues an earlier
/// one of the same settings from its end (see [`DemoProgress`]). `on_round` sees the state at
/// each round's end ([`DemoRound`]); its error ends the run. Deterministic in `seed`; the
/// output does not depend on the thread count.
pub fn curate_demos<K: Kinematics>(
    hand: &SynthHand<K>,
    object: &mut PreparedObject,
    use_parts: &[String],
    config: &DemoConfig,
    synth: &SynthConfig,
    seed: u64,
    earlier: Option<&DemoProgress>,
    on_round: &mut dyn FnMut(&DemoRound<'_>) -> Result<(), TransferError>,
) -> Result<CuratedDemos, TransferError> {
    let use_points = use_part_points(object, use_parts);
    if use_points.len() >= 8
        && let Ok(h) = Hull::try_from_points(&use_points, &object.id)
    {
        object.hull = h;
    }
    let sites = match config.init {
        DemoInit::UsePartNormal => approach_sites(object, use_parts, config.approach_clearance_m),
        DemoInit::UsePartHull => Vec::new(),
    };
    let object = &*object;
    let mut synth = synth.clone();
    synth.init.joint_mean_fraction = config.init_joint_mean_fraction;
    synth.init.standoff_m = config.init_standoff_m;
    let synth = &synth;
    let surface = object.energy_surface();
    let synth_object = object.synth_object(&surface);
    let f = &synth.filters;
    let per_round = config.per_pair * synth.max_candidates_per_grasp.max(1);
    let start = earlier.cloned().unwrap_or_default();
    let kept_before = start.kept;
    let mut funnel = start.funnel;
    let mut records: Vec<GraspRecord> = Vec::new();
    let mut rounds = start.rounds;
    let mut force_closures = start.force_closures;
    let known_before = force_closures.len();
    // The state at a round's end, for `on_round` and the result.
    macro_rules! state {
        () => {
            DemoRound {
                rounds,
                kept: kept_before + records.len(),
                records: &records,
                funnel: &funnel,
                force_closures: &force_closures,
                known_before,
                continued: earlier.is_some(),
                approach_sites: sites.len(),
                config,
            }
        };
    }
    while budget_left(config, kept_before + records.len(), rounds) {
        rounds += 1;
        let round_end = rounds * per_round;
        while kept_before + records.len() < config.per_pair && funnel.candidates < round_end {
            let first = funnel.candidates;
            let count = synth.batch_size.max(1).min(round_end - first);
            let batch: Vec<Candidate> = if sites.len() >= 8 {
                (first..first + count)
                    .into_par_iter()
                    .map(|i| {
                        let (stream, hull, _) =
                            aimed_candidate(hand, &sites, &synth.init, &object.id, seed, i)?;
                        optimize_candidate(
                            hand,
                            &synth_object,
                            &hull,
                            &synth.weights,
                            &synth.init,
                            &synth.optimizer,
                            stream,
                            i,
                        )
                        .map_err(|e| TransferError::stage("demonstration synthesis", e))
                    })
                    .collect::<Result<_, _>>()?
            } else {
                optimize_batch(
                    hand,
                    &synth_object,
                    &object.hull,
                    &synth.weights,
                    &synth.init,
                    &synth.optimizer,
                    seed,
                    first,
                    count,
                )
                .map_err(|e| TransferError::stage("demonstration synthesis", e))?
            };
            funnel.candidates += count;
            for c in &batch {
                force_closures.push(c.terms.force_closure);
                funnel.force_closure += (c.terms.force_closure > f.max_force_closure) as usize;
                funnel.distance += (c.terms.distance_m > f.max_distance_m) as usize;
            }
            let energetic: Vec<&Candidate> = batch
                .iter()
                .filter(|c| {
                    c.terms.force_closure <= f.max_force_closure
                        && c.terms.distance_m <= f.max_distance_m
                })
                .collect();
            funnel.passed_energy += energetic.len();
            type Post<'c> = (&'c Candidate, f64, Vec<(String, String, f64)>);
            let posts: Vec<Post<'_>> = energetic
                .par_iter()
                .map(|c| {
                    grasp_contacts(hand, object, &c.action, &synth.post).map(|(d, k)| (*c, d, k))
                })
                .collect::<Result<_, _>>()
                .map_err(|e| TransferError::stage("demonstration contacts", e))?;
            let mut passing = Vec::new();
            for (c, depth, contacts) in posts {
                if depth > config.max_penetration_depth_m {
                    funnel.depth += 1;
                    continue;
                }
                funnel.passed_depth += 1;
                let parts: Vec<String> = contacts.iter().map(|k| k.1.clone()).collect();
                let shares: Vec<f64> = contacts.iter().map(|k| k.2).collect();
                let share = share_of(&parts, &shares, use_parts);
                funnel.best_use_part_share = funnel.best_use_part_share.max(share);
                if share < config.min_use_part_share {
                    funnel.use_part_share += 1;
                    continue;
                }
                let (pre, squeeze) = pregrasp_and_squeeze(hand, object, &c.action, &synth.post)
                    .map_err(|e| TransferError::stage("demonstration pregrasp", e))?;
                passing.push((c, depth, contacts, pre, squeeze));
            }
            funnel.simulated += passing.len();
            let parsed: Vec<ParsedGrasp> = passing
                .iter()
                .map(|p| ParsedGrasp {
                    grasp: p.0.action,
                    pregrasp: Some(p.3),
                    squeeze: Some(p.4),
                })
                .collect();
            // The paper's protocol first, six-direction only on what held (both must pass).
            let mut sims = object.simulator.evaluate_batch(&parsed, Protocol::Paper);
            let held: Vec<usize> = (0..sims.len())
                .filter(|&i| sims[i].error.is_none() && sims[i].paper_success())
                .collect();
            let second: Vec<ParsedGrasp> = held.iter().map(|&i| parsed[i].clone()).collect();
            for (i, six) in held
                .into_iter()
                .zip(object.simulator.evaluate_batch(&second, Protocol::SixDir))
            {
                sims[i].six_dir = six.six_dir;
                sims[i].error = six.error;
            }
            for ((c, depth, contacts, pre, squeeze), sim) in passing.into_iter().zip(sims) {
                if sim.error.is_some() {
                    funnel.sim_error += 1;
                    continue;
                }
                if !sim.paper_success() {
                    funnel.paper += 1;
                    continue;
                }
                if !sim.six_dir_success() {
                    funnel.six_direction += 1;
                    continue;
                }
                funnel.passed_all += 1;
                if kept_before + records.len() >= config.per_pair {
                    continue;
                }
                records.push(GraspRecord {
                    source: Some(GraspSource::Demo),
                    ..grasp_record(object, seed, c, depth, &contacts, &pre, &squeeze, &sim)
                });
            }
        }
        on_round(&state!())?;
    }
    Ok(state!().snapshot())
}

/// A curation's state at the end of one of its rounds: what [`curate_demos`] would return had
/// its budget ended there. Given to its `on_round` callback, for progress and checkpoints (a
/// checkpoint's [`CuratedDemos`], written as a pair's files, continues like a finished run).
pub struct DemoRound<'a> {
    /// Rounds run, the earlier run's included.
    pub rounds: usize,
    /// Demonstrations kept, the earlier run's included.
    pub kept: usize,
    records: &'a [GraspRecord],
    funnel: &'a DemoFunnel,
    force_closures: &'a [f64],
    known_before: usize,
    continued: bool,
    approach_sites: usize,
    config: &'a DemoConfig,
}

impl DemoRound<'_> {
    /// Candidates over the whole run.
    pub fn candidates(&self) -> usize {
        self.funnel.candidates
    }

    /// The result so far.
    pub fn snapshot(&self) -> CuratedDemos {
        let mut funnel = *self.funnel;
        // Quartiles over every known value; an earlier run without recorded values keeps its
        // quartiles when nothing new was added.
        if self.force_closures.len() > self.known_before || !self.continued {
            let mut sorted = self.force_closures.to_vec();
            sorted.sort_by(f64::total_cmp);
            if !sorted.is_empty() {
                let at = |q: f64| sorted[((sorted.len() - 1) as f64 * q).round() as usize];
                funnel.force_closure_quartiles = [at(0.25), at(0.5), at(0.75)];
            }
        }
        CuratedDemos {
            force_closures: self.force_closures.to_vec(),
            candidates: funnel.candidates,
            rounds: self.rounds,
            approach_sites: self.approach_sites,
            no_demo_reason: funnel.no_demo_reason(self.config),
            funnel,
            records: self.records.to_vec(),
        }
    }
}
