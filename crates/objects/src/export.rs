//! Writing an [`ObjectAsset`] to disk: the mesh as OBJ (with one `g <part>` group per part run,
//! so the labels survive a round trip through `odg-geom`) or binary PLY (geometry only), plus a
//! sidecar `<file>.parts.json` with the parts (roles, tasks, colours), the per-face labels, the
//! frame, size class and split.

use crate::asset::ObjectAsset;
use crate::error::ObjectsError;
use crate::part::PartInfo;
use serde::{Deserialize, Serialize};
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

/// A sidecar as read back ([`read_sidecar`]): what a labelled mesh file's parts are.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartsRecord {
    pub id: String,
    pub category: String,
    pub canonical_frame: String,
    pub units: String,
    pub parts: Vec<PartInfo>,
    pub face_parts: Vec<u16>,
    pub size_class: Option<crate::size_class::SizeClass>,
    pub split: Option<crate::split::Split>,
}

/// Reads the sidecar of `mesh_path` when there is one (`None` otherwise) and checks it
/// against the mesh's `num_faces`: one label per face, each naming one of its parts, metres.
pub fn read_sidecar(
    mesh_path: &Path,
    num_faces: usize,
) -> Result<Option<PartsRecord>, ObjectsError> {
    let side = sidecar_path(mesh_path);
    if !side.exists() {
        return Ok(None);
    }
    let bad = |reason: String| ObjectsError::Manifest {
        path: side.clone(),
        reason,
    };
    let text = std::fs::read_to_string(&side).map_err(|source| ObjectsError::Io {
        path: side.clone(),
        source,
    })?;
    let record: PartsRecord = serde_json::from_str(&text).map_err(|e| bad(e.to_string()))?;
    if record.units != "metres" {
        return Err(bad(format!(
            "units {:?}; expected \"metres\"",
            record.units
        )));
    }
    if record.face_parts.len() != num_faces {
        return Err(bad(format!(
            "{} face labels for the {num_faces} faces of {}; the sidecar belongs to another mesh",
            record.face_parts.len(),
            mesh_path.display()
        )));
    }
    if let Some((face, p)) = record
        .face_parts
        .iter()
        .enumerate()
        .find(|(_, p)| **p as usize >= record.parts.len())
    {
        return Err(bad(format!(
            "face {face} has part {p}, but there are {} parts",
            record.parts.len()
        )));
    }
    Ok(Some(record))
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_written_sidecar_reads_back_and_a_foreign_mesh_is_refused() {
        let asset = crate::ObjectPool::builtin().asset("mug/000").unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("mug.obj");
        write_asset(&asset, &path).unwrap();
        let back = read_sidecar(&path, asset.mesh.faces.len())
            .unwrap()
            .unwrap();
        assert_eq!(back.parts, asset.parts);
        assert_eq!(back.face_parts, asset.face_parts);
        assert_eq!(back.category, "mug");
        let e = read_sidecar(&path, asset.mesh.faces.len() + 1)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("mug.obj.parts.json") && e.contains("another mesh"),
            "{e}"
        );
        assert!(
            read_sidecar(&dir.path().join("none.obj"), 3)
                .unwrap()
                .is_none()
        );
    }
}
