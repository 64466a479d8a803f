//! Per-grasp geometry metrics, functional alignment, and style diversity.

use odg_core::GraspAction;
use odg_core::math::Point3;
use odg_geom::metrics::{
    ContactSummary, HandGeometry, LinkSolid, MetricsConfig, MetricsObject, grasp_metrics,
};
use odg_hand::HandModel;
use odg_hand::points::{ContactCandidatesConfig, HandPoints, SurfacePointsConfig};
use serde::{Deserialize, Serialize};

use crate::error::{EvalError, Result};
use crate::samples::Target;

/// The paper's threshold: at least this share of contacts on the target part.
pub const ALIGN_MIN_TARGET_SHARE: f64 = 0.7;

/// The Shadow Hand prepared for the metrics (computed once per run).
pub struct EvalHand {
    pub model: HandModel,
    surface: HandPoints,
    keypoints: HandPoints,
    solids: Vec<(usize, LinkSolid)>,
}

impl std::fmt::Debug for EvalHand {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("EvalHand").finish_non_exhaustive()
    }
}

/// Geometry metrics of one grasp.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GeometryMetrics {
    /// Deepest hand surface point inside the object, centimetres.
    pub penetration_depth_cm: f64,
    /// Hand ∩ object solid volume on the 1 mm voxel grid, cm³.
    pub intersection_volume_cm3: f64,
    /// Contacting hand keypoints per object part (`[part, count]`, parts with contacts).
    pub contacts_per_part: Vec<(String, usize)>,
    /// ≥ 70% of contacts on a target part and none on an avoid part.
    pub aligned: bool,
}

impl EvalHand {
    /// Loads the default Shadow Hand with surface samples (depth), link solids (volume) and
    /// contact candidates (contacts).
    pub fn try_default() -> Result<Self> {
        let model = HandModel::try_shadow_default().map_err(|e| EvalError::Hand(e.to_string()))?;
        let surface = model.surface_points(&SurfacePointsConfig::default());
        let keypoints = model.contact_candidates(&ContactCandidatesConfig::default());
        let mut solids = Vec::new();
        for (i, link) in model.links().iter().enumerate() {
            if link.surface_mesh.faces.is_empty() {
                continue;
            }
            let s = LinkSolid::try_new(&link.name, &link.surface_mesh)
                .map_err(|e| EvalError::Hand(format!("solid of link {}: {e}", link.name)))?;
            solids.push((i, s));
        }
        Ok(EvalHand {
            model,
            surface,
            keypoints,
            solids,
        })
    }

    /// The posed hand in the object frame.
    pub fn geometry(&self, action: &GraspAction) -> std::result::Result<HandGeometry, String> {
        let pose = self
            .model
            .forward(action)
            .map_err(|e| format!("forward kinematics: {e}"))?;
        let mut surface_points = self.surface.posed(&pose);
        for (i, link) in self.model.links().iter().enumerate() {
            let t = pose.object_from_link[i];
            surface_points.extend(
                link.surface_mesh
                    .vertices
                    .iter()
                    .map(|v| t * Point3::from(*v)),
            );
        }
        let solids = self
            .solids
            .iter()
            .map(|(i, s)| s.posed(&pose.object_from_link[*i]))
            .collect();
        let mut by_link: Vec<(String, Vec<Point3>)> = self
            .model
            .links()
            .iter()
            .map(|l| (l.name.clone(), Vec::new()))
            .collect();
        for (&l, p) in self.keypoints.link.iter().zip(self.keypoints.posed(&pose)) {
            by_link[l].1.push(p);
        }
        by_link.retain(|(_, p)| !p.is_empty());
        Ok(HandGeometry {
            surface_points,
            solids,
            link_keypoints: by_link,
        })
    }

    /// PD, SIV, contacts and alignment of one grasp.
    pub fn measure(
        &self,
        object: &MetricsObject,
        config: &MetricsConfig,
        action: &GraspAction,
        target: &Target,
        avoid_parts: &[String],
    ) -> std::result::Result<GeometryMetrics, String> {
        let g = self.geometry(action)?;
        let m = grasp_metrics(object, &g, config);
        let contacts_per_part = contacts_per_part(&m.contacts);
        Ok(GeometryMetrics {
            penetration_depth_cm: m.penetration.depth_m * 100.0,
            intersection_volume_cm3: m.intersection.volume_m3 * 1e6,
            aligned: is_aligned(&contacts_per_part, target, avoid_parts),
            contacts_per_part,
        })
    }
}

/// Contacting keypoints summed over links, per part.
pub fn contacts_per_part(c: &ContactSummary) -> Vec<(String, usize)> {
    c.parts
        .iter()
        .map(|p| (p.part.clone(), p.links.iter().map(|l| l.contacting).sum()))
        .collect()
}

/// Functional alignment of one grasp: it touches the object, no contact is on an avoid part,
/// and (with target parts) at least [`ALIGN_MIN_TARGET_SHARE`] of the contacts are on them.
pub fn is_aligned(contacts: &[(String, usize)], target: &Target, avoid_parts: &[String]) -> bool {
    let total: usize = contacts.iter().map(|(_, n)| n).sum();
    if total == 0 {
        return false;
    }
    if contacts
        .iter()
        .any(|(p, n)| *n > 0 && avoid_parts.contains(p))
    {
        return false;
    }
    match target {
        Target::Any => true,
        Target::Parts(parts) => {
            let on: usize = contacts
                .iter()
                .filter(|(p, _)| parts.contains(p))
                .map(|(_, n)| n)
                .sum();
            on as f64 >= ALIGN_MIN_TARGET_SHARE * total as f64
        }
    }
}

/// The paper's pair distance: (‖t_a − t_b‖ [m] + ‖Log(R_aᵀ R_b)‖ [rad] + ‖q_a − q_b‖ [rad]) / 3.
pub fn pair_distance(a: &GraspAction, b: &GraspAction) -> std::result::Result<f64, String> {
    let ra = a.try_rotation().map_err(|e| e.to_string())?;
    let rb = b.try_rotation().map_err(|e| e.to_string())?;
    let dt: f64 = (0..3)
        .map(|k| (a.translation_m[k] - b.translation_m[k]).powi(2))
        .sum::<f64>()
        .sqrt();
    let rel = ra.transpose() * rb;
    // ‖Log(R)‖ is the rotation angle: acos((tr R − 1) / 2), clamped against round-off.
    let angle = ((rel.trace() - 1.0) / 2.0).clamp(-1.0, 1.0).acos();
    let dq: f64 = a
        .joints_rad
        .iter()
        .zip(&b.joints_rad)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt();
    Ok((dt + angle + dq) / 3.0)
}

/// Mean [`pair_distance`] over all pairs; `None` with fewer than 2 grasps.
pub fn style_diversity(grasps: &[GraspAction]) -> std::result::Result<Option<f64>, String> {
    if grasps.len() < 2 {
        return Ok(None);
    }
    let mut sum = 0.0;
    let mut n = 0usize;
    for i in 0..grasps.len() {
        for j in i + 1..grasps.len() {
            sum += pair_distance(&grasps[i], &grasps[j])?;
            n += 1;
        }
    }
    Ok(Some(sum / n as f64))
}

#[cfg(test)]
mod tests {
    use super::*;
    use odg_core::math::{Iso3, UnitQuat, Vec3};

    fn action(t: [f64; 3], axis_angle: Vec3, q: f64) -> GraspAction {
        let pose = Iso3::from_parts(Vec3::from(t).into(), UnitQuat::from_scaled_axis(axis_angle));
        GraspAction::from_pose(&pose, [q; 22])
    }

    #[test]
    fn pair_distance_weights_translation_rotation_and_joints_equally() {
        let a = action([0.0; 3], Vec3::zeros(), 0.0);
        let b = action([0.3, 0.0, 0.4], Vec3::new(0.0, 0.0, 0.6), 0.1);
        // ‖Δt‖ = 0.5 m, angle 0.6 rad, ‖Δq‖ = 0.1 √22.
        let expected = (0.5 + 0.6 + 0.1 * 22f64.sqrt()) / 3.0;
        assert!((pair_distance(&a, &b).expect("valid") - expected).abs() < 1e-9);
        assert!(pair_distance(&a, &a).expect("valid").abs() < 1e-7);
        let div = style_diversity(&[a.clone(), b.clone(), a.clone()])
            .expect("valid")
            .expect("3 grasps");
        assert!((div - 2.0 * expected / 3.0).abs() < 1e-7, "{div}");
        assert_eq!(style_diversity(&[a]).expect("valid"), None);
    }

    #[test]
    fn alignment_needs_seventy_percent_on_target_and_nothing_on_avoid() {
        let t = Target::Parts(vec!["handle".into()]);
        let avoid = vec!["blade".to_string()];
        let c = |h: usize, b: usize, n: usize| {
            vec![
                ("handle".to_string(), h),
                ("blade".to_string(), b),
                ("neck".to_string(), n),
            ]
        };
        assert!(is_aligned(&c(7, 0, 3), &t, &avoid));
        assert!(
            !is_aligned(&c(6, 0, 4), &t, &avoid),
            "60% on target is not aligned"
        );
        assert!(
            !is_aligned(&c(10, 1, 0), &t, &avoid),
            "one contact on the blade"
        );
        assert!(!is_aligned(&c(0, 0, 0), &t, &avoid), "no contact at all");
        assert!(is_aligned(&c(0, 0, 5), &Target::Any, &avoid));
        assert!(!is_aligned(&c(0, 2, 5), &Target::Any, &avoid));
    }
}
