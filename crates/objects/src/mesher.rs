//! Iso-surface extraction from a signed distance field: marching cubes in its tetrahedral form.
//!
//! Each grid cube is split into the six Kuhn tetrahedra that share the cube's main diagonal
//! (the same split in every cube, so neighbouring cubes agree on shared faces). Within a
//! tetrahedron the field is linear and the surface is one triangle or a quad (two triangles).
//! Unlike the classic 256-case table, this decomposition has no ambiguous faces, so the output
//! is always a closed, edge-manifold surface: every edge is shared by exactly two faces.
//! Vertices on grid edges are shared through an edge-keyed map, and each triangle is wound so
//! that its normal points from the inside corners to the outside corners (outward).
//!
//! The grid is padded so its boundary lies outside the solid. Blocks of 4³ cells whose centre
//! distance exceeds the block's half-diagonal cannot contain surface (the field is
//! 1-Lipschitz) and are skipped without evaluating their points: the cost follows the surface
//! area, not the volume.

use odg_core::Mesh;
use odg_core::math::{Point3, Real};
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// Settings of the extraction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MesherConfig {
    /// Grid spacing, metres.
    pub cell_m: Real,
    /// Skip blocks that the distance bound proves empty (`false` evaluates every grid point;
    /// the output is identical, only slower).
    pub skip_empty_blocks: bool,
}

/// Why the extraction failed.
#[derive(Debug, thiserror::Error)]
pub enum MesherError {
    /// The cell size is not a positive finite number. Fix: pass e.g. 0.002 (2 mm).
    #[error("mesher cell size must be a positive number of metres, got {0}")]
    BadCell(Real),
    /// The bounds are empty or not finite.
    #[error("mesher bounds are empty or not finite: {lo:?} .. {hi:?}")]
    BadBounds { lo: [Real; 3], hi: [Real; 3] },
    /// The grid would exceed the point budget. Fix: a larger cell size.
    #[error(
        "mesher grid of {nx}x{ny}x{nz} points exceeds the budget of {budget} points; use a larger cell"
    )]
    GridTooLarge {
        nx: usize,
        ny: usize,
        nz: usize,
        budget: usize,
    },
    /// No surface was found (the field is positive everywhere on the grid).
    #[error("the field has no surface inside the bounds (no point has a negative distance)")]
    EmptySurface,
}

/// Largest grid the mesher accepts (points).
pub const MAX_GRID_POINTS: usize = 64_000_000;
const BLOCK: usize = 4;

#[derive(Default)]
struct KeyHasher(u64);
impl Hasher for KeyHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 = (self.0 ^ *b as u64).wrapping_mul(0x100_0000_01b3);
        }
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = (x ^ (x >> 29)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    }
}

/// The six Kuhn tetrahedra of the unit cube, as corner codes `x | y<<1 | z<<2`.
const TETS: [[usize; 4]; 6] = [
    [0, 1, 3, 7],
    [0, 1, 5, 7],
    [0, 2, 3, 7],
    [0, 2, 6, 7],
    [0, 4, 5, 7],
    [0, 4, 6, 7],
];

/// Extracts the zero level set of `field` inside `bounds` (padded by two cells) as a closed,
/// outward-wound triangle mesh in the same frame as `field`.
pub fn extract_surface(
    field: &(dyn Fn(&Point3) -> Real + Sync),
    bounds: (Point3, Point3),
    config: &MesherConfig,
) -> Result<Mesh, MesherError> {
    let h = config.cell_m;
    if !(h.is_finite() && h > 0.0) {
        return Err(MesherError::BadCell(h));
    }
    let (lo, hi) = bounds;
    if (0..3).any(|k| !(lo[k].is_finite() && hi[k].is_finite() && hi[k] >= lo[k])) {
        return Err(MesherError::BadBounds {
            lo: lo.into(),
            hi: hi.into(),
        });
    }
    let origin = lo - odg_core::math::Vec3::repeat(2.0 * h);
    let n: [usize; 3] = std::array::from_fn(|k| ((hi[k] - lo[k]) / h).ceil() as usize + 5);
    let total = n[0] * n[1] * n[2];
    if total > MAX_GRID_POINTS {
        return Err(MesherError::GridTooLarge {
            nx: n[0],
            ny: n[1],
            nz: n[2],
            budget: MAX_GRID_POINTS,
        });
    }
    let idx = |i: usize, j: usize, k: usize| (k * n[1] + j) * n[0] + i;
    let pos = |i: usize, j: usize, k: usize| {
        Point3::new(
            origin.x + i as Real * h,
            origin.y + j as Real * h,
            origin.z + k as Real * h,
        )
    };
    // Cells per axis and blocks per axis.
    let cells = [n[0] - 1, n[1] - 1, n[2] - 1];
    let nb: [usize; 3] = std::array::from_fn(|k| cells[k].div_ceil(BLOCK));
    let mut values = vec![Real::NAN; total];
    let mut active_blocks = Vec::new();
    for bk in 0..nb[2] {
        for bj in 0..nb[1] {
            for bi in 0..nb[0] {
                let c0 = [bi * BLOCK, bj * BLOCK, bk * BLOCK];
                let c1: [usize; 3] = std::array::from_fn(|a| (c0[a] + BLOCK).min(cells[a]));
                if config.skip_empty_blocks {
                    let centre = Point3::new(
                        origin.x + (c0[0] + c1[0]) as Real * 0.5 * h,
                        origin.y + (c0[1] + c1[1]) as Real * 0.5 * h,
                        origin.z + (c0[2] + c1[2]) as Real * 0.5 * h,
                    );
                    let half_diag = 0.5
                        * h
                        * (((c1[0] - c0[0]).pow(2)
                            + (c1[1] - c0[1]).pow(2)
                            + (c1[2] - c0[2]).pow(2)) as Real)
                            .sqrt();
                    // Margin for floating error and bounds that are only nearly 1-Lipschitz.
                    if field(&centre).abs() > 1.25 * half_diag + h {
                        continue;
                    }
                }
                active_blocks.push((c0, c1));
            }
        }
    }
    // Evaluate every point of the active blocks (in parallel per block, written in order).
    {
        use rayon::prelude::*;
        let evaluated: Vec<Vec<(usize, Real)>> = active_blocks
            .par_iter()
            .map(|(c0, c1)| {
                let mut out = Vec::with_capacity((BLOCK + 1).pow(3));
                for k in c0[2]..=c1[2] {
                    for j in c0[1]..=c1[1] {
                        for i in c0[0]..=c1[0] {
                            let v = field(&pos(i, j, k));
                            // Exact zeros count as outside, so no vertex sits on a grid point.
                            out.push((idx(i, j, k), if v == 0.0 { Real::MIN_POSITIVE } else { v }));
                        }
                    }
                }
                out
            })
            .collect();
        for block in evaluated {
            for (i, v) in block {
                values[i] = v;
            }
        }
    }
    polygonise(&values, n, origin, h, &active_blocks)
}

/// Polygonises a sampled field: `values[(k * ny + j) * nx + i]` is the field at
/// `origin + h * (i, j, k)`; negative inside. Every boundary point must be non-negative (the
/// solid must not touch the grid's faces), so the output is closed. Same output guarantees as
/// [`extract_surface`].
pub fn extract_surface_from_grid(
    values: &[Real],
    n: [usize; 3],
    origin: Point3,
    h: Real,
) -> Result<Mesh, MesherError> {
    if !(h.is_finite() && h > 0.0) {
        return Err(MesherError::BadCell(h));
    }
    assert_eq!(
        values.len(),
        n[0] * n[1] * n[2],
        "grid values must be nx*ny*nz long"
    );
    let cells = [n[0] - 1, n[1] - 1, n[2] - 1];
    let nb: [usize; 3] = std::array::from_fn(|k| cells[k].div_ceil(BLOCK));
    let mut blocks = Vec::new();
    for bk in 0..nb[2] {
        for bj in 0..nb[1] {
            for bi in 0..nb[0] {
                let c0 = [bi * BLOCK, bj * BLOCK, bk * BLOCK];
                let c1: [usize; 3] = std::array::from_fn(|a| (c0[a] + BLOCK).min(cells[a]));
                blocks.push((c0, c1));
            }
        }
    }
    let values: Vec<Real> = values
        .iter()
        .map(|&v| if v == 0.0 { Real::MIN_POSITIVE } else { v })
        .collect();
    polygonise(&values, n, origin, h, &blocks)
}

type Block = ([usize; 3], [usize; 3]);

fn polygonise(
    values: &[Real],
    n: [usize; 3],
    origin: Point3,
    h: Real,
    active_blocks: &[Block],
) -> Result<Mesh, MesherError> {
    let total = n[0] * n[1] * n[2];
    let idx = |i: usize, j: usize, k: usize| (k * n[1] + j) * n[0] + i;
    let pos = |i: usize, j: usize, k: usize| {
        Point3::new(
            origin.x + i as Real * h,
            origin.y + j as Real * h,
            origin.z + k as Real * h,
        )
    };
    let mut vertices: Vec<[Real; 3]> = Vec::new();
    let mut faces: Vec<[u32; 3]> = Vec::new();
    let mut edge_vertex: HashMap<u64, u32, BuildHasherDefault<KeyHasher>> = HashMap::default();
    let mut any_inside = false;
    for (c0, c1) in active_blocks {
        for k in c0[2]..c1[2] {
            for j in c0[1]..c1[1] {
                for i in c0[0]..c1[0] {
                    let corner_idx: [usize; 8] = std::array::from_fn(|c| {
                        idx(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1))
                    });
                    let v: [Real; 8] = std::array::from_fn(|c| values[corner_idx[c]]);
                    debug_assert!(
                        v.iter().all(|x| !x.is_nan()),
                        "mesher read an unevaluated grid point"
                    );
                    let inside_mask = v
                        .iter()
                        .enumerate()
                        .fold(0u8, |m, (c, x)| if *x < 0.0 { m | 1 << c } else { m });
                    if inside_mask != 0 {
                        any_inside = true;
                    }
                    if inside_mask == 0 || inside_mask == 0xff {
                        continue;
                    }
                    let corner_pos =
                        |c: usize| pos(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
                    for tet in &TETS {
                        let (mut inside, mut ni) = ([0usize; 4], 0);
                        let (mut outside, mut no) = ([0usize; 4], 0);
                        for &c in tet {
                            if v[c] < 0.0 {
                                inside[ni] = c;
                                ni += 1;
                            } else {
                                outside[no] = c;
                                no += 1;
                            }
                        }
                        if ni == 0 || no == 0 {
                            continue;
                        }
                        let (inside, outside) = (&inside[..ni], &outside[..no]);
                        let mut vert = |a: usize, b: usize| -> u32 {
                            // `a` inside, `b` outside; key by the ordered global point pair.
                            let (ga, gb) = (corner_idx[a], corner_idx[b]);
                            let (g0, g1) = if ga < gb { (ga, gb) } else { (gb, ga) };
                            let key = (g0 as u64) * (total as u64) + g1 as u64;
                            *edge_vertex.entry(key).or_insert_with(|| {
                                let t = (v[a] / (v[a] - v[b])).clamp(1e-3, 1.0 - 1e-3);
                                let (pa, pb) = (corner_pos(a), corner_pos(b));
                                vertices.push((pa + (pb - pa) * t).into());
                                (vertices.len() - 1) as u32
                            })
                        };
                        let mut tris = [[0u32; 3]; 2];
                        let nt = match (ni, no) {
                            (1, 3) => {
                                tris[0] = [
                                    vert(inside[0], outside[0]),
                                    vert(inside[0], outside[1]),
                                    vert(inside[0], outside[2]),
                                ];
                                1
                            }
                            (3, 1) => {
                                tris[0] = [
                                    vert(inside[0], outside[0]),
                                    vert(inside[1], outside[0]),
                                    vert(inside[2], outside[0]),
                                ];
                                1
                            }
                            (2, 2) => {
                                let (a, b, c, d) = (inside[0], inside[1], outside[0], outside[1]);
                                let (ac, ad, bd, bc) =
                                    (vert(a, c), vert(a, d), vert(b, d), vert(b, c));
                                tris[0] = [ac, ad, bd];
                                tris[1] = [ac, bd, bc];
                                2
                            }
                            _ => unreachable!("tetrahedron split {ni}+{no} is not 1-3, 2-2 or 3-1"),
                        };
                        // Outward = from the inside corners towards the outside corners.
                        let mean = |cs: &[usize]| {
                            cs.iter().fold(odg_core::math::Vec3::zeros(), |s, &c| {
                                s + corner_pos(c).coords
                            }) / cs.len() as Real
                        };
                        let out_dir = mean(outside) - mean(inside);
                        for mut t in tris.into_iter().take(nt) {
                            let [p0, p1, p2] = t.map(|q| Point3::from(vertices[q as usize]));
                            if (p1 - p0).cross(&(p2 - p0)).dot(&out_dir) < 0.0 {
                                t.swap(1, 2);
                            }
                            faces.push(t);
                        }
                    }
                }
            }
        }
    }
    if !any_inside || faces.is_empty() {
        return Err(MesherError::EmptySurface);
    }
    Ok(Mesh { vertices, faces })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::validate::check_closed_manifold;

    fn sphere(p: &Point3) -> Real {
        p.coords.norm() - 0.05
    }

    #[test]
    fn sphere_is_closed_outward_and_has_the_right_volume() {
        let b = (
            Point3::new(-0.05, -0.05, -0.05),
            Point3::new(0.05, 0.05, 0.05),
        );
        let m = extract_surface(
            &sphere,
            b,
            &MesherConfig {
                cell_m: 0.002,
                skip_empty_blocks: true,
            },
        )
        .unwrap();
        check_closed_manifold(&m).unwrap();
        let exact = 4.0 / 3.0 * std::f64::consts::PI * 0.05f64.powi(3);
        let vol = m.signed_volume();
        assert!(
            vol > 0.0,
            "outward winding gives positive volume, got {vol}"
        );
        assert!(
            (vol - exact).abs() / exact < 0.01,
            "volume {vol} vs exact {exact}"
        );
    }

    #[test]
    fn skipping_empty_blocks_does_not_change_the_mesh() {
        let b = (
            Point3::new(-0.05, -0.05, -0.05),
            Point3::new(0.05, 0.05, 0.05),
        );
        let a = extract_surface(
            &sphere,
            b,
            &MesherConfig {
                cell_m: 0.003,
                skip_empty_blocks: true,
            },
        )
        .unwrap();
        let full = extract_surface(
            &sphere,
            b,
            &MesherConfig {
                cell_m: 0.003,
                skip_empty_blocks: false,
            },
        )
        .unwrap();
        assert_eq!(a, full);
    }

    #[test]
    fn empty_field_and_bad_cell_are_errors() {
        let b = (
            Point3::new(-0.05, -0.05, -0.05),
            Point3::new(0.05, 0.05, 0.05),
        );
        let far = |p: &Point3| p.coords.norm() + 1.0;
        assert!(matches!(
            extract_surface(
                &far,
                b,
                &MesherConfig {
                    cell_m: 0.01,
                    skip_empty_blocks: true
                }
            ),
            Err(MesherError::EmptySurface)
        ));
        assert!(matches!(
            extract_surface(
                &sphere,
                b,
                &MesherConfig {
                    cell_m: 0.0,
                    skip_empty_blocks: true
                }
            ),
            Err(MesherError::BadCell(_))
        ));
    }
}
