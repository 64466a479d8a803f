//! Merging objects of one synthesis run into another run's folder.
//!
//! A run folder holds one run's settings (`run.json`) and a rerun with other settings is
//! refused, so that a folder never mixes two runs silently. Some objects only yield grasps
//! under other settings (large balls and tissue boxes need the friction-cone E_fc); merging
//! copies such objects' shard and summary from another run's folder into this one, replacing
//! objects that kept no grasp here, and records each in `merged.json` with the settings of the
//! run it came from and the summary it replaced. Objects that have grasps of this folder's own
//! run are never replaced (no data is lost).
//!
//! Kill-safety: the entry is written to `merged.json` first, then the shard, then the summary
//! (each atomically, through a `.part` file and a rename). An entry whose summary here differs
//! from its source's is unfinished; a rerun copies it again.

use crate::error::SynthError;
use crate::run::{RunManifest, read_manifest};
use crate::shard::{self, ObjectSummary, write_atomically};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One object merged into a folder.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MergedObject {
    /// Pool id.
    pub object_id: String,
    /// The folder it was copied from, as given.
    pub from: String,
    /// The settings of the run that synthesised it (that folder's `run.json`).
    pub run: RunManifest,
    /// The summary it replaced here (`None` when the object was absent here).
    pub replaced: Option<ObjectSummary>,
}

/// `merged.json`: every object merged into a folder, in merge order.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MergeLog {
    pub format: String,
    pub objects: Vec<MergedObject>,
}

impl MergeLog {
    pub const FORMAT: &'static str = "opendexgrasp.scale-merge/1";
    pub const FILE: &'static str = "merged.json";

    /// The log of `dir` (empty when it has none).
    pub fn try_read(dir: &Path) -> Result<Self, SynthError> {
        let path = dir.join(Self::FILE);
        if !path.exists() {
            return Ok(MergeLog {
                format: Self::FORMAT.into(),
                objects: Vec::new(),
            });
        }
        let err = |reason: String| SynthError::Shard {
            path: path.display().to_string(),
            reason,
        };
        let text = std::fs::read_to_string(&path).map_err(|e| err(e.to_string()))?;
        let log: MergeLog =
            serde_json::from_str(&text).map_err(|e| err(format!("not a merge log: {e}")))?;
        if log.format != Self::FORMAT {
            return Err(err(format!(
                "format {:?}, expected {:?}",
                log.format,
                Self::FORMAT
            )));
        }
        Ok(log)
    }

    fn write(&self, dir: &Path) -> Result<(), SynthError> {
        let path = dir.join(Self::FILE);
        let text = serde_json::to_string_pretty(self).expect("the log serialises (plain data)");
        write_atomically(&path, text.as_bytes())
    }
}

/// What [`merge_objects`] did.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct MergeReport {
    /// `(object, grasps)` copied in this invocation.
    pub merged: Vec<(String, usize)>,
    /// Objects merged by an earlier invocation (left as they are).
    pub already_merged: Vec<String>,
}

fn read_bytes(path: &Path) -> Result<Vec<u8>, SynthError> {
    std::fs::read(path).map_err(|e| SynthError::Shard {
        path: path.display().to_string(),
        reason: e.to_string(),
    })
}

/// Every finished object of `dir` with its summary, in file-name order.
fn finished_objects(dir: &Path) -> Result<Vec<ObjectSummary>, SynthError> {
    let err = |e: std::io::Error| SynthError::Shard {
        path: dir.display().to_string(),
        reason: e.to_string(),
    };
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(err)?
        .map(|e| e.map(|e| e.path()))
        .collect::<Result<_, _>>()
        .map_err(err)?;
    paths.sort();
    paths
        .iter()
        .filter(|p| p.to_string_lossy().ends_with(".summary.json"))
        .map(|p| shard::read_summary(p))
        .collect()
}

/// Copies objects of the run in `from` into the run folder `into` (see the module docs).
///
/// `only`: these objects (each must have grasps in `from` and none in `into`); `None`: every
/// object with grasps in `from` that kept none in `into` or is absent there.
///
/// # Errors
/// A folder without a readable `run.json`, the same folder twice, a listed object that `from`
/// has no grasp for or that has grasps of its own in `into`, a shard whose row count differs
/// from its summary, or a file that cannot be read or written — each naming the file or id.
pub fn merge_objects(
    from: &Path,
    into: &Path,
    only: Option<&[String]>,
) -> Result<MergeReport, SynthError> {
    let source_run = read_manifest(from)?;
    read_manifest(into)?;
    let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if same(from, into) {
        return Err(SynthError::Shard {
            path: into.display().to_string(),
            reason: "merging a folder into itself".into(),
        });
    }
    let refuse = |id: &str, reason: String| SynthError::Shard {
        path: into.display().to_string(),
        reason: format!("cannot merge {id}: {reason}"),
    };
    let here = |id: &str| -> Result<Option<ObjectSummary>, SynthError> {
        let path = shard::object_paths(into, id).1;
        if path.exists() {
            shard::read_summary(&path).map(Some)
        } else {
            Ok(None)
        }
    };
    let mut log = MergeLog::try_read(into)?;
    let logged = |log: &MergeLog, id: &str| log.objects.iter().position(|m| m.object_id == id);
    let done = |id: &str| -> Result<bool, SynthError> {
        let (src, dst) = (
            shard::object_paths(from, id).1,
            shard::object_paths(into, id).1,
        );
        Ok(dst.exists() && read_bytes(&src)? == read_bytes(&dst)?)
    };

    let candidates: Vec<ObjectSummary> = match only {
        Some(ids) => ids
            .iter()
            .map(|id| {
                let path = shard::object_paths(from, id).1;
                if !path.exists() {
                    return Err(refuse(
                        id,
                        format!("{} has no finished object {id}", from.display()),
                    ));
                }
                let s = shard::read_summary(&path)?;
                if s.kept == 0 {
                    return Err(refuse(
                        id,
                        format!("it kept no grasp in {} either", from.display()),
                    ));
                }
                Ok(s)
            })
            .collect::<Result<_, _>>()?,
        None => finished_objects(from)?
            .into_iter()
            .filter(|s| s.kept > 0)
            .collect(),
    };

    let mut report = MergeReport::default();
    for source in candidates {
        let id = source.object_id.clone();
        let existing = here(&id)?;
        let entry = logged(&log, &id);
        if entry.is_some() && done(&id)? {
            report.already_merged.push(id);
            continue;
        }
        match (&existing, entry) {
            // An unfinished earlier merge: its entry keeps the summary it replaced.
            (_, Some(_)) => {}
            (Some(s), None) if s.kept > 0 => {
                if only.is_some() {
                    return Err(refuse(
                        &id,
                        format!(
                            "{} holds {} grasps of its own run; merging would replace them",
                            into.display(),
                            s.kept
                        ),
                    ));
                }
                continue;
            }
            (replaced, None) => {
                log.objects.push(MergedObject {
                    object_id: id.clone(),
                    from: from.display().to_string(),
                    run: source_run.clone(),
                    replaced: replaced.clone(),
                });
                log.write(into)?;
            }
        }
        let (src_shard, src_summary) = shard::object_paths(from, &id);
        let (dst_shard, dst_summary) = shard::object_paths(into, &id);
        let rows = shard::read_parquet(&src_shard)?.len();
        if rows != source.kept {
            return Err(SynthError::Shard {
                path: src_shard.display().to_string(),
                reason: format!("{rows} rows, but its summary says {} kept", source.kept),
            });
        }
        write_atomically(&dst_shard, &read_bytes(&src_shard)?)?;
        // The summary last: it marks the object finished.
        write_atomically(&dst_summary, &read_bytes(&src_summary)?)?;
        report.merged.push((id, rows));
    }
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::SynthConfig;
    use crate::shard::tests::record;

    fn run_folder(dir: &Path, seed: u64, friction: f64) {
        std::fs::create_dir_all(dir).unwrap();
        let mut config = SynthConfig::default();
        config.weights.force_closure_friction = friction;
        let manifest = RunManifest {
            format: RunManifest::FORMAT.into(),
            seed,
            per_object: 4,
            config,
        };
        std::fs::write(
            dir.join("run.json"),
            serde_json::to_string_pretty(&manifest).unwrap(),
        )
        .unwrap();
    }

    fn object(dir: &Path, id: &str, kept: usize) {
        let records: Vec<_> = (0..kept as u32).map(record).collect();
        let summary = ObjectSummary {
            object_id: id.into(),
            category: id.split('/').next().unwrap().into(),
            seed: 0,
            candidates: 8,
            passed_energy: kept,
            passed_depth: kept,
            passed_sim: kept,
            kept,
            yield_fraction: kept as f64 / 8.0,
            six_direction_success_rate: None,
            mean_penetration_depth_m: None,
            seconds: 0.0,
            no_grasp_reason: (kept == 0).then(|| "none passed".to_string()),
            stage_seconds: Default::default(),
            failures: Default::default(),
        };
        shard::write_object(dir, &records, &summary, || {}).unwrap();
    }

    /// A frictionless run folder and a friction-cone one, both empty.
    fn two_runs() -> (tempfile::TempDir, PathBuf, PathBuf) {
        let tmp = tempfile::tempdir().unwrap();
        let (main, other) = (tmp.path().join("main"), tmp.path().join("friction"));
        run_folder(&main, 0, 0.0);
        run_folder(&other, 0, 1.0);
        (tmp, main, other)
    }

    #[test]
    fn empty_objects_are_filled_from_the_other_run_and_grasps_are_never_replaced() {
        let (_tmp, main, other) = two_runs();
        object(&main, "ball/009", 0);
        object(&main, "can/000", 3);
        object(&other, "ball/009", 2);
        object(&other, "can/000", 4);
        object(&other, "box/001", 1);
        object(&other, "tissue_box/009", 0);

        let r = merge_objects(&other, &main, None).unwrap();
        assert_eq!(
            r.merged,
            vec![("ball/009".to_string(), 2), ("box/001".to_string(), 1)]
        );
        // can/000 keeps its own 3 grasps.
        let can = shard::read_summary(&shard::object_paths(&main, "can/000").1).unwrap();
        assert_eq!(can.kept, 3);
        assert_eq!(
            shard::read_parquet(&shard::object_paths(&main, "ball/009").0)
                .unwrap()
                .len(),
            2
        );
        let log = MergeLog::try_read(&main).unwrap();
        assert_eq!(log.objects.len(), 2);
        assert_eq!(log.objects[0].object_id, "ball/009");
        assert_eq!(
            log.objects[0].run.config.weights.force_closure_friction,
            1.0
        );
        assert_eq!(log.objects[0].replaced.as_ref().map(|s| s.kept), Some(0));
        assert_eq!(log.objects[1].replaced, None);

        // A rerun changes nothing.
        let again = merge_objects(&other, &main, None).unwrap();
        assert!(again.merged.is_empty());
        assert_eq!(again.already_merged, vec!["ball/009", "box/001"]);
        assert_eq!(MergeLog::try_read(&main).unwrap(), log);

        // Listing an object with grasps of its own, or one the source has none for, is refused.
        let e = merge_objects(&other, &main, Some(&["can/000".into()]))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("can/000") && e.contains("3 grasps of its own run"),
            "{e}"
        );
        let e = merge_objects(&other, &main, Some(&["tissue_box/009".into()]))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("tissue_box/009") && e.contains("no grasp"),
            "{e}"
        );
        let e = merge_objects(&main, &main, None).unwrap_err().to_string();
        assert!(e.contains("into itself"), "{e}");
    }

    #[test]
    fn a_merge_killed_after_its_log_entry_is_finished_by_the_rerun() {
        let (_tmp, main, other) = two_runs();
        object(&main, "ball/009", 0);
        object(&other, "ball/009", 2);
        merge_objects(&other, &main, None).unwrap();
        // As if killed between the shard and the summary: the old summary is back.
        let (_, summary) = shard::object_paths(&main, "ball/009");
        let old = MergeLog::try_read(&main).unwrap().objects[0]
            .replaced
            .clone()
            .unwrap();
        std::fs::write(&summary, serde_json::to_string_pretty(&old).unwrap()).unwrap();
        let r = merge_objects(&other, &main, None).unwrap();
        assert_eq!(r.merged, vec![("ball/009".to_string(), 2)]);
        let log = MergeLog::try_read(&main).unwrap();
        assert_eq!(log.objects.len(), 1, "one entry, not a second");
        assert_eq!(log.objects[0].replaced.as_ref().map(|s| s.kept), Some(0));
        assert_eq!(shard::read_summary(&summary).unwrap().kept, 2);
    }
}
