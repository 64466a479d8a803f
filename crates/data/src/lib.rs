//! # odg-data
//!
//! Turns synthesised OpenDex-Scale shards (`odg-synth`) into the training-ready dataset:
//!
//! - [`scene`]: per object ([`ObjectContext`]: asset, solid, part labels, 2048-point cloud)
//!   and per grasp ([`GraspScene`]: posed hand, measured link–part contacts in the paper's
//!   prompt format, the six rendered views);
//! - [`affordance`]: the soft contact map on the 2048 object points;
//! - [`annotations`]: the annotation store next to the Scale shards (JSON lines, resumable)
//!   and [`annotations::annotate_scale`] (offline or VLM annotator);
//! - [`dataset`]: `build` (Parquet shards + rendered views + manifest), the reader
//!   ([`Dataset::open`]) and the paper's Table 1 statistics ([`DatasetStats`]);
//! - [`table`]: the small Parquet writer/reader both tables use;
//! - [`fixtures`]: hand poses placed against an object (test and demo fixtures, **not**
//!   synthesised grasps).
//!
//! Schema and layout: `docs/DATASET.md`.

pub mod affordance;
pub mod annotations;
pub mod dataset;
pub mod error;
pub mod fixtures;
pub mod scene;
pub mod table;

pub use affordance::{AffordanceConfig, contact_map};
pub use annotations::{
    AnnotateOptions, AnnotateReport, Annotator, StoredAnnotation, annotate_scale, read_annotations,
};
pub use dataset::{
    BuildOptions, BuildReport, Dataset, DatasetRow, DatasetStats, Manifest, ObjectRow,
    build_dataset,
};
pub use error::DataError;
pub use scene::{GraspScene, HandContext, ObjectContext, SkipReason};

#[cfg(test)]
mod tests;
