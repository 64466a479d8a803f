//! The Euler sampler: `a_{k+1} = a_k + Δt F_θ(a_k, t_k, z_P, {H^l})`, `t_k = k / K`,
//! `Δt = 1 / K`, from `a_0 ~ N(0, I)` at `t = 0` to the action at `t = 1`. The observation is
//! encoded once (hidden states, PointNet++, DiT cross-attention keys/values) and reused by all
//! `K` steps.

use burn::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::data::ActionNormalizer;
use crate::error::{ModelError, Result};
use crate::model::{Observation, OdgModel};
use crate::training::flow::standard_normal;

/// Samples normalised actions `[B, A]` with `num_steps` Euler steps from seeded noise.
pub fn sample_normalized_actions(
    model: &OdgModel,
    observation: &Observation,
    action_dim: usize,
    num_steps: usize,
    seed: u64,
) -> Result<Tensor<2>> {
    if num_steps == 0 {
        return Err(ModelError::InvalidConfig {
            field: "num_steps".into(),
            value: "0".into(),
            expected: "at least 1 Euler step".into(),
        });
    }
    let encoded = model.encode(observation)?;
    let b = observation.points.dims()[0];
    let device = observation.points.device();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut action = standard_normal([b, action_dim], &mut rng, &device);
    let dt = 1.0 / num_steps as f64;
    for k in 0..num_steps {
        let t = Tensor::<1>::full([b], k as f64 * dt, &device);
        let v = model.velocity(&encoded, action.clone(), t);
        action = action + v.mul_scalar(dt);
    }
    Ok(action)
}

/// Samples actions in their physical units (denormalised), one `Vec` of `A` values per example.
pub fn sample_actions(
    model: &OdgModel,
    observation: &Observation,
    normalizer: &ActionNormalizer,
    num_steps: usize,
    seed: u64,
) -> Result<Vec<Vec<f64>>> {
    let a = sample_normalized_actions(model, observation, normalizer.dim(), num_steps, seed)?;
    let [b, d] = a.dims();
    let values: Vec<f64> = a
        .into_data()
        .convert::<f64>()
        .try_to_vec()
        .expect("float tensor to f64");
    Ok((0..b)
        .map(|i| normalizer.denormalize(&values[i * d..(i + 1) * d]))
        .collect())
}
