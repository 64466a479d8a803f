//! Mesh files for MJCF `<mesh>` assets: STL (binary and ASCII) and Wavefront OBJ.
//!
//! Every loader checks what it reads: a parse error, a NaN or infinite vertex, a face index
//! out of range, or a file without faces is an error naming the file.

mod obj;
mod stl;

/// Vertices and triangles as a parser returns them, before validation.
pub(crate) type RawMesh = (Vec<[f64; 3]>, Vec<[u32; 3]>);

use crate::error::HandError;
use odg_core::Mesh;
use std::path::Path;

/// Reads a mesh file by its extension (`.stl`, `.obj`; case-insensitive).
pub fn read_mesh_file(path: &Path) -> Result<Mesh, HandError> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let bytes = std::fs::read(path).map_err(|source| HandError::MeshRead {
        path: path.to_path_buf(),
        source,
    })?;
    let (vertices, faces) = match ext.as_str() {
        "stl" => stl::parse(&bytes),
        "obj" => obj::parse(&bytes),
        other => Err(format!(
            "unsupported mesh format \".{other}\" (this loader reads .stl and .obj)"
        )),
    }
    .map_err(|message| HandError::MeshInvalid {
        path: path.to_path_buf(),
        message,
    })?;
    checked_mesh(vertices, faces).map_err(|message| HandError::MeshInvalid {
        path: path.to_path_buf(),
        message,
    })
}

/// Builds a mesh, rejecting NaN vertices, out-of-range indices and empty face lists.
pub(crate) fn checked_mesh(vertices: Vec<[f64; 3]>, faces: Vec<[u32; 3]>) -> Result<Mesh, String> {
    if faces.is_empty() {
        return Err("the mesh has no faces".into());
    }
    Mesh::try_new(vertices, faces).map_err(|e| e.to_string())
}
