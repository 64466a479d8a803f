//! The Omni6DPose layout:
//!
//! ```text
//! <root>/Meta/obj_meta.json                      class_list + instance_dict
//! <root>/PAM/object_meshes/<object_id>/Aligned.obj
//! ```
//!
//! `obj_meta.json` holds `class_list` (`[{name, label, instance_ids}]`) and `instance_dict`
//! (`{<object_id>: {object_id, name, obj_path, class_name, dimensions, tag}}`). `dimensions`
//! are the object's extents; Omni6DPose lists them in millimetres, so a list whose norm
//! exceeds 3 is read as millimetres, otherwise as metres, and the mesh's units are matched to
//! them. `tag.datatype` (`train` / `test`) gives the split; a single-entry `tag.upAxis` is
//! turned to +z. Meshes carry no part labels: each object is one neutral part. Unknown fields
//! are ignored (the real files carry more).

use super::{ImportConfig, ImportTarget, Units, assign_imported_size_classes, import_mesh_file};
use crate::asset::ObjectAsset;
use crate::category::{Exposure, Functionality, find_category};
use crate::error::ObjectsError;
use crate::size_class::SizeClassConfig;
use crate::split::Split;
use serde::Deserialize;
use serde::de::{MapAccess, Visitor};
use std::path::Path;

/// One `class_list` entry.
#[derive(Clone, Debug, Deserialize)]
pub struct ClassEntry {
    /// Class name.
    pub name: String,
    /// Numeric label.
    #[serde(default)]
    pub label: Option<i64>,
    /// Instances of the class.
    #[serde(default)]
    pub instance_ids: Vec<String>,
}

/// `tag` of an instance (only the fields used).
#[derive(Clone, Debug, Default, Deserialize)]
pub struct InstanceTag {
    /// `train` or `test`.
    #[serde(default)]
    pub datatype: Option<String>,
    /// Up axis of the mesh, e.g. `["y"]`.
    #[serde(default, rename = "upAxis")]
    pub up_axis: Option<Vec<String>>,
}

/// One `instance_dict` entry.
#[derive(Clone, Debug, Deserialize)]
pub struct InstanceMeta {
    /// Object id (equal to its key).
    pub object_id: String,
    /// Instance name.
    #[serde(default)]
    pub name: String,
    /// Mesh path as listed (informational; the layout path is used).
    #[serde(default)]
    pub obj_path: String,
    /// Class name (must be in `class_list`).
    pub class_name: String,
    /// Extents (see the module docs for units).
    pub dimensions: [f64; 3],
    /// Tag.
    #[serde(default)]
    pub tag: InstanceTag,
}

/// `instance_dict` with its keys in file order and duplicate keys kept (serde_json's map
/// would silently keep the last).
#[derive(Clone, Debug)]
pub struct InstanceDict(pub Vec<(String, InstanceMeta)>);

impl<'de> Deserialize<'de> for InstanceDict {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = InstanceDict;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a map from object id to instance metadata")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<InstanceDict, A::Error> {
                let mut out = Vec::new();
                while let Some((k, v)) = m.next_entry::<String, InstanceMeta>()? {
                    out.push((k, v));
                }
                Ok(InstanceDict(out))
            }
        }
        d.deserialize_map(V)
    }
}

/// `Meta/obj_meta.json`.
#[derive(Clone, Debug, Deserialize)]
pub struct ObjMeta {
    /// Classes.
    pub class_list: Vec<ClassEntry>,
    /// Instances.
    pub instance_dict: InstanceDict,
}

/// Reads and checks `Meta/obj_meta.json` under `root`.
pub fn read_obj_meta(root: &Path) -> Result<ObjMeta, ObjectsError> {
    let path = root.join("Meta/obj_meta.json");
    let text = std::fs::read_to_string(&path).map_err(|source| ObjectsError::Io {
        path: path.clone(),
        source,
    })?;
    let meta: ObjMeta = serde_json::from_str(&text).map_err(|e| ObjectsError::Manifest {
        path: path.clone(),
        reason: e.to_string(),
    })?;
    if meta.instance_dict.0.is_empty() {
        return Err(ObjectsError::EmptyManifest { path });
    }
    for (i, (key, inst)) in meta.instance_dict.0.iter().enumerate() {
        if let Some(first) = meta.instance_dict.0[..i].iter().position(|(k, _)| k == key) {
            return Err(ObjectsError::DuplicateId {
                path,
                id: key.clone(),
                first,
                second: i,
            });
        }
        if &inst.object_id != key {
            return Err(ObjectsError::Manifest {
                path,
                reason: format!(
                    "instance_dict key {key:?} holds object_id {:?}; they must match",
                    inst.object_id
                ),
            });
        }
        if !meta.class_list.iter().any(|c| c.name == inst.class_name) {
            return Err(ObjectsError::UnknownCategory {
                name: inst.class_name.clone(),
                context: Some(format!("{} instance {key:?}", path.display())),
                known: crate::category::closest_names(
                    &inst.class_name,
                    meta.class_list.iter().map(|c| c.name.as_str()),
                ),
            });
        }
        if inst.dimensions.iter().any(|d| !(d.is_finite() && *d > 0.0)) {
            return Err(ObjectsError::Manifest {
                path,
                reason: format!(
                    "instance {key:?}: dimensions {:?} must be three positive numbers",
                    inst.dimensions
                ),
            });
        }
    }
    Ok(meta)
}

/// Imports every instance of the Omni6DPose tree at `root`.
pub fn import_omni6dpose(
    root: &Path,
    config: &ImportConfig,
    size_classes: &SizeClassConfig,
) -> Result<Vec<ObjectAsset>, ObjectsError> {
    let meta = read_obj_meta(root)?;
    let mut out = Vec::new();
    for (key, inst) in &meta.instance_dict.0 {
        let mesh_path = root.join("PAM/object_meshes").join(key).join("Aligned.obj");
        if !mesh_path.is_file() {
            return Err(ObjectsError::MeshLoad {
                path: mesh_path,
                reason: format!(
                    "instance {key:?} has no mesh at the layout's path (obj_path lists {:?})",
                    inst.obj_path
                ),
            });
        }
        let norm = inst.dimensions.iter().map(|d| d * d).sum::<f64>().sqrt();
        let expected = if norm > 3.0 { norm * 1e-3 } else { norm };
        let builtin = find_category(&inst.class_name);
        let split = match inst.tag.datatype.as_deref() {
            Some("train") => Some(Split::Train),
            Some("test") => Some(Split::Test),
            _ => None,
        };
        let up_axis = inst
            .tag
            .up_axis
            .as_ref()
            .filter(|a| a.len() == 1)
            .map(|a| a[0].clone());
        let target = ImportTarget {
            id: key.clone(),
            category: inst.class_name.clone(),
            functionality: builtin
                .map(|b| b.functionality)
                .unwrap_or(Functionality::NonFunctional),
            exposure: builtin.map(|b| b.exposure).unwrap_or(Exposure::Seen),
            parts: vec![],
            canonical_frame: "Omni6DPose category frame, turned z up and centred".into(),
            units: Units::Auto,
            expected_bbox_diagonal_m: Some(expected),
            up_axis,
            split,
            keep_frame: false,
        };
        out.push(import_mesh_file(&mesh_path, &target, None, config)?);
    }
    assign_imported_size_classes(&mut out, size_classes);
    Ok(out)
}
