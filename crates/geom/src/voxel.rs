//! Voxelisation of closed meshes: which voxel centres lie inside.
//!
//! All grids share one global lattice per voxel size `h`: voxel `(i, j, k)` (integers, may be
//! negative) has its centre at `((i + ½)h, (j + ½)h, (k + ½)h)` metres. Grids of different
//! meshes at the same `h` therefore line up voxel for voxel, and an overlap volume is a count
//! of shared centres × h³.
//!
//! Method (exact for the centres, no sampling): every column of centres along z is a ray;
//! each triangle is rasterised onto the columns its xy-projection covers, giving the z where
//! the column crosses it and whether it enters (face normal −z) or leaves (+z). Sorting the
//! crossings of a column and sweeping them gives the winding number; centres where it is
//! positive are inside (the non-zero rule, so overlapping closed meshes voxelise as their
//! union). A column passing exactly through an edge or vertex is resolved by simulation of
//! simplicity (the column is perturbed by (ε, ε²) in xy and every edge is evaluated in one
//! canonical direction), so on a watertight mesh no crossing is counted twice or missed.
//!
//! Storage is run-length: per column, sorted half-open ranges of inside `k`.

use crate::error::GeomError;
use crate::solid::Solid;
use odg_core::Mesh;
use odg_core::math::Point3;
use rayon::prelude::*;

/// A rectangle of columns `i0..i1` × `j0..j1` (half-open) on the lattice.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ColumnWindow {
    pub i0: i64,
    pub i1: i64,
    pub j0: i64,
    pub j1: i64,
}

impl ColumnWindow {
    /// Columns whose centres lie within the xy-extent of `[min, max]`.
    pub fn covering(min: &Point3, max: &Point3, voxel_size_m: f64) -> Self {
        let lo = |v: f64| (v / voxel_size_m - 0.5).ceil() as i64;
        let hi = |v: f64| (v / voxel_size_m - 0.5).floor() as i64 + 1;
        ColumnWindow {
            i0: lo(min.x),
            i1: hi(max.x),
            j0: lo(min.y),
            j1: hi(max.y),
        }
    }
    /// The common columns (may be empty).
    pub fn intersect(&self, other: &ColumnWindow) -> ColumnWindow {
        ColumnWindow {
            i0: self.i0.max(other.i0),
            i1: self.i1.min(other.i1).max(self.i0.max(other.i0)),
            j0: self.j0.max(other.j0),
            j1: self.j1.min(other.j1).max(self.j0.max(other.j0)),
        }
    }
    fn nx(&self) -> usize {
        (self.i1 - self.i0).max(0) as usize
    }
    fn ny(&self) -> usize {
        (self.j1 - self.j0).max(0) as usize
    }
    /// Number of columns.
    pub fn len(&self) -> usize {
        self.nx() * self.ny()
    }
    /// No columns.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Inside voxel centres of a closed mesh (or a union of closed meshes) on the global lattice.
#[derive(Clone, Debug, PartialEq)]
pub struct VoxelGrid {
    voxel_size_m: f64,
    window: ColumnWindow,
    /// Per column `(i − i0)·ny + (j − j0)`: sorted, disjoint, non-touching `[k_start, k_end)`.
    runs: Vec<Vec<[i64; 2]>>,
}

/// A dense boolean occupancy grid (for export, rendering, learning).
#[derive(Clone, Debug, PartialEq)]
pub struct DenseOccupancy {
    pub voxel_size_m: f64,
    /// Lattice index of element `[0, 0, 0]`.
    pub first_index: [i64; 3],
    /// `[nx, ny, nz]`.
    pub dims: [usize; 3],
    /// `occupied[(x·ny + y)·nz + z]`.
    pub occupied: Vec<bool>,
}

impl DenseOccupancy {
    /// Centre of element `(x, y, z)` (0-based within the grid), metres.
    pub fn centre(&self, x: usize, y: usize, z: usize) -> Point3 {
        let c =
            |i: usize, k: usize| (self.first_index[k] as f64 + i as f64 + 0.5) * self.voxel_size_m;
        Point3::new(c(x, 0), c(y, 1), c(z, 2))
    }
}

fn check_voxel_size(voxel_size_m: f64) -> Result<(), GeomError> {
    if !(voxel_size_m > 0.0 && voxel_size_m.is_finite()) {
        return Err(GeomError::InvalidArgument {
            what: "voxel size".into(),
            reason: format!("{voxel_size_m} m; expected a finite value > 0"),
        });
    }
    Ok(())
}

/// Voxelises a solid: the centres of the lattice of size `voxel_size_m` inside it.
pub fn voxelise(solid: &Solid, voxel_size_m: f64) -> Result<VoxelGrid, GeomError> {
    check_voxel_size(voxel_size_m)?;
    Ok(voxelise_closed_meshes(&[solid.mesh()], voxel_size_m, None))
}

/// Voxelises the union of closed, outward meshes (not checked here: pass meshes that are,
/// such as convex hulls or [`Solid`] meshes), restricted to `window` if given.
///
/// # Panics
/// If `voxel_size_m` is not finite and positive (a caller bug; [`voxelise`] checks it).
pub fn voxelise_closed_meshes(
    meshes: &[&Mesh],
    voxel_size_m: f64,
    window: Option<ColumnWindow>,
) -> VoxelGrid {
    assert!(
        voxel_size_m > 0.0 && voxel_size_m.is_finite(),
        "voxel size must be positive, got {voxel_size_m}"
    );
    let h = voxel_size_m;
    let bounds = meshes
        .iter()
        .filter_map(|m| m.aabb())
        .reduce(|(lo1, hi1), (lo2, hi2)| (lo1.inf(&lo2), hi1.sup(&hi2)));
    let Some((lo, hi)) = bounds else {
        return VoxelGrid {
            voxel_size_m: h,
            window: ColumnWindow {
                i0: 0,
                i1: 0,
                j0: 0,
                j1: 0,
            },
            runs: Vec::new(),
        };
    };
    let mut win = ColumnWindow::covering(&lo, &hi, h);
    if let Some(w) = window {
        win = win.intersect(&w);
    }
    let (nx, ny) = (win.nx(), win.ny());
    let mut crossings: Vec<Vec<(f64, i8)>> = vec![Vec::new(); nx * ny];
    for mesh in meshes {
        for f in &mesh.faces {
            let [a, b, c] = f.map(|k| mesh.vertices[k as usize]);
            rasterise_triangle(a, b, c, h, &win, &mut crossings);
        }
    }
    let runs = crossings
        .into_par_iter()
        .map(|mut col| {
            col.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
            let mut out: Vec<[i64; 2]> = Vec::new();
            let mut winding = 0i32;
            let mut start = 0.0;
            for (z, delta) in col {
                let before = winding;
                winding += delta as i32;
                if before <= 0 && winding > 0 {
                    start = z;
                } else if before > 0 && winding <= 0 {
                    // centres with start < z_k ≤ z
                    let k0 = (start / h - 0.5).floor() as i64 + 1;
                    let k1 = (z / h - 0.5).floor() as i64 + 1;
                    if k0 < k1 {
                        match out.last_mut() {
                            Some(last) if last[1] >= k0 => last[1] = last[1].max(k1),
                            _ => out.push([k0, k1]),
                        }
                    }
                }
            }
            out
        })
        .collect();
    VoxelGrid {
        voxel_size_m: h,
        window: win,
        runs,
    }
}

/// Canonical orientation of `p` against the edge `u → v` in xy, with simulation of
/// simplicity: never zero unless `u == v`. Returns (value, sign) where `value` is the plain
/// floating-point orientation (for barycentric weights) and `sign` the perturbed sign.
#[inline]
fn edge_function(u: [f64; 2], v: [f64; 2], p: [f64; 2]) -> (f64, i8) {
    // Evaluate with the lexicographically smaller endpoint first so that the two triangles
    // sharing an edge compute bit-identical numbers (then negate for the reversed edge).
    let (s, t, flip) = if (u[0], u[1]) <= (v[0], v[1]) {
        (u, v, false)
    } else {
        (v, u, true)
    };
    let o = (t[0] - s[0]) * (p[1] - s[1]) - (t[1] - s[1]) * (p[0] - s[0]);
    let mut sign = if o > 0.0 {
        1
    } else if o < 0.0 {
        -1
    } else {
        // p + (ε, ε²): first-order term −(t.y − s.y), then second-order (t.x − s.x).
        let d1 = -(t[1] - s[1]);
        if d1 > 0.0 {
            1
        } else if d1 < 0.0 {
            -1
        } else if t[0] - s[0] > 0.0 {
            1
        } else if t[0] - s[0] < 0.0 {
            -1
        } else {
            0
        }
    };
    let mut value = o;
    if flip {
        sign = -sign;
        value = -value;
    }
    (value, sign)
}

/// Where the vertical line through `p` (xy) crosses triangle `abc`: `(z, delta)` with
/// `delta = +1` when moving up along +z enters the solid (face normal −z) and `−1` when it
/// leaves. `None` when the perturbed line misses the triangle, or the triangle is edge-on.
#[inline]
pub(crate) fn column_crossing(
    a: [f64; 3],
    b: [f64; 3],
    c: [f64; 3],
    p: [f64; 2],
) -> Option<(f64, i8)> {
    let (a2, b2, c2) = ([a[0], a[1]], [b[0], b[1]], [c[0], c[1]]);
    let (w0, s0) = edge_function(b2, c2, p);
    let (w1, s1) = edge_function(c2, a2, p);
    let (w2, s2) = edge_function(a2, b2, p);
    if !(s0 == s1 && s1 == s2 && s0 != 0) {
        return None;
    }
    let sum = w0 + w1 + w2;
    let z = if sum != 0.0 {
        (w0 * a[2] + w1 * b[2] + w2 * c[2]) / sum
    } else {
        (a[2] + b[2] + c[2]) / 3.0
    };
    // Counter-clockwise from above (s > 0) = normal +z = the line leaves the solid.
    Some((z, if s0 > 0 { -1 } else { 1 }))
}

/// Twice the signed xy-area of a triangle (0 for edge-on triangles, which no perturbed
/// vertical line crosses).
#[inline]
pub(crate) fn projected_area2(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

fn rasterise_triangle(
    a: [f64; 3],
    b: [f64; 3],
    c: [f64; 3],
    h: f64,
    win: &ColumnWindow,
    out: &mut [Vec<(f64, i8)>],
) {
    if projected_area2(a, b, c) == 0.0 {
        return;
    }
    let lo = Point3::new(a[0].min(b[0]).min(c[0]), a[1].min(b[1]).min(c[1]), 0.0);
    let hi = Point3::new(a[0].max(b[0]).max(c[0]), a[1].max(b[1]).max(c[1]), 0.0);
    let tw = ColumnWindow::covering(&lo, &hi, h).intersect(win);
    let ny = win.ny();
    for i in tw.i0..tw.i1 {
        let x = (i as f64 + 0.5) * h;
        for j in tw.j0..tw.j1 {
            if let Some(crossing) = column_crossing(a, b, c, [x, (j as f64 + 0.5) * h]) {
                out[(i - win.i0) as usize * ny + (j - win.j0) as usize].push(crossing);
            }
        }
    }
}

impl VoxelGrid {
    /// Edge length of a voxel, metres.
    pub fn voxel_size_m(&self) -> f64 {
        self.voxel_size_m
    }
    /// The columns this grid covers.
    pub fn window(&self) -> ColumnWindow {
        self.window
    }
    /// Inside runs of column `(i, j)` (empty outside the window).
    pub fn column(&self, i: i64, j: i64) -> &[[i64; 2]] {
        let w = &self.window;
        if i < w.i0 || i >= w.i1 || j < w.j0 || j >= w.j1 {
            return &[];
        }
        &self.runs[(i - w.i0) as usize * w.ny() + (j - w.j0) as usize]
    }
    /// Number of inside voxel centres.
    pub fn count(&self) -> u64 {
        self.runs
            .iter()
            .flatten()
            .map(|r| (r[1] - r[0]) as u64)
            .sum()
    }
    /// Inside volume, m³ (count × h³).
    pub fn volume_m3(&self) -> f64 {
        self.count() as f64 * self.voxel_size_m.powi(3)
    }
    /// Whether the centre of voxel `(i, j, k)` is inside.
    pub fn contains_index(&self, i: i64, j: i64, k: i64) -> bool {
        self.column(i, j).iter().any(|r| r[0] <= k && k < r[1])
    }
    /// Centre of voxel `(i, j, k)`, metres.
    pub fn centre(&self, i: i64, j: i64, k: i64) -> Point3 {
        let h = self.voxel_size_m;
        Point3::new(
            (i as f64 + 0.5) * h,
            (j as f64 + 0.5) * h,
            (k as f64 + 0.5) * h,
        )
    }
    /// All inside centres (column order, then increasing z).
    pub fn centres(&self) -> Vec<Point3> {
        let w = self.window;
        let mut out = Vec::with_capacity(self.count() as usize);
        for i in w.i0..w.i1 {
            for j in w.j0..w.j1 {
                for r in self.column(i, j) {
                    for k in r[0]..r[1] {
                        out.push(self.centre(i, j, k));
                    }
                }
            }
        }
        out
    }
    /// Number of centres inside both grids. Both must use the same voxel size.
    ///
    /// # Panics
    /// If the voxel sizes differ (the lattices would not line up).
    pub fn intersection_count(&self, other: &VoxelGrid) -> u64 {
        assert!(
            self.voxel_size_m == other.voxel_size_m,
            "intersection of grids with different voxel sizes ({} vs {})",
            self.voxel_size_m,
            other.voxel_size_m
        );
        let w = self.window.intersect(&other.window);
        let mut total = 0u64;
        for i in w.i0..w.i1 {
            for j in w.j0..w.j1 {
                let (a, b) = (self.column(i, j), other.column(i, j));
                let (mut p, mut q) = (0, 0);
                while p < a.len() && q < b.len() {
                    let lo = a[p][0].max(b[q][0]);
                    let hi = a[p][1].min(b[q][1]);
                    if hi > lo {
                        total += (hi - lo) as u64;
                    }
                    if a[p][1] < b[q][1] { p += 1 } else { q += 1 }
                }
            }
        }
        total
    }
    /// The dense form over the bounding box of the inside centres (empty dims if none).
    pub fn to_dense(&self) -> DenseOccupancy {
        let w = self.window;
        let mut kmin = i64::MAX;
        let mut kmax = i64::MIN;
        for r in self.runs.iter().flatten() {
            kmin = kmin.min(r[0]);
            kmax = kmax.max(r[1]);
        }
        if kmin > kmax {
            return DenseOccupancy {
                voxel_size_m: self.voxel_size_m,
                first_index: [w.i0, w.j0, 0],
                dims: [0; 3],
                occupied: vec![],
            };
        }
        let dims = [w.nx(), w.ny(), (kmax - kmin) as usize];
        let mut occupied = vec![false; dims[0] * dims[1] * dims[2]];
        for x in 0..dims[0] {
            for y in 0..dims[1] {
                for r in &self.runs[x * dims[1] + y] {
                    for k in r[0]..r[1] {
                        occupied[(x * dims[1] + y) * dims[2] + (k - kmin) as usize] = true;
                    }
                }
            }
        }
        DenseOccupancy {
            voxel_size_m: self.voxel_size_m,
            first_index: [w.i0, w.j0, kmin],
            dims,
            occupied,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives::{box_mesh, icosphere};
    use crate::solid::try_solid;
    use std::f64::consts::PI;

    #[test]
    fn lattice_aligned_box_is_counted_exactly() {
        // Box [0, 10 mm]³ at 1 mm: centres 0.5 … 9.5 mm → exactly 1000, even though every
        // face diagonal passes through centres (the simulation-of-simplicity path).
        let b = try_solid(
            &box_mesh(Point3::origin(), Point3::new(0.01, 0.01, 0.01)),
            "b",
        )
        .unwrap();
        let g = voxelise(&b, 1e-3).unwrap();
        assert_eq!(g.count(), 1000);
        // Columns through edges and corners of an offset box (edges on centre lines).
        let b = try_solid(
            &box_mesh(
                Point3::new(-0.0025, -0.0035, 0.0),
                Point3::new(0.0035, 0.0025, 0.004),
            ),
            "b",
        )
        .unwrap();
        let g = voxelise(&b, 1e-3).unwrap();
        // x: centres −2.5…2.5 are within [−2.5, 3.5]: the boundary centre −2.5 counts once
        // per perturbation rule; count is 6 or 7 per axis; the total must equal the product.
        let nx = (-5..5).filter(|i| g.contains_index(*i, 0, 1)).count() as u64;
        let ny = (-5..5).filter(|j| g.contains_index(0, *j, 1)).count() as u64;
        assert_eq!(g.count(), nx * ny * 4, "{nx} {ny}");
        assert!((6..=7).contains(&nx) && (6..=7).contains(&ny));
    }

    #[test]
    fn sphere_volume_within_one_percent_and_dense_agrees() {
        let r = 0.02;
        let s = try_solid(&icosphere(r, 4), "sphere").unwrap();
        let g = voxelise(&s, 5e-4).unwrap();
        let exact = 4.0 / 3.0 * PI * r.powi(3);
        assert!(
            (g.volume_m3() / exact - 1.0).abs() < 0.01,
            "{} vs {exact}",
            g.volume_m3()
        );
        let d = g.to_dense();
        assert_eq!(d.occupied.iter().filter(|o| **o).count() as u64, g.count());
        // Every reported centre is inside the solid by the independent parry test.
        let centres = g.centres();
        assert_eq!(centres.len() as u64, g.count());
        let inside = s.contains_many(&centres);
        assert!(inside.iter().all(|x| *x));
    }

    #[test]
    fn overlapping_meshes_voxelise_as_union_and_intersections_count() {
        let a = box_mesh(Point3::origin(), Point3::new(0.01, 0.01, 0.01));
        let b = box_mesh(Point3::new(0.005, 0.0, 0.0), Point3::new(0.015, 0.01, 0.01));
        let u = voxelise_closed_meshes(&[&a, &b], 1e-3, None);
        assert_eq!(u.count(), 1500);
        let ga = voxelise_closed_meshes(&[&a], 1e-3, None);
        let gb = voxelise_closed_meshes(&[&b], 1e-3, None);
        assert_eq!(ga.intersection_count(&gb), 500);
        assert_eq!(gb.intersection_count(&ga), 500);
        let win = ColumnWindow {
            i0: 0,
            i1: 3,
            j0: 0,
            j1: 10,
        };
        assert_eq!(voxelise_closed_meshes(&[&a], 1e-3, Some(win)).count(), 300);
        assert!(voxelise(&try_solid(&a, "a").unwrap(), 0.0).is_err());
    }
}
