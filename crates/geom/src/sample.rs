//! Surface sampling and farthest point sampling. Seeded (ChaCha8): same seed, same output.

use crate::error::GeomError;
use odg_core::Mesh;
use odg_core::math::{Point3, Vec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Points sampled on a surface with their face normals and faces.
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceSamples {
    /// Points on the surface, metres, mesh frame.
    pub points: Vec<Point3>,
    /// Unit outward normal of the face each point lies on.
    pub normals: Vec<Vec3>,
    /// Index of that face.
    pub faces: Vec<u32>,
}

/// Samples `count` points uniformly by area: a face is picked with probability proportional
/// to its area, then a point uniformly inside it (`√r₁` barycentric rule).
///
/// Errors: a mesh with zero total area, or non-finite vertices.
pub fn sample_surface(mesh: &Mesh, count: usize, seed: u64) -> Result<SurfaceSamples, GeomError> {
    let mut cumulative = Vec::with_capacity(mesh.faces.len());
    let mut total = 0.0;
    for f in 0..mesh.faces.len() {
        let [a, b, c] = mesh.triangle(f);
        total += 0.5 * (b - a).cross(&(c - a)).norm();
        cumulative.push(total);
    }
    if !(total > 0.0 && total.is_finite()) {
        return Err(GeomError::InvalidArgument {
            what: "surface sampling".into(),
            reason: format!("the mesh's total area is {total} m²; expected a finite value > 0"),
        });
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = SurfaceSamples {
        points: Vec::with_capacity(count),
        normals: Vec::with_capacity(count),
        faces: Vec::with_capacity(count),
    };
    for _ in 0..count {
        let u: f64 = rng.random::<f64>() * total;
        // First face whose cumulative area exceeds u (zero-area faces are never picked).
        let f = cumulative
            .partition_point(|&c| c <= u)
            .min(mesh.faces.len() - 1);
        let (r1, r2): (f64, f64) = (rng.random(), rng.random());
        let s = r1.sqrt();
        let [a, b, c] = mesh.triangle(f);
        let p = a.coords * (1.0 - s) + b.coords * (s * (1.0 - r2)) + c.coords * (s * r2);
        out.points.push(Point3::from(p));
        out.normals.push(mesh.face_normal(f));
        out.faces.push(f as u32);
    }
    Ok(out)
}

/// Farthest point sampling: `count` indices into `points`, starting from an index drawn with
/// `seed`, each next one the point farthest (Euclidean) from those chosen so far (ties: the
/// lowest index). `count` larger than the input is clamped to the input size.
pub fn farthest_point_sampling(points: &[Point3], count: usize, seed: u64) -> Vec<usize> {
    let count = count.min(points.len());
    if count == 0 {
        return Vec::new();
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let first = rng.random_range(0..points.len());
    let mut chosen = Vec::with_capacity(count);
    chosen.push(first);
    let mut dist2: Vec<f64> = points
        .iter()
        .map(|p| (p - points[first]).norm_squared())
        .collect();
    while chosen.len() < count {
        let mut best = 0;
        let mut best_d = -1.0;
        for (i, &d) in dist2.iter().enumerate() {
            if d > best_d {
                best_d = d;
                best = i;
            }
        }
        chosen.push(best);
        let q = points[best];
        for (d, p) in dist2.iter_mut().zip(points) {
            *d = d.min((p - q).norm_squared());
        }
    }
    chosen
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives::{box_mesh, icosphere};

    #[test]
    fn samples_lie_on_the_surface_spread_by_area_and_repeat_with_the_seed() {
        // A 0.1 × 0.1 × 0.01 slab: the two big faces hold 0.02 of 0.024 m² of area.
        let m = box_mesh(Point3::origin(), Point3::new(0.1, 0.1, 0.01));
        let s = sample_surface(&m, 20_000, 7).unwrap();
        let on_big = s
            .points
            .iter()
            .filter(|p| p.z.abs() < 1e-12 || (p.z - 0.01).abs() < 1e-12)
            .count();
        let share = on_big as f64 / 20_000.0;
        assert!((share - 0.02 / 0.024).abs() < 0.015, "{share}");
        for ((p, n), f) in s.points.iter().zip(&s.normals).zip(&s.faces) {
            let [a, ..] = m.triangle(*f as usize);
            assert!((p - a).dot(n).abs() < 1e-12, "point off its face plane");
        }
        assert_eq!(
            sample_surface(&m, 100, 7).unwrap().points,
            s.points[..100].to_vec()
        );
        assert_ne!(
            sample_surface(&m, 100, 8).unwrap().points,
            s.points[..100].to_vec()
        );
        let flat = Mesh {
            vertices: vec![[0.0; 3]; 3],
            faces: vec![[0, 1, 2]],
        };
        assert!(sample_surface(&flat, 10, 0).is_err());
    }

    #[test]
    fn sphere_samples_are_on_the_sphere() {
        let s = sample_surface(&icosphere(0.05, 3), 1000, 1).unwrap();
        for p in &s.points {
            let r = p.coords.norm();
            assert!(r <= 0.05 + 1e-12 && r > 0.0499 - 2e-4, "{r}");
        }
    }

    #[test]
    fn fps_spreads_points_and_is_seeded() {
        // 1-D line of 101 points: the second pick is the end farther from the start, and
        // 5 picks are spread (greedy FPS is within a factor 2 of the best spacing, 25).
        let pts: Vec<Point3> = (0..=100).map(|i| Point3::new(i as f64, 0.0, 0.0)).collect();
        let idx = farthest_point_sampling(&pts, 5, 3);
        assert_eq!(idx.len(), 5);
        let far_end = if idx[0] < 50 { 100 } else { 0 };
        assert_eq!(idx[1], far_end, "{idx:?}");
        let mut sorted = idx.clone();
        sorted.sort();
        let min_gap = sorted.windows(2).map(|w| w[1] - w[0]).min().unwrap();
        assert!(min_gap >= 13, "{idx:?}");
        assert_eq!(idx, farthest_point_sampling(&pts, 5, 3));
        let mut uniq = idx.clone();
        uniq.sort();
        uniq.dedup();
        assert_eq!(uniq.len(), 5);
        assert_eq!(farthest_point_sampling(&pts, 500, 0).len(), 101);
        assert!(farthest_point_sampling(&[], 5, 0).is_empty());
    }
}
