//! Rigid alignment of two point clouds of similar objects: the rotation and translation that
//! bring a `source` cloud (a training object in the pool's canonical frame) onto a `target`
//! cloud (the user's object, in whatever frame it came), so that grasps made on the one can be
//! carried to the other.
//!
//! Principal axes give the starts, point-to-point ICP refines each, and the start whose result
//! has the smallest symmetric Chamfer distance wins. Principal axes alone are ambiguous up to
//! the 24 rotations of the cube group (a sign or an order of axes whose spreads are alike, as on
//! a can or a ball), so every one of the 24 is a start. Rigid only: sizes are the user's (units
//! are converted before, at import).
//!
//! Units: metres. Frames: `target_from_source` maps source-frame points into the target frame.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use odg_core::math::{Iso3, Mat3, Point3, Real, Vec3, iso_from_parts};

/// Settings of [`align_rigid`].
#[derive(Clone, Debug, PartialEq)]
pub struct AlignConfig {
    /// ICP iterations per start (each: nearest neighbours, then the best rigid fit).
    pub iterations: usize,
    /// Stop a start early once the mean matched distance changes by less than this (m).
    pub tolerance_m: Real,
}

impl Default for AlignConfig {
    fn default() -> Self {
        AlignConfig {
            iterations: 30,
            tolerance_m: 1e-6,
        }
    }
}

/// The result of [`align_rigid`].
#[derive(Clone, Debug, PartialEq)]
pub struct Alignment {
    /// Maps source points into the target frame.
    pub target_from_source: Iso3,
    /// Symmetric Chamfer distance (mean of the two directed mean nearest distances, m) after
    /// alignment.
    pub chamfer_m: Real,
}

/// The 24 proper rotations that permute and flip the coordinate axes.
pub fn cube_rotations() -> Vec<Mat3> {
    let mut out = Vec::with_capacity(24);
    let perms = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];
    for p in perms {
        for signs in 0..8u8 {
            let mut m = Mat3::zeros();
            for (row, &col) in p.iter().enumerate() {
                m[(row, col)] = if signs >> row & 1 == 1 { -1.0 } else { 1.0 };
            }
            if m.determinant() > 0.0 {
                out.push(m);
            }
        }
    }
    out
}

fn centroid(points: &[Point3]) -> Vec3 {
    points.iter().map(|p| p.coords).sum::<Vec3>() / points.len() as Real
}

/// Principal axes as the columns of a rotation (largest spread first, determinant +1).
fn principal_axes(points: &[Point3], centre: &Vec3) -> Mat3 {
    let mut cov = Matrix3::<Real>::zeros();
    for p in points {
        let d = p.coords - centre;
        cov += d * d.transpose();
    }
    let eigen = SymmetricEigen::new(cov / points.len() as Real);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eigen.eigenvalues[b].total_cmp(&eigen.eigenvalues[a]));
    let mut axes = Mat3::from_columns(&[
        eigen.eigenvectors.column(order[0]).into_owned(),
        eigen.eigenvectors.column(order[1]).into_owned(),
        eigen.eigenvectors.column(order[2]).into_owned(),
    ]);
    if axes.determinant() < 0.0 {
        let flipped = -axes.column(2);
        axes.set_column(2, &flipped);
    }
    axes
}

fn nearest_index(p: &Vec3, to: &[Vec3]) -> (usize, Real) {
    let mut best = (0, Real::INFINITY);
    for (i, q) in to.iter().enumerate() {
        let d = (p - q).norm_squared();
        if d < best.1 {
            best = (i, d);
        }
    }
    best
}

/// The rotation and translation minimising the squared distances of matched pairs (Kabsch).
fn best_fit(from: &[Vec3], to: &[Vec3]) -> (Mat3, Vec3) {
    let cf = from.iter().sum::<Vec3>() / from.len() as Real;
    let ct = to.iter().sum::<Vec3>() / to.len() as Real;
    let mut h = Mat3::zeros();
    for (a, b) in from.iter().zip(to) {
        h += (a - cf) * (b - ct).transpose();
    }
    let svd = h.svd(true, true);
    let (u, v_t) = (svd.u.expect("u computed"), svd.v_t.expect("v_t computed"));
    let mut d = Mat3::identity();
    if (v_t.transpose() * u.transpose()).determinant() < 0.0 {
        d[(2, 2)] = -1.0;
    }
    let r = v_t.transpose() * d * u.transpose();
    (r, ct - r * cf)
}

fn directed_mean(from: &[Vec3], to: &[Vec3]) -> Real {
    from.iter()
        .map(|p| nearest_index(p, to).1.sqrt())
        .sum::<Real>()
        / from.len() as Real
}

/// Aligns `source` onto `target` (see the module docs). None when either cloud is empty or
/// has a non-finite coordinate.
pub fn align_rigid(
    source: &[Point3],
    target: &[Point3],
    config: &AlignConfig,
) -> Option<Alignment> {
    let finite =
        |c: &[Point3]| !c.is_empty() && c.iter().all(|p| p.coords.iter().all(|v| v.is_finite()));
    if !finite(source) || !finite(target) {
        return None;
    }
    let (cs, ct) = (centroid(source), centroid(target));
    let (axes_s, axes_t) = (principal_axes(source, &cs), principal_axes(target, &ct));
    let target_v: Vec<Vec3> = target.iter().map(|p| p.coords).collect();
    use rayon::prelude::*;
    let results: Vec<(Mat3, Vec3, Real)> = cube_rotations()
        .par_iter()
        .map(|g| {
            let mut r = axes_t * g * axes_s.transpose();
            let mut t = ct - r * cs;
            let mut previous = Real::INFINITY;
            for _ in 0..config.iterations {
                let moved: Vec<Vec3> = source.iter().map(|p| r * p.coords + t).collect();
                let (mut matched, mut total) = (Vec::with_capacity(moved.len()), 0.0);
                for m in &moved {
                    let (i, d) = nearest_index(m, &target_v);
                    matched.push(target_v[i]);
                    total += d.sqrt();
                }
                let mean = total / moved.len() as Real;
                let (dr, dt) = best_fit(&moved, &matched);
                r = dr * r;
                t = dr * t + dt;
                if (previous - mean).abs() < config.tolerance_m {
                    break;
                }
                previous = mean;
            }
            let moved: Vec<Vec3> = source.iter().map(|p| r * p.coords + t).collect();
            let chamfer =
                0.5 * (directed_mean(&moved, &target_v) + directed_mean(&target_v, &moved));
            (r, t, chamfer)
        })
        .collect();
    // The smallest distance; ties go to the earlier start (deterministic).
    let best = results
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.2.total_cmp(&b.1.2).then(a.0.cmp(&b.0)))
        .map(|(_, r)| r)?;
    Some(Alignment {
        target_from_source: iso_from_parts(best.1, best.0),
        chamfer_m: best.2,
    })
}

/// The cloud's bounding-box extents along its principal axes (m, largest spread first): a
/// rotation-invariant size and proportion signature, comparable with a canonical-frame box
/// where the canonical axes are the principal ones (as on most pool objects).
pub fn principal_extents_m(points: &[Point3]) -> [Real; 3] {
    if points.is_empty() {
        return [0.0; 3];
    }
    let c = centroid(points);
    let axes = principal_axes(points, &c);
    let mut out = [0.0; 3];
    for (k, o) in out.iter_mut().enumerate() {
        let axis: Vector3<Real> = axes.column(k).into_owned();
        let (lo, hi) = points
            .iter()
            .fold((Real::INFINITY, -Real::INFINITY), |(lo, hi), p| {
                let x = (p.coords - c).dot(&axis);
                (lo.min(x), hi.max(x))
            });
        *o = hi - lo;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use odg_core::math::UnitQuat;

    /// An L-shaped cloud: no symmetry, so the alignment is unique.
    fn l_shape() -> Vec<Point3> {
        let mut out = Vec::new();
        for i in 0..40 {
            let s = i as Real / 39.0;
            out.push(Point3::new(0.12 * s, 0.0, 0.0));
            out.push(Point3::new(0.0, 0.06 * s, 0.0));
            out.push(Point3::new(0.12 * s, 0.0, 0.02));
            out.push(Point3::new(0.03 * s, 0.03 * s, 0.01));
        }
        out
    }

    #[test]
    fn there_are_24_distinct_proper_axis_rotations() {
        let r = cube_rotations();
        assert_eq!(r.len(), 24);
        for (i, a) in r.iter().enumerate() {
            assert!((a.determinant() - 1.0).abs() < 1e-12);
            assert!((a * a.transpose() - Mat3::identity()).norm() < 1e-12);
            for b in &r[..i] {
                assert!((a - b).norm() > 0.5, "a duplicate rotation");
            }
        }
    }

    #[test]
    fn a_rotated_and_moved_cloud_is_recovered() {
        let source = l_shape();
        for (k, (roll, pitch, yaw)) in [(0.3, -1.2, 2.5), (2.9, 0.4, -0.7), (-1.6, 1.1, 0.2)]
            .into_iter()
            .enumerate()
        {
            let truth = Iso3::from_parts(
                Vec3::new(0.5, -0.2 * k as Real, 0.1).into(),
                UnitQuat::from_euler_angles(roll, pitch, yaw),
            );
            let target: Vec<Point3> = source.iter().map(|p| truth * p).collect();
            let a = align_rigid(&source, &target, &AlignConfig::default()).unwrap();
            assert!(a.chamfer_m < 1e-6, "start {k}: chamfer {}", a.chamfer_m);
            for p in &source {
                assert!(
                    (a.target_from_source * p - truth * p).norm() < 1e-5,
                    "start {k}: a point lands {} m off",
                    (a.target_from_source * p - truth * p).norm()
                );
            }
        }
    }

    #[test]
    fn empty_or_non_finite_clouds_are_refused() {
        let c = l_shape();
        assert!(align_rigid(&[], &c, &AlignConfig::default()).is_none());
        let mut bad = c.clone();
        bad[3].x = Real::NAN;
        assert!(align_rigid(&c, &bad, &AlignConfig::default()).is_none());
    }

    #[test]
    fn extents_do_not_change_under_rotation() {
        let c = l_shape();
        let q = UnitQuat::from_euler_angles(0.7, 0.2, -2.0);
        let rotated: Vec<Point3> = c.iter().map(|p| q * p).collect();
        let (a, b) = (principal_extents_m(&c), principal_extents_m(&rotated));
        for k in 0..3 {
            assert!((a[k] - b[k]).abs() < 1e-9, "{a:?} vs {b:?}");
        }
        // The L's long arm (12 cm) is its first axis.
        assert!(a[0] > 0.11 && a[0] < 0.14, "{a:?}");
    }
}
