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
    /// Categories, instances, grasps, functional poses and functional ratio (Table 1).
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
    /// The dataset folder.
    #[arg(value_name = "DATASET")]
    dataset: PathBuf,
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
    let ds = Dataset::open(&a.dataset)
        .with_context(|| format!("opening dataset {}", a.dataset.display()))?;
    for s in &ds.skipped {
        eprintln!("skipped {}: {}", s.what, s.reason);
    }
    let st = ds.stats();
    if a.json {
        println!("{}", serde_json::to_string_pretty(&st)?);
    } else {
        println!("{}", st.table());
    }
    Ok(())
}
