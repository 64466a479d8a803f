//! Running the protocol over a DexGraspBench data folder and comparing with the peer's
//! verdicts: confusion matrix, agreement, success rates, Δ differences, throughput.

use crate::config::ProtocolConfig;
use crate::error::DgbError;
use crate::protocol::{Evaluator, Verdict};
use crate::record::{GraspRecord, JsonlRecord, PeerVerdict, read_jsonl};
use crate::scene::{DgbScene, ObjectAssets};
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A peer data folder: `grasps.jsonl`, `objects/<id>/`, `hand/right_hand.xml`.
#[derive(Clone, Debug)]
pub struct PeerData {
    /// The folder.
    pub dir: PathBuf,
    /// The hand MJCF.
    pub hand_xml: PathBuf,
    /// The records in file order.
    pub records: Vec<JsonlRecord>,
    /// The validated grasps, index-aligned with `records`.
    pub grasps: Vec<GraspRecord>,
}

impl PeerData {
    /// Loads and validates a peer data folder.
    pub fn try_load(dir: &Path) -> Result<Self, DgbError> {
        let bad = |reason: String| DgbError::PeerData {
            path: dir.display().to_string(),
            reason,
        };
        if !dir.is_dir() {
            return Err(bad("not a folder".into()));
        }
        // MuJoCo resolves the hand's mesh files against its own working directory, not the
        // MJCF's, when the path is relative: work with the absolute folder from here on.
        let dir = &dir
            .canonicalize()
            .map_err(|e| bad(format!("cannot resolve the folder: {e}")))?;
        let jsonl = dir.join("grasps.jsonl");
        let hand_xml = dir.join("hand/right_hand.xml");
        let objects = dir.join("objects");
        for p in [&jsonl, &hand_xml] {
            if !p.is_file() {
                return Err(bad(format!("missing {}", p.display())));
            }
        }
        if !objects.is_dir() {
            return Err(bad(format!("missing {}", objects.display())));
        }
        let records = read_jsonl(&jsonl)?;
        let grasps = records
            .iter()
            .map(|r| r.try_to_record(&objects))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(PeerData {
            dir: dir.to_path_buf(),
            hand_xml,
            records,
            grasps,
        })
    }

    /// Indices of `limit` grasps spread evenly over the file (all when `limit` ≥ the count),
    /// ascending. The file is grouped by object and scale, so an even stride visits every
    /// group; the offset inside each stride varies (`k·7 mod stride`) so the sample is not
    /// always the first grasp of a group.
    pub fn spread_sample(&self, limit: usize) -> Vec<usize> {
        let n = self.grasps.len();
        if limit >= n {
            return (0..n).collect();
        }
        (0..limit)
            .map(|k| {
                let (start, end) = (k * n / limit, (k + 1) * n / limit);
                start + (k * 7) % (end - start).max(1)
            })
            .collect()
    }
}

/// Key of a compiled scene: object folder and scale (bit pattern, so it can be hashed exactly).
fn scene_key(g: &GraspRecord) -> (PathBuf, u64) {
    (g.obj_path.clone(), g.obj_scale.to_bits())
}

/// Evaluates `grasps` with the hand at `hand_xml`: one compiled scene per distinct
/// (object, scale), grasps in parallel (rayon). Results are index-aligned with `grasps` and do
/// not depend on the thread count. `on_done` is called once per finished grasp.
pub fn evaluate_grasps(
    hand_xml: &Path,
    grasps: &[&GraspRecord],
    cfg: &ProtocolConfig,
    on_done: &(dyn Fn() + Sync),
) -> Result<Vec<Verdict>, DgbError> {
    cfg.try_validate()?;
    let mut keys: Vec<(PathBuf, u64)> = grasps.iter().map(|g| scene_key(g)).collect();
    keys.sort();
    keys.dedup();
    // Each scene is built inside its task: MjSpec stays on the thread that made it.
    let scenes: Vec<DgbScene> = keys
        .par_iter()
        .map(|(dir, bits)| {
            let assets = ObjectAssets::try_load(dir, cfg.piece_order)?;
            DgbScene::try_build(hand_xml, &assets, f64::from_bits(*bits), cfg)
        })
        .collect::<Result<_, _>>()?;
    let index: BTreeMap<(PathBuf, u64), usize> =
        keys.into_iter().enumerate().map(|(i, k)| (k, i)).collect();
    // One task per grasp: a grasp costs from 0 (rejected) to 3,200 steps, and rayon's default
    // splitting would hand each worker long runs of grasps that cannot be stolen, leaving one
    // worker idle at the end while the other finishes its run.
    Ok(grasps
        .par_iter()
        .with_max_len(1)
        .map(|g| {
            let scene = &scenes[index[&scene_key(g)]];
            let v = Evaluator::new(scene, cfg).evaluate(g);
            on_done();
            v
        })
        .collect())
}

/// [`evaluate_grasps`] in a pool of `run.threads` with an optional progress bar; returns the
/// verdicts and the thread count used.
pub fn run_batch(
    hand_xml: &Path,
    grasps: &[&GraspRecord],
    cfg: &ProtocolConfig,
    run: RunOptions,
) -> Result<(Vec<Verdict>, usize), DgbError> {
    if run.threads == Some(0) {
        return Err(DgbError::Config {
            field: "threads".into(),
            value: "0".into(),
            reason: "must be at least 1".into(),
        });
    }
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(t) = run.threads {
        b = b.num_threads(t);
    }
    let pool = b.build().map_err(|e| DgbError::Config {
        field: "threads".into(),
        value: format!("{:?}", run.threads),
        reason: e.to_string(),
    })?;
    let bar = if run.progress {
        indicatif::ProgressBar::new(grasps.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} grasps, {per_sec}, eta {eta}",
        )
        .expect("a valid progress template"),
    );
    let on_done = || bar.inc(1);
    let out = pool.install(|| evaluate_grasps(hand_xml, grasps, cfg, &on_done))?;
    bar.finish_and_clear();
    Ok((out, pool.current_num_threads()))
}

/// Counts of (ours, peer's) verdicts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Confusion {
    /// Both say success.
    pub both_success: usize,
    /// We say success, the peer failure.
    pub ours_success_peer_failure: usize,
    /// We say failure, the peer success.
    pub ours_failure_peer_success: usize,
    /// Both say failure.
    pub both_failure: usize,
}

impl Confusion {
    /// Number of grasps.
    pub fn total(&self) -> usize {
        self.both_success
            + self.ours_success_peer_failure
            + self.ours_failure_peer_success
            + self.both_failure
    }
    /// Fraction of grasps with the same verdict.
    pub fn agreement(&self) -> f64 {
        (self.both_success + self.both_failure) as f64 / self.total().max(1) as f64
    }
}

/// Per-object success rates.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ObjectRow {
    /// Grasps on this object.
    pub grasps: usize,
    /// Our successes.
    pub ours_success: usize,
    /// The peer's successes.
    pub peer_success: usize,
    /// Grasps with the same verdict.
    pub agree: usize,
}

/// One grasp's comparison.
#[derive(Clone, Debug, Serialize)]
pub struct GraspComparison {
    /// Record id.
    pub id: String,
    /// Our verdict.
    pub ours: Verdict,
    /// The peer's verdict.
    pub peer: PeerVerdict,
}

/// The agreement report.
#[derive(Clone, Debug, Serialize)]
pub struct AgreementReport {
    /// Grasps compared.
    pub grasps: usize,
    /// Confusion matrix.
    pub confusion: Confusion,
    /// Fraction of grasps with the same verdict.
    pub agreement: f64,
    /// Our success rate.
    pub ours_success_rate: f64,
    /// The peer's success rate on the same grasps.
    pub peer_success_rate: f64,
    /// Per object (folder name).
    pub per_object: BTreeMap<String, ObjectRow>,
    /// Mean |Δpos ours − Δpos peer| over grasps both call successful, m (None if there are none).
    pub mean_abs_delta_pos_diff_m: Option<f64>,
    /// Mean |Δangle ours − Δangle peer| over the same grasps, degrees.
    pub mean_abs_delta_angle_diff_deg: Option<f64>,
    /// Wall-clock seconds of the evaluation (scene compilation included).
    pub wall_s: f64,
    /// Grasps per second.
    pub grasps_per_s: f64,
    /// Rayon worker threads used.
    pub threads: usize,
    /// Grasps whose rollout ended in a MuJoCo error (counted as our failures; each verdict
    /// in `details` carries its error).
    pub simulation_errors: usize,
    /// Every grasp (ours vs peer), in file order.
    pub details: Vec<GraspComparison>,
}

/// How a batch runs: worker threads and a progress bar.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RunOptions {
    /// Worker threads; `None` = rayon's default (all cores).
    pub threads: Option<usize>,
    /// Draw an indicatif progress bar on stderr (hidden when stderr is not a terminal).
    pub progress: bool,
}

/// Evaluates the grasps at `indices` of `data` and compares with the peer's verdicts.
/// Records without a peer verdict are an error (they cannot be compared).
pub fn compare_with_peer(
    data: &PeerData,
    indices: &[usize],
    cfg: &ProtocolConfig,
    run: RunOptions,
) -> Result<AgreementReport, DgbError> {
    if let Some(&bad) = indices.iter().find(|&&i| i >= data.grasps.len()) {
        return Err(DgbError::PeerData {
            path: data.dir.display().to_string(),
            reason: format!(
                "grasp index {bad} is past the {} records",
                data.grasps.len()
            ),
        });
    }
    let peers: Vec<&PeerVerdict> = indices
        .iter()
        .map(|&i| {
            data.records[i]
                .dexgraspbench
                .as_ref()
                .ok_or_else(|| DgbError::PeerData {
                    path: data.dir.display().to_string(),
                    reason: format!(
                        "record {} has no `dexgraspbench` verdict to compare with",
                        data.records[i].id
                    ),
                })
        })
        .collect::<Result<_, _>>()?;
    let grasps: Vec<&GraspRecord> = indices.iter().map(|&i| &data.grasps[i]).collect();
    let t0 = Instant::now();
    let (ours, threads) = run_batch(&data.hand_xml, &grasps, cfg, run)?;
    let wall_s = t0.elapsed().as_secs_f64();

    let mut confusion = Confusion::default();
    let mut per_object: BTreeMap<String, ObjectRow> = BTreeMap::new();
    let (mut sum_dp, mut sum_da, mut n_both) = (0.0, 0.0, 0usize);
    let mut details = Vec::with_capacity(indices.len());
    for ((g, o), p) in grasps.iter().zip(&ours).zip(&peers) {
        match (o.success, p.success) {
            (true, true) => confusion.both_success += 1,
            (true, false) => confusion.ours_success_peer_failure += 1,
            (false, true) => confusion.ours_failure_peer_success += 1,
            (false, false) => confusion.both_failure += 1,
        }
        let row = per_object.entry(g.object_name()).or_default();
        row.grasps += 1;
        row.ours_success += o.success as usize;
        row.peer_success += p.success as usize;
        row.agree += (o.success == p.success) as usize;
        if o.success && p.success {
            sum_dp += (o.delta_pos_m - p.delta_pos_m).abs();
            sum_da += (o.delta_angle_deg - p.delta_angle_deg).abs();
            n_both += 1;
        }
        details.push(GraspComparison {
            id: g.id.clone(),
            ours: o.clone(),
            peer: (*p).clone(),
        });
    }
    let n = indices.len().max(1) as f64;
    Ok(AgreementReport {
        grasps: indices.len(),
        confusion,
        agreement: confusion.agreement(),
        ours_success_rate: (confusion.both_success + confusion.ours_success_peer_failure) as f64
            / n,
        peer_success_rate: (confusion.both_success + confusion.ours_failure_peer_success) as f64
            / n,
        per_object,
        mean_abs_delta_pos_diff_m: (n_both > 0).then(|| sum_dp / n_both as f64),
        mean_abs_delta_angle_diff_deg: (n_both > 0).then(|| sum_da / n_both as f64),
        wall_s,
        grasps_per_s: indices.len() as f64 / wall_s.max(1e-9),
        threads,
        simulation_errors: ours.iter().filter(|o| o.error.is_some()).count(),
        details,
    })
}
