//! Penetration depth: the maximum distance by which hand points lie inside the object.
//!
//! As in OakInk's `penetration.py` and the paper's appendix: for every hand point inside the
//! object, its distance to the object surface; the metric is the largest (0 when no point is
//! inside). The hand is represented by the points the caller passes (dense surface samples
//! plus mesh vertices in the CLI), so the depth is exact for those points and a lower bound
//! for the continuous surface.

use crate::solid::Solid;
use odg_core::math::Point3;
use rayon::prelude::*;
use serde::Serialize;

/// Result of [`penetration_depth`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PenetrationDepth {
    /// Largest depth inside the object, metres (≥ 0).
    pub depth_m: f64,
    /// Index (into the given points) of the deepest point; `None` when no point is inside.
    pub deepest_point: Option<usize>,
    /// How many points are inside.
    pub points_inside: usize,
}

/// Penetration depth of `hand_points_in_object` (object frame, metres) into `object`.
/// Points outside the object's bounding box are skipped without a query. Parallel; the
/// result does not depend on the thread count (ties go to the lowest index).
pub fn penetration_depth(object: &Solid, hand_points_in_object: &[Point3]) -> PenetrationDepth {
    let (lo, hi) = object.aabb();
    let (depth, deepest, inside) = hand_points_in_object
        .par_iter()
        .enumerate()
        .filter(|(_, p)| (0..3).all(|k| p[k] >= lo[k] && p[k] <= hi[k]))
        .map(|(i, p)| {
            // Inside test first (cheap); the distance only for points inside.
            if object.contains(p) {
                (object.unsigned_distance_m(p), Some(i), 1usize)
            } else {
                (0.0, None, 0)
            }
        })
        .reduce(
            || (0.0, None, 0),
            |a, b| {
                let best = match (a.1, b.1) {
                    (None, _) => (b.0, b.1),
                    (_, None) => (a.0, a.1),
                    (Some(ia), Some(ib)) => {
                        if b.0 > a.0 || (b.0 == a.0 && ib < ia) {
                            (b.0, b.1)
                        } else {
                            (a.0, a.1)
                        }
                    }
                };
                (best.0, best.1, a.2 + b.2)
            },
        );
    PenetrationDepth {
        depth_m: depth,
        deepest_point: deepest,
        points_inside: inside,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives::box_mesh;
    use crate::solid::try_solid;
    use odg_core::math::Vec3;

    /// Points on a sphere: a Fibonacci lattice plus both poles.
    fn sphere_points(centre: Point3, r: f64, n: usize) -> Vec<Point3> {
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        let mut pts: Vec<Point3> = (0..n)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
                let rho = (1.0 - z * z).sqrt();
                let t = golden * i as f64;
                centre + Vec3::new(rho * t.cos(), rho * t.sin(), z) * r
            })
            .collect();
        pts.push(centre + Vec3::z() * r);
        pts.push(centre - Vec3::z() * r);
        pts
    }

    #[test]
    fn sphere_pushed_d_into_a_box_has_depth_d() {
        let object = try_solid(
            &box_mesh(Point3::new(-0.1, -0.1, -0.1), Point3::new(0.1, 0.1, 0.0)),
            "box",
        )
        .unwrap();
        let r = 0.02;
        for d in [0.0005, 0.003, 0.01, 0.025] {
            let pts = sphere_points(Point3::new(0.01, -0.02, r - d), r, 4000);
            let pd = penetration_depth(&object, &pts);
            assert!((pd.depth_m - d).abs() < 1e-12, "d = {d}: {pd:?}");
            assert_eq!(
                pd.deepest_point,
                Some(pts.len() - 1),
                "the south pole is deepest"
            );
            assert!(pd.points_inside > 0);
        }
        // Resting on the surface or above it: zero.
        let pd = penetration_depth(
            &object,
            &sphere_points(Point3::new(0.0, 0.0, r + 1e-4), r, 500),
        );
        assert_eq!(
            pd,
            PenetrationDepth {
                depth_m: 0.0,
                deepest_point: None,
                points_inside: 0
            }
        );
    }

    #[test]
    fn depth_is_distance_to_the_nearest_surface_not_the_entry_face() {
        // A point 3 mm inside a 10 mm thin slab from below is 3 mm deep even if the hand came
        // from above: the metric is geometric.
        let slab = try_solid(
            &box_mesh(Point3::new(-0.1, -0.1, 0.0), Point3::new(0.1, 0.1, 0.01)),
            "slab",
        )
        .unwrap();
        let pd = penetration_depth(
            &slab,
            &[Point3::new(0.0, 0.0, 0.003), Point3::new(0.0, 0.0, 0.02)],
        );
        assert!((pd.depth_m - 0.003).abs() < 1e-12);
        assert_eq!(pd.deepest_point, Some(0));
        assert_eq!(pd.points_inside, 1);
    }
}
