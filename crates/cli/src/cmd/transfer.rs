//! `opendexgrasp transfer`: OpenDex-Align — transfer demonstrations through a DeepSDF shape
//! space per category-size pair into Align shards (docs/TRANSFER.md), and `transfer demos`,
//! the built-in curated synthetic demonstrations.

use anyhow::{Context, Result, bail};
use clap::Subcommand;
use odg_objects::{CategorySizePair, ObjectPool};
use odg_transfer::align::{
    PairStatus, check_or_start_folder, pair_status, pair_stem, run_pair, write_manifest,
};
use odg_transfer::demo_files::{PairFiles, finish_interrupted_write};
use odg_transfer::demos::{
    DemoConfig, DemoInit, DemoYield, budget_left, curate_demos, demo_target_parts, read_demo_file,
};
use odg_transfer::{TransferConfig, prepare};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Flags of `transfer`.
#[derive(clap::Args, Debug)]
#[command(
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true,
    long_about = "Transfer demonstrations to the other instances of their category-size pair \
        (OakInk's eight steps): SDF samples, a DeepSDF auto-decoder per pair (burn, CPU), a \
        reconstruction check (Chamfer distance), latent interpolation in 10 steps, contact \
        extraction and tracking through the interpolated shapes, refinement on the target, a \
        300-step MuJoCo settle and a validation filter (paper-protocol success, depth, ≥ 70 % \
        of contacts on the same part). Writes OUT/demo/ and OUT/transfer/ (Scale-schema \
        Parquet shards), OUT/pairs/<category>__<size>.json per finished pair (reruns skip \
        finished pairs) and OUT/align_manifest.json (the counts `dataset stats` reads); then \
        annotates both shard folders with the offline annotator unless --no-annotate.\n\n\
        `transfer demos --out DIR` writes the built-in demonstrations: CURATED SYNTHETIC \
        grasps (odg-synth, initial poses on the use part, six-direction success, depth < 1 mm, \
        ≥ 70 % of contacts on the use part), not teleoperation."
)]
pub struct Args {
    #[command(subcommand)]
    command: Option<TransferCommand>,
    /// Folder of demonstration files (`*.json`, format opendexgrasp-demos/1).
    #[arg(long, required = true)]
    demos: Option<PathBuf>,
    /// Output folder (created if absent).
    #[arg(long, required = true)]
    out: Option<PathBuf>,
    /// Only these pairs (`can/small mug/large`); default all pairs with demonstrations.
    #[arg(long, num_args = 1..)]
    pairs: Vec<String>,
    /// Transfer to at most this many targets per pair (default: all non-test instances).
    #[arg(long)]
    max_targets: Option<usize>,
    /// Settings as JSON (`TransferConfig`, unknown keys rejected).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Run seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Skip the annotation of the written shards.
    #[arg(long)]
    no_annotate: bool,
}

#[derive(Subcommand, Debug)]
enum TransferCommand {
    /// Write the built-in curated synthetic demonstrations (one file per pair, resumable).
    ///
    /// A rerun into the same folder skips finished pairs; a pair that kept fewer than
    /// --per-pair is continued when --max-rounds (or --extra-rounds-when-empty) is larger than
    /// its earlier run's, from the candidate where that run stopped: the result is the one a
    /// single run with the larger budget gives. Every other setting must match.
    Demos(DemosArgs),
}

#[derive(clap::Args, Debug)]
struct DemosArgs {
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Only these pairs (`can/small`); default all.
    #[arg(long, num_args = 1..)]
    pairs: Vec<String>,
    /// Demonstrations per pair.
    #[arg(long, default_value_t = 10)]
    per_pair: usize,
    /// Synthesis rounds per pair before giving up on more.
    #[arg(long, default_value_t = 3)]
    max_rounds: usize,
    /// Further rounds for a pair that kept none after --max-rounds.
    #[arg(long, default_value_t = 1)]
    extra_rounds_when_empty: usize,
    /// Initial poses: `use-part-normal` (palm facing a use-part point along its normal) or
    /// `use-part-hull` (odg-synth's sampler on the use part's convex hull).
    #[arg(long, default_value = "use-part-normal")]
    init: String,
    /// odg-synth settings as JSON (`SynthConfig`, unknown keys rejected; default odg-synth's,
    /// with the stricter demonstration filters applied on top). `{"weights":
    /// {"force_closure_friction": 1.0}}` uses the friction-cone E_fc (docs/SYNTH.md).
    #[arg(long)]
    synth_config: Option<PathBuf>,
    /// Write the pair's files every this many rounds while it runs (a checkpoint: a kill
    /// loses at most these rounds, and the rerun resumes from the checkpoint).
    #[arg(long, default_value_t = 20)]
    checkpoint_every_rounds: usize,
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

fn select_pairs(pool: &ObjectPool, names: &[String]) -> Result<Vec<CategorySizePair>> {
    let all: Vec<CategorySizePair> = pool.pairs().into_iter().cloned().collect();
    if names.is_empty() {
        return Ok(all);
    }
    names
        .iter()
        .map(|n| {
            all.iter()
                .find(|p| format!("{}/{}", p.category, p.size_class.as_str()) == *n)
                .cloned()
                .with_context(|| format!("--pairs {n:?}: expected <category>/<size class> of the pool, e.g. can/small (see `opendexgrasp objects list`)"))
        })
        .collect()
}

fn hand() -> Result<odg_synth::SynthHand<odg_hand::HandModel>> {
    let h = odg_hand::HandModel::try_shadow_default()
        .context("loading the Shadow Hand (run bash scripts/setup)")?;
    odg_synth::adapters::hand::synth_hand(h).context("preparing the hand")
}

/// Runs `transfer`.
pub fn run(args: Args) -> Result<()> {
    if let Some(TransferCommand::Demos(d)) = args.command {
        return run_demos(d);
    }
    let demos_dir = args.demos.expect("clap requires --demos");
    let out = args.out.expect("clap requires --out");
    let config: TransferConfig = match &args.config {
        Some(p) => serde_json::from_str(
            &std::fs::read_to_string(p)
                .with_context(|| format!("reading --config {}", p.display()))?,
        )
        .with_context(|| format!("--config {}: not a TransferConfig", p.display()))?,
        None => TransferConfig::default(),
    };
    let pool = ObjectPool::builtin();
    let hand = hand()?;
    let model = odg_hand::HandModel::try_shadow_default().context("loading the Shadow Hand")?;
    if !demos_dir.is_dir() {
        bail!(
            "--demos {}: not a folder of demonstration files",
            demos_dir.display()
        );
    }
    let mut files: Vec<PathBuf> = std::fs::read_dir(&demos_dir)
        .with_context(|| format!("reading --demos {}", demos_dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension().is_some_and(|x| x == "json")
                && !p.to_string_lossy().ends_with(".yield.json")
        })
        .collect();
    files.sort();
    if files.is_empty() {
        bail!(
            "--demos {}: no *.json demonstration files",
            demos_dir.display()
        );
    }
    let mut by_object: BTreeMap<String, Vec<odg_core::GraspAction>> = BTreeMap::new();
    for f in &files {
        let file = read_demo_file(f, &model)?;
        // A built-in demonstration file has a yield: whether it is a checkpoint of a run not
        // finished, and why its pair kept none if so (read as JSON: older yields lack fields).
        let yielded: Option<serde_json::Value> =
            std::fs::read_to_string(f.with_extension("yield.json"))
                .ok()
                .and_then(|t| serde_json::from_str(&t).ok());
        if let Some(y) = yielded.as_ref().filter(|y| y["in_progress"] == true) {
            println!(
                "{}: a checkpoint of a `transfer demos` run not finished ({} of {} after {} \
                 rounds); its demonstrations so far are transferred",
                f.display(),
                y["kept"],
                y["wanted"],
                y["rounds"]
            );
        }
        if file.demonstrations.is_empty() {
            let why = yielded
                .as_ref()
                .and_then(|y| y["no_demo_reason"].as_str().map(String::from))
                .unwrap_or_else(|| "the file lists none".into());
            println!(
                "{}: no demonstrations, nothing to transfer ({why})",
                f.display()
            );
        }
        for (i, d) in file.demonstrations.iter().enumerate() {
            pool.info(&d.object_id).with_context(|| {
                format!(
                    "{}: demonstrations[{i}].object_id {:?} is not in the pool",
                    f.display(),
                    d.object_id
                )
            })?;
            let a = d.try_action(&model).map_err(anyhow::Error::msg)?;
            by_object.entry(d.object_id.clone()).or_default().push(a);
        }
    }
    let wanted = select_pairs(&pool, &args.pairs)?;
    std::fs::create_dir_all(&out).with_context(|| format!("creating --out {}", out.display()))?;
    check_or_start_folder(&out, &config, args.seed)?;
    let pair_of = |object: &String| wanted.iter().find(|p| p.instance_ids.contains(object));
    let bar = indicatif::ProgressBar::new(
        by_object.keys().filter(|o| pair_of(o).is_some()).count() as u64,
    );
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:30} {pos}/{len} pairs  {elapsed_precise}  {msg}",
        )
        .expect("template is valid"),
    );
    // Lines go to stdout between the bar's redraws (the bar is drawn on a terminal only).
    let say = |line: String| bar.suspend(|| println!("{line}"));
    for (object, demos) in &by_object {
        let Some(pair) = pair_of(object) else {
            continue;
        };
        let mut pair = pair.clone();
        pair.representative_id = object.clone();
        bar.set_message(pair_stem(&pair));
        match pair_status(&out, &pair, demos)? {
            PairStatus::Finished => {
                say(format!("{}: finished earlier, skipped", pair_stem(&pair)));
                bar.inc(1);
                continue;
            }
            PairStatus::Stale => say(format!(
                "{}: finished earlier with other demonstrations; transferring again",
                pair_stem(&pair)
            )),
            PairStatus::Open => {}
        }
        let r = run_pair(
            &hand,
            &pool,
            &pair,
            demos,
            &config,
            &out,
            args.seed,
            args.max_targets,
        )
        .with_context(|| format!("transferring the demonstrations of {object}"))?;
        // After every pair, so a long run's totals are readable while it goes on.
        write_manifest(&out, &config, args.seed)?;
        let worst = r.chamfer_m.values().fold(0.0f64, |m, v| m.max(*v));
        say(format!(
            "{}: {} demos → {} targets, {}/{} transfers kept, DeepSDF Chamfer ≤ {:.2} mm ({}), {:.0} s",
            pair_stem(&pair),
            r.demonstrations,
            r.targets.len(),
            r.transfer_successes,
            r.transfer_attempts,
            1e3 * worst,
            if r.deepsdf_reused {
                "saved decoder reused"
            } else {
                "trained"
            },
            r.seconds
        ));
        bar.inc(1);
    }
    bar.finish_and_clear();
    let m = write_manifest(&out, &config, args.seed)?;
    println!(
        "align: {} pairs, {} demonstrations, {} transfer attempts, {} kept (ratio {:.3})",
        m.pairs, m.demonstrations, m.transfer_attempts, m.transfer_successes, m.transfer_ratio
    );
    if !args.no_annotate {
        let hand_ctx =
            odg_data::HandContext::try_shadow_default().context("loading the Shadow Hand")?;
        for sub in ["demo", "transfer"] {
            let dir = out.join(sub);
            let options = odg_data::AnnotateOptions::new(odg_data::Annotator::Offline(
                odg_annotate::OfflineAnnotator {
                    seed: args.seed,
                    ..Default::default()
                },
            ));
            let rep = odg_data::annotate_scale(&dir, &pool, &hand_ctx, &options)
                .with_context(|| format!("annotating {}", dir.display()))?;
            println!("annotated {}: {rep:?}", dir.display());
        }
    }
    Ok(())
}

fn run_demos(args: DemosArgs) -> Result<()> {
    let init = match args.init.as_str() {
        "use-part-normal" => DemoInit::UsePartNormal,
        "use-part-hull" => DemoInit::UsePartHull,
        other => bail!("--init {other:?}: expected use-part-normal or use-part-hull"),
    };
    let synth: odg_synth::pipeline::SynthConfig = match &args.synth_config {
        Some(p) => serde_json::from_str(
            &std::fs::read_to_string(p)
                .with_context(|| format!("reading --synth-config {}", p.display()))?,
        )
        .with_context(|| format!("--synth-config {}: not a SynthConfig", p.display()))?,
        None => Default::default(),
    };
    let pool = ObjectPool::builtin();
    let hand = hand()?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating --out {}", args.out.display()))?;
    let config = DemoConfig {
        per_pair: args.per_pair,
        max_rounds: args.max_rounds,
        extra_rounds_when_empty: args.extra_rounds_when_empty,
        init,
        ..DemoConfig::default()
    };
    let synth_json = serde_json::to_value(&synth).context("recording the odg-synth settings")?;
    for pair in select_pairs(&pool, &args.pairs)? {
        let stem = pair_stem(&pair);
        let path = args.out.join(format!("{stem}.json"));
        let yield_path = args.out.join(format!("{stem}.yield.json"));
        if finish_interrupted_write(&path, &yield_path)? {
            println!("{stem}: completed the write a kill interrupted");
        }
        // A pair written earlier is skipped, or continued when this run's round budget is
        // larger and it kept fewer than wanted (the same settings otherwise).
        let earlier = if path.exists() {
            let text = std::fs::read_to_string(&yield_path).with_context(|| {
                format!(
                    "reading {} (written with {}; remove both to redo the pair)",
                    yield_path.display(),
                    path.display()
                )
            })?;
            let earlier: DemoYield = serde_json::from_str(&text).with_context(|| {
                format!(
                    "{}: not a demonstration yield file (remove it and {} to redo the pair)",
                    yield_path.display(),
                    path.display()
                )
            })?;
            if let Some(why) = earlier.resume_mismatch(&config, &synth_json, args.seed) {
                bail!(
                    "{}: written earlier with other settings: {why}; rerun with the earlier \
                     settings or choose another --out",
                    path.display()
                );
            }
            if !budget_left(&config, earlier.kept, earlier.rounds) {
                println!(
                    "{stem}: written earlier ({} of {} in {} rounds{}), skipped",
                    earlier.kept,
                    earlier.wanted,
                    earlier.rounds,
                    if earlier.in_progress {
                        format!(
                            "; a checkpoint of a run with --max-rounds {}",
                            earlier.config.max_rounds
                        )
                    } else {
                        String::new()
                    }
                );
                continue;
            }
            let file = read_demo_file(&path, &hand.kinematics)?;
            if file.demonstrations.len() != earlier.kept {
                bail!(
                    "{} holds {} demonstrations, its yield file {} says {}: the two files \
                     disagree (changed by hand?); remove both to redo the pair",
                    path.display(),
                    file.demonstrations.len(),
                    yield_path.display(),
                    earlier.kept
                );
            }
            Some((earlier, file))
        } else {
            None
        };
        // The use-role parts, or the whole object for a category without one.
        let use_parts = demo_target_parts(pool.category(&pair.category)?);
        let started = std::time::Instant::now();
        let mut object = match prepare(&pool, &pair.representative_id, args.seed) {
            Ok(o) => o,
            Err(e) => {
                println!("{stem}: skipped ({e})");
                continue;
            }
        };
        let progress = earlier.as_ref().map(|(y, _)| y.progress());
        let earlier_files = earlier
            .as_ref()
            .map(|(y, f)| (y, f.demonstrations.as_slice()));
        let pair_files = PairFiles {
            path: &path,
            yield_path: &yield_path,
            pair: &stem,
            representative_id: &pair.representative_id,
            use_parts: &use_parts,
            config: &config,
            synth: &synth_json,
            seed: args.seed,
            earlier: earlier_files,
        };
        let bar = round_bar(&stem, &config);
        let mut since_checkpoint = 0usize;
        let c = curate_demos(
            &hand,
            &mut object,
            &use_parts,
            &config,
            &synth,
            args.seed,
            progress.as_ref(),
            &mut |round| {
                bar.set_message(format!(
                    "{} of {} kept, {} candidates",
                    round.kept,
                    config.per_pair,
                    round.candidates()
                ));
                bar.set_length(bar.length().unwrap_or(0).max(round.rounds as u64));
                bar.set_position(round.rounds as u64);
                since_checkpoint += 1;
                // A kill loses at most `checkpoint_every_rounds` rounds; the last round is
                // written as the result below.
                if since_checkpoint >= args.checkpoint_every_rounds.max(1)
                    && budget_left(&config, round.kept, round.rounds)
                {
                    since_checkpoint = 0;
                    let seconds = started.elapsed().as_secs_f64();
                    pair_files.write(&round.snapshot(), seconds, true)?;
                }
                Ok(())
            },
        )?;
        bar.finish_and_clear();
        let seconds = started.elapsed().as_secs_f64();
        let yielded = pair_files.write(&c, seconds, false)?;
        println!(
            "{stem}: {} of {} curated demonstrations on {} from {} candidates in {} rounds, {seconds:.0} s{}{}",
            yielded.kept,
            args.per_pair,
            pair.representative_id,
            c.candidates,
            c.rounds,
            match &earlier {
                Some((y, _)) if y.in_progress => format!(
                    " (resumed from the checkpoint at round {}: {} new)",
                    y.rounds,
                    c.records.len()
                ),
                Some(_) => format!(" (continued: {} new)", c.records.len()),
                None => String::new(),
            },
            c.no_demo_reason
                .as_ref()
                .map(|r| format!(" (none kept: {r})"))
                .unwrap_or_default()
        );
    }
    Ok(())
}

/// The progress bar of one pair's rounds (drawn on stderr when it is a terminal).
fn round_bar(stem: &str, config: &DemoConfig) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(config.max_rounds as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{prefix} {bar:30} {pos}/{len} rounds  {elapsed_precise}  {msg}",
        )
        .expect("template is valid"),
    );
    bar.set_prefix(stem.to_string());
    bar
}
