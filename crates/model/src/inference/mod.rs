//! Inference: the Euler sampler.

pub mod sampler;

pub use sampler::{
    denormalize_rows, initial_noise, integrate_shared, sample_actions, sample_normalized_actions,
    sample_shared,
};
