//! # odg-baselines
//!
//! The paper's baselines, each a [`odg_eval::run::GraspSource`] that `opendexgrasp eval
//! --method ...` evaluates on the same samples and metrics as the model:
//! - [`affordance_optimization`] (`--method affopt`): the appendix's "w/o pose generation"
//!   variant — Adam on the 28-D hand configuration against the model's predicted per-point
//!   affordance (docs/BASELINES.md);
//! - [`dexgraspnet2`] (`--method dgn2`): DexGraspNet 2.0* with language conditioning;
//! - [`retrieval`] (`--method retrieval`): the synthesised grasps of the nearest training
//!   objects, unchanged (the floor a learned model must clear).

pub mod ablation;
pub mod affordance_optimization;
pub mod dexgraspnet2;
pub mod error;
pub mod retrieval;

pub use error::{BaselineError, Result};
