//! Mesh validation and the small repairs that make a triangle soup a solid.
//!
//! [`validate`] reports, without failing: boundary and non-manifold edges (watertightness),
//! non-manifold ("pinched") vertices, degenerate faces, inconsistent winding, connected
//! components, signed volume and area. [`MeshReport::check_solid`] turns the report into the
//! first error a solid cannot live with.
//!
//! Repairs, each a documented step the caller chooses:
//! - [`weld_vertices`]: merge vertices closer than a tolerance (STL-like soups, glTF splits by
//!   normal/UV). The loaders already merge *bit-identical* corners; welding with a tolerance is
//!   for files whose corners differ by rounding.
//! - [`remove_degenerate_faces`]: drop faces with a repeated vertex index (after welding).
//! - [`flip_faces`]: reverse every face (an inward-wound closed mesh becomes outward).

use crate::error::GeomError;
use odg_core::Mesh;
use serde::Serialize;
use std::collections::HashMap;

/// How many offending edges the report and errors list.
const MAX_EXAMPLES: usize = 8;

/// What [`validate`] found. Counts, plus a few examples for error messages.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MeshReport {
    pub num_vertices: usize,
    pub num_faces: usize,
    /// Edges used by exactly one face (holes).
    pub boundary_edges: usize,
    /// Edges used by three or more faces.
    pub non_manifold_edges: usize,
    /// Vertices whose faces form more than one fan (two surfaces touching at a point).
    /// A mesh can be watertight and still have these; inside tests stay valid, but vertex
    /// pseudo-normals there are less reliable.
    pub non_manifold_vertices: usize,
    /// Faces with a repeated vertex index, or with (near) zero area:
    /// `|ab × ac| ≤ 1e-12 · (longest edge)²`.
    pub degenerate_faces: usize,
    /// Two-face edges whose faces traverse them in the same direction.
    pub inconsistent_winding_edges: usize,
    /// Face-connected components (faces joined through shared two-face edges).
    pub connected_components: usize,
    /// Signed volume by the divergence theorem, m³ (> 0 for outward faces; meaningful only
    /// for a watertight mesh).
    pub signed_volume_m3: f64,
    /// Total area, m².
    pub area_m2: f64,
    /// Up to 8 boundary or non-manifold edges (vertex index pairs).
    pub example_open_edges: Vec<[u32; 2]>,
    /// Up to 8 inconsistently wound edges.
    pub example_winding_edges: Vec<[u32; 2]>,
}

impl MeshReport {
    /// Every edge shared by exactly two faces.
    pub fn is_watertight(&self) -> bool {
        self.boundary_edges == 0 && self.non_manifold_edges == 0
    }
    /// Watertight and no pinched vertices.
    pub fn is_manifold(&self) -> bool {
        self.is_watertight() && self.non_manifold_vertices == 0
    }
    /// Every two-face edge traversed once in each direction.
    pub fn is_consistently_wound(&self) -> bool {
        self.inconsistent_winding_edges == 0
    }
    /// Faces point outward (signed volume > 0).
    pub fn is_outward(&self) -> bool {
        self.signed_volume_m3 > 0.0
    }

    /// The first reason this mesh cannot be a solid (checked in this order: watertight,
    /// consistently wound, outward). Degenerate faces and pinched vertices are tolerated:
    /// scanned meshes have a few, and inside tests, distances and voxelisation stay correct.
    pub fn check_solid(&self, what: &str) -> Result<(), GeomError> {
        if !self.is_watertight() {
            return Err(GeomError::NotWatertight {
                what: what.into(),
                boundary_edges: self.boundary_edges,
                non_manifold_edges: self.non_manifold_edges,
                examples: self.example_open_edges.clone(),
            });
        }
        if !self.is_consistently_wound() {
            return Err(GeomError::InconsistentWinding {
                what: what.into(),
                count: self.inconsistent_winding_edges,
                examples: self.example_winding_edges.clone(),
            });
        }
        if !self.is_outward() {
            return Err(GeomError::InwardOrientation {
                what: what.into(),
                signed_volume_m3: self.signed_volume_m3,
            });
        }
        Ok(())
    }
}

struct UnionFind(Vec<u32>);
impl UnionFind {
    fn new(n: usize) -> Self {
        UnionFind((0..n as u32).collect())
    }
    fn find(&mut self, mut x: u32) -> u32 {
        while self.0[x as usize] != x {
            let parent = self.0[self.0[x as usize] as usize];
            self.0[x as usize] = parent;
            x = parent;
        }
        x
    }
    fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            self.0[ra.max(rb) as usize] = ra.min(rb);
        }
    }
}

/// Inspects `mesh` (no repair). O(faces) with a hash map of edges.
pub fn validate(mesh: &Mesh) -> MeshReport {
    // undirected edge → (faces using it, with the direction they traverse it)
    let mut edges: HashMap<(u32, u32), Vec<(u32, bool)>> =
        HashMap::with_capacity(mesh.faces.len() * 2);
    let mut degenerate_faces = 0;
    for (fi, f) in mesh.faces.iter().enumerate() {
        let repeated = f[0] == f[1] || f[1] == f[2] || f[2] == f[0];
        let [a, b, c] = mesh.triangle(fi);
        let longest_sq = (b - a)
            .norm_squared()
            .max((c - b).norm_squared())
            .max((a - c).norm_squared());
        if repeated || (b - a).cross(&(c - a)).norm() <= 1e-12 * longest_sq {
            degenerate_faces += 1;
        }
        if repeated {
            continue;
        }
        for k in 0..3 {
            let (u, v) = (f[k], f[(k + 1) % 3]);
            let key = (u.min(v), u.max(v));
            edges.entry(key).or_default().push((fi as u32, u < v));
        }
    }
    let mut boundary_edges = 0;
    let mut non_manifold_edges = 0;
    let mut inconsistent = 0;
    let mut example_open_edges = Vec::new();
    let mut example_winding_edges = Vec::new();
    let mut faces_uf = UnionFind::new(mesh.faces.len());
    // Corner (face, k) ids; corners of one vertex joined across two-face edges form its fans.
    let mut corners_uf = UnionFind::new(mesh.faces.len() * 3);
    let corner = |f: u32, v: u32| -> u32 {
        let face = mesh.faces[f as usize];
        let k = face
            .iter()
            .position(|&x| x == v)
            .expect("edge vertex belongs to its face");
        f * 3 + k as u32
    };
    let mut sorted_keys: Vec<_> = edges.keys().copied().collect();
    sorted_keys.sort_unstable(); // deterministic examples
    for key in sorted_keys {
        let uses = &edges[&key];
        match uses.len() {
            1 => {
                boundary_edges += 1;
                if example_open_edges.len() < MAX_EXAMPLES {
                    example_open_edges.push([key.0, key.1]);
                }
            }
            2 => {
                let ((f1, d1), (f2, d2)) = (uses[0], uses[1]);
                if d1 == d2 {
                    inconsistent += 1;
                    if example_winding_edges.len() < MAX_EXAMPLES {
                        example_winding_edges.push([key.0, key.1]);
                    }
                }
                faces_uf.union(f1, f2);
                for v in [key.0, key.1] {
                    corners_uf.union(corner(f1, v), corner(f2, v));
                }
            }
            _ => {
                non_manifold_edges += 1;
                if example_open_edges.len() < MAX_EXAMPLES {
                    example_open_edges.push([key.0, key.1]);
                }
            }
        }
    }
    let mut fan_root_of_vertex: Vec<Option<u32>> = vec![None; mesh.vertices.len()];
    let mut pinched = vec![false; mesh.vertices.len()];
    for (fi, f) in mesh.faces.iter().enumerate() {
        for (k, &v) in f.iter().enumerate() {
            let root = corners_uf.find(fi as u32 * 3 + k as u32);
            match fan_root_of_vertex[v as usize] {
                None => fan_root_of_vertex[v as usize] = Some(root),
                Some(r) if r != root => pinched[v as usize] = true,
                _ => {}
            }
        }
    }
    let mut roots: Vec<u32> = (0..mesh.faces.len() as u32)
        .map(|f| faces_uf.find(f))
        .collect();
    roots.sort_unstable();
    roots.dedup();
    MeshReport {
        num_vertices: mesh.vertices.len(),
        num_faces: mesh.faces.len(),
        boundary_edges,
        non_manifold_edges,
        non_manifold_vertices: pinched.iter().filter(|p| **p).count(),
        degenerate_faces,
        inconsistent_winding_edges: inconsistent,
        connected_components: roots.len(),
        signed_volume_m3: mesh.signed_volume(),
        area_m2: mesh.area(),
        example_open_edges,
        example_winding_edges,
    }
}

/// Result of [`weld_vertices`].
#[derive(Clone, Debug)]
pub struct Welded {
    /// The welded mesh: one vertex per cluster, faces remapped, faces that collapsed to a
    /// repeated index removed.
    pub mesh: Mesh,
    /// How many input vertices were merged into another.
    pub merged_vertices: usize,
    /// How many faces collapsed (two corners merged) and were removed.
    pub removed_faces: usize,
}

/// Merges every vertex into the first earlier vertex within `tolerance_m` (Euclidean), using a
/// hash grid of cell size `tolerance_m` (27-cell neighbourhood). `tolerance_m = 0` merges only
/// identical coordinates. Faces that collapse are removed. Deterministic (input order).
pub fn weld_vertices(mesh: &Mesh, tolerance_m: f64) -> Result<Welded, GeomError> {
    if !(tolerance_m >= 0.0 && tolerance_m.is_finite()) {
        return Err(GeomError::InvalidArgument {
            what: "weld tolerance".into(),
            reason: format!("{tolerance_m} m; expected a finite value ≥ 0"),
        });
    }
    let cell_of = |v: &[f64; 3]| -> [i64; 3] {
        if tolerance_m == 0.0 {
            v.map(|c| if c == 0.0 { 0 } else { c.to_bits() as i64 })
        } else {
            v.map(|c| (c / tolerance_m).floor() as i64)
        }
    };
    let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::with_capacity(mesh.vertices.len());
    let mut new_vertices: Vec<[f64; 3]> = Vec::new();
    let mut remap = Vec::with_capacity(mesh.vertices.len());
    for v in &mesh.vertices {
        let cell = cell_of(v);
        let mut found = None;
        if tolerance_m == 0.0 {
            found = grid.get(&cell).and_then(|c| c.first().copied());
        } else {
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        if let Some(list) = grid.get(&[cell[0] + dx, cell[1] + dy, cell[2] + dz]) {
                            for &i in list {
                                let w = new_vertices[i as usize];
                                let d2 = (0..3).map(|k| (w[k] - v[k]).powi(2)).sum::<f64>();
                                if d2 <= tolerance_m * tolerance_m {
                                    // Lowest index wins so the result does not depend on
                                    // the order of the cells visited.
                                    found = Some(found.map_or(i, |f: u32| f.min(i)));
                                }
                            }
                        }
                    }
                }
            }
        }
        let index = match found {
            Some(i) => i,
            None => {
                new_vertices.push(*v);
                let i = (new_vertices.len() - 1) as u32;
                grid.entry(cell).or_default().push(i);
                i
            }
        };
        remap.push(index);
    }
    let mut faces = Vec::with_capacity(mesh.faces.len());
    for f in &mesh.faces {
        let g = f.map(|k| remap[k as usize]);
        if g[0] != g[1] && g[1] != g[2] && g[2] != g[0] {
            faces.push(g);
        }
    }
    let removed_faces = mesh.faces.len() - faces.len();
    Ok(Welded {
        merged_vertices: mesh.vertices.len() - new_vertices.len(),
        removed_faces,
        mesh: Mesh {
            vertices: new_vertices,
            faces,
        },
    })
}

/// Removes faces with a repeated vertex index. Returns the mesh and how many were removed.
pub fn remove_degenerate_faces(mesh: &Mesh) -> (Mesh, usize) {
    let faces: Vec<[u32; 3]> = mesh
        .faces
        .iter()
        .copied()
        .filter(|f| f[0] != f[1] && f[1] != f[2] && f[2] != f[0])
        .collect();
    let removed = mesh.faces.len() - faces.len();
    (
        Mesh {
            vertices: mesh.vertices.clone(),
            faces,
        },
        removed,
    )
}

/// Reverses the winding of every face (outward ↔ inward).
pub fn flip_faces(mesh: &Mesh) -> Mesh {
    Mesh {
        vertices: mesh.vertices.clone(),
        faces: mesh.faces.iter().map(|f| [f[0], f[2], f[1]]).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives::{cube, icosphere};

    #[test]
    fn closed_shapes_pass_and_report_volume() {
        let r = validate(&cube(0.1));
        assert!(
            r.is_manifold() && r.is_consistently_wound() && r.is_outward(),
            "{r:?}"
        );
        assert!((r.signed_volume_m3 - 1e-3).abs() < 1e-15);
        assert_eq!(r.connected_components, 1);
        assert_eq!(r.degenerate_faces, 0);
        assert!(r.check_solid("cube").is_ok());
        let s = validate(&icosphere(0.05, 2));
        assert!(s.check_solid("sphere").is_ok(), "{s:?}");
    }

    #[test]
    fn a_hole_is_reported_with_its_edges() {
        let mut m = cube(0.1);
        m.faces.pop();
        let r = validate(&m);
        assert_eq!(r.boundary_edges, 3);
        assert!(!r.is_watertight());
        let e = r.check_solid("holed cube").unwrap_err().to_string();
        assert!(
            e.contains("holed cube") && e.contains("3 boundary edge"),
            "{e}"
        );
    }

    #[test]
    fn flipped_face_is_inconsistent_and_all_flipped_is_inward() {
        let mut m = cube(0.1);
        m.faces[0] = [m.faces[0][0], m.faces[0][2], m.faces[0][1]];
        let r = validate(&m);
        assert_eq!(r.inconsistent_winding_edges, 3);
        assert!(matches!(
            r.check_solid("x"),
            Err(GeomError::InconsistentWinding { count: 3, .. })
        ));
        let inward = flip_faces(&cube(0.1));
        assert!(matches!(
            validate(&inward).check_solid("x"),
            Err(GeomError::InwardOrientation { .. })
        ));
    }

    #[test]
    fn non_manifold_edge_and_pinched_vertex_and_degenerate_face() {
        // Two cubes sharing one corner vertex: watertight, but that vertex is pinched.
        let a = cube(0.1);
        let mut b = cube(0.1).map_vertices(|p| p + odg_core::math::Vec3::new(0.1, 0.1, 0.1));
        // Corner (0.1,0.1,0.1) of `a` is corner (0,0,0) of `b`: reuse a's vertex index.
        let shared_a = a
            .vertices
            .iter()
            .position(|v| *v == [0.1, 0.1, 0.1])
            .unwrap() as u32;
        let shared_b = b
            .vertices
            .iter()
            .position(|v| *v == [0.1, 0.1, 0.1])
            .unwrap() as u32;
        let n = a.vertices.len() as u32;
        let mut m = a.clone();
        m.vertices.append(&mut b.vertices);
        m.faces.extend(
            b.faces
                .iter()
                .map(|f| f.map(|k| if k == shared_b { shared_a } else { k + n })),
        );
        let r = validate(&m);
        assert!(r.is_watertight(), "{r:?}");
        assert_eq!(r.non_manifold_vertices, 1);
        assert_eq!(r.connected_components, 2);
        // A third face on an existing edge makes that edge non-manifold.
        let mut m = cube(0.1);
        let f = m.faces[0];
        m.vertices.push([5.0, 5.0, 5.0]);
        m.faces.push([f[0], f[1], (m.vertices.len() - 1) as u32]);
        m.faces.push([0, 0, 1]);
        let r = validate(&m);
        assert!(r.non_manifold_edges >= 1, "{r:?}");
        assert_eq!(r.degenerate_faces, 1);
    }

    #[test]
    fn welding_a_soup_makes_it_watertight() {
        let c = cube(0.1);
        // Triangle soup with corners jittered by 1e-9 m.
        let mut soup = Mesh::default();
        for (fi, f) in c.faces.iter().enumerate() {
            for (k, &i) in f.iter().enumerate() {
                let mut v = c.vertices[i as usize];
                v[k] += 1e-9 * (fi % 3) as f64;
                soup.vertices.push(v);
            }
            let b = (soup.vertices.len() - 3) as u32;
            soup.faces.push([b, b + 1, b + 2]);
        }
        assert!(!validate(&soup).is_watertight());
        let exact = weld_vertices(&soup, 0.0).unwrap();
        assert!(!validate(&exact.mesh).is_watertight());
        let w = weld_vertices(&soup, 1e-6).unwrap();
        assert_eq!(w.mesh.vertices.len(), 8);
        assert_eq!(w.removed_faces, 0);
        assert!(validate(&w.mesh).check_solid("welded").is_ok());
        assert!(weld_vertices(&soup, -1.0).is_err());
        // A sliver collapses when welded coarsely.
        let collapsed = weld_vertices(&cube(0.1), 0.2).unwrap();
        assert_eq!(collapsed.mesh.faces.len(), 0);
        assert_eq!(collapsed.removed_faces, 12);
    }
}
