//! STL, ascii or binary (detected by `stl_io`). STL stores every triangle's three corners
//! separately; corners with bit-identical coordinates are merged so that neighbouring faces
//! share vertices and edges (needed for watertightness checks and the oriented TriMesh).

use super::{finish_mesh, merge_identical_vertices};
use crate::error::GeomError;
use odg_core::Mesh;
use std::path::Path;

pub(crate) fn read_stl(bytes: &[u8], path: &Path) -> Result<Mesh, GeomError> {
    let mut cursor = std::io::Cursor::new(bytes);
    let indexed = stl_io::read_stl(&mut cursor).map_err(|e| GeomError::Parse {
        path: path.to_path_buf(),
        location: "STL data".into(),
        reason: e.to_string(),
    })?;
    // stl_io already merges bit-identical f32 corners; the f64 pass below is a no-op for it
    // but keeps the rule in one place (and normalises -0.0).
    let vertices: Vec<[f64; 3]> = indexed
        .vertices
        .iter()
        .map(|v| v.0.map(f64::from))
        .collect();
    let mut faces: Vec<[i64; 3]> = indexed
        .faces
        .iter()
        .map(|f| f.vertices.map(|k| k as i64))
        .collect();
    let vertices = merge_identical_vertices(&vertices, &mut faces);
    finish_mesh(&path.display().to_string(), vertices, faces)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn binary_stl(tris: &[[[f32; 3]; 3]]) -> Vec<u8> {
        let mut b = vec![0u8; 80];
        b.extend_from_slice(&(tris.len() as u32).to_le_bytes());
        for t in tris {
            b.extend_from_slice(&[0u8; 12]);
            for v in t {
                for c in v {
                    b.extend_from_slice(&c.to_le_bytes());
                }
            }
            b.extend_from_slice(&[0u8; 2]);
        }
        b
    }

    #[test]
    fn binary_stl_tetrahedron_is_welded() {
        let o = [0.0f32, 0.0, 0.0];
        let x = [1.0f32, 0.0, 0.0];
        let y = [0.0f32, 1.0, 0.0];
        let z = [0.0f32, 0.0, 1.0];
        let b = binary_stl(&[[o, y, x], [o, x, z], [o, z, y], [x, y, z]]);
        let m = read_stl(&b, Path::new("t.stl")).unwrap();
        assert_eq!(m.vertices.len(), 4);
        assert_eq!(m.faces.len(), 4);
        assert!((m.signed_volume() - 1.0 / 6.0).abs() < 1e-9);
    }

    #[test]
    fn ascii_stl_parses_and_garbage_is_named() {
        let text = b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
        let m = read_stl(text, Path::new("a.stl")).unwrap();
        assert_eq!(m.faces, vec![[0, 1, 2]]);
        let e = read_stl(b"solid x\nfacet nonsense\n", Path::new("bad.stl"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad.stl"), "{e}");
    }
}
