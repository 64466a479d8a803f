//! DexGraspNet 2.0* (the paper's appendix "Baseline Details"): DexGraspNet 2.0 (Zhang et al.
//! 2024) with language conditioning, trained and evaluated on the same OpenDex data and splits
//! as the main model. Deviations from the original are listed in docs/BASELINES.md.
//!
//! ```text
//! points [B,N,6] ─► PointNet++ MSG + FP (in place of ResUNet14) ─► point features [B,N,C]
//! instruction ─► MiniLM sentence embedding [B,384] (in place of CLIP) ─► ‖ every point ─► fused [B,N,F]
//! fused ─► graspness head ─► logits [B,N]        (trained on the grasp's contact labels)
//! seeds = top graspness ─► FPS ─► seed feature [B,F] ─► Linear+SiLU ─► condition [B,D]
//! condition ─► DDPM / DDIM denoiser ─► wrist pose [B,9] = (t − p_seed, rot6d), normalised
//! condition ‖ wrist pose ─► joint MLP ─► 22 joints inside the joint limits
//! ```
//!
//! - [`config`]: [`config::Dgn2Config`] (model; small CPU default, `tiny_for_tests`) and
//!   [`config::Dgn2TrainConfig`].
//! - [`backbone`], [`graspness`], [`diffusion`], [`joints`], [`model`]: one module each.
//! - [`data`]: examples from a dataset folder, MiniLM sentence embeddings.
//! - [`train`]: [`train::train_dgn2`] (the project's AdamW, global-norm clipping, warmup +
//!   cosine; resumable checkpoint), [`train::load_model`].
//! - [`sample`]: [`sample::Dgn2Sampler`] and the evaluation source [`sample::Dgn2Source`].

pub mod backbone;
pub mod config;
pub mod data;
pub mod diffusion;
pub mod error;
pub mod graspness;
pub mod joints;
pub mod model;
pub mod sample;
pub mod train;

#[cfg(test)]
mod tests;

pub use config::{Dgn2Config, Dgn2TrainConfig};
pub use error::{Dgn2Error, Result};
pub use sample::{Dgn2Grasps, Dgn2Sampler, Dgn2Source};
pub use train::{Dgn2Meta, Dgn2TrainOptions, load_model, train_dgn2};
