//! Ranking checked candidates, the last step before a request's output: which of the
//! validated grasps are handed out first.
//!
//! Order, best first: grasps that passed every check, then failures by how far they got
//! (dropped in simulation, a simulator error, too deep, over the energy thresholds); within
//! that, with the instruction's parts known, the [`ContactTier`] of the grasp's contacts on
//! this object (on the target and off the avoid parts first); then the smallest displacement
//! under the paper's protocol, then the shallowest penetration. Ties keep the input order.

use odg_synth::pipeline::Verdict;

use crate::instruction::{ContactTier, InstructedParts, contact_tier};
use crate::refine::Checked;

/// How far a verdict got through the checks (0: passed all).
fn stage(v: Verdict) -> u8 {
    match v {
        Verdict::Kept => 0,
        Verdict::Dropped => 1,
        Verdict::SimError => 2,
        Verdict::TooDeep => 3,
        Verdict::Energy => 4,
    }
}

/// The contact tier of a checked grasp (its contacts by part on the checked object).
pub fn tier_of(c: &Checked, parts: &InstructedParts) -> ContactTier {
    contact_tier(
        c.contacts
            .iter()
            .map(|(_, part, share)| (part.as_str(), *share)),
        parts,
    )
}

/// Indices of `checked`, best first (module docs). `parts: None` skips the contact tier.
pub fn rank_checked(checked: &[Checked], parts: Option<&InstructedParts>) -> Vec<usize> {
    let key = |c: &Checked| {
        (
            stage(c.verdict),
            parts.map_or(ContactTier::Aligned, |p| tier_of(c, p)),
        )
    };
    let mut order: Vec<usize> = (0..checked.len()).collect();
    order.sort_by(|&i, &j| {
        let (x, y) = (&checked[i], &checked[j]);
        key(x).cmp(&key(y)).then_with(|| {
            let d = |c: &Checked| c.paper_displacement_m.unwrap_or(f64::INFINITY);
            let p = |c: &Checked| c.penetration_depth_m.unwrap_or(f64::INFINITY);
            d(x).total_cmp(&d(y)).then(p(x).total_cmp(&p(y)))
        })
    });
    order
}

#[cfg(test)]
mod tests {
    use super::*;
    use odg_core::GraspAction;

    fn checked(verdict: Verdict, displacement_m: f64, part: &str) -> Checked {
        Checked {
            action: GraspAction::from_pose(&odg_core::math::Iso3::identity(), [0.0; 22]),
            verdict,
            pregrasp: None,
            squeeze: None,
            penetration_depth_m: Some(0.001),
            paper_displacement_m: Some(displacement_m),
            paper_success: verdict == Verdict::Kept,
            six_direction_success: verdict == Verdict::Kept,
            contacts: vec![("rh_thdistal".into(), part.into(), 0.5)],
            force_closure: 0.0,
            contact_distance_m: 0.0,
        }
    }

    #[test]
    fn passes_come_first_then_the_instructed_part_then_the_smallest_displacement() {
        let all = vec![
            checked(Verdict::Dropped, 0.0, "handle"),
            checked(Verdict::Kept, 0.001, "body"),
            checked(Verdict::Kept, 0.004, "handle"),
            checked(Verdict::Kept, 0.002, "handle"),
            checked(Verdict::Energy, 0.0, "handle"),
        ];
        let handle = InstructedParts {
            category: "mug".into(),
            target: vec!["handle".into()],
            avoid: vec![],
            scores: vec![],
        };
        assert_eq!(rank_checked(&all, Some(&handle)), vec![3, 2, 1, 0, 4]);
        assert_eq!(rank_checked(&all, None), vec![1, 3, 2, 0, 4]);
    }
}
