//! The OpenDex-Scale dataset: build, read, statistics. Layout (documented in
//! `docs/DATASET.md`):
//!
//! ```text
//! DATASET/manifest.json            format, settings, shards, splits, skipped inputs
//! DATASET/objects.parquet          one row per object: 2048-point cloud, part ids
//! DATASET/shards/<stem>.parquet    one row per annotated grasp of one object
//! DATASET/views/<stem>/object_{front,side,top}.png
//! DATASET/views/<stem>/g<grasp>_s<seed>_{palm,back,finger}.png
//! ```

use crate::affordance::AffordanceConfig;
use crate::annotations::{StoredAnnotation, read_annotations, read_scale_shards, store_path};
use crate::error::DataError;
use crate::scene::{GraspScene, HandContext, ObjectContext, SkipReason, grasp_key};
use crate::table::{Column, open_checked, write_table};
use odg_annotate::validate_annotation;
use odg_objects::ObjectPool;
use odg_render::{GraspView, ObjectView, RenderConfig};
use parquet::file::reader::FileReader;
use parquet::record::{ListAccessor, RowAccessor};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The manifest's `format` value.
pub const DATASET_FORMAT: &str = "opendexgrasp-scale-dataset";
/// The manifest's `version`.
pub const DATASET_VERSION: u32 = 1;

/// Schema of the grasp shards.
pub const GRASP_SCHEMA: &str = "
message opendexgrasp_dataset_grasp {
  required binary object_id (STRING);
  required binary category (STRING);
  required binary split (STRING);
  required int32 grasp_index;
  required int64 seed;
  required group grasp (LIST) { repeated group list { required double element; } }
  required boolean functional;
  required group descriptions (LIST) { repeated group list { required binary element (STRING); } }
  required group instructions (LIST) { repeated group list { required binary element (STRING); } }
  required group instruction_parts (LIST) { repeated group list { required binary element (STRING); } }
  required binary annotator (STRING);
  required binary grasp_type (STRING);
  required binary contact_text (STRING);
  required group affordance (LIST) { repeated group list { required float element; } }
  required group object_views (LIST) { repeated group list { required binary element (STRING); } }
  required group grasp_views (LIST) { repeated group list { required binary element (STRING); } }
  required boolean sim_paper_success;
  required boolean sim_six_success;
  required double penetration_depth_m;
}";

/// Schema of the objects table.
pub const OBJECT_SCHEMA: &str = "
message opendexgrasp_dataset_object {
  required binary object_id (STRING);
  required binary category (STRING);
  required binary split (STRING);
  required boolean functional_category;
  required group part_names (LIST) { repeated group list { required binary element (STRING); } }
  required group points (LIST) { repeated group list { required double element; } }
  required group part_ids (LIST) { repeated group list { required int32 element; } }
}";

/// One grasp row.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DatasetRow {
    pub object_id: String,
    pub category: String,
    /// `train`, `test` or `unseen_reserve`.
    pub split: String,
    pub grasp_index: u32,
    pub seed: u64,
    /// The 31-D grasp `[t 3, r6d 6, q 22]`, object frame.
    pub grasp: Vec<f64>,
    pub functional: bool,
    pub descriptions: Vec<String>,
    pub instructions: Vec<String>,
    /// Target part of each instruction.
    pub instruction_parts: Vec<String>,
    /// `offline-v1` or `vlm:<model>`.
    pub annotator: String,
    /// The offline annotator's grasp type; empty for VLM rows.
    pub grasp_type: String,
    /// The contact line in the paper's prompt format.
    pub contact_text: String,
    /// Soft contact map on the object's 2048 points (objects table order), in [0, 1].
    pub affordance: Vec<f32>,
    /// Paths relative to the dataset folder: front, side, top.
    pub object_views: Vec<String>,
    /// Paths relative to the dataset folder: palm, back, finger.
    pub grasp_views: Vec<String>,
    pub sim_paper_success: bool,
    pub sim_six_success: bool,
    pub penetration_depth_m: f64,
}

/// One object row.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObjectRow {
    pub object_id: String,
    pub category: String,
    pub split: String,
    pub functional_category: bool,
    pub part_names: Vec<String>,
    /// 2048 points flattened `x0 y0 z0 x1 ...`, object frame, metres.
    pub points: Vec<f64>,
    /// Part index per point (into `part_names`).
    pub part_ids: Vec<i32>,
}

/// A shard entry of the manifest.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardEntry {
    /// Relative path (`shards/mug__003.parquet`).
    pub path: String,
    pub object_id: String,
    pub category: String,
    pub split: String,
    pub rows: usize,
    pub functional_rows: usize,
}

/// `manifest.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    pub format: String,
    pub version: u32,
    /// The Scale folder it was built from.
    pub source: String,
    pub grasp_view_px: u32,
    pub object_view_px: u32,
    pub affordance: AffordanceConfig,
    /// Contact threshold of the contact lines, metres.
    pub contact_threshold_m: f64,
    pub objects_table: String,
    pub shards: Vec<ShardEntry>,
    /// Object ids per split.
    pub splits: BTreeMap<String, Vec<String>>,
    /// Inputs left out, with reasons.
    pub skipped: Vec<SkipReason>,
    pub stats: DatasetStats,
}

/// The paper's Table 1 columns (plus per-category counts).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DatasetStats {
    pub categories: usize,
    pub instances: usize,
    pub grasps: usize,
    pub functional_poses: usize,
    /// `functional_poses / grasps` (0 for no grasps).
    pub functional_ratio: f64,
    /// Per category: (instances, grasps, functional).
    pub per_category: BTreeMap<String, (usize, usize, usize)>,
}

impl DatasetStats {
    /// Counts over rows.
    pub fn from_rows<'a>(rows: impl IntoIterator<Item = &'a DatasetRow>) -> DatasetStats {
        let mut per: BTreeMap<String, (BTreeSet<String>, usize, usize)> = BTreeMap::new();
        for r in rows {
            let e = per.entry(r.category.clone()).or_default();
            e.0.insert(r.object_id.clone());
            e.1 += 1;
            e.2 += r.functional as usize;
        }
        let grasps = per.values().map(|e| e.1).sum();
        let functional_poses = per.values().map(|e| e.2).sum();
        DatasetStats {
            categories: per.len(),
            instances: per.values().map(|e| e.0.len()).sum(),
            grasps,
            functional_poses,
            functional_ratio: if grasps == 0 {
                0.0
            } else {
                functional_poses as f64 / grasps as f64
            },
            per_category: per
                .into_iter()
                .map(|(k, v)| (k, (v.0.len(), v.1, v.2)))
                .collect(),
        }
    }

    /// The Table 1 line as text.
    pub fn table(&self) -> String {
        format!(
            "{:<12} {:>10} {:>10} {:>10} {:>17} {:>17}\n{:<12} {:>10} {:>10} {:>10} {:>17} {:>16.1}%",
            "dataset",
            "categories",
            "instances",
            "grasps",
            "functional poses",
            "functional ratio",
            "OpenDex-Scale",
            self.categories,
            self.instances,
            self.grasps,
            self.functional_poses,
            self.functional_ratio * 100.0
        )
    }
}

/// Settings of [`build_dataset`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BuildOptions {
    /// Side of the grasp views, pixels (model input). Default 128.
    pub grasp_view_px: u32,
    /// Side of the object views, pixels. Default 128.
    pub object_view_px: u32,
    /// The affordance map.
    pub affordance: AffordanceConfig,
}

impl Default for BuildOptions {
    fn default() -> Self {
        BuildOptions {
            grasp_view_px: 128,
            object_view_px: 128,
            affordance: AffordanceConfig::default(),
        }
    }
}

/// What a build did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BuildReport {
    pub manifest: Manifest,
    /// Grasps of the Scale shards without an annotation (run `annotate` first).
    pub unannotated: usize,
}

fn split_name(s: Option<odg_objects::Split>) -> String {
    match s {
        Some(odg_objects::Split::Train) => "train",
        Some(odg_objects::Split::Test) => "test",
        Some(odg_objects::Split::UnseenReserve) => "unseen_reserve",
        Some(odg_objects::Split::Reserve) => "reserve",
        None => "unknown",
    }
    .to_string()
}

fn atomic_write_table(path: &Path, schema: &str, cols: Vec<Column>) -> Result<(), DataError> {
    let tmp = path.with_extension("parquet.part");
    write_table(&tmp, schema, cols)?;
    std::fs::rename(&tmp, path).map_err(DataError::io(path))
}

/// Builds the dataset in `out_dir` from the Scale folder `scale_dir` and its annotations.
/// Only annotated grasps whose geometry and views succeed become rows; everything else is
/// listed in `manifest.skipped` with a reason (and logged).
pub fn build_dataset(
    scale_dir: &Path,
    out_dir: &Path,
    pool: &ObjectPool,
    hand: &HandContext,
    options: &BuildOptions,
) -> Result<BuildReport, DataError> {
    for (field, v) in [
        ("grasp_view_px", options.grasp_view_px),
        ("object_view_px", options.object_view_px),
    ] {
        if !(8..=4096).contains(&v) {
            return Err(DataError::BadOption {
                field,
                value: v.to_string(),
                expected: "8 to 4096 pixels",
            });
        }
    }
    let (shards, mut skipped) = read_scale_shards(scale_dir)?;
    for d in ["shards", "views"] {
        std::fs::create_dir_all(out_dir.join(d)).map_err(DataError::io(out_dir.join(d)))?;
    }
    let grasp_render = RenderConfig::with_size(options.grasp_view_px);
    let object_render = RenderConfig::with_size(options.object_view_px);
    let mut entries = Vec::new();
    let mut objects: Vec<ObjectRow> = Vec::new();
    let mut all_rows: Vec<DatasetRow> = Vec::new();
    let mut unannotated = 0;
    for shard in &shards {
        let (annotations, bad) = read_annotations(&store_path(scale_dir, &shard.path))?;
        skipped.extend(bad);
        let shard_keys: BTreeSet<String> = shard
            .records
            .iter()
            .map(|r| grasp_key(&r.object_id, r.grasp_index, r.seed))
            .collect();
        for a in &annotations {
            if !shard_keys.contains(&a.key()) {
                skipped.push(SkipReason {
                    what: a.key(),
                    reason: format!(
                        "annotation for a grasp that {} does not hold",
                        shard.path.display()
                    ),
                });
            }
        }
        // Per grasp, the last line that describes it (a line for another grasp under the same
        // key is stale: the shard was written again since it was annotated).
        let todo: Vec<(&odg_synth::shard::GraspRecord, &StoredAnnotation)> = shard
            .records
            .iter()
            .filter_map(|r| {
                let found = annotations.iter().rev().find(|a| a.describes(r));
                if found.is_none() {
                    let key = grasp_key(&r.object_id, r.grasp_index, r.seed);
                    if annotations.iter().any(|a| a.key() == key) {
                        skipped.push(SkipReason {
                            what: key,
                            reason: "its annotation describes another grasp (the shard was \
                                     written again since): run `annotate` again"
                                .into(),
                        });
                    }
                }
                found.map(|a| (r, a))
            })
            .collect();
        unannotated += shard.records.len() - todo.len();
        if todo.is_empty() {
            continue;
        }
        let object = match pool
            .asset(&shard.object_id)
            .map_err(|e| e.to_string())
            .and_then(|a| ObjectContext::try_new(a).map_err(|e| e.to_string()))
        {
            Ok(o) => o,
            Err(reason) => {
                skipped.push(SkipReason {
                    what: shard.path.display().to_string(),
                    reason: format!("object `{}`: {reason}", shard.object_id),
                });
                continue;
            }
        };
        let stem = shard
            .path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let view_dir = out_dir.join("views").join(&stem);
        std::fs::create_dir_all(&view_dir).map_err(DataError::io(&view_dir))?;
        let object_views = match object.object_views(&object_render) {
            Ok(v) => v,
            Err(e) => {
                skipped.push(SkipReason {
                    what: shard.object_id.clone(),
                    reason: e.to_string(),
                });
                continue;
            }
        };
        let mut object_view_paths = Vec::new();
        for (im, v) in object_views.iter().zip(ObjectView::ALL) {
            let rel = format!("views/{stem}/object_{}.png", v.name());
            im.save_png(&out_dir.join(&rel))
                .map_err(|e| DataError::BadInput {
                    path: out_dir.join(&rel),
                    reason: e.to_string(),
                })?;
            object_view_paths.push(rel);
        }
        let split = split_name(object.asset.split);
        // Rows in shard order; rayon's ordered collect keeps the output independent of threads.
        let results: Vec<Result<DatasetRow, SkipReason>> = todo
            .par_iter()
            .map(|(r, a)| {
                let key = grasp_key(&r.object_id, r.grasp_index, r.seed);
                let annotation =
                    validate_annotation(a.record.annotation.clone()).map_err(|e| SkipReason {
                        what: key.clone(),
                        reason: format!("stored annotation is invalid: {e}"),
                    })?;
                if a.record.instruction_parts.len() != annotation.instructions.len() {
                    return Err(SkipReason {
                        what: key.clone(),
                        reason: format!(
                            "{} instruction parts for {} instructions",
                            a.record.instruction_parts.len(),
                            annotation.instructions.len()
                        ),
                    });
                }
                let scene = GraspScene::try_new(hand, &object, &key, &r.grasp)?;
                let views = scene.grasp_views(&object, &grasp_render)?;
                let mut grasp_views = Vec::new();
                for (im, v) in views.iter().zip(GraspView::ALL) {
                    let rel = format!(
                        "views/{stem}/g{}_s{}_{}.png",
                        r.grasp_index,
                        r.seed,
                        v.name()
                    );
                    im.save_png(&out_dir.join(&rel)).map_err(|e| SkipReason {
                        what: key.clone(),
                        reason: e.to_string(),
                    })?;
                    grasp_views.push(rel);
                }
                Ok(DatasetRow {
                    object_id: r.object_id.clone(),
                    category: r.category.clone(),
                    split: split.clone(),
                    grasp_index: r.grasp_index,
                    seed: r.seed,
                    grasp: r.grasp.to_vec(),
                    functional: annotation.functional,
                    descriptions: annotation.descriptions,
                    instructions: annotation.instructions,
                    instruction_parts: a.record.instruction_parts.clone(),
                    annotator: a.record.annotator.clone(),
                    grasp_type: a.record.grasp_type.clone().unwrap_or_default(),
                    contact_text: a.contact_text.clone(),
                    affordance: scene.affordance(&object, &options.affordance),
                    object_views: object_view_paths.clone(),
                    grasp_views,
                    sim_paper_success: r.sim_paper_success,
                    sim_six_success: r.sim_six_success,
                    penetration_depth_m: r.penetration_depth_m,
                })
            })
            .collect();
        let mut rows = Vec::new();
        for r in results {
            match r {
                Ok(row) => rows.push(row),
                Err(s) => skipped.push(s),
            }
        }
        if rows.is_empty() {
            continue;
        }
        let rel = format!("shards/{stem}.parquet");
        atomic_write_table(&out_dir.join(&rel), GRASP_SCHEMA, grasp_columns(&rows))?;
        entries.push(ShardEntry {
            path: rel,
            object_id: shard.object_id.clone(),
            category: object.asset.category.clone(),
            split: split.clone(),
            rows: rows.len(),
            functional_rows: rows.iter().filter(|r| r.functional).count(),
        });
        objects.push(ObjectRow {
            object_id: object.asset.id.clone(),
            category: object.asset.category.clone(),
            split,
            functional_category: object.asset.functionality
                == odg_objects::Functionality::Functional,
            part_names: object.asset.parts.iter().map(|p| p.name.clone()).collect(),
            points: object.cloud.points.iter().flatten().copied().collect(),
            part_ids: object.cloud.part_ids.iter().map(|&p| p as i32).collect(),
        });
        all_rows.extend(rows);
    }
    atomic_write_table(
        &out_dir.join("objects.parquet"),
        OBJECT_SCHEMA,
        object_columns(&objects),
    )?;
    for s in &skipped {
        log::warn!("skipped {}: {}", s.what, s.reason);
    }
    let mut splits: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for o in &objects {
        splits
            .entry(o.split.clone())
            .or_default()
            .push(o.object_id.clone());
    }
    let manifest = Manifest {
        format: DATASET_FORMAT.into(),
        version: DATASET_VERSION,
        source: scale_dir.display().to_string(),
        grasp_view_px: options.grasp_view_px,
        object_view_px: options.object_view_px,
        affordance: options.affordance.clone(),
        contact_threshold_m: odg_geom::metrics::ContactConfig::default().threshold_m,
        objects_table: "objects.parquet".into(),
        shards: entries,
        splits,
        skipped,
        stats: DatasetStats::from_rows(&all_rows),
    };
    let path = out_dir.join("manifest.json");
    let tmp = out_dir.join("manifest.json.part");
    std::fs::write(
        &tmp,
        serde_json::to_string_pretty(&manifest).expect("plain data serialises"),
    )
    .map_err(DataError::io(&tmp))?;
    std::fs::rename(&tmp, &path).map_err(DataError::io(&path))?;
    Ok(BuildReport {
        manifest,
        unannotated,
    })
}

fn grasp_columns(rows: &[DatasetRow]) -> Vec<Column> {
    let s = |f: &dyn Fn(&DatasetRow) -> String| Column::Str(rows.iter().map(f).collect());
    let ls = |f: &dyn Fn(&DatasetRow) -> Vec<String>| Column::ListStr(rows.iter().map(f).collect());
    let b = |f: &dyn Fn(&DatasetRow) -> bool| Column::Bool(rows.iter().map(f).collect());
    vec![
        s(&|r| r.object_id.clone()),
        s(&|r| r.category.clone()),
        s(&|r| r.split.clone()),
        Column::I32(rows.iter().map(|r| r.grasp_index as i32).collect()),
        Column::I64(rows.iter().map(|r| r.seed as i64).collect()),
        Column::ListF64(rows.iter().map(|r| r.grasp.clone()).collect()),
        b(&|r| r.functional),
        ls(&|r| r.descriptions.clone()),
        ls(&|r| r.instructions.clone()),
        ls(&|r| r.instruction_parts.clone()),
        s(&|r| r.annotator.clone()),
        s(&|r| r.grasp_type.clone()),
        s(&|r| r.contact_text.clone()),
        Column::ListF32(rows.iter().map(|r| r.affordance.clone()).collect()),
        ls(&|r| r.object_views.clone()),
        ls(&|r| r.grasp_views.clone()),
        b(&|r| r.sim_paper_success),
        b(&|r| r.sim_six_success),
        Column::F64(rows.iter().map(|r| r.penetration_depth_m).collect()),
    ]
}

fn object_columns(rows: &[ObjectRow]) -> Vec<Column> {
    vec![
        Column::Str(rows.iter().map(|r| r.object_id.clone()).collect()),
        Column::Str(rows.iter().map(|r| r.category.clone()).collect()),
        Column::Str(rows.iter().map(|r| r.split.clone()).collect()),
        Column::Bool(rows.iter().map(|r| r.functional_category).collect()),
        Column::ListStr(rows.iter().map(|r| r.part_names.clone()).collect()),
        Column::ListF64(rows.iter().map(|r| r.points.clone()).collect()),
        Column::ListI32(rows.iter().map(|r| r.part_ids.clone()).collect()),
    ]
}

/// A dataset opened for reading.
#[derive(Clone, Debug)]
pub struct Dataset {
    pub dir: PathBuf,
    pub manifest: Manifest,
    pub rows: Vec<DatasetRow>,
    pub objects: Vec<ObjectRow>,
    /// Files left out while reading (foreign or unreadable shards), with reasons.
    pub skipped: Vec<SkipReason>,
}

fn pq_err(path: &Path) -> impl Fn(parquet::errors::ParquetError) -> DataError + '_ {
    move |e| DataError::Parquet {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

/// Reads a grasp shard (schema-checked).
pub fn read_grasp_shard(path: &Path) -> Result<Vec<DatasetRow>, DataError> {
    let reader = open_checked(path, GRASP_SCHEMA)?;
    let e = pq_err(path);
    let mut out = Vec::new();
    for row in reader.get_row_iter(None).map_err(&e)? {
        let row = row.map_err(&e)?;
        let strings = |k: usize| -> Result<Vec<String>, DataError> {
            let l = row.get_list(k).map_err(&e)?;
            (0..l.len())
                .map(|j| l.get_string(j).cloned().map_err(&e))
                .collect()
        };
        let grasp = {
            let l = row.get_list(5).map_err(&e)?;
            (0..l.len())
                .map(|j| l.get_double(j).map_err(&e))
                .collect::<Result<Vec<_>, _>>()?
        };
        let affordance = {
            let l = row.get_list(13).map_err(&e)?;
            (0..l.len())
                .map(|j| l.get_float(j).map_err(&e))
                .collect::<Result<Vec<_>, _>>()?
        };
        out.push(DatasetRow {
            object_id: row.get_string(0).map_err(&e)?.clone(),
            category: row.get_string(1).map_err(&e)?.clone(),
            split: row.get_string(2).map_err(&e)?.clone(),
            grasp_index: row.get_int(3).map_err(&e)? as u32,
            seed: row.get_long(4).map_err(&e)? as u64,
            grasp,
            functional: row.get_bool(6).map_err(&e)?,
            descriptions: strings(7)?,
            instructions: strings(8)?,
            instruction_parts: strings(9)?,
            annotator: row.get_string(10).map_err(&e)?.clone(),
            grasp_type: row.get_string(11).map_err(&e)?.clone(),
            contact_text: row.get_string(12).map_err(&e)?.clone(),
            affordance,
            object_views: strings(14)?,
            grasp_views: strings(15)?,
            sim_paper_success: row.get_bool(16).map_err(&e)?,
            sim_six_success: row.get_bool(17).map_err(&e)?,
            penetration_depth_m: row.get_double(18).map_err(&e)?,
        });
    }
    Ok(out)
}

/// Reads the objects table (schema-checked).
pub fn read_objects(path: &Path) -> Result<Vec<ObjectRow>, DataError> {
    let reader = open_checked(path, OBJECT_SCHEMA)?;
    let e = pq_err(path);
    let mut out = Vec::new();
    for row in reader.get_row_iter(None).map_err(&e)? {
        let row = row.map_err(&e)?;
        let names = row.get_list(4).map_err(&e)?;
        let pts = row.get_list(5).map_err(&e)?;
        let ids = row.get_list(6).map_err(&e)?;
        out.push(ObjectRow {
            object_id: row.get_string(0).map_err(&e)?.clone(),
            category: row.get_string(1).map_err(&e)?.clone(),
            split: row.get_string(2).map_err(&e)?.clone(),
            functional_category: row.get_bool(3).map_err(&e)?,
            part_names: (0..names.len())
                .map(|j| names.get_string(j).cloned().map_err(&e))
                .collect::<Result<_, _>>()?,
            points: (0..pts.len())
                .map(|j| pts.get_double(j).map_err(&e))
                .collect::<Result<_, _>>()?,
            part_ids: (0..ids.len())
                .map(|j| ids.get_int(j).map_err(&e))
                .collect::<Result<_, _>>()?,
        });
    }
    Ok(out)
}

impl Dataset {
    /// Opens a dataset folder: the manifest, every shard it lists, the objects table. A
    /// `.parquet` under `shards/` that the manifest does not list, or that has another schema,
    /// is skipped with a logged reason; its rows are never read.
    pub fn open(dir: &Path) -> Result<Dataset, DataError> {
        let path = dir.join("manifest.json");
        let text = std::fs::read_to_string(&path).map_err(DataError::io(&path))?;
        let manifest: Manifest = serde_json::from_str(&text).map_err(|e| DataError::Json {
            path: path.clone(),
            reason: format!("not a dataset manifest: {e}"),
        })?;
        if manifest.format != DATASET_FORMAT || manifest.version != DATASET_VERSION {
            return Err(DataError::Json {
                path,
                reason: format!(
                    "format {:?} version {}, expected {DATASET_FORMAT:?} version {DATASET_VERSION}",
                    manifest.format, manifest.version
                ),
            });
        }
        let mut skipped = Vec::new();
        let listed: BTreeSet<&str> = manifest.shards.iter().map(|s| s.path.as_str()).collect();
        let shard_dir = dir.join("shards");
        if shard_dir.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(&shard_dir)
                .map_err(DataError::io(&shard_dir))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .collect();
            found.sort();
            for p in found {
                let rel = format!(
                    "shards/{}",
                    p.file_name()
                        .map(|n| n.to_string_lossy().into_owned())
                        .unwrap_or_default()
                );
                if p.extension().is_some_and(|e| e == "parquet") && !listed.contains(rel.as_str()) {
                    skipped.push(SkipReason {
                        what: p.display().to_string(),
                        reason: "not listed in manifest.json (a foreign shard)".into(),
                    });
                }
            }
        }
        let mut rows = Vec::new();
        for s in &manifest.shards {
            match read_grasp_shard(&dir.join(&s.path)) {
                Ok(r) => rows.extend(r),
                Err(e) => skipped.push(SkipReason {
                    what: s.path.clone(),
                    reason: e.to_string(),
                }),
            }
        }
        for s in &skipped {
            log::warn!("skipped {}: {}", s.what, s.reason);
        }
        let objects = read_objects(&dir.join(&manifest.objects_table))?;
        Ok(Dataset {
            dir: dir.to_path_buf(),
            manifest,
            rows,
            objects,
            skipped,
        })
    }

    /// Table 1 statistics of the rows read.
    pub fn stats(&self) -> DatasetStats {
        DatasetStats::from_rows(&self.rows)
    }
}
