//! Convex decomposition of a non-convex object mesh by a regular grid.
//!
//! MuJoCo collides a mesh geom through its convex hull, so a non-convex object (a mug, a
//! torus) needs several convex pieces. This module approximates the solid's intersection with
//! each cell of a regular grid by the convex hull of
//! - the mesh surface clipped to the cell (Sutherland–Hodgman, per triangle), and
//! - the cell corners that lie inside the solid (generalized winding number > ½).
//!
//! For a cell that the surface crosses, that hull is the cell's part of the solid up to the
//! concavity inside one cell; a cell fully inside becomes its box. The error is bounded by
//! the cell size (`cells_along_longest_side` cells along the longest side, default 8): detail
//! smaller than a cell (a thin handle's hole, a narrow slot) can be filled in. This is a
//! simple, deterministic stand-in for V-HACD / CoACD, named as such in `docs/SIM.md`.

use crate::config::DecompositionConfig;
use odg_core::Mesh;
use odg_core::math::{Mat3, Vec3};
use std::collections::BTreeSet;

/// One convex piece: MuJoCo builds its convex hull from these points (object frame, metres).
#[derive(Clone, Debug, PartialEq)]
pub struct ConvexPiece {
    pub points: Vec<Vec3>,
}

/// Most faces and vertices [`max_concavity_m`] compares (evenly spaced subsets beyond this).
pub const CONCAVITY_SAMPLES: usize = 4096;

/// The largest distance of a vertex in front of a face plane, metres: 0 for a convex mesh
/// (up to rounding), large for a deeply non-convex one. Degenerate faces are skipped. Large
/// meshes are checked on evenly spaced subsets of at most [`CONCAVITY_SAMPLES`] faces and
/// vertices (a concavity spans many of both), and the search stops once `stop_above_m` is
/// exceeded.
pub fn max_concavity_m(mesh: &Mesh, stop_above_m: f64) -> f64 {
    let stride = |n: usize| n.div_ceil(CONCAVITY_SAMPLES).max(1);
    let verts: Vec<Vec3> = mesh
        .vertices
        .iter()
        .step_by(stride(mesh.vertices.len()))
        .map(|v| Vec3::from(*v))
        .collect();
    let mut worst: f64 = 0.0;
    for f in (0..mesh.faces.len()).step_by(stride(mesh.faces.len())) {
        let n = mesh.face_normal(f);
        if n == Vec3::zeros() {
            continue;
        }
        let p = Vec3::from(mesh.vertices[mesh.faces[f][0] as usize]);
        for v in &verts {
            worst = worst.max((v - p).dot(&n));
        }
        if worst > stop_above_m {
            break;
        }
    }
    worst
}

/// Cuts `mesh` into convex pieces on a regular grid (see the module docs). Pieces thinner
/// than `config.min_piece_thickness_m` or with fewer than 4 points are dropped.
pub fn decompose_grid(mesh: &Mesh, config: &DecompositionConfig) -> Vec<ConvexPiece> {
    let Some((lo, hi)) = mesh.aabb() else {
        return Vec::new();
    };
    let size = hi - lo;
    let cell = size.max() / config.cells_along_longest_side.max(1) as f64;
    if !cell.is_finite() || cell <= 0.0 {
        return Vec::new();
    }
    let counts: [usize; 3] = std::array::from_fn(|k| ((size[k] / cell).ceil() as usize).max(1));
    let index = |i: usize, j: usize, k: usize| (i * counts[1] + j) * counts[2] + k;
    let mut cells: Vec<Vec<Vec3>> = vec![Vec::new(); counts[0] * counts[1] * counts[2]];
    let cell_lo =
        |i: usize, j: usize, k: usize| lo.coords + Vec3::new(i as f64, j as f64, k as f64) * cell;

    // Surface, clipped per cell.
    for f in 0..mesh.faces.len() {
        let tri = mesh.triangle(f).map(|p| p.coords);
        let tmin = tri[0].inf(&tri[1]).inf(&tri[2]);
        let tmax = tri[0].sup(&tri[1]).sup(&tri[2]);
        let range = |k: usize| {
            let a = (((tmin[k] - lo[k]) / cell).floor().max(0.0) as usize).min(counts[k] - 1);
            let b = (((tmax[k] - lo[k]) / cell).floor().max(0.0) as usize).min(counts[k] - 1);
            a..=b
        };
        for i in range(0) {
            for j in range(1) {
                for k in range(2) {
                    let c_lo = cell_lo(i, j, k);
                    let poly = clip_to_box(tri.to_vec(), c_lo, c_lo + Vec3::repeat(cell));
                    cells[index(i, j, k)].extend(poly);
                }
            }
        }
    }
    // Grid corners inside the solid (the winding numbers in parallel: O(corners × faces)).
    let corners: Vec<(usize, usize, usize)> = (0..=counts[0])
        .flat_map(|i| (0..=counts[1]).flat_map(move |j| (0..=counts[2]).map(move |k| (i, j, k))))
        .collect();
    let inside: Vec<bool> = {
        use rayon::prelude::*;
        corners
            .par_iter()
            .map(|&(i, j, k)| winding_number(mesh, cell_lo(i, j, k)) > 0.5)
            .collect()
    };
    for (&(i, j, k), _) in corners.iter().zip(&inside).filter(|(_, inside)| **inside) {
        {
            {
                let p = cell_lo(i, j, k);
                for di in 0..2 {
                    for dj in 0..2 {
                        for dk in 0..2 {
                            let (ci, cj, ck) = (i as isize - di, j as isize - dj, k as isize - dk);
                            if ci < 0 || cj < 0 || ck < 0 {
                                continue;
                            }
                            let (ci, cj, ck) = (ci as usize, cj as usize, ck as usize);
                            if ci < counts[0] && cj < counts[1] && ck < counts[2] {
                                cells[index(ci, cj, ck)].push(p);
                            }
                        }
                    }
                }
            }
        }
    }
    cells
        .into_iter()
        .filter_map(|pts| {
            let pts = dedupe(pts);
            (pts.len() >= 4 && thickness_m(&pts) >= config.min_piece_thickness_m.max(1e-9))
                .then_some(ConvexPiece { points: pts })
        })
        .collect()
}

/// Clips a convex polygon to an axis-aligned box.
fn clip_to_box(mut poly: Vec<Vec3>, lo: Vec3, hi: Vec3) -> Vec<Vec3> {
    for axis in 0..3 {
        for (bound, keep_below) in [(lo[axis], false), (hi[axis], true)] {
            if poly.is_empty() {
                return poly;
            }
            let inside = |p: &Vec3| {
                if keep_below {
                    p[axis] <= bound
                } else {
                    p[axis] >= bound
                }
            };
            let mut out = Vec::with_capacity(poly.len() + 2);
            for idx in 0..poly.len() {
                let a = poly[idx];
                let b = poly[(idx + 1) % poly.len()];
                let (ia, ib) = (inside(&a), inside(&b));
                if ia {
                    out.push(a);
                }
                if ia != ib {
                    let t = (bound - a[axis]) / (b[axis] - a[axis]);
                    let mut p = a + (b - a) * t;
                    p[axis] = bound;
                    out.push(p);
                }
            }
            poly = out;
        }
    }
    poly
}

/// Generalized winding number of a closed, outward-wound mesh around `p` (1 inside, 0 outside).
fn winding_number(mesh: &Mesh, p: Vec3) -> f64 {
    let mut total = 0.0;
    for f in 0..mesh.faces.len() {
        let [a, b, c] = mesh.triangle(f).map(|q| q.coords - p);
        let (la, lb, lc) = (a.norm(), b.norm(), c.norm());
        let num = a.dot(&b.cross(&c));
        let den = la * lb * lc + a.dot(&b) * lc + b.dot(&c) * la + c.dot(&a) * lb;
        total += 2.0 * num.atan2(den);
    }
    (total / (4.0 * std::f64::consts::PI)).abs()
}

fn dedupe(points: Vec<Vec3>) -> Vec<Vec3> {
    let mut seen = BTreeSet::new();
    points
        .into_iter()
        .filter(|p| seen.insert([p.x, p.y, p.z].map(|c| (c * 1e9).round() as i64)))
        .collect()
}

/// Extent of the points along their smallest principal direction, metres.
fn thickness_m(points: &[Vec3]) -> f64 {
    let mean = points.iter().sum::<Vec3>() / points.len() as f64;
    let mut cov = Mat3::zeros();
    for p in points {
        let d = p - mean;
        cov += d * d.transpose();
    }
    let eig = cov.symmetric_eigen();
    let (kmin, _) = eig
        .eigenvalues
        .iter()
        .enumerate()
        .fold(
            (0, f64::INFINITY),
            |acc, (k, &v)| if v < acc.1 { (k, v) } else { acc },
        );
    let axis = eig.eigenvectors.column(kmin).into_owned();
    let proj: Vec<f64> = points.iter().map(|p| p.dot(&axis)).collect();
    proj.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - proj.iter().cloned().fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::demo::cylinder_mesh;

    /// An L-shaped prism: two boxes' union, closed and outward-wound.
    pub(crate) fn l_shape() -> Mesh {
        // Profile in the xy plane (counter-clockwise), extruded along z by 0.04 m.
        let profile = [
            [0.0, 0.0],
            [0.1, 0.0],
            [0.1, 0.03],
            [0.03, 0.03],
            [0.03, 0.1],
            [0.0, 0.1],
        ];
        let n = profile.len() as u32;
        let mut v: Vec<[f64; 3]> = profile.iter().map(|p| [p[0], p[1], 0.0]).collect();
        v.extend(profile.iter().map(|p| [p[0], p[1], 0.04]));
        let mut f = Vec::new();
        for i in 0..n {
            let j = (i + 1) % n;
            f.push([i, j, n + j]);
            f.push([i, n + j, n + i]);
        }
        // Caps: split the L into two convex quads fanned from their corners.
        for quad in [[0u32, 1, 2, 3], [0, 3, 4, 5]] {
            f.push([quad[0], quad[2], quad[1]]);
            f.push([quad[0], quad[3], quad[2]]);
            f.push([n + quad[0], n + quad[1], n + quad[2]]);
            f.push([n + quad[0], n + quad[2], n + quad[3]]);
        }
        Mesh::try_new(v, f).unwrap()
    }

    #[test]
    fn convex_cylinder_has_no_concavity_and_the_l_shape_does() {
        assert!(max_concavity_m(&cylinder_mesh(0.03, 0.1, 48), f64::INFINITY) < 1e-9);
        let l = l_shape();
        assert!(l.signed_volume() > 0.0, "outward wound");
        assert!(max_concavity_m(&l, f64::INFINITY) > 0.05);
    }

    #[test]
    fn l_shape_pieces_cover_its_solid_and_not_its_notch() {
        let l = l_shape();
        let pieces = decompose_grid(&l, &DecompositionConfig::default());
        assert!(pieces.len() >= 3, "{} pieces", pieces.len());
        // No piece point in the notch (x, y > 0.03 + one cell) and every point within the bounds.
        let cell = 0.1 / 8.0;
        for piece in &pieces {
            for p in &piece.points {
                assert!(
                    !(p.x > 0.03 + cell + 1e-9 && p.y > 0.03 + cell + 1e-9),
                    "point {p:?} in the notch"
                );
                assert!(p.x > -1e-9 && p.x < 0.1 + 1e-9 && p.z > -1e-9 && p.z < 0.04 + 1e-9);
            }
        }
        assert!(winding_number(&l, Vec3::new(0.01, 0.01, 0.02)) > 0.99);
        assert!(winding_number(&l, Vec3::new(0.08, 0.08, 0.02)) < 0.01);
    }
}
