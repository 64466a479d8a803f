//! 2-D helpers: signed distance to a closed polygon and unsigned distance to an open polyline.
//! Points are `[u, v]` in metres (for revolved shapes `u` = radius, `v` = height).

use odg_core::math::Real;

/// Distance from `p` to segment `a`–`b`.
pub fn distance_point_segment(p: [Real; 2], a: [Real; 2], b: [Real; 2]) -> Real {
    squared_distance_point_segment(p, a, b).sqrt()
}

/// Squared distance from `p` to segment `a`–`b` (the arithmetic of
/// [`distance_point_segment`] without its square root).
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

/// Squared distance from `p` to the bounding box of segment `a`–`b`: a lower bound of the
/// squared distance to the segment.
fn squared_gap_to_segment_box(p: [Real; 2], a: [Real; 2], b: [Real; 2]) -> Real {
    let gap = |k: usize| (a[k].min(b[k]) - p[k]).max(p[k] - a[k].max(b[k])).max(0.0);
    let (gu, gv) = (gap(0), gap(1));
    gu * gu + gv * gv
}

/// Signed distance to the closed polygon `poly` (either winding; negative inside, by the
/// crossing rule). Segments whose bounding box is farther than the nearest segment so far are
/// not projected onto (the shoe's and the revolved profiles' hundreds of segments made this
/// two thirds of meshing); the result is the same as projecting onto every one.
pub fn signed_distance_polygon(p: [Real; 2], poly: &[[Real; 2]]) -> Real {
    let n = poly.len();
    let mut best2 = Real::INFINITY;
    let mut inside = false;
    for i in 0..n {
        let a = poly[i];
        let b = if i + 1 < n { poly[i + 1] } else { poly[0] };
        // The slack keeps a segment whose rounded distance ties the best within rounding.
        if squared_gap_to_segment_box(p, a, b) <= best2 * (1.0 + 1e-9) {
            best2 = best2.min(squared_distance_point_segment(p, a, b));
        }
        // Crossing test of a ray towards +u.
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let u_at = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < u_at {
                inside = !inside;
            }
        }
    }
    let d = best2.sqrt();
    if inside { -d } else { d }
}

/// Unsigned distance to the open polyline `line`.
pub fn distance_polyline(p: [Real; 2], line: &[[Real; 2]]) -> Real {
    let mut best2 = Real::INFINITY;
    for w in line.windows(2) {
        if squared_gap_to_segment_box(p, w[0], w[1]) <= best2 * (1.0 + 1e-9) {
            best2 = best2.min(squared_distance_point_segment(p, w[0], w[1]));
        }
    }
    best2.sqrt()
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

    /// The pruned loops give exactly what projecting onto every segment gives.
    #[test]
    fn pruned_distances_equal_the_brute_force_ones_bit_for_bit() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for _ in 0..50 {
            let n = rng.random_range(3..200);
            // A star-shaped polygon with a noisy radius.
            let poly: Vec<[Real; 2]> = (0..n)
                .map(|i| {
                    let a = std::f64::consts::TAU * i as Real / n as Real;
                    let r = 0.05 + 0.03 * rng.random::<Real>();
                    [r * a.cos(), r * a.sin()]
                })
                .collect();
            for _ in 0..200 {
                let p = [rng.random_range(-0.12..0.12), rng.random_range(-0.12..0.12)];
                let brute = poly
                    .iter()
                    .enumerate()
                    .map(|(i, &a)| distance_point_segment(p, a, poly[(i + 1) % n]))
                    .fold(Real::INFINITY, Real::min);
                let d = signed_distance_polygon(p, &poly);
                assert_eq!(d.abs().to_bits(), brute.to_bits(), "{p:?}");
                let line_brute = poly
                    .windows(2)
                    .map(|w| distance_point_segment(p, w[0], w[1]))
                    .fold(Real::INFINITY, Real::min);
                assert_eq!(distance_polyline(p, &poly).to_bits(), line_brute.to_bits());
            }
        }
    }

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

    #[test]
    fn polyline_distance_is_to_nearest_segment() {
        let l = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]];
        assert_relative_eq!(distance_polyline([0.5, 0.2], &l), 0.2, epsilon = 1e-12);
        assert_relative_eq!(distance_polyline([1.3, 0.5], &l), 0.3, epsilon = 1e-12);
    }
}
