//! `opendexgrasp peer`: DexGraspBench interoperability — run its six-direction protocol on its
//! own grasps and compare with its verdicts, and convert its grasp records.

use anyhow::{Context, bail};
use clap::Subcommand;
use odg_dexgraspbench::{ApproachMode, PeerData, ProtocolConfig, RunOptions, compare_with_peer};
use std::path::PathBuf;

/// Flags of `peer`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    command: PeerCommand,
}

#[derive(Subcommand, Debug)]
enum PeerCommand {
    /// Re-evaluate a DexGraspBench data folder's grasps with its protocol (real MuJoCo) and
    /// print the agreement with its recorded verdicts.
    Eval(EvalArgs),
}

#[derive(clap::Args, Debug)]
struct EvalArgs {
    /// Folder with `grasps.jsonl`, `objects/` and `hand/right_hand.xml`
    /// (e.g. ../shared/peer/dexgraspbench-example).
    #[arg(long)]
    data: PathBuf,
    /// Evaluate only this many grasps, spread evenly over the file.
    #[arg(long)]
    limit: Option<usize>,
    /// Print the report as JSON (with every grasp's verdicts) instead of tables.
    #[arg(long)]
    json: bool,
    /// Redo the approach for each direction, literally as DexGraspBench (slower; same numbers).
    #[arg(long)]
    per_direction: bool,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Protocol settings as a JSON file (fields of ProtocolConfig; unknown fields are errors).
    #[arg(long)]
    config: Option<PathBuf>,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    match args.command {
        PeerCommand::Eval(a) => eval(a),
    }
}

fn eval(a: EvalArgs) -> anyhow::Result<()> {
    let mut cfg = match &a.config {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("reading the protocol config {}", p.display()))?;
            serde_json::from_str::<ProtocolConfig>(&text)
                .with_context(|| format!("parsing the protocol config {}", p.display()))?
        }
        None => ProtocolConfig::default(),
    };
    if a.per_direction {
        cfg.approach = ApproachMode::PerDirection;
    }
    if a.limit == Some(0) {
        bail!("--limit 0: expected at least 1 grasp");
    }
    if a.threads == Some(0) {
        bail!("--threads 0: expected at least 1 thread");
    }
    let data = PeerData::try_load(&a.data)
        .with_context(|| format!("loading the peer data folder {}", a.data.display()))?;
    let indices = data.spread_sample(a.limit.unwrap_or(usize::MAX));
    let run = RunOptions {
        threads: a.threads,
        progress: !a.json,
    };
    let report = compare_with_peer(&data, &indices, &cfg, run)
        .with_context(|| format!("evaluating the grasps of {}", a.data.display()))?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    let c = &report.confusion;
    println!(
        "DexGraspBench protocol on {} grasps of {} (approach: {:?})",
        report.grasps,
        a.data.display(),
        cfg.approach
    );
    println!();
    println!("                 peer success  peer failure");
    println!(
        "ours success     {:>12}  {:>12}",
        c.both_success, c.ours_success_peer_failure
    );
    println!(
        "ours failure     {:>12}  {:>12}",
        c.ours_failure_peer_success, c.both_failure
    );
    println!();
    println!(
        "agreement        {:.2}% ({} of {})",
        100.0 * report.agreement,
        c.both_success + c.both_failure,
        c.total()
    );
    println!("success (ours)   {:.2}%", 100.0 * report.ours_success_rate);
    println!("success (peer)   {:.2}%", 100.0 * report.peer_success_rate);
    match (
        report.mean_abs_delta_pos_diff_m,
        report.mean_abs_delta_angle_diff_deg,
    ) {
        (Some(dp), Some(da)) => println!(
            "mean |Δ delta_pos| {:.4} mm, mean |Δ delta_angle| {:.3}° (grasps both call successful)",
            dp * 1e3,
            da
        ),
        _ => println!("mean |Δ delta_pos|: no grasp both call successful"),
    }
    println!(
        "throughput       {:.2} grasps/s ({:.1} s wall, {} threads)",
        report.grasps_per_s, report.wall_s, report.threads
    );
    println!();
    println!(
        "{:<52} {:>6} {:>8} {:>8} {:>7}",
        "object", "grasps", "ours %", "peer %", "agree %"
    );
    for (name, r) in &report.per_object {
        let pct = |k: usize| 100.0 * k as f64 / r.grasps.max(1) as f64;
        println!(
            "{:<52} {:>6} {:>8.2} {:>8.2} {:>7.2}",
            name,
            r.grasps,
            pct(r.ours_success),
            pct(r.peer_success),
            pct(r.agree)
        );
    }
    let disagreements: Vec<_> = report
        .details
        .iter()
        .filter(|d| d.ours.success != d.peer.success)
        .collect();
    if !disagreements.is_empty() {
        println!();
        println!("disagreements (ours Δpos mm / Δangle° vs peer's):");
        for d in disagreements {
            println!(
                "  {:<62} ours {:<7} {:>8.2} / {:>7.2}   peer {:<7} {:>8.2} / {:>7.2}",
                d.id,
                if d.ours.success { "success" } else { "failure" },
                d.ours.delta_pos_m * 1e3,
                d.ours.delta_angle_deg,
                if d.peer.success { "success" } else { "failure" },
                d.peer.delta_pos_m * 1e3,
                d.peer.delta_angle_deg
            );
        }
    }
    Ok(())
}
