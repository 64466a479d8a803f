//! Topological checks of the meshes this crate produces: closed, edge-manifold, consistently
//! wound, and connected.
//!
//! `odg-geom` has the general mesh validation; this is the small combinatorial check the mesher
//! and the repair path assert on their own output (no geometry, integer work only).

use odg_core::Mesh;
use std::collections::HashMap;

/// Why a mesh is not a closed, consistently wound, edge-manifold surface.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TopologyError {
    /// A face repeats a vertex index.
    #[error("face {face} {indices:?} repeats a vertex")]
    DegenerateFace { face: usize, indices: [u32; 3] },
    /// A directed edge is used by more than one face (non-manifold edge or flipped neighbour).
    #[error(
        "directed edge {a}->{b} is used by {count} faces (non-manifold or inconsistently wound)"
    )]
    DirectedEdgeReused { a: u32, b: u32, count: usize },
    /// An edge has no opposite half-edge: the surface has a hole there.
    #[error("edge {a}->{b} has no twin: the surface is open (a hole) there")]
    OpenEdge { a: u32, b: u32 },
}

/// Checks that every edge is shared by exactly two faces that traverse it in opposite
/// directions (closed, edge-manifold, consistently oriented).
pub fn check_closed_manifold(mesh: &Mesh) -> Result<(), TopologyError> {
    // Directed edges as sorted u64 keys `a << 32 | b`: duplicates are neighbours, twins are
    // found by binary search (no hashing; this runs on every generated mesh).
    let mut directed: Vec<u64> = Vec::with_capacity(mesh.faces.len() * 3);
    for (fi, f) in mesh.faces.iter().enumerate() {
        if f[0] == f[1] || f[1] == f[2] || f[0] == f[2] {
            return Err(TopologyError::DegenerateFace {
                face: fi,
                indices: *f,
            });
        }
        for e in 0..3 {
            directed.push(((f[e] as u64) << 32) | f[(e + 1) % 3] as u64);
        }
    }
    directed.sort_unstable();
    let split = |k: u64| ((k >> 32) as u32, k as u32);
    let mut i = 0;
    while i < directed.len() {
        let k = directed[i];
        let mut j = i + 1;
        while j < directed.len() && directed[j] == k {
            j += 1;
        }
        let (a, b) = split(k);
        if j - i > 1 {
            return Err(TopologyError::DirectedEdgeReused { a, b, count: j - i });
        }
        if directed
            .binary_search(&(((b as u64) << 32) | a as u64))
            .is_err()
        {
            return Err(TopologyError::OpenEdge { a, b });
        }
        i = j;
    }
    Ok(())
}

/// Number of face-connected components (faces sharing an edge are connected).
pub fn connected_components(mesh: &Mesh) -> usize {
    let n = mesh.vertices.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(p: &mut [usize], mut x: usize) -> usize {
        while p[x] != x {
            p[x] = p[p[x]];
            x = p[x];
        }
        x
    }
    for f in &mesh.faces {
        for e in 0..3 {
            let (a, b) = (
                find(&mut parent, f[e] as usize),
                find(&mut parent, f[(e + 1) % 3] as usize),
            );
            if a != b {
                parent[a] = b;
            }
        }
    }
    let mut used = vec![false; n];
    for f in &mesh.faces {
        for &v in f {
            used[v as usize] = true;
        }
    }
    (0..n)
        .filter(|&v| used[v] && find(&mut parent, v) == v)
        .count()
}

/// Face-connected components (faces sharing a vertex are connected), each a sorted list of
/// face indices, ordered by their first face.
pub fn face_components(mesh: &Mesh) -> Vec<Vec<usize>> {
    let n = mesh.vertices.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(p: &mut [usize], mut x: usize) -> usize {
        while p[x] != x {
            p[x] = p[p[x]];
            x = p[x];
        }
        x
    }
    for f in &mesh.faces {
        for e in 0..3 {
            let (a, b) = (
                find(&mut parent, f[e] as usize),
                find(&mut parent, f[(e + 1) % 3] as usize),
            );
            if a != b {
                parent[a] = b;
            }
        }
    }
    let mut by_root: HashMap<usize, usize> = HashMap::new();
    let mut out: Vec<Vec<usize>> = Vec::new();
    for (fi, f) in mesh.faces.iter().enumerate() {
        let r = find(&mut parent, f[0] as usize);
        let slot = *by_root.entry(r).or_insert_with(|| {
            out.push(Vec::new());
            out.len() - 1
        });
        out[slot].push(fi);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetra() -> Mesh {
        Mesh {
            vertices: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
            ],
            faces: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        }
    }

    #[test]
    fn closed_tetra_passes_and_is_one_component() {
        check_closed_manifold(&tetra()).unwrap();
        assert_eq!(connected_components(&tetra()), 1);
    }

    #[test]
    fn missing_face_is_an_open_edge_and_flipped_face_is_reused_edge() {
        let mut open = tetra();
        open.faces.pop();
        assert!(matches!(
            check_closed_manifold(&open),
            Err(TopologyError::OpenEdge { .. })
        ));
        let mut flipped = tetra();
        flipped.faces[3] = [1, 3, 2];
        assert!(matches!(
            check_closed_manifold(&flipped),
            Err(TopologyError::DirectedEdgeReused { .. })
        ));
    }
}
