//! The synthesis energy `E(a)` and its analytic gradient with respect to the 31-D action.
//!
//! `E = w_fc E_fc + w_dis E_dis + w_pen_obj E_pen_obj + w_pen_hand E_pen_hand + w_spen E_spen
//!  + w_joints E_joints` (DexGraspNet's terms; see `docs/SYNTH.md`). One file per term; each
//! term adds `∂E/∂x` of the link points it touches into a [`LinkGradient`], which the chain rule
//! through the hand's point Jacobians turns into `∂E/∂a` once per evaluation.

mod distance;
pub(crate) mod force_closure;
pub mod joint_limits;
mod penetration;
pub mod self_penetration;
mod task;

pub use force_closure::{force_closure_energy, friction_force_closure_energy};

use crate::error::SynthError;
use crate::kinematics::{HandGeometry, Kinematics, LinkGradient};
use crate::surface::{PointGrid, SurfaceQuery, SurfaceSample};
use odg_core::math::{Iso3, Point3, Vec3};
use odg_core::{ACTION_DIM, GraspAction};
use serde::{Deserialize, Serialize};

/// Weights of the energy terms. Defaults are DexGraspNet's (`E_fc + 100 E_dis + 100 E_pen +
/// 10 E_spen + 1 E_joints`), with its one penetration weight used for both directions.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnergyWeights {
    /// Force closure `‖nᵀG‖²` (default 1).
    pub force_closure: f64,
    /// Contact distance `Σ |sd(x_c) − target|` (default 100, per metre).
    pub distance: f64,
    /// Object surface points inside hand spheres, `Σ relu(r − ‖o − c‖)` (default 100, per metre).
    pub penetration_object: f64,
    /// Hand spheres inside the object, `Σ relu(r − sd(c))` (default 100, per metre).
    pub penetration_hand: f64,
    /// Overlap of sphere pairs on non-adjacent links (default 10, per metre).
    pub self_penetration: f64,
    /// Distance outside the joint limits (default 1, per radian).
    pub joint_limits: f64,
    /// Smallest contact force magnitude in E_fc, relative to the mean of 1 (default 0.2,
    /// BODex's floor; 1 gives DexGraspNet's unit forces).
    pub force_floor: f64,
    /// Friction coefficient of E_fc's contact forces (default 0: forces along the normals,
    /// DexGraspNet's; > 0: friction pyramids, BODex's manner, see
    /// [`force_closure::friction_force_closure_energy`]). Not written when 0, so settings
    /// files from before it read and compare unchanged.
    #[serde(skip_serializing_if = "is_zero")]
    pub force_closure_friction: f64,
    /// Contacts outside the object's task region ([`SynthObject::task_points`]), per metre
    /// beyond `task_radius_m` (default 0: off; synthesis has no task). Not written when 0.
    #[serde(skip_serializing_if = "is_zero")]
    pub task_contact: f64,
    /// How near a task point a contact counts as on the region, metres (default 0.01).
    #[serde(skip_serializing_if = "is_default_task_radius")]
    pub task_radius_m: f64,
}

fn is_default_task_radius(x: &f64) -> bool {
    *x == 0.01
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl Default for EnergyWeights {
    fn default() -> Self {
        EnergyWeights {
            force_closure: 1.0,
            distance: 100.0,
            penetration_object: 100.0,
            penetration_hand: 100.0,
            self_penetration: 10.0,
            joint_limits: 1.0,
            force_floor: 0.2,
            force_closure_friction: 0.0,
            task_contact: 0.0,
            task_radius_m: 0.01,
        }
    }
}

/// Unweighted values of each term at one action (the units of each weight's doc).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EnergyTerms {
    pub force_closure: f64,
    pub distance_m: f64,
    pub penetration_object_m: f64,
    pub penetration_hand_m: f64,
    pub self_penetration_m: f64,
    pub joint_limits_rad: f64,
    /// Contact distance beyond the task region, metres (0 without task points).
    #[serde(default)]
    pub task_contact_m: f64,
    /// The weighted sum.
    pub total: f64,
}

/// An object prepared for synthesis: its solid and a grid over its surface samples.
pub struct SynthObject<'a> {
    /// Object identifier (for messages and records).
    pub id: String,
    /// Signed distance queries against the object's solid.
    pub surface: &'a dyn SurfaceQuery,
    /// Surface samples (object frame) for the object-inside-hand term.
    pub surface_points: PointGrid,
    /// `surface.bounds()`, computed once (a mesh's bounds cost a pass over its vertices).
    pub bounds: Option<(Point3, Point3)>,
    /// Where the task wants the contacts (object frame; empty: no task, E_task is 0).
    pub task_points: Vec<Point3>,
}

impl<'a> SynthObject<'a> {
    /// Wraps a solid and its surface samples (grid cells of 1 cm).
    pub fn new(id: &str, surface: &'a dyn SurfaceQuery, surface_points: Vec<Point3>) -> Self {
        SynthObject {
            id: id.into(),
            surface,
            bounds: surface.bounds(),
            surface_points: PointGrid::new(surface_points, 0.01),
            task_points: Vec::new(),
        }
    }
}

impl std::fmt::Debug for SynthObject<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SynthObject")
            .field("id", &self.id)
            .field("surface_points", &self.surface_points.points().len())
            .finish()
    }
}

/// The hand as synthesis sees it: kinematics plus point sets.
#[derive(Debug)]
pub struct SynthHand<K> {
    pub kinematics: K,
    pub geometry: HandGeometry,
}

/// A contact point chosen for E_fc and E_dis, evaluated at one action.
#[derive(Clone, Copy, Debug)]
pub(crate) struct EvaluatedContact {
    pub link: usize,
    pub point_in_link: Point3,
    pub point_in_object: Point3,
    pub sample: SurfaceSample,
}

/// Everything one energy evaluation computes.
#[derive(Clone, Debug)]
pub struct Evaluation {
    pub terms: EnergyTerms,
    /// ∂E/∂a (weighted total), `[t 3, r6d 6, q 22]`.
    pub gradient: [f64; ACTION_DIM],
}

/// Evaluates the weighted energy and its gradient at `action` with the contact candidates
/// `contacts` (indices into `hand.geometry.contact_candidates`).
///
/// `contact_target_m` is the signed distance E_dis pulls contacts to (BODex's 1 cm early
/// target; 0 for touching). Object normals at the contacts are held fixed in E_fc's gradient
/// (as DexGraspNet, whose normals are face normals, piecewise constant).
pub fn evaluate<K: Kinematics>(
    hand: &SynthHand<K>,
    object: &SynthObject<'_>,
    weights: &EnergyWeights,
    action: &GraspAction,
    contacts: &[usize],
    contact_target_m: f64,
) -> Result<Evaluation, SynthError> {
    let kin = &hand.kinematics;
    let geom = &hand.geometry;
    let pose = kin.forward(action)?;
    let links: Vec<Iso3> = (0..kin.num_links())
        .map(|l| kin.object_from_link(&pose, l))
        .collect();
    let mut lg = LinkGradient::new(links.len());
    let mut gradient = [0.0; ACTION_DIM];
    let mut terms = EnergyTerms::default();

    let evaluated: Vec<EvaluatedContact> = contacts
        .iter()
        .map(|&c| {
            let lp = &geom.contact_candidates[c];
            let x = links[lp.link] * lp.point_in_link;
            EvaluatedContact {
                link: lp.link,
                point_in_link: lp.point_in_link,
                point_in_object: x,
                sample: object.surface.query(&x),
            }
        })
        .collect();
    terms.distance_m = distance::add(&evaluated, contact_target_m, weights.distance, &mut lg);
    terms.force_closure = force_closure::add(
        &evaluated,
        weights.force_floor,
        weights.force_closure_friction,
        weights.force_closure,
        &mut lg,
    );

    terms.task_contact_m = if weights.task_contact != 0.0 {
        task::add(
            &evaluated,
            &object.task_points,
            weights.task_radius_m,
            weights.task_contact,
            &mut lg,
        )
    } else {
        0.0
    };

    let sphere_centers: Vec<Point3> = geom
        .spheres
        .iter()
        .map(|s| links[s.link] * s.center_in_link)
        .collect();
    terms.penetration_object_m = penetration::add_object_in_hand(
        geom,
        &sphere_centers,
        &object.surface_points,
        weights.penetration_object,
        &mut lg,
    );
    terms.penetration_hand_m = penetration::add_hand_in_object(
        geom,
        &sphere_centers,
        object.surface,
        object.bounds.as_ref(),
        weights.penetration_hand,
        &mut lg,
    );
    terms.self_penetration_m =
        self_penetration::add(geom, &sphere_centers, weights.self_penetration, &mut lg);
    terms.joint_limits_rad = joint_limits::add(
        &geom.joint_limits_rad,
        &action.joints_rad,
        weights.joint_limits,
        &mut gradient,
    );

    lg.add_to_action_gradient(kin, &pose, &mut gradient);
    terms.total = weights.force_closure * terms.force_closure
        + weights.distance * terms.distance_m
        + weights.penetration_object * terms.penetration_object_m
        + weights.penetration_hand * terms.penetration_hand_m
        + weights.self_penetration * terms.self_penetration_m
        + weights.joint_limits * terms.joint_limits_rad
        + weights.task_contact * terms.task_contact_m;
    Ok(Evaluation { terms, gradient })
}

/// Adds `weight · g` for a point on a link (skips zero weights quickly).
#[inline]
pub(crate) fn push(
    lg: &mut LinkGradient,
    link: usize,
    point_in_link: &Point3,
    weight: f64,
    g: Vec3,
) {
    if weight != 0.0 {
        lg.add(link, point_in_link, &(g * weight));
    }
}

#[cfg(test)]
pub(crate) mod tests;
