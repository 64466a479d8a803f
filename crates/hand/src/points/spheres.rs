//! Collision spheres per link for self-penetration, fitted to the link surfaces.
//!
//! For each link: dense surface samples, their principal axes (largest spread first). The
//! sphere radius is half the link's extent along the third (thinnest) axis; sphere centres
//! lie on a grid over the first two axes with cells no longer than one diameter, at the
//! middle of the thin axis, one per cell that holds samples. A finger phalanx becomes a row
//! of spheres, a palm a sheet. Pairs of links to test are all pairs except parent–child and
//! pairs whose spheres already overlap with every joint at its reference value (links that
//! touch by construction, like a palm and its proximal phalanges).

use super::surface::sample_mesh_surface;
use crate::kinematics::HandPose;
use crate::model::HandModel;
use nalgebra::SymmetricEigen;
use odg_core::math::{Mat3, Point3, Vec3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Surface samples per cm² used for fitting.
const FIT_POINTS_PER_CM2: f64 = 20.0;
/// Smallest radius, metres (guards flat or tiny links).
const MIN_RADIUS_M: f64 = 0.002;

/// One sphere fixed on a link.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct CollisionSphere {
    /// The link it moves with.
    pub link: usize,
    /// Centre in the link frame, metres.
    pub center_in_link: [f64; 3],
    /// Radius, metres.
    pub radius_m: f64,
}

/// The spheres of a hand and the link pairs whose spheres must not overlap.
#[derive(Clone, Debug, PartialEq)]
pub struct CollisionSpheres {
    /// All spheres, grouped by link in link order.
    pub spheres: Vec<CollisionSphere>,
    /// Link pairs `(a, b)`, `a < b`, checked for self-penetration.
    pub link_pairs: Vec<(usize, usize)>,
}

impl CollisionSpheres {
    /// Sphere centres in the object frame.
    pub fn posed_centers(&self, pose: &HandPose) -> Vec<Point3> {
        self.spheres
            .iter()
            .map(|s| pose.object_from_link[s.link] * Point3::from(s.center_in_link))
            .collect()
    }

    /// Total overlap depth `Σ relu(r_a + r_b − |c_a − c_b|)` over sphere pairs of the checked
    /// link pairs, metres (0 for a hand without self-penetration).
    pub fn self_penetration_m(&self, pose: &HandPose) -> f64 {
        let c = self.posed_centers(pose);
        let mut total = 0.0;
        for (i, a) in self.spheres.iter().enumerate() {
            for (k, b) in self.spheres.iter().enumerate().skip(i + 1) {
                let pair = (a.link.min(b.link), a.link.max(b.link));
                if a.link != b.link && self.link_pairs.binary_search(&pair).is_ok() {
                    total += (a.radius_m + b.radius_m - (c[i] - c[k]).norm()).max(0.0);
                }
            }
        }
        total
    }
}

impl HandModel {
    /// Fits collision spheres to every link and picks the link pairs to check (see the
    /// module docs). Deterministic.
    pub fn collision_spheres(&self) -> CollisionSpheres {
        let mut spheres = Vec::new();
        for (l, link) in self.links.iter().enumerate() {
            let n =
                ((link.surface_mesh.area() * 1e4 * FIT_POINTS_PER_CM2).round() as usize).max(64);
            let mut rng = ChaCha8Rng::seed_from_u64(l as u64);
            let pts: Vec<Point3> = sample_mesh_surface(&link.surface_mesh, n, &mut rng)
                .into_iter()
                .map(|(p, _)| p)
                .collect();
            if pts.is_empty() {
                continue;
            }
            let mean = pts.iter().map(|p| p.coords).sum::<Vec3>() / pts.len() as f64;
            let cov = pts.iter().fold(Mat3::zeros(), |acc, p| {
                acc + (p.coords - mean) * (p.coords - mean).transpose()
            }) / pts.len() as f64;
            let eig = SymmetricEigen::new(cov);
            let mut order = [0usize, 1, 2];
            order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
            let axes: [Vec3; 3] = order.map(|k| eig.eigenvectors.column(k).into_owned());
            let coords: Vec<[f64; 3]> = pts
                .iter()
                .map(|p| axes.map(|a| a.dot(&(p.coords - mean))))
                .collect();
            let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
            for c in &coords {
                for k in 0..3 {
                    lo[k] = lo[k].min(c[k]);
                    hi[k] = hi[k].max(c[k]);
                }
            }
            let radius = (0.5 * (hi[2] - lo[2])).max(MIN_RADIUS_M);
            let cells = |k: usize| (((hi[k] - lo[k]) / (2.0 * radius)).ceil() as usize).max(1);
            let (n0, n1) = (cells(0), cells(1));
            let mut occupied = vec![(0usize, 0.0f64); n0 * n1];
            for c in &coords {
                let i = (((c[0] - lo[0]) / (hi[0] - lo[0]).max(1e-12) * n0 as f64) as usize)
                    .min(n0 - 1);
                let k = (((c[1] - lo[1]) / (hi[1] - lo[1]).max(1e-12) * n1 as f64) as usize)
                    .min(n1 - 1);
                occupied[i * n1 + k].0 += 1;
                occupied[i * n1 + k].1 += c[2];
            }
            for i in 0..n0 {
                for k in 0..n1 {
                    let (count, sum2) = occupied[i * n1 + k];
                    if count == 0 {
                        continue;
                    }
                    let u0 = lo[0] + (i as f64 + 0.5) * (hi[0] - lo[0]) / n0 as f64;
                    let u1 = lo[1] + (k as f64 + 0.5) * (hi[1] - lo[1]) / n1 as f64;
                    let u2 = if n0 * n1 == 1 {
                        0.5 * (lo[2] + hi[2])
                    } else {
                        sum2 / count as f64
                    };
                    let center = mean + axes[0] * u0 + axes[1] * u1 + axes[2] * u2;
                    spheres.push(CollisionSphere {
                        link: l,
                        center_in_link: center.into(),
                        radius_m: radius,
                    });
                }
            }
        }
        let reference = self.reference_pose();
        let centers: Vec<Point3> = spheres
            .iter()
            .map(|s| reference.object_from_link[s.link] * Point3::from(s.center_in_link))
            .collect();
        let mut link_pairs = Vec::new();
        for a in 0..self.links.len() {
            for b in a + 1..self.links.len() {
                if self.links[b].parent == Some(a) || self.links[a].parent == Some(b) {
                    continue;
                }
                let touching = spheres.iter().enumerate().any(|(i, sa)| {
                    sa.link == a
                        && spheres.iter().enumerate().any(|(k, sb)| {
                            sb.link == b
                                && (centers[i] - centers[k]).norm() < sa.radius_m + sb.radius_m
                        })
                });
                if !touching {
                    link_pairs.push((a, b));
                }
            }
        }
        CollisionSpheres {
            spheres,
            link_pairs,
        }
    }
}
