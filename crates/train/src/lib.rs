//! # odg-train
//!
//! The C2A trainer for [`odg_model::model::OdgModel`] (see `docs/TRAINING.md`):
//!
//! - [`optimizer::GroupedAdamW`]: AdamW (β 0.9/0.999, ε 1e-8, decoupled weight decay 1e-4) with
//!   one learning rate per parameter group (vision-language interface, PointNet++, action head,
//!   affordance decoder), **global**-norm gradient clipping over every trained gradient, and the
//!   frozen stage (the interface group is not updated for the first `k` steps).
//! - [`schedule::WarmupCosine`]: linear warmup, then cosine decay to a minimum.
//! - [`trainer::train`]: the two C2A stages with the same objectives, coverage (OpenDex-Scale)
//!   then alignment (OpenDex-Align), with a progress bar, metrics JSONL and checkpoints.
//! - [`data::load_examples`]: an OpenDex dataset folder (Scale or Align) → examples.
//! - [`checkpoint`]: `model.safetensors` + `model.json` (architecture and action statistics) +
//!   `optimizer.safetensors` + `train_state.json`; [`trainer::train`] with `resume` continues
//!   as if uninterrupted (all randomness is derived from `(seed, step)`).
//! - [`fixture::train_tiny_checkpoint`]: a 3-step tiny checkpoint for other crates' tests.

pub mod batch;
pub mod checkpoint;
pub mod config;
pub mod data;
pub mod error;
pub mod fixture;
pub mod optimizer;
pub mod params;
pub mod schedule;
pub mod trainer;

pub use error::{Result, TrainError};

/// The model crate, re-exported so that callers (the CLI) name configurations without a
/// direct dependency.
pub use odg_model;
