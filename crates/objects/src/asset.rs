//! [`ObjectAsset`]: what every stage receives for one object (mesh, part labels, colours, point
//! cloud, frame, size class, split), whether procedural or imported.

use crate::category::{Exposure, Functionality};
use crate::part::PartInfo;
use crate::size_class::SizeClass;
use crate::split::Split;
use odg_core::Mesh;
use odg_core::math::{Point3, Real, Vec3};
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

    /// `n` surface points by farthest point sampling (`odg_geom::sample`) over `8 n`
    /// area-weighted uniform samples (both seeded with `seed`), with face normals, part ids
    /// and part colours. Empty for a mesh without area.
    pub fn point_cloud(&self, n: usize, seed: u64) -> PointCloud {
        let mut pc = PointCloud {
            points: vec![],
            normals: vec![],
            part_ids: vec![],
            colours_rgb: vec![],
        };
        let Ok(samples) = odg_geom::sample::sample_surface(&self.mesh, n * 8, seed) else {
            return pc;
        };
        for i in odg_geom::sample::farthest_point_sampling(&samples.points, n, seed) {
            let part = self.face_parts[samples.faces[i] as usize];
            pc.points.push(samples.points[i].into());
            pc.normals.push(samples.normals[i].into());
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
