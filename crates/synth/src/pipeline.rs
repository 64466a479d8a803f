//! Synthesis of one object end to end: candidates → energy filter → pregrasp / squeeze and
//! metrics → depth filter → MuJoCo (both protocols) → kept records and the object's yield.

use crate::adapters::object::GriddedSolid;
use crate::energy::{EnergyWeights, SynthHand, SynthObject};
use crate::error::SynthError;
use crate::init::{Hull, InitConfig};
use crate::kinematics::Kinematics;
use crate::optimize::{Candidate, OptimizerConfig, optimize_batch};
use crate::shard::{FailureCounts, GraspRecord, GraspSource, ObjectSummary};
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

impl FilterConfig {
    /// Whether `terms` are within the energy thresholds (E_fc and E_dis).
    pub fn passes_energies(&self, terms: &crate::energy::EnergyTerms) -> bool {
        terms.force_closure <= self.max_force_closure && terms.distance_m <= self.max_distance_m
    }
}

/// How the squeeze pose is derived from a grasp (see [`pregrasp_and_squeeze`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SqueezeMode {
    /// Session 1's: joints along `Σ J_qᵀ(−n)` over every contact candidate within twice
    /// `contact_threshold_m` of the surface, the largest change `squeeze_rad`. The pushes are
    /// not balanced: four fingers against a thumb push the object out of the hand.
    JointPush,
    /// BODex / DexGraspBench's: each fingertip contact (the optimiser's, or each fingertip's
    /// candidate nearest the surface) is moved onto the surface along the inward normal, then
    /// pressed in with the force-closure forces (`Δq = J_qᵀ f / k_p`, so that the position
    /// drives exert `f` once the finger rests on the object), each joint's change capped at
    /// `squeeze_rad`.
    ContactForces,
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
    /// Joint-push mode: the joint that moves the contacts most inwards closes by this much,
    /// the others in proportion. Contact-force mode: the largest change of any joint.
    /// Radians (default 0.15).
    pub squeeze_rad: f64,
    /// A hand surface point within this of the surface is a contact, metres (default 0.003).
    pub contact_threshold_m: f64,
    /// How the squeeze is made (default contact forces).
    pub squeeze_mode: SqueezeMode,
    /// Contact-force mode: mean pressing force per contact, newtons (default 4: five contacts
    /// press with 20 N in all, twenty times the 0.98 N weight of the simulated 0.1 kg object;
    /// the force-closure magnitudes share it out; measured against 2 N in `docs/SYNTH.md`).
    pub squeeze_force_n: f64,
    /// Contact-force mode: stiffness of the simulator's joint drives, N·m/rad (default 5, the
    /// `odg-sim` drive gain), which turns a joint torque into a target offset.
    pub drive_kp_nm_per_rad: f64,
    /// Contact-force mode and the snap: contacts farther than this from the surface are left
    /// alone, metres (default 0.01).
    pub squeeze_reach_m: f64,
    /// Before the filters, move the optimised grasp's contacts onto the surface (see
    /// [`snap_contacts_to_surface`]; default true): the paper's protocol turns gravity on at
    /// the grasp, so a fingertip a few millimetres short lets the object fall before the
    /// squeeze closes the gap.
    pub snap_to_surface: bool,
    /// Newton steps of the snap (default 3).
    pub snap_iterations: usize,
    /// Largest change of any joint in the snap, radians (default 0.2).
    pub snap_max_rad: f64,
    /// After the energy thresholds, settle each grasp in MuJoCo (`odg_sim::Simulator::settle`:
    /// the object fixed, the drives holding the grasp's joints, penetrating links pushed out)
    /// and go on with the settled joints (default false). Why: the energies see the hand's
    /// visual meshes, the simulator its collision capsules, which reach up to ~2.5 mm into the
    /// object at a snapped grasp; unbalanced, that push throws the object out of the hand the
    /// moment the paper's protocol starts.
    pub settle_in_simulator: bool,
    /// Then close each finger joint in MuJoCo towards the grasp's squeeze target until its
    /// link, or one beyond it, touches the object, and go on from there (default false). Why:
    /// along a phalanx's pad the visual mesh, where the contact candidates lie, is 1–1.5 mm
    /// outside the collision capsule, so a finger touching in the energies may not touch in the
    /// simulator, and under the paper's protocol the object falls before the squeeze closes it.
    pub close_in_simulator: bool,
    /// Closing in MuJoCo: joint step per increment, radians (default 0.005), increments at most
    /// (default 60), 2 steps each.
    pub close_step_rad: f64,
    pub close_max_increments: u32,
}

impl Default for PostConfig {
    fn default() -> Self {
        PostConfig {
            pregrasp_open_fraction: 0.5,
            pregrasp_backoff_m: 0.03,
            squeeze_rad: 0.15,
            contact_threshold_m: 0.003,
            squeeze_mode: SqueezeMode::ContactForces,
            squeeze_force_n: 4.0,
            drive_kp_nm_per_rad: 5.0,
            squeeze_reach_m: 0.01,
            snap_to_surface: true,
            snap_iterations: 3,
            snap_max_rad: 0.2,
            settle_in_simulator: false,
            close_in_simulator: false,
            close_step_rad: 0.005,
            close_max_increments: 60,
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
    /// Cheap rejections in simulation (default true): the six-direction protocol runs only on
    /// grasps that passed the paper's when both are required, the paper's rollout stops once
    /// the object has dropped and the six-direction one at its first failed direction, when
    /// that protocol is required. Kept grasps get the same results either way; rejected ones
    /// are rejected sooner (their failure counts then count six-direction failures among
    /// paper successes only).
    pub sim_early_exit: bool,
    /// Which surface of the hand the energies, depth and contacts see (default `visual`: its
    /// visual meshes; `collision`: the capsules and boxes MuJoCo collides). See
    /// [`HandSurface::hand`].
    pub hand_surface: HandSurface,
}

/// The hand surface synthesis works on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum HandSurface {
    /// The visual meshes (what the eval metrics and the viewer see).
    #[default]
    Visual,
    /// The collision geoms (what MuJoCo simulates).
    Collision,
}

impl HandSurface {
    /// `hand` with this surface ([`odg_hand::HandModel::with_collision_surfaces`]).
    pub fn hand(self, hand: odg_hand::HandModel) -> odg_hand::HandModel {
        match self {
            HandSurface::Visual => hand,
            HandSurface::Collision => hand.with_collision_surfaces(),
        }
    }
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
            sim_early_exit: true,
            hand_surface: HandSurface::Visual,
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
        let mut sim_config = SimConfig::default();
        if config.sim_early_exit {
            sim_config.paper.stop_when_dropped = config.filters.require_paper_success;
            sim_config.six_dir.stop_at_first_failure = config.filters.require_six_direction_success;
        }
        // The MuJoCo scenes build on one thread while the grid fills the other cores: 6–12%
        // less than one after the other (5 pool objects of 38k–303k faces, 2 cores).
        let (simulator, sdf_grid) = rayon::join(
            || Simulator::try_new(mesh, &sim_config),
            || {
                config
                    .use_sdf_grid
                    .then(|| SdfGrid::try_build(&solid, &config.sdf_grid))
                    .transpose()
            },
        );
        let simulator = simulator.map_err(|e| bad(&e))?;
        let sdf_grid = sdf_grid.map_err(|e| bad(&e))?;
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
            task_points: Vec::new(),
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

/// Pregrasp and squeeze of a grasp (see [`PostConfig`]). In contact-force mode the contacts
/// are each fingertip's candidate nearest the surface (see
/// [`pregrasp_and_squeeze_at_contacts`] to give them).
pub fn pregrasp_and_squeeze<K: Kinematics>(
    hand: &SynthHand<K>,
    object: &PreparedObject,
    grasp: &GraspAction,
    post: &PostConfig,
) -> Result<(GraspAction, GraspAction), SynthError> {
    let contacts = match post.squeeze_mode {
        SqueezeMode::JointPush => Vec::new(),
        SqueezeMode::ContactForces => nearest_fingertip_contacts(hand, object, grasp)?,
    };
    pregrasp_and_squeeze_at_contacts(hand, object, grasp, &contacts, post)
}

/// Each fingertip's contact candidate nearest the object's surface (exact solid).
pub fn nearest_fingertip_contacts<K: Kinematics>(
    hand: &SynthHand<K>,
    object: &PreparedObject,
    grasp: &GraspAction,
) -> Result<Vec<usize>, SynthError> {
    let pose = hand.kinematics.forward(grasp)?;
    let geom = &hand.geometry;
    Ok(geom
        .fingertip_groups
        .iter()
        .filter_map(|group| {
            group
                .iter()
                .map(|&i| {
                    let c = &geom.contact_candidates[i];
                    let x = hand.kinematics.object_from_link(&pose, c.link) * c.point_in_link;
                    (
                        SurfaceQuery::query(&object.solid, &x)
                            .signed_distance_m
                            .abs(),
                        i,
                    )
                })
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .map(|(_, i)| i)
        })
        .collect())
}

/// Pregrasp and squeeze of a grasp whose contacts (indices into the hand's contact
/// candidates) are `contacts`; joint-push mode ignores them.
pub fn pregrasp_and_squeeze_at_contacts<K: Kinematics>(
    hand: &SynthHand<K>,
    object: &PreparedObject,
    grasp: &GraspAction,
    contacts: &[usize],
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
    let squeeze = match post.squeeze_mode {
        SqueezeMode::JointPush => joint_push_squeeze(hand, object, grasp, post)?,
        SqueezeMode::ContactForces => contact_force_squeeze(hand, object, grasp, contacts, post)?,
    };
    Ok((pregrasp, squeeze))
}

/// Joint directions that move near-contact points into the object: `Σ J_qᵀ(−n)`, scaled so
/// the largest change is `squeeze_rad`.
fn joint_push_squeeze<K: Kinematics>(
    hand: &SynthHand<K>,
    object: &PreparedObject,
    grasp: &GraspAction,
    post: &PostConfig,
) -> Result<GraspAction, SynthError> {
    let geom = &hand.geometry;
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
    Ok(squeeze)
}

/// The joint change of the contact-force squeeze, before capping and clamping (see
/// [`SqueezeMode::ContactForces`]). Per contact `i` at signed distance `d_i` with outward
/// normal `n_i`, `a_i = J_qᵀ(−n_i)` (how the joints move the contact inwards):
/// `Δq = Σ_i a_i (max(d_i, 0)/‖a_i‖² + f_i/k_p)`. The first part is the least-norm joint step
/// that carries the contact onto the surface; the second makes the drives press with `f_i`
/// once it rests there. `f_i = squeeze_force_n · w_i` with `w` the force-closure magnitudes of
/// the contacts (`Σ w_i = n`, each ≥ the energies' force floor of 0.2), so the pushes balance
/// as E_fc balanced them (unbalanced pushes shove the object out of the hand).
pub fn contact_force_joint_step<K: Kinematics, S: SurfaceQuery + ?Sized>(
    hand: &SynthHand<K>,
    surface: &S,
    grasp: &GraspAction,
    contacts: &[usize],
    post: &PostConfig,
) -> Result<[f64; NUM_FINGER_JOINTS], SynthError> {
    contact_joint_step(
        hand,
        surface,
        grasp,
        contacts,
        post,
        false,
        post.squeeze_force_n,
    )
}

/// The snap: the grasp's joints clamped into their limits, then `snap_iterations` steps of
/// `Σ_i a_i d_i/‖a_i‖²` over the contacts within `squeeze_reach_m` (`d_i` signed, so a contact
/// inside the object backs out to the surface and one short of it closes in; `a_i = J_qᵀ(−n_i)`),
/// the total change of each joint capped at `snap_max_rad`. The root does not move.
pub fn snap_contacts_to_surface<K: Kinematics, S: SurfaceQuery + ?Sized>(
    hand: &SynthHand<K>,
    surface: &S,
    grasp: &GraspAction,
    contacts: &[usize],
    post: &PostConfig,
) -> Result<GraspAction, SynthError> {
    let limits = &hand.geometry.joint_limits_rad;
    let mut snapped = *grasp;
    for q in 0..NUM_FINGER_JOINTS {
        snapped.joints_rad[q] = snapped.joints_rad[q].clamp(limits[q][0], limits[q][1]);
    }
    let start = snapped.joints_rad;
    for _ in 0..post.snap_iterations {
        let step = contact_joint_step(hand, surface, &snapped, contacts, post, true, 0.0)?;
        for q in 0..NUM_FINGER_JOINTS {
            let [lo, hi] = limits[q];
            let cap = post.snap_max_rad;
            snapped.joints_rad[q] = (snapped.joints_rad[q] + step[q])
                .clamp(start[q] - cap, start[q] + cap)
                .clamp(lo, hi);
        }
    }
    Ok(snapped)
}

/// `Σ_i a_i (gap_i/‖a_i‖² + f_i/k_p)` over the contacts within reach: `gap_i = d_i` when
/// `signed_gap`, else `max(d_i, 0)`; `f_i = force_n · w_i` (force-closure magnitudes).
fn contact_joint_step<K: Kinematics, S: SurfaceQuery + ?Sized>(
    hand: &SynthHand<K>,
    surface: &S,
    grasp: &GraspAction,
    contacts: &[usize],
    post: &PostConfig,
    signed_gap: bool,
    force_n: f64,
) -> Result<[f64; NUM_FINGER_JOINTS], SynthError> {
    let geom = &hand.geometry;
    let pose = hand.kinematics.forward(grasp)?;
    let mut near = Vec::new();
    for &i in contacts {
        let c = geom.contact_candidates.get(i).ok_or_else(|| {
            SynthError::BadHand(format!(
                "contact index {i} is beyond the hand's {} contact candidates",
                geom.contact_candidates.len()
            ))
        })?;
        let x = hand.kinematics.object_from_link(&pose, c.link) * c.point_in_link;
        let s = surface.query(&x);
        if s.signed_distance_m.abs() <= post.squeeze_reach_m && s.normal.norm() > 0.5 {
            near.push((c, x, s));
        }
    }
    let mut step = [0.0f64; NUM_FINGER_JOINTS];
    if near.is_empty() {
        return Ok(step);
    }
    let points: Vec<Point3> = near.iter().map(|n| n.1).collect();
    let normals: Vec<odg_core::math::Vec3> = near.iter().map(|n| n.2.normal).collect();
    let (_, w) = crate::energy::force_closure::force_closure_energy(
        &points,
        &normals,
        crate::energy::EnergyWeights::default().force_floor,
    );
    for ((c, _, s), w_i) in near.iter().zip(&w) {
        let j = hand
            .kinematics
            .point_jacobian(&pose, c.link, &c.point_in_link);
        let inward = -s.normal;
        let a: [f64; NUM_FINGER_JOINTS] = std::array::from_fn(|q| j.column(9 + q).dot(&inward));
        let a2: f64 = a.iter().map(|v| v * v).sum();
        if a2 < 1e-12 {
            continue;
        }
        let gap = if signed_gap {
            s.signed_distance_m
        } else {
            s.signed_distance_m.max(0.0)
        };
        let scale = gap / a2 + force_n * w_i / post.drive_kp_nm_per_rad;
        for q in 0..NUM_FINGER_JOINTS {
            step[q] += a[q] * scale;
        }
    }
    Ok(step)
}

fn contact_force_squeeze<K: Kinematics>(
    hand: &SynthHand<K>,
    object: &PreparedObject,
    grasp: &GraspAction,
    contacts: &[usize],
    post: &PostConfig,
) -> Result<GraspAction, SynthError> {
    let step = contact_force_joint_step(hand, &object.solid, grasp, contacts, post)?;
    let mut squeeze = *grasp;
    for q in 0..NUM_FINGER_JOINTS {
        let [lo, hi] = hand.geometry.joint_limits_rad[q];
        squeeze.joints_rad[q] = (grasp.joints_rad[q]
            + step[q].clamp(-post.squeeze_rad, post.squeeze_rad))
        .clamp(lo, hi);
    }
    Ok(squeeze)
}

/// Both protocols on `grasps`; with `sim_early_exit` and both protocols required, the
/// six-direction protocol only on the grasps that passed the paper's (a grasp failing the
/// paper's is rejected either way).
fn simulate_staged(
    simulator: &Simulator,
    grasps: &[ParsedGrasp],
    config: &SynthConfig,
) -> Vec<GraspEvaluation> {
    let f = &config.filters;
    if !(config.sim_early_exit && f.require_paper_success && f.require_six_direction_success) {
        return simulator.evaluate_batch(grasps, Protocol::Both);
    }
    let mut sims = simulator.evaluate_batch(grasps, Protocol::Paper);
    let held: Vec<usize> = (0..sims.len())
        .filter(|&i| sims[i].paper_success() && sims[i].error.is_none())
        .collect();
    let second: Vec<ParsedGrasp> = held.iter().map(|&i| grasps[i].clone()).collect();
    for (i, six) in held
        .into_iter()
        .zip(simulator.evaluate_batch(&second, Protocol::SixDir))
    {
        let s = &mut sims[i];
        s.six_dir = six.six_dir;
        // The six-direction protocol starts at the pregrasp: report that one (as `Both`).
        if six.initial_penetration_m.is_some() {
            s.initial_penetration_m = six.initial_penetration_m;
        }
        s.error = s.error.take().or(six.error);
    }
    sims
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
        let checked = check_candidates(hand, object, &synth_object, config, batch, &mut stages)?;
        for c in checked {
            failures.count(&c, &config.filters);
            passed_energy += c.passed_energy() as usize;
            passed_depth += c.passed_depth() as usize;
            if c.verdict != Verdict::Kept {
                continue;
            }
            passed_sim += 1;
            if records.len() >= per_object {
                continue;
            }
            records.extend(c.record(object, seed));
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

/// What the checks decided about one candidate, at the first check it failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// Passed every filter the configuration requires.
    Kept,
    /// E_fc or E_dis over its threshold (the energies are in the candidate's terms).
    Energy,
    /// Hand points deeper in the object than `max_penetration_depth_m`.
    TooDeep,
    /// Simulated and failed a required protocol (the object dropped or moved too far).
    Dropped,
    /// The simulator reported an error.
    SimError,
}

impl Verdict {
    /// A short word for messages and counts.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Kept => "kept",
            Verdict::Energy => "energy",
            Verdict::TooDeep => "penetration",
            Verdict::Dropped => "dropped",
            Verdict::SimError => "sim-error",
        }
    }
}

/// A candidate after [`check_candidates`]: the (snapped) grasp with its energies, and what each
/// check it reached found.
#[derive(Clone, Debug)]
pub struct CheckedCandidate {
    pub candidate: Candidate,
    pub verdict: Verdict,
    /// Penetration depth of the hand surface points, metres (None: stopped at the energies).
    pub depth_m: Option<f64>,
    /// Contact summary (link, part, share), as in the shard.
    pub contacts: Vec<(String, String, f64)>,
    pub pregrasp: Option<GraspAction>,
    pub squeeze: Option<GraspAction>,
    /// Both protocols' results (None: not simulated).
    pub sim: Option<GraspEvaluation>,
}

impl CheckedCandidate {
    /// Whether it passed the energy thresholds.
    pub fn passed_energy(&self) -> bool {
        self.verdict != Verdict::Energy
    }

    /// Whether it passed the depth filter too (and was simulated).
    pub fn passed_depth(&self) -> bool {
        self.sim.is_some()
    }

    /// Its shard record, once it was simulated (None before).
    pub fn record(&self, object: &PreparedObject, seed: u64) -> Option<GraspRecord> {
        let sim = self.sim.as_ref()?;
        Some(grasp_record(
            object,
            seed,
            &self.candidate,
            self.depth_m?,
            &self.contacts,
            self.pregrasp.as_ref()?,
            self.squeeze.as_ref()?,
            sim,
        ))
    }
}

impl FailureCounts {
    /// Counts one checked candidate's failures (an energy failure counts under each term over
    /// its threshold).
    pub fn count(&mut self, c: &CheckedCandidate, filters: &FilterConfig) {
        let t = &c.candidate.terms;
        self.force_closure += (t.force_closure > filters.max_force_closure) as usize;
        self.distance += (t.distance_m > filters.max_distance_m) as usize;
        self.depth += (c.verdict == Verdict::TooDeep) as usize;
        if let Some(sim) = &c.sim {
            self.sim_error += sim.error.is_some() as usize;
            self.paper += !sim.paper_success() as usize;
            self.six_direction_tested += sim.six_dir.is_some() as usize;
            self.six_direction += (sim.six_dir.is_some() && !sim.six_dir_success()) as usize;
            self.six_direction_initial_penetration +=
                sim.six_dir
                    .as_ref()
                    .is_some_and(|s| s.rejected_for_penetration) as usize;
            self.paper_only += (sim.paper_success() && !sim.six_dir_success()) as usize;
        }
    }
}

/// Runs optimised candidates through every check of the synthesis, in order: the snap onto
/// the surface (`post.snap_to_surface`) and energies at the snapped grasp, the energy
/// thresholds, depth, pregrasp and squeeze, then both MuJoCo protocols (staged as
/// `sim_early_exit` says). The result is in the input's order. Synthesis keeps the `Kept`
/// ones; inference (`odg-infer`'s validation) uses the same path on refined samples.
pub fn check_candidates<K: Kinematics>(
    hand: &SynthHand<K>,
    object: &PreparedObject,
    synth_object: &SynthObject<'_>,
    config: &SynthConfig,
    mut batch: Vec<Candidate>,
    stages: &mut StageSeconds,
) -> Result<Vec<CheckedCandidate>, SynthError> {
    use rayon::prelude::*;
    let t = Instant::now();
    if config.post.snap_to_surface {
        // The filters, records and simulation see the snapped grasp and its energies.
        batch
            .par_iter_mut()
            .try_for_each(|c| -> Result<(), SynthError> {
                let snapped = snap_contacts_to_surface(
                    hand,
                    &object.solid,
                    &c.action,
                    &c.contacts,
                    &config.post,
                )?;
                c.terms = crate::energy::evaluate(
                    hand,
                    synth_object,
                    &config.weights,
                    &snapped,
                    &c.contacts,
                    0.0,
                )?
                .terms;
                c.action = snapped;
                Ok(())
            })?;
    }
    let f = &config.filters;
    let mut checked: Vec<CheckedCandidate> = batch
        .into_iter()
        .map(|candidate| {
            let energetic = f.passes_energies(&candidate.terms);
            CheckedCandidate {
                candidate,
                verdict: if energetic {
                    Verdict::Kept
                } else {
                    Verdict::Energy
                },
                depth_m: None,
                contacts: Vec::new(),
                pregrasp: None,
                squeeze: None,
                sim: None,
            }
        })
        .collect();
    stages.postprocess += t.elapsed().as_secs_f64();
    if config.post.settle_in_simulator || config.post.close_in_simulator {
        let t = Instant::now();
        fit_in_simulator(hand, object, synth_object, config, &mut checked)?;
        stages.simulate += t.elapsed().as_secs_f64();
    }
    let t = Instant::now();
    checked
        .par_iter_mut()
        .filter(|c| c.verdict == Verdict::Kept)
        .try_for_each(|c| -> Result<(), SynthError> {
            let (depth, contacts) =
                grasp_contacts(hand, object, &c.candidate.action, &config.post)?;
            let (pre, squeeze) = pregrasp_and_squeeze_at_contacts(
                hand,
                object,
                &c.candidate.action,
                &c.candidate.contacts,
                &config.post,
            )?;
            c.depth_m = Some(depth);
            c.contacts = contacts;
            c.pregrasp = Some(pre);
            c.squeeze = Some(squeeze);
            if !(depth <= f.max_penetration_depth_m) {
                c.verdict = Verdict::TooDeep;
            }
            Ok(())
        })?;
    stages.postprocess += t.elapsed().as_secs_f64();
    let t = Instant::now();
    let to_simulate: Vec<usize> = (0..checked.len())
        .filter(|&i| checked[i].verdict == Verdict::Kept)
        .collect();
    let parsed: Vec<ParsedGrasp> = to_simulate
        .iter()
        .map(|&i| ParsedGrasp {
            grasp: checked[i].candidate.action,
            pregrasp: checked[i].pregrasp,
            squeeze: checked[i].squeeze,
        })
        .collect();
    let sims = simulate_staged(&object.simulator, &parsed, config);
    stages.simulate += t.elapsed().as_secs_f64();
    for (i, sim) in to_simulate.into_iter().zip(sims) {
        let c = &mut checked[i];
        let ok = (!f.require_paper_success || sim.paper_success())
            && (!f.require_six_direction_success || sim.six_dir_success());
        c.verdict = if sim.error.is_some() {
            Verdict::SimError
        } else if ok {
            Verdict::Kept
        } else {
            Verdict::Dropped
        };
        c.sim = Some(sim);
    }
    Ok(checked)
}

/// `post.settle_in_simulator` / `close_in_simulator`: the candidates still `Kept` are settled
/// in MuJoCo, then closed onto the object there, and go on with the joints reached (the root
/// does not move) and the energies there, which must pass the thresholds again. A grasp MuJoCo
/// cannot settle or close keeps the joints it had (its rollout will say why).
fn fit_in_simulator<K: Kinematics>(
    hand: &SynthHand<K>,
    object: &PreparedObject,
    synth_object: &SynthObject<'_>,
    config: &SynthConfig,
    checked: &mut [CheckedCandidate],
) -> Result<(), SynthError> {
    use rayon::prelude::*;
    let (f, post) = (&config.filters, &config.post);
    checked
        .par_iter_mut()
        .filter(|c| c.verdict == Verdict::Kept)
        .try_for_each(|c| -> Result<(), SynthError> {
            let mut fitted = c.candidate.action;
            if post.settle_in_simulator {
                if let Ok(s) = object.simulator.settle(&fitted) {
                    fitted = s.settled;
                }
            }
            if post.close_in_simulator {
                let (_, squeeze) = pregrasp_and_squeeze_at_contacts(
                    hand,
                    object,
                    &fitted,
                    &c.candidate.contacts,
                    post,
                )?;
                if let Ok((closed, _)) = object.simulator.close_until_contact(
                    &fitted,
                    &squeeze.joints_rad,
                    post.close_step_rad,
                    2,
                    post.close_max_increments,
                ) {
                    fitted = closed.settled;
                }
            }
            c.candidate.terms = crate::energy::evaluate(
                hand,
                synth_object,
                &config.weights,
                &fitted,
                &c.candidate.contacts,
                0.0,
            )?
            .terms;
            c.candidate.action = fitted;
            if !f.passes_energies(&c.candidate.terms) {
                c.verdict = Verdict::Energy;
            }
            Ok(())
        })
}

/// The shard record of a kept candidate: its grasp, pregrasp and squeeze, energies, depth,
/// contacts (link, part, share) and both protocols' results.
#[allow(clippy::too_many_arguments)]
pub fn grasp_record(
    object: &PreparedObject,
    seed: u64,
    c: &Candidate,
    depth: f64,
    contacts: &[(String, String, f64)],
    pre: &GraspAction,
    squeeze: &GraspAction,
    sim: &odg_sim::GraspEvaluation,
) -> GraspRecord {
    let arr = |a: &GraspAction| -> [f64; ACTION_DIM] {
        a.to_vec().try_into().expect("an action has 31 numbers")
    };
    let t = &c.terms;
    GraspRecord {
        object_id: object.id.clone(),
        category: object.category.clone(),
        grasp_index: c.index as u32,
        seed,
        grasp: arr(&c.action),
        pregrasp: arr(pre),
        squeeze: arr(squeeze),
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
        source: Some(GraspSource::Scale),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface::SphereSolid;
    use crate::test_hand::TestHand;
    use odg_core::math::Vec3;

    /// A test hand curled by 0.3 rad under a large sphere, its fingertips a few mm short of it.
    fn curled_hand_under_a_sphere() -> (SynthHand<TestHand>, SphereSolid, GraspAction, Vec<usize>) {
        let hand = SynthHand {
            kinematics: TestHand::new(),
            geometry: TestHand::new().geometry(),
        };
        let grasp =
            GraspAction::from_pose(&odg_core::math::Iso3::identity(), [0.3; NUM_FINGER_JOINTS]);
        let contacts: Vec<usize> = hand
            .geometry
            .fingertip_groups
            .iter()
            .map(|g| g[0])
            .collect();
        let pose = hand.kinematics.forward(&grasp).unwrap();
        let tips: Vec<Point3> = contacts
            .iter()
            .map(|&i| {
                let c = &hand.geometry.contact_candidates[i];
                hand.kinematics.object_from_link(&pose, c.link) * c.point_in_link
            })
            .collect();
        let mean = tips.iter().map(|p| p.coords).sum::<Vec3>() / tips.len() as f64;
        let radius_m = 0.08;
        let sphere = SphereSolid {
            center: Point3::from(mean + Vec3::new(0.0, 0.0, radius_m + 0.004)),
            radius_m,
        };
        (hand, sphere, grasp, contacts)
    }

    fn contact_distances(
        hand: &SynthHand<TestHand>,
        sphere: &SphereSolid,
        grasp: &GraspAction,
        contacts: &[usize],
    ) -> Vec<(Point3, f64, Vec3)> {
        let pose = hand.kinematics.forward(grasp).unwrap();
        contacts
            .iter()
            .map(|&i| {
                let c = &hand.geometry.contact_candidates[i];
                let x = hand.kinematics.object_from_link(&pose, c.link) * c.point_in_link;
                let s = sphere.query(&x);
                (x, s.signed_distance_m, s.normal)
            })
            .collect()
    }

    fn apply(grasp: &GraspAction, step: &[f64; NUM_FINGER_JOINTS]) -> GraspAction {
        let mut a = *grasp;
        for q in 0..NUM_FINGER_JOINTS {
            a.joints_rad[q] += step[q];
        }
        a
    }

    #[test]
    fn settling_in_the_simulator_backs_pressed_fingers_out_and_rescores_the_grasp() {
        let hand = crate::adapters::hand::synth_hand(
            odg_hand::HandModel::try_shadow_default().expect("the Shadow Hand (scripts/setup)"),
        )
        .unwrap();
        let mesh = odg_sim::demo::demo_cylinder();
        let config = SynthConfig {
            post: PostConfig {
                settle_in_simulator: true,
                ..PostConfig::default()
            },
            ..SynthConfig::default()
        };
        let object =
            PreparedObject::try_new("demo-cylinder", "cylinder", &mesh, &[], &[], &config, 0)
                .unwrap();
        let surface = object.energy_surface();
        let synth_object = object.synth_object(&surface);
        // The demo grasp touches the cylinder; pressing every finger twice its squeeze further
        // in drives the capsules ~3 cm into it. The drives keep targeting those joints, so
        // settling backs them out only part of the way (docs/SIM.md: 33 to 23 mm).
        let demo = odg_sim::demo::design_cylinder_grasp(&object.simulator).unwrap();
        let mut pressed = demo.grasp;
        for q in 0..NUM_FINGER_JOINTS {
            let [lo, hi] = hand.geometry.joint_limits_rad[q];
            let squeeze = demo.squeeze.unwrap().joints_rad[q];
            pressed.joints_rad[q] =
                (pressed.joints_rad[q] + 2.0 * (squeeze - pressed.joints_rad[q])).clamp(lo, hi);
        }
        let contacts = nearest_fingertip_contacts(&hand, &object, &pressed).unwrap();
        let terms = crate::energy::evaluate(
            &hand,
            &synth_object,
            &config.weights,
            &pressed,
            &contacts,
            0.0,
        )
        .unwrap()
        .terms;
        let candidate = Candidate {
            index: 0,
            stream_seed: 0,
            initial: pressed,
            action: pressed,
            contacts: contacts.clone(),
            terms,
            acceptance_rate: 0.0,
        };
        let mut checked = vec![CheckedCandidate {
            candidate,
            verdict: Verdict::Kept,
            depth_m: None,
            contacts: Vec::new(),
            pregrasp: None,
            squeeze: None,
            sim: None,
        }];
        fit_in_simulator(&hand, &object, &synth_object, &config, &mut checked).unwrap();
        let settled = checked[0].candidate.action;
        assert_eq!(
            settled.translation_m, pressed.translation_m,
            "the root stays"
        );
        assert_eq!(settled.rot6d, pressed.rot6d, "the root stays");
        let penetration =
            |a: &GraspAction| object.simulator.settle(a).unwrap().initial_penetration_m;
        let (before, after) = (penetration(&pressed), penetration(&settled));
        assert!(
            before > 0.003 && after < 0.8 * before,
            "MuJoCo penetration {before} m pressed, {after} m settled"
        );
        let rescored = crate::energy::evaluate(
            &hand,
            &synth_object,
            &config.weights,
            &settled,
            &contacts,
            0.0,
        )
        .unwrap()
        .terms;
        assert_eq!(
            checked[0].candidate.terms, rescored,
            "energies of the settled grasp"
        );
        let f = &config.filters;
        let passes = rescored.force_closure <= f.max_force_closure
            && rescored.distance_m <= f.max_distance_m;
        assert_eq!(checked[0].verdict == Verdict::Kept, passes);
    }

    #[test]
    fn contact_squeeze_carries_fingertips_onto_the_surface_and_presses_them_in() {
        let (hand, sphere, grasp, contacts) = curled_hand_under_a_sphere();
        let before = contact_distances(&hand, &sphere, &grasp, &contacts);
        for (_, d, _) in &before {
            assert!(*d > 0.001 && *d < 0.01, "setup: fingertip gap {d} m");
        }
        // Gap closing alone (no force): every fingertip ends on the surface (first order).
        let touch = PostConfig {
            squeeze_force_n: 0.0,
            ..PostConfig::default()
        };
        let step = contact_force_joint_step(&hand, &sphere, &grasp, &contacts, &touch).unwrap();
        let after = contact_distances(&hand, &sphere, &apply(&grasp, &step), &contacts);
        for ((x0, d0, n0), (x1, d1, _)) in before.iter().zip(&after) {
            assert!(d1.abs() < 0.2 * d0, "gap {d0} m became {d1} m, not ~0");
            let inward = (x1 - x0).dot(&-n0);
            assert!(
                inward > 0.8 * d0,
                "fingertip moved {inward} m inwards for a gap of {d0} m"
            );
        }
        // With the pressing force the targets lie inside the object, deeper for more force.
        let press = PostConfig::default();
        let step = contact_force_joint_step(&hand, &sphere, &grasp, &contacts, &press).unwrap();
        let pressed = contact_distances(&hand, &sphere, &apply(&grasp, &step), &contacts);
        let strong = PostConfig {
            squeeze_force_n: 2.0 * press.squeeze_force_n,
            ..press
        };
        let step2 = contact_force_joint_step(&hand, &sphere, &grasp, &contacts, &strong).unwrap();
        let pressed2 = contact_distances(&hand, &sphere, &apply(&grasp, &step2), &contacts);
        for ((_, d1, _), (_, d2, _)) in pressed.iter().zip(&pressed2) {
            assert!(*d1 < 0.0, "pressed target {d1} m is not inside the object");
            assert!(
                d2 < d1,
                "doubling the force did not press deeper ({d2} vs {d1})"
            );
        }
        // Far contacts are left alone.
        let far = PostConfig {
            squeeze_reach_m: 0.001,
            ..press
        };
        let step = contact_force_joint_step(&hand, &sphere, &grasp, &contacts, &far).unwrap();
        assert!(step.iter().all(|q| *q == 0.0), "{step:?}");
    }

    #[test]
    fn contact_squeeze_is_capped_and_stays_within_the_limits() {
        let (hand, sphere, grasp, contacts) = curled_hand_under_a_sphere();
        let post = PostConfig {
            squeeze_force_n: 50.0,
            squeeze_rad: 0.05,
            ..PostConfig::default()
        };
        let step = contact_force_joint_step(&hand, &sphere, &grasp, &contacts, &post).unwrap();
        assert!(
            step.iter().any(|q| q.abs() > 0.05),
            "the cap is not exercised"
        );
        let bad = contact_force_joint_step(&hand, &sphere, &grasp, &[10_000], &post);
        assert!(bad.unwrap_err().to_string().contains("10000"));
    }

    #[test]
    fn the_hand_surface_is_read_from_the_config_and_an_unknown_one_is_refused() {
        let config: SynthConfig = serde_json::from_str(r#"{"hand_surface": "collision"}"#).unwrap();
        assert_eq!(config.hand_surface, HandSurface::Collision);
        let default: SynthConfig = serde_json::from_str("{}").unwrap();
        assert_eq!(default.hand_surface, HandSurface::Visual);
        let err = serde_json::from_str::<SynthConfig>(r#"{"hand_surface": "capsules"}"#)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("capsules") && err.contains("collision"),
            "{err}"
        );
    }
}
