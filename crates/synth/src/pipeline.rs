//! Synthesis of one object end to end: candidates → energy filter → pregrasp / squeeze and
//! metrics → depth filter → MuJoCo (both protocols) → kept records and the object's yield.

use crate::adapters::object::GriddedSolid;
use crate::energy::{EnergyWeights, SynthHand, SynthObject};
use crate::error::SynthError;
use crate::init::{Hull, InitConfig};
use crate::kinematics::Kinematics;
use crate::optimize::{Candidate, OptimizerConfig, optimize_batch};
use crate::shard::{FailureCounts, GraspRecord, ObjectSummary};
use crate::surface::{PointGrid, SurfaceQuery};
use odg_core::grasp_file::ParsedGrasp;
use odg_core::math::Point3;
use odg_core::{ACTION_DIM, GraspAction, Mesh, NUM_FINGER_JOINTS};
use odg_geom::sdf_grid::{SdfGrid, SdfGridConfig};
use odg_geom::{PartLabels, Solid};
use odg_sim::{GraspEvaluation, Protocol, SimConfig, Simulator};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Which grasps are kept.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FilterConfig {
    /// Largest E_fc (default 1.0; DexGraspNet keeps < 0.3 of its unit-force E_fc).
    pub max_force_closure: f64,
    /// Largest E_dis, the summed contact distance, metres (default 0.025: 5 mm per fingertip).
    pub max_distance_m: f64,
    /// Largest penetration depth of the hand surface points, metres (default 0.002).
    pub max_penetration_depth_m: f64,
    /// Keep only grasps that succeed under the paper's protocol (default true).
    pub require_paper_success: bool,
    /// Keep only grasps that also succeed under the six-direction protocol (default true: the
    /// dataset keeps grasps that hold against gravity and against pulls in six directions).
    pub require_six_direction_success: bool,
}

impl Default for FilterConfig {
    fn default() -> Self {
        FilterConfig {
            max_force_closure: 1.0,
            max_distance_m: 0.025,
            max_penetration_depth_m: 0.002,
            require_paper_success: true,
            require_six_direction_success: true,
        }
    }
}

/// How pregrasp and squeeze are derived from a grasp.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PostConfig {
    /// Pregrasp joints move this fraction of the way to the open hand (each joint's limit
    /// nearest to 0 rad) (default 0.5).
    pub pregrasp_open_fraction: f64,
    /// Pregrasp root backs off along the palm normal by this, metres (default 0.03).
    pub pregrasp_backoff_m: f64,
    /// The squeeze closes the joint that moves the contacts most inwards by this much,
    /// the others in proportion, radians (default 0.15).
    pub squeeze_rad: f64,
    /// A hand surface point within this of the surface is a contact, metres (default 0.003).
    pub contact_threshold_m: f64,
}

impl Default for PostConfig {
    fn default() -> Self {
        PostConfig {
            pregrasp_open_fraction: 0.5,
            pregrasp_backoff_m: 0.03,
            squeeze_rad: 0.15,
            contact_threshold_m: 0.003,
        }
    }
}

/// Everything one synthesis run uses (saved beside the shards).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SynthConfig {
    pub weights: EnergyWeights,
    pub init: InitConfig,
    pub optimizer: OptimizerConfig,
    pub filters: FilterConfig,
    pub post: PostConfig,
    /// Candidates optimised per round (default 32).
    pub batch_size: usize,
    /// Stop after this many candidates per requested grasp (default 16).
    pub max_candidates_per_grasp: usize,
    /// Object surface samples for the object-inside-hand term (default 2000, DexGraspNet's).
    pub object_surface_points: usize,
    /// Objects whose convex hull is wider than this everywhere are too large for the hand,
    /// metres (default 0.16).
    pub max_graspable_width_m: f64,
    /// Objects whose hull is thinner than this somewhere... are too thin, metres (default 0.002).
    pub min_graspable_width_m: f64,
    /// Answer the energies' signed-distance queries from a precomputed grid (default true;
    /// false: the exact mesh queries, about ten times slower). Depth, contacts, squeeze and the
    /// filters always use the exact solid.
    pub use_sdf_grid: bool,
    /// Layout of that grid (default 2 mm cells, a 3 cm band around the object's box).
    pub sdf_grid: SdfGridConfig,
}

impl Default for SynthConfig {
    fn default() -> Self {
        SynthConfig {
            weights: EnergyWeights::default(),
            init: InitConfig::default(),
            optimizer: OptimizerConfig::default(),
            filters: FilterConfig::default(),
            post: PostConfig::default(),
            batch_size: 32,
            max_candidates_per_grasp: 16,
            object_surface_points: 2000,
            max_graspable_width_m: 0.16,
            min_graspable_width_m: 0.002,
            use_sdf_grid: true,
            sdf_grid: SdfGridConfig::default(),
        }
    }
}

/// Why an object cannot be synthesised at all.
#[derive(Debug, thiserror::Error)]
pub enum ObjectRejection {
    /// The object's hull is wider than the hand can span in every direction.
    /// Fix: scale the object down or raise `max_graspable_width_m`.
    #[error(
        "too large: the narrowest width of its convex hull is {width_m:.3} m, above the hand's {limit_m:.3} m"
    )]
    TooLarge { width_m: f64, limit_m: f64 },
    /// The object is (nearly) flat: no room for opposing fingers.
    #[error("too thin: its convex hull is {width_m:.4} m wide somewhere, below {limit_m:.4} m")]
    TooThin { width_m: f64, limit_m: f64 },
    /// The mesh is not a closed solid, or its scenes could not be built.
    #[error("unusable mesh: {0}")]
    BadMesh(String),
}

/// An object ready for synthesis: solid, parts, surface samples, hull and MuJoCo scenes.
pub struct PreparedObject {
    pub id: String,
    pub category: String,
    pub solid: Solid,
    pub parts: PartLabels,
    pub surface_points: PointGrid,
    pub hull: Hull,
    pub simulator: Simulator,
    /// The signed-distance grid of `solid`, when `SynthConfig::use_sdf_grid`.
    pub sdf_grid: Option<SdfGrid>,
}

impl std::fmt::Debug for PreparedObject {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PreparedObject")
            .field("id", &self.id)
            .field("category", &self.category)
            .finish_non_exhaustive()
    }
}

impl PreparedObject {
    /// Checks the object's size and builds what synthesis needs. `face_parts` indexes
    /// `part_names` per face (empty: the whole object is one part).
    pub fn try_new(
        id: &str,
        category: &str,
        mesh: &Mesh,
        face_parts: &[u16],
        part_names: &[String],
        config: &SynthConfig,
        seed: u64,
    ) -> Result<Self, ObjectRejection> {
        let bad = |e: &dyn std::fmt::Display| ObjectRejection::BadMesh(e.to_string());
        let solid = odg_geom::try_solid(mesh, id).map_err(|e| bad(&e))?;
        let parts = if face_parts.is_empty() {
            PartLabels::whole_object(mesh.faces.len())
        } else {
            PartLabels::try_new(part_names.to_vec(), face_parts.to_vec(), mesh.faces.len())
                .map_err(|e| bad(&e))?
        };
        let samples =
            odg_geom::sample::sample_surface(mesh, config.object_surface_points.max(1), seed)
                .map_err(|e| bad(&e))?;
        // The hull of the surface samples (not of every mesh vertex): close enough for
        // initial poses, and its size stays bounded for fine meshes.
        let hull = match Hull::try_from_points(&samples.points, id) {
            Ok(h) => h,
            Err(SynthError::BadObject { reason, .. }) if reason.contains("flat") => {
                return Err(ObjectRejection::TooThin {
                    width_m: 0.0,
                    limit_m: config.min_graspable_width_m,
                });
            }
            Err(e) => return Err(bad(&e)),
        };
        let width = hull.min_width_m();
        if width < config.min_graspable_width_m {
            return Err(ObjectRejection::TooThin {
                width_m: width,
                limit_m: config.min_graspable_width_m,
            });
        }
        if width > config.max_graspable_width_m {
            return Err(ObjectRejection::TooLarge {
                width_m: width,
                limit_m: config.max_graspable_width_m,
            });
        }
        let simulator = Simulator::try_new(mesh, &SimConfig::default()).map_err(|e| bad(&e))?;
        let sdf_grid = if config.use_sdf_grid {
            Some(SdfGrid::try_build(&solid, &config.sdf_grid).map_err(|e| bad(&e))?)
        } else {
            None
        };
        Ok(PreparedObject {
            id: id.into(),
            category: category.into(),
            solid,
            parts,
            surface_points: PointGrid::new(samples.points, 0.01),
            hull,
            simulator,
            sdf_grid,
        })
    }

    /// What the energies query: the grid (exact outside its band) or the exact solid.
    pub fn energy_surface(&self) -> EnergySurface<'_> {
        match &self.sdf_grid {
            Some(grid) => EnergySurface::Grid(GriddedSolid {
                grid,
                solid: &self.solid,
            }),
            None => EnergySurface::Exact(&self.solid),
        }
    }

    /// The object as the energies see it, querying `surface` (from [`Self::energy_surface`]).
    pub fn synth_object<'a>(&'a self, surface: &'a EnergySurface<'a>) -> SynthObject<'a> {
        SynthObject {
            id: self.id.clone(),
            surface,
            surface_points: self.surface_points.clone(),
            bounds: Some(self.solid.aabb()),
        }
    }
}

/// The signed-distance source of the energies (see [`PreparedObject::energy_surface`]).
#[derive(Clone, Copy, Debug)]
pub enum EnergySurface<'a> {
    Grid(GriddedSolid<'a>),
    Exact(&'a Solid),
}

impl SurfaceQuery for EnergySurface<'_> {
    #[inline]
    fn query(&self, p: &Point3) -> crate::surface::SurfaceSample {
        match self {
            EnergySurface::Grid(g) => g.query(p),
            EnergySurface::Exact(s) => SurfaceQuery::query(*s, p),
        }
    }
    fn bounds(&self) -> Option<(Point3, Point3)> {
        match self {
            EnergySurface::Grid(g) => g.bounds(),
            EnergySurface::Exact(s) => SurfaceQuery::bounds(*s),
        }
    }
}

/// Time spent per stage on one object, seconds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StageSeconds {
    pub optimize: f64,
    pub postprocess: f64,
    pub simulate: f64,
}

/// Pregrasp and squeeze of a grasp (see [`PostConfig`]).
pub fn pregrasp_and_squeeze<K: Kinematics>(
    hand: &SynthHand<K>,
    object: &PreparedObject,
    grasp: &GraspAction,
    post: &PostConfig,
) -> Result<(GraspAction, GraspAction), SynthError> {
    let geom = &hand.geometry;
    let root = grasp.try_root_pose().map_err(|e| SynthError::Kinematics {
        what: "grasp".into(),
        reason: e.to_string(),
    })?;
    let mut pregrasp = *grasp;
    for j in 0..NUM_FINGER_JOINTS {
        let [lo, hi] = geom.joint_limits_rad[j];
        let open = 0.0f64.clamp(lo, hi);
        pregrasp.joints_rad[j] += post.pregrasp_open_fraction * (open - grasp.joints_rad[j]);
    }
    let back = root.rotation * geom.palm.normal_in_root * post.pregrasp_backoff_m;
    for k in 0..3 {
        pregrasp.translation_m[k] -= back[k];
    }
    // Joint directions that move near-contact points into the object: Σ J_qᵀ(−n).
    let pose = hand.kinematics.forward(grasp)?;
    let mut push = [0.0f64; NUM_FINGER_JOINTS];
    for c in &geom.contact_candidates {
        let x = hand.kinematics.object_from_link(&pose, c.link) * c.point_in_link;
        let s = crate::surface::SurfaceQuery::query(&object.solid, &x);
        if s.signed_distance_m.abs() > 2.0 * post.contact_threshold_m {
            continue;
        }
        let j = hand
            .kinematics
            .point_jacobian(&pose, c.link, &c.point_in_link);
        let inward = -s.normal;
        for q in 0..NUM_FINGER_JOINTS {
            push[q] += j.column(9 + q).dot(&inward);
        }
    }
    let largest = push.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut squeeze = *grasp;
    if largest > 0.0 {
        for q in 0..NUM_FINGER_JOINTS {
            let [lo, hi] = geom.joint_limits_rad[q];
            squeeze.joints_rad[q] =
                (grasp.joints_rad[q] + post.squeeze_rad * push[q] / largest).clamp(lo, hi);
        }
    }
    Ok((pregrasp, squeeze))
}

/// Penetration depth and contact summary (link × part shares) of a grasp.
pub fn grasp_contacts<K: Kinematics>(
    hand: &SynthHand<K>,
    object: &PreparedObject,
    grasp: &GraspAction,
    post: &PostConfig,
) -> Result<(f64, Vec<(String, String, f64)>), SynthError> {
    let geom = &hand.geometry;
    let pose = hand.kinematics.forward(grasp)?;
    let posed: Vec<Point3> = geom
        .surface_points
        .iter()
        .map(|p| hand.kinematics.object_from_link(&pose, p.link) * p.point_in_link)
        .collect();
    let depth = odg_geom::metrics::penetration::penetration_depth(&object.solid, &posed).depth_m;
    let bounds = object.solid.aabb();
    let mut counts: std::collections::BTreeMap<(usize, u16), usize> = Default::default();
    let mut total = 0usize;
    for (p, lp) in posed.iter().zip(&geom.surface_points) {
        if crate::surface::distance_to_aabb(p, &bounds) > post.contact_threshold_m {
            continue;
        }
        let q = object.solid.query(p);
        if q.signed_distance_m < post.contact_threshold_m {
            *counts
                .entry((lp.link, object.parts.face_part[q.face as usize]))
                .or_default() += 1;
            total += 1;
        }
    }
    let contacts = counts
        .into_iter()
        .map(|((link, part), n)| {
            (
                geom.link_names[link].clone(),
                object.parts.names[part as usize].clone(),
                n as f64 / total as f64,
            )
        })
        .collect();
    Ok((depth, contacts))
}

/// Synthesises up to `per_object` kept grasps for `object` with run seed `seed`.
///
/// Rounds of `config.batch_size` candidates run until `per_object` grasps are kept or
/// `per_object × max_candidates_per_grasp` candidates were tried. Kept grasps are the first in
/// candidate order, so the output is the same for any thread count.
pub fn synthesize_object<K: Kinematics>(
    hand: &SynthHand<K>,
    object: &PreparedObject,
    config: &SynthConfig,
    per_object: usize,
    seed: u64,
) -> Result<(Vec<GraspRecord>, ObjectSummary, StageSeconds), SynthError> {
    let start = Instant::now();
    let surface = object.energy_surface();
    let synth_object = object.synth_object(&surface);
    let max_candidates = per_object * config.max_candidates_per_grasp.max(1);
    let mut stages = StageSeconds::default();
    let mut records: Vec<GraspRecord> = Vec::new();
    let (mut candidates, mut passed_energy, mut passed_depth, mut passed_sim) = (0, 0, 0, 0);
    let mut failures = FailureCounts::default();
    while records.len() < per_object && candidates < max_candidates {
        let count = config.batch_size.max(1).min(max_candidates - candidates);
        let t = Instant::now();
        let batch: Vec<Candidate> = optimize_batch(
            hand,
            &synth_object,
            &object.hull,
            &config.weights,
            &config.init,
            &config.optimizer,
            seed,
            candidates,
            count,
        )?;
        stages.optimize += t.elapsed().as_secs_f64();
        candidates += count;
        let t = Instant::now();
        let f = &config.filters;
        for c in &batch {
            failures.force_closure += (c.terms.force_closure > f.max_force_closure) as usize;
            failures.distance += (c.terms.distance_m > f.max_distance_m) as usize;
        }
        let energetic: Vec<&Candidate> = batch
            .iter()
            .filter(|c| {
                c.terms.force_closure <= f.max_force_closure
                    && c.terms.distance_m <= f.max_distance_m
            })
            .collect();
        passed_energy += energetic.len();
        use rayon::prelude::*;
        let posts: Vec<Result<_, SynthError>> = energetic
            .par_iter()
            .map(|c| {
                let (depth, contacts) = grasp_contacts(hand, object, &c.action, &config.post)?;
                let (pre, squeeze) = pregrasp_and_squeeze(hand, object, &c.action, &config.post)?;
                Ok((*c, depth, contacts, pre, squeeze))
            })
            .collect();
        let mut shallow = Vec::new();
        for p in posts {
            let p = p?;
            if p.1 <= f.max_penetration_depth_m {
                shallow.push(p);
            } else {
                failures.depth += 1;
            }
        }
        passed_depth += shallow.len();
        stages.postprocess += t.elapsed().as_secs_f64();
        let t = Instant::now();
        let parsed: Vec<ParsedGrasp> = shallow
            .iter()
            .map(|p| ParsedGrasp {
                grasp: p.0.action,
                pregrasp: Some(p.3),
                squeeze: Some(p.4),
            })
            .collect();
        let sims: Vec<GraspEvaluation> = object.simulator.evaluate_batch(&parsed, Protocol::Both);
        stages.simulate += t.elapsed().as_secs_f64();
        for ((c, depth, contacts, pre, squeeze), sim) in shallow.into_iter().zip(sims) {
            failures.sim_error += sim.error.is_some() as usize;
            failures.paper += !sim.paper_success() as usize;
            failures.six_direction += !sim.six_dir_success() as usize;
            failures.six_direction_initial_penetration +=
                sim.six_dir
                    .as_ref()
                    .is_some_and(|s| s.rejected_for_penetration) as usize;
            failures.paper_only += (sim.paper_success() && !sim.six_dir_success()) as usize;
            let ok = (!f.require_paper_success || sim.paper_success())
                && (!f.require_six_direction_success || sim.six_dir_success())
                && sim.error.is_none();
            if !ok {
                continue;
            }
            passed_sim += 1;
            if records.len() >= per_object {
                continue;
            }
            let arr = |a: &GraspAction| -> [f64; ACTION_DIM] {
                a.to_vec().try_into().expect("an action has 31 numbers")
            };
            let t = &c.terms;
            records.push(GraspRecord {
                object_id: object.id.clone(),
                category: object.category.clone(),
                grasp_index: c.index as u32,
                seed,
                grasp: arr(&c.action),
                pregrasp: arr(&pre),
                squeeze: arr(&squeeze),
                energy_total: t.total,
                energy_force_closure: t.force_closure,
                energy_distance_m: t.distance_m,
                energy_penetration_object_m: t.penetration_object_m,
                energy_penetration_hand_m: t.penetration_hand_m,
                energy_self_penetration_m: t.self_penetration_m,
                energy_joint_limits_rad: t.joint_limits_rad,
                penetration_depth_m: depth,
                contact_links: contacts.iter().map(|c| c.0.clone()).collect(),
                contact_parts: contacts.iter().map(|c| c.1.clone()).collect(),
                contact_shares: contacts.iter().map(|c| c.2).collect(),
                sim_paper_success: sim.paper_success(),
                sim_paper_displacement_m: sim.paper.as_ref().map_or(f64::NAN, |p| p.displacement_m),
                sim_six_success: sim.six_dir_success(),
                sim_six_directions_passed: sim.six_dir.as_ref().map_or(0, |s| {
                    s.directions.iter().filter(|d| d.success).count() as i32
                }),
            });
        }
    }
    let kept = records.len();
    let no_grasp_reason = (kept == 0).then(|| {
        if passed_energy == 0 {
            format!("no candidate of {candidates} reached the energy thresholds (E_fc ≤ {}, E_dis ≤ {} m)", config.filters.max_force_closure, config.filters.max_distance_m)
        } else if passed_depth == 0 {
            format!("{passed_energy} candidates passed the energies but all penetrate deeper than {} m", config.filters.max_penetration_depth_m)
        } else {
            format!("{passed_depth} candidates reached simulation and none held the object")
        }
    });
    let mean = |v: Vec<f64>| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
    let summary = ObjectSummary {
        object_id: object.id.clone(),
        category: object.category.clone(),
        seed,
        candidates,
        passed_energy,
        passed_depth,
        passed_sim,
        kept,
        yield_fraction: if candidates == 0 {
            0.0
        } else {
            kept as f64 / candidates as f64
        },
        six_direction_success_rate: mean(
            records
                .iter()
                .map(|r| if r.sim_six_success { 1.0 } else { 0.0 })
                .collect(),
        ),
        mean_penetration_depth_m: mean(records.iter().map(|r| r.penetration_depth_m).collect()),
        seconds: start.elapsed().as_secs_f64(),
        no_grasp_reason,
        stage_seconds: stages,
        failures,
    };
    Ok((records, summary, stages))
}
