//! A folder of meshes with a JSON manifest (`manifest.json`), documented in docs/OBJECTS.md:
//!
//! ```json
//! {
//!   "categories": [{ "name": "ladle", "functionality": "functional", "exposure": "seen",
//!                    "canonical_frame": "long axis along x",
//!                    "parts": [{ "name": "handle", "role": "use", "affords": ["scoop soup"],
//!                                "colour_rgb": [40, 40, 40] }] }],
//!   "objects": [{ "id": "ladle_a", "category": "ladle", "mesh": "ladle_a.obj",
//!                 "units": "mm", "face_parts": [0, 0, 1] }]
//! }
//! ```
//!
//! A category is a built-in one (its parts apply) or one declared under `categories`. Part
//! labels: `face_parts` (one per face) or `vertex_parts` (one per vertex), indices into the
//! category's parts; or OBJ groups named like the parts; or none (one neutral part `object`).

use super::{
    GivenLabels, ImportConfig, ImportTarget, Units, assign_imported_size_classes, import_mesh_file,
};
use crate::asset::ObjectAsset;
use crate::category::{Exposure, Functionality, builtin_categories};
use crate::error::ObjectsError;
use crate::part::PartInfo;
use crate::size_class::SizeClassConfig;
use crate::split::Split;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// A category declared in a manifest.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ManifestCategory {
    /// Name (must not shadow a built-in category).
    pub name: String,
    /// Functional or not.
    pub functionality: Functionality,
    /// Seen or unseen.
    pub exposure: Exposure,
    /// Canonical frame description.
    #[serde(default)]
    pub canonical_frame: String,
    /// Parts (at least one).
    pub parts: Vec<PartInfo>,
}

/// One object of a manifest.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ManifestObject {
    /// Unique id.
    pub id: String,
    /// Category name (built-in or declared).
    pub category: String,
    /// Mesh path, relative to the manifest's folder.
    pub mesh: PathBuf,
    /// Units of the mesh file. Default `auto`.
    #[serde(default)]
    pub units: Units,
    /// Up axis of the file, turned to +z. Default z.
    #[serde(default)]
    pub up_axis: Option<String>,
    /// Split. Default: none assigned.
    #[serde(default)]
    pub split: Option<Split>,
    /// One part index per face.
    #[serde(default)]
    pub face_parts: Option<Vec<u16>>,
    /// One part index per vertex.
    #[serde(default)]
    pub vertex_parts: Option<Vec<u16>>,
}

/// The manifest file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Categories beyond the built-in ones.
    #[serde(default)]
    pub categories: Vec<ManifestCategory>,
    /// Objects.
    pub objects: Vec<ManifestObject>,
}

/// Reads and checks a manifest (ids unique, categories known, label fields exclusive) without
/// loading meshes.
pub fn read_manifest(path: &Path) -> Result<Manifest, ObjectsError> {
    let text = std::fs::read_to_string(path).map_err(|source| ObjectsError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let m: Manifest = serde_json::from_str(&text).map_err(|e| ObjectsError::Manifest {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })?;
    if m.objects.is_empty() {
        return Err(ObjectsError::EmptyManifest {
            path: path.to_path_buf(),
        });
    }
    let builtin = builtin_categories();
    for (i, c) in m.categories.iter().enumerate() {
        if builtin.iter().any(|b| b.name == c.name) {
            return Err(ObjectsError::Manifest {
                path: path.to_path_buf(),
                reason: format!(
                    "categories[{i}]: {:?} is a built-in category; use it without declaring it, or choose another name",
                    c.name
                ),
            });
        }
        if c.parts.is_empty() {
            return Err(ObjectsError::Manifest {
                path: path.to_path_buf(),
                reason: format!("categories[{i}] ({:?}) declares no parts", c.name),
            });
        }
    }
    for (i, o) in m.objects.iter().enumerate() {
        if let Some(first) = m.objects[..i].iter().position(|p| p.id == o.id) {
            return Err(ObjectsError::DuplicateId {
                path: path.to_path_buf(),
                id: o.id.clone(),
                first,
                second: i,
            });
        }
        let known = builtin.iter().any(|b| b.name == o.category)
            || m.categories.iter().any(|c| c.name == o.category);
        if !known {
            let mut names: Vec<&str> = builtin.iter().map(|b| b.name).collect();
            names.extend(m.categories.iter().map(|c| c.name.as_str()));
            return Err(ObjectsError::UnknownCategory {
                name: o.category.clone(),
                context: Some(format!("{} objects[{i}] ({:?})", path.display(), o.id)),
                known: crate::category::closest_names(&o.category, names.into_iter()),
            });
        }
        if o.face_parts.is_some() && o.vertex_parts.is_some() {
            return Err(ObjectsError::InconsistentLabels {
                path: path.to_path_buf(),
                id: o.id.clone(),
                reason: "both face_parts and vertex_parts are given; give one".into(),
            });
        }
    }
    Ok(m)
}

/// Imports every object of the manifest at `manifest_path` (meshes relative to its folder);
/// size classes are assigned per category among the imported objects.
pub fn import_manifest(
    manifest_path: &Path,
    config: &ImportConfig,
    size_classes: &SizeClassConfig,
) -> Result<Vec<ObjectAsset>, ObjectsError> {
    let m = read_manifest(manifest_path)?;
    let folder = manifest_path.parent().unwrap_or(Path::new("."));
    let builtin = builtin_categories();
    let mut out = Vec::with_capacity(m.objects.len());
    for o in &m.objects {
        let (functionality, exposure, parts, frame) =
            match builtin.iter().find(|b| b.name == o.category) {
                Some(b) => (
                    b.functionality,
                    b.exposure,
                    b.parts.iter().map(PartInfo::from).collect(),
                    b.canonical_frame.to_string(),
                ),
                None => {
                    let c = m
                        .categories
                        .iter()
                        .find(|c| c.name == o.category)
                        .expect("read_manifest checked the category");
                    (
                        c.functionality,
                        c.exposure,
                        c.parts.clone(),
                        c.canonical_frame.clone(),
                    )
                }
            };
        let target = ImportTarget {
            id: o.id.clone(),
            category: o.category.clone(),
            functionality,
            exposure,
            parts,
            canonical_frame: frame,
            units: o.units,
            expected_bbox_diagonal_m: None,
            up_axis: o.up_axis.clone(),
            split: o.split,
            keep_frame: false,
        };
        let labels = match (&o.face_parts, &o.vertex_parts) {
            (Some(f), _) => Some(GivenLabels::PerFace(f.clone())),
            (_, Some(v)) => Some(GivenLabels::PerVertex(v.clone())),
            _ => None,
        };
        out.push(import_mesh_file(
            &folder.join(&o.mesh),
            &target,
            labels.as_ref(),
            config,
        )?);
    }
    assign_imported_size_classes(&mut out, size_classes);
    Ok(out)
}
