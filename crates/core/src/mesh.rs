//! A plain indexed triangle mesh, the exchange type between stages.
//!
//! Vertices in metres in the frame the owner documents (an object's canonical frame, a link's
//! body frame). Faces are counter-clockwise seen from outside (outward normals).

use crate::error::CoreError;
use crate::math::{Point3, Real, Vec3};
use serde::{Deserialize, Serialize};

/// Indexed triangle mesh. Invariant (checked by [`Mesh::try_new`]): every index is in range.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Mesh {
    /// Vertex positions, metres.
    pub vertices: Vec<[Real; 3]>,
    /// Triangles as vertex indices, counter-clockwise from outside.
    pub faces: Vec<[u32; 3]>,
}

impl Mesh {
    /// Builds a mesh, checking that indices are in range, that there are faces, and that
    /// every vertex is finite.
    pub fn try_new(vertices: Vec<[Real; 3]>, faces: Vec<[u32; 3]>) -> Result<Self, CoreError> {
        if faces.is_empty() {
            return Err(CoreError::InvalidMesh("the mesh has no faces".into()));
        }
        for (i, v) in vertices.iter().enumerate() {
            if v.iter().any(|c| !c.is_finite()) {
                return Err(CoreError::InvalidMesh(format!(
                    "vertex {i} is not finite: {v:?}"
                )));
            }
        }
        let n = vertices.len() as u32;
        for (i, f) in faces.iter().enumerate() {
            if f.iter().any(|&k| k >= n) {
                return Err(CoreError::InvalidMesh(format!(
                    "face {i} {f:?} indexes past the {n} vertices"
                )));
            }
        }
        Ok(Mesh { vertices, faces })
    }

    /// Vertex `i` as a point.
    pub fn vertex(&self, i: u32) -> Point3 {
        Point3::from(self.vertices[i as usize])
    }

    /// The three corners of face `f`.
    pub fn triangle(&self, f: usize) -> [Point3; 3] {
        let [a, b, c] = self.faces[f];
        [self.vertex(a), self.vertex(b), self.vertex(c)]
    }

    /// Axis-aligned bounds `(min, max)`; `None` for a mesh without vertices.
    pub fn aabb(&self) -> Option<(Point3, Point3)> {
        let first = *self.vertices.first()?;
        let mut lo = Point3::from(first);
        let mut hi = lo;
        for v in &self.vertices {
            for k in 0..3 {
                lo[k] = lo[k].min(v[k]);
                hi[k] = hi[k].max(v[k]);
            }
        }
        Some((lo, hi))
    }

    /// Area-weighted unit normal of face `f` (zero for a degenerate face).
    pub fn face_normal(&self, f: usize) -> Vec3 {
        let [a, b, c] = self.triangle(f);
        let n = (b - a).cross(&(c - a));
        let len = n.norm();
        if len > 0.0 { n / len } else { Vec3::zeros() }
    }

    /// Signed volume by the divergence theorem (m³); positive for outward-wound closed meshes.
    pub fn signed_volume(&self) -> Real {
        (0..self.faces.len())
            .map(|f| {
                let [a, b, c] = self.triangle(f);
                a.coords.dot(&b.coords.cross(&c.coords)) / 6.0
            })
            .sum()
    }

    /// Total surface area (m²).
    pub fn area(&self) -> Real {
        (0..self.faces.len())
            .map(|f| {
                let [a, b, c] = self.triangle(f);
                0.5 * (b - a).cross(&(c - a)).norm()
            })
            .sum()
    }

    /// Applies `f` to every vertex.
    pub fn map_vertices(&self, f: impl Fn(Point3) -> Point3) -> Mesh {
        Mesh {
            vertices: self
                .vertices
                .iter()
                .map(|v| f(Point3::from(*v)).into())
                .collect(),
            faces: self.faces.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn unit_tetra() -> Mesh {
        Mesh::try_new(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
            ],
            vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        )
        .unwrap()
    }

    #[test]
    fn tetra_volume_is_one_sixth() {
        assert_relative_eq!(unit_tetra().signed_volume(), 1.0 / 6.0, epsilon = 1e-12);
    }

    #[test]
    fn out_of_range_index_and_nan_are_rejected() {
        assert!(Mesh::try_new(vec![[0.0; 3]], vec![[0, 1, 2]]).is_err());
        assert!(Mesh::try_new(vec![[f64::NAN, 0.0, 0.0]; 3], vec![[0, 1, 2]]).is_err());
        assert!(Mesh::try_new(vec![[0.0; 3]; 3], vec![]).is_err());
    }
}
