//! [`ObjectAsset`]: what every stage receives for one object (mesh, part labels, colours, point
//! cloud, frame, size class, split), whether procedural or imported.

use crate::category::{Exposure, Functionality};
use crate::part::PartInfo;
use crate::size_class::SizeClass;
use crate::split::Split;
use odg_core::Mesh;
use odg_core::math::{Point3, Real, Vec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Where an asset came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum AssetSource {
    /// The built-in procedural pool.
    Procedural {
        /// Pool seed.
        pool_seed: u64,
        /// Instance seed (derived from the pool seed, category and index).
        instance_seed: u64,
        /// Marching cell size used, metres.
        cell_m: Real,
    },
    /// An imported mesh.
    Imported {
        /// The mesh file read.
        path: String,
        /// Every change made on import (unit scaling, recentring, axis change, repair), in
        /// order, as human-readable lines.
        repairs: Vec<String>,
    },
}

/// One object, ready for synthesis, simulation, rendering and training.
///
/// Frame: the category's canonical frame (z up, tight bounding box centred at the origin),
/// metres. `mesh` is closed and outward-wound.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObjectAsset {
    /// Id, `category/NNN` for built-ins.
    pub id: String,
    /// Category name.
    pub category: String,
    /// Functional or non-functional category.
    pub functionality: Functionality,
    /// Seen or unseen category.
    pub exposure: Exposure,
    /// Parts, indexed by `face_parts`.
    pub parts: Vec<PartInfo>,
    /// Closed, outward-wound triangle mesh in the canonical frame (metres).
    pub mesh: Mesh,
    /// Part index of every face (`face_parts.len() == mesh.faces.len()`).
    pub face_parts: Vec<u16>,
    /// Description of the canonical frame.
    pub canonical_frame: String,
    /// Maximum diagonal (longest distance between two points of the object), metres.
    pub max_diagonal_m: Real,
    /// Size class within the category, where known.
    pub size_class: Option<SizeClass>,
    /// Split, where known.
    pub split: Option<Split>,
    /// Provenance.
    pub source: AssetSource,
}

/// A coloured, part-labelled point cloud sampled from an object's surface.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PointCloud {
    /// Points in the object frame, metres. Shape `[N][3]`.
    pub points: Vec<[Real; 3]>,
    /// Outward unit normals. Shape `[N][3]`.
    pub normals: Vec<[Real; 3]>,
    /// Part index per point. Shape `[N]`.
    pub part_ids: Vec<u16>,
    /// sRGB colour per point (its part's colour). Shape `[N][3]`.
    pub colours_rgb: Vec<[u8; 3]>,
}

/// Number of points in the model's input cloud.
pub const POINT_CLOUD_SIZE: usize = 2048;

impl ObjectAsset {
    /// Colour of every face (its part's colour).
    pub fn face_colours(&self) -> Vec<[u8; 3]> {
        self.face_parts
            .iter()
            .map(|&p| self.parts[p as usize].colour_rgb)
            .collect()
    }

    /// Colour of every vertex: the colour of the part of the first face using it.
    pub fn vertex_colours(&self) -> Vec<[u8; 3]> {
        let mut out = vec![[128u8; 3]; self.mesh.vertices.len()];
        let mut set = vec![false; self.mesh.vertices.len()];
        for (f, tri) in self.mesh.faces.iter().enumerate() {
            for &v in tri {
                if !set[v as usize] {
                    set[v as usize] = true;
                    out[v as usize] = self.parts[self.face_parts[f] as usize].colour_rgb;
                }
            }
        }
        out
    }

    /// Faces per part (index = part).
    pub fn faces_per_part(&self) -> Vec<usize> {
        let mut c = vec![0; self.parts.len()];
        for &p in &self.face_parts {
            c[p as usize] += 1;
        }
        c
    }

    /// Extents of the mesh's bounding box (x, y, z), metres.
    pub fn extents_m(&self) -> [Real; 3] {
        match self.mesh.aabb() {
            Some((lo, hi)) => [hi.x - lo.x, hi.y - lo.y, hi.z - lo.z],
            None => [0.0; 3],
        }
    }

    /// `n` surface points by farthest point sampling over `oversample · n` area-weighted
    /// uniform samples (seeded), with face normals, part ids and part colours.
    pub fn point_cloud(&self, n: usize, seed: u64) -> PointCloud {
        let candidates = sample_surface(&self.mesh, n * 8, seed);
        let chosen = farthest_point_indices(&candidates.iter().map(|c| c.0).collect::<Vec<_>>(), n);
        let mut pc = PointCloud {
            points: vec![],
            normals: vec![],
            part_ids: vec![],
            colours_rgb: vec![],
        };
        for i in chosen {
            let (pt, face) = candidates[i];
            let part = self.face_parts[face];
            pc.points.push(pt.into());
            pc.normals.push(self.mesh.face_normal(face).into());
            pc.part_ids.push(part);
            pc.colours_rgb.push(self.parts[part as usize].colour_rgb);
        }
        pc
    }

    /// The 2048-point cloud the model takes (seed 0).
    pub fn default_point_cloud(&self) -> PointCloud {
        self.point_cloud(POINT_CLOUD_SIZE, 0)
    }
}

/// `count` area-weighted uniform surface samples `(point, face)` (seeded, ChaCha8).
pub fn sample_surface(mesh: &Mesh, count: usize, seed: u64) -> Vec<(Point3, usize)> {
    let mut cumulative = Vec::with_capacity(mesh.faces.len());
    let mut total = 0.0;
    for f in 0..mesh.faces.len() {
        let [a, b, c] = mesh.triangle(f);
        total += 0.5 * (b - a).cross(&(c - a)).norm();
        cumulative.push(total);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(count);
    if total <= 0.0 {
        return out;
    }
    for _ in 0..count {
        let x: Real = rng.random::<Real>() * total;
        let f = cumulative
            .partition_point(|&c| c < x)
            .min(mesh.faces.len() - 1);
        let (mut u, mut v): (Real, Real) = (rng.random(), rng.random());
        if u + v > 1.0 {
            u = 1.0 - u;
            v = 1.0 - v;
        }
        let [a, b, c] = mesh.triangle(f);
        out.push((a + (b - a) * u + (c - a) * v, f));
    }
    out
}

/// Farthest point sampling: `k` indices into `points`, starting from index 0, each next the
/// point farthest from those chosen (ties to the lowest index). Returns all indices when
/// `k >= points.len()`.
pub fn farthest_point_indices(points: &[Point3], k: usize) -> Vec<usize> {
    if points.is_empty() || k == 0 {
        return vec![];
    }
    if k >= points.len() {
        return (0..points.len()).collect();
    }
    let mut chosen = Vec::with_capacity(k);
    let mut d2 = vec![Real::INFINITY; points.len()];
    let mut current = 0;
    for _ in 0..k {
        chosen.push(current);
        let c = points[current];
        let mut best = (0usize, -1.0);
        for (i, p) in points.iter().enumerate() {
            let d = (p - c).norm_squared();
            if d < d2[i] {
                d2[i] = d;
            }
            if d2[i] > best.1 {
                best = (i, d2[i]);
            }
        }
        current = best.0;
    }
    chosen
}

/// Longest distance between two of `points` (exact over the points' extremes in many
/// directions; used on imported meshes).
pub fn max_diagonal_of_points(points: &[Point3]) -> Real {
    if points.len() < 2 {
        return 0.0;
    }
    // Candidates: points extreme along 642 well-spread directions; a diameter's endpoints are
    // extreme along the segment between them, so they are (near-)extreme in a nearby direction.
    let dirs = fibonacci_directions(642);
    let mut cand: Vec<usize> = Vec::new();
    for d in &dirs {
        let (mut best, mut bi) = (Real::NEG_INFINITY, 0);
        for (i, p) in points.iter().enumerate() {
            let s = p.coords.dot(d);
            if s > best {
                best = s;
                bi = i;
            }
        }
        cand.push(bi);
    }
    cand.sort_unstable();
    cand.dedup();
    let mut best: Real = 0.0;
    for (a, &i) in cand.iter().enumerate() {
        for &j in &cand[a + 1..] {
            best = best.max((points[i] - points[j]).norm());
        }
    }
    best
}

/// `n` unit directions spread over the sphere (Fibonacci lattice).
pub fn fibonacci_directions(n: usize) -> Vec<Vec3> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as Real + 0.5) / n as Real;
            let r = (1.0 - z * z).sqrt();
            let a = golden * i as Real;
            Vec3::new(r * a.cos(), r * a.sin(), z)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fps_spreads_points_and_starts_at_zero() {
        let pts: Vec<Point3> = (0..100)
            .map(|i| Point3::new(i as Real * 0.01, 0.0, 0.0))
            .collect();
        let idx = farthest_point_indices(&pts, 3);
        assert_eq!(
            idx,
            vec![0, 99, 49],
            "49 and 50 tie at 0.49 from the chosen; the lower index wins"
        );
    }

    #[test]
    fn diagonal_of_cube_corners_is_root_three() {
        let mut pts = vec![];
        for i in 0..8 {
            pts.push(Point3::new(
                (i & 1) as Real,
                ((i >> 1) & 1) as Real,
                ((i >> 2) & 1) as Real,
            ));
        }
        pts.push(Point3::new(0.5, 0.5, 0.5));
        assert!((max_diagonal_of_points(&pts) - 3f64.sqrt()).abs() < 1e-12);
    }
}
