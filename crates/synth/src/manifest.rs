//! A run folder kept in the repository (`data/opendex-scale`): every file it holds with its
//! size and digest, in `manifest.json`, so that a clone can tell a folder that is whole from one
//! that was truncated, edited or mixed with another run's files.
//!
//! `seal` writes the manifest (after rewriting any shard not yet in the current format:
//! compressed, f32 actions; the same rows); `verify` checks every listed file against it and that the folder holds no shard
//! or summary the manifest does not list. Readers of a sealed folder (`synth report`, `dataset
//! build`) verify first. A run may go on in a sealed folder: the next `seal` lists the new
//! objects.

use crate::error::SynthError;
use crate::shard;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The manifest's file name.
pub const MANIFEST_FILE: &str = "manifest.json";
/// The format tag.
pub const FORMAT: &str = "opendexgrasp.run-manifest/1";

/// One file of the folder.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ManifestEntry {
    /// File name inside the folder.
    pub name: String,
    pub bytes: u64,
    /// FNV-1a 64 of the file's bytes, 16 hex digits (integrity, not security).
    pub fnv1a64: String,
}

/// `manifest.json`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    pub format: String,
    /// Objects (summaries) and kept grasps (shard rows) at sealing.
    pub objects: usize,
    pub kept: usize,
    /// Every file, by name.
    pub files: Vec<ManifestEntry>,
}

/// What `seal` did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SealReport {
    pub files: usize,
    pub shards_rewritten: usize,
    pub bytes: u64,
    pub objects: usize,
    pub kept: usize,
}

fn err(path: &Path, reason: impl Into<String>) -> SynthError {
    SynthError::Shard {
        path: path.display().to_string(),
        reason: reason.into(),
    }
}

fn digest(bytes: &[u8]) -> String {
    format!("{:016x}", odg_core::digest::fnv1a_bytes(bytes))
}

/// Whether a file belongs to a run folder's contents (shards, summaries and the run's records).
fn is_run_file(name: &str) -> bool {
    name.ends_with(".parquet")
        || name.ends_with(".summary.json")
        || name == "run.json"
        || name == "merged.json"
}

/// The run files of `dir`, sorted by name.
fn run_files(dir: &Path) -> Result<Vec<String>, SynthError> {
    let mut names = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(|e| err(dir, e.to_string()))? {
        let entry = entry.map_err(|e| err(dir, e.to_string()))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if is_run_file(&name) {
            names.push(name);
        }
    }
    names.sort();
    Ok(names)
}

/// Rewrites every shard of `dir` not in the current format (compressed, f32 actions: the
/// same rows, actions rounded to f32), then writes `manifest.json`
/// listing every run file. Refuses a folder with `.part` files (a run is writing it) or
/// without `run.json`.
pub fn seal(dir: &Path) -> Result<SealReport, SynthError> {
    if !dir.join("run.json").is_file() {
        return Err(err(dir, "no run.json: not a synthesis run folder"));
    }
    let names = run_files(dir)?;
    if std::fs::read_dir(dir)
        .map_err(|e| err(dir, e.to_string()))?
        .flatten()
        .any(|e| e.file_name().to_string_lossy().ends_with(".part"))
    {
        return Err(err(
            dir,
            "has .part files: a run is writing it (stop it first, or let it finish the object)",
        ));
    }
    let mut report = SealReport::default();
    let mut files = Vec::new();
    for name in &names {
        let path = dir.join(name);
        if name.ends_with(".parquet") && !shard::is_current_format(&path)? {
            let rows = shard::read_parquet(&path)?;
            let tmp = dir.join(format!("{name}.part"));
            shard::write_parquet(&tmp, &rows)?;
            std::fs::rename(&tmp, &path).map_err(|e| err(&path, e.to_string()))?;
            report.shards_rewritten += 1;
        }
        let bytes = std::fs::read(&path).map_err(|e| err(&path, e.to_string()))?;
        if name.ends_with(".summary.json") {
            let summary = shard::read_summary(&path)?;
            report.objects += 1;
            report.kept += summary.kept;
        }
        report.bytes += bytes.len() as u64;
        files.push(ManifestEntry {
            name: name.clone(),
            bytes: bytes.len() as u64,
            fnv1a64: digest(&bytes),
        });
    }
    report.files = files.len();
    let manifest = Manifest {
        format: FORMAT.into(),
        objects: report.objects,
        kept: report.kept,
        files,
    };
    let text = serde_json::to_string_pretty(&manifest).expect("a manifest serialises");
    shard::write_atomically(&dir.join(MANIFEST_FILE), text.as_bytes())?;
    Ok(report)
}

/// Reads `dir/manifest.json` (None when the folder has none: an unsealed run).
pub fn read(dir: &Path) -> Result<Option<Manifest>, SynthError> {
    let path = dir.join(MANIFEST_FILE);
    if !path.exists() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&path).map_err(|e| err(&path, e.to_string()))?;
    let manifest: Manifest =
        serde_json::from_str(&text).map_err(|e| err(&path, format!("not a run manifest: {e}")))?;
    if manifest.format != FORMAT {
        return Err(err(
            &path,
            format!("format {:?}, expected {FORMAT:?}", manifest.format),
        ));
    }
    Ok(Some(manifest))
}

/// Checks a sealed folder: every listed file present with its size and digest, and no run
/// file that the manifest does not list. An unsealed folder (no manifest) passes. Returns the
/// manifest.
pub fn verify(dir: &Path) -> Result<Option<Manifest>, SynthError> {
    let Some(manifest) = read(dir)? else {
        return Ok(None);
    };
    for entry in &manifest.files {
        let path = dir.join(&entry.name);
        let bytes = std::fs::read(&path).map_err(|e| {
            err(
                &path,
                format!("listed in {MANIFEST_FILE} but unreadable: {e}"),
            )
        })?;
        if bytes.len() as u64 != entry.bytes || digest(&bytes) != entry.fnv1a64 {
            return Err(err(
                &path,
                format!(
                    "does not match {MANIFEST_FILE}: {} bytes, digest {}; the manifest says {} bytes, digest {} (the file was changed or truncated; restore it from git, or reseal with `opendexgrasp synth seal` if the change is intended)",
                    bytes.len(),
                    digest(&bytes),
                    entry.bytes,
                    entry.fnv1a64
                ),
            ));
        }
    }
    let listed: std::collections::BTreeSet<&str> =
        manifest.files.iter().map(|e| e.name.as_str()).collect();
    if let Some(extra) = run_files(dir)?
        .into_iter()
        .find(|n| !listed.contains(n.as_str()))
    {
        return Err(err(
            &dir.join(&extra),
            format!(
                "is not listed in {MANIFEST_FILE} (from a run after sealing, or another run's file); reseal with `opendexgrasp synth seal --out {}`",
                dir.display()
            ),
        ));
    }
    Ok(Some(manifest))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shard::{GraspRecord, ObjectSummary, write_object};

    fn record(i: u32) -> GraspRecord {
        GraspRecord {
            object_id: "mug/000".into(),
            category: "mug".into(),
            grasp_index: i,
            seed: 0,
            grasp: [0.01 * i as f64; odg_core::ACTION_DIM],
            pregrasp: [0.02; odg_core::ACTION_DIM],
            squeeze: [0.03; odg_core::ACTION_DIM],
            energy_total: 1.0,
            energy_force_closure: 0.5,
            energy_distance_m: 0.01,
            energy_penetration_object_m: 0.0,
            energy_penetration_hand_m: 0.0,
            energy_self_penetration_m: 0.0,
            energy_joint_limits_rad: 0.0,
            penetration_depth_m: 0.001,
            contact_links: vec!["ffdistal".into()],
            contact_parts: vec!["handle".into()],
            contact_shares: vec![1.0],
            sim_paper_success: true,
            sim_paper_displacement_m: 0.002,
            sim_six_success: true,
            sim_six_directions_passed: 6,
            source: Some(shard::GraspSource::Scale),
        }
    }

    fn summary(kept: usize) -> ObjectSummary {
        ObjectSummary {
            object_id: "mug/000".into(),
            category: "mug".into(),
            seed: 0,
            candidates: 8,
            passed_energy: 4,
            passed_depth: 3,
            passed_sim: kept,
            kept,
            yield_fraction: kept as f64 / 8.0,
            six_direction_success_rate: Some(1.0),
            mean_penetration_depth_m: Some(0.001),
            seconds: 1.0,
            no_grasp_reason: None,
            stage_seconds: Default::default(),
            failures: Default::default(),
        }
    }

    #[test]
    fn a_sealed_folder_verifies_and_a_changed_or_extra_file_is_named() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("run.json"), "{}").unwrap();
        let rows: Vec<GraspRecord> = (0..3).map(record).collect();
        write_object(dir.path(), &rows, &summary(3), || {}).unwrap();
        let report = seal(dir.path()).unwrap();
        assert_eq!((report.objects, report.kept, report.files), (1, 3, 3));
        let manifest = verify(dir.path()).unwrap().expect("sealed");
        assert_eq!(manifest.kept, 3);
        let shard_path = dir.path().join("mug__000.parquet");
        assert!(shard::is_current_format(&shard_path).unwrap());
        assert_eq!(
            shard::read_parquet(&shard_path).unwrap(),
            rows.iter().map(shard::tests::as_stored).collect::<Vec<_>>()
        );

        // A changed summary is named.
        let summary_path = dir.path().join("mug__000.summary.json");
        let original = std::fs::read(&summary_path).unwrap();
        let mut changed = original.clone();
        changed.push(b'\n');
        std::fs::write(&summary_path, &changed).unwrap();
        let e = verify(dir.path()).unwrap_err().to_string();
        assert!(
            e.contains("mug__000.summary.json") && e.contains("does not match"),
            "{e}"
        );
        std::fs::write(&summary_path, &original).unwrap();
        verify(dir.path()).unwrap();

        // A file the manifest does not list is named.
        write_object(
            dir.path(),
            &rows,
            &ObjectSummary {
                object_id: "mug/001".into(),
                ..summary(3)
            },
            || {},
        )
        .unwrap();
        let e = verify(dir.path()).unwrap_err().to_string();
        assert!(e.contains("mug__001") && e.contains("not listed"), "{e}");
        // Resealing lists it.
        assert_eq!(seal(dir.path()).unwrap().objects, 2);
        verify(dir.path()).unwrap();
    }

    #[test]
    fn sealing_refuses_a_folder_being_written_or_without_run_json() {
        let dir = tempfile::tempdir().unwrap();
        let e = seal(dir.path()).unwrap_err().to_string();
        assert!(e.contains("run.json"), "{e}");
        std::fs::write(dir.path().join("run.json"), "{}").unwrap();
        std::fs::write(dir.path().join("mug__000.parquet.part"), "x").unwrap();
        let e = seal(dir.path()).unwrap_err().to_string();
        assert!(e.contains(".part"), "{e}");
    }
}
