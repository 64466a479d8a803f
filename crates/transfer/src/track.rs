//! Steps 4–6: latent interpolation, contact extraction and contact tracking.

use crate::deepsdf::Decoder;
use odg_core::math::Point3;
use odg_geom::{PartLabels, Solid};
use odg_synth::{Kinematics, SynthHand};
use serde::{Deserialize, Serialize};

/// Codes `z_k = (1 − k/n) z_s + (k/n) z_t` for `k = 0..=n`.
pub fn interpolate_codes(source: &[f32], target: &[f32], steps: usize) -> Vec<Vec<f32>> {
    (0..=steps)
        .map(|k| {
            let t = k as f32 / steps.max(1) as f32;
            source
                .iter()
                .zip(target)
                .map(|(a, b)| (1.0 - t) * a + t * b)
                .collect()
        })
        .collect()
}

/// Moves `p` onto the zero level set of the decoded shape `code` by Newton steps along the
/// decoder's gradient, `p ← p − f(p) ∇f / ‖∇f‖²` (at most `iterations`, stopping under
/// `tolerance_m`).
pub fn project_to_surface(
    decoder: &Decoder,
    code: &[f32],
    p: &Point3,
    iterations: usize,
    tolerance_m: f64,
) -> Point3 {
    let mut x = *p;
    for _ in 0..iterations {
        let s = decoder.evaluate(code, &x);
        if s.signed_distance_m.abs() < tolerance_m {
            break;
        }
        let g2 = s.gradient.norm_squared();
        if g2 < 1e-12 {
            break;
        }
        // Limit a step to 1 cm so one bad gradient cannot throw the point away.
        let mut step = s.gradient * (s.signed_distance_m / g2);
        if step.norm() > 0.01 {
            step *= 0.01 / step.norm();
        }
        x -= step;
    }
    x
}

/// One hand surface point touching the object.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactPoint {
    /// Hand link index (the hand's link order).
    pub link: usize,
    /// Point in the link frame, metres.
    pub point_in_link: [f64; 3],
    /// Closest object surface point, object frame, metres.
    pub object_point: [f64; 3],
    /// Part name there.
    pub part: String,
}

/// Which link touches which surface point (step 5); shares follow from the counts.
pub fn extract_contacts<K: Kinematics>(
    hand: &SynthHand<K>,
    solid: &Solid,
    parts: &PartLabels,
    action: &odg_core::GraspAction,
    threshold_m: f64,
) -> Result<Vec<ContactPoint>, crate::TransferError> {
    let pose = hand
        .kinematics
        .forward(action)
        .map_err(|e| crate::TransferError::stage("kinematics", e))?;
    let mut out = Vec::new();
    for lp in &hand.geometry.surface_points {
        let x = hand.kinematics.object_from_link(&pose, lp.link) * lp.point_in_link;
        if let Some(q) = solid.query_within(&x, threshold_m)
            && q.signed_distance_m < threshold_m
        {
            out.push(ContactPoint {
                link: lp.link,
                point_in_link: lp.point_in_link.coords.into(),
                object_point: q.closest_point.coords.into(),
                part: parts.names[parts.face_part[q.face as usize] as usize].clone(),
            });
        }
    }
    Ok(out)
}

/// Tracks object points through the interpolated shapes `codes` (step 6): projects each onto
/// every intermediate zero level set in turn, then onto the target's true surface.
pub fn track_points(
    decoder: &Decoder,
    codes: &[Vec<f32>],
    points: &[Point3],
    target: &Solid,
) -> Vec<Point3> {
    use rayon::prelude::*;
    points
        .par_iter()
        .map(|p| {
            let mut x = *p;
            for c in codes {
                x = project_to_surface(decoder, c, &x, 8, 1e-4);
            }
            target.query(&x).closest_point
        })
        .collect()
}
