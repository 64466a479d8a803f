//! # odg-transfer
//!
//! OpenDex-Align (see `docs/TRANSFER.md`): curated demonstrations on each category-size
//! pair's representative instance, and their category-level transfer to the pair's other
//! instances by OakInk's eight steps — SDF samples ([`samples`]), a DeepSDF auto-decoder per
//! pair and the reconstruction check ([`deepsdf`]), latent interpolation, contact extraction
//! and tracking ([`track`]), refinement on the target ([`refine`]), a 300-step MuJoCo settle
//! and the validation filter ([`pipeline`]). Demonstrations: [`demos`] (a pair's files:
//! [`demo_files`]); saved pair decoders: [`store`].

pub mod align;
pub mod deepsdf;
pub mod demo_files;
pub mod demos;
pub mod error;
pub mod pipeline;
pub mod refine;
pub mod samples;
pub mod store;
pub mod track;

pub use deepsdf::{Decoder, DeepSdfConfig, Normalisation, chamfer_distance_m, train_pair};
pub use demos::{
    CuratedDemos, DemoConfig, DemoFile, DemoFunnel, DemoInit, DemoPose, DemoRound, Demonstration,
    curate_demos, read_demo_file,
};
pub use error::TransferError;
pub use pipeline::{
    AttemptReport, PairShapes, TransferConfig, ValidationConfig, fit_pair, prepare, transfer_one,
};
pub use refine::{RefineConfig, refine};
pub use samples::{SampleConfig, SdfSamples, sample_sdf};

#[cfg(test)]
mod tests;
