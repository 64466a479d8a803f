//! How far apart a category's instances are: the symmetric Chamfer distance between their
//! surface clouds, over the pair's mean maximum diagonal (a size-free shape difference; the
//! pool issue's "variation within a category" figure).
//!
//! Chamfer distance here is the mean of the two directed mean nearest-neighbour distances
//! (metres), computed exactly (brute force) on farthest-point clouds of [`SPREAD_POINTS`]
//! points, each cloud centred at its bounding-box centre (the pool's objects already are).

use crate::error::ObjectsError;
use crate::pool::ObjectPool;
use odg_core::math::{Point3, Real};
use serde::{Deserialize, Serialize};

/// Points per instance cloud.
pub const SPREAD_POINTS: usize = 512;

/// One category's spread.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CategorySpread {
    /// Category name.
    pub category: String,
    /// Instances compared.
    pub instances: usize,
    /// Mean over all instance pairs of Chamfer / mean diagonal (dimensionless).
    pub mean_relative_chamfer: Real,
    /// The closest pair's Chamfer / mean diagonal: a near-copy shows here.
    pub min_relative_chamfer: Real,
    /// Mean Chamfer distance over all pairs, metres.
    pub mean_chamfer_m: Real,
}

/// Symmetric Chamfer distance between two clouds, metres (see the module doc).
pub fn chamfer_m(a: &[Point3], b: &[Point3]) -> Real {
    let directed = |from: &[Point3], to: &[Point3]| {
        from.iter()
            .map(|p| {
                to.iter()
                    .map(|q| (p - q).norm_squared())
                    .fold(Real::INFINITY, Real::min)
                    .sqrt()
            })
            .sum::<Real>()
            / from.len().max(1) as Real
    };
    0.5 * (directed(a, b) + directed(b, a))
}

/// The spread of category `name` over its instances (every instance is meshed: about a
/// second each).
pub fn category_spread(pool: &ObjectPool, name: &str) -> Result<CategorySpread, ObjectsError> {
    use rayon::prelude::*;
    let c = pool.category(name)?;
    let clouds: Vec<(Vec<Point3>, Real)> = c
        .instances
        .par_iter()
        .map(|i| {
            let a = pool.asset(&i.id)?;
            let pts = a
                .point_cloud(SPREAD_POINTS, 0)
                .points
                .into_iter()
                .map(Point3::from)
                .collect();
            Ok((pts, i.max_diagonal_m))
        })
        .collect::<Result<_, ObjectsError>>()?;
    let pairs: Vec<(usize, usize)> = (0..clouds.len())
        .flat_map(|i| (i + 1..clouds.len()).map(move |j| (i, j)))
        .collect();
    let values: Vec<(Real, Real)> = pairs
        .par_iter()
        .map(|&(i, j)| {
            let d = chamfer_m(&clouds[i].0, &clouds[j].0);
            (d, d / (0.5 * (clouds[i].1 + clouds[j].1)))
        })
        .collect();
    let n = values.len().max(1) as Real;
    Ok(CategorySpread {
        category: c.name.clone(),
        instances: clouds.len(),
        mean_relative_chamfer: values.iter().map(|v| v.1).sum::<Real>() / n,
        min_relative_chamfer: values.iter().map(|v| v.1).fold(Real::INFINITY, Real::min),
        mean_chamfer_m: values.iter().map(|v| v.0).sum::<Real>() / n,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chamfer_is_zero_for_a_copy_and_the_offset_for_a_shifted_point() {
        let a = vec![Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 0.0, 0.0)];
        assert_eq!(chamfer_m(&a, &a), 0.0);
        let b: Vec<Point3> = a
            .iter()
            .map(|p| p + nalgebra::Vector3::new(0.0, 0.1, 0.0))
            .collect();
        assert!((chamfer_m(&a, &b) - 0.1).abs() < 1e-12);
    }
}
