//! `opendexgrasp dataset`: build the OpenDex-Scale dataset from annotated Scale shards, and
//! print its statistics (the paper's Table 1 columns).

use anyhow::{Context, Result};
use odg_data::{AffordanceConfig, BuildOptions, Dataset, HandContext, build_dataset};
use odg_objects::ObjectPool;
use std::path::PathBuf;

/// Flags of `dataset`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    command: Sub,
}

#[derive(clap::Subcommand, Debug)]
enum Sub {
    /// Parquet shards (one row per annotated grasp), an objects table, the rendered views and
    /// manifest.json (schema: docs/DATASET.md). Run `opendexgrasp annotate` first.
    Build(BuildArgs),
    /// Categories, instances, grasps, functional poses and functional ratio (Table 1); for a
    /// `transfer` output folder (or with --align), the OpenDex-Align figures: demonstrations,
    /// transfer attempts, successes and their ratio, in total and per pair.
    Stats(StatsArgs),
}

#[derive(clap::Args, Debug)]
struct BuildArgs {
    /// The annotated OpenDex-Scale folder.
    #[arg(long, value_name = "DIR")]
    scale: PathBuf,
    /// The dataset folder to write.
    #[arg(long, value_name = "DATASET")]
    out: PathBuf,
    /// Side of the grasp views (palm, back, finger), pixels.
    #[arg(long, default_value_t = 128)]
    grasp_view_px: u32,
    /// Side of the object views (front, side, top), pixels.
    #[arg(long, default_value_t = 128)]
    object_view_px: u32,
    /// Affordance map width σ, millimetres: exp(−d²/2σ²) of the distance d to the nearest hand point.
    #[arg(long, default_value_t = 10.0)]
    sigma_mm: f64,
    /// Affordance cut-off, millimetres (0 beyond).
    #[arg(long, default_value_t = 30.0)]
    cutoff_mm: f64,
    /// Print the manifest's statistics as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args, Debug)]
struct StatsArgs {
    /// The dataset folder (from `dataset build`), or the output folder of `transfer` (with
    /// align_manifest.json).
    #[arg(value_name = "DATASET")]
    dataset: PathBuf,
    /// Also report this `transfer` output folder's Align figures (its align_manifest.json and
    /// pairs/*.json).
    #[arg(long, value_name = "DIR")]
    align: Option<PathBuf>,
    /// Print JSON instead of the table.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> Result<()> {
    match args.command {
        Sub::Build(a) => build(a),
        Sub::Stats(a) => stats(a),
    }
}

fn build(a: BuildArgs) -> Result<()> {
    if !(a.sigma_mm > 0.0 && a.cutoff_mm > 0.0) {
        anyhow::bail!(
            "--sigma-mm {} and --cutoff-mm {}: expected positive millimetres",
            a.sigma_mm,
            a.cutoff_mm
        );
    }
    let options = BuildOptions {
        grasp_view_px: a.grasp_view_px,
        object_view_px: a.object_view_px,
        affordance: AffordanceConfig {
            sigma_m: a.sigma_mm / 1000.0,
            cutoff_m: a.cutoff_mm / 1000.0,
        },
    };
    let hand = HandContext::try_shadow_default().context("loading the Shadow Hand")?;
    let pool = ObjectPool::builtin();
    let report = build_dataset(&a.scale, &a.out, &pool, &hand, &options)
        .with_context(|| format!("building {} from {}", a.out.display(), a.scale.display()))?;
    for s in &report.manifest.skipped {
        eprintln!("skipped {}: {}", s.what, s.reason);
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report.manifest.stats)?);
    } else {
        println!(
            "wrote {} ({} shard(s)); {} grasp(s) not annotated yet",
            a.out.display(),
            report.manifest.shards.len(),
            report.unannotated
        );
        println!("{}", report.manifest.stats.table());
    }
    Ok(())
}

fn stats(a: StatsArgs) -> Result<()> {
    let is_align = a.dataset.join("align_manifest.json").is_file();
    let is_dataset = a.dataset.join("manifest.json").is_file();
    let align_dir = match (&a.align, is_align && !is_dataset) {
        (Some(d), _) => Some(d.clone()),
        (None, true) => Some(a.dataset.clone()),
        (None, false) => None,
    };
    let align = align_dir
        .as_ref()
        .map(|d| {
            odg_transfer::align::read_align(d)
                .with_context(|| format!("reading the Align figures of {}", d.display()))
        })
        .transpose()?;
    // A transfer output folder alone has no dataset manifest: report the Align figures only.
    let st = if is_align && !is_dataset && a.align.is_none() {
        None
    } else {
        let ds = Dataset::open(&a.dataset)
            .with_context(|| format!("opening dataset {}", a.dataset.display()))?;
        for s in &ds.skipped {
            eprintln!("skipped {}: {}", s.what, s.reason);
        }
        Some(ds.stats())
    };
    if a.json {
        let text = match (&st, &align) {
            (Some(st), None) => serde_json::to_string_pretty(st)?,
            _ => serde_json::to_string_pretty(&serde_json::json!({
                "dataset": st,
                "align": align.as_ref().map(align_json),
            }))?,
        };
        println!("{text}");
    } else {
        if let Some(st) = &st {
            println!("{}", st.table());
        }
        if let Some(al) = &align {
            if st.is_some() {
                println!();
            }
            print!("{}", align_table(al));
        }
    }
    Ok(())
}

fn ratio(successes: usize, attempts: usize) -> f64 {
    if attempts == 0 {
        0.0
    } else {
        successes as f64 / attempts as f64
    }
}

fn align_json(al: &odg_transfer::align::AlignSummary) -> serde_json::Value {
    let m = &al.manifest;
    serde_json::json!({
        "pairs": m.pairs,
        "demonstrations": m.demonstrations,
        "transfer_attempts": m.transfer_attempts,
        "transfer_successes": m.transfer_successes,
        "transfer_ratio": m.transfer_ratio,
        "rows": m.rows,
        "per_pair": al.pairs.iter().map(|p| serde_json::json!({
            "pair": format!("{}/{}", p.category, p.size_class),
            "representative_id": p.representative_id,
            "demonstrations": p.demonstrations,
            "targets": p.targets.len(),
            "transfer_attempts": p.transfer_attempts,
            "transfer_successes": p.transfer_successes,
            "transfer_ratio": ratio(p.transfer_successes, p.transfer_attempts),
            "max_chamfer_mm": 1e3 * p.chamfer_m.values().fold(0.0f64, |m, v| m.max(*v)),
        })).collect::<Vec<_>>(),
    })
}

/// The Align figures as a markdown table: one row per pair, then the totals.
fn align_table(al: &odg_transfer::align::AlignSummary) -> String {
    use std::fmt::Write;
    let mut t = String::from(
        "| OpenDex-Align pair | demonstrations | targets | transfer attempts | transfer successes | transfer ratio | max Chamfer (mm) |\n|---|---|---|---|---|---|---|\n",
    );
    for p in &al.pairs {
        let worst = p.chamfer_m.values().fold(0.0f64, |m, v| m.max(*v));
        writeln!(
            t,
            "| {}/{} | {} | {} | {} | {} | {:.3} | {:.2} |",
            p.category,
            p.size_class,
            p.demonstrations,
            p.targets.len(),
            p.transfer_attempts,
            p.transfer_successes,
            ratio(p.transfer_successes, p.transfer_attempts),
            1e3 * worst
        )
        .expect("writing to a String");
    }
    let m = &al.manifest;
    writeln!(
        t,
        "| **total ({} pairs)** | {} | {} | {} | {} | {:.3} | |",
        m.pairs,
        m.demonstrations,
        al.pairs.iter().map(|p| p.targets.len()).sum::<usize>(),
        m.transfer_attempts,
        m.transfer_successes,
        m.transfer_ratio
    )
    .expect("writing to a String");
    t
}
