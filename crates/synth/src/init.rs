//! Initial hand poses on the object's inflated convex hull (DexGraspNet / BODex style).
//!
//! For each candidate: a point `p` on the hull (faces drawn by area), the palm centre placed
//! `standoff` metres out along the hull's outward normal `n`, the palm normal pointing along
//! `−n` jittered uniformly within a cone, a uniform random roll about it, and joint angles from
//! a normal truncated to the limits around a slightly flexed mean.

use crate::error::SynthError;
use crate::kinematics::HandGeometry;
use odg_core::math::{Mat3, Point3, Vec3};
use odg_core::{GraspAction, NUM_FINGER_JOINTS};
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// Settings of the initial poses.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InitConfig {
    /// Palm-centre distance out from the convex hull, range in metres (default 0.01–0.04).
    pub standoff_m: [f64; 2],
    /// Half-angle of the cone the palm normal is jittered in, degrees (default 30, DexGraspNet's).
    pub cone_half_angle_deg: f64,
    /// Mean joint angle as a fraction of each joint's range above its lower limit, clamped so
    /// that the mean stays within [lower, upper] (default 0.15: fingers slightly flexed).
    pub joint_mean_fraction: f64,
    /// Standard deviation of the joint angles as a fraction of the range (default 0.1, DexGraspNet's).
    pub joint_sigma_fraction: f64,
}

impl Default for InitConfig {
    fn default() -> Self {
        InitConfig {
            standoff_m: [0.01, 0.04],
            cone_half_angle_deg: 30.0,
            joint_mean_fraction: 0.15,
            joint_sigma_fraction: 0.1,
        }
    }
}

/// An object's convex hull with per-face outward normals and cumulative areas.
#[derive(Clone, Debug)]
pub struct Hull {
    vertices: Vec<Point3>,
    faces: Vec<[u32; 3]>,
    normals: Vec<Vec3>,
    cumulative_area: Vec<f64>,
    /// Hull centroid (mean of vertices), object frame.
    pub centroid: Point3,
}

impl Hull {
    /// The convex hull of `points` (object frame). Fails for fewer than 4 points in general
    /// position (flat or degenerate inputs), naming `object`.
    pub fn try_from_points(points: &[Point3], object: &str) -> Result<Self, SynthError> {
        let bad = |reason: String| SynthError::BadObject {
            object: object.into(),
            reason,
        };
        let input: Vec<parry3d_f64::math::Vector3> = points
            .iter()
            .map(|p| parry3d_f64::math::Vector3::new(p.x, p.y, p.z))
            .collect();
        let (v, faces) = parry3d_f64::transformation::try_convex_hull(&input)
            .map_err(|e| bad(format!("convex hull failed: {e:?}")))?;
        let vertices: Vec<Point3> = v.iter().map(|p| Point3::new(p.x, p.y, p.z)).collect();
        if faces.len() < 4 {
            return Err(bad(format!(
                "convex hull has {} faces; the object is flat or degenerate",
                faces.len()
            )));
        }
        let centroid =
            Point3::from(vertices.iter().map(|p| p.coords).sum::<Vec3>() / vertices.len() as f64);
        let mut normals = Vec::with_capacity(faces.len());
        let mut cumulative_area = Vec::with_capacity(faces.len());
        let mut total = 0.0;
        for f in &faces {
            let [a, b, c] = f.map(|i| vertices[i as usize]);
            let cross = (b - a).cross(&(c - a));
            let area = 0.5 * cross.norm();
            let mut n = if area > 0.0 {
                cross.normalize()
            } else {
                Vec3::z()
            };
            // Orient outwards regardless of the hull routine's winding.
            if n.dot(&(Point3::from((a.coords + b.coords + c.coords) / 3.0) - centroid)) < 0.0 {
                n = -n;
            }
            total += area;
            normals.push(n);
            cumulative_area.push(total);
        }
        if !(total > 0.0) {
            return Err(bad("convex hull has zero area".into()));
        }
        let hull = Hull {
            vertices,
            faces,
            normals,
            cumulative_area,
            centroid,
        };
        if hull.min_width_m() < 1e-4 {
            return Err(bad(format!(
                "the object is flat (hull width {:.2e} m)",
                hull.min_width_m()
            )));
        }
        Ok(hull)
    }

    /// The hull's width along the face normal where it is narrowest, metres (an upper bound on
    /// the exact minimum width, which may also occur along an edge–edge direction).
    pub fn min_width_m(&self) -> f64 {
        self.normals
            .iter()
            .map(|n| {
                let (lo, hi) =
                    self.vertices
                        .iter()
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                            let d = n.dot(&v.coords);
                            (lo.min(d), hi.max(d))
                        });
                hi - lo
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// The hull's largest extent over its vertices, metres.
    pub fn diameter_m(&self) -> f64 {
        let mut d: f64 = 0.0;
        for a in &self.vertices {
            for b in &self.vertices {
                d = d.max((a - b).norm());
            }
        }
        d
    }

    /// Total hull area, m².
    pub fn area_m2(&self) -> f64 {
        *self
            .cumulative_area
            .last()
            .expect("hull has faces (checked at construction)")
    }

    /// A uniform random point on the hull and the outward normal of its face.
    pub fn sample(&self, rng: &mut impl Rng) -> (Point3, Vec3) {
        let u = rng.random::<f64>() * self.area_m2();
        let f = self
            .cumulative_area
            .partition_point(|&c| c < u)
            .min(self.faces.len() - 1);
        let [a, b, c] = self.faces[f].map(|i| self.vertices[i as usize]);
        let (mut r1, mut r2) = (rng.random::<f64>(), rng.random::<f64>());
        if r1 + r2 > 1.0 {
            r1 = 1.0 - r1;
            r2 = 1.0 - r2;
        }
        (a + (b - a) * r1 + (c - a) * r2, self.normals[f])
    }
}

/// A unit vector orthogonal to `v`.
pub(crate) fn any_orthogonal(v: &Vec3) -> Vec3 {
    let helper = if v.x.abs() < 0.9 {
        Vec3::x()
    } else {
        Vec3::y()
    };
    v.cross(&helper).normalize()
}

/// A direction within `half_angle_rad` of `axis`, uniform on the spherical cap.
fn jitter_in_cone(axis: &Vec3, half_angle_rad: f64, rng: &mut impl Rng) -> Vec3 {
    let cos_max = half_angle_rad.cos();
    let cos_t = 1.0 - rng.random::<f64>() * (1.0 - cos_max);
    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    let phi = rng.random::<f64>() * std::f64::consts::TAU;
    let u = any_orthogonal(axis);
    let w = axis.cross(&u);
    (axis * cos_t + (u * phi.cos() + w * phi.sin()) * sin_t).normalize()
}

/// The rotation `object_from_root` taking the palm's normal to `palm_normal_in_object` and its
/// finger direction to `finger_in_object` (which must be orthogonal to it).
pub fn root_rotation_for_palm(
    geom: &HandGeometry,
    palm_normal_in_object: &Vec3,
    finger_in_object: &Vec3,
) -> Mat3 {
    let n_r = geom.palm.normal_in_root.normalize();
    let f_r = (geom.palm.finger_direction_in_root
        - n_r * n_r.dot(&geom.palm.finger_direction_in_root))
    .normalize();
    let root_basis = Mat3::from_columns(&[n_r, f_r, n_r.cross(&f_r)]);
    let obj_basis = Mat3::from_columns(&[
        *palm_normal_in_object,
        *finger_in_object,
        palm_normal_in_object.cross(finger_in_object),
    ]);
    obj_basis * root_basis.transpose()
}

/// One initial action on the hull.
pub fn sample_initial_action(
    geom: &HandGeometry,
    hull: &Hull,
    config: &InitConfig,
    rng: &mut impl Rng,
) -> GraspAction {
    let (p, n) = hull.sample(rng);
    let standoff =
        config.standoff_m[0] + rng.random::<f64>() * (config.standoff_m[1] - config.standoff_m[0]);
    let palm_center = p + n * standoff;
    let palm_normal = jitter_in_cone(&-n, config.cone_half_angle_deg.to_radians(), rng);
    let u = any_orthogonal(&palm_normal);
    let w = palm_normal.cross(&u);
    let roll = rng.random::<f64>() * std::f64::consts::TAU;
    let finger = u * roll.cos() + w * roll.sin();
    let r = root_rotation_for_palm(geom, &palm_normal, &finger);
    let t = palm_center.coords - r * geom.palm.center_in_root.coords;
    let mut joints = [0.0; NUM_FINGER_JOINTS];
    for (j, q) in joints.iter_mut().enumerate() {
        let [lo, hi] = geom.joint_limits_rad[j];
        let range = hi - lo;
        let mean = lo + config.joint_mean_fraction * range;
        let sigma = config.joint_sigma_fraction * range;
        // Truncated normal by rejection (falls back to the mean after 32 tries).
        *q = mean;
        for _ in 0..32 {
            let z: f64 = StandardNormal.sample(rng);
            let v = mean + sigma * z;
            if (lo..=hi).contains(&v) {
                *q = v;
                break;
            }
        }
    }
    GraspAction::from_pose(&odg_core::math::iso_from_parts(t, r), joints)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_hand::TestHand;
    use approx::assert_relative_eq;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn cube_points() -> Vec<Point3> {
        let mut pts = Vec::new();
        for x in [-0.04, 0.04] {
            for y in [-0.03, 0.03] {
                for z in [-0.05, 0.05] {
                    pts.push(Point3::new(x, y, z));
                }
            }
        }
        pts.push(Point3::origin());
        pts
    }

    #[test]
    fn hull_of_a_box_has_its_area_and_outward_normals() {
        let hull = Hull::try_from_points(&cube_points(), "box").unwrap();
        let area = 2.0 * (0.08 * 0.06 + 0.08 * 0.1 + 0.06 * 0.1);
        assert_relative_eq!(hull.area_m2(), area, epsilon = 1e-12);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for _ in 0..50 {
            let (p, n) = hull.sample(&mut rng);
            assert!(
                p.x.abs() <= 0.04 + 1e-12 && p.y.abs() <= 0.03 + 1e-12 && p.z.abs() <= 0.05 + 1e-12
            );
            assert!(
                n.dot(&p.coords) > 0.0,
                "normal {n:?} at {p:?} points inwards"
            );
        }
    }

    #[test]
    fn flat_input_is_rejected_with_the_object_named() {
        let flat: Vec<Point3> = (0..20)
            .map(|i| Point3::new(i as f64 * 0.01, (i % 3) as f64 * 0.01, 0.0))
            .collect();
        let e = Hull::try_from_points(&flat, "plate/001")
            .unwrap_err()
            .to_string();
        assert!(e.contains("plate/001") && e.contains("flat"), "{e}");
        let hull = Hull::try_from_points(&cube_points(), "box").unwrap();
        assert_relative_eq!(hull.min_width_m(), 0.06, epsilon = 1e-12);
        assert_relative_eq!(
            hull.diameter_m(),
            (0.08f64.powi(2) + 0.06f64.powi(2) + 0.1f64.powi(2)).sqrt(),
            epsilon = 1e-12
        );
    }

    #[test]
    fn initial_palm_faces_the_object_within_the_cone_and_is_seeded() {
        let geom = TestHand::new().geometry();
        let hull = Hull::try_from_points(&cube_points(), "box").unwrap();
        let config = InitConfig::default();
        let draw = |seed| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            (0..20)
                .map(|_| sample_initial_action(&geom, &hull, &config, &mut rng))
                .collect::<Vec<_>>()
        };
        let a = draw(7);
        assert_eq!(a, draw(7), "same seed, same poses");
        assert_ne!(a, draw(8));
        for action in &a {
            let pose = action.try_root_pose().unwrap();
            let palm = pose * geom.palm.center_in_root;
            let normal = pose.rotation * geom.palm.normal_in_root;
            let to_center = (Point3::origin() - palm).normalize();
            // Within the 30° cone of the inward face normal; towards the centre for a box.
            assert!(
                normal.dot(&to_center) > 0.2,
                "palm normal {normal:?} does not face the object from {palm:?}"
            );
            for (j, q) in action.joints_rad.iter().enumerate() {
                let [lo, hi] = geom.joint_limits_rad[j];
                assert!(
                    (lo..=hi).contains(q),
                    "joint {j} = {q} outside [{lo}, {hi}]"
                );
            }
        }
    }
}
