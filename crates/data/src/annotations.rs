//! The annotation store and the `annotate` stage.
//!
//! Layout: next to the Scale shards, `annotations/<shard stem>.jsonl`, one JSON line per
//! annotated grasp ([`StoredAnnotation`]), appended and flushed as each grasp finishes, so a
//! killed run loses at most the grasps in flight. A re-run skips every grasp that has a
//! line (resumable). Each line records a digest of the grasp it describes: when a shard is
//! written again with another grasp under the same key (a transfer pair redone with changed
//! demonstrations), the old line no longer applies — the grasp is annotated again and the
//! dataset build uses the matching line. Grasps that could not be annotated are listed, with
//! the reason, in `annotations/skipped.jsonl` (appended per run) and never get an annotation
//! line.

use crate::error::DataError;
use crate::scene::{GraspScene, HandContext, ObjectContext, SkipReason, grasp_key};
use odg_annotate::{
    AnnotationRecord, LinkContactFact, OfflineAnnotator, VlmClient, run_concurrent,
};
use odg_objects::ObjectPool;
use odg_render::RenderConfig;
use odg_synth::shard::GraspRecord;
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// One stored line.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StoredAnnotation {
    pub object_id: String,
    pub grasp_index: u32,
    pub seed: u64,
    /// The contact line the annotator was given.
    pub contact_text: String,
    /// The measured contacts behind it.
    pub contacts: Vec<LinkContactFact>,
    pub record: AnnotationRecord,
    /// [`grasp_digest`] of the grasp it describes. Lines written before session 7 have none
    /// and are trusted for their key.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grasp_digest: Option<String>,
}

impl StoredAnnotation {
    /// `object#grasp@seed`.
    pub fn key(&self) -> String {
        grasp_key(&self.object_id, self.grasp_index, self.seed)
    }

    /// Whether this line describes `record`: same key and, when the line has a digest, the
    /// same grasp.
    pub fn describes(&self, record: &GraspRecord) -> bool {
        self.object_id == record.object_id
            && self.grasp_index == record.grasp_index
            && self.seed == record.seed
            && self
                .grasp_digest
                .as_ref()
                .is_none_or(|d| *d == grasp_digest(record))
    }
}

/// FNV-1a (64 bit) over the bits of the grasp's 31 numbers, as 16 hex digits: what an
/// annotation line is checked against.
pub fn grasp_digest(record: &GraspRecord) -> String {
    format!("{:016x}", odg_core::digest::fnv1a_f64(record.grasp))
}

/// Which annotator to run.
#[derive(Debug)]
pub enum Annotator {
    /// The offline stand-in for a VLM (part semantics + contacts).
    Offline(OfflineAnnotator),
    /// A VLM over the chat-completions API.
    Vlm(VlmClient),
}

/// Settings of [`annotate_scale`].
#[derive(Debug)]
pub struct AnnotateOptions {
    pub annotator: Annotator,
    /// Grasps annotated at once (VLM requests in flight). Default 4.
    pub concurrency: usize,
    /// Side of the six views sent to the VLM, pixels. Default 448.
    pub vlm_view_px: u32,
    /// Annotate at most this many new grasps (None: all).
    pub limit: Option<usize>,
}

impl AnnotateOptions {
    /// Defaults around `annotator`.
    pub fn new(annotator: Annotator) -> Self {
        AnnotateOptions {
            annotator,
            concurrency: 4,
            vlm_view_px: 448,
            limit: None,
        }
    }
}

/// What a run did.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct AnnotateReport {
    /// Grasps annotated by this run.
    pub annotated: usize,
    /// Of those, functional.
    pub functional: usize,
    /// Grasps that already had an annotation (skipped: resumed).
    pub already_annotated: usize,
    /// Of the grasps annotated by this run, those whose key had a line for another grasp (the
    /// shard was written again since): annotated again.
    pub stale_replaced: usize,
    /// Grasps or shards skipped, with reasons.
    pub skipped: Vec<SkipReason>,
    /// Shards read.
    pub shards: usize,
}

/// The annotation folder of a Scale folder.
pub fn annotations_dir(scale_dir: &Path) -> PathBuf {
    scale_dir.join("annotations")
}

/// The store file of a shard.
pub fn store_path(scale_dir: &Path, shard: &Path) -> PathBuf {
    let stem = shard
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    annotations_dir(scale_dir).join(format!("{stem}.jsonl"))
}

/// Reads a store file; malformed lines are returned as skip reasons (with the line number),
/// not as annotations. A missing file is an empty store.
pub fn read_annotations(
    path: &Path,
) -> Result<(Vec<StoredAnnotation>, Vec<SkipReason>), DataError> {
    if !path.exists() {
        return Ok((Vec::new(), Vec::new()));
    }
    let text = std::fs::read_to_string(path).map_err(DataError::io(path))?;
    let (mut ok, mut bad) = (Vec::new(), Vec::new());
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        match serde_json::from_str::<StoredAnnotation>(line) {
            Ok(a) => ok.push(a),
            Err(e) => bad.push(SkipReason {
                what: format!("{}:{}", path.display(), i + 1),
                reason: format!("not an annotation line: {e}"),
            }),
        }
    }
    Ok((ok, bad))
}

/// A Scale shard, read and checked.
pub(crate) struct ScaleShard {
    pub path: PathBuf,
    pub object_id: String,
    pub records: Vec<GraspRecord>,
}

/// Lists and reads the Scale shards of `dir` (`*.parquet`, sorted). A file that is not an
/// OpenDex-Scale shard (another schema, unreadable, rows of another object than its name
/// says, no summary) is skipped with a reason.
pub(crate) fn read_scale_shards(
    dir: &Path,
) -> Result<(Vec<ScaleShard>, Vec<SkipReason>), DataError> {
    if !dir.is_dir() {
        return Err(DataError::BadInput {
            path: dir.to_path_buf(),
            reason: "not a folder (expected the output folder of `opendexgrasp synth`)".into(),
        });
    }
    // A sealed folder (the committed `data/opendex-scale`) must match its manifest.
    odg_synth::manifest::verify(dir).map_err(|e| DataError::BadInput {
        path: dir.to_path_buf(),
        reason: e.to_string(),
    })?;
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(DataError::io(dir))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "parquet"))
        .collect();
    paths.sort();
    let (mut shards, mut skipped) = (Vec::new(), Vec::new());
    for path in paths {
        let skip = |reason: String| SkipReason {
            what: path.display().to_string(),
            reason,
        };
        let records = match odg_synth::shard::read_parquet(&path) {
            Ok(r) => r,
            Err(e) => {
                skipped.push(skip(format!("not an OpenDex-Scale shard: {e}")));
                continue;
            }
        };
        let Some(first) = records.first() else {
            continue;
        };
        let object_id = first.object_id.clone();
        if let Some(r) = records.iter().find(|r| r.object_id != object_id) {
            skipped.push(skip(format!(
                "rows of two objects (`{object_id}` and `{}`); a shard holds one object",
                r.object_id
            )));
            continue;
        }
        let (expected, summary) = odg_synth::shard::object_paths(dir, &object_id);
        if expected.file_name() != path.file_name() {
            skipped.push(skip(format!(
                "rows of `{object_id}`, whose shard would be {}: a foreign or renamed shard",
                expected.display()
            )));
            continue;
        }
        if !odg_synth::shard::is_finished(dir, &object_id) {
            skipped.push(skip(format!(
                "no object summary {} (an unfinished synthesis run)",
                summary.display()
            )));
            continue;
        }
        shards.push(ScaleShard {
            path,
            object_id,
            records,
        });
    }
    Ok((shards, skipped))
}

fn log_skips(scale_dir: &Path, skipped: &[SkipReason]) -> Result<(), DataError> {
    for s in skipped {
        log::warn!("skipped {}: {}", s.what, s.reason);
    }
    if skipped.is_empty() {
        return Ok(());
    }
    let path = annotations_dir(scale_dir).join("skipped.jsonl");
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .map_err(DataError::io(&path))?;
    for s in skipped {
        writeln!(
            f,
            "{}",
            serde_json::to_string(s).expect("plain data serialises")
        )
        .map_err(DataError::io(&path))?;
    }
    Ok(())
}

/// Annotates every not-yet-annotated grasp of the Scale folder `scale_dir`.
pub fn annotate_scale(
    scale_dir: &Path,
    pool: &ObjectPool,
    hand: &HandContext,
    options: &AnnotateOptions,
) -> Result<AnnotateReport, DataError> {
    let (shards, mut skipped) = read_scale_shards(scale_dir)?;
    let dir = annotations_dir(scale_dir);
    std::fs::create_dir_all(&dir).map_err(DataError::io(&dir))?;
    let mut report = AnnotateReport {
        shards: shards.len(),
        ..Default::default()
    };
    let mut budget = options.limit.unwrap_or(usize::MAX);
    for shard in &shards {
        if budget == 0 {
            break;
        }
        let store = store_path(scale_dir, &shard.path);
        let (existing, bad_lines) = read_annotations(&store)?;
        skipped.extend(bad_lines);
        let keys: BTreeSet<String> = existing.iter().map(|a| a.key()).collect();
        let pending: Vec<&GraspRecord> = shard
            .records
            .iter()
            .filter(|r| !existing.iter().any(|a| a.describes(r)))
            .collect();
        report.already_annotated += shard.records.len() - pending.len();
        if pending.is_empty() {
            continue;
        }
        let pending: Vec<&GraspRecord> = pending.into_iter().take(budget).collect();
        budget -= pending.len();
        report.stale_replaced += pending
            .iter()
            .filter(|r| keys.contains(&grasp_key(&r.object_id, r.grasp_index, r.seed)))
            .count();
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
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&store)
            .map_err(DataError::io(&store))?;
        let writer = Mutex::new(file);
        let render = RenderConfig::with_size(options.vlm_view_px);
        let object_pngs: Option<Vec<Vec<u8>>> = match &options.annotator {
            Annotator::Vlm(_) => match object.object_views(&render) {
                Ok(v) => Some(
                    v.iter()
                        .map(|im| {
                            im.to_png()
                                .expect("in-memory PNG encoding of a valid image")
                        })
                        .collect(),
                ),
                Err(e) => {
                    skipped.push(SkipReason {
                        what: shard.object_id.clone(),
                        reason: format!("object views failed: {e}"),
                    });
                    continue;
                }
            },
            Annotator::Offline(_) => None,
        };
        let results = run_concurrent(
            &pending,
            options.concurrency,
            |_, r| -> Result<bool, SkipReason> {
                let key = grasp_key(&r.object_id, r.grasp_index, r.seed);
                let scene = GraspScene::try_new(hand, &object, &key, &r.grasp)?;
                let facts = scene.facts(&object);
                let record = match &options.annotator {
                    Annotator::Offline(a) => a.annotate(&facts).map_err(|e| SkipReason {
                        what: key.clone(),
                        reason: e.to_string(),
                    })?,
                    Annotator::Vlm(client) => {
                        let mut views: Vec<Vec<u8>> = scene
                            .grasp_views(&object, &render)?
                            .iter()
                            .map(|im| {
                                im.to_png()
                                    .expect("in-memory PNG encoding of a valid image")
                            })
                            .collect();
                        views.extend(object_pngs.clone().unwrap_or_default());
                        client
                            .annotate(&facts, &views)
                            .map_err(|e| SkipReason {
                                what: key.clone(),
                                reason: e.to_string(),
                            })?
                            .record
                    }
                };
                let functional = record.annotation.functional;
                let line = StoredAnnotation {
                    object_id: r.object_id.clone(),
                    grasp_index: r.grasp_index,
                    seed: r.seed,
                    contact_text: facts.contact_text,
                    contacts: facts.contacts,
                    record,
                    grasp_digest: Some(grasp_digest(r)),
                };
                let text = serde_json::to_string(&line).expect("plain data serialises");
                let mut f = writer.lock().expect("store writer lock");
                writeln!(f, "{text}")
                    .and_then(|_| f.flush())
                    .map_err(|e| SkipReason {
                        what: key.clone(),
                        reason: format!("writing {}: {e}", store.display()),
                    })?;
                Ok(functional)
            },
        );
        for r in results {
            match r {
                Ok(functional) => {
                    report.annotated += 1;
                    report.functional += functional as usize;
                }
                Err(s) => skipped.push(s),
            }
        }
    }
    log_skips(scale_dir, &skipped)?;
    report.skipped = skipped;
    Ok(report)
}
