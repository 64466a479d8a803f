//! Short constructors for the category generators (all metres, object frame).

use crate::sdf::profile::revolve_profile;
use crate::sdf::{Primitive, Sdf};
use odg_core::math::{Iso3, Point3, Real, UnitQuat, Vec3};

/// A point.
pub fn p(x: Real, y: Real, z: Real) -> Point3 {
    Point3::new(x, y, z)
}

/// The rotation taking +z onto `dir` (identity for `dir` along +z).
pub fn z_to(dir: Vec3) -> UnitQuat {
    UnitQuat::rotation_between(&Vec3::z(), &dir).unwrap_or_else(|| {
        // `dir` is along -z: turn half a revolution about x.
        UnitQuat::from_axis_angle(&Vec3::x_axis(), std::f64::consts::PI)
    })
}

fn at(c: Point3, rot: UnitQuat) -> Iso3 {
    Iso3::from_parts(c.coords.into(), rot)
}

/// Ball.
pub fn sphere(c: Point3, r: Real) -> Sdf {
    Sdf::placed(
        Primitive::Sphere { radius_m: r },
        at(c, UnitQuat::identity()),
    )
}

/// Axis-aligned ellipsoid (after `rot`).
pub fn ellipsoid(c: Point3, radii: Vec3, rot: UnitQuat) -> Sdf {
    Sdf::placed(Primitive::Ellipsoid { radii_m: radii }, at(c, rot))
}

/// Capsule between `a` and `b`.
pub fn capsule(a: Point3, b: Point3, r: Real) -> Sdf {
    Sdf::prim(Primitive::Capsule { a, b, radius_m: r })
}

/// Rounded box of half extents `h` rotated by `rot` about its centre `c`.
pub fn rbox(c: Point3, h: Vec3, rounding: Real, rot: UnitQuat) -> Sdf {
    let rounding = rounding.min(h.min() * 0.99);
    Sdf::placed(
        Primitive::RoundBox {
            half_extents_m: h,
            rounding_m: rounding,
        },
        at(c, rot),
    )
}

/// Rounded cylinder from `a` to `b` (axis `b - a`), radius `r`.
pub fn cylinder(a: Point3, b: Point3, r: Real, rounding: Real) -> Sdf {
    let axis = b - a;
    let half = axis.norm() * 0.5;
    let rounding = rounding.min(r * 0.99).min(half * 0.99);
    Sdf::placed(
        Primitive::Cylinder {
            radius_m: r,
            half_height_m: half,
            rounding_m: rounding,
        },
        at(Point3::from((a.coords + b.coords) * 0.5), z_to(axis)),
    )
}

/// Torus centred at `c` whose ring lies in the plane normal to `axis`.
pub fn torus(c: Point3, axis: Vec3, major: Real, minor: Real) -> Sdf {
    Sdf::placed(
        Primitive::Torus {
            major_radius_m: major,
            minor_radius_m: minor,
        },
        at(c, z_to(axis)),
    )
}

/// Solid of revolution about the vertical line through `(cx, cy)` of the radius function
/// `radius_at(z)` for `z` in `[z0, z1]` (z in the object frame).
pub fn revolve(cx: Real, cy: Real, z0: Real, z1: Real, radius_at: impl Fn(Real) -> Real) -> Sdf {
    let profile = revolve_profile(z0, z1, 32, radius_at);
    Sdf::placed(
        Primitive::Revolved { profile },
        Iso3::translation(cx, cy, 0.0),
    )
}

/// Solid of revolution about `axis` through `base` of `radius_at(t)`, `t` the distance along
/// the axis from `base`, for `t` in `[0, length]`.
pub fn revolve_along(
    base: Point3,
    axis: Vec3,
    length: Real,
    radius_at: impl Fn(Real) -> Real,
) -> Sdf {
    let profile = revolve_profile(0.0, length, 32, radius_at);
    Sdf::placed(Primitive::Revolved { profile }, at(base, z_to(axis)))
}

/// Thin shell of revolution about the z axis through `(cx, cy)`: the open polyline `(r, z)`
/// thickened to `thickness`.
pub fn shell(cx: Real, cy: Real, polyline: Vec<[Real; 2]>, thickness: Real) -> Sdf {
    Sdf::placed(
        Primitive::RevolvedShell {
            polyline,
            half_thickness_m: thickness * 0.5,
        },
        Iso3::translation(cx, cy, 0.0),
    )
}

/// A polygon in the local xy plane extruded to `thickness` along local z, placed at `c` with
/// `rot` (local z = `rot * z`).
pub fn slab(
    polygon: Vec<[Real; 2]>,
    thickness: Real,
    rounding: Real,
    c: Point3,
    rot: UnitQuat,
) -> Sdf {
    let rounding = rounding.min(thickness * 0.49);
    Sdf::placed(
        Primitive::Extruded {
            polygon,
            half_height_m: thickness * 0.5,
            rounding_m: rounding,
        },
        at(c, rot),
    )
}

/// Keeps the part of `s` on the side `normal · p <= offset`.
pub fn clip(s: Sdf, normal: Vec3, offset: Real) -> Sdf {
    Sdf::Intersect(vec![
        s,
        Sdf::prim(Primitive::HalfSpace {
            normal: normal.normalize(),
            offset_m: offset,
        }),
    ])
}

/// A chain of capsules through `pts` with radii `radii` (one per point), smooth-unioned: bent,
/// tapering bodies (bananas, chilies).
pub fn capsule_chain(pts: &[Point3], radii: &[Real], k: Real) -> Sdf {
    assert_eq!(
        pts.len(),
        radii.len(),
        "capsule_chain needs one radius per point"
    );
    let mut segs = Vec::new();
    for i in 0..pts.len() - 1 {
        // A capsule has one radius; taper by using the mean and many short segments.
        segs.push(capsule(pts[i], pts[i + 1], 0.5 * (radii[i] + radii[i + 1])));
    }
    Sdf::smooth_union(segs, k)
}

/// Rotation about z by `a` radians.
pub fn rot_z(a: Real) -> UnitQuat {
    UnitQuat::from_axis_angle(&Vec3::z_axis(), a)
}

/// Rotation about x by `a` radians.
pub fn rot_x(a: Real) -> UnitQuat {
    UnitQuat::from_axis_angle(&Vec3::x_axis(), a)
}

/// Rotation about y by `a` radians.
pub fn rot_y(a: Real) -> UnitQuat {
    UnitQuat::from_axis_angle(&Vec3::y_axis(), a)
}

/// Smooth step 0..1 over `[a, b]`.
pub fn smoothstep(a: Real, b: Real, x: Real) -> Real {
    let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// A rounded-rectangle outline (corner radius `r`) in the xy plane, centred, as a polygon.
pub fn rounded_rect(half_x: Real, half_y: Real, r: Real) -> Vec<[Real; 2]> {
    let r = r.min(half_x * 0.99).min(half_y * 0.99);
    let mut out = Vec::new();
    let corners = [
        (half_x - r, half_y - r, 0.0),
        (-(half_x - r), half_y - r, 0.5),
        (-(half_x - r), -(half_y - r), 1.0),
        (half_x - r, -(half_y - r), 1.5),
    ];
    for (cx, cy, a0) in corners {
        for i in 0..=6 {
            let a = (a0 + 0.5 * i as Real / 6.0) * std::f64::consts::PI;
            out.push([cx + r * a.cos(), cy + r * a.sin()]);
        }
    }
    out
}
