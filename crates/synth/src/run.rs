//! A synthesis run over many objects into one output folder: resumable, atomic per object,
//! with a progress bar (objects done, grasps/s, yield).
//!
//! `run.json` in the folder records the seed, grasps per object and the resolved config; a
//! rerun with different settings is refused (it would mix two runs in one dataset). Objects
//! whose summary exists are skipped; `*.part` leftovers of a killed run are removed first.

use crate::energy::SynthHand;
use crate::error::SynthError;
use crate::kinematics::Kinematics;
use crate::pipeline::{PreparedObject, StageSeconds, SynthConfig, synthesize_object};
use crate::shard::{self, FailureCounts, ObjectSummary};
use indicatif::{ProgressBar, ProgressStyle};
use odg_core::Mesh;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One object as the loader hands it over.
#[derive(Clone, Debug)]
pub struct ObjectInput {
    pub id: String,
    pub category: String,
    /// Closed outward-wound mesh, object frame, metres.
    pub mesh: Mesh,
    /// Part index per face (empty: one part).
    pub face_parts: Vec<u16>,
    pub part_names: Vec<String>,
}

/// The identity of a run, stored as `run.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunManifest {
    pub format: String,
    pub seed: u64,
    pub per_object: usize,
    pub config: SynthConfig,
}

impl RunManifest {
    pub const FORMAT: &'static str = "opendexgrasp.scale-synth/1";
}

/// What a run did.
#[derive(Clone, Debug, Default, Serialize)]
pub struct RunReport {
    /// Objects synthesised in this invocation.
    pub objects_done: usize,
    /// Objects already finished by an earlier invocation (skipped).
    pub objects_skipped: usize,
    /// `(object, reason)` for objects that yielded no grasp in this invocation.
    pub objects_without_grasp: Vec<(String, String)>,
    pub candidates: usize,
    pub kept: usize,
    pub seconds: f64,
    pub stage_seconds: StageSeconds,
    /// Why candidates were dropped, summed over the objects of this invocation.
    pub failures: FailureCounts,
}

impl RunReport {
    /// Kept (simulation-validated) grasps per wall-clock second.
    pub fn grasps_per_second(&self) -> f64 {
        if self.seconds > 0.0 {
            self.kept as f64 / self.seconds
        } else {
            0.0
        }
    }
}

fn manifest_path(dir: &Path) -> PathBuf {
    dir.join("run.json")
}

/// The `run.json` of the run folder `dir`.
pub(crate) fn read_manifest(dir: &Path) -> Result<RunManifest, SynthError> {
    let path = manifest_path(dir);
    let err = |reason: String| SynthError::Shard {
        path: path.display().to_string(),
        reason,
    };
    let text = std::fs::read_to_string(&path).map_err(|e| {
        err(format!(
            "{e} (is {} a `synth` output folder?)",
            dir.display()
        ))
    })?;
    serde_json::from_str(&text).map_err(|e| err(format!("not a run manifest: {e}")))
}

fn check_or_write_manifest(dir: &Path, manifest: &RunManifest) -> Result<(), SynthError> {
    let path = manifest_path(dir);
    let err = |reason: String| SynthError::Shard {
        path: path.display().to_string(),
        reason,
    };
    if path.exists() {
        let old = read_manifest(dir)?;
        if &old != manifest {
            return Err(err(format!(
                "this folder holds a run with seed {}, {} grasps per object and its own config; rerun with the same settings to resume, or use another --out",
                old.seed, old.per_object
            )));
        }
        return Ok(());
    }
    let text = serde_json::to_string_pretty(manifest).expect("manifest serialises");
    shard::write_atomically(&path, text.as_bytes())
}

/// Synthesises `ids` into `out_dir` (created if absent). `load` returns an object's mesh and
/// parts, or a message saying why it cannot (that object is then reported and skipped).
pub fn run_objects<K: Kinematics>(
    hand: &SynthHand<K>,
    ids: &[String],
    load: impl Fn(&str) -> Result<ObjectInput, String>,
    out_dir: &Path,
    per_object: usize,
    seed: u64,
    config: &SynthConfig,
    show_progress: bool,
) -> Result<RunReport, SynthError> {
    config.optimizer.try_validate()?;
    let dir_err = |e: std::io::Error| SynthError::Shard {
        path: out_dir.display().to_string(),
        reason: e.to_string(),
    };
    std::fs::create_dir_all(out_dir).map_err(dir_err)?;
    check_or_write_manifest(
        out_dir,
        &RunManifest {
            format: RunManifest::FORMAT.into(),
            seed,
            per_object,
            config: config.clone(),
        },
    )?;
    shard::remove_partial_files(out_dir)?;
    let bar = if show_progress {
        ProgressBar::new(ids.len() as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} objects  {elapsed_precise}  {msg}")
            .expect("template is valid"),
    );
    let start = Instant::now();
    let mut report = RunReport::default();
    for id in ids {
        if shard::is_finished(out_dir, id) {
            report.objects_skipped += 1;
            bar.inc(1);
            continue;
        }
        bar.set_message(format!(
            "{id} …  {:.2} grasps/s, yield {:.0}%",
            report.kept as f64 / start.elapsed().as_secs_f64().max(1e-9),
            yield_pct(&report)
        ));
        let t = Instant::now();
        let summary = match load(id) {
            Err(reason) => {
                let s = empty_summary(
                    id,
                    "",
                    seed,
                    format!("cannot load: {reason}"),
                    t.elapsed().as_secs_f64(),
                );
                shard::write_object(out_dir, &[], &s, || {})?;
                s
            }
            Ok(input) => match PreparedObject::try_new(
                &input.id,
                &input.category,
                &input.mesh,
                &input.face_parts,
                &input.part_names,
                config,
                seed,
            ) {
                Err(rejection) => {
                    let s = empty_summary(
                        id,
                        &input.category,
                        seed,
                        rejection.to_string(),
                        t.elapsed().as_secs_f64(),
                    );
                    shard::write_object(out_dir, &[], &s, || {})?;
                    s
                }
                Ok(prepared) => {
                    let (records, summary, stages) =
                        synthesize_object(hand, &prepared, config, per_object, seed)?;
                    report.failures.add(&summary.failures);
                    shard::write_object(out_dir, &records, &summary, || {})?;
                    report.stage_seconds.optimize += stages.optimize;
                    report.stage_seconds.postprocess += stages.postprocess;
                    report.stage_seconds.simulate += stages.simulate;
                    summary
                }
            },
        };
        report.objects_done += 1;
        report.candidates += summary.candidates;
        report.kept += summary.kept;
        if let Some(reason) = &summary.no_grasp_reason {
            bar.println(format!("{id}: no valid grasp: {reason}"));
            report
                .objects_without_grasp
                .push((id.clone(), reason.clone()));
        }
        bar.inc(1);
    }
    report.seconds = start.elapsed().as_secs_f64();
    bar.finish_with_message(format!(
        "{:.2} grasps/s, yield {:.0}%",
        report.grasps_per_second(),
        yield_pct(&report)
    ));
    Ok(report)
}

fn yield_pct(r: &RunReport) -> f64 {
    if r.candidates == 0 {
        0.0
    } else {
        100.0 * r.kept as f64 / r.candidates as f64
    }
}

fn empty_summary(
    id: &str,
    category: &str,
    seed: u64,
    reason: String,
    seconds: f64,
) -> ObjectSummary {
    ObjectSummary {
        object_id: id.into(),
        category: category.into(),
        seed,
        candidates: 0,
        passed_energy: 0,
        passed_depth: 0,
        passed_sim: 0,
        kept: 0,
        yield_fraction: 0.0,
        six_direction_success_rate: None,
        mean_penetration_depth_m: None,
        seconds,
        no_grasp_reason: Some(reason),
        stage_seconds: StageSeconds::default(),
        failures: Default::default(),
    }
}

/// Sets the number of worker threads of the global rayon pool (call before any work).
pub fn set_threads(n: usize) -> Result<(), SynthError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build_global()
        .map_err(|e| SynthError::BadConfig {
            field: "threads",
            value: format!("{n} ({e})"),
            expected: "a thread count set once, before any work",
        })
}
