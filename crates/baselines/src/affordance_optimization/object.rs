//! The object as the optimisation sees it: surface points with outward normals and the
//! predicted affordance, the high-affordance set, and its clusters.

use odg_core::math::{Point3, Vec3};
use odg_synth::SurfaceQuery;

use super::AffOptConfig;
use crate::error::{BaselineError, Result};

/// An object with a per-point affordance, prepared once per (object, instruction).
pub struct AffordanceObject<'a> {
    /// Object id (messages).
    pub id: String,
    /// Signed distance, closest point and normal queries (object frame, metres).
    pub surface: &'a dyn SurfaceQuery,
    /// `surface.bounds()`, computed once.
    pub bounds: Option<(Point3, Point3)>,
    /// Surface points, object frame, metres.
    pub points: Vec<Point3>,
    /// Outward unit normal at each point (from `surface`).
    pub normals: Vec<Vec3>,
    /// Affordance in [0, 1] per point.
    pub affordance: Vec<f64>,
    /// Indices of the high-affordance points: `a ≥ a_min + f (a_max − a_min)` with `f` the
    /// config's `high_affordance_fraction`.
    pub high: Vec<usize>,
    /// Cluster representatives (indices into `points`): medoids of the high-affordance points
    /// grouped around farthest-point seeds `cluster_radius_m` apart, at most `max_clusters`.
    pub clusters: Vec<usize>,
    /// Centroid of the points (the palm faces it at initialisation).
    pub centre: Point3,
}

impl std::fmt::Debug for AffordanceObject<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AffordanceObject")
            .field("id", &self.id)
            .field("points", &self.points.len())
            .field("high", &self.high.len())
            .field("clusters", &self.clusters)
            .finish()
    }
}

impl<'a> AffordanceObject<'a> {
    /// Checks the inputs (same length, finite, affordance in [0, 1]) and prepares the sets.
    pub fn try_new(
        id: &str,
        surface: &'a dyn SurfaceQuery,
        points: Vec<Point3>,
        affordance: Vec<f64>,
        config: &AffOptConfig,
    ) -> Result<Self> {
        let bad_obj = |reason: String| BaselineError::BadObject {
            object: id.into(),
            reason,
        };
        let bad_aff = |reason: String| BaselineError::BadAffordance {
            object: id.into(),
            reason,
        };
        if points.is_empty() {
            return Err(bad_obj("no surface points".into()));
        }
        if let Some(i) = points
            .iter()
            .position(|p| !p.coords.iter().all(|c| c.is_finite()))
        {
            return Err(bad_obj(format!("point {i} is not finite: {:?}", points[i])));
        }
        if affordance.len() != points.len() {
            return Err(bad_aff(format!(
                "has {} values for {} points (expected one per point)",
                affordance.len(),
                points.len()
            )));
        }
        if let Some(i) = affordance
            .iter()
            .position(|a| !(a.is_finite() && (0.0..=1.0).contains(a)))
        {
            return Err(bad_aff(format!(
                "value {i} is {}: expected a number in [0, 1]",
                affordance[i]
            )));
        }
        let normals = points.iter().map(|p| surface.query(p).normal).collect();
        let lo = affordance.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = affordance.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let threshold = lo + config.high_affordance_fraction * (hi - lo);
        let high: Vec<usize> = (0..points.len())
            .filter(|&i| affordance[i] >= threshold)
            .collect();
        let clusters =
            cluster_medoids(&points, &high, config.cluster_radius_m, config.max_clusters);
        let centre =
            Point3::from(points.iter().map(|p| p.coords).sum::<Vec3>() / points.len() as f64);
        Ok(AffordanceObject {
            id: id.into(),
            bounds: surface.bounds(),
            surface,
            points,
            normals,
            affordance,
            high,
            clusters,
            centre,
        })
    }

    /// The high-affordance points ordered by decreasing affordance (ties by index).
    pub fn ranked_high(&self) -> Vec<usize> {
        let mut v = self.high.clone();
        v.sort_by(|&a, &b| {
            self.affordance[b]
                .total_cmp(&self.affordance[a])
                .then(a.cmp(&b))
        });
        v
    }
}

/// Farthest-point seeds among `members` (starting at the first) until every member is within
/// `radius_m` of a seed or `max` seeds exist; each member joins its nearest seed; each cluster
/// is represented by its medoid-like member (the one nearest the cluster mean).
fn cluster_medoids(points: &[Point3], members: &[usize], radius_m: f64, max: usize) -> Vec<usize> {
    if members.is_empty() || max == 0 {
        return Vec::new();
    }
    let mut seeds = vec![members[0]];
    let mut nearest: Vec<f64> = members
        .iter()
        .map(|&i| (points[i] - points[members[0]]).norm())
        .collect();
    while seeds.len() < max {
        let (k, d) = nearest
            .iter()
            .enumerate()
            .fold(
                (0, f64::NEG_INFINITY),
                |b, (k, &d)| if d > b.1 { (k, d) } else { b },
            );
        if d <= radius_m {
            break;
        }
        let s = members[k];
        seeds.push(s);
        for (n, &i) in nearest.iter_mut().zip(members) {
            *n = n.min((points[i] - points[s]).norm());
        }
    }
    let mut groups: Vec<Vec<usize>> = vec![Vec::new(); seeds.len()];
    for &i in members {
        let best = (0..seeds.len())
            .min_by(|&a, &b| {
                (points[i] - points[seeds[a]])
                    .norm()
                    .total_cmp(&(points[i] - points[seeds[b]]).norm())
            })
            .expect("at least one seed");
        groups[best].push(i);
    }
    groups
        .iter()
        .filter(|g| !g.is_empty())
        .map(|g| {
            let mean = g.iter().map(|&i| points[i].coords).sum::<Vec3>() / g.len() as f64;
            *g.iter()
                .min_by(|&&a, &&b| {
                    (points[a].coords - mean)
                        .norm()
                        .total_cmp(&(points[b].coords - mean).norm())
                })
                .expect("non-empty group")
        })
        .collect()
}
