//! glTF 2.0 (`.glb` binary, or `.gltf` with external or embedded buffers). Every triangle
//! primitive reachable from the default scene (or the first scene, or, without scenes, every
//! mesh) is read with its node transforms applied; non-triangle primitives (lines, points) are
//! skipped. glTF splits vertices by normal and UV, so corners with bit-identical positions are
//! merged afterwards. Images are not loaded.

use super::{finish_mesh, merge_identical_vertices};
use crate::error::GeomError;
use nalgebra::Matrix4;
use odg_core::Mesh;
use std::path::Path;

pub(crate) fn read_gltf(bytes: &[u8], path: &Path) -> Result<Mesh, GeomError> {
    let err = |location: &str, reason: String| GeomError::Parse {
        path: path.to_path_buf(),
        location: location.into(),
        reason,
    };
    let gltf = gltf::Gltf::from_slice(bytes).map_err(|e| err("glTF document", e.to_string()))?;
    let base = path.parent();
    let buffers = gltf::import_buffers(&gltf.document, base, gltf.blob.clone())
        .map_err(|e| err("glTF buffers", e.to_string()))?;
    let mut vertices: Vec<[f64; 3]> = Vec::new();
    let mut faces: Vec<[i64; 3]> = Vec::new();

    let mut add_mesh = |mesh: gltf::Mesh, world: &Matrix4<f64>| -> Result<(), GeomError> {
        for (pi, prim) in mesh.primitives().enumerate() {
            if prim.mode() != gltf::mesh::Mode::Triangles {
                continue;
            }
            let location = format!("mesh {} primitive {pi}", mesh.index());
            let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
            let positions: Vec<[f32; 3]> = reader
                .read_positions()
                .ok_or_else(|| err(&location, "no POSITION attribute".into()))?
                .collect();
            let base_index = vertices.len() as i64;
            for p in &positions {
                let v = world * nalgebra::Vector4::new(p[0] as f64, p[1] as f64, p[2] as f64, 1.0);
                vertices.push([v.x, v.y, v.z]);
            }
            let indices: Vec<i64> = match reader.read_indices() {
                Some(ix) => ix.into_u32().map(|i| i as i64).collect(),
                None => (0..positions.len() as i64).collect(),
            };
            if !indices.len().is_multiple_of(3) {
                return Err(err(
                    &location,
                    format!("{} indices is not a multiple of 3", indices.len()),
                ));
            }
            // An index past this primitive's positions is out of range even if it would land
            // in another primitive's vertices: check before offsetting.
            if let Some(&bad) = indices.iter().find(|&&i| i as usize >= positions.len()) {
                return Err(GeomError::IndexOutOfRange {
                    what: format!("{}: {location}", path.display()),
                    face: faces.len(),
                    index: bad,
                    num_vertices: positions.len(),
                });
            }
            // A mirroring node transform (negative determinant) flips the winding.
            let flip = world.fixed_view::<3, 3>(0, 0).determinant() < 0.0;
            for t in indices.chunks_exact(3) {
                let (a, b, c) = (t[0] + base_index, t[1] + base_index, t[2] + base_index);
                faces.push(if flip { [a, c, b] } else { [a, b, c] });
            }
        }
        Ok(())
    };

    type AddMesh<'a> = dyn FnMut(gltf::Mesh, &Matrix4<f64>) -> Result<(), GeomError> + 'a;
    fn visit(node: gltf::Node, parent: &Matrix4<f64>, add: &mut AddMesh) -> Result<(), GeomError> {
        let m = node.transform().matrix();
        let local = Matrix4::from_fn(|r, c| m[c][r] as f64);
        let world = parent * local;
        if let Some(mesh) = node.mesh() {
            add(mesh, &world)?;
        }
        for child in node.children() {
            visit(child, &world, add)?;
        }
        Ok(())
    }

    let scene = gltf
        .document
        .default_scene()
        .or_else(|| gltf.document.scenes().next());
    match scene {
        Some(scene) => {
            for node in scene.nodes() {
                visit(node, &Matrix4::identity(), &mut add_mesh)?;
            }
        }
        None => {
            for mesh in gltf.document.meshes() {
                add_mesh(mesh, &Matrix4::identity())?;
            }
        }
    }
    let vertices = merge_identical_vertices(&vertices, &mut faces);
    finish_mesh(&path.display().to_string(), vertices, faces)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A minimal GLB: one mesh, one node translated by `offset`, f32 positions and u16 indices.
    pub(crate) fn glb_bytes(positions: &[[f32; 3]], indices: &[u16], offset: [f32; 3]) -> Vec<u8> {
        let mut bin = Vec::new();
        for p in positions {
            for c in p {
                bin.extend_from_slice(&c.to_le_bytes());
            }
        }
        let pos_len = bin.len();
        for i in indices {
            bin.extend_from_slice(&i.to_le_bytes());
        }
        while bin.len() % 4 != 0 {
            bin.push(0);
        }
        let idx_len = indices.len() * 2;
        let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
        for p in positions {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let json = format!(
            r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],
            "nodes":[{{"mesh":0,"translation":[{},{},{}]}}],
            "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}}],
            "buffers":[{{"byteLength":{}}}],
            "bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":{pos_len}}},{{"buffer":0,"byteOffset":{pos_len},"byteLength":{idx_len}}}],
            "accessors":[{{"bufferView":0,"componentType":5126,"count":{},"type":"VEC3","min":[{},{},{}],"max":[{},{},{}]}},
                         {{"bufferView":1,"componentType":5123,"count":{},"type":"SCALAR"}}]}}"#,
            offset[0],
            offset[1],
            offset[2],
            bin.len(),
            positions.len(),
            lo[0],
            lo[1],
            lo[2],
            hi[0],
            hi[1],
            hi[2],
            indices.len()
        );
        let mut json = json.into_bytes();
        while json.len() % 4 != 0 {
            json.push(b' ');
        }
        let total = 12 + 8 + json.len() + 8 + bin.len();
        let mut out = Vec::new();
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(json.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&json);
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&bin);
        out
    }

    #[test]
    fn glb_tetrahedron_with_node_translation() {
        let p = [
            [0.0f32, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        let b = glb_bytes(&p, &[0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3], [0.5, 0.0, 0.0]);
        let m = read_gltf(&b, Path::new("t.glb")).unwrap();
        assert_eq!(m.faces.len(), 4);
        assert_eq!(m.vertices[1], [1.5, 0.0, 0.0]);
        assert!((m.signed_volume() - 1.0 / 6.0).abs() < 1e-9);
    }

    #[test]
    fn glb_errors_are_named() {
        let p = [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let b = glb_bytes(&p, &[0, 1, 9], [0.0; 3]);
        let e = read_gltf(&b, Path::new("oob.glb")).unwrap_err();
        assert!(
            matches!(e, GeomError::IndexOutOfRange { index: 9, .. }),
            "{e}"
        );
        assert!(e.to_string().contains("oob.glb"));
        let e = read_gltf(b"glTF garbage", Path::new("bad.glb"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad.glb"), "{e}");
        let b = glb_bytes(
            &[[0.0, 0.0, 0.0], [f32::NAN, 0.0, 0.0], [0.0, 1.0, 0.0]],
            &[0, 1, 2],
            [0.0; 3],
        );
        assert!(matches!(
            read_gltf(&b, Path::new("nan.glb")).unwrap_err(),
            GeomError::NonFiniteVertex { .. }
        ));
    }
}
