//! E_cov: every high-affordance cluster reached by at least one finger anchor.
//!
//! `E_cov = (1/K) Σ_k min_f ‖x_f − m_k‖` (metres) over the cluster representatives `m_k`;
//! the gradient goes to the nearest anchor of each cluster.

use odg_synth::kinematics::LinkGradient;

use super::energy::PosedAnchor;
use super::object::AffordanceObject;

pub(crate) fn add(
    anchors: &[PosedAnchor],
    object: &AffordanceObject<'_>,
    weight: f64,
    lg: &mut LinkGradient,
) -> f64 {
    if anchors.is_empty() || object.clusters.is_empty() {
        return 0.0;
    }
    let k = object.clusters.len() as f64;
    let mut e = 0.0;
    for &c in &object.clusters {
        let m = object.points[c];
        let (dist, f) = anchors
            .iter()
            .enumerate()
            .map(|(f, a)| ((a.point - m).norm(), f))
            .fold((f64::INFINITY, 0), |b, x| if x.0 < b.0 { x } else { b });
        e += dist;
        if dist > 1e-12 {
            let a = &anchors[f];
            lg.add(
                a.link,
                &a.point_in_link,
                &((a.point - m) / dist * (weight / k)),
            );
        }
    }
    e / k
}
