//! The weighted energy `E(x)` of the 28-D configuration and its analytic gradient.
//!
//! `E = w_pen E_pen + w_attr E_attr + w_cov E_cov + w_joint E_joint + w_self E_self` (one file
//! per term). Each term adds `∂E/∂(link point)` into a [`LinkGradient`]; the hand's analytic
//! point Jacobians turn that into `∂E/∂a` (31-D action), and [`Parametrization::chain`] into
//! `∂E/∂x`.

use odg_core::math::{Point3, Vec3};
use odg_core::{ACTION_DIM, GraspAction};
use odg_synth::SynthHand;
use odg_synth::kinematics::{HandGeometry, Kinematics, LinkGradient};
use serde::{Deserialize, Serialize};

use super::object::AffordanceObject;
use super::parametrization::{CONFIG_DIM, Parametrization};
use super::{attraction, coverage, penetration};
// The hinge on the joint limits and the sphere-pair self-overlap are synthesis's own terms.
use crate::error::{BaselineError, Result};
use odg_synth::energy::{joint_limits, self_penetration};

/// Weights of the five terms (units: per metre, per radian). Defaults in docs/BASELINES.md.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AffOptWeights {
    /// E_pen, hand points inside the object (default 100 per metre).
    pub penetration: f64,
    /// E_attr, anchors to high-affordance points (default 10 per metre).
    pub attraction: f64,
    /// E_cov, clusters reached by an anchor (default 5 per metre).
    pub coverage: f64,
    /// E_joint, outside the joint limits (default 10 per radian).
    pub joint_limits: f64,
    /// E_self, overlapping link spheres (default 10 per metre).
    pub self_penetration: f64,
}

impl Default for AffOptWeights {
    fn default() -> Self {
        AffOptWeights {
            penetration: 100.0,
            attraction: 10.0,
            coverage: 5.0,
            joint_limits: 10.0,
            self_penetration: 10.0,
        }
    }
}

/// Unweighted term values at one configuration, and the weighted total.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct AffOptTerms {
    pub penetration_m: f64,
    pub attraction_m: f64,
    pub coverage_m: f64,
    pub joint_limits_rad: f64,
    pub self_penetration_m: f64,
    pub total: f64,
}

/// A finger anchor: a point on a fingertip link's pad and its palmar normal (link frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Anchor {
    pub link: usize,
    pub point_in_link: Point3,
    pub normal_in_link: Vec3,
}

/// An anchor at one configuration (object frame).
#[derive(Clone, Copy, Debug)]
pub(crate) struct PosedAnchor {
    pub link: usize,
    pub point_in_link: Point3,
    pub normal_in_link: Vec3,
    pub point: Point3,
    pub normal: Vec3,
}

impl PosedAnchor {
    /// Adds `∂E/∂u = g` for the anchor's normal `u = R_link u_link`: since link points are
    /// affine in their link coordinates, `∂u/∂a = J(p + u_link) − J(p)`.
    pub fn add_direction_gradient(&self, lg: &mut LinkGradient, g: &Vec3) {
        lg.add(self.link, &(self.point_in_link + self.normal_in_link), g);
        lg.add(self.link, &self.point_in_link, &-g);
    }
}

/// One anchor per fingertip: the mean point and mean normal of each fingertip's contact
/// candidates (`HandGeometry::fingertip_groups`).
pub fn fingertip_anchors(geom: &HandGeometry) -> Vec<Anchor> {
    geom.fingertip_groups
        .iter()
        .map(|g| {
            let c = &geom.contact_candidates;
            let n = g.len() as f64;
            Anchor {
                link: c[g[0]].link,
                point_in_link: Point3::from(
                    g.iter().map(|&i| c[i].point_in_link.coords).sum::<Vec3>() / n,
                ),
                normal_in_link: g
                    .iter()
                    .map(|&i| c[i].normal_in_link)
                    .sum::<Vec3>()
                    .try_normalize(1e-12)
                    .unwrap_or_else(Vec3::z),
            }
        })
        .collect()
}

/// Energy and `∂E/∂a` at an action.
pub fn evaluate_action<K: Kinematics>(
    hand: &SynthHand<K>,
    anchors: &[Anchor],
    object: &AffordanceObject<'_>,
    weights: &AffOptWeights,
    alignment_gamma: f64,
    action: &GraspAction,
) -> Result<(AffOptTerms, [f64; ACTION_DIM])> {
    let kin = &hand.kinematics;
    let geom = &hand.geometry;
    let pose = kin
        .forward(action)
        .map_err(|e| BaselineError::Kinematics(e.to_string()))?;
    let links: Vec<_> = (0..kin.num_links())
        .map(|l| kin.object_from_link(&pose, l))
        .collect();
    let mut lg = LinkGradient::new(links.len());
    let mut grad = [0.0; ACTION_DIM];
    let posed: Vec<PosedAnchor> = anchors
        .iter()
        .map(|a| PosedAnchor {
            link: a.link,
            point_in_link: a.point_in_link,
            normal_in_link: a.normal_in_link,
            point: links[a.link] * a.point_in_link,
            normal: links[a.link].rotation * a.normal_in_link,
        })
        .collect();
    let centers: Vec<Point3> = geom
        .spheres
        .iter()
        .map(|s| links[s.link] * s.center_in_link)
        .collect();
    let mut t = AffOptTerms {
        penetration_m: penetration::add(
            &geom.surface_points,
            &links,
            object,
            weights.penetration,
            &mut lg,
        ),
        attraction_m: attraction::add(&posed, object, alignment_gamma, weights.attraction, &mut lg),
        coverage_m: coverage::add(&posed, object, weights.coverage, &mut lg),
        joint_limits_rad: joint_limits::add(
            &geom.joint_limits_rad,
            &action.joints_rad,
            weights.joint_limits,
            &mut grad,
        ),
        self_penetration_m: self_penetration::add(
            geom,
            &centers,
            weights.self_penetration,
            &mut lg,
        ),
        total: 0.0,
    };
    lg.add_to_action_gradient(kin, &pose, &mut grad);
    t.total = weights.penetration * t.penetration_m
        + weights.attraction * t.attraction_m
        + weights.coverage * t.coverage_m
        + weights.joint_limits * t.joint_limits_rad
        + weights.self_penetration * t.self_penetration_m;
    Ok((t, grad))
}

/// Energy and `∂E/∂x` at a configuration.
pub fn evaluate<K: Kinematics>(
    hand: &SynthHand<K>,
    anchors: &[Anchor],
    object: &AffordanceObject<'_>,
    weights: &AffOptWeights,
    alignment_gamma: f64,
    param: &Parametrization,
    x: &[f64; CONFIG_DIM],
) -> Result<(AffOptTerms, [f64; CONFIG_DIM])> {
    let (t, g) = evaluate_action(
        hand,
        anchors,
        object,
        weights,
        alignment_gamma,
        &param.to_action(x),
    )?;
    Ok((t, param.chain(x, &g)))
}
