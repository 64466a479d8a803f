//! Inference: the Euler sampler.

pub mod sampler;

pub use sampler::{sample_actions, sample_normalized_actions};
