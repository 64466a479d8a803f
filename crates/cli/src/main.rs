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
    // As for `annotate`: keep the long help of `transfer --help`.
    #[command(
        about = "OpenDex-Align: curated demonstrations and DeepSDF category-level transfer into Align shards."
    )]
    Transfer(cmd::transfer::Args),
    /// DexGraspBench interoperability: its grasp records and its verdicts.
    Peer(cmd::peer::Args),
    // `about` as an attribute, not a doc comment: a doc comment would also reset the long help
    // the command's Args define (`annotate --help`).
    #[command(
        about = "Annotate Scale grasps {functional, descriptions[5], instructions[5]}: a VLM, or the offline stand-in for one."
    )]
    Annotate(cmd::annotate::Args),
    /// Build the OpenDex-Scale dataset (Parquet, views, manifest) and print its Table 1 statistics.
    Dataset(cmd::dataset::Args),
    /// Render the dataset's object and grasp views to PNG (software rasteriser).
    Render(cmd::render::Args),
    // `about` as an attribute: a doc comment would reset the long help of `baseline --help`.
    #[command(
        about = "The paper's learned baseline DexGraspNet 2.0* (--method dgn2): train on a dataset, sample grasps."
    )]
    Baseline(cmd::baseline::Args),
    /// Grasps for an object and an instruction from a trained checkpoint (JSON + PNGs).
    Grasp(cmd::grasp::Args),
    /// HTTP inference service (JSON API) and web viewer; `serve bench` measures it.
    Serve(cmd::serve::Args),
    // `about` as an attribute: a doc comment would reset the long help of `train --help`.
    #[command(
        about = "C2A training from dataset folders (coverage on Scale, alignment on Align), resumable."
    )]
    Train(cmd::train::Args),
    // `about` as an attribute: a doc comment would reset the long help of `pipeline --help`.
    #[command(
        about = "The main command: every stage at small size on the built-in pool -> OUT/report.md (resumable)."
    )]
    Pipeline(cmd::pipeline::Args),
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
        Command::Serve(a) => cmd::serve::run(a),
        Command::Train(a) => cmd::train::run(a),
        Command::Pipeline(a) => cmd::pipeline::run(a),
        Command::Annotate(a) => cmd::annotate::run(a),
        Command::Dataset(a) => cmd::dataset::run(a),
        Command::Render(a) => cmd::render::run(a),
        Command::Baseline(a) => cmd::baseline::run(a),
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

#[cfg(test)]
mod tests {
    use super::Cli;
    use clap::CommandFactory;

    /// clap checks argument ids only when a command is parsed; this checks every subcommand
    /// at once (two flattened flag groups with the same id fail here, not in a user's run).
    #[test]
    fn every_subcommand_has_unique_well_formed_arguments() {
        Cli::command().debug_assert();
    }
}
