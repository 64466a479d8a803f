//! One module per subcommand group; each group has its own `bench` subcommand where it has
//! figures for docs/BENCHMARKS.md.
pub mod annotate;
pub mod baseline;
pub mod dataset;
pub mod eval;
pub mod grasp;
pub mod hand;
pub mod metrics;
pub mod objects;
pub mod peer;
pub mod pipeline;
pub mod render;
pub mod serve;
pub mod sim;
pub mod synth;
pub mod train;
pub mod transfer;
pub mod vlm_args;
