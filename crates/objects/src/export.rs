//! Writing an [`ObjectAsset`] to disk: the mesh as OBJ (with one `g <part>` group per part run,
//! so the labels survive a round trip through `odg-geom`) or binary PLY (geometry only), plus a
//! sidecar `<file>.parts.json` with the parts (roles, tasks, colours), the per-face labels, the
//! frame, size class and split.

use crate::asset::ObjectAsset;
use crate::error::ObjectsError;
use crate::part::PartInfo;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The sidecar written beside an exported mesh.
#[derive(Debug, Serialize)]
pub struct PartsSidecar<'a> {
    /// Object id.
    pub id: &'a str,
    /// Category.
    pub category: &'a str,
    /// Canonical frame description.
    pub canonical_frame: &'a str,
    /// Units of the mesh file.
    pub units: &'static str,
    /// Parts.
    pub parts: &'a [PartInfo],
    /// Part index per face, in the file's face order.
    pub face_parts: &'a [u16],
    /// Size class.
    pub size_class: Option<crate::size_class::SizeClass>,
    /// Split.
    pub split: Option<crate::split::Split>,
}

/// Where the sidecar of `mesh_path` goes (`x.obj` → `x.obj.parts.json`).
pub fn sidecar_path(mesh_path: &Path) -> PathBuf {
    let mut s = mesh_path.as_os_str().to_owned();
    s.push(".parts.json");
    PathBuf::from(s)
}

/// Writes `asset` to `path` (`.obj` or `.ply`, by extension) and its sidecar. Returns the
/// sidecar's path.
pub fn write_asset(asset: &ObjectAsset, path: &Path) -> Result<PathBuf, ObjectsError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let wrap = |e: odg_geom::GeomError| ObjectsError::MeshLoad {
        path: path.to_path_buf(),
        reason: format!("writing failed: {e}"),
    };
    match ext.as_str() {
        "obj" => {
            let labels = odg_geom::PartLabels::try_new(
                asset.parts.iter().map(|p| p.name.clone()).collect(),
                asset.face_parts.clone(),
                asset.mesh.faces.len(),
            )
            .map_err(wrap)?;
            odg_geom::io::write_obj(path, &asset.mesh, Some(&labels)).map_err(wrap)?;
        }
        "ply" => odg_geom::io::write_ply(
            path,
            &asset.mesh,
            odg_geom::io::PlyEncoding::BinaryLittleEndian,
        )
        .map_err(wrap)?,
        other => {
            return Err(ObjectsError::MeshLoad {
                path: path.to_path_buf(),
                reason: format!("cannot export to .{other}: use .obj or .ply"),
            });
        }
    }
    let side = sidecar_path(path);
    let json = serde_json::to_string_pretty(&PartsSidecar {
        id: &asset.id,
        category: &asset.category,
        canonical_frame: &asset.canonical_frame,
        units: "metres",
        parts: &asset.parts,
        face_parts: &asset.face_parts,
        size_class: asset.size_class,
        split: asset.split,
    })
    .expect("the sidecar serialises");
    std::fs::write(&side, json).map_err(|source| ObjectsError::Io {
        path: side.clone(),
        source,
    })?;
    Ok(side)
}
