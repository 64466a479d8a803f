//! What synthesis needs from an object: signed distance with its gradient and the closest
//! surface point, plus a uniform grid over object surface points for radius queries.
//!
//! [`SurfaceQuery`] is implemented by the `odg-geom` adapter for meshes and, here, by two exact
//! analytic solids ([`SphereSolid`], [`BoxSolid`]) used by tests and benchmarks of the energies.

use odg_core::math::{Point3, Vec3};

/// One signed-distance query result. Sign convention: positive outside, negative inside.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceSample {
    /// Signed distance to the surface, metres (positive outside).
    pub signed_distance_m: f64,
    /// ∇ of the signed distance at the query point (unit; points away from the solid).
    pub gradient: Vec3,
    /// The closest surface point, object frame.
    pub closest_point: Point3,
    /// Outward unit normal of the surface at `closest_point`.
    pub normal: Vec3,
    /// Index of the closest mesh face, where the solid is a mesh (for part labels).
    pub face: Option<u32>,
}

/// Signed distance queries against one object's solid (object frame, metres).
pub trait SurfaceQuery: Sync {
    /// The signed distance, its gradient and the closest point for `p`.
    fn query(&self, p: &Point3) -> SurfaceSample;
    /// Axis-aligned bounds of the solid `(min, max)`, if known: lets the energies skip
    /// queries for hand spheres that cannot touch it.
    fn bounds(&self) -> Option<(Point3, Point3)> {
        None
    }
}

/// Distance from `p` to the box `(lo, hi)` (0 inside).
pub fn distance_to_aabb(p: &Point3, (lo, hi): &(Point3, Point3)) -> f64 {
    let mut d2 = 0.0;
    for k in 0..3 {
        let e = (lo[k] - p[k]).max(0.0).max(p[k] - hi[k]);
        d2 += e * e;
    }
    d2.sqrt()
}

/// An exact solid sphere.
#[derive(Clone, Copy, Debug)]
pub struct SphereSolid {
    pub center: Point3,
    pub radius_m: f64,
}

impl SurfaceQuery for SphereSolid {
    fn query(&self, p: &Point3) -> SurfaceSample {
        let d = p - self.center;
        let r = d.norm();
        let n = if r > 1e-12 { d / r } else { Vec3::z() };
        SurfaceSample {
            signed_distance_m: r - self.radius_m,
            gradient: n,
            closest_point: self.center + n * self.radius_m,
            normal: n,
            face: None,
        }
    }
}

/// An exact solid axis-aligned box centred at the origin.
#[derive(Clone, Copy, Debug)]
pub struct BoxSolid {
    pub half_extents_m: Vec3,
}

impl SurfaceQuery for BoxSolid {
    fn query(&self, p: &Point3) -> SurfaceSample {
        let h = self.half_extents_m;
        let q = p.coords.abs() - h;
        let sign = p.coords.map(|c| if c < 0.0 { -1.0 } else { 1.0 });
        let outside = q.map(|c| c.max(0.0));
        let out_len = outside.norm();
        if out_len > 0.0 {
            let closest = Point3::from(p.coords.zip_zip_map(&-h, &h, |c, lo, hi| c.clamp(lo, hi)));
            let g = (p - closest) / out_len;
            // The face normal at the closest point: the axis of the largest outside component.
            let k = outside.imax();
            let mut n = Vec3::zeros();
            n[k] = sign[k];
            SurfaceSample {
                signed_distance_m: out_len,
                gradient: g,
                closest_point: closest,
                normal: n,
                face: None,
            }
        } else {
            let k = q.imax();
            let mut n = Vec3::zeros();
            n[k] = sign[k];
            let mut closest = *p;
            closest[k] = sign[k] * h[k];
            SurfaceSample {
                signed_distance_m: q[k],
                gradient: n,
                closest_point: closest,
                normal: n,
                face: None,
            }
        }
    }
}

/// A uniform grid over a fixed set of points, for "all points within r of c" queries.
#[derive(Clone, Debug)]
pub struct PointGrid {
    points: Vec<Point3>,
    origin: Point3,
    cell_m: f64,
    dims: [usize; 3],
    /// CSR layout: the points of cell `c` are `order[starts[c]..starts[c + 1]]`.
    starts: Vec<u32>,
    order: Vec<u32>,
}

impl PointGrid {
    /// Builds a grid with cubic cells of side `cell_m` (> 0) over `points`.
    pub fn new(points: Vec<Point3>, cell_m: f64) -> Self {
        assert!(
            cell_m > 0.0,
            "PointGrid cell size must be positive, got {cell_m}"
        );
        let mut lo = Point3::new(f64::INFINITY, f64::INFINITY, f64::INFINITY);
        let mut hi = -lo;
        for p in &points {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        if points.is_empty() {
            lo = Point3::origin();
            hi = Point3::origin();
        }
        let dims = [0, 1, 2].map(|k| (((hi[k] - lo[k]) / cell_m).floor() as usize + 1).max(1));
        let cell_of = |p: &Point3| {
            let i =
                [0, 1, 2].map(|k| (((p[k] - lo[k]) / cell_m).floor() as usize).min(dims[k] - 1));
            (i[2] * dims[1] + i[1]) * dims[0] + i[0]
        };
        let n_cells = dims[0] * dims[1] * dims[2];
        let mut counts = vec![0u32; n_cells + 1];
        for p in &points {
            counts[cell_of(p) + 1] += 1;
        }
        for c in 0..n_cells {
            counts[c + 1] += counts[c];
        }
        let starts = counts.clone();
        let mut fill = counts;
        let mut order = vec![0u32; points.len()];
        for (i, p) in points.iter().enumerate() {
            let c = cell_of(p);
            order[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        PointGrid {
            points,
            origin: lo,
            cell_m,
            dims,
            starts,
            order,
        }
    }

    /// The points the grid holds.
    pub fn points(&self) -> &[Point3] {
        &self.points
    }

    /// Calls `f(index, point)` for every point within `radius_m` of `center`.
    pub fn for_each_within(
        &self,
        center: &Point3,
        radius_m: f64,
        mut f: impl FnMut(usize, &Point3),
    ) {
        let r2 = radius_m * radius_m;
        let mut lo = [0usize; 3];
        let mut hi = [0usize; 3];
        for k in 0..3 {
            let a = ((center[k] - radius_m - self.origin[k]) / self.cell_m).floor();
            let b = ((center[k] + radius_m - self.origin[k]) / self.cell_m).floor();
            if b < 0.0 || a > (self.dims[k] - 1) as f64 {
                return;
            }
            lo[k] = a.max(0.0) as usize;
            hi[k] = (b as usize).min(self.dims[k] - 1);
        }
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                let row = (z * self.dims[1] + y) * self.dims[0];
                let (s, e) = (
                    self.starts[row + lo[0]] as usize,
                    self.starts[row + hi[0] + 1] as usize,
                );
                for &i in &self.order[s..e] {
                    let p = &self.points[i as usize];
                    if (p - center).norm_squared() <= r2 {
                        f(i as usize, p);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn fd_gradient(s: &impl SurfaceQuery, p: Point3) -> Vec3 {
        let h = 1e-7;
        Vec3::from_fn(|k, _| {
            let mut a = p;
            a[k] += h;
            let mut b = p;
            b[k] -= h;
            (s.query(&a).signed_distance_m - s.query(&b).signed_distance_m) / (2.0 * h)
        })
    }

    #[test]
    fn box_distance_gradient_and_closest_point_are_consistent() {
        let b = BoxSolid {
            half_extents_m: Vec3::new(0.03, 0.02, 0.05),
        };
        for p in [
            Point3::new(0.05, 0.01, 0.0),
            Point3::new(0.04, 0.03, 0.06),
            Point3::new(0.01, -0.015, 0.02),
            Point3::new(-0.02, 0.0, -0.049),
        ] {
            let s = b.query(&p);
            assert_relative_eq!(s.gradient, fd_gradient(&b, p), epsilon = 1e-6);
            assert_relative_eq!(
                (p - s.closest_point).norm(),
                s.signed_distance_m.abs(),
                epsilon = 1e-12
            );
            assert_relative_eq!(
                b.query(&s.closest_point).signed_distance_m,
                0.0,
                epsilon = 1e-12
            );
        }
        assert!(b.query(&Point3::origin()).signed_distance_m < 0.0);
    }

    #[test]
    fn sphere_distance_is_exact() {
        let s = SphereSolid {
            center: Point3::new(0.0, 0.0, 0.1),
            radius_m: 0.04,
        };
        let q = s.query(&Point3::new(0.0, 0.05, 0.1));
        assert_relative_eq!(q.signed_distance_m, 0.01, epsilon = 1e-12);
        assert_relative_eq!(q.gradient, Vec3::y(), epsilon = 1e-12);
    }

    #[test]
    fn grid_radius_query_matches_brute_force() {
        let points: Vec<Point3> = (0..500)
            .map(|i| {
                let t = i as f64 * 0.37;
                Point3::new(
                    0.05 * t.sin(),
                    0.04 * (1.3 * t).cos(),
                    0.03 * (0.7 * t).sin(),
                )
            })
            .collect();
        let grid = PointGrid::new(points.clone(), 0.01);
        for c in [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(0.05, -0.04, 0.02),
            Point3::new(0.3, 0.0, 0.0),
        ] {
            let mut got = Vec::new();
            grid.for_each_within(&c, 0.015, |i, _| got.push(i));
            got.sort();
            let want: Vec<usize> = (0..points.len())
                .filter(|&i| (points[i] - c).norm() <= 0.015)
                .collect();
            assert_eq!(got, want, "centre {c:?}");
        }
    }
}
