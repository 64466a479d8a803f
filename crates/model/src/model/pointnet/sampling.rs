//! Farthest point sampling, ball query and three-nearest-neighbour interpolation weights, in
//! plain Rust on host copies of the coordinates. All are deterministic: FPS starts at point 0
//! and breaks ties by the lowest index; ball query takes neighbours in index order.
//! Coordinates are metres; only indices and weights leave this module (gathers run in burn).

/// Indices of `num_samples` points chosen by farthest point sampling, starting from point 0.
///
/// # Panics
/// If `num_samples > points.len()` or `points` is empty (callers check input sizes first).
pub fn farthest_point_sample(points: &[[f32; 3]], num_samples: usize) -> Vec<usize> {
    assert!(
        !points.is_empty() && num_samples <= points.len(),
        "farthest_point_sample: asked for {num_samples} of {} points",
        points.len()
    );
    let mut chosen = Vec::with_capacity(num_samples);
    let mut min_dist_sq = vec![f32::INFINITY; points.len()];
    let mut current = 0usize;
    for _ in 0..num_samples {
        chosen.push(current);
        let c = points[current];
        let mut best = (0usize, -1.0f32);
        for (i, p) in points.iter().enumerate() {
            let d = dist_sq(p, &c);
            if d < min_dist_sq[i] {
                min_dist_sq[i] = d;
            }
            if min_dist_sq[i] > best.1 {
                best = (i, min_dist_sq[i]);
            }
        }
        current = best.0;
    }
    chosen
}

/// For each centre, the indices of the first `num_neighbours` points (in index order) within
/// `radius_m`; rows with fewer are padded with their first neighbour. Returns
/// `centres.len() * num_neighbours` indices, row-major. A centre that is itself one of `points`
/// always has at least itself; a centre with no point in range gets its nearest point.
pub fn ball_query(
    points: &[[f32; 3]],
    centres: &[[f32; 3]],
    radius_m: f32,
    num_neighbours: usize,
) -> Vec<usize> {
    let r_sq = radius_m * radius_m;
    let mut out = Vec::with_capacity(centres.len() * num_neighbours);
    for c in centres {
        let start = out.len();
        for (i, p) in points.iter().enumerate() {
            if dist_sq(p, c) < r_sq {
                out.push(i);
                if out.len() - start == num_neighbours {
                    break;
                }
            }
        }
        if out.len() == start {
            out.push(nearest(points, c));
        }
        let first = out[start];
        while out.len() - start < num_neighbours {
            out.push(first);
        }
    }
    out
}

/// For each target, its three nearest sources and inverse-distance weights (summing to 1).
/// With fewer than three sources the nearest ones repeat. Returns (indices, weights), each
/// `targets.len() * 3`, row-major.
pub fn three_nearest(sources: &[[f32; 3]], targets: &[[f32; 3]]) -> (Vec<usize>, Vec<f32>) {
    let mut indices = Vec::with_capacity(targets.len() * 3);
    let mut weights = Vec::with_capacity(targets.len() * 3);
    for t in targets {
        let mut best = [(usize::MAX, f32::INFINITY); 3];
        for (i, s) in sources.iter().enumerate() {
            let d = dist_sq(s, t);
            if d < best[2].1 {
                best[2] = (i, d);
                if best[2].1 < best[1].1 {
                    best.swap(1, 2);
                }
                if best[1].1 < best[0].1 {
                    best.swap(0, 1);
                }
            }
        }
        for k in 1..3 {
            if best[k].0 == usize::MAX {
                best[k] = best[k - 1];
            }
        }
        let recip: Vec<f32> = best.iter().map(|(_, d)| 1.0 / (d.sqrt() + 1e-8)).collect();
        let total: f32 = recip.iter().sum();
        for k in 0..3 {
            indices.push(best[k].0);
            weights.push(recip[k] / total);
        }
    }
    (indices, weights)
}

fn nearest(points: &[[f32; 3]], c: &[f32; 3]) -> usize {
    let mut best = (0, f32::INFINITY);
    for (i, p) in points.iter().enumerate() {
        let d = dist_sq(p, c);
        if d < best.1 {
            best = (i, d);
        }
    }
    best.0
}

fn dist_sq(a: &[f32; 3], b: &[f32; 3]) -> f32 {
    let (x, y, z) = (a[0] - b[0], a[1] - b[1], a[2] - b[2]);
    x * x + y * y + z * z
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fps_picks_the_extremes_of_a_line_first() {
        let pts: Vec<[f32; 3]> = (0..11).map(|i| [i as f32 * 0.1, 0.0, 0.0]).collect();
        let idx = farthest_point_sample(&pts, 3);
        assert_eq!(idx, vec![0, 10, 5]);
    }

    #[test]
    fn ball_query_keeps_only_points_in_radius_and_pads_with_the_first() {
        let pts = [
            [0.0, 0.0, 0.0],
            [0.05, 0.0, 0.0],
            [0.5, 0.0, 0.0],
            [0.0, 0.08, 0.0],
        ];
        let idx = ball_query(&pts, &[[0.0, 0.0, 0.0]], 0.1, 5);
        assert_eq!(idx, vec![0, 1, 3, 0, 0]);
        let idx = ball_query(&pts, &[[0.5, 0.0, 0.0]], 0.1, 2);
        assert_eq!(idx, vec![2, 2]);
    }

    #[test]
    fn three_nearest_weights_sum_to_one_and_favour_the_closest() {
        let src = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 2.0, 0.0],
            [5.0, 5.0, 5.0],
        ];
        let (idx, w) = three_nearest(&src, &[[0.1, 0.0, 0.0]]);
        assert_eq!(idx, vec![0, 1, 2]);
        assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-6);
        assert!(w[0] > w[1] && w[1] > w[2]);
        // On a source point, (almost) all weight goes to it.
        let (idx, w) = three_nearest(&src, &[[1.0, 0.0, 0.0]]);
        assert_eq!(idx[0], 1);
        assert!(w[0] > 0.999, "{w:?}");
    }
}
