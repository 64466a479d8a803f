//! Flow-matching training inputs: `a0 ~ N(0, I)`, `t ~ Beta(α, β)` (paper: Beta(2, 1), density
//! `2t`, which favours the data end `t = 1`), `a_t = (1 − t) a0 + t a1`, target `a1 − a0`.
//! Noise and times are drawn on the host from a seeded ChaCha8 generator, so a seed fixes them.

use burn::prelude::*;
use burn::tensor::TensorData;
use rand::Rng;
use rand_distr::{Beta, Distribution, StandardNormal};

use crate::config::FlowConfig;

/// One draw of flow-matching inputs for a batch.
#[derive(Debug, Clone)]
pub struct FlowSample {
    /// Interpolated actions `a_t` `[B, A]`.
    pub action_t: Tensor<2>,
    /// Times `t` `[B]` in [0, 1].
    pub t: Tensor<1>,
    /// Target velocities `a1 − a0` `[B, A]`.
    pub target_velocity: Tensor<2>,
    /// The noise `a0` `[B, A]` (diagnostics pair it with other examples' actions).
    pub noise: Tensor<2>,
    /// The times on the host, as drawn.
    pub times: Vec<f32>,
}

/// Draws `[B, A]` standard-normal values.
pub fn standard_normal<R: Rng>(shape: [usize; 2], rng: &mut R, device: &Device) -> Tensor<2> {
    let values: Vec<f32> = (0..shape[0] * shape[1])
        .map(|_| StandardNormal.sample(rng))
        .collect();
    Tensor::from_data(TensorData::new(values, shape), device)
}

/// The straight path from `noise` `a0` to `actions` `a1` (both `[B, A]`) at times `t` `[B]`:
/// `(a_t = (1 − t) a0 + t a1, target velocity a1 − a0)`.
pub fn interpolate(noise: Tensor<2>, actions: Tensor<2>, t: Tensor<1>) -> (Tensor<2>, Tensor<2>) {
    let [b] = t.dims();
    let t_col = t.reshape([b, 1]);
    let action_t = noise.clone() * t_col.clone().neg().add_scalar(1.0) + actions.clone() * t_col;
    (action_t, actions - noise)
}

/// Draws noise and times for the normalised actions `a1` `[B, A]`.
///
/// # Panics
/// If the Beta parameters are not positive ([`crate::config::OdgModelConfig::validate`] checks).
pub fn flow_sample<R: Rng>(actions: Tensor<2>, config: &FlowConfig, rng: &mut R) -> FlowSample {
    let [b, a] = actions.dims();
    let device = actions.device();
    let beta = Beta::new(config.time_beta_alpha, config.time_beta_beta).unwrap_or_else(|e| {
        panic!(
            "flow_sample: Beta({}, {}) invalid: {e}",
            config.time_beta_alpha, config.time_beta_beta
        )
    });
    let times: Vec<f32> = (0..b).map(|_| beta.sample(rng) as f32).collect();
    let noise = standard_normal([b, a], rng, &device);
    let t = Tensor::<1>::from_data(TensorData::new(times.clone(), [b]), &device);
    let (action_t, target_velocity) = interpolate(noise.clone(), actions, t.clone());
    FlowSample {
        action_t,
        t,
        target_velocity,
        noise,
        times,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn times_follow_beta_two_one_and_interpolation_is_exact() {
        let device = Device::flex();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let actions = Tensor::<2>::ones([4000, 2], &device);
        let s = flow_sample(actions.clone(), &FlowConfig::default(), &mut rng);
        let t: Vec<f32> = s.t.clone().into_data().try_to_vec().unwrap();
        let mean = t.iter().sum::<f32>() / t.len() as f32;
        // Beta(2, 1): mean 2/3, P(t < 0.5) = 0.25.
        assert!((mean - 2.0 / 3.0).abs() < 0.02, "mean {mean}");
        let below = t.iter().filter(|x| **x < 0.5).count() as f32 / t.len() as f32;
        assert!((below - 0.25).abs() < 0.03, "P(t<0.5) = {below}");
        // a_t + (1 - t) * v = a1 for v = a1 - a0.
        let b = 4000;
        let back = s.action_t + s.target_velocity * s.t.reshape([b, 1]).neg().add_scalar(1.0);
        let err: Vec<f32> = (back - actions)
            .abs()
            .max()
            .into_data()
            .try_to_vec()
            .unwrap();
        assert!(err[0] < 1e-5, "{}", err[0]);
        // Same seed, same draw.
        let mut r1 = ChaCha8Rng::seed_from_u64(1);
        let mut r2 = ChaCha8Rng::seed_from_u64(1);
        let a = flow_sample(
            Tensor::<2>::ones([3, 2], &device),
            &FlowConfig::default(),
            &mut r1,
        )
        .action_t;
        let c = flow_sample(
            Tensor::<2>::ones([3, 2], &device),
            &FlowConfig::default(),
            &mut r2,
        )
        .action_t;
        assert_eq!(
            a.into_data().try_to_vec::<f32>().unwrap(),
            c.into_data().try_to_vec::<f32>().unwrap()
        );
    }
}
