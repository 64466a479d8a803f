//! Step 1: SDF samples per instance (DeepSDF's recipe: surface points perturbed by two
//! Gaussian scales, plus a few uniform points in the padded bounding box), with the exact
//! signed distance of the instance's procedural shape.

use crate::error::TransferError;
use odg_core::Mesh;
use odg_core::math::Point3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

/// How SDF samples are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SampleConfig {
    /// Samples per instance (default 6000).
    pub count: usize,
    /// Standard deviation of the near-surface perturbation, metres (default 0.002).
    pub near_sigma_m: f64,
    /// Standard deviation of the wider perturbation, metres (default 0.01).
    pub far_sigma_m: f64,
    /// Fraction drawn uniformly in the bounding box padded by `pad_m` (default 0.1).
    pub uniform_fraction: f64,
    /// Bounding-box padding for the uniform samples, metres (default 0.02).
    pub pad_m: f64,
}

impl Default for SampleConfig {
    fn default() -> Self {
        SampleConfig {
            count: 6000,
            near_sigma_m: 0.002,
            far_sigma_m: 0.01,
            uniform_fraction: 0.1,
            pad_m: 0.02,
        }
    }
}

/// SDF samples of one instance, object frame, metres.
#[derive(Clone, Debug, PartialEq)]
pub struct SdfSamples {
    /// Sample positions.
    pub points: Vec<Point3>,
    /// Exact signed distance at each point (negative inside), metres.
    pub signed_distance_m: Vec<f64>,
}

/// Draws SDF samples around `mesh` and evaluates `signed_distance` (the instance's exact SDF)
/// at them. Deterministic in `seed`.
pub fn sample_sdf(
    id: &str,
    mesh: &Mesh,
    signed_distance: &(dyn Fn(&Point3) -> f64 + Sync),
    config: &SampleConfig,
    seed: u64,
) -> Result<SdfSamples, TransferError> {
    if config.count == 0 || !(0.0..=1.0).contains(&config.uniform_fraction) {
        return Err(TransferError::BadConfig {
            field: "samples",
            value: format!(
                "count {} uniform_fraction {}",
                config.count, config.uniform_fraction
            ),
            expected: "count ≥ 1 and uniform_fraction in [0, 1]",
        });
    }
    let uniform = (config.count as f64 * config.uniform_fraction).round() as usize;
    let near = config.count - uniform;
    let surface = odg_geom::sample::sample_surface(mesh, near.max(1), seed).map_err(|e| {
        TransferError::Object {
            id: id.into(),
            reason: e.to_string(),
        }
    })?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5DF5_A3B1);
    let small = Normal::new(0.0, config.near_sigma_m).expect("sigma is positive");
    let large = Normal::new(0.0, config.far_sigma_m).expect("sigma is positive");
    let mut points = Vec::with_capacity(config.count);
    for (i, p) in surface.points.iter().take(near).enumerate() {
        let n = if i % 2 == 0 { &small } else { &large };
        points.push(Point3::new(
            p.x + n.sample(&mut rng),
            p.y + n.sample(&mut rng),
            p.z + n.sample(&mut rng),
        ));
    }
    let (lo, hi) = mesh_bounds(mesh);
    for _ in 0..uniform {
        let mut p = Point3::origin();
        for k in 0..3 {
            p[k] = rng.random_range((lo[k] - config.pad_m)..(hi[k] + config.pad_m));
        }
        points.push(p);
    }
    use rayon::prelude::*;
    let signed_distance_m = points.par_iter().map(signed_distance).collect();
    Ok(SdfSamples {
        points,
        signed_distance_m,
    })
}

/// Axis-aligned bounds of a mesh's vertices.
pub fn mesh_bounds(mesh: &Mesh) -> (Point3, Point3) {
    let mut lo = Point3::new(f64::INFINITY, f64::INFINITY, f64::INFINITY);
    let mut hi = Point3::new(f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
    for v in &mesh.vertices {
        for k in 0..3 {
            lo[k] = lo[k].min(v[k]);
            hi[k] = hi[k].max(v[k]);
        }
    }
    (lo, hi)
}
