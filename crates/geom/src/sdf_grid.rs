//! A precomputed signed-distance grid of a [`Solid`]: trilinear value and its analytic
//! gradient, for optimisers that query the same object millions of times.
//!
//! Nodes lie on the global voxel lattice of [`crate::voxel`] (node `(i, j, k)` at
//! `((i + ½)h, (j + ½)h, (k + ½)h)` metres), over the solid's bounding box grown by a margin
//! (the band) on every side. Each node holds the **exact** signed distance of the solid there
//! (negative inside): the unsigned distance from the BVH closest point and the sign from the
//! exact column winding number that [`crate::voxel::voxelise`] computes for a whole lattice at
//! once — the same inside rule as [`Solid::contains`], so grid and solid agree on the sign at
//! every node. Between nodes the value is the trilinear interpolant and the gradient is the
//! exact gradient of that interpolant (piecewise, continuous inside a cell), so finite
//! differences of [`SdfGrid::sample`] match its gradient.
//!
//! Error: zero at the nodes; between them the trilinear error of a distance field, small
//! on smooth parts (about `h²/(8R)` for a surface of radius `R`) and up to a fraction of `h` where
//! the field has a kink (along the medial axis inside, next to sharp edges). The tests measure it
//! against the exact solid. Outside the band [`SdfGrid::sample`] answers `None` and the
//! caller falls back to the exact query.

use crate::solid::Solid;
use crate::voxel::voxelise;
use odg_core::math::{Point3, Vec3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// How an [`SdfGrid`] is laid out.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SdfGridConfig {
    /// Node spacing, metres (default 0.002). Raised automatically (doubling) until the grid has
    /// at most `max_nodes` nodes.
    pub cell_m: f64,
    /// The band: how far the grid extends beyond the solid's bounding box on every side,
    /// metres (default 0.03).
    pub margin_m: f64,
    /// Largest number of nodes (default 2,000,000: 8 MB of `f32`).
    pub max_nodes: usize,
}

impl Default for SdfGridConfig {
    fn default() -> Self {
        SdfGridConfig {
            cell_m: 0.002,
            margin_m: 0.03,
            max_nodes: 2_000_000,
        }
    }
}

/// Why an [`SdfGrid`] cannot be built.
#[derive(Debug, thiserror::Error)]
pub enum SdfGridError {
    /// A config value is out of range. Fix: `cell_m` and `margin_m` finite with `cell_m > 0`,
    /// `margin_m ≥ 0`, and `max_nodes ≥ 8`.
    #[error(
        "invalid signed-distance grid config for {what}: {field} = {value}; expected {expected}"
    )]
    InvalidConfig {
        what: String,
        field: &'static str,
        value: String,
        expected: &'static str,
    },
}

/// Signed distances of one solid on a regular lattice (see the module docs).
#[derive(Clone, Debug)]
pub struct SdfGrid {
    /// Position of node (0, 0, 0), metres.
    origin: Point3,
    cell_m: f64,
    inv_cell: f64,
    dims: [usize; 3],
    /// Node values, x fastest: index `(z·ny + y)·nx + x`.
    values: Vec<f32>,
}

impl SdfGrid {
    /// Builds the grid of `solid` (all nodes in parallel; the result does not depend on the
    /// thread count).
    pub fn try_build(solid: &Solid, config: &SdfGridConfig) -> Result<Self, SdfGridError> {
        let bad = |field: &'static str, value: String, expected: &'static str| {
            Err(SdfGridError::InvalidConfig {
                what: solid.name().into(),
                field,
                value,
                expected,
            })
        };
        if !(config.cell_m.is_finite() && config.cell_m > 0.0) {
            return bad("cell_m", config.cell_m.to_string(), "a finite value > 0 m");
        }
        if !(config.margin_m.is_finite() && config.margin_m >= 0.0) {
            return bad(
                "margin_m",
                config.margin_m.to_string(),
                "a finite value ≥ 0 m",
            );
        }
        if config.max_nodes < 8 {
            return bad("max_nodes", config.max_nodes.to_string(), "at least 8");
        }
        let (lo, hi) = solid.aabb();
        let mut h = config.cell_m;
        let (first, dims) = loop {
            // Lattice indices covering [lo − margin, hi + margin], one node beyond each end.
            let first: [i64; 3] =
                [0, 1, 2].map(|k| ((lo[k] - config.margin_m) / h - 0.5).floor() as i64);
            let last: [i64; 3] =
                [0, 1, 2].map(|k| ((hi[k] + config.margin_m) / h - 0.5).ceil() as i64);
            let dims = [0, 1, 2].map(|k| (last[k] - first[k] + 1).max(2) as usize);
            if dims.iter().product::<usize>() <= config.max_nodes {
                break (first, dims);
            }
            h *= 2.0;
        };
        let occupancy = voxelise(solid, h).expect("the cell size was checked to be finite and > 0");
        let [nx, ny, nz] = dims;
        let values: Vec<f32> = (0..nx * ny * nz)
            .into_par_iter()
            .map(|n| {
                let (x, y, z) = (n % nx, (n / nx) % ny, n / (nx * ny));
                let (i, j, k) = (
                    first[0] + x as i64,
                    first[1] + y as i64,
                    first[2] + z as i64,
                );
                let d = solid.unsigned_distance_m(&occupancy.centre(i, j, k));
                (if occupancy.contains_index(i, j, k) {
                    -d
                } else {
                    d
                }) as f32
            })
            .collect();
        Ok(SdfGrid {
            origin: occupancy.centre(first[0], first[1], first[2]),
            cell_m: h,
            inv_cell: 1.0 / h,
            dims,
            values,
        })
    }

    /// Node spacing, metres.
    pub fn cell_m(&self) -> f64 {
        self.cell_m
    }

    /// Number of nodes along x, y, z.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// The box the grid covers `(min, max)`, metres (node positions at its corners).
    pub fn bounds(&self) -> (Point3, Point3) {
        let ext = Vec3::from_fn(|k, _| (self.dims[k] - 1) as f64 * self.cell_m);
        (self.origin, self.origin + ext)
    }

    /// Signed distance at node `(x, y, z)` (grid indices from 0), metres.
    pub fn node_value_m(&self, x: usize, y: usize, z: usize) -> f64 {
        self.values[(z * self.dims[1] + y) * self.dims[0] + x] as f64
    }

    /// Position of node `(x, y, z)`, metres.
    pub fn node_position(&self, x: usize, y: usize, z: usize) -> Point3 {
        self.origin + Vec3::new(x as f64, y as f64, z as f64) * self.cell_m
    }

    /// Trilinear signed distance (metres, negative inside) and its gradient at `p`, or `None`
    /// when `p` is outside [`SdfGrid::bounds`].
    #[inline]
    pub fn sample(&self, p: &Point3) -> Option<(f64, Vec3)> {
        let mut cell = [0usize; 3];
        let mut frac = [0.0f64; 3];
        for k in 0..3 {
            let f = (p[k] - self.origin[k]) * self.inv_cell;
            let top = (self.dims[k] - 1) as f64;
            // NaN fails both comparisons and lands here too.
            if !(f >= 0.0 && f <= top) {
                return None;
            }
            let c = (f as usize).min(self.dims[k] - 2);
            cell[k] = c;
            frac[k] = f - c as f64;
        }
        let [nx, ny, _] = self.dims;
        let base = (cell[2] * ny + cell[1]) * nx + cell[0];
        let v =
            |dx: usize, dy: usize, dz: usize| self.values[base + (dz * ny + dy) * nx + dx] as f64;
        let (c000, c100, c010, c110) = (v(0, 0, 0), v(1, 0, 0), v(0, 1, 0), v(1, 1, 0));
        let (c001, c101, c011, c111) = (v(0, 0, 1), v(1, 0, 1), v(0, 1, 1), v(1, 1, 1));
        let [fx, fy, fz] = frac;
        // Along x, then y, then z; the partial derivatives of the same polynomial.
        let c00 = c000 + fx * (c100 - c000);
        let c10 = c010 + fx * (c110 - c010);
        let c01 = c001 + fx * (c101 - c001);
        let c11 = c011 + fx * (c111 - c011);
        let c0 = c00 + fy * (c10 - c00);
        let c1 = c01 + fy * (c11 - c01);
        let value = c0 + fz * (c1 - c0);
        let dx0 = (c100 - c000) + fy * ((c110 - c010) - (c100 - c000));
        let dx1 = (c101 - c001) + fy * ((c111 - c011) - (c101 - c001));
        let dvdx = dx0 + fz * (dx1 - dx0);
        let dvdy = (c10 - c00) + fz * ((c11 - c01) - (c10 - c00));
        let dvdz = c1 - c0;
        Some((value, Vec3::new(dvdx, dvdy, dvdz) * self.inv_cell))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives::{box_mesh, icosphere};
    use crate::try_solid;

    fn probe_points(lo: Point3, hi: Point3, n: usize) -> Vec<Point3> {
        // A deterministic low-discrepancy spread (Weyl sequence) over the box.
        let a = [0.618_033_988_7, 0.754_877_666_2, 0.569_840_290_9];
        (0..n)
            .map(|i| {
                Point3::from(Vec3::from_fn(|k, _| {
                    let t = ((i as f64 + 1.0) * a[k]).fract();
                    lo[k] + t * (hi[k] - lo[k])
                }))
            })
            .collect()
    }

    #[test]
    fn nodes_hold_the_exact_signed_distance() {
        let solid = try_solid(&icosphere(0.04, 3), "sphere").unwrap();
        let grid = SdfGrid::try_build(&solid, &SdfGridConfig::default()).unwrap();
        let [nx, ny, nz] = grid.dims();
        for (x, y, z) in [
            (0, 0, 0),
            (nx / 2, ny / 2, nz / 2),
            (nx - 2, 3, nz / 3),
            (5, ny / 2, 7),
        ] {
            let p = grid.node_position(x, y, z);
            let exact = solid.signed_distance_m(&p);
            assert!(
                (grid.node_value_m(x, y, z) - exact).abs() < 1e-6,
                "node ({x}, {y}, {z}) at {p:?}: grid {} vs exact {exact}",
                grid.node_value_m(x, y, z)
            );
            let (v, _) = grid.sample(&p).unwrap();
            assert!((v - exact).abs() < 1e-6);
        }
    }

    #[test]
    fn sphere_grid_error_against_the_exact_solid_is_small() {
        // 4 cm sphere, 2 mm cells: trilinear error near the surface ~h²/(8R) = 0.0125 mm,
        // plus the icosphere's own faceting, which both sides share.
        let solid = try_solid(&icosphere(0.04, 4), "sphere").unwrap();
        let grid = SdfGrid::try_build(&solid, &SdfGridConfig::default()).unwrap();
        let (lo, hi) = grid.bounds();
        let mut max_near = 0.0f64;
        let mut max_all = 0.0f64;
        for p in probe_points(lo, hi, 4000) {
            let (v, g) = grid.sample(&p).unwrap();
            let q = solid.query(&p);
            let err = (v - q.signed_distance_m).abs();
            max_all = max_all.max(err);
            if q.signed_distance_m.abs() < 0.01 {
                max_near = max_near.max(err);
                // Near the surface the gradient is the outward normal to within a few degrees.
                assert!(
                    g.normalize().dot(&q.outward_normal) > 0.99,
                    "gradient {g:?} vs normal {:?} at {p:?}",
                    q.outward_normal
                );
            }
        }
        assert!(
            max_near < 1e-4,
            "max error within 1 cm of the surface {max_near} m"
        );
        // Inside near the centre the field has its kink: error up to a fraction of a cell.
        assert!(max_all < 1e-3, "max error anywhere {max_all} m");
    }

    #[test]
    fn box_grid_error_is_bounded_by_a_fraction_of_a_cell() {
        let solid = try_solid(
            &box_mesh(
                Point3::new(-0.03, -0.02, -0.05),
                Point3::new(0.03, 0.02, 0.05),
            ),
            "box",
        )
        .unwrap();
        let grid = SdfGrid::try_build(&solid, &SdfGridConfig::default()).unwrap();
        let (lo, hi) = grid.bounds();
        let mut max_err = 0.0f64;
        let mut signs_differ = 0;
        for p in probe_points(lo, hi, 4000) {
            let (v, _) = grid.sample(&p).unwrap();
            let exact = solid.signed_distance_m(&p);
            max_err = max_err.max((v - exact).abs());
            if exact.abs() > grid.cell_m() && v.signum() != exact.signum() {
                signs_differ += 1;
            }
        }
        assert_eq!(signs_differ, 0);
        // The box's field has kinks (inside along the medial planes, outside around edges and
        // corners): trilinear interpolation across one is off by up to half a cell.
        assert!(
            max_err < 0.5 * grid.cell_m(),
            "max error {max_err} m, cell {} m",
            grid.cell_m()
        );
    }

    #[test]
    fn gradient_is_the_derivative_of_the_value() {
        let solid = try_solid(&icosphere(0.03, 3), "sphere").unwrap();
        let grid = SdfGrid::try_build(&solid, &SdfGridConfig::default()).unwrap();
        let h = 1e-7;
        for p in probe_points(
            Point3::new(-0.04, -0.04, -0.04),
            Point3::new(0.04, 0.04, 0.04),
            50,
        ) {
            let (_, g) = grid.sample(&p).unwrap();
            let fd = Vec3::from_fn(|k, _| {
                let mut a = p;
                a[k] += h;
                let mut b = p;
                b[k] -= h;
                (grid.sample(&a).unwrap().0 - grid.sample(&b).unwrap().0) / (2.0 * h)
            });
            // Exact up to crossing a cell face within ±h (rare) and rounding.
            assert!(
                (g - fd).norm() < 1e-4 * g.norm().max(1.0),
                "at {p:?}: {g:?} vs {fd:?}"
            );
        }
    }

    #[test]
    fn outside_the_band_gives_none_and_the_node_cap_coarsens_the_cells() {
        let solid = try_solid(&icosphere(0.04, 2), "sphere").unwrap();
        let grid = SdfGrid::try_build(&solid, &SdfGridConfig::default()).unwrap();
        assert!(grid.sample(&Point3::new(0.2, 0.0, 0.0)).is_none());
        assert!(grid.sample(&Point3::new(f64::NAN, 0.0, 0.0)).is_none());
        let capped = SdfGrid::try_build(
            &solid,
            &SdfGridConfig {
                max_nodes: 10_000,
                ..Default::default()
            },
        )
        .unwrap();
        assert!(capped.dims().iter().product::<usize>() <= 10_000);
        assert!(capped.cell_m() > 0.002);
    }

    #[test]
    fn invalid_config_is_refused_by_field() {
        let solid = try_solid(&icosphere(0.04, 1), "sphere").unwrap();
        for (config, field) in [
            (
                SdfGridConfig {
                    cell_m: 0.0,
                    ..Default::default()
                },
                "cell_m",
            ),
            (
                SdfGridConfig {
                    margin_m: f64::NAN,
                    ..Default::default()
                },
                "margin_m",
            ),
            (
                SdfGridConfig {
                    max_nodes: 1,
                    ..Default::default()
                },
                "max_nodes",
            ),
        ] {
            let err = SdfGrid::try_build(&solid, &config).unwrap_err().to_string();
            assert!(err.contains(field) && err.contains("sphere"), "{err}");
        }
    }
}
