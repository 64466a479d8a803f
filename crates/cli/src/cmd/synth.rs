//! `opendexgrasp synth`: OpenDex-Scale grasp synthesis over the object pool into per-object
//! Parquet shards (docs/SYNTH.md, docs/DATASET.md), and `synth report` over a finished folder.

use anyhow::{Context, Result, bail};
use clap::Subcommand;
use odg_objects::ObjectPool;
use odg_synth::pipeline::SynthConfig;
use odg_synth::run::{ObjectInput, run_objects};
use std::path::{Path, PathBuf};

/// Flags of `synth`.
#[derive(clap::Args, Debug)]
#[command(
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true,
    long_about = "Synthesise grasps for the Shadow Hand on built-in pool objects.\n\n\
        Per object: candidates start on the inflated convex hull, are optimised (annealed \
        RMSProp-Langevin on E_fc + E_dis + penetration + self-penetration + joint limits, \
        analytic gradients), filtered by energy and penetration depth (< 2 mm), simulated in \
        MuJoCo under the paper's and the six-direction protocols, and kept when the paper's \
        protocol succeeds. Each object is written atomically as DIR/<category>__<index>.parquet \
        plus a .summary.json with its yield; a rerun with the same settings skips finished \
        objects. An object that yields nothing (too large, too thin, no candidate passed) is \
        reported with the reason and the run goes on."
)]
pub struct Args {
    #[command(subcommand)]
    command: Option<SynthCommand>,
    /// `all`, or pool ids (`mug/003 bottle/001`).
    #[arg(long, num_args = 1.., required = true)]
    objects: Vec<String>,
    /// Kept grasps wanted per object.
    #[arg(long, default_value_t = 16)]
    per_object: usize,
    /// This invocation's part of the object list, `i/n` (0-based): objects whose position in
    /// the list is i modulo n.
    #[arg(long, default_value = "0/1")]
    shard: String,
    /// Run seed; the same seed gives the same grasps.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output folder (created if absent).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Synthesis settings as JSON (`SynthConfig`, unknown keys rejected). Default: docs/SYNTH.md.
    /// `{"weights": {"force_closure_friction": 1.0}}` switches E_fc to friction cones (large
    /// balls and boxes that normal forces cannot balance).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Optimiser iterations per candidate (overrides the config).
    #[arg(long)]
    iterations: Option<usize>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
}

#[derive(Subcommand, Debug)]
enum SynthCommand {
    /// Yield, six-direction success, depth and diversity per category of a synthesis folder.
    Report(ReportArgs),
    /// Copy objects that kept no grasp in one run folder from another run's folder (other
    /// settings, e.g. the friction-cone E_fc), recording each in INTO/merged.json.
    #[command(
        long_about = "Copy objects from another synthesis run into this run's folder.\n\n        A run folder holds one run's settings and refuses a rerun with others; some objects only         yield grasps under other settings (large balls and tissue boxes need the friction-cone         E_fc). This copies, per object, the shard and summary of FROM into INTO where INTO's         object kept no grasp (or is absent), and records each in INTO/merged.json with FROM's         run settings and the summary it replaced. Objects with grasps of INTO's own run are never         replaced (listing one is an error). Resumable: a rerun finishes an interrupted merge and         leaves finished ones alone. Annotate INTO afterwards (`annotate` skips what it has)."
    )]
    Merge(MergeArgs),
    /// Compress a run folder's shards (rows unchanged) and write DIR/manifest.json with every
    /// file's size and digest, so a clone can check the folder is whole (`synth report` and
    /// `dataset build` verify a sealed folder before reading it).
    Seal(SealArgs),
}

#[derive(clap::Args, Debug)]
struct SealArgs {
    /// The run folder (stop the run first: a folder with .part files is refused).
    #[arg(long)]
    out: PathBuf,
}

#[derive(clap::Args, Debug)]
struct MergeArgs {
    /// The run folder to copy objects from.
    #[arg(long)]
    from: PathBuf,
    /// The run folder to copy them into.
    #[arg(long)]
    into: PathBuf,
    /// Only these pool ids (default: every object with grasps in FROM that kept none in INTO).
    #[arg(long, num_args = 1..)]
    objects: Option<Vec<String>>,
}

#[derive(clap::Args, Debug)]
struct ReportArgs {
    /// The folder a `synth` run wrote.
    #[arg(long)]
    out: PathBuf,
    /// Also write the report as JSON to this file.
    #[arg(long)]
    json: Option<PathBuf>,
}

/// Parses `i/n` with `0 ≤ i < n`.
fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let bad = || anyhow::anyhow!("--shard {s:?}: expected i/n with 0 <= i < n, like 0/4");
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

fn read_config(path: &Path) -> Result<SynthConfig> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading synthesis config {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| {
        format!(
            "synthesis config {} is not a valid SynthConfig (see docs/SYNTH.md)",
            path.display()
        )
    })
}

pub fn run(args: Args) -> Result<()> {
    match &args.command {
        Some(SynthCommand::Report(r)) => return report(r),
        Some(SynthCommand::Merge(m)) => return merge(m),
        Some(SynthCommand::Seal(a)) => {
            let r = odg_synth::manifest::seal(&a.out)
                .with_context(|| format!("sealing {}", a.out.display()))?;
            println!(
                "sealed {}: {} files, {} objects, {} kept grasps, {:.1} MB ({} shards rewritten in the current format now)",
                a.out.display(),
                r.files,
                r.objects,
                r.kept,
                r.bytes as f64 / 1e6,
                r.shards_rewritten
            );
            return Ok(());
        }
        None => {}
    }
    let out = args
        .out
        .clone()
        .context("--out DIR is required (the folder the shards go to)")?;
    let (shard_i, shard_n) = parse_shard(&args.shard)?;
    if args.per_object == 0 {
        bail!("--per-object 0: expected at least 1 grasp per object");
    }
    let mut config = match &args.config {
        Some(p) => read_config(p)?,
        None => SynthConfig::default(),
    };
    if let Some(n) = args.iterations {
        config.optimizer.iterations = n;
    }
    config
        .optimizer
        .try_validate()
        .context("synthesis config")?;
    if let Some(t) = args.threads {
        if t == 0 {
            bail!("--threads 0: expected at least 1");
        }
        odg_synth::run::set_threads(t).context("starting the worker threads")?;
    }
    let pool = ObjectPool::builtin();
    let all = pool.ids();
    let ids: Vec<String> = if args.objects.len() == 1 && args.objects[0] == "all" {
        all
    } else {
        for id in &args.objects {
            pool.info(id).with_context(|| {
                format!("--objects: unknown object {id:?} (see `opendexgrasp objects list`)")
            })?;
        }
        args.objects.clone()
    };
    let mine: Vec<String> = ids
        .into_iter()
        .enumerate()
        .filter(|(k, _)| k % shard_n == shard_i)
        .map(|(_, id)| id)
        .collect();
    let hand = odg_hand::HandModel::try_shadow_default().context("loading the Shadow Hand")?;
    let hand = odg_synth::adapters::hand::synth_hand(config.hand_surface.hand(hand))
        .context("preparing the hand for synthesis")?;
    let load = |id: &str| -> std::result::Result<ObjectInput, String> {
        let asset = pool.asset(id).map_err(|e| e.to_string())?;
        Ok(ObjectInput {
            id: asset.id,
            category: asset.category,
            mesh: asset.mesh,
            face_parts: asset.face_parts,
            part_names: asset.parts.iter().map(|p| p.name.clone()).collect(),
        })
    };
    let show = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let report = run_objects(
        &hand,
        &mine,
        load,
        &out,
        args.per_object,
        args.seed,
        &config,
        show,
    )
    .with_context(|| format!("synthesis into {}", out.display()))?;
    println!(
        "objects: {} synthesised, {} already finished, {} without a valid grasp; kept {} of {} candidates (yield {:.1}%) in {:.1} s: {:.3} simulation-validated grasps/s",
        report.objects_done,
        report.objects_skipped,
        report.objects_without_grasp.len(),
        report.kept,
        report.candidates,
        if report.candidates > 0 {
            100.0 * report.kept as f64 / report.candidates as f64
        } else {
            0.0
        },
        report.seconds,
        report.grasps_per_second()
    );
    let s = report.stage_seconds;
    println!(
        "time: optimise {:.1} s, pregrasp/squeeze/metrics {:.1} s, simulate {:.1} s",
        s.optimize, s.postprocess, s.simulate
    );
    print_failures(&report.failures);
    for (id, reason) in &report.objects_without_grasp {
        println!("  {id}: {reason}");
    }
    Ok(())
}

fn print_failures(f: &odg_synth::shard::FailureCounts) {
    println!(
        "dropped: E_fc over threshold {}, E_dis over threshold {}, too deep {}; simulated: paper failed {}, six-direction failed {} of {} run ({} for initial penetration; {} passed paper only), errors {}",
        f.force_closure,
        f.distance,
        f.depth,
        f.paper,
        f.six_direction,
        f.six_direction_tested,
        f.six_direction_initial_penetration,
        f.paper_only,
        f.sim_error
    );
}

fn report(args: &ReportArgs) -> Result<()> {
    let r = odg_synth::report::try_report(&args.out)
        .with_context(|| format!("reading the synthesis folder {}", args.out.display()))?;
    println!(
        "{:<16} {:>7} {:>6} {:>10} {:>7} {:>9} {:>10} {:>9}",
        "category", "objects", "kept", "candidates", "yield%", "six-dir%", "depth_mm", "diversity"
    );
    for c in r.categories.iter().chain(std::iter::once(&r.total)) {
        let opt =
            |v: Option<f64>, scale: f64| v.map_or("-".to_string(), |v| format!("{:.2}", v * scale));
        println!(
            "{:<16} {:>7} {:>6} {:>10} {:>7.1} {:>9} {:>10} {:>9}",
            c.category,
            c.objects,
            c.kept,
            c.candidates,
            100.0 * c.yield_fraction,
            opt(c.six_direction_success_rate, 100.0),
            opt(c.mean_penetration_depth_m, 1000.0),
            opt(c.diversity, 1.0)
        );
    }
    print_failures(&r.failures);
    for (id, reason) in &r.without_grasp {
        println!("no grasp: {id}: {reason}");
    }
    for (id, from) in &r.merged {
        println!("merged from another run: {id} (from {from}; settings in merged.json)");
    }
    if let Some(path) = &args.json {
        std::fs::write(path, serde_json::to_string_pretty(&r)?)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}

fn merge(args: &MergeArgs) -> Result<()> {
    let r = odg_synth::merge::merge_objects(&args.from, &args.into, args.objects.as_deref())
        .with_context(|| {
            format!(
                "merging {} into {}",
                args.from.display(),
                args.into.display()
            )
        })?;
    for (id, grasps) in &r.merged {
        println!("merged {id}: {grasps} grasps");
    }
    for id in &r.already_merged {
        println!("already merged: {id}");
    }
    println!(
        "{} objects merged ({} grasps), {} merged before; see {}",
        r.merged.len(),
        r.merged.iter().map(|m| m.1).sum::<usize>(),
        r.already_merged.len(),
        args.into.join(odg_synth::merge::MergeLog::FILE).display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_spec_parses_and_rejects_bad_values() {
        assert_eq!(parse_shard("0/1").unwrap(), (0, 1));
        assert_eq!(parse_shard("3/4").unwrap(), (3, 4));
        for bad in ["4/4", "1/0", "x/2", "2", "-1/3"] {
            let e = parse_shard(bad).unwrap_err().to_string();
            assert!(e.contains("--shard") && e.contains(bad), "{e}");
        }
    }
}
