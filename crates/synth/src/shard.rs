//! OpenDex-Scale shards: one Parquet file per object, one row per kept grasp (schema in
//! `docs/DATASET.md`), plus a JSON summary per object that records the yield.
//!
//! Writes are atomic: the shard and the summary are written to `*.part` names and renamed;
//! the summary is renamed last, so an object counts as finished exactly when its summary
//! exists, and a killed run leaves at most `*.part` files, which the next run removes.

use crate::error::SynthError;
use odg_core::ACTION_DIM;
use parquet::basic::{Compression, ZstdLevel};
use parquet::basic::{Encoding, Type as PhysicalType};
use parquet::data_type::{
    BoolType, ByteArray, ByteArrayType, DoubleType, FloatType, Int32Type, Int64Type,
};
use parquet::file::properties::WriterProperties;
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::writer::SerializedFileWriter;
use parquet::record::{ListAccessor, RowAccessor};
use parquet::schema::types::{ColumnPath, SchemaDescriptor};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The Parquet schema of a shard (documented column by column in `docs/DATASET.md`).
///
/// The three actions and the contact shares are `float` (f32) lists written with the
/// byte-stream-split encoding: the shards are kept in the repository, where they take about
/// half the bytes of the `double` form ([`shard_schema_f64`], written before 2026-12-24 and
/// still read). f32 keeps 7 significant digits: under 10 nm on a translation and 0.1 µrad on a
/// joint, far below what the simulation that validated the f64 grasp can tell apart.
pub const SHARD_SCHEMA: &str = "
message opendexgrasp_scale_grasp {
  required binary object_id (STRING);
  required binary category (STRING);
  required int32 grasp_index;
  required int64 seed;
  required group grasp (LIST) { repeated group list { required float element; } }
  required group pregrasp (LIST) { repeated group list { required float element; } }
  required group squeeze (LIST) { repeated group list { required float element; } }
  required double energy_total;
  required double energy_force_closure;
  required double energy_distance_m;
  required double energy_penetration_object_m;
  required double energy_penetration_hand_m;
  required double energy_self_penetration_m;
  required double energy_joint_limits_rad;
  required double penetration_depth_m;
  required group contact_links (LIST) { repeated group list { required binary element (STRING); } }
  required group contact_parts (LIST) { repeated group list { required binary element (STRING); } }
  required group contact_shares (LIST) { repeated group list { required float element; } }
  required boolean sim_paper_success;
  required double sim_paper_displacement_m;
  required boolean sim_six_success;
  required int32 sim_six_directions_passed;
  optional binary source (STRING);
}";

/// The schema of shards written before 2026-12-24: [`SHARD_SCHEMA`] with actions and shares as
/// `double`. Read as before; `synth seal` rewrites such a shard in [`SHARD_SCHEMA`].
pub fn shard_schema_f64() -> String {
    SHARD_SCHEMA.replace("required float element", "required double element")
}

/// Where a shard's grasp comes from (the `source` column).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GraspSource {
    /// OpenDex-Scale synthesis (`opendexgrasp synth`).
    Scale,
    /// An OpenDex-Align demonstration on its object (`transfer`'s `demo/` shards).
    Demo,
    /// A demonstration transferred to another instance (`transfer`'s `transfer/` shards).
    Transfer,
}

impl GraspSource {
    /// The column's value.
    pub fn as_str(self) -> &'static str {
        match self {
            GraspSource::Scale => "scale",
            GraspSource::Demo => "demo",
            GraspSource::Transfer => "transfer",
        }
    }

    /// Parses the column's value.
    pub fn parse(text: &str) -> Option<GraspSource> {
        [GraspSource::Scale, GraspSource::Demo, GraspSource::Transfer]
            .into_iter()
            .find(|s| s.as_str() == text)
    }
}

/// One kept grasp: one row of a shard.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GraspRecord {
    /// The object's id in the pool (`mug/003`).
    pub object_id: String,
    /// The object's category (`mug`).
    pub category: String,
    /// The candidate's index within the object (unique per object and seed).
    pub grasp_index: u32,
    /// The run seed.
    pub seed: u64,
    /// `[t 3, r6d 6, q 22]`, object frame: the optimised grasp.
    pub grasp: [f64; ACTION_DIM],
    /// Fingers opened and the hand backed off along the palm normal.
    pub pregrasp: [f64; ACTION_DIM],
    /// Joints closed further towards the object (the position-drive target).
    pub squeeze: [f64; ACTION_DIM],
    pub energy_total: f64,
    pub energy_force_closure: f64,
    pub energy_distance_m: f64,
    pub energy_penetration_object_m: f64,
    pub energy_penetration_hand_m: f64,
    pub energy_self_penetration_m: f64,
    pub energy_joint_limits_rad: f64,
    /// Deepest hand surface point inside the object, metres (0 when none is inside).
    pub penetration_depth_m: f64,
    /// Contact summary: parallel lists of link name, object part and share of contact points.
    pub contact_links: Vec<String>,
    pub contact_parts: Vec<String>,
    pub contact_shares: Vec<f64>,
    /// The paper's simulation protocol (odg-sim): success and object displacement, metres.
    pub sim_paper_success: bool,
    pub sim_paper_displacement_m: f64,
    /// The six-direction protocol: success and how many of the 6 directions held.
    pub sim_six_success: bool,
    pub sim_six_directions_passed: i32,
    /// Where the grasp comes from; None in a shard written before the column existed
    /// (2026-12-18), whose folder says it (`scale`, or `transfer`'s `demo/` and `transfer/`).
    pub source: Option<GraspSource>,
}

/// Why an object produced no kept grasp, or how many it did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSummary {
    pub object_id: String,
    pub category: String,
    pub seed: u64,
    /// Candidates optimised.
    pub candidates: usize,
    /// Candidates that passed the energy filters, then the depth filter, then simulation.
    pub passed_energy: usize,
    pub passed_depth: usize,
    pub passed_sim: usize,
    /// Rows in the shard.
    pub kept: usize,
    /// `kept / candidates`.
    pub yield_fraction: f64,
    /// Among kept grasps: share that passed the six-direction protocol, and mean depth (m).
    pub six_direction_success_rate: Option<f64>,
    pub mean_penetration_depth_m: Option<f64>,
    /// Wall time spent on the object, seconds.
    pub seconds: f64,
    /// Why nothing was kept (too large, too thin, no candidate passed a filter), if so.
    pub no_grasp_reason: Option<String>,
    /// Where the time went.
    #[serde(default)]
    pub stage_seconds: crate::pipeline::StageSeconds,
    /// Why candidates were dropped, counted per check (absent in older summaries: zeros).
    #[serde(default)]
    pub failures: FailureCounts,
}

/// How many candidates of one object failed each check. Energy checks count every candidate
/// over a threshold (one can fail both); depth counts those that passed the energies; the
/// protocol counts are over the candidates simulated (those that passed depth).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FailureCounts {
    /// E_fc above `max_force_closure`.
    pub force_closure: usize,
    /// E_dis above `max_distance_m`.
    pub distance: usize,
    /// Passed the energies, penetrated deeper than `max_penetration_depth_m`.
    pub depth: usize,
    /// Simulated and dropped the object under the paper's protocol.
    pub paper: usize,
    /// Ran the six-direction protocol (all simulated grasps, or with the synth config's
    /// `sim_early_exit` only those that passed the paper's protocol).
    pub six_direction_tested: usize,
    /// Ran and failed the six-direction protocol.
    pub six_direction: usize,
    /// Of those, failed six-direction because the pregrasp started deeper than its limit.
    pub six_direction_initial_penetration: usize,
    /// Simulated and passed the paper's protocol but not six-direction.
    pub paper_only: usize,
    /// The simulation reported an error (diverged, bad numbers).
    pub sim_error: usize,
}

impl FailureCounts {
    /// Adds `other` field by field.
    pub fn add(&mut self, other: &FailureCounts) {
        self.force_closure += other.force_closure;
        self.distance += other.distance;
        self.depth += other.depth;
        self.paper += other.paper;
        self.six_direction_tested += other.six_direction_tested;
        self.six_direction += other.six_direction;
        self.six_direction_initial_penetration += other.six_direction_initial_penetration;
        self.paper_only += other.paper_only;
        self.sim_error += other.sim_error;
    }
}

/// The file names of an object's shard and summary in `dir` (`/` in ids becomes `__`).
pub fn object_paths(dir: &Path, object_id: &str) -> (PathBuf, PathBuf) {
    let stem: String = object_id
        .chars()
        .map(|c| if c == '/' || c == '\\' { '_' } else { c })
        .collect::<String>()
        .replace('_', "__");
    (
        dir.join(format!("{stem}.parquet")),
        dir.join(format!("{stem}.summary.json")),
    )
}

/// Whether `object_id` is finished in `dir` (its summary exists and parses).
pub fn is_finished(dir: &Path, object_id: &str) -> bool {
    read_summary(&object_paths(dir, object_id).1).is_ok()
}

/// Removes `*.part` leftovers of a killed run in `dir`; returns how many were removed.
pub fn remove_partial_files(dir: &Path) -> Result<usize, SynthError> {
    let err = |e: std::io::Error| SynthError::Shard {
        path: dir.display().to_string(),
        reason: e.to_string(),
    };
    let mut n = 0;
    for entry in std::fs::read_dir(dir).map_err(err)? {
        let path = entry.map_err(err)?.path();
        if path.extension().is_some_and(|e| e == "part") {
            std::fs::remove_file(&path).map_err(err)?;
            n += 1;
        }
    }
    Ok(n)
}

fn part_path(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(".part");
    PathBuf::from(s)
}

/// Writes an object's shard, then its summary, each atomically. `before_summary` runs between
/// the two renames (tests use it to simulate a kill there).
pub fn write_object(
    dir: &Path,
    records: &[GraspRecord],
    summary: &ObjectSummary,
    before_summary: impl FnOnce(),
) -> Result<(), SynthError> {
    let (shard, summary_path) = object_paths(dir, &summary.object_id);
    let tmp = part_path(&shard);
    write_parquet(&tmp, records)?;
    std::fs::rename(&tmp, &shard).map_err(|e| SynthError::Shard {
        path: shard.display().to_string(),
        reason: e.to_string(),
    })?;
    before_summary();
    let text = serde_json::to_string_pretty(summary).expect("summary serialises (plain data)");
    write_atomically(&summary_path, text.as_bytes())
}

/// Writes `bytes` to `path` through `<path>.part` and a rename, so that `path` is either
/// absent, the old file or the whole new one.
pub(crate) fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), SynthError> {
    let tmp = part_path(path);
    let err = |p: &Path, e: std::io::Error| SynthError::Shard {
        path: p.display().to_string(),
        reason: e.to_string(),
    };
    std::fs::write(&tmp, bytes).map_err(|e| err(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| err(path, e))
}

/// Reads an object summary.
pub fn read_summary(path: &Path) -> Result<ObjectSummary, SynthError> {
    let err = |reason: String| SynthError::Shard {
        path: path.display().to_string(),
        reason,
    };
    let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
    serde_json::from_str(&text).map_err(|e| err(format!("not an object summary: {e}")))
}

/// Levels of a `required group (LIST) { repeated group list { required element } }` column.
fn list_levels(lengths: impl Iterator<Item = usize>) -> (Vec<i16>, Vec<i16>) {
    let (mut def, mut rep) = (Vec::new(), Vec::new());
    for n in lengths {
        if n == 0 {
            def.push(0);
            rep.push(0);
        }
        for i in 0..n {
            def.push(1);
            rep.push(if i == 0 { 0 } else { 1 });
        }
    }
    (def, rep)
}

/// Writes `records` to a Parquet file at `path` (zstd-compressed columns).
pub fn write_parquet(path: &Path, records: &[GraspRecord]) -> Result<(), SynthError> {
    write_rows(path, records, SHARD_SCHEMA)
}

/// Writes `records` under `schema` (`SHARD_SCHEMA`, or in tests the schema from before the
/// `source` column).
fn write_rows(path: &Path, records: &[GraspRecord], schema: &str) -> Result<(), SynthError> {
    let err = |reason: String| SynthError::Shard {
        path: path.display().to_string(),
        reason,
    };
    let schema = Arc::new(
        parquet::schema::parser::parse_message_type(schema)
            .map_err(|e| err(format!("schema: {e}")))?,
    );
    let with_source = schema.get_fields().iter().any(|f| f.name() == "source");
    let descriptor = SchemaDescriptor::new(schema.clone());
    let float_columns: Vec<ColumnPath> = descriptor
        .columns()
        .iter()
        .filter(|c| c.physical_type() == PhysicalType::FLOAT)
        .map(|c| c.path().clone())
        .collect();
    // The actions are f32 lists in the current schema (f64 in the one before).
    let float_lists = !float_columns.is_empty();
    // Zstandard: the shards are kept in the repository (`data/`), where size counts; any
    // Parquet reader with zstd support opens them, and shards written uncompressed before
    // (2026-12-18) read as before. Byte-stream split puts the exponent bytes of the floats
    // together, where zstd finds the repetition a plain layout hides.
    let mut builder = WriterProperties::builder().set_compression(Compression::ZSTD(
        ZstdLevel::try_new(9).map_err(|e| err(e.to_string()))?,
    ));
    for path in float_columns {
        builder = builder
            .set_column_dictionary_enabled(path.clone(), false)
            .set_column_encoding(path, Encoding::BYTE_STREAM_SPLIT);
    }
    let props = Arc::new(builder.build());
    let file = std::fs::File::create(path).map_err(|e| err(e.to_string()))?;
    let mut writer =
        SerializedFileWriter::new(file, schema, props).map_err(|e| err(e.to_string()))?;
    let mut rg = writer.next_row_group().map_err(|e| err(e.to_string()))?;
    let r = records;
    let strings = |f: &dyn Fn(&GraspRecord) -> &str| {
        r.iter().map(|x| ByteArray::from(f(x))).collect::<Vec<_>>()
    };
    let doubles = |f: &dyn Fn(&GraspRecord) -> f64| r.iter().map(f).collect::<Vec<_>>();
    let actions = |f: &dyn Fn(&GraspRecord) -> &[f64; ACTION_DIM]| {
        let values: Vec<f64> = r.iter().flat_map(|x| f(x).iter().copied()).collect();
        let (d, p) = list_levels(r.iter().map(|_| ACTION_DIM));
        (values, d, p)
    };
    macro_rules! column {
        ($ty:ty, $values:expr) => {
            column!($ty, $values, None, None)
        };
        ($ty:ty, $values:expr, $def:expr, $rep:expr) => {{
            let mut col = rg
                .next_column()
                .map_err(|e| err(e.to_string()))?
                .expect("schema has this column");
            col.typed::<$ty>()
                .write_batch(&$values, $def, $rep)
                .map_err(|e| err(e.to_string()))?;
            col.close().map_err(|e| err(e.to_string()))?;
        }};
    }
    column!(ByteArrayType, strings(&|x| &x.object_id));
    column!(ByteArrayType, strings(&|x| &x.category));
    column!(
        Int32Type,
        r.iter().map(|x| x.grasp_index as i32).collect::<Vec<_>>()
    );
    column!(
        Int64Type,
        r.iter().map(|x| x.seed as i64).collect::<Vec<_>>()
    );
    fn grasp_of(x: &GraspRecord) -> &[f64; ACTION_DIM] {
        &x.grasp
    }
    fn pregrasp_of(x: &GraspRecord) -> &[f64; ACTION_DIM] {
        &x.pregrasp
    }
    fn squeeze_of(x: &GraspRecord) -> &[f64; ACTION_DIM] {
        &x.squeeze
    }
    let narrow = |v: Vec<f64>| v.into_iter().map(|x| x as f32).collect::<Vec<f32>>();
    for f in [grasp_of, pregrasp_of, squeeze_of] {
        let (v, d, p) = actions(&f);
        if float_lists {
            column!(FloatType, narrow(v), Some(&d), Some(&p));
        } else {
            column!(DoubleType, v, Some(&d), Some(&p));
        }
    }
    column!(DoubleType, doubles(&|x| x.energy_total));
    column!(DoubleType, doubles(&|x| x.energy_force_closure));
    column!(DoubleType, doubles(&|x| x.energy_distance_m));
    column!(DoubleType, doubles(&|x| x.energy_penetration_object_m));
    column!(DoubleType, doubles(&|x| x.energy_penetration_hand_m));
    column!(DoubleType, doubles(&|x| x.energy_self_penetration_m));
    column!(DoubleType, doubles(&|x| x.energy_joint_limits_rad));
    column!(DoubleType, doubles(&|x| x.penetration_depth_m));
    let (d, p) = list_levels(r.iter().map(|x| x.contact_links.len()));
    column!(
        ByteArrayType,
        r.iter()
            .flat_map(|x| x.contact_links.iter().map(|s| ByteArray::from(s.as_str())))
            .collect::<Vec<_>>(),
        Some(&d),
        Some(&p)
    );
    let (d, p) = list_levels(r.iter().map(|x| x.contact_parts.len()));
    column!(
        ByteArrayType,
        r.iter()
            .flat_map(|x| x.contact_parts.iter().map(|s| ByteArray::from(s.as_str())))
            .collect::<Vec<_>>(),
        Some(&d),
        Some(&p)
    );
    let (d, p) = list_levels(r.iter().map(|x| x.contact_shares.len()));
    let shares: Vec<f64> = r
        .iter()
        .flat_map(|x| x.contact_shares.iter().copied())
        .collect();
    if float_lists {
        column!(FloatType, narrow(shares), Some(&d), Some(&p));
    } else {
        column!(DoubleType, shares, Some(&d), Some(&p));
    }
    column!(
        BoolType,
        r.iter().map(|x| x.sim_paper_success).collect::<Vec<_>>()
    );
    column!(DoubleType, doubles(&|x| x.sim_paper_displacement_m));
    column!(
        BoolType,
        r.iter().map(|x| x.sim_six_success).collect::<Vec<_>>()
    );
    column!(
        Int32Type,
        r.iter()
            .map(|x| x.sim_six_directions_passed)
            .collect::<Vec<_>>()
    );
    if with_source {
        // Optional: a null (definition level 0) where the source is not known.
        let sources: Vec<ByteArray> = r
            .iter()
            .filter_map(|x| x.source.map(|s| ByteArray::from(s.as_str())))
            .collect();
        let defined: Vec<i16> = r.iter().map(|x| x.source.is_some() as i16).collect();
        column!(ByteArrayType, sources, Some(&defined), None);
    }
    rg.close().map_err(|e| err(e.to_string()))?;
    let file = writer.into_inner().map_err(|e| err(e.to_string()))?;
    file.sync_all().map_err(|e| err(e.to_string()))
}

/// Whether a shard is in the current format: compressed (shards before 2026-12-18 were
/// written without) and with f32 actions (f64 before 2026-12-24). `synth seal` rewrites any
/// other shard in it.
pub fn is_current_format(path: &Path) -> Result<bool, SynthError> {
    let err = |reason: String| SynthError::Shard {
        path: path.display().to_string(),
        reason,
    };
    let file = std::fs::File::open(path).map_err(|e| err(e.to_string()))?;
    let reader =
        SerializedFileReader::new(file).map_err(|e| err(format!("not a Parquet file: {e}")))?;
    let meta = reader.metadata();
    let compressed = meta.row_groups().iter().any(|rg| {
        rg.columns()
            .iter()
            .any(|c| c.compression() != Compression::UNCOMPRESSED)
    });
    let schema = meta.file_metadata().schema_descr();
    let float_actions = schema
        .columns()
        .iter()
        .find(|c| c.path().string() == "grasp.list.element")
        .is_some_and(|c| c.physical_type() == PhysicalType::FLOAT);
    Ok(compressed && float_actions)
}

/// Reads a shard back (every column; errors name the file and the field).
pub fn read_parquet(path: &Path) -> Result<Vec<GraspRecord>, SynthError> {
    let err = |reason: String| SynthError::Shard {
        path: path.display().to_string(),
        reason,
    };
    let file = std::fs::File::open(path).map_err(|e| err(e.to_string()))?;
    let reader =
        SerializedFileReader::new(file).map_err(|e| err(format!("not a Parquet file: {e}")))?;
    let mut out = Vec::new();
    for (i, row) in reader
        .get_row_iter(None)
        .map_err(|e| err(e.to_string()))?
        .enumerate()
    {
        let row = row.map_err(|e| err(format!("row {i}: {e}")))?;
        let f = |e: parquet::errors::ParquetError| err(format!("row {i}: {e}"));
        let doubles = |k: usize| -> Result<Vec<f64>, SynthError> {
            let l = row.get_list(k).map_err(f)?;
            // f32 in the current schema, f64 in shards written before 2026-12-24.
            (0..l.len())
                .map(|j| match l.get_double(j) {
                    Ok(v) => Ok(v),
                    Err(_) => l.get_float(j).map(f64::from).map_err(f),
                })
                .collect()
        };
        let strings = |k: usize| -> Result<Vec<String>, SynthError> {
            let l = row.get_list(k).map_err(f)?;
            (0..l.len())
                .map(|j| l.get_string(j).map(|s| s.clone()).map_err(f))
                .collect()
        };
        let action = |k: usize, name: &str| -> Result<[f64; ACTION_DIM], SynthError> {
            doubles(k)?.try_into().map_err(|v: Vec<f64>| {
                err(format!(
                    "row {i}: `{name}` has {} numbers, expected {ACTION_DIM}",
                    v.len()
                ))
            })
        };
        out.push(GraspRecord {
            object_id: row.get_string(0).map_err(f)?.clone(),
            category: row.get_string(1).map_err(f)?.clone(),
            grasp_index: row.get_int(2).map_err(f)? as u32,
            seed: row.get_long(3).map_err(f)? as u64,
            grasp: action(4, "grasp")?,
            pregrasp: action(5, "pregrasp")?,
            squeeze: action(6, "squeeze")?,
            energy_total: row.get_double(7).map_err(f)?,
            energy_force_closure: row.get_double(8).map_err(f)?,
            energy_distance_m: row.get_double(9).map_err(f)?,
            energy_penetration_object_m: row.get_double(10).map_err(f)?,
            energy_penetration_hand_m: row.get_double(11).map_err(f)?,
            energy_self_penetration_m: row.get_double(12).map_err(f)?,
            energy_joint_limits_rad: row.get_double(13).map_err(f)?,
            penetration_depth_m: row.get_double(14).map_err(f)?,
            contact_links: strings(15)?,
            contact_parts: strings(16)?,
            contact_shares: doubles(17)?,
            sim_paper_success: row.get_bool(18).map_err(f)?,
            sim_paper_displacement_m: row.get_double(19).map_err(f)?,
            sim_six_success: row.get_bool(20).map_err(f)?,
            sim_six_directions_passed: row.get_int(21).map_err(f)?,
            // Absent from shards written before the column existed.
            source: match row.get_column_iter().nth(22).map(|(_, v)| v) {
                None | Some(parquet::record::Field::Null) => None,
                Some(parquet::record::Field::Str(text)) => {
                    Some(GraspSource::parse(text).ok_or_else(|| {
                        err(format!(
                            "row {i}: `source` is {text:?}, expected scale, demo or transfer"
                        ))
                    })?)
                }
                Some(other) => {
                    return Err(err(format!(
                        "row {i}: `source` is {other}, expected a string"
                    )));
                }
            },
        });
    }
    Ok(out)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub(crate) fn record(i: u32) -> GraspRecord {
        let mut grasp = [0.0; ACTION_DIM];
        for (k, v) in grasp.iter_mut().enumerate() {
            *v = k as f64 * 0.01 + i as f64;
        }
        GraspRecord {
            object_id: "mug/003".into(),
            category: "mug".into(),
            grasp_index: i,
            seed: 42,
            grasp,
            pregrasp: grasp.map(|v| v + 1.0),
            squeeze: grasp.map(|v| v - 1.0),
            energy_total: 0.5,
            energy_force_closure: 0.1,
            energy_distance_m: 0.002,
            energy_penetration_object_m: 0.0,
            energy_penetration_hand_m: 0.0001,
            energy_self_penetration_m: 0.0,
            energy_joint_limits_rad: 0.0,
            penetration_depth_m: 0.0012,
            contact_links: if i % 2 == 0 {
                vec!["robot0:ffdistal".into(), "robot0:thdistal".into()]
            } else {
                vec![]
            },
            contact_parts: if i % 2 == 0 {
                vec!["handle".into(), "body".into()]
            } else {
                vec![]
            },
            contact_shares: if i % 2 == 0 { vec![0.25, 0.75] } else { vec![] },
            sim_paper_success: true,
            sim_paper_displacement_m: 0.004,
            sim_six_success: i % 3 != 0,
            sim_six_directions_passed: 5,
            source: [
                Some(GraspSource::Scale),
                Some(GraspSource::Demo),
                Some(GraspSource::Transfer),
                None,
            ][i as usize % 4],
        }
    }

    /// `r` as the current schema stores it: actions and shares rounded to f32.
    pub(crate) fn as_stored(r: &GraspRecord) -> GraspRecord {
        let round = |v: f64| v as f32 as f64;
        GraspRecord {
            grasp: r.grasp.map(round),
            pregrasp: r.pregrasp.map(round),
            squeeze: r.squeeze.map(round),
            contact_shares: r.contact_shares.iter().copied().map(round).collect(),
            ..r.clone()
        }
    }

    #[test]
    fn parquet_round_trip_keeps_every_field() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.parquet");
        let records: Vec<GraspRecord> = (0..5).map(record).collect();
        write_parquet(&path, &records).unwrap();
        let back = read_parquet(&path).unwrap();
        assert_eq!(back, records.iter().map(as_stored).collect::<Vec<_>>());
        // Within f32's relative precision of the f64 values.
        for (b, r) in back.iter().zip(&records) {
            for (x, y) in b.grasp.iter().zip(&r.grasp) {
                assert!((x - y).abs() <= 1e-7 * y.abs().max(1e-3), "{x} vs {y}");
            }
        }
        assert!(is_current_format(&path).unwrap());
        write_parquet(&path, &[]).unwrap();
        assert!(read_parquet(&path).unwrap().is_empty());
    }

    #[test]
    fn a_shard_with_f64_actions_reads_back_exactly_and_is_not_current() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f64.parquet");
        let records: Vec<GraspRecord> = (0..4).map(record).collect();
        write_rows(&path, &records, &shard_schema_f64()).unwrap();
        assert_eq!(read_parquet(&path).unwrap(), records);
        assert!(!is_current_format(&path).unwrap());
    }

    #[test]
    fn the_f32_schema_takes_well_under_the_f64_one_on_synthesis_like_values() {
        // Values shaped like grasps: a translation of centimetres, a 6D rotation and joints
        // within their limits, all with full f64 mantissas.
        let records: Vec<GraspRecord> = (0..64)
            .map(|i| {
                let mut r = record(i);
                for (k, v) in r.grasp.iter_mut().enumerate() {
                    *v = ((i as f64 * 0.618_033_988_7 + k as f64 * 0.414_213_562_3).sin()) * 0.3;
                }
                r.pregrasp = r.grasp.map(|v| v * 0.9 + 0.001);
                r.squeeze = r.grasp.map(|v| v * 1.05 - 0.002);
                r
            })
            .collect();
        let dir = tempfile::tempdir().unwrap();
        let (narrow, wide) = (
            dir.path().join("f32.parquet"),
            dir.path().join("f64.parquet"),
        );
        write_parquet(&narrow, &records).unwrap();
        write_rows(&wide, &records, &shard_schema_f64()).unwrap();
        let size = |p: &Path| std::fs::metadata(p).unwrap().len() as f64;
        assert!(
            size(&narrow) < 0.7 * size(&wide),
            "{} vs {} bytes",
            size(&narrow),
            size(&wide)
        );
    }

    #[test]
    fn a_shard_from_before_the_source_column_reads_back_with_no_source() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("old.parquet");
        let legacy = shard_schema_f64().replace("  optional binary source (STRING);\n", "");
        assert_ne!(
            legacy,
            shard_schema_f64(),
            "the source column's line is in the schema"
        );
        let records: Vec<GraspRecord> = (0..3).map(record).collect();
        write_rows(&path, &records, &legacy).unwrap();
        let back = read_parquet(&path).unwrap();
        assert!(back.iter().all(|r| r.source.is_none()));
        let without = |r: &GraspRecord| GraspRecord {
            source: None,
            ..r.clone()
        };
        assert_eq!(back, records.iter().map(without).collect::<Vec<_>>());
        // The column's values parse back; another value is none of them.
        for source in [GraspSource::Scale, GraspSource::Demo, GraspSource::Transfer] {
            assert_eq!(GraspSource::parse(source.as_str()), Some(source));
        }
        assert_eq!(GraspSource::parse("teleoperation"), None);
    }

    #[test]
    fn a_truncated_shard_is_an_error_naming_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.parquet");
        write_parquet(&path, &[record(0)]).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
        let e = read_parquet(&path).unwrap_err().to_string();
        assert!(e.contains("x.parquet"), "{e}");
    }

    #[test]
    fn object_is_finished_only_after_its_summary_lands() {
        let dir = tempfile::tempdir().unwrap();
        let summary = ObjectSummary {
            object_id: "mug/003".into(),
            category: "mug".into(),
            seed: 42,
            candidates: 4,
            passed_energy: 2,
            passed_depth: 2,
            passed_sim: 1,
            kept: 1,
            yield_fraction: 0.25,
            six_direction_success_rate: Some(1.0),
            mean_penetration_depth_m: Some(0.001),
            seconds: 1.0,
            no_grasp_reason: None,
            stage_seconds: Default::default(),
            failures: Default::default(),
        };
        let result = std::panic::catch_unwind(|| {
            write_object(dir.path(), &[record(0)], &summary, || {
                panic!("killed between the shard and the summary")
            })
            .ok();
        });
        assert!(result.is_err());
        assert!(
            !is_finished(dir.path(), "mug/003"),
            "a shard without its summary must not count as finished"
        );
        write_object(dir.path(), &[record(0)], &summary, || {}).unwrap();
        assert!(is_finished(dir.path(), "mug/003"));
        let (shard, _) = object_paths(dir.path(), "mug/003");
        assert_eq!(shard.file_name().unwrap(), "mug__003.parquet");
        std::fs::write(dir.path().join("other.parquet.part"), b"half").unwrap();
        assert_eq!(remove_partial_files(dir.path()).unwrap(), 1);
    }
}
