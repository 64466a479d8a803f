//! E_spen: overlap of collision spheres on different, non-adjacent links.

use super::push;
use crate::kinematics::{HandGeometry, LinkGradient, LinkSphere};
use odg_core::math::Point3;
use std::ops::Range;

/// Slack on the link-level cull, metres: far above the rounding of rigid transforms (~1e-16 m),
/// far below any overlap the energy cares about.
const CULL_SLACK_M: f64 = 1e-6;

/// `geom.self_collision_pairs` grouped for culling: one bounding sphere per link and the pairs
/// in runs of consecutive pairs on the same two links.
///
/// Why: the Shadow Hand has 125 spheres and 5,189 pairs, and [`add`] was a quarter of the
/// synthesis profile; in a pose most link pairs are far apart. A run is skipped when its two
/// links' bounding spheres are apart, which no pair inside can overlap; the rest run in the
/// original pair order, so the energy and gradient are bit-identical to the plain loop.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SelfCollisionIndex {
    /// Per link: (an anchor sphere on it, radius around the anchor's centre that holds all of
    /// the link's spheres, m), or `None` for a link without spheres.
    link_bounds: Vec<Option<(usize, f64)>>,
    /// The distinct (link, link) pairs of the runs.
    link_pairs: Vec<(usize, usize)>,
    /// (index into `link_pairs`, range of `self_collision_pairs`) in pair order.
    runs: Vec<(usize, Range<usize>)>,
}

impl SelfCollisionIndex {
    /// Builds the index of `pairs` (indices into `spheres`) on a hand of `num_links` links.
    /// Pairs out of range are left out (`HandGeometry::try_validate` reports them).
    pub fn new(spheres: &[LinkSphere], pairs: &[(usize, usize)], num_links: usize) -> Self {
        let mut link_bounds: Vec<Option<(usize, f64)>> = vec![None; num_links];
        for (i, s) in spheres.iter().enumerate() {
            if s.link < num_links && link_bounds[s.link].is_none() {
                link_bounds[s.link] = Some((i, 0.0));
            }
        }
        for s in spheres {
            if let Some(Some((anchor, radius))) = link_bounds.get_mut(s.link) {
                let reach =
                    (s.center_in_link - spheres[*anchor].center_in_link).norm() + s.radius_m;
                *radius = radius.max(reach);
            }
        }
        let mut link_pairs: Vec<(usize, usize)> = Vec::new();
        let mut runs: Vec<(usize, Range<usize>)> = Vec::new();
        for (p, &(a, b)) in pairs.iter().enumerate() {
            let (Some(sa), Some(sb)) = (spheres.get(a), spheres.get(b)) else {
                continue;
            };
            let key = (sa.link, sb.link);
            match runs.last_mut() {
                Some((lp, range)) if link_pairs[*lp] == key && range.end == p => range.end = p + 1,
                _ => {
                    let lp = match link_pairs.iter().position(|&k| k == key) {
                        Some(lp) => lp,
                        None => {
                            link_pairs.push(key);
                            link_pairs.len() - 1
                        }
                    };
                    runs.push((lp, p..p + 1));
                }
            }
        }
        SelfCollisionIndex {
            link_bounds,
            link_pairs,
            runs,
        }
    }

    /// Pairs the index covers (equals `self_collision_pairs.len()` for a consistent geometry).
    pub fn num_pairs(&self) -> usize {
        self.runs.iter().map(|(_, r)| r.len()).sum()
    }

    /// Whether the spheres of links `a` and `b` may overlap, given every sphere's centre.
    fn may_overlap(&self, (a, b): (usize, usize), centers: &[Point3]) -> bool {
        match (self.link_bounds[a], self.link_bounds[b]) {
            (Some((anchor_a, radius_a)), Some((anchor_b, radius_b))) => {
                (centers[anchor_a] - centers[anchor_b]).norm() <= radius_a + radius_b + CULL_SLACK_M
            }
            _ => false,
        }
    }
}

/// `Σ relu(r_a + r_b − ‖c_a − c_b‖)` over `geom.self_collision_pairs` (metres).
pub fn add(geom: &HandGeometry, centers: &[Point3], weight: f64, lg: &mut LinkGradient) -> f64 {
    let index = &geom.self_collision_index;
    let near: Vec<bool> = index
        .link_pairs
        .iter()
        .map(|&lp| index.may_overlap(lp, centers))
        .collect();
    let mut e = 0.0;
    for (lp, range) in &index.runs {
        if !near[*lp] {
            continue;
        }
        for &(a, b) in &geom.self_collision_pairs[range.clone()] {
            let (sa, sb) = (&geom.spheres[a], &geom.spheres[b]);
            let d = centers[a] - centers[b];
            let dist = d.norm();
            let overlap = sa.radius_m + sb.radius_m - dist;
            if overlap > 0.0 && dist > 1e-12 {
                e += overlap;
                let u = d / dist;
                push(lg, sa.link, &sa.center_in_link, -weight, u);
                push(lg, sb.link, &sb.center_in_link, weight, u);
            }
        }
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The plain loop over every pair, as `add` was before the index.
    fn add_every_pair(
        geom: &HandGeometry,
        centers: &[Point3],
        weight: f64,
        lg: &mut LinkGradient,
    ) -> f64 {
        let mut e = 0.0;
        for &(a, b) in &geom.self_collision_pairs {
            let (sa, sb) = (&geom.spheres[a], &geom.spheres[b]);
            let d = centers[a] - centers[b];
            let dist = d.norm();
            let overlap = sa.radius_m + sb.radius_m - dist;
            if overlap > 0.0 && dist > 1e-12 {
                e += overlap;
                let u = d / dist;
                push(lg, sa.link, &sa.center_in_link, -weight, u);
                push(lg, sb.link, &sb.center_in_link, weight, u);
            }
        }
        e
    }

    #[test]
    fn culled_runs_give_bit_identical_energy_and_gradient_on_the_shadow_hand() {
        use crate::kinematics::Kinematics;
        use rand::{Rng, SeedableRng};
        let hand = crate::adapters::hand::tests::shadow();
        let (kin, geom) = (&hand.kinematics, &hand.geometry);
        assert_eq!(
            geom.self_collision_index.num_pairs(),
            geom.self_collision_pairs.len()
        );
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let (mut overlapping, mut culled_somewhere) = (0, false);
        for _ in 0..300 {
            // Random joints over (and a little past) their limits: curled fingers cross.
            let mut joints = [0.0; odg_core::NUM_FINGER_JOINTS];
            for (j, [lo, hi]) in geom.joint_limits_rad.iter().enumerate() {
                let pad = 0.3 * (hi - lo);
                joints[j] = rng.random_range(lo - pad..=hi + pad);
            }
            let action =
                odg_core::GraspAction::from_pose(&odg_core::math::Iso3::identity(), joints);
            let pose = kin.forward(&action).expect("forward kinematics");
            let centers: Vec<Point3> = geom
                .spheres
                .iter()
                .map(|s| kin.object_from_link(&pose, s.link) * s.center_in_link)
                .collect();
            let links = geom.link_names.len();
            let (mut lg_index, mut lg_plain) = (LinkGradient::new(links), LinkGradient::new(links));
            let e_index = add(geom, &centers, 10.0, &mut lg_index);
            let e_plain = add_every_pair(geom, &centers, 10.0, &mut lg_plain);
            assert_eq!(e_index.to_bits(), e_plain.to_bits());
            assert_eq!(format!("{lg_index:?}"), format!("{lg_plain:?}"));
            overlapping += usize::from(e_plain > 0.0);
            let index = &geom.self_collision_index;
            culled_somewhere |= index
                .link_pairs
                .iter()
                .any(|&lp| !index.may_overlap(lp, &centers));
        }
        assert!(overlapping > 0, "some test poses overlap");
        assert!(culled_somewhere, "the cull skips link pairs");
    }
}
