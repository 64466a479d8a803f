//! OpenDex-Align output: per pair, the demonstrations' shard (`demo/`) and the kept
//! transfers' shards (`transfer/`), both in the OpenDex-Scale Parquet schema (odg-synth's
//! `shard`), a per-pair report (`pairs/<category>__<size>.json`, written last: a pair is
//! finished exactly when its report exists, so reruns skip it) and the totals in
//! `align_manifest.json` (what `dataset stats` reads).

use crate::error::TransferError;
use crate::pipeline::{AttemptReport, TransferConfig, fit_pair, prepare, transfer_one};
use crate::store::{CachedShapes, TrainedFrom, load_pair_shapes, save_pair_shapes};
use odg_core::GraspAction;
use odg_core::grasp_file::ParsedGrasp;
use odg_objects::{CategorySizePair, ObjectPool, Split};
use odg_sim::Protocol;
use odg_synth::pipeline::{PostConfig, grasp_contacts, pregrasp_and_squeeze};
use odg_synth::shard::{GraspRecord, GraspSource, ObjectSummary, write_object};
use odg_synth::{Kinematics, SynthHand};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Format tag of `align_manifest.json`.
pub const ALIGN_FORMAT: &str = "opendexgrasp-align/1";

/// One finished pair.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PairReport {
    pub category: String,
    pub size_class: String,
    pub representative_id: String,
    /// Demonstrations on the representative that were transferred.
    pub demonstrations: usize,
    /// Target instances (the pair's non-test instances other than the representative).
    pub targets: Vec<String>,
    /// Demonstration × target attempts.
    pub transfer_attempts: usize,
    /// Attempts that passed the validation filter.
    pub transfer_successes: usize,
    /// DeepSDF reconstruction Chamfer distance per instance, metres.
    pub chamfer_m: BTreeMap<String, f64>,
    /// Final clamped-L1 training loss (normalised units).
    pub deepsdf_final_loss: f64,
    pub attempts: Vec<AttemptReport>,
    /// Seconds of the run that finished the pair (a resumed pair counts only its last run).
    pub seconds: f64,
    /// Whether the DeepSDF decoder was loaded from `OUT/decoders/` instead of trained.
    #[serde(default)]
    pub deepsdf_reused: bool,
    /// Seconds the DeepSDF training and reconstruction check took when they ran (also when
    /// reused: the saved figure).
    #[serde(default)]
    pub deepsdf_seconds: f64,
    /// Seconds each target's transfers took (when they ran, also for targets finished by an
    /// earlier, killed run).
    #[serde(default)]
    pub target_seconds: BTreeMap<String, f64>,
    /// [`demo_digest`] of the transferred demonstrations (absent before session 6).
    #[serde(default)]
    pub demo_digest: Option<String>,
}

/// One target's finished attempts (`pairs/<category>__<size>.targets/<id>.json`), written
/// after its shard: a rerun of a killed pair skips the targets it finds here.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetDone {
    pub target_id: String,
    pub seed: u64,
    pub demonstrations: usize,
    /// [`demo_digest`] of the demonstrations (absent in files from before session 6, which
    /// are then matched by count only).
    #[serde(default)]
    pub demo_digest: Option<String>,
    pub attempts: Vec<AttemptReport>,
    pub seconds: f64,
}

/// Totals over the finished pairs (`align_manifest.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AlignManifest {
    pub format: String,
    pub pairs: usize,
    pub demonstrations: usize,
    pub transfer_attempts: usize,
    pub transfer_successes: usize,
    /// `transfer_successes / transfer_attempts` (0 with no attempt).
    pub transfer_ratio: f64,
    /// Grasp rows in `demo/` plus `transfer/`.
    pub rows: usize,
    /// The settings every pair of the folder was transferred with.
    pub config: TransferConfig,
    /// The run seed (absent in manifests written before session 8).
    #[serde(default)]
    pub seed: Option<u64>,
}

/// The file name stem of a pair.
pub fn pair_stem(pair: &CategorySizePair) -> String {
    format!("{}__{}", pair.category, pair.size_class.as_str())
}

fn write_atomic(path: &Path, text: &str) -> Result<(), TransferError> {
    let tmp = PathBuf::from(format!("{}.part", path.display()));
    std::fs::write(&tmp, text).map_err(|e| TransferError::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| TransferError::io(path, e))
}

/// A fingerprint of demonstrations (FNV-1a over the bits of their actions): a rerun whose
/// demonstrations differ from a finished pair's, even in number only, transfers again.
pub fn demo_digest(demos: &[GraspAction]) -> String {
    let h = odg_core::digest::fnv1a_f64(demos.iter().flat_map(|a| a.to_vec()));
    format!("{h:016x}/{}", demos.len())
}

/// Whether a file recording `recorded_digest` (absent in files from before session 6) and
/// `recorded_count` demonstrations was made from `demos` (digest `digest`): by the digest
/// when it has one, else by the number.
fn same_demonstrations(
    recorded_digest: Option<&str>,
    recorded_count: usize,
    digest: &str,
    count: usize,
) -> bool {
    match recorded_digest {
        Some(d) => d == digest,
        None => recorded_count == count,
    }
}

/// What `out` holds of `pair`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PairStatus {
    /// Not finished (or never started).
    Open,
    /// Finished with these demonstrations (or, for a report from before session 6 without a
    /// digest, with as many demonstrations: such a report is trusted).
    Finished,
    /// Finished with other demonstrations: the pair is transferred again.
    Stale,
}

/// Whether `pair` is finished in `out` with `demos`.
pub fn pair_status(
    out: &Path,
    pair: &CategorySizePair,
    demos: &[GraspAction],
) -> Result<PairStatus, TransferError> {
    let path = out.join("pairs").join(format!("{}.json", pair_stem(pair)));
    if !path.exists() {
        return Ok(PairStatus::Open);
    }
    let text = std::fs::read_to_string(&path).map_err(|e| TransferError::io(&path, e))?;
    let report: PairReport =
        serde_json::from_str(&text).map_err(|e| TransferError::io(&path, e))?;
    let same = same_demonstrations(
        report.demo_digest.as_deref(),
        report.demonstrations,
        &demo_digest(demos),
        demos.len(),
    );
    Ok(if same {
        PairStatus::Finished
    } else {
        PairStatus::Stale
    })
}

/// Record of a demonstration on its own object (measured: contacts, depth, simulation).
fn demo_record<K: Kinematics>(
    hand: &SynthHand<K>,
    object: &odg_synth::pipeline::PreparedObject,
    action: &GraspAction,
    index: usize,
    seed: u64,
) -> Result<GraspRecord, TransferError> {
    let post = PostConfig::default();
    let (depth, contacts) = grasp_contacts(hand, object, action, &post)
        .map_err(|e| TransferError::stage("demo contacts", e))?;
    let (pre, squeeze) = pregrasp_and_squeeze(hand, object, action, &post)
        .map_err(|e| TransferError::stage("demo pregrasp", e))?;
    let sim = object.simulator.evaluate(
        index,
        &ParsedGrasp {
            grasp: *action,
            pregrasp: Some(pre),
            squeeze: Some(squeeze),
        },
        Protocol::Both,
    );
    let arr = |a: &GraspAction| -> [f64; odg_core::ACTION_DIM] {
        a.to_vec().try_into().expect("an action has 31 numbers")
    };
    Ok(GraspRecord {
        object_id: object.id.clone(),
        category: object.category.clone(),
        grasp_index: index as u32,
        seed,
        grasp: arr(action),
        pregrasp: arr(&pre),
        squeeze: arr(&squeeze),
        energy_total: f64::NAN,
        energy_force_closure: f64::NAN,
        energy_distance_m: f64::NAN,
        energy_penetration_object_m: f64::NAN,
        energy_penetration_hand_m: f64::NAN,
        energy_self_penetration_m: f64::NAN,
        energy_joint_limits_rad: f64::NAN,
        penetration_depth_m: depth,
        contact_links: contacts.iter().map(|c| c.0.clone()).collect(),
        contact_parts: contacts.iter().map(|c| c.1.clone()).collect(),
        contact_shares: contacts.iter().map(|c| c.2).collect(),
        sim_paper_success: sim.paper_success(),
        sim_paper_displacement_m: sim.paper.as_ref().map_or(f64::NAN, |p| p.displacement_m),
        sim_six_success: sim.six_dir_success(),
        sim_six_directions_passed: sim.six_dir.as_ref().map_or(0, |s| {
            s.directions.iter().filter(|d| d.success).count() as i32
        }),
        source: Some(GraspSource::Demo),
    })
}

fn summary(
    id: &str,
    category: &str,
    seed: u64,
    records: &[GraspRecord],
    tried: usize,
    seconds: f64,
) -> ObjectSummary {
    let mean = |v: Vec<f64>| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
    ObjectSummary {
        object_id: id.into(),
        category: category.into(),
        seed,
        candidates: tried,
        passed_energy: tried,
        passed_depth: tried,
        passed_sim: records.len(),
        kept: records.len(),
        yield_fraction: if tried == 0 {
            0.0
        } else {
            records.len() as f64 / tried as f64
        },
        six_direction_success_rate: mean(
            records
                .iter()
                .map(|r| f64::from(u8::from(r.sim_six_success)))
                .collect(),
        ),
        mean_penetration_depth_m: mean(records.iter().map(|r| r.penetration_depth_m).collect()),
        seconds,
        no_grasp_reason: records
            .is_empty()
            .then(|| "no transfer passed validation".to_string()),
        stage_seconds: Default::default(),
        failures: Default::default(),
    }
}

/// Transfers `demos` (actions on `pair.representative_id`) to the pair's other non-test
/// instances and writes the pair's shards and report into `out`.
pub fn run_pair<K: Kinematics>(
    hand: &SynthHand<K>,
    pool: &ObjectPool,
    pair: &CategorySizePair,
    demos: &[GraspAction],
    config: &TransferConfig,
    out: &Path,
    seed: u64,
    max_targets: Option<usize>,
) -> Result<PairReport, TransferError> {
    let start = Instant::now();
    for sub in ["demo", "transfer", "pairs"] {
        let d = out.join(sub);
        std::fs::create_dir_all(&d).map_err(|e| TransferError::io(&d, e))?;
    }
    let train_ids: Vec<String> = pair
        .instance_ids
        .iter()
        .filter(|id| {
            pool.info(id)
                .is_ok_and(|i| !matches!(i.split, Split::Test | Split::Reserve))
        })
        .cloned()
        .collect();
    let mut targets: Vec<String> = train_ids
        .iter()
        .filter(|id| **id != pair.representative_id)
        .cloned()
        .collect();
    if let Some(m) = max_targets {
        targets.truncate(m);
    }
    let stem = pair_stem(pair);
    let from = TrainedFrom::new(&train_ids, config, seed);
    let decoder_dir = out.join("decoders");
    let (shapes, deepsdf_reused, deepsdf_seconds) =
        match load_pair_shapes(&decoder_dir, &stem, &from)? {
            CachedShapes::Reused {
                shapes,
                fit_seconds,
            } => (shapes, true, fit_seconds),
            other => {
                if let CachedShapes::Stale(why) = other {
                    eprintln!("{stem}: {why}; training again");
                }
                let t0 = Instant::now();
                let shapes = fit_pair(pool, &train_ids, config, seed)?;
                let secs = t0.elapsed().as_secs_f64();
                save_pair_shapes(&decoder_dir, &stem, &shapes, &from, secs)?;
                (shapes, false, secs)
            }
        };
    let source = prepare(pool, &pair.representative_id, seed)?;
    let demo_records: Vec<GraspRecord> = demos
        .iter()
        .enumerate()
        .map(|(i, a)| demo_record(hand, &source, a, i, seed))
        .collect::<Result<_, _>>()?;
    let demo_dir = out.join("demo");
    write_object(
        &demo_dir,
        &demo_records,
        &summary(
            &source.id,
            &source.category,
            seed,
            &demo_records,
            demos.len(),
            0.0,
        ),
        || {},
    )
    .map_err(|e| TransferError::io(&demo_dir, e))?;
    let digest = demo_digest(demos);
    let mut attempts = Vec::new();
    let mut target_seconds = BTreeMap::new();
    let targets_dir = out.join("pairs").join(format!("{stem}.targets"));
    std::fs::create_dir_all(&targets_dir).map_err(|e| TransferError::io(&targets_dir, e))?;
    for t in &targets {
        let done_path = targets_dir.join(format!("{}.json", t.replace('/', "__")));
        if let Some(done) = read_target_done(&done_path, t, seed, demos.len(), &digest)? {
            target_seconds.insert(t.clone(), done.seconds);
            attempts.extend(done.attempts);
            continue;
        }
        let t0 = Instant::now();
        let target = prepare(pool, t, seed)?;
        use rayon::prelude::*;
        let results: Vec<Result<(AttemptReport, Option<GraspRecord>), TransferError>> = demos
            .par_iter()
            .enumerate()
            .map(|(i, a)| transfer_one(hand, &shapes, &source, &target, a, i, config, seed))
            .collect();
        let mut kept = Vec::new();
        let mut target_attempts = Vec::new();
        for r in results {
            let (rep, rec) = r?;
            target_attempts.push(rep);
            kept.extend(rec);
        }
        let seconds = t0.elapsed().as_secs_f64();
        let dir = out.join("transfer");
        write_object(
            &dir,
            &kept,
            &summary(t, &target.category, seed, &kept, demos.len(), seconds),
            || {},
        )
        .map_err(|e| TransferError::io(&dir, e))?;
        let done = TargetDone {
            target_id: t.clone(),
            seed,
            demonstrations: demos.len(),
            demo_digest: Some(digest.clone()),
            attempts: target_attempts,
            seconds,
        };
        write_atomic(
            &done_path,
            &serde_json::to_string_pretty(&done).expect("plain data"),
        )?;
        target_seconds.insert(t.clone(), seconds);
        attempts.extend(done.attempts);
    }
    let report = PairReport {
        category: pair.category.clone(),
        size_class: pair.size_class.as_str().into(),
        representative_id: pair.representative_id.clone(),
        demonstrations: demos.len(),
        targets,
        transfer_attempts: attempts.len(),
        transfer_successes: attempts.iter().filter(|a| a.kept).count(),
        chamfer_m: shapes.chamfer_m,
        deepsdf_final_loss: shapes.decoder.final_loss,
        attempts,
        seconds: start.elapsed().as_secs_f64(),
        deepsdf_reused,
        deepsdf_seconds,
        target_seconds,
        demo_digest: Some(digest),
    };
    let path = out.join("pairs").join(format!("{stem}.json"));
    write_atomic(
        &path,
        &serde_json::to_string_pretty(&report).expect("plain data"),
    )?;
    Ok(report)
}

/// A target finished by an earlier run of the same pair, seed and demonstrations (None if
/// absent or from another run, which is then redone). `digest` is [`demo_digest`]'s; a file
/// without one (before session 6) is matched by the number of demonstrations.
fn read_target_done(
    path: &Path,
    target: &str,
    seed: u64,
    demonstrations: usize,
    digest: &str,
) -> Result<Option<TargetDone>, TransferError> {
    if !path.exists() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(path).map_err(|e| TransferError::io(path, e))?;
    let done: TargetDone = serde_json::from_str(&text).map_err(|e| TransferError::io(path, e))?;
    let same_demos = same_demonstrations(
        done.demo_digest.as_deref(),
        done.demonstrations,
        digest,
        demonstrations,
    );
    Ok((done.target_id == target && done.seed == seed && same_demos).then_some(done))
}

/// Recomputes `align_manifest.json` from the finished pair reports in `out`.
pub fn write_manifest(
    out: &Path,
    config: &TransferConfig,
    seed: u64,
) -> Result<AlignManifest, TransferError> {
    let dir = out.join("pairs");
    let mut reports = Vec::new();
    if dir.exists() {
        let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
            .map_err(|e| TransferError::io(&dir, e))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "json"))
            .collect();
        paths.sort();
        for p in paths {
            let text = std::fs::read_to_string(&p).map_err(|e| TransferError::io(&p, e))?;
            let r: PairReport =
                serde_json::from_str(&text).map_err(|e| TransferError::io(&p, e))?;
            reports.push(r);
        }
    }
    let demonstrations = reports.iter().map(|r| r.demonstrations).sum();
    let transfer_attempts: usize = reports.iter().map(|r| r.transfer_attempts).sum();
    let transfer_successes: usize = reports.iter().map(|r| r.transfer_successes).sum();
    let manifest = AlignManifest {
        format: ALIGN_FORMAT.into(),
        pairs: reports.len(),
        demonstrations,
        transfer_attempts,
        transfer_successes,
        transfer_ratio: if transfer_attempts == 0 {
            0.0
        } else {
            transfer_successes as f64 / transfer_attempts as f64
        },
        rows: demonstrations + transfer_successes,
        config: config.clone(),
        seed: Some(seed),
    };
    write_atomic(
        &out.join("align_manifest.json"),
        &serde_json::to_string_pretty(&manifest).expect("plain data"),
    )?;
    Ok(manifest)
}

/// Checks that `out` was transferred with `config` and `seed` (its `align_manifest.json`), or
/// starts it with them when it has no manifest yet: finished pairs are skipped on a rerun, so a
/// folder must not mix settings (a manifest from before session 8 records no seed, and is
/// checked on its config only).
pub fn check_or_start_folder(
    out: &Path,
    config: &TransferConfig,
    seed: u64,
) -> Result<(), TransferError> {
    let path = out.join("align_manifest.json");
    if !path.exists() {
        write_manifest(out, config, seed)?;
        return Ok(());
    }
    let text = std::fs::read_to_string(&path).map_err(|e| TransferError::io(&path, e))?;
    let earlier: AlignManifest =
        serde_json::from_str(&text).map_err(|e| TransferError::io(&path, e))?;
    let settings_err = |reason: String| TransferError::FolderSettings {
        path: path.display().to_string(),
        reason,
    };
    if let Some(s) = earlier.seed
        && s != seed
    {
        return Err(settings_err(format!(
            "made with --seed {s}, this run has {seed}"
        )));
    }
    if earlier.config != *config {
        // Name the sections that differ (`refine`, `validation`, …).
        let sections = |c: &TransferConfig| match serde_json::to_value(c) {
            Ok(serde_json::Value::Object(m)) => m,
            _ => Default::default(),
        };
        let (a, b) = (sections(&earlier.config), sections(config));
        let differ: Vec<&str> = a
            .iter()
            .filter(|(k, v)| b.get(*k) != Some(*v))
            .map(|(k, _)| k.as_str())
            .collect();
        return Err(settings_err(format!(
            "made with other transfer settings (differing: {}; the folder's are its `config`)",
            differ.join(", ")
        )));
    }
    Ok(())
}

/// An Align folder read back: its manifest and the finished pairs' reports (sorted by name).
#[derive(Clone, Debug)]
pub struct AlignSummary {
    pub manifest: AlignManifest,
    pub pairs: Vec<PairReport>,
}

/// Reads `OUT/align_manifest.json` and `OUT/pairs/*.json` of a `transfer` output folder.
///
/// Errors name the file: no manifest (not a `transfer` output, or no pair finished yet), a
/// manifest of another format, or an unreadable pair report.
pub fn read_align(out: &Path) -> Result<AlignSummary, TransferError> {
    let path = out.join("align_manifest.json");
    let text = std::fs::read_to_string(&path).map_err(|e| {
        TransferError::io(
            &path,
            format!("{e} (expected the output folder of `opendexgrasp transfer`)"),
        )
    })?;
    let manifest: AlignManifest =
        serde_json::from_str(&text).map_err(|e| TransferError::io(&path, e))?;
    if manifest.format != ALIGN_FORMAT {
        return Err(TransferError::io(
            &path,
            format!(
                "field `format` is {:?}, expected {ALIGN_FORMAT:?}",
                manifest.format
            ),
        ));
    }
    let dir = out.join("pairs");
    let mut paths: Vec<PathBuf> = match std::fs::read_dir(&dir) {
        Ok(rd) => rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "json"))
            .collect(),
        Err(_) => Vec::new(),
    };
    paths.sort();
    let mut pairs = Vec::new();
    for p in paths {
        let text = std::fs::read_to_string(&p).map_err(|e| TransferError::io(&p, e))?;
        pairs.push(serde_json::from_str(&text).map_err(|e| TransferError::io(&p, e))?);
    }
    Ok(AlignSummary { manifest, pairs })
}

#[cfg(test)]
mod tests {
    use super::*;
    use odg_core::math::{Iso3, Vec3};

    #[test]
    fn a_folder_refuses_another_config_or_seed_and_a_seedless_manifest_checks_the_config() {
        let dir = tempfile::tempdir().unwrap();
        let config = TransferConfig::default();
        check_or_start_folder(dir.path(), &config, 3).unwrap();
        assert!(dir.path().join("align_manifest.json").exists());
        check_or_start_folder(dir.path(), &config, 3).unwrap();
        let e = check_or_start_folder(dir.path(), &config, 4)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("--seed 3") && e.contains("align_manifest.json"),
            "{e}"
        );
        let mut other = config.clone();
        other.refine.iterations += 1;
        let e = check_or_start_folder(dir.path(), &other, 3)
            .unwrap_err()
            .to_string();
        assert!(e.contains("differing: refine"), "{e}");
        // A manifest without a seed (before session 8): any seed, the config still checked.
        let path = dir.path().join("align_manifest.json");
        let mut m: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        m.as_object_mut().unwrap().remove("seed");
        std::fs::write(&path, m.to_string()).unwrap();
        check_or_start_folder(dir.path(), &config, 9).unwrap();
        assert!(check_or_start_folder(dir.path(), &other, 9).is_err());
    }

    fn demos(n: usize) -> Vec<GraspAction> {
        (0..n)
            .map(|i| {
                GraspAction::from_pose(
                    &Iso3::new(Vec3::new(0.01 * i as f64, 0.0, 0.1), Vec3::zeros()),
                    [0.1; 22],
                )
            })
            .collect()
    }

    fn write_report(out: &Path, pair: &CategorySizePair, n: usize, digest: Option<String>) {
        let report = PairReport {
            category: pair.category.clone(),
            size_class: pair.size_class.as_str().into(),
            representative_id: pair.representative_id.clone(),
            demonstrations: n,
            targets: Vec::new(),
            transfer_attempts: 0,
            transfer_successes: 0,
            chamfer_m: BTreeMap::new(),
            deepsdf_final_loss: 0.0,
            attempts: Vec::new(),
            seconds: 0.0,
            deepsdf_reused: false,
            deepsdf_seconds: 0.0,
            target_seconds: BTreeMap::new(),
            demo_digest: digest,
        };
        std::fs::create_dir_all(out.join("pairs")).unwrap();
        std::fs::write(
            out.join("pairs").join(format!("{}.json", pair_stem(pair))),
            serde_json::to_string(&report).unwrap(),
        )
        .unwrap();
    }

    /// A pair report is finished for the demonstrations it records: the digest when it has one,
    /// else (a report from before session 6) the number of demonstrations.
    #[test]
    fn a_report_is_stale_when_its_digest_or_its_legacy_count_differs() {
        let pool = odg_objects::ObjectPool::builtin();
        let pair = pool.pairs()[0].clone();
        let out = tempfile::tempdir().unwrap();
        let (six, ten) = (demos(6), demos(10));
        assert_eq!(
            pair_status(out.path(), &pair, &six).unwrap(),
            PairStatus::Open
        );
        write_report(out.path(), &pair, 6, Some(demo_digest(&six)));
        assert_eq!(
            pair_status(out.path(), &pair, &six).unwrap(),
            PairStatus::Finished
        );
        assert_eq!(
            pair_status(out.path(), &pair, &ten).unwrap(),
            PairStatus::Stale
        );
        let mut moved = six.clone();
        moved[2] = ten[9];
        assert_eq!(
            pair_status(out.path(), &pair, &moved).unwrap(),
            PairStatus::Stale
        );
        // Without a digest: as many demonstrations are trusted, another number is not.
        write_report(out.path(), &pair, 6, None);
        assert_eq!(
            pair_status(out.path(), &pair, &moved).unwrap(),
            PairStatus::Finished
        );
        assert_eq!(
            pair_status(out.path(), &pair, &ten).unwrap(),
            PairStatus::Stale
        );
    }
}
