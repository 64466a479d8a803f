//! Part labels from a labelled point cloud beside a mesh (a scan's per-point segmentation):
//! a PLY property holds a label value per point, and a small manifest maps each value to a
//! part with its role.
//!
//! ```json
//! {
//!   "property": "segmentation",
//!   "parts": [
//!     {"label": 1, "name": "handle", "role": "use", "affords": ["pour water from the mug"]},
//!     {"label": 2, "name": "body"}
//!   ]
//! }
//! ```
//!
//! `role` (`use`, `avoid`, `neutral`) and `affords` may be left out for a part the built-in
//! category has under the same name: its role and tasks are taken. Several labels may map to
//! one part name. Every label value in the cloud must be listed.

use crate::category::CategorySpec;
use crate::error::ObjectsError;
use crate::import::GivenLabels;
use crate::part::{PartInfo, PartRole};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ManifestFile {
    property: String,
    parts: Vec<ManifestPart>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ManifestPart {
    label: i64,
    name: String,
    #[serde(default)]
    role: Option<PartRole>,
    #[serde(default)]
    affords: Option<Vec<String>>,
    #[serde(default)]
    colour_rgb: Option<[u8; 3]>,
}

/// A read label manifest: the PLY property, the parts, and each label value's part index.
#[derive(Clone, Debug, PartialEq)]
pub struct LabelManifest {
    /// The vertex property of the cloud holding the labels.
    pub property: String,
    /// Parts, in first-mention order.
    pub parts: Vec<PartInfo>,
    /// Label value → index into `parts`.
    pub part_of_label: BTreeMap<i64, u16>,
}

/// Distinct colours for parts the built-in category does not colour.
const PALETTE: [[u8; 3]; 6] = [
    [200, 60, 60],
    [60, 120, 200],
    [70, 170, 90],
    [220, 180, 50],
    [150, 80, 180],
    [80, 190, 190],
];

/// Reads a label manifest (module docs); `builtin` fills roles, tasks and colours by part name.
pub fn read_label_manifest(
    path: &Path,
    builtin: Option<&CategorySpec>,
) -> Result<LabelManifest, ObjectsError> {
    let bad = |reason: String| ObjectsError::Manifest {
        path: path.to_path_buf(),
        reason,
    };
    let text = std::fs::read_to_string(path).map_err(|source| ObjectsError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let file: ManifestFile = serde_json::from_str(&text).map_err(|e| bad(e.to_string()))?;
    if file.parts.is_empty() {
        return Err(bad(
            "\"parts\" is empty: map at least one label to a part".into()
        ));
    }
    let mut parts: Vec<PartInfo> = Vec::new();
    let mut part_of_label = BTreeMap::new();
    for (i, p) in file.parts.iter().enumerate() {
        let name = p.name.trim();
        if name.is_empty() {
            return Err(bad(format!("parts[{i}]: \"name\" is empty")));
        }
        let known = builtin.and_then(|c| c.parts.iter().find(|d| d.name == name));
        let role = match (p.role, known) {
            (Some(r), _) => r,
            (None, Some(d)) => d.role,
            (None, None) => {
                return Err(bad(format!(
                    "parts[{i}] ({name}): no \"role\" (use, avoid or neutral), and the category has no part of that name to take it from"
                )));
            }
        };
        let index = match parts.iter().position(|q| q.name == name) {
            Some(j) => {
                if parts[j].role != role {
                    return Err(bad(format!(
                        "parts[{i}] ({name}): role {role:?}, but an earlier entry gave {:?}",
                        parts[j].role
                    )));
                }
                j
            }
            None => {
                parts.push(PartInfo {
                    name: name.to_string(),
                    role,
                    affords: p
                        .affords
                        .clone()
                        .or_else(|| {
                            known.map(|d| d.affords.iter().map(|t| t.to_string()).collect())
                        })
                        .unwrap_or_default(),
                    colour_rgb: p
                        .colour_rgb
                        .or(known.map(|d| d.colour_rgb))
                        .unwrap_or(PALETTE[parts.len() % PALETTE.len()]),
                });
                parts.len() - 1
            }
        };
        if part_of_label.insert(p.label, index as u16).is_some() {
            return Err(bad(format!(
                "parts[{i}]: label {} is listed twice",
                p.label
            )));
        }
    }
    Ok(LabelManifest {
        property: file.property,
        parts,
        part_of_label,
    })
}

/// Reads the labelled cloud `cloud` (PLY, the mesh file's frame and units) under `manifest`:
/// the points and each point's part, for [`crate::import::import_mesh_file`]. A label value
/// the manifest does not list is refused with how many points carry it.
pub fn read_labelled_cloud(
    cloud: &Path,
    manifest: &LabelManifest,
) -> Result<GivenLabels, ObjectsError> {
    let v = odg_geom::io::read_ply_vertices(cloud, &[manifest.property.as_str()]).map_err(|e| {
        ObjectsError::MeshLoad {
            path: cloud.to_path_buf(),
            reason: e.to_string(),
        }
    })?;
    let values = &v.values[0];
    let mut unknown: BTreeMap<i64, usize> = BTreeMap::new();
    let mut labels = Vec::with_capacity(values.len());
    for (i, &x) in values.iter().enumerate() {
        if !x.is_finite() || x.fract() != 0.0 {
            return Err(ObjectsError::MeshLoad {
                path: cloud.to_path_buf(),
                reason: format!(
                    "point {i}: {} = {x} is not a whole number (a part label)",
                    manifest.property
                ),
            });
        }
        match manifest.part_of_label.get(&(x as i64)) {
            Some(&p) => labels.push(p),
            None => *unknown.entry(x as i64).or_default() += 1,
        }
    }
    if !unknown.is_empty() {
        let list: Vec<String> = unknown
            .iter()
            .map(|(l, n)| format!("{l} ({n} points)"))
            .collect();
        return Err(ObjectsError::MeshLoad {
            path: cloud.to_path_buf(),
            reason: format!(
                "{} values not in the label manifest: {}; map each to a part",
                manifest.property,
                list.join(", ")
            ),
        });
    }
    Ok(GivenLabels::PerPoint {
        points: v.points,
        labels,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roles_and_tasks_come_from_the_manifest_or_the_builtin_part_of_that_name() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("labels.json");
        std::fs::write(
            &path,
            r#"{"property": "segmentation", "parts": [
                {"label": 1, "name": "handle"},
                {"label": 2, "name": "body"},
                {"label": 3, "name": "body"},
                {"label": 4, "name": "sticker", "role": "neutral"}]}"#,
        )
        .unwrap();
        let mug = crate::find_category("mug").unwrap();
        let m = read_label_manifest(&path, Some(&mug)).unwrap();
        assert_eq!(m.property, "segmentation");
        let names: Vec<&str> = m.parts.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["handle", "body", "sticker"]);
        assert_eq!(m.parts[0].role, PartRole::Use);
        assert!(!m.parts[0].affords.is_empty(), "the mug handle's tasks");
        assert_eq!(m.part_of_label[&3], 1);
        // Without a category, a part without a role is refused, naming it.
        let e = read_label_manifest(&path, None).unwrap_err().to_string();
        assert!(e.contains("parts[0] (handle)") && e.contains("role"), "{e}");
        std::fs::write(&path, r#"{"property": "s", "parts": [{"label": 1, "name": "a", "role": "use"}, {"label": 1, "name": "b", "role": "use"}]}"#).unwrap();
        let e = read_label_manifest(&path, None).unwrap_err().to_string();
        assert!(e.contains("label 1 is listed twice"), "{e}");
    }

    #[test]
    fn an_unlisted_label_is_refused_with_its_count() {
        let dir = tempfile::tempdir().unwrap();
        let cloud = dir.path().join("c.ply");
        std::fs::write(
            &cloud,
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nproperty int segmentation\nend_header\n0 0 0 1\n1 0 0 7\n0 1 0 7\n",
        )
        .unwrap();
        let manifest = LabelManifest {
            property: "segmentation".into(),
            parts: vec![crate::import::whole_object_part()],
            part_of_label: BTreeMap::from([(1, 0)]),
        };
        let e = read_labelled_cloud(&cloud, &manifest)
            .unwrap_err()
            .to_string();
        assert!(e.contains("7 (2 points)") && e.contains("c.ply"), "{e}");
        let mut all = manifest.clone();
        all.part_of_label.insert(7, 0);
        let GivenLabels::PerPoint { points, labels } = read_labelled_cloud(&cloud, &all).unwrap()
        else {
            panic!("per-point labels expected")
        };
        assert_eq!(points.len(), 3);
        assert_eq!(labels, vec![0, 0, 0]);
    }
}
