//! Dense surface points per link, sampled from the link meshes by area.

use super::HandPoints;
use crate::model::HandModel;
use odg_core::Mesh;
use odg_core::math::{Point3, Vec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// How densely to sample the hand surface.
#[derive(Clone, Debug, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct SurfacePointsConfig {
    /// Points per square centimetre of link surface. Default 5 (≈ 4.5 mm apart; about
    /// 4,000 points on the Shadow Hand).
    pub points_per_cm2: f64,
    /// At least this many points on every link that has a surface. Default 8.
    pub min_points_per_link: usize,
    /// Seed; the same seed gives the same points. Default 0.
    pub seed: u64,
}

impl Default for SurfacePointsConfig {
    fn default() -> Self {
        SurfacePointsConfig {
            points_per_cm2: 5.0,
            min_points_per_link: 8,
            seed: 0,
        }
    }
}

/// `n` area-weighted samples of `mesh` with their face normals (empty for a mesh of zero
/// area). Uniform over the surface: a face is drawn with probability ∝ area, then a point
/// uniformly inside it.
pub fn sample_mesh_surface(mesh: &Mesh, n: usize, rng: &mut ChaCha8Rng) -> Vec<(Point3, Vec3)> {
    let mut cumulative = Vec::with_capacity(mesh.faces.len());
    let mut total = 0.0;
    for f in 0..mesh.faces.len() {
        let [a, b, c] = mesh.triangle(f);
        total += 0.5 * (b - a).cross(&(c - a)).norm();
        cumulative.push(total);
    }
    if n == 0 || total <= 0.0 {
        return Vec::new();
    }
    (0..n)
        .map(|_| {
            let u: f64 = rng.random_range(0.0..total);
            let f = cumulative
                .partition_point(|&c| c <= u)
                .min(mesh.faces.len() - 1);
            let [a, b, c] = mesh.triangle(f);
            let (r1, r2): (f64, f64) = (rng.random(), rng.random());
            let s = r1.sqrt();
            let p = Point3::from(
                a.coords * (1.0 - s) + b.coords * (s * (1.0 - r2)) + c.coords * (s * r2),
            );
            (p, mesh.face_normal(f))
        })
        .collect()
}

impl HandModel {
    /// Dense surface points (with outward normals) on every link, in link frames.
    ///
    /// Link `l` gets `max(min_points_per_link, round(area_cm2 · points_per_cm2))` points drawn
    /// from its surface mesh with an RNG seeded by `(seed, l)`, so links are independent and
    /// the result is deterministic.
    pub fn surface_points(&self, config: &SurfacePointsConfig) -> HandPoints {
        let mut out = HandPoints::default();
        for (l, link) in self.links.iter().enumerate() {
            let area_cm2 = link.surface_mesh.area() * 1e4;
            if area_cm2 <= 0.0 {
                continue;
            }
            let n = ((area_cm2 * config.points_per_cm2).round() as usize)
                .max(config.min_points_per_link);
            let mut rng = ChaCha8Rng::seed_from_u64(
                config.seed ^ (l as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15),
            );
            for (p, normal) in sample_mesh_surface(&link.surface_mesh, n, &mut rng) {
                out.push(l, p, normal);
            }
        }
        out
    }
}
