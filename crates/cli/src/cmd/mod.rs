//! One module per subcommand group; each group has its own `bench` subcommand where it has
//! figures for docs/BENCHMARKS.md.
pub mod annotate;
pub mod dataset;
pub mod eval;
pub mod grasp;
pub mod hand;
pub mod metrics;
pub mod objects;
pub mod peer;
pub mod render;
pub mod sim;
pub mod synth;
pub mod transfer;
