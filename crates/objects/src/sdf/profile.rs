//! 2-D helpers: signed distance to a closed polygon and unsigned distance to an open polyline.
//! Points are `[u, v]` in metres (for revolved shapes `u` = radius, `v` = height).

use odg_core::math::Real;

/// Distance from `p` to segment `a`–`b`.
pub fn distance_point_segment(p: [Real; 2], a: [Real; 2], b: [Real; 2]) -> Real {
    squared_distance_point_segment(p, a, b).sqrt()
}

/// Squared distance from `p` to segment `a`–`b` (the polygon loops take one root at the end).
fn squared_distance_point_segment(p: [Real; 2], a: [Real; 2], b: [Real; 2]) -> Real {
    let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
    let (wx, wy) = (p[0] - a[0], p[1] - a[1]);
    let len2 = ex * ex + ey * ey;
    let t = if len2 > 0.0 {
        ((wx * ex + wy * ey) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (dx, dy) = (wx - ex * t, wy - ey * t);
    dx * dx + dy * dy
}

/// Signed distance to the closed polygon `poly` (either winding; negative inside, by the
/// crossing rule).
pub fn signed_distance_polygon(p: [Real; 2], poly: &[[Real; 2]]) -> Real {
    let Some(&last) = poly.last() else {
        return Real::INFINITY;
    };
    let mut d2 = Real::INFINITY;
    let mut inside = false;
    // Segments (last, 0), (0, 1), ...: the minimum and the crossing parity do not depend on
    // the order, and no index wraps.
    let mut a = last;
    for &b in poly {
        d2 = d2.min(squared_distance_point_segment(p, a, b));
        // Crossing test of a ray towards +u.
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let u_at = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < u_at {
                inside = !inside;
            }
        }
        a = b;
    }
    let d = d2.sqrt();
    if inside { -d } else { d }
}

/// Unsigned distance to the open polyline `line`.
pub fn distance_polyline(p: [Real; 2], line: &[[Real; 2]]) -> Real {
    line.windows(2)
        .map(|w| squared_distance_point_segment(p, w[0], w[1]))
        .fold(Real::INFINITY, Real::min)
        .sqrt()
}

/// A closed (r, z) profile for a solid of revolution from a radius function sampled at
/// `samples + 1` heights between `z0` and `z1`: the axis points `(0, z0)` and `(0, z1)` close it.
pub fn revolve_profile(
    z0: Real,
    z1: Real,
    samples: usize,
    radius_at: impl Fn(Real) -> Real,
) -> Vec<[Real; 2]> {
    let mut out = Vec::with_capacity(samples + 3);
    out.push([0.0, z0]);
    for i in 0..=samples {
        let z = z0 + (z1 - z0) * i as Real / samples as Real;
        out.push([radius_at(z).max(0.0), z]);
    }
    out.push([0.0, z1]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn unit_square_signed_distance() {
        let sq = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert_relative_eq!(
            signed_distance_polygon([0.5, 0.5], &sq),
            -0.5,
            epsilon = 1e-12
        );
        assert_relative_eq!(
            signed_distance_polygon([2.0, 0.5], &sq),
            1.0,
            epsilon = 1e-12
        );
        assert_relative_eq!(
            signed_distance_polygon([0.5, 0.25], &sq),
            -0.25,
            epsilon = 1e-12
        );
    }

    /// The meshes (and the grasps synthesised on them) depend on these values bit for bit:
    /// the one-root loops must equal the per-segment-root form they replaced.
    #[test]
    fn one_root_loops_equal_the_per_segment_root_form_bitwise() {
        use rand::{Rng, SeedableRng};
        fn reference_polygon(p: [Real; 2], poly: &[[Real; 2]]) -> Real {
            let n = poly.len();
            let mut d = Real::INFINITY;
            let mut inside = false;
            for i in 0..n {
                let (a, b) = (poly[i], poly[(i + 1) % n]);
                d = d.min(distance_point_segment(p, a, b));
                if (a[1] > p[1]) != (b[1] > p[1]) {
                    let u_at = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
                    if p[0] < u_at {
                        inside = !inside;
                    }
                }
            }
            if inside { -d } else { d }
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for _ in 0..200 {
            let n = rng.random_range(3..40);
            let poly: Vec<[Real; 2]> = (0..n)
                .map(|k| {
                    let angle = k as Real / n as Real * std::f64::consts::TAU;
                    let r = rng.random_range(0.02..0.1);
                    [r * angle.cos(), r * angle.sin()]
                })
                .collect();
            for _ in 0..50 {
                let p = [rng.random_range(-0.15..0.15), rng.random_range(-0.15..0.15)];
                let (new, old) = (
                    signed_distance_polygon(p, &poly),
                    reference_polygon(p, &poly),
                );
                assert_eq!(new.to_bits(), old.to_bits(), "{p:?}");
                let line_old = poly
                    .windows(2)
                    .map(|w| distance_point_segment(p, w[0], w[1]))
                    .fold(Real::INFINITY, Real::min);
                assert_eq!(distance_polyline(p, &poly).to_bits(), line_old.to_bits());
            }
        }
    }

    #[test]
    fn polyline_distance_is_to_nearest_segment() {
        let l = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]];
        assert_relative_eq!(distance_polyline([0.5, 0.2], &l), 0.2, epsilon = 1e-12);
        assert_relative_eq!(distance_polyline([1.3, 0.5], &l), 0.3, epsilon = 1e-12);
    }
}
