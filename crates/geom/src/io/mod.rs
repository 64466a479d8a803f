//! Mesh files in and out, chosen by extension.
//!
//! | extension | read | write | notes |
//! |---|---|---|---|
//! | `.obj` | yes | yes | polygons are fan-triangulated; `g <name>` groups become part labels |
//! | `.ply` | ascii, binary little-endian | binary little-endian (or ascii) | polygons fan-triangulated; big-endian refused |
//! | `.stl` | ascii, binary | no | corners with bit-identical coordinates are merged (STL stores none shared) |
//! | `.glb`, `.gltf` | yes | no | every triangle primitive of the default scene, node transforms applied; corners with bit-identical coordinates merged |
//!
//! Coordinates are taken as they are in the file (no unit conversion): this project's meshes
//! are in metres. Every loader checks, and names the file in the error: no faces, a NaN or
//! infinite vertex, a face index out of range. Watertightness is *not* required to load; it is
//! checked by [`crate::validate`](mod@crate::validate) and [`crate::solid::try_solid`].
//!
//! Start with [`load_mesh`] and [`save_mesh`].

mod gltf;
mod obj;
mod ply;
mod stl;

pub use obj::{read_obj_str, write_obj};
pub use ply::{PlyEncoding, PlyVertices, read_ply_vertices, write_ply};

use crate::error::GeomError;
use crate::parts::PartLabels;
use odg_core::Mesh;
use std::path::Path;

/// The formats by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshFormat {
    Obj,
    Ply,
    Stl,
    Gltf,
}

impl MeshFormat {
    /// The format of `path` by its (case-insensitive) extension.
    pub fn try_from_path(path: &Path) -> Result<Self, GeomError> {
        let extension = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        match extension.as_str() {
            "obj" => Ok(MeshFormat::Obj),
            "ply" => Ok(MeshFormat::Ply),
            "stl" => Ok(MeshFormat::Stl),
            "glb" | "gltf" => Ok(MeshFormat::Gltf),
            _ => Err(GeomError::UnknownFormat {
                path: path.to_path_buf(),
                extension,
            }),
        }
    }
}

/// A loaded mesh with the part labels the file carried (OBJ groups), if any.
#[derive(Clone, Debug)]
pub struct LoadedMesh {
    /// The triangles, in the file's units (metres for this project's files).
    pub mesh: Mesh,
    /// Per-face part labels, when the file had named groups.
    pub parts: Option<PartLabels>,
}

/// Loads a triangle mesh from `path`, picking the reader by extension.
///
/// Errors: [`GeomError::UnknownFormat`], [`GeomError::Read`], [`GeomError::Parse`],
/// [`GeomError::NoFaces`], [`GeomError::NonFiniteVertex`], [`GeomError::IndexOutOfRange`];
/// each names `path`.
pub fn load_mesh(path: &Path) -> Result<Mesh, GeomError> {
    load_mesh_with_parts(path).map(|m| m.mesh)
}

/// Like [`load_mesh`], also returning part labels from OBJ `g` groups.
pub fn load_mesh_with_parts(path: &Path) -> Result<LoadedMesh, GeomError> {
    let format = MeshFormat::try_from_path(path)?;
    let bytes = std::fs::read(path).map_err(|source| GeomError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    match format {
        MeshFormat::Obj => {
            let text = String::from_utf8_lossy(&bytes);
            obj::read_obj(&text, path)
        }
        MeshFormat::Ply => ply::read_ply(&bytes, path).map(|mesh| LoadedMesh { mesh, parts: None }),
        MeshFormat::Stl => stl::read_stl(&bytes, path).map(|mesh| LoadedMesh { mesh, parts: None }),
        MeshFormat::Gltf => {
            gltf::read_gltf(&bytes, path).map(|mesh| LoadedMesh { mesh, parts: None })
        }
    }
}

/// Writes `mesh` to `path` by extension: `.obj` (text) or `.ply` (binary little-endian).
/// Other extensions get [`GeomError::UnknownFormat`] (STL and glTF are read-only here).
/// The file is written under a temporary name and renamed, so a crash never leaves half a file.
pub fn save_mesh(path: &Path, mesh: &Mesh) -> Result<(), GeomError> {
    match MeshFormat::try_from_path(path)? {
        MeshFormat::Obj => write_obj(path, mesh, None),
        MeshFormat::Ply => write_ply(path, mesh, PlyEncoding::BinaryLittleEndian),
        MeshFormat::Stl | MeshFormat::Gltf => Err(GeomError::UnknownFormat {
            path: path.to_path_buf(),
            extension: format!(
                "{} (read-only here; write .obj or .ply)",
                path.extension().and_then(|e| e.to_str()).unwrap_or("")
            ),
        }),
    }
}

/// Shared checks of every reader: faces present, vertices finite, indices in range.
pub(crate) fn finish_mesh(
    what: &str,
    vertices: Vec<[f64; 3]>,
    faces: Vec<[i64; 3]>,
) -> Result<Mesh, GeomError> {
    if faces.is_empty() {
        return Err(GeomError::NoFaces { what: what.into() });
    }
    if let Some((index, v)) = vertices
        .iter()
        .enumerate()
        .find(|(_, v)| v.iter().any(|c| !c.is_finite()))
    {
        return Err(GeomError::NonFiniteVertex {
            what: what.into(),
            index,
            value: *v,
        });
    }
    let n = vertices.len();
    let mut out = Vec::with_capacity(faces.len());
    for (face, f) in faces.iter().enumerate() {
        if let Some(&index) = f
            .iter()
            .find(|&&k| k < 0 || k as usize >= n || k > u32::MAX as i64)
        {
            return Err(GeomError::IndexOutOfRange {
                what: what.into(),
                face,
                index,
                num_vertices: n,
            });
        }
        out.push([f[0] as u32, f[1] as u32, f[2] as u32]);
    }
    Ok(Mesh {
        vertices,
        faces: out,
    })
}

/// Writes `bytes` to `path` atomically (temporary name in the same folder, then rename).
pub(crate) fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), GeomError> {
    let err = |source| GeomError::Write {
        path: path.to_path_buf(),
        source,
    };
    let mut tmp_name = path.file_name().unwrap_or_default().to_os_string();
    tmp_name.push(".part");
    let tmp = path.with_file_name(tmp_name);
    std::fs::write(&tmp, bytes).map_err(err)?;
    std::fs::rename(&tmp, path).map_err(err)
}

/// Merges vertices with bit-identical coordinates (exact weld), remapping faces.
/// Used by the STL and glTF readers, whose files do not share corners between triangles.
pub(crate) fn merge_identical_vertices(
    vertices: &[[f64; 3]],
    faces: &mut [[i64; 3]],
) -> Vec<[f64; 3]> {
    let mut index_of = std::collections::HashMap::with_capacity(vertices.len());
    let mut merged = Vec::new();
    let remap: Vec<i64> = vertices
        .iter()
        .map(|v| {
            // -0.0 and 0.0 are the same point: normalise before hashing the bits.
            let key = v.map(|c| if c == 0.0 { 0u64 } else { c.to_bits() });
            *index_of.entry(key).or_insert_with(|| {
                merged.push(*v);
                merged.len() as i64 - 1
            })
        })
        .collect();
    for f in faces.iter_mut() {
        for k in f.iter_mut() {
            if *k >= 0 && (*k as usize) < remap.len() {
                *k = remap[*k as usize];
            }
        }
    }
    merged
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives::cube;

    #[test]
    fn unknown_extension_is_named() {
        let e = load_mesh(Path::new("/tmp/thing.xyz"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("/tmp/thing.xyz") && e.contains("unknown mesh format") && e.contains("xyz"),
            "{e}"
        );
        let e = load_mesh(Path::new("/tmp/no_extension"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown mesh format"), "{e}");
    }

    #[test]
    fn unreadable_file_is_named() {
        let e = load_mesh(Path::new("/nonexistent/dir/box.obj")).unwrap_err();
        assert!(matches!(e, GeomError::Read { .. }));
        assert!(e.to_string().contains("/nonexistent/dir/box.obj"), "{e}");
    }

    #[test]
    fn obj_and_ply_round_trip_through_files() {
        let dir = tempfile::tempdir().unwrap();
        let m = cube(0.05);
        for name in ["c.obj", "c.ply"] {
            let p = dir.path().join(name);
            save_mesh(&p, &m).unwrap();
            let back = load_mesh(&p).unwrap();
            assert_eq!(back.faces, m.faces, "{name}");
            for (a, b) in back.vertices.iter().zip(&m.vertices) {
                for k in 0..3 {
                    assert!((a[k] - b[k]).abs() < 1e-12, "{name}: {a:?} vs {b:?}");
                }
            }
        }
        let e = save_mesh(&dir.path().join("c.stl"), &m)
            .unwrap_err()
            .to_string();
        assert!(e.contains("read-only"), "{e}");
    }

    #[test]
    fn exact_merge_keeps_distinct_points_and_joins_equal_ones() {
        let v = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [-0.0, 0.0, 0.0],
            [1.0, 0.0, 1e-300],
        ];
        let mut f = vec![[0, 1, 2], [2, 3, 1]];
        let merged = merge_identical_vertices(&v, &mut f);
        assert_eq!(merged.len(), 3);
        assert_eq!(f, vec![[0, 1, 0], [0, 2, 1]]);
    }
}
