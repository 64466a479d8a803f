//! # odg-model
//!
//! The OpenDexGrasp model in [burn](https://burn.dev) (0.22, `flex` CPU backend; `cuda` as an
//! optional feature): a vision-language encoder returning `L` hidden states `{H^l}`, PointNet++
//! MSG over the coloured point cloud, a flow-matching DiT action head, and an auxiliary
//! affordance head. See `docs/MODEL.md` for the architecture and its deviations from the paper.
//!
//! - [`config`]: [`config::OdgModelConfig::paper`] (the paper's table) and the small CPU default;
//!   parameter counts from the config alone.
//! - [`model`]: [`model::OdgModel`] and its parts, one file each; the frozen
//!   [`model::encoder::minilm::MiniLm`].
//! - [`data`]: action normalisation statistics, the WordPiece tokenizer.
//! - [`training`]: flow-matching inputs, losses, the AdamW step, checkpoints.
//! - [`inference`]: the Euler sampler.
//!
//! ```no_run
//! use burn::prelude::*;
//! use odg_model::{config::OdgModelConfig, model::OdgModel};
//! let device = Device::flex().autodiff();
//! let model = OdgModel::try_new(&OdgModelConfig::default(), &device).unwrap();
//! println!("{} parameters", model.num_params());
//! ```

pub mod config;
pub mod data;
pub mod error;
pub mod inference;
pub mod model;
pub mod training;

pub use error::{ModelError, Result};
