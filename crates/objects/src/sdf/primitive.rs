//! Primitive signed distances in their local frames (metres, negative inside).

use super::profile::{distance_polyline, signed_distance_polygon};
use odg_core::math::{Point3, Real, Vec3};

/// A primitive solid in its local frame. Axes named in each variant are local axes.
#[derive(Clone, Debug, PartialEq)]
pub enum Primitive {
    /// Ball of `radius_m` at the origin.
    Sphere { radius_m: Real },
    /// Ellipsoid with semi-axes `radii_m` along x, y, z. Distance is a 1-Lipschitz lower bound
    /// (exact on the surface's zero set), not the Euclidean distance.
    Ellipsoid { radii_m: Vec3 },
    /// Segment `a`–`b` swept by a ball of `radius_m`.
    Capsule {
        a: Point3,
        b: Point3,
        radius_m: Real,
    },
    /// Box of `half_extents_m` centred at the origin with edges rounded by `rounding_m`
    /// (included in the extents).
    RoundBox {
        half_extents_m: Vec3,
        rounding_m: Real,
    },
    /// Cylinder along z, centred at the origin, edges rounded by `rounding_m`.
    Cylinder {
        radius_m: Real,
        half_height_m: Real,
        rounding_m: Real,
    },
    /// Torus around the z axis in the xy plane.
    Torus {
        major_radius_m: Real,
        minor_radius_m: Real,
    },
    /// Solid of revolution about z of a closed polygon `profile` in `(radius, z)`, radius >= 0.
    Revolved { profile: Vec<[Real; 2]> },
    /// Shell of revolution about z: the open polyline `polyline` in `(radius, z)` thickened by
    /// `half_thickness_m` on both sides (ends are rounded).
    RevolvedShell {
        polyline: Vec<[Real; 2]>,
        half_thickness_m: Real,
    },
    /// Closed polygon in the xy plane extruded along z by `±half_height_m`, edges rounded by
    /// `rounding_m` (included in the extents).
    Extruded {
        polygon: Vec<[Real; 2]>,
        half_height_m: Real,
        rounding_m: Real,
    },
    /// Half-space `normal · p <= offset_m` (`normal` unit). Unbounded: use inside an
    /// intersection only.
    HalfSpace { normal: Vec3, offset_m: Real },
}

fn rounded_extrusion(d2: Real, dz: Real, rounding: Real) -> Real {
    // d2: distance in the cross-section (shrunk by `rounding`), dz: axial excess.
    let (ox, oz) = (d2.max(0.0), dz.max(0.0));
    (ox * ox + oz * oz).sqrt() + d2.max(dz).min(0.0) - rounding
}

impl Primitive {
    /// Signed distance at `p` in the local frame.
    pub fn distance(&self, p: &Point3) -> Real {
        match self {
            Primitive::Sphere { radius_m } => p.coords.norm() - radius_m,
            Primitive::Ellipsoid { radii_m } => {
                let q = p.coords.component_div(radii_m);
                (q.norm() - 1.0) * radii_m.min()
            }
            Primitive::Capsule { a, b, radius_m } => {
                let ab = b - a;
                let ap = p - a;
                let len2 = ab.norm_squared();
                let t = if len2 > 0.0 {
                    (ap.dot(&ab) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                (ap - ab * t).norm() - radius_m
            }
            Primitive::RoundBox {
                half_extents_m,
                rounding_m,
            } => {
                let q = p.coords.abs() - (half_extents_m - Vec3::repeat(*rounding_m));
                q.sup(&Vec3::zeros()).norm() + q.max().min(0.0) - rounding_m
            }
            Primitive::Cylinder {
                radius_m,
                half_height_m,
                rounding_m,
            } => {
                let r = (p.x * p.x + p.y * p.y).sqrt();
                rounded_extrusion(
                    r - (radius_m - rounding_m),
                    p.z.abs() - (half_height_m - rounding_m),
                    *rounding_m,
                )
            }
            Primitive::Torus {
                major_radius_m,
                minor_radius_m,
            } => {
                let r = (p.x * p.x + p.y * p.y).sqrt() - major_radius_m;
                (r * r + p.z * p.z).sqrt() - minor_radius_m
            }
            Primitive::Revolved { profile } => {
                signed_distance_polygon([(p.x * p.x + p.y * p.y).sqrt(), p.z], profile)
            }
            Primitive::RevolvedShell {
                polyline,
                half_thickness_m,
            } => {
                distance_polyline([(p.x * p.x + p.y * p.y).sqrt(), p.z], polyline)
                    - half_thickness_m
            }
            Primitive::Extruded {
                polygon,
                half_height_m,
                rounding_m,
            } => {
                let d2 = signed_distance_polygon([p.x, p.y], polygon) + rounding_m;
                rounded_extrusion(d2, p.z.abs() - (half_height_m - rounding_m), *rounding_m)
            }
            Primitive::HalfSpace { normal, offset_m } => normal.dot(&p.coords) - offset_m,
        }
    }

    /// Support function `max_{x in solid} x · u` for a unit `u` in the local frame (exact;
    /// `+inf` for the unbounded half-space).
    pub fn support(&self, u: &Vec3) -> Real {
        let uxy = (u.x * u.x + u.y * u.y).sqrt();
        match self {
            Primitive::Sphere { radius_m } => *radius_m,
            Primitive::Ellipsoid { radii_m } => u.component_mul(radii_m).norm(),
            Primitive::Capsule { a, b, radius_m } => {
                a.coords.dot(u).max(b.coords.dot(u)) + radius_m
            }
            Primitive::RoundBox {
                half_extents_m,
                rounding_m,
            } => (half_extents_m - Vec3::repeat(*rounding_m)).dot(&u.abs()) + rounding_m,
            Primitive::Cylinder {
                radius_m,
                half_height_m,
                rounding_m,
            } => {
                (radius_m - rounding_m) * uxy
                    + (half_height_m - rounding_m) * u.z.abs()
                    + rounding_m
            }
            Primitive::Torus {
                major_radius_m,
                minor_radius_m,
            } => major_radius_m * uxy + minor_radius_m,
            Primitive::Revolved { profile } => profile
                .iter()
                .map(|q| q[0] * uxy + q[1] * u.z)
                .fold(Real::NEG_INFINITY, Real::max),
            Primitive::RevolvedShell {
                polyline,
                half_thickness_m,
            } => {
                polyline
                    .iter()
                    .map(|q| q[0] * uxy + q[1] * u.z)
                    .fold(Real::NEG_INFINITY, Real::max)
                    + half_thickness_m
            }
            Primitive::Extruded {
                polygon,
                half_height_m,
                rounding_m,
            } => {
                // The rounding shrinks the section by r and adds a ball of r.
                let r = *rounding_m;
                polygon
                    .iter()
                    .map(|q| q[0] * u.x + q[1] * u.y)
                    .fold(Real::NEG_INFINITY, Real::max)
                    - r * (u.x * u.x + u.y * u.y).sqrt()
                    + (half_height_m - r) * u.z.abs()
                    + r
            }
            Primitive::HalfSpace { .. } => Real::INFINITY,
        }
    }

    /// Conservative local bounds `(min, max)`.
    pub fn local_bounds(&self) -> (Point3, Point3) {
        let sym = |h: Vec3| (Point3::from(-h), Point3::from(h));
        match self {
            Primitive::Sphere { radius_m } => sym(Vec3::repeat(*radius_m)),
            Primitive::Ellipsoid { radii_m } => sym(*radii_m),
            Primitive::Capsule { a, b, radius_m } => {
                let r = Vec3::repeat(*radius_m);
                (
                    Point3::from(a.coords.inf(&b.coords) - r),
                    Point3::from(a.coords.sup(&b.coords) + r),
                )
            }
            Primitive::RoundBox { half_extents_m, .. } => sym(*half_extents_m),
            Primitive::Cylinder {
                radius_m,
                half_height_m,
                ..
            } => sym(Vec3::new(*radius_m, *radius_m, *half_height_m)),
            Primitive::Torus {
                major_radius_m,
                minor_radius_m,
            } => {
                let r = major_radius_m + minor_radius_m;
                sym(Vec3::new(r, r, *minor_radius_m))
            }
            Primitive::Revolved { profile } => {
                let r = profile.iter().map(|q| q[0]).fold(0.0, Real::max);
                let z0 = profile.iter().map(|q| q[1]).fold(Real::INFINITY, Real::min);
                let z1 = profile
                    .iter()
                    .map(|q| q[1])
                    .fold(Real::NEG_INFINITY, Real::max);
                (Point3::new(-r, -r, z0), Point3::new(r, r, z1))
            }
            Primitive::RevolvedShell {
                polyline,
                half_thickness_m,
            } => {
                let t = *half_thickness_m;
                let r = polyline.iter().map(|q| q[0]).fold(0.0, Real::max) + t;
                let z0 = polyline
                    .iter()
                    .map(|q| q[1])
                    .fold(Real::INFINITY, Real::min)
                    - t;
                let z1 = polyline
                    .iter()
                    .map(|q| q[1])
                    .fold(Real::NEG_INFINITY, Real::max)
                    + t;
                (Point3::new(-r, -r, z0), Point3::new(r, r, z1))
            }
            Primitive::Extruded {
                polygon,
                half_height_m,
                ..
            } => {
                let (mut lo, mut hi) = ([Real::INFINITY; 2], [Real::NEG_INFINITY; 2]);
                for q in polygon {
                    for k in 0..2 {
                        lo[k] = lo[k].min(q[k]);
                        hi[k] = hi[k].max(q[k]);
                    }
                }
                (
                    Point3::new(lo[0], lo[1], -half_height_m),
                    Point3::new(hi[0], hi[1], *half_height_m),
                )
            }
            Primitive::HalfSpace { .. } => sym(Vec3::repeat(1.0e3)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn round_box_distance_on_faces_and_outside() {
        let b = Primitive::RoundBox {
            half_extents_m: Vec3::new(0.1, 0.05, 0.02),
            rounding_m: 0.005,
        };
        assert_relative_eq!(
            b.distance(&Point3::new(0.2, 0.0, 0.0)),
            0.1,
            epsilon = 1e-12
        );
        assert_relative_eq!(
            b.distance(&Point3::new(0.0, 0.0, 0.0)),
            -0.02,
            epsilon = 1e-12
        );
    }

    #[test]
    fn cylinder_and_revolved_rectangle_agree() {
        let c = Primitive::Cylinder {
            radius_m: 0.03,
            half_height_m: 0.05,
            rounding_m: 0.0,
        };
        let r = Primitive::Revolved {
            profile: vec![[0.0, -0.05], [0.03, -0.05], [0.03, 0.05], [0.0, 0.05]],
        };
        for p in [
            Point3::new(0.05, 0.0, 0.0),
            Point3::new(0.01, 0.01, 0.08),
            Point3::new(0.0, 0.02, 0.0),
        ] {
            let (dc, dr) = (c.distance(&p), r.distance(&p));
            assert!(
                dc.signum() == dr.signum(),
                "sign differs at {p:?}: {dc} vs {dr}"
            );
            if dc > 0.0 {
                assert_relative_eq!(dc, dr, epsilon = 1e-12);
            }
        }
    }

    #[test]
    fn torus_tube_centre_is_inside_by_minor_radius() {
        let t = Primitive::Torus {
            major_radius_m: 0.04,
            minor_radius_m: 0.006,
        };
        assert_relative_eq!(
            t.distance(&Point3::new(0.04, 0.0, 0.0)),
            -0.006,
            epsilon = 1e-12
        );
        assert_relative_eq!(t.distance(&Point3::origin()), 0.034, epsilon = 1e-12);
    }

    #[test]
    fn ellipsoid_bound_is_zero_on_surface_and_below_true_distance() {
        let e = Primitive::Ellipsoid {
            radii_m: Vec3::new(0.05, 0.03, 0.02),
        };
        assert_relative_eq!(
            e.distance(&Point3::new(0.05, 0.0, 0.0)),
            0.0,
            epsilon = 1e-12
        );
        // True distance from (0.1, 0, 0) is 0.05; the bound must not exceed it.
        assert!(e.distance(&Point3::new(0.1, 0.0, 0.0)) <= 0.05 + 1e-12);
    }
}
