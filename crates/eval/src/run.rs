//! Evaluation of samples with resumable JSONL output.
//!
//! `DIR/run.json` holds the settings; `DIR/results.jsonl` gets one [`SampleRecord`] a line as
//! each sample completes (flushed). A rerun with the same settings skips the samples already
//! recorded; a half-written last line (the process was killed mid-write) is dropped and redone.
//! A sample whose generation, metrics or simulation fails (an error or a panic) is recorded
//! with its `error` and counts as failed grasps; the run goes on.

use std::collections::HashSet;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use odg_core::GraspAction;
use odg_core::grasp_file::ParsedGrasp;
use odg_geom::PartLabels;
use odg_geom::metrics::{MetricsConfig, MetricsObject};
use odg_objects::pool::ObjectPool;
use odg_sim::{Protocol, SimConfig, Simulator};
use serde::{Deserialize, Serialize};

use crate::error::{EvalError, Result};
use crate::measure::{EvalHand, GeometryMetrics, style_diversity};
use crate::samples::{Group, Sample};

/// Where grasps come from: the trained model, or a baseline.
pub trait GraspSource {
    /// A short name recorded in `run.json` (the checkpoint path, `affordance-opt`, ...).
    fn name(&self) -> String;
    /// `n` grasps (object frame) for `sample`, seeded, each with the squeeze target (and
    /// pregrasp) the simulation should use, if any.
    fn generate(
        &mut self,
        sample: &Sample,
        n: usize,
        seed: u64,
    ) -> std::result::Result<Vec<ParsedGrasp>, String>;

    /// Where each grasp of the last `generate` came from (`model`, `retrieval:<object>`, with
    /// `+refine` when refined), for a source that mixes several; None when it does not say.
    /// Recorded per grasp in `results.jsonl` and summarised by source in the report.
    fn last_sources(&self) -> Option<Vec<String>> {
        None
    }
}

/// Scores grasps perceptually (the optional VLM judge, [`crate::judge`]): 0–10 for one grasp
/// of a sample, from renders and the instruction.
pub trait GraspJudge {
    /// What is recorded in `run.json` (model and endpoint).
    fn name(&self) -> String;
    /// The score of grasp `index` of `sample` (object frame), in [0, 10]; an error names why
    /// none came (recorded with the grasp; the grasp then has no score).
    fn score(
        &self,
        sample: &Sample,
        index: usize,
        grasp: &GraspAction,
    ) -> std::result::Result<f64, String>;
}

/// Settings of a run (`run.json`); a resume must match them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSettings {
    /// The grasp source's name.
    pub source: String,
    /// Grasps per sample (the paper: 10).
    pub trials: usize,
    /// Base seed; a sample's seed is this mixed with a hash of its key.
    pub seed: u64,
    /// The source gives every grasp the paper's squeezing refinement as its simulation squeeze
    /// target (recorded here; applied by the [`GraspSource`]).
    pub squeeze: bool,
    /// The checkpoint's ablation (`checkpoint/ablation.json` of `opendexgrasp train
    /// --ablation`: its row label), if it was trained under one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ablation: Option<String>,
    /// The VLM judge that scored every grasp ([`GraspJudge::name`]), if one did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub judge: Option<String>,
    /// Simulation settings other than the documented defaults (`eval --sim-config`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sim: Option<SimConfig>,
}

/// One grasp's results.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GraspRecord {
    /// The 31-D action `[t 3, rot6d 6, q 22]`, object frame.
    pub action: Vec<f64>,
    pub geometry: Option<GeometryMetrics>,
    /// Paper protocol: object moved < 0.2 m in 2 s under gravity.
    pub paper_success: bool,
    /// Paper protocol COM displacement, cm.
    pub paper_displacement_cm: Option<f64>,
    /// Six-direction protocol success.
    pub six_dir_success: bool,
    /// Why metrics or simulation failed for this grasp (a failure in every rate).
    pub error: Option<String>,
    /// The VLM judge's score, 0–10 (runs with a judge only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub judge_score: Option<f64>,
    /// Why the judge gave no score for this grasp (runs with a judge only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub judge_error: Option<String>,
    /// Where the grasp came from, when the method mixes sources (`GraspSource::last_sources`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
}

/// One sample's results (one line of `results.jsonl`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SampleRecord {
    pub key: String,
    pub category: String,
    pub object_id: String,
    pub instruction: String,
    pub group: Group,
    pub seed: u64,
    pub trials: usize,
    /// Per grasp; empty when the sample failed as a whole.
    pub grasps: Vec<GraspRecord>,
    /// Mean pair distance of the trials (the paper's style diversity), if ≥ 2 grasps.
    pub style_diversity: Option<f64>,
    /// Generation seconds per grasp.
    pub seconds_per_grasp: Option<f64>,
    /// Why the whole sample failed (generation error, unusable object, a panic); its
    /// `trials` grasps then count as failures.
    pub error: Option<String>,
}

fn fnv1a(s: &str) -> u64 {
    odg_core::digest::fnv1a_bytes(s.as_bytes())
}

/// Reads `DIR/results.jsonl`; a broken last line (a kill mid-write) is dropped.
pub fn read_results(path: &Path) -> Result<Vec<SampleRecord>> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(source) => {
            return Err(EvalError::Io {
                path: path.into(),
                source,
            });
        }
    };
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        if l.trim().is_empty() {
            continue;
        }
        match serde_json::from_str::<SampleRecord>(l) {
            Ok(r) => out.push(r),
            Err(_) if i + 1 == lines.len() && !text.ends_with('\n') => {}
            Err(e) => {
                return Err(EvalError::BadResultLine {
                    path: path.into(),
                    line: i + 1,
                    reason: e.to_string(),
                });
            }
        }
    }
    Ok(out)
}

/// What [`run_eval`] did.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOutcome {
    pub results_path: PathBuf,
    /// Samples evaluated now.
    pub evaluated: usize,
    /// Samples skipped as already recorded.
    pub skipped: usize,
}

struct ObjectCtx {
    id: String,
    metrics: std::result::Result<(MetricsObject, Simulator), String>,
}

fn object_ctx(pool: &ObjectPool, id: &str, sim_config: &SimConfig) -> ObjectCtx {
    let build = || -> std::result::Result<(MetricsObject, Simulator), String> {
        let asset = pool.asset(id).map_err(|e| e.to_string())?;
        let names = asset.parts.iter().map(|p| p.name.clone()).collect();
        let labels = PartLabels {
            names,
            face_part: asset.face_parts.clone(),
        };
        let mo = MetricsObject::try_new(
            &asset.mesh,
            id,
            Some(labels),
            MetricsConfig::default().voxel_size_m,
        )
        .map_err(|e| format!("metrics solid: {e}"))?;
        let sim =
            Simulator::try_new(&asset.mesh, sim_config).map_err(|e| format!("simulator: {e}"))?;
        Ok((mo, sim))
    };
    ObjectCtx {
        id: id.into(),
        metrics: build(),
    }
}

fn panic_text(p: Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "non-string panic".into()
    }
}

fn eval_sample(
    source: &mut dyn GraspSource,
    judge: Option<&dyn GraspJudge>,
    hand: &EvalHand,
    ctx: &ObjectCtx,
    sample: &Sample,
    settings: &RunSettings,
    seed: u64,
) -> std::result::Result<(Vec<GraspRecord>, Option<f64>, f64), String> {
    let (mo, sim) = ctx
        .metrics
        .as_ref()
        .map_err(|e| format!("object {}: {e}", ctx.id))?;
    let started = Instant::now();
    let parsed = source.generate(sample, settings.trials, seed)?;
    let seconds_per_grasp = started.elapsed().as_secs_f64() / parsed.len().max(1) as f64;
    let sources = source.last_sources().filter(|s| s.len() == parsed.len());
    if parsed.len() != settings.trials {
        return Err(format!(
            "the source returned {} grasps, {} asked",
            parsed.len(),
            settings.trials
        ));
    }
    let config = MetricsConfig::default();
    let actions: Vec<GraspAction> = parsed.iter().map(|p| p.grasp).collect();
    let sims = sim.evaluate_batch(&parsed, Protocol::Both);
    let mut grasps = Vec::with_capacity(actions.len());
    for (i, (a, s)) in actions.iter().zip(&sims).enumerate() {
        let geometry = hand.measure(mo, &config, a, &sample.target, &sample.avoid_parts);
        let error = match (&geometry, &s.error) {
            (Err(g), _) => Some(format!("metrics: {g}")),
            (_, Some(e)) => Some(format!("simulation: {e}")),
            _ => None,
        };
        let (judge_score, judge_error) = match judge.map(|j| j.score(sample, i, a)) {
            None => (None, None),
            Some(Ok(v)) => (Some(v), None),
            Some(Err(e)) => (None, Some(e)),
        };
        grasps.push(GraspRecord {
            action: a.to_vec(),
            geometry: geometry.ok(),
            paper_success: s.paper_success(),
            paper_displacement_cm: s.paper.as_ref().map(|p| p.displacement_m * 100.0),
            six_dir_success: s.six_dir_success(),
            error,
            judge_score,
            judge_error,
            source: sources.as_ref().map(|s| s[i].clone()),
        });
    }
    let diversity = style_diversity(&actions)?;
    Ok((grasps, diversity, seconds_per_grasp))
}

/// Evaluates `samples` with `source` into `out_dir` (see the module docs). `progress` shows a
/// bar on stderr (hidden when it is not a terminal).
pub fn run_eval(
    source: &mut dyn GraspSource,
    samples: &[Sample],
    settings: &RunSettings,
    out_dir: &Path,
    progress: bool,
) -> Result<RunOutcome> {
    run_eval_judged(source, None, samples, settings, out_dir, progress)
}

/// [`run_eval`] with an optional perceptual judge scoring every grasp (`settings.judge`
/// should name it, so a resume with another judge is refused).
pub fn run_eval_judged(
    source: &mut dyn GraspSource,
    judge: Option<&dyn GraspJudge>,
    samples: &[Sample],
    settings: &RunSettings,
    out_dir: &Path,
    progress: bool,
) -> Result<RunOutcome> {
    if settings.trials == 0 || settings.trials > 256 {
        return Err(EvalError::BadTrials(settings.trials));
    }
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| EvalError::Io { path, source }
    };
    std::fs::create_dir_all(out_dir).map_err(io(out_dir))?;
    let run_path = out_dir.join("run.json");
    let expected = serde_json::to_string(settings).expect("settings serialise");
    if run_path.exists() {
        let found = std::fs::read_to_string(&run_path).map_err(io(&run_path))?;
        let same = serde_json::from_str::<RunSettings>(&found).is_ok_and(|f| &f == settings);
        if !same {
            return Err(EvalError::RunMismatch {
                path: run_path,
                found: found.trim().into(),
                expected,
            });
        }
    } else {
        std::fs::write(&run_path, format!("{expected}\n")).map_err(io(&run_path))?;
    }
    let results_path = out_dir.join("results.jsonl");
    let existing = read_results(&results_path)?;
    // Rewrite without a broken last line so appends start on a fresh line.
    let mut text = String::new();
    for r in &existing {
        text.push_str(&serde_json::to_string(r).expect("record serialises"));
        text.push('\n');
    }
    std::fs::write(&results_path, &text).map_err(io(&results_path))?;
    let done: HashSet<&str> = existing.iter().map(|r| r.key.as_str()).collect();
    let todo: Vec<&Sample> = samples
        .iter()
        .filter(|s| !done.contains(s.key.as_str()))
        .collect();
    let skipped = samples.len() - todo.len();
    let mut file = std::fs::OpenOptions::new()
        .append(true)
        .open(&results_path)
        .map_err(io(&results_path))?;
    let hand = EvalHand::try_default()?;
    let pool = ObjectPool::builtin();
    let bar = if progress {
        indicatif::ProgressBar::new(todo.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "eval [{bar:30}] {pos}/{len} samples, eta {eta} {msg}",
        )
        .expect("the template is valid")
        .progress_chars("=> "),
    );
    let sim_config = settings.sim.clone().unwrap_or_default();
    let mut ctx: Option<ObjectCtx> = None;
    for sample in &todo {
        bar.set_message(sample.object_id.clone());
        if ctx.as_ref().is_none_or(|c| c.id != sample.object_id) {
            ctx = Some(object_ctx(&pool, &sample.object_id, &sim_config));
        }
        let seed = settings.seed ^ fnv1a(&sample.key);
        let c = ctx.as_ref().expect("set above");
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            eval_sample(source, judge, &hand, c, sample, settings, seed)
        }));
        let r = match r {
            Ok(r) => r,
            Err(p) => Err(format!("panic: {}", panic_text(p))),
        };
        let (grasps, style_diversity, seconds_per_grasp, error) = match r {
            Ok((g, d, t)) => (g, d, Some(t), None),
            Err(e) => (Vec::new(), None, None, Some(e)),
        };
        let rec = SampleRecord {
            key: sample.key.clone(),
            category: sample.category.clone(),
            object_id: sample.object_id.clone(),
            instruction: sample.instruction.clone(),
            group: sample.group,
            seed,
            trials: settings.trials,
            grasps,
            style_diversity,
            seconds_per_grasp,
            error,
        };
        let line = format!(
            "{}\n",
            serde_json::to_string(&rec).expect("record serialises")
        );
        file.write_all(line.as_bytes())
            .and_then(|_| file.flush())
            .map_err(io(&results_path))?;
        bar.inc(1);
    }
    bar.finish_and_clear();
    Ok(RunOutcome {
        results_path,
        evaluated: todo.len(),
        skipped,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::samples::{SplitSel, build_samples, default_instructions};
    use odg_core::math::{Iso3, UnitQuat, Vec3};

    /// Open hands 40 cm from the object: nothing holds it, so every protocol must fail.
    struct FarAway {
        panic_on: Option<String>,
        calls: usize,
    }

    impl GraspSource for FarAway {
        fn name(&self) -> String {
            "far-away".into()
        }
        fn generate(
            &mut self,
            sample: &Sample,
            n: usize,
            seed: u64,
        ) -> std::result::Result<Vec<ParsedGrasp>, String> {
            self.calls += 1;
            if self.panic_on.as_deref() == Some(sample.key.as_str()) {
                panic!("simulated crash on {}", sample.key);
            }
            Ok((0..n)
                .map(|i| {
                    let pose = Iso3::from_parts(
                        Vec3::new(0.4, 0.01 * i as f64, (seed % 7) as f64 * 0.001).into(),
                        UnitQuat::from_scaled_axis(Vec3::new(0.0, 0.0, 0.3 * i as f64)),
                    );
                    ParsedGrasp {
                        grasp: GraspAction::from_pose(&pose, [0.0; 22]),
                        pregrasp: None,
                        squeeze: None,
                    }
                })
                .collect())
        }
    }

    fn two_samples() -> Vec<Sample> {
        let pool = ObjectPool::builtin();
        let s = build_samples(&pool, SplitSel::FuncSeen, &default_instructions(&pool));
        // Two instructions or two instances of the first category: one object build.
        s.into_iter().take(2).collect()
    }

    #[test]
    fn far_grasps_fail_everything_crashes_are_recorded_and_resume_skips_done_samples() {
        let samples = two_samples();
        let dir = tempfile::tempdir().expect("tempdir");
        let settings = RunSettings {
            source: "far-away".into(),
            trials: 2,
            seed: 3,
            squeeze: false,
            ablation: None,
            judge: None,
            sim: None,
        };
        let mut src = FarAway {
            panic_on: Some(samples[1].key.clone()),
            calls: 0,
        };
        let out = run_eval(&mut src, &samples, &settings, dir.path(), false).expect("run");
        assert_eq!((out.evaluated, out.skipped), (2, 0));
        let recs = read_results(&out.results_path).expect("results");
        assert_eq!(recs.len(), 2);
        let ok = &recs[0];
        assert_eq!(ok.error, None);
        assert_eq!(ok.grasps.len(), 2);
        for g in &ok.grasps {
            assert_eq!(g.error, None);
            assert!(
                !g.paper_success && !g.six_dir_success,
                "an open hand 40 cm away cannot hold the object"
            );
            let geo = g.geometry.as_ref().expect("metrics");
            assert!(
                geo.penetration_depth_cm.abs() < 1e-9 && geo.intersection_volume_cm3.abs() < 1e-9
            );
            assert!(geo.contacts_per_part.is_empty() && !geo.aligned);
            assert!(
                g.paper_displacement_cm.expect("displacement") > 20.0,
                "the object falls freely for 2 s"
            );
        }
        assert!(ok.style_diversity.expect("2 grasps") > 0.0);
        let crashed = &recs[1];
        assert!(
            crashed
                .error
                .as_deref()
                .is_some_and(|e| e.contains("simulated crash")),
            "{:?}",
            crashed.error
        );

        // A kill mid-write leaves half a line: it is dropped and that sample redone.
        let text = std::fs::read_to_string(&out.results_path).expect("read");
        let first_len = text.find('\n').expect("a line") + 1;
        std::fs::write(
            &out.results_path,
            format!("{}{}", &text[..first_len], &text[first_len..first_len + 40]),
        )
        .expect("write");
        let mut src2 = FarAway {
            panic_on: None,
            calls: 0,
        };
        let again = run_eval(&mut src2, &samples, &settings, dir.path(), false).expect("resume");
        assert_eq!((again.evaluated, again.skipped, src2.calls), (1, 1, 1));
        let recs = read_results(&again.results_path).expect("results");
        assert_eq!(recs.len(), 2);
        assert_eq!(recs[1].error, None, "redone without the crash");

        // Other settings in the same folder are refused, naming run.json.
        let other = RunSettings {
            trials: 3,
            ..settings
        };
        let e = run_eval(&mut src2, &samples, &other, dir.path(), false)
            .expect_err("mismatch")
            .to_string();
        assert!(e.contains("run.json") && e.contains("\"trials\":3"), "{e}");
    }
}
