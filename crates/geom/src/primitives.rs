//! Closed, outward-wound primitive meshes for tests, benchmarks and analytic checks.

use odg_core::Mesh;
use odg_core::math::{Point3, Vec3};

/// An axis-aligned box from `min` to `max` (metres): 8 vertices, 12 faces, outward.
pub fn box_mesh(min: Point3, max: Point3) -> Mesh {
    let v = |x: bool, y: bool, z: bool| {
        [
            if x { max.x } else { min.x },
            if y { max.y } else { min.y },
            if z { max.z } else { min.z },
        ]
    };
    let vertices = vec![
        v(false, false, false),
        v(true, false, false),
        v(true, true, false),
        v(false, true, false),
        v(false, false, true),
        v(true, false, true),
        v(true, true, true),
        v(false, true, true),
    ];
    let faces = vec![
        [0, 2, 1],
        [0, 3, 2], // z = min, normal −z
        [4, 5, 6],
        [4, 6, 7], // z = max
        [0, 1, 5],
        [0, 5, 4], // y = min
        [2, 3, 7],
        [2, 7, 6], // y = max
        [0, 4, 7],
        [0, 7, 3], // x = min
        [1, 2, 6],
        [1, 6, 5], // x = max
    ];
    Mesh { vertices, faces }
}

/// A cube of side `side_m` with one corner at the origin, spanning `[0, side]³`.
pub fn cube(side_m: f64) -> Mesh {
    box_mesh(Point3::origin(), Point3::new(side_m, side_m, side_m))
}

/// An icosphere of `radius_m` centred at the origin: the icosahedron subdivided
/// `subdivisions` times (20·4ⁿ faces), vertices on the sphere. Its volume is slightly below
/// the sphere's (by about 0.3% at n = 4).
pub fn icosphere(radius_m: f64, subdivisions: u32) -> Mesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut vertices: Vec<Vec3> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|v| Vec3::from(*v).normalize())
    .collect();
    let mut faces: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..subdivisions {
        let mut midpoint: std::collections::HashMap<(u32, u32), u32> =
            std::collections::HashMap::new();
        let mut mid = |a: u32, b: u32, vertices: &mut Vec<Vec3>| -> u32 {
            *midpoint.entry((a.min(b), a.max(b))).or_insert_with(|| {
                vertices.push(((vertices[a as usize] + vertices[b as usize]) * 0.5).normalize());
                (vertices.len() - 1) as u32
            })
        };
        let mut next = Vec::with_capacity(faces.len() * 4);
        for [a, b, c] in faces {
            let ab = mid(a, b, &mut vertices);
            let bc = mid(b, c, &mut vertices);
            let ca = mid(c, a, &mut vertices);
            next.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    Mesh {
        vertices: vertices.iter().map(|v| (v * radius_m).into()).collect(),
        faces,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn primitives_are_outward_with_expected_volume() {
        let b = box_mesh(Point3::new(-0.1, 0.0, 0.0), Point3::new(0.1, 0.05, 0.02));
        assert!((b.signed_volume() - 0.2 * 0.05 * 0.02).abs() < 1e-15);
        let s = icosphere(0.05, 4);
        let exact = 4.0 / 3.0 * std::f64::consts::PI * 0.05f64.powi(3);
        let rel = s.signed_volume() / exact;
        assert!(rel > 0.99 && rel < 1.0, "{rel}");
    }
}
