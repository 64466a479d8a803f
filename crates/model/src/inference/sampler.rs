//! The Euler sampler: `a_{k+1} = a_k + Δt F_θ(a_k, t_k, z_P, {H^l})`, `t_k = k / K`,
//! `Δt = 1 / K`, from `a_0 ~ N(0, I)` at `t = 0` to the action at `t = 1`. The observation is
//! encoded once (hidden states, PointNet++, DiT cross-attention keys/values) and reused by all
//! `K` steps.
//!
//! Two ways in:
//! - [`sample_actions`] / [`sample_normalized_actions`]: one sample per observation row
//!   (a batch of different observations, as in evaluation of a batch).
//! - [`sample_shared`] / [`integrate_shared`]: many samples of ONE observation (a grasp
//!   request): the observation is encoded once at batch 1 and its encoding, point token and
//!   time embedding are broadcast across the samples, never copied. Same seed, same noise,
//!   same actions as replicating the observation `n` times (within float rounding; tested).

use burn::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::data::ActionNormalizer;
use crate::error::{ModelError, Result};
use crate::model::{EncodedObservation, Observation, OdgModel};
use crate::training::flow::standard_normal;

fn check_steps(num_steps: usize) -> Result<()> {
    if num_steps == 0 {
        return Err(ModelError::InvalidConfig {
            field: "num_steps".into(),
            value: "0".into(),
            expected: "at least 1 Euler step".into(),
        });
    }
    Ok(())
}

/// The seeded initial noise `a_0` `[n, action_dim]` of a request (ChaCha8, row-major draw).
pub fn initial_noise(n: usize, action_dim: usize, seed: u64, device: &Device) -> Tensor<2> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    standard_normal([n, action_dim], &mut rng, device)
}

/// Samples normalised actions `[B, A]` with `num_steps` Euler steps from seeded noise, one per
/// observation row.
pub fn sample_normalized_actions(
    model: &OdgModel,
    observation: &Observation,
    action_dim: usize,
    num_steps: usize,
    seed: u64,
) -> Result<Tensor<2>> {
    check_steps(num_steps)?;
    let encoded = model.encode(observation)?;
    let b = observation.points.dims()[0];
    let device = observation.points.device();
    let mut action = initial_noise(b, action_dim, seed, &device);
    let dt = 1.0 / num_steps as f64;
    for k in 0..num_steps {
        let t = Tensor::<1>::full([b], k as f64 * dt, &device);
        let v = model.velocity(&encoded, action.clone(), t);
        action = action + v.mul_scalar(dt);
    }
    Ok(action)
}

/// Integrates noise `a_0` `[n, A]` over `num_steps` Euler steps for ONE encoded observation
/// (`encoded` of batch 1, from [`OdgModel::encode`]): the cross-attention keys/values, the
/// point token and the time embedding of each step are computed once and shared by the `n`
/// rows. Rows are independent, so any split of the rows gives the same rows back (this is how
/// `odg-infer` spreads a request over the cores).
pub fn integrate_shared(
    model: &OdgModel,
    encoded: &EncodedObservation,
    noise: Tensor<2>,
    num_steps: usize,
) -> Result<Tensor<2>> {
    check_steps(num_steps)?;
    let batch = encoded.batch_size();
    if batch != 1 {
        return Err(ModelError::BadInputShape {
            name: "encoded observation".into(),
            found: vec![batch],
            expected: "batch 1 (one observation shared by every sample)".into(),
        });
    }
    let device = noise.device();
    let mut action = noise;
    let dt = 1.0 / num_steps as f64;
    for k in 0..num_steps {
        let t = Tensor::<1>::full([1], k as f64 * dt, &device);
        let v = model.velocity(encoded, action.clone(), t);
        action = action + v.mul_scalar(dt);
    }
    Ok(action)
}

/// `n` normalised actions `[n, A]` for ONE observation (`observation` of batch 1) from seeded
/// noise ([`initial_noise`]): the fast path of a grasp request, single-threaded.
pub fn sample_shared(
    model: &OdgModel,
    observation: &Observation,
    n: usize,
    action_dim: usize,
    num_steps: usize,
    seed: u64,
) -> Result<Tensor<2>> {
    check_steps(num_steps)?;
    let encoded = model.encode(observation)?;
    let noise = initial_noise(n, action_dim, seed, &observation.points.device());
    integrate_shared(model, &encoded, noise, num_steps)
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
    Ok(denormalize_rows(a, normalizer))
}

/// Normalised actions `[n, A]` → one `Vec` of `A` physical values per row.
pub fn denormalize_rows(actions: Tensor<2>, normalizer: &ActionNormalizer) -> Vec<Vec<f64>> {
    let [b, d] = actions.dims();
    let values: Vec<f64> = actions
        .into_data()
        .convert::<f64>()
        .try_to_vec()
        .expect("float tensor to f64");
    (0..b)
        .map(|i| normalizer.denormalize(&values[i * d..(i + 1) * d]))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{EncoderConfig, OdgModelConfig};
    use burn::tensor::{Distribution, TensorData};

    /// A random observation of batch 1 for `config`, and the same observation replicated `n`
    /// times (what the grasp request used to build).
    fn observations(
        config: &OdgModelConfig,
        n: usize,
        device: &Device,
    ) -> (Observation, Observation) {
        let EncoderConfig::MinilmViews(enc) = &config.encoder else {
            unreachable!("tiny_for_tests is minilm-views")
        };
        let np = config.num_points;
        let s = enc.image_size;
        let t = 7;
        let one = Observation {
            points: Tensor::<3>::random([1, np, 6], Distribution::Uniform(-0.05, 0.05), device),
            views: Tensor::<5>::random(
                [1, enc.num_views, 3, s, s],
                Distribution::Uniform(0.0, 1.0),
                device,
            ),
            text_hidden: Tensor::<3>::random([1, t, 384], Distribution::Normal(0.0, 1.0), device),
            // Two padded tokens, so the padding bias is exercised on the shared path too.
            text_valid: Tensor::from_data(
                TensorData::new(vec![1.0f32, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0], [1, t]),
                device,
            ),
            qwen3_vl_prompt: None,
        };
        let rep = Observation {
            points: one.points.clone().repeat_dim(0, n),
            views: one.views.clone().repeat_dim(0, n),
            text_hidden: one.text_hidden.clone().repeat_dim(0, n),
            text_valid: one.text_valid.clone().repeat_dim(0, n),
            qwen3_vl_prompt: None,
        };
        (one, rep)
    }

    fn values(t: Tensor<2>) -> Vec<f32> {
        t.into_data().convert::<f32>().try_to_vec().expect("f32")
    }

    #[test]
    fn shared_sampling_equals_sampling_the_replicated_observation() {
        let config = OdgModelConfig::tiny_for_tests();
        let device = Device::flex();
        device.seed(11);
        let model = OdgModel::try_new(&config, &device).expect("tiny model");
        let n = 5;
        let (one, rep) = observations(&config, n, &device);
        let old =
            values(sample_normalized_actions(&model, &rep, config.action_dim, 8, 42).unwrap());
        let new = values(sample_shared(&model, &one, n, config.action_dim, 8, 42).unwrap());
        assert_eq!(old.len(), new.len());
        let max_diff = old
            .iter()
            .zip(&new)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f32, f32::max);
        assert!(
            max_diff < 1e-4,
            "shared path differs from the replicated path by {max_diff}"
        );
        // The samples differ from one another (the noise is per row), so the test compares
        // something: rows 0 and 1 are far apart.
        let d = config.action_dim;
        let row_gap = (0..d)
            .map(|j| (new[j] - new[d + j]).abs())
            .fold(0.0f32, f32::max);
        assert!(row_gap > 1e-2, "rows 0 and 1 coincide ({row_gap})");
    }

    #[test]
    fn integrating_a_split_of_the_rows_gives_the_same_rows() {
        let config = OdgModelConfig::tiny_for_tests();
        let device = Device::flex();
        device.seed(12);
        let model = OdgModel::try_new(&config, &device).expect("tiny model");
        let (one, _) = observations(&config, 1, &device);
        let encoded = model.encode(&one).unwrap();
        let noise = initial_noise(6, config.action_dim, 3, &device);
        let whole = values(integrate_shared(&model, &encoded, noise.clone(), 4).unwrap());
        let head =
            values(integrate_shared(&model, &encoded, noise.clone().narrow(0, 0, 2), 4).unwrap());
        let tail = values(integrate_shared(&model, &encoded, noise.narrow(0, 2, 4), 4).unwrap());
        let split: Vec<f32> = head.into_iter().chain(tail).collect();
        let max_diff = whole
            .iter()
            .zip(&split)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f32, f32::max);
        assert!(max_diff < 1e-5, "split rows differ by {max_diff}");
    }

    #[test]
    fn shared_integration_refuses_an_encoding_of_several_observations() {
        let config = OdgModelConfig::tiny_for_tests();
        let device = Device::flex();
        device.seed(13);
        let model = OdgModel::try_new(&config, &device).expect("tiny model");
        let (_, rep) = observations(&config, 2, &device);
        let encoded = model.encode(&rep).unwrap();
        let noise = initial_noise(2, config.action_dim, 0, &device);
        let e = integrate_shared(&model, &encoded, noise.clone(), 4)
            .unwrap_err()
            .to_string();
        assert!(e.contains("batch 1"), "{e}");
        let (one, _) = observations(&config, 1, &device);
        let encoded = model.encode(&one).unwrap();
        let e = integrate_shared(&model, &encoded, noise, 0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("num_steps"), "{e}");
    }
}
