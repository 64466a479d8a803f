//! Triangle meshes of MuJoCo's primitive geoms, in the geom's own frame (MuJoCo's
//! conventions: capsules and cylinders along z with `size = [radius, half_length]`, boxes by
//! half extents). Closed, counter-clockwise from outside.

use odg_core::Mesh;
use std::f64::consts::PI;

/// Segments around the axis of revolved shapes.
const SEGMENTS: usize = 24;
/// Rings on a quarter circle of spheres and capsule caps.
const QUARTER_RINGS: usize = 6;

/// A box with half extents `h`.
pub fn box_mesh(h: [f64; 3]) -> Mesh {
    let mut vertices = Vec::with_capacity(8);
    for i in 0..8u32 {
        let s = |bit: u32| if i & (1 << bit) != 0 { 1.0 } else { -1.0 };
        vertices.push([s(0) * h[0], s(1) * h[1], s(2) * h[2]]);
    }
    // Corner index bits: x = 1, y = 2, z = 4. Each quad is counter-clockwise from outside.
    let quads = [
        [0, 4, 6, 2],
        [1, 3, 7, 5],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 2, 3, 1],
        [4, 5, 7, 6],
    ];
    let mut faces = Vec::with_capacity(12);
    for q in quads {
        faces.push([q[0], q[1], q[2]]);
        faces.push([q[0], q[2], q[3]]);
    }
    Mesh { vertices, faces }
}

/// Revolves a profile of `(radius, z)` points about z. The first and last points must have
/// radius 0 (the poles); the others become rings.
fn revolve(profile: &[(f64, f64)]) -> Mesh {
    let n = SEGMENTS;
    let rings = &profile[1..profile.len() - 1];
    let mut vertices = vec![[0.0, 0.0, profile[0].1]];
    for &(r, z) in rings {
        for j in 0..n {
            let phi = 2.0 * PI * j as f64 / n as f64;
            vertices.push([r * phi.cos(), r * phi.sin(), z]);
        }
    }
    let top = vertices.len() as u32;
    vertices.push([0.0, 0.0, profile[profile.len() - 1].1]);
    let ring = |i: usize, j: usize| (1 + i * n + j % n) as u32;
    let mut faces = Vec::new();
    for j in 0..n {
        faces.push([0, ring(0, j + 1), ring(0, j)]);
    }
    for i in 0..rings.len() - 1 {
        for j in 0..n {
            let (a, b, c, d) = (
                ring(i, j),
                ring(i, j + 1),
                ring(i + 1, j + 1),
                ring(i + 1, j),
            );
            faces.push([a, b, c]);
            faces.push([a, c, d]);
        }
    }
    let last = rings.len() - 1;
    for j in 0..n {
        faces.push([top, ring(last, j), ring(last, j + 1)]);
    }
    Mesh { vertices, faces }
}

/// A sphere of radius `r`.
pub fn sphere_mesh(r: f64) -> Mesh {
    let k = 2 * QUARTER_RINGS;
    let profile: Vec<(f64, f64)> = (0..=k)
        .map(|i| {
            let t = PI * i as f64 / k as f64;
            (
                if i == 0 || i == k { 0.0 } else { r * t.sin() },
                -r * t.cos(),
            )
        })
        .collect();
    revolve(&profile)
}

/// An ellipsoid with semi-axes `radii`.
pub fn ellipsoid_mesh(radii: [f64; 3]) -> Mesh {
    sphere_mesh(1.0).map_vertices(|p| {
        odg_core::math::Point3::new(p.x * radii[0], p.y * radii[1], p.z * radii[2])
    })
}

/// A capsule of radius `r` whose cylinder part spans `z ∈ [−half_length, half_length]`.
pub fn capsule_mesh(r: f64, half_length: f64) -> Mesh {
    let k = QUARTER_RINGS;
    let mut profile = Vec::new();
    for i in 0..=k {
        let t = 0.5 * PI * i as f64 / k as f64;
        profile.push((
            if i == 0 { 0.0 } else { r * t.sin() },
            -half_length - r * t.cos(),
        ));
    }
    for i in 0..=k {
        let t = 0.5 * PI * i as f64 / k as f64;
        profile.push((
            if i == k { 0.0 } else { r * t.cos() },
            half_length + r * t.sin(),
        ));
    }
    revolve(&profile)
}

/// A cylinder of radius `r` spanning `z ∈ [−half_length, half_length]`.
pub fn cylinder_mesh(r: f64, half_length: f64) -> Mesh {
    revolve(&[
        (0.0, -half_length),
        (r, -half_length),
        (r, half_length),
        (0.0, half_length),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn primitive_volumes_are_close_to_analytic_and_positive() {
        assert_relative_eq!(
            box_mesh([0.1, 0.2, 0.3]).signed_volume(),
            0.2 * 0.4 * 0.6,
            epsilon = 1e-12
        );
        let s = sphere_mesh(0.5).signed_volume();
        assert!(
            (s / (4.0 / 3.0 * PI * 0.125) - 1.0).abs() < 0.05,
            "sphere volume {s}"
        );
        let c = cylinder_mesh(0.1, 0.2).signed_volume();
        assert!(
            (c / (PI * 0.01 * 0.4) - 1.0).abs() < 0.03,
            "cylinder volume {c}"
        );
        let cap = capsule_mesh(0.1, 0.2).signed_volume();
        let exact = PI * 0.01 * 0.4 + 4.0 / 3.0 * PI * 0.001;
        assert!(
            (cap / exact - 1.0).abs() < 0.05,
            "capsule volume {cap} vs {exact}"
        );
    }
}
