//! The dataset → training loader: an OpenDex dataset folder (written by `opendexgrasp dataset
//! build`, from OpenDex-Scale shards or from OpenDex-Align `transfer/` / `demo/` shards, which
//! share the schema) into [`TrainingExample`]s.
//!
//! Per grasp row of the chosen splits (default `train`):
//!
//! - **points**: the object's 2048-point cloud from the objects table (object frame, metres,
//!   farthest-point order), the first `N` of them when the model takes `N < 2048` (a prefix of a
//!   farthest-point ordering is itself a farthest-point subsample). RGB is the colour of each
//!   point's part in the built-in pool (`part_ids` → the pool asset's part colours), exactly
//!   what `odg_infer::ObjectInput::from_pool` gives at inference; an object that is not in the
//!   built-in pool gets uniform grey 0.6, as a mesh file does at inference.
//! - **views**: the row's three object views (front, side, top PNGs of the dataset), `3 × 3 × H
//!   × W` in [0, 1]; a view `k` times the model's side is box-averaged down by `k` (the dataset
//!   default is 128 px, the default model takes 64 px).
//! - **instruction**: *each* of the row's instructions is one example (an annotated grasp has
//!   five), so an epoch sees every instruction once; rows without instructions are skipped and
//!   counted in [`LoadReport::rows_without_instructions`].
//! - **action**: the row's 31-D grasp `[t 3, rot6d 6, q 22]`, object frame.
//! - **affordance**: the row's soft contact map on the same points (prefix like the points).
//!
//! Errors name the dataset file and the field: a missing or foreign manifest, a shard that is
//! not listed or has another schema (the reader skips those; the loader refuses them), an
//! object missing from the objects table, lengths that do not match, a missing or mis-sized
//! view.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use odg_data::{Dataset, DatasetRow, ObjectRow};

use crate::batch::{ExampleShape, TrainingExample};
use crate::error::{Result, TrainError};

/// Grey of points whose object is not in the built-in pool (same as a mesh file at inference).
pub const UNKNOWN_OBJECT_GREY: f32 = 0.6;

/// Which rows become examples.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LoadOptions {
    /// Splits whose rows are used (default `["train"]`: test and reserve objects stay out of
    /// training for the evaluation).
    pub splits: Vec<String>,
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            splits: vec!["train".into()],
        }
    }
}

/// What was loaded.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct LoadReport {
    /// The dataset folder.
    pub dataset: String,
    /// The manifest's `source` (the shard folder it was built from).
    pub source: String,
    /// Grasp rows in the dataset.
    pub rows: usize,
    /// Rows of the chosen splits.
    pub rows_used: usize,
    /// Rows of the chosen splits with no instruction (skipped).
    pub rows_without_instructions: usize,
    /// Examples (one per instruction of a used row).
    pub examples: usize,
    /// Distinct objects among the examples.
    pub objects: usize,
    /// Examples per category.
    pub per_category: BTreeMap<String, usize>,
}

fn field_err(path: &Path, field: &str, reason: String) -> TrainError {
    TrainError::DatasetField {
        path: path.to_path_buf(),
        field: field.into(),
        reason,
    }
}

/// The input shape of a model configuration (builds the model once on the CPU device; fails
/// for configurations that cannot be built, e.g. a `qwen3-vl` encoder without `weights_dir`).
pub fn example_shape(config: &odg_model::config::OdgModelConfig) -> Result<ExampleShape> {
    config.validate()?;
    let model = odg_model::model::OdgModel::try_new(config, &burn::prelude::Device::flex())?;
    Ok(ExampleShape {
        num_points: config.num_points,
        views: model.expected_view_shape(),
        action_dim: config.action_dim,
    })
}

/// Loads the examples of `dir` for a model with input shape `shape`.
pub fn load_examples(
    dir: &Path,
    shape: &ExampleShape,
    options: &LoadOptions,
) -> Result<(Vec<TrainingExample>, LoadReport)> {
    if !dir.join("manifest.json").exists() {
        return Err(TrainError::Dataset {
            path: dir.to_path_buf(),
            reason: "no manifest.json: not a dataset folder (make one with `opendexgrasp dataset build --scale SHARDS --out DIR`)".into(),
        });
    }
    let dataset = Dataset::open(dir).map_err(|e| TrainError::Dataset {
        path: dir.to_path_buf(),
        reason: e.to_string(),
    })?;
    if let Some(s) = dataset.skipped.first() {
        return Err(TrainError::Dataset {
            path: dir.join(&s.what),
            reason: format!(
                "{} (a foreign or unreadable shard; remove it or rebuild the dataset)",
                s.reason
            ),
        });
    }
    let objects_path = dir.join(&dataset.manifest.objects_table);
    let objects: HashMap<&str, &ObjectRow> = dataset
        .objects
        .iter()
        .map(|o| (o.object_id.as_str(), o))
        .collect();
    let pool = odg_objects::ObjectPool::builtin();
    let mut points_cache: HashMap<String, Arc<Vec<f32>>> = HashMap::new();
    let mut views_cache: HashMap<Vec<String>, Arc<Vec<f32>>> = HashMap::new();
    let mut report = LoadReport {
        dataset: dir.display().to_string(),
        source: dataset.manifest.source.clone(),
        rows: dataset.rows.len(),
        ..LoadReport::default()
    };
    let n = shape.num_points;
    let mut out = Vec::new();
    for (row_index, row) in dataset.rows.iter().enumerate() {
        if !options.splits.contains(&row.split) {
            continue;
        }
        report.rows_used += 1;
        if row.instructions.is_empty() {
            report.rows_without_instructions += 1;
            continue;
        }
        let what = |field: &str| {
            format!(
                "row {row_index} ({} grasp {}) {field}",
                row.object_id, row.grasp_index
            )
        };
        let object = objects.get(row.object_id.as_str()).ok_or_else(|| {
            field_err(
                &objects_path,
                "object_id",
                format!(
                    "{}: the grasp's object {:?} is not in the objects table",
                    what("object_id"),
                    row.object_id
                ),
            )
        })?;
        let points = match points_cache.get(&row.object_id) {
            Some(p) => p.clone(),
            None => {
                let p = Arc::new(object_points(object, n, &pool, &objects_path)?);
                points_cache.insert(row.object_id.clone(), p.clone());
                p
            }
        };
        let available = object.points.len() / 3;
        if row.affordance.len() != available {
            return Err(field_err(
                &dir.join("shards"),
                "affordance",
                format!(
                    "{}: {} labels, the object has {available} points",
                    what("affordance"),
                    row.affordance.len()
                ),
            ));
        }
        if row.grasp.len() != shape.action_dim {
            return Err(field_err(
                &dir.join("shards"),
                "grasp",
                format!(
                    "{}: {} values, expected the {}-D action",
                    what("grasp"),
                    row.grasp.len(),
                    shape.action_dim
                ),
            ));
        }
        let views = match views_cache.get(&row.object_views) {
            Some(v) => v.clone(),
            None => {
                let v = Arc::new(load_row_views(dir, row, shape, &what("object_views"))?);
                views_cache.insert(row.object_views.clone(), v.clone());
                v
            }
        };
        let affordance: Vec<f32> = row.affordance[..n].to_vec();
        for instruction in &row.instructions {
            out.push(TrainingExample {
                object_id: row.object_id.clone(),
                points: points.clone(),
                views: views.clone(),
                instruction: instruction.clone(),
                action: row.grasp.clone(),
                affordance: Some(affordance.clone()),
            });
            *report.per_category.entry(row.category.clone()).or_default() += 1;
        }
    }
    report.examples = out.len();
    report.objects = out
        .iter()
        .map(|e| e.object_id.as_str())
        .collect::<std::collections::BTreeSet<_>>()
        .len();
    Ok((out, report))
}

/// `n × [x y z r g b]` of an objects-table row (the first `n` of its points).
fn object_points(
    object: &ObjectRow,
    n: usize,
    pool: &odg_objects::ObjectPool,
    objects_path: &Path,
) -> Result<Vec<f32>> {
    let id = &object.object_id;
    if object.points.len() % 3 != 0 {
        return Err(field_err(
            objects_path,
            "points",
            format!(
                "object {id}: {} values, not x y z triples",
                object.points.len()
            ),
        ));
    }
    let available = object.points.len() / 3;
    if available < n {
        return Err(field_err(
            objects_path,
            "points",
            format!("object {id}: {available} points, the model takes {n}"),
        ));
    }
    if object.part_ids.len() != available {
        return Err(field_err(
            objects_path,
            "part_ids",
            format!(
                "object {id}: {} part ids for {available} points",
                object.part_ids.len()
            ),
        ));
    }
    let colours: Option<Vec<[u8; 3]>> = pool
        .asset(id)
        .ok()
        .map(|a| a.parts.iter().map(|p| p.colour_rgb).collect());
    let mut out = Vec::with_capacity(n * 6);
    for i in 0..n {
        let xyz = &object.points[3 * i..3 * i + 3];
        if let Some(v) = xyz.iter().find(|v| !v.is_finite()) {
            return Err(field_err(
                objects_path,
                "points",
                format!("object {id}: point {i} has a non-finite coordinate {v}"),
            ));
        }
        let rgb = match &colours {
            Some(c) => {
                let part = object.part_ids[i];
                let colour = usize::try_from(part)
                    .ok()
                    .and_then(|p| c.get(p))
                    .ok_or_else(|| {
                        field_err(
                            objects_path,
                            "part_ids",
                            format!(
                                "object {id}: point {i} has part {part}; the pool object has {} parts",
                                c.len()
                            ),
                        )
                    })?;
                colour.map(|v| v as f32 / 255.0)
            }
            None => [UNKNOWN_OBJECT_GREY; 3],
        };
        out.extend(xyz.iter().map(|&v| v as f32));
        out.extend(rgb);
    }
    Ok(out)
}

/// The row's object views as `V × 3 × H × W` floats at the model's size.
fn load_row_views(
    dir: &Path,
    row: &DatasetRow,
    shape: &ExampleShape,
    what: &str,
) -> Result<Vec<f32>> {
    let [v, c, h, w] = shape.views;
    debug_assert_eq!(c, 3, "views are RGB");
    if row.object_views.len() != v {
        return Err(field_err(
            &dir.join("shards"),
            "object_views",
            format!(
                "{what}: {} views, the model takes {v} (front, side, top)",
                row.object_views.len()
            ),
        ));
    }
    let mut out = Vec::with_capacity(v * c * h * w);
    for rel in &row.object_views {
        let path: PathBuf = dir.join(rel);
        let bytes = std::fs::read(&path).map_err(|e| {
            field_err(
                &path,
                "object_views",
                format!("{what}: cannot read the view: {e}"),
            )
        })?;
        let img = odg_render::Image::from_png(&bytes, &path.display().to_string())
            .map_err(|e| field_err(&path, "object_views", e.to_string()))?;
        let (iw, ih) = (img.width as usize, img.height as usize);
        if iw != ih || iw % w != 0 || ih % h != 0 {
            return Err(field_err(
                &path,
                "object_views",
                format!(
                    "{iw}×{ih} pixels; the model takes {w}×{h} (or an integer multiple; rebuild with `dataset build --object-view-px {w}`)"
                ),
            ));
        }
        let k = iw / w;
        let norm = 1.0 / (k * k) as f32 / 255.0;
        for ch in 0..3 {
            for y in 0..h {
                for x in 0..w {
                    let mut sum = 0u32;
                    for dy in 0..k {
                        for dx in 0..k {
                            sum += img.rgb[((y * k + dy) * iw + x * k + dx) * 3 + ch] as u32;
                        }
                    }
                    out.push(sum as f32 * norm);
                }
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use odg_data::{AnnotateOptions, Annotator, BuildOptions, HandContext, ObjectContext};

    /// A real (tiny) dataset: five fixture grasps of mug/000 (hand poses placed against the
    /// object, not synthesised), offline annotations, `build_dataset` with 32 px object views.
    fn build_tiny_dataset(dir: &Path) {
        let hand =
            HandContext::try_shadow_default().expect("the Shadow Hand: run bash scripts/setup");
        let pool = odg_objects::ObjectPool::builtin();
        let object =
            ObjectContext::try_new(pool.asset("mug/000").expect("mug/000")).expect("object");
        let records = odg_data::fixtures::fixture_records(&hand, &object, 3);
        let scale = dir.join("scale");
        odg_data::fixtures::write_scale_shard(&scale, &records).expect("shard");
        let opts =
            AnnotateOptions::new(Annotator::Offline(odg_annotate::OfflineAnnotator::default()));
        odg_data::annotate_scale(&scale, &pool, &hand, &opts).expect("annotate");
        let build = BuildOptions {
            grasp_view_px: 16,
            object_view_px: 32,
            ..BuildOptions::default()
        };
        odg_data::build_dataset(&scale, &dir.join("dataset"), &pool, &hand, &build).expect("build");
    }

    fn tiny_shape() -> ExampleShape {
        ExampleShape {
            num_points: 64,
            views: [3, 3, 16, 16],
            action_dim: 31,
        }
    }

    #[test]
    fn a_built_dataset_loads_one_example_per_instruction_with_pool_colours_and_bad_input_is_named()
    {
        let tmp = tempfile::tempdir().expect("tempdir");
        build_tiny_dataset(tmp.path());
        let dir = tmp.path().join("dataset");
        let ds = Dataset::open(&dir).expect("open");
        let shape = tiny_shape();
        let (examples, report) =
            load_examples(&dir, &shape, &LoadOptions::default()).expect("load");
        let expected: usize = ds
            .rows
            .iter()
            .filter(|r| r.split == "train")
            .map(|r| r.instructions.len())
            .sum();
        assert!(expected >= 5, "fixture rows carry instructions: {expected}");
        assert_eq!(examples.len(), expected);
        assert_eq!(report.examples, expected);
        assert_eq!(report.objects, 1);
        for (i, e) in examples.iter().enumerate() {
            e.validate(i, "coverage", &shape).expect("valid example");
        }
        // Points: the prefix of the objects table's cloud, coloured like inference does.
        let object = &ds.objects[0];
        let asset = odg_objects::ObjectPool::builtin()
            .asset("mug/000")
            .expect("asset");
        let e = &examples[0];
        for i in [0usize, 17, 63] {
            for k in 0..3 {
                assert!((e.points[6 * i + k] as f64 - object.points[3 * i + k]).abs() < 1e-6);
            }
            let c = asset.parts[object.part_ids[i] as usize].colour_rgb;
            for k in 0..3 {
                assert!((e.points[6 * i + 3 + k] - c[k] as f32 / 255.0).abs() < 1e-6);
            }
        }
        // Actions and affordance come from the row, instructions are the row's, in order.
        let row = &ds.rows[0];
        assert_eq!(e.action, row.grasp);
        assert_eq!(e.affordance.as_deref(), Some(&row.affordance[..64]));
        let firsts: Vec<&str> = examples[..row.instructions.len()]
            .iter()
            .map(|e| e.instruction.as_str())
            .collect();
        let want: Vec<&str> = row.instructions.iter().map(String::as_str).collect();
        assert_eq!(firsts, want);
        // Views: the 32 px PNG box-averaged to 16 px: pixel (0,0) of channel 0 of the front view.
        let img = odg_render::Image::from_png(
            &std::fs::read(dir.join(&row.object_views[0])).expect("png"),
            "front",
        )
        .expect("decode");
        let px = |x: usize, y: usize| img.rgb[(y * 32 + x) * 3] as f32;
        let avg = (px(0, 0) + px(1, 0) + px(0, 1) + px(1, 1)) / 4.0 / 255.0;
        assert!((e.views[0] - avg).abs() < 1e-6);
        assert!(e.views.iter().any(|v| *v < 0.99), "views are not blank");

        // The test split only: no rows of mug/000 (a train object) are used.
        let (none, rep) = load_examples(
            &dir,
            &shape,
            &LoadOptions {
                splits: vec!["test".into()],
            },
        )
        .expect("load");
        assert!(none.is_empty() && rep.rows_used == 0);

        // A model that takes 24 px views: 32 is not a multiple, refused naming the file.
        let mut odd = shape;
        odd.views = [3, 3, 24, 24];
        let err = load_examples(&dir, &odd, &LoadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(err.contains("front.png") || err.contains(".png"), "{err}");
        assert!(err.contains("32×32") && err.contains("24×24"), "{err}");
        // More points than the objects table has.
        let mut many = shape;
        many.num_points = 4096;
        let err = load_examples(&dir, &many, &LoadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(err.contains("2048 points") && err.contains("4096"), "{err}");
        // Not a dataset folder.
        let err = load_examples(tmp.path(), &shape, &LoadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(err.contains("no manifest.json"), "{err}");
        // A foreign shard beside the listed ones.
        std::fs::copy(
            dir.join(&ds.manifest.shards[0].path),
            dir.join("shards/foreign__000.parquet"),
        )
        .expect("copy");
        let err = load_examples(&dir, &shape, &LoadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("foreign__000.parquet") && err.contains("not listed"),
            "{err}"
        );
        std::fs::remove_file(dir.join("shards/foreign__000.parquet")).expect("rm");
        // A missing view file.
        std::fs::remove_file(dir.join(&row.object_views[1])).expect("rm view");
        let err = load_examples(&dir, &shape, &LoadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("object_views") && err.contains("cannot read the view"),
            "{err}"
        );
    }
}
