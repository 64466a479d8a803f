//! `opendexgrasp`: one thin binary over the stage crates. Each subcommand group lives in
//! `cmd/<group>.rs` and only parses flags, calls a library, and prints.

mod cmd;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Open-vocabulary task-oriented dexterous grasping: data, model, evaluation.
#[derive(Parser, Debug)]
#[command(name = "opendexgrasp", version, about, long_about = None, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// The paper's metrics on the test samples (resumable) and `eval report` tables.
    Eval(cmd::eval::Args),
    /// Inspect the hand model (joints, limits, links, point sets).
    Hand(cmd::hand::Args),
    /// Penetration depth, intersection volume and contacts of grasps against a mesh.
    Metrics(cmd::metrics::Args),
    /// The built-in object pool and mesh importers.
    Objects(cmd::objects::Args),
    /// MuJoCo evaluation and settling of grasps.
    Sim(cmd::sim::Args),
    /// OpenDex-Scale grasp synthesis over the object pool.
    Synth(cmd::synth::Args),
    /// OpenDex-Align: curated demonstrations and DeepSDF category-level transfer into Align shards.
    Transfer(cmd::transfer::Args),
    /// DexGraspBench interoperability: its grasp records and its verdicts.
    Peer(cmd::peer::Args),
    /// Annotate Scale grasps {functional, descriptions[5], instructions[5]}: a VLM, or the offline stand-in for one.
    Annotate(cmd::annotate::Args),
    /// Build the OpenDex-Scale dataset (Parquet, views, manifest) and print its Table 1 statistics.
    Dataset(cmd::dataset::Args),
    /// Render the dataset's object and grasp views to PNG (software rasteriser).
    Render(cmd::render::Args),
    /// Grasps for an object and an instruction from a trained checkpoint (JSON + PNGs).
    Grasp(cmd::grasp::Args),
}

/// Exit codes: 0 success, 1 an error while running, 2 bad usage (clap's own).
fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Hand(a) => cmd::hand::run(a),
        Command::Eval(a) => cmd::eval::run(a),
        Command::Metrics(a) => cmd::metrics::run(a),
        Command::Objects(a) => cmd::objects::run(a),
        Command::Sim(a) => cmd::sim::run(a),
        Command::Synth(a) => cmd::synth::run(a),
        Command::Transfer(a) => cmd::transfer::run(a),
        Command::Peer(a) => cmd::peer::run(a),
        Command::Grasp(a) => cmd::grasp::run(a),
        Command::Annotate(a) => cmd::annotate::run(a),
        Command::Dataset(a) => cmd::dataset::run(a),
        Command::Render(a) => cmd::render::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // A closed pipe (`opendexgrasp objects list | head`) is not an error.
            if e.chain().any(|c| {
                c.downcast_ref::<std::io::Error>()
                    .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
            }) {
                return ExitCode::SUCCESS;
            }
            eprintln!("error: {e}");
            for cause in e.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            ExitCode::FAILURE
        }
    }
}
