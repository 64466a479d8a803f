//! Nearest-point queries over a fixed cloud (an R-tree, `rstar`): used to carry per-point
//! labels (a labelled scan) onto a mesh's vertices. Queries far outside the cloud cost as
//! little as those on it.

use rstar::RTree;
use rstar::primitives::GeomWithData;

/// A cloud indexed for nearest-point queries. Units are the cloud's own.
#[derive(Clone, Debug)]
pub struct PointGrid {
    tree: RTree<GeomWithData<[f64; 3], u32>>,
}

impl PointGrid {
    /// Indexes `points` (finite coordinates; `None` for an empty cloud or a non-finite one).
    pub fn new(points: &[[f64; 3]]) -> Option<PointGrid> {
        if points.is_empty() || points.iter().any(|p| p.iter().any(|c| !c.is_finite())) {
            return None;
        }
        let items: Vec<GeomWithData<[f64; 3], u32>> = points
            .iter()
            .enumerate()
            .map(|(i, p)| GeomWithData::new(*p, i as u32))
            .collect();
        Some(PointGrid {
            tree: RTree::bulk_load(items),
        })
    }

    /// The index of the point nearest to `q` and its distance.
    pub fn nearest(&self, q: &[f64; 3]) -> (usize, f64) {
        match self.tree.nearest_neighbor(*q) {
            Some(p) => {
                let g = p.geom();
                let d =
                    ((g[0] - q[0]).powi(2) + (g[1] - q[1]).powi(2) + (g[2] - q[2]).powi(2)).sqrt();
                (p.data as usize, d)
            }
            // `new` refuses an empty cloud.
            None => (0, f64::INFINITY),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn nearest_matches_brute_force_inside_and_outside_the_cloud() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        // Points on a sphere of radius 0.1 m: a surface cloud, as a scan is.
        let points: Vec<[f64; 3]> = (0..2000)
            .map(|_| {
                let v: [f64; 3] = [
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                ];
                let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt().max(1e-9);
                [0.1 * v[0] / n, 0.1 * v[1] / n, 0.1 * v[2] / n]
            })
            .collect();
        let grid = PointGrid::new(&points).unwrap();
        for i in 0..500 {
            // Near the surface, and far outside the cloud (another frame: 1 m off).
            let far = if i % 5 == 0 { 1.0 } else { 0.0 };
            let q = [
                rng.random_range(-0.3..0.3) + far,
                rng.random_range(-0.3..0.3),
                rng.random_range(-0.3..0.3),
            ];
            let brute = points
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    let d = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2))
                        .sqrt();
                    (i, d)
                })
                .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
                .unwrap();
            let got = grid.nearest(&q);
            assert!(
                (got.1 - brute.1).abs() < 1e-12,
                "query {q:?}: {got:?} vs {brute:?}"
            );
            assert_eq!(got.0, brute.0, "query {q:?}");
        }
        assert!(PointGrid::new(&[]).is_none());
        assert!(PointGrid::new(&[[f64::NAN, 0.0, 0.0]]).is_none());
    }
}
