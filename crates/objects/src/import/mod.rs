//! Importers of real meshes: a folder with a manifest ([`manifest`]), the Omni6DPose layout
//! ([`omni6dpose`]), and single files such as the YCB scans ([`import_mesh_file`]).
//!
//! Every imported mesh goes through the same steps, each recorded in
//! [`AssetSource::Imported::repairs`](crate::asset::AssetSource) and logged (`log::info!`):
//! 1. load (OBJ, PLY, STL, GLB via `odg-geom`); OBJ `g` groups may carry part labels;
//! 2. units: given (`m`, `cm`, `mm`), or detected from the bounding diagonal (`auto`: 0.01–3 in
//!    file units means metres, 10–3000 means millimetres; anything else is refused as
//!    ambiguous), or matched to known dimensions (Omni6DPose);
//! 3. optional up-axis change to z up;
//! 4. recentring: the bounding-box centre moves to the origin (not with
//!    [`ImportTarget::keep_frame`]: the file's frame is kept, in metres);
//! 5. solid check: weld vertices closer than 1 µm and drop collapsed faces; a closed,
//!    consistently wound mesh is kept (flipped if inward); anything else is re-meshed into a
//!    watertight solid ([`repair`]) or rejected with [`ObjectsError::Unrepairable`].

pub mod cloud_labels;
pub mod manifest;
pub mod omni6dpose;
pub mod repair;

use crate::asset::{AssetSource, ObjectAsset, max_diagonal_of_points};
use crate::category::{Exposure, Functionality};
use crate::error::ObjectsError;
use crate::part::{PartInfo, PartRole};
use crate::split::Split;
use odg_core::Mesh;
use odg_core::math::{Point3, Real, Vec3};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Units of a mesh file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Units {
    /// Detect from the bounding diagonal (see the module docs).
    #[default]
    Auto,
    /// Metres.
    M,
    /// Centimetres.
    Cm,
    /// Millimetres.
    Mm,
}

impl Units {
    fn scale(self) -> Option<Real> {
        match self {
            Units::Auto => None,
            Units::M => Some(1.0),
            Units::Cm => Some(0.01),
            Units::Mm => Some(0.001),
        }
    }
}

/// Settings of the import pipeline.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ImportConfig {
    /// Re-meshing cell = max diagonal / this, clamped to `[min_repair_cell_m, max_repair_cell_m]`.
    /// Default 120.
    pub repair_cells_per_diagonal: Real,
    /// Smallest re-meshing cell, metres. Default 0.0015.
    pub min_repair_cell_m: Real,
    /// Largest re-meshing cell, metres. Default 0.004.
    pub max_repair_cell_m: Real,
    /// Vertices closer than this are merged before the solid check, metres. Default 1e-6.
    pub weld_tolerance_m: Real,
}

impl Default for ImportConfig {
    fn default() -> Self {
        ImportConfig {
            repair_cells_per_diagonal: 120.0,
            min_repair_cell_m: 0.0015,
            max_repair_cell_m: 0.004,
            weld_tolerance_m: 1e-6,
        }
    }
}

/// What an imported object is, besides its mesh.
#[derive(Clone, Debug)]
pub struct ImportTarget {
    /// Object id.
    pub id: String,
    /// Category name.
    pub category: String,
    /// Functional or not.
    pub functionality: Functionality,
    /// Seen or unseen.
    pub exposure: Exposure,
    /// Parts the labels index. Empty: the object gets one neutral part `object`.
    pub parts: Vec<PartInfo>,
    /// Canonical frame description.
    pub canonical_frame: String,
    /// Units of the file.
    pub units: Units,
    /// Known size (diagonal of the bounding box, metres) to match the units against.
    pub expected_bbox_diagonal_m: Option<Real>,
    /// Axis of the file that is "up" (`x`, `y`, `z`, `-x`, `-y`, `-z`); turned to +z.
    pub up_axis: Option<String>,
    /// Split, where the source says.
    pub split: Option<Split>,
    /// Keep the file's origin and axes (no recentring): the imported object frame is the
    /// file's, in metres, so that grasps made on it are in the frame the user gave.
    pub keep_frame: bool,
}

/// Part labels given beside a mesh.
#[derive(Clone, Debug, PartialEq)]
pub enum GivenLabels {
    /// One part index per face.
    PerFace(Vec<u16>),
    /// One part index per vertex; a face takes the majority of its corners (ties: the lowest
    /// part index).
    PerVertex(Vec<u16>),
    /// A labelled point cloud beside the mesh (a scan's per-point segmentation), in the mesh
    /// file's frame and units: each vertex takes the label of its nearest point, then each
    /// face the majority of its corners as for [`GivenLabels::PerVertex`].
    PerPoint {
        /// Point coordinates, file units.
        points: Vec<[f64; 3]>,
        /// Part index per point.
        labels: Vec<u16>,
    },
}

/// A labelled cloud farther from the mesh than this share of the mesh's bounding diagonal
/// (median over the vertices) is refused: it is in another frame or unit.
pub const MAX_CLOUD_OFFSET_SHARE: Real = 0.05;

/// The single part of an unlabelled import.
pub fn whole_object_part() -> PartInfo {
    PartInfo {
        name: "object".into(),
        role: PartRole::Neutral,
        affords: vec![],
        colour_rgb: [160, 160, 160],
    }
}

fn diag(mesh: &Mesh) -> Real {
    mesh.aabb().map(|(lo, hi)| (hi - lo).norm()).unwrap_or(0.0)
}

/// Decides the metres-per-file-unit scale. `repairs` gets a line when it was detected.
fn resolve_scale(
    path: &Path,
    mesh: &Mesh,
    target: &ImportTarget,
    repairs: &mut Vec<String>,
) -> Result<Real, ObjectsError> {
    if let Some(s) = target.units.scale() {
        if s != 1.0 {
            repairs.push(format!("scaled by {s} (units given as {:?})", target.units));
        }
        return Ok(s);
    }
    let d = diag(mesh);
    if let Some(expected) = target.expected_bbox_diagonal_m {
        let candidates = [
            (1.0, "metres"),
            (0.01, "centimetres"),
            (0.001, "millimetres"),
        ];
        let (s, name) = candidates
            .iter()
            .copied()
            .min_by(|a, b| {
                (d * a.0 / expected)
                    .ln()
                    .abs()
                    .total_cmp(&(d * b.0 / expected).ln().abs())
            })
            .expect("three candidates");
        let ratio = d * s / expected;
        if !(0.67..=1.5).contains(&ratio) {
            return Err(ObjectsError::InconsistentLabels {
                path: path.to_path_buf(),
                id: target.id.clone(),
                reason: format!(
                    "the mesh's bounding diagonal ({d:.4} file units) matches the listed dimensions ({expected:.4} m) in no unit (best: {name}, off by a factor {ratio:.2})"
                ),
            });
        }
        if s != 1.0 {
            repairs.push(format!(
                "file units detected as {name} (matched to the listed dimensions); scaled by {s}"
            ));
        }
        return Ok(s);
    }
    if (0.01..=3.0).contains(&d) {
        Ok(1.0)
    } else if (10.0..=3000.0).contains(&d) {
        repairs.push(format!(
            "file units detected as millimetres (bounding diagonal {d:.1}); scaled by 0.001"
        ));
        Ok(0.001)
    } else {
        Err(ObjectsError::AmbiguousUnits {
            path: path.to_path_buf(),
            diagonal: d,
        })
    }
}

fn up_rotation(
    path: &Path,
    id: &str,
    axis: &str,
) -> Result<Option<odg_core::math::UnitQuat>, ObjectsError> {
    let v = match axis.trim().to_ascii_lowercase().as_str() {
        "z" | "+z" => return Ok(None),
        "x" | "+x" => Vec3::x(),
        "y" | "+y" => Vec3::y(),
        "-x" => -Vec3::x(),
        "-y" => -Vec3::y(),
        "-z" => -Vec3::z(),
        other => {
            return Err(ObjectsError::Manifest {
                path: path.to_path_buf(),
                reason: format!(
                    "object {id:?}: up axis {other:?} is not one of x, y, z, -x, -y, -z"
                ),
            });
        }
    };
    Ok(Some(crate::category::shapes::z_to(v).inverse()))
}

/// Labels per face from the given labels (checked against the mesh and the part count).
/// Each mesh vertex's label: its nearest labelled point's (module docs of
/// [`GivenLabels::PerPoint`]); refused when the cloud does not lie on the mesh.
fn vertex_labels_from_cloud(
    mesh: &Mesh,
    points: &[[f64; 3]],
    labels: &[u16],
) -> Result<Vec<u16>, String> {
    if points.len() != labels.len() {
        return Err(format!(
            "{} labels for {} cloud points; expected one per point",
            labels.len(),
            points.len()
        ));
    }
    let grid = odg_geom::nearest::PointGrid::new(points)
        .ok_or_else(|| "the labelled cloud is empty or has a non-finite coordinate".to_string())?;
    let mut distances = Vec::with_capacity(mesh.vertices.len());
    let out: Vec<u16> = mesh
        .vertices
        .iter()
        .map(|v| {
            let (i, d) = grid.nearest(&[v[0], v[1], v[2]]);
            distances.push(d);
            labels[i]
        })
        .collect();
    distances.sort_by(f64::total_cmp);
    let median = distances.get(distances.len() / 2).copied().unwrap_or(0.0);
    let vertices: Vec<Point3> = mesh.vertices.iter().map(|v| Point3::from(*v)).collect();
    let diagonal = max_diagonal_of_points(&vertices);
    if median > MAX_CLOUD_OFFSET_SHARE * diagonal {
        return Err(format!(
            "the labelled cloud lies {median:.4} (median, file units) from the mesh's vertices, more than {:.0}% of its diagonal {diagonal:.4}: give the cloud in the mesh file's frame and units",
            MAX_CLOUD_OFFSET_SHARE * 100.0
        ));
    }
    Ok(out)
}

fn face_labels(
    path: &Path,
    id: &str,
    mesh: &Mesh,
    labels: &GivenLabels,
    num_parts: usize,
) -> Result<Vec<u16>, ObjectsError> {
    let bad = |reason: String| ObjectsError::InconsistentLabels {
        path: path.to_path_buf(),
        id: id.to_string(),
        reason,
    };
    let from_cloud: Option<Vec<u16>> = match labels {
        GivenLabels::PerPoint { points, labels } => {
            Some(vertex_labels_from_cloud(mesh, points, labels).map_err(bad)?)
        }
        _ => None,
    };
    let (list, what, expected, per_vertex) = match (labels, &from_cloud) {
        (_, Some(l)) => (l, "vertex", mesh.vertices.len(), true),
        (GivenLabels::PerFace(l), None) => (l, "face", mesh.faces.len(), false),
        (GivenLabels::PerVertex(l), None) => (l, "vertex", mesh.vertices.len(), true),
        (GivenLabels::PerPoint { labels, .. }, None) => (labels, "point", labels.len(), false),
    };
    if list.len() != expected {
        return Err(bad(format!(
            "{} {what} labels for a mesh with {expected} {what}s; expected one per {what}",
            list.len()
        )));
    }
    if let Some((i, &p)) = list
        .iter()
        .enumerate()
        .find(|(_, p)| **p as usize >= num_parts)
    {
        return Err(bad(format!(
            "{what} {i} has part {p}, but the category has {num_parts} parts (0..{})",
            num_parts.saturating_sub(1)
        )));
    }
    Ok(if !per_vertex {
        list.clone()
    } else {
        let l = list;
        mesh.faces
            .iter()
            .map(|f| {
                let c = f.map(|v| l[v as usize]);
                if c[1] == c[2] {
                    c[1]
                } else if c[0] == c[1] || c[0] == c[2] {
                    c[0]
                } else {
                    *c.iter().min().expect("three corners")
                }
            })
            .collect()
    })
}

/// Imports one mesh file as `target`, with optional part labels (indices into
/// `target.parts`). OBJ groups named like the target's parts are used when no labels are
/// given.
pub fn import_mesh_file(
    path: &Path,
    target: &ImportTarget,
    labels: Option<&GivenLabels>,
    config: &ImportConfig,
) -> Result<ObjectAsset, ObjectsError> {
    let loaded = odg_geom::io::load_mesh_with_parts(path).map_err(|e| ObjectsError::MeshLoad {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })?;
    let mut repairs = Vec::new();
    let mut parts = target.parts.clone();
    let mut labels_per_face: Vec<u16> = match (labels, &loaded.parts) {
        (Some(l), _) => {
            if parts.is_empty() {
                return Err(ObjectsError::InconsistentLabels {
                    path: path.to_path_buf(),
                    id: target.id.clone(),
                    reason: "part labels are given but the category declares no parts".into(),
                });
            }
            face_labels(path, &target.id, &loaded.mesh, l, parts.len())?
        }
        (None, Some(groups)) if !parts.is_empty() => {
            let map: Result<Vec<u16>, ObjectsError> = groups
                .names
                .iter()
                .map(|g| {
                    parts
                        .iter()
                        .position(|p| &p.name == g)
                        .map(|i| i as u16)
                        .ok_or_else(|| ObjectsError::InconsistentLabels {
                            path: path.to_path_buf(),
                            id: target.id.clone(),
                            reason: format!(
                                "OBJ group {g:?} names no part of category {} (parts: {})",
                                target.category,
                                parts
                                    .iter()
                                    .map(|p| p.name.as_str())
                                    .collect::<Vec<_>>()
                                    .join(", ")
                            ),
                        })
                })
                .collect();
            let map = map?;
            repairs.push("part labels taken from the OBJ groups".into());
            groups.face_part.iter().map(|&g| map[g as usize]).collect()
        }
        _ => {
            parts = vec![whole_object_part()];
            repairs.push("no part labels: the whole mesh is one neutral part \"object\"".into());
            vec![0; loaded.mesh.faces.len()]
        }
    };
    if parts.is_empty() {
        parts = vec![whole_object_part()];
    }
    let mut mesh = loaded.mesh;
    let scale = resolve_scale(path, &mesh, target, &mut repairs)?;
    if scale != 1.0 {
        mesh = mesh.map_vertices(|p| Point3::from(p.coords * scale));
    }
    if let Some(axis) = &target.up_axis
        && let Some(rot) = up_rotation(path, &target.id, axis)?
    {
        mesh = mesh.map_vertices(|p| rot * p);
        repairs.push(format!("rotated so the file's {axis} axis points up (+z)"));
    }
    let (lo, hi) = mesh.aabb().expect("a loaded mesh has vertices");
    let centre = (lo.coords + hi.coords) * 0.5;
    if centre.norm() > 1e-9 && !target.keep_frame {
        mesh = mesh.map_vertices(|p| p - centre);
        repairs.push(format!(
            "recentred: moved by ({:.4}, {:.4}, {:.4}) m",
            -centre.x, -centre.y, -centre.z
        ));
    }
    // Solid check, then the cheapest fix that works.
    let welded =
        odg_geom::validate::weld_vertices(&mesh, config.weld_tolerance_m).map_err(|e| {
            ObjectsError::MeshLoad {
                path: path.to_path_buf(),
                reason: e.to_string(),
            }
        })?;
    if welded.merged_vertices > 0 || welded.removed_faces > 0 {
        // Welding drops collapsed faces: drop their labels too.
        // Welding keeps the face order and drops collapsed faces: walk both lists, matching a
        // welded face to the next original face whose corners it reproduces (within tolerance).
        let tol = config.weld_tolerance_m;
        let mut keep_labels = Vec::with_capacity(welded.mesh.faces.len());
        let mut j = 0;
        for (f, tri) in mesh.faces.iter().enumerate() {
            if j == welded.mesh.faces.len() {
                break;
            }
            let w = welded.mesh.faces[j];
            let same = (0..3).all(|k| {
                (Point3::from(welded.mesh.vertices[w[k] as usize])
                    - Point3::from(mesh.vertices[tri[k] as usize]))
                .norm()
                    <= tol * 1.0001
            });
            if same {
                keep_labels.push(labels_per_face[f]);
                j += 1;
            }
        }
        if keep_labels.len() != welded.mesh.faces.len() {
            return Err(ObjectsError::Unrepairable {
                path: path.to_path_buf(),
                reason: format!(
                    "welding at {tol} m left {} faces, of which only {} could be matched to their labels",
                    welded.mesh.faces.len(),
                    keep_labels.len()
                ),
            });
        }
        labels_per_face = keep_labels;
        repairs.push(format!(
            "welded {} vertices closer than {} m, removed {} collapsed faces",
            welded.merged_vertices, tol, welded.removed_faces
        ));
        mesh = welded.mesh;
    }
    let report = odg_geom::validate(&mesh);
    let what = path.display().to_string();
    let mesh = if report.check_solid(&what).is_ok() {
        mesh
    } else if report.is_watertight() && report.is_consistently_wound() && !report.is_outward() {
        repairs.push("faces were wound inward: flipped".into());
        odg_geom::validate::flip_faces(&mesh)
    } else {
        let d = diag(&mesh);
        let cell = (d / config.repair_cells_per_diagonal)
            .clamp(config.min_repair_cell_m, config.max_repair_cell_m);
        let r = repair::remesh_watertight(&mesh, cell).map_err(|reason| {
            ObjectsError::Unrepairable {
                path: path.to_path_buf(),
                reason,
            }
        })?;
        let (olo, ohi) = mesh.aabb().ok_or_else(|| ObjectsError::Unrepairable {
            path: path.to_path_buf(),
            reason: "the mesh has no vertices".into(),
        })?;
        let (nlo, nhi) = r.mesh.aabb().ok_or_else(|| ObjectsError::Unrepairable {
            path: path.to_path_buf(),
            reason: "the re-meshed solid is empty".into(),
        })?;
        for k in 0..3 {
            let (oe, ne) = (ohi[k] - olo[k], nhi[k] - nlo[k]);
            if ne < 0.8 * oe - 2.0 * cell {
                return Err(ObjectsError::Unrepairable {
                    path: path.to_path_buf(),
                    reason: format!(
                        "the re-meshed solid spans {:.1} mm of the mesh's {:.1} mm along {}: the surface has holes too large to close",
                        ne * 1e3,
                        oe * 1e3,
                        ["x", "y", "z"][k]
                    ),
                });
            }
        }
        repairs.push(format!(
            "not a closed solid ({} open and {} non-manifold edges, {} inconsistently wound): re-meshed at {:.2} mm cells into a watertight solid ({} faces{})",
            report.boundary_edges,
            report.non_manifold_edges,
            report.inconsistent_winding_edges,
            cell * 1e3,
            r.mesh.faces.len(),
            if r.dropped_components > 0 { format!(", {} debris components dropped", r.dropped_components) } else { String::new() }
        ));
        labels_per_face = r
            .source_face
            .iter()
            .map(|&f| labels_per_face[f as usize])
            .collect();
        r.mesh
    };
    // The frame stays centred after repair (or stays the file's with `keep_frame`).
    let mesh = if target.keep_frame {
        mesh
    } else {
        let (lo, hi) = mesh.aabb().ok_or_else(|| ObjectsError::Unrepairable {
            path: path.to_path_buf(),
            reason: "the solid has no vertices".into(),
        })?;
        let centre = (lo.coords + hi.coords) * 0.5;
        mesh.map_vertices(|p| p - centre)
    };
    for line in &repairs {
        log::info!("{}: {line}", path.display());
    }
    let points: Vec<Point3> = mesh.vertices.iter().map(|v| Point3::from(*v)).collect();
    Ok(ObjectAsset {
        id: target.id.clone(),
        category: target.category.clone(),
        functionality: target.functionality,
        exposure: target.exposure,
        parts,
        face_parts: labels_per_face,
        max_diagonal_m: max_diagonal_of_points(&points),
        mesh,
        canonical_frame: target.canonical_frame.clone(),
        size_class: None,
        split: target.split,
        source: AssetSource::Imported {
            path: path.display().to_string(),
            repairs,
        },
    })
}

/// Assigns size classes to imported assets per category by the paper's rule.
pub fn assign_imported_size_classes(
    assets: &mut [ObjectAsset],
    config: &crate::size_class::SizeClassConfig,
) {
    let mut cats: Vec<String> = assets.iter().map(|a| a.category.clone()).collect();
    cats.sort();
    cats.dedup();
    for c in cats {
        let idx: Vec<usize> = (0..assets.len())
            .filter(|&i| assets[i].category == c)
            .collect();
        let d: Vec<Real> = idx.iter().map(|&i| assets[i].max_diagonal_m).collect();
        let a = crate::size_class::assign_size_classes(&d, config);
        for (k, &i) in idx.iter().enumerate() {
            assets[i].size_class = Some(a.classes[k]);
        }
    }
}
