//! The diffusion wrist-pose generator: a DDPM over the normalised 9-D wrist pose (translation
//! relative to the seed point + 6D rotation) with x₀-prediction (the denoiser outputs the clean
//! pose; ε-prediction amplified its errors by 1/√ᾱ at the noisiest steps), a cosine noise schedule
//! (Nichol & Dhariwal 2021), an MLP denoiser FiLM-conditioned on the seed feature and the time
//! embedding, and deterministic DDIM sampling (η = 0) from seeded Gaussian noise.
//!
//! Step convention: `k ∈ 0..=T`, `ᾱ_0 = 1` (data), `ᾱ_T ≈ 0` (noise);
//! `x_k = √ᾱ_k x_0 + √(1 − ᾱ_k) ε`.

use burn::nn::{Linear, LinearConfig};
use burn::prelude::*;
use burn::tensor::TensorData;
use burn::tensor::activation::silu;
use odg_model::model::mlp::layer_norm_no_affine;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use super::config::{DiffusionConfig, POSE_DIM};

/// `ᾱ_k` for `k = 0..=T` of the cosine schedule (offset s = 0.008, each β capped at 0.999).
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseSchedule {
    /// `ᾱ_k`, `k = 0..=T`; `alpha_bar[0] = 1`, strictly decreasing.
    pub alpha_bar: Vec<f64>,
}

impl NoiseSchedule {
    /// The cosine schedule with `t_steps` steps.
    pub fn cosine(t_steps: usize) -> Self {
        let s = 0.008;
        let f = |k: usize| {
            let x = (k as f64 / t_steps as f64 + s) / (1.0 + s) * std::f64::consts::FRAC_PI_2;
            x.cos().powi(2)
        };
        let mut alpha_bar = Vec::with_capacity(t_steps + 1);
        alpha_bar.push(1.0);
        for k in 1..=t_steps {
            let prev: f64 = alpha_bar[k - 1];
            let ratio = (f(k) / f(k - 1)).max(1.0 - 0.999);
            alpha_bar.push(prev * ratio);
        }
        Self { alpha_bar }
    }

    /// `T`.
    pub fn steps(&self) -> usize {
        self.alpha_bar.len() - 1
    }

    /// The DDIM step sequence `T = k_0 > k_1 > … > k_{S−1} >= 1` (evenly spaced).
    pub fn ddim_steps(&self, sample_steps: usize) -> Vec<usize> {
        let t = self.steps();
        let s = sample_steps.clamp(1, t);
        let mut ks: Vec<usize> = (0..s)
            .map(|i| t - ((i * t) as f64 / s as f64).floor() as usize)
            .collect();
        ks.dedup();
        ks
    }
}

/// Sine–cosine embedding of diffusion steps `k` → `[B, dim]` (`dim` even): the first half
/// `sin(k ω_i)`, the second `cos(k ω_i)`, `ω_i = 10000^{−i/(dim/2)}`.
pub fn time_embedding(steps: &[f64], dim: usize, device: &Device) -> Tensor<2> {
    let half = dim / 2;
    let mut v = Vec::with_capacity(steps.len() * dim);
    for &k in steps {
        let freqs = (0..half).map(|i| (-(10000f64.ln()) * i as f64 / half as f64).exp());
        let (s, c): (Vec<f32>, Vec<f32>) = freqs
            .map(|w| ((k * w).sin() as f32, (k * w).cos() as f32))
            .unzip();
        v.extend(s);
        v.extend(c);
    }
    Tensor::from_data(TensorData::new(v, [steps.len(), dim]), device)
}

/// One residual block: `h + W₂ SiLU(W₁ (LN(h)(1 + γ) + β))`, `(γ, β) = FiLM(SiLU(c))`.
#[derive(Module, Debug)]
pub struct DenoiserBlock {
    film: Linear,
    fc1: Linear,
    fc2: Linear,
}

/// x̂₀(x_k, k, c): the clean normalised pose `[B, 9]` predicted from the noised one, the step
/// embedding and the seed condition `[B, D]`.
#[derive(Module, Debug)]
pub struct PoseDenoiser {
    input: Linear,
    blocks: Vec<DenoiserBlock>,
    out: Linear,
    time_embedding_dim: usize,
}

impl PoseDenoiser {
    /// Builds it for a condition of width `cond_dim`.
    pub fn init(config: &DiffusionConfig, cond_dim: usize, device: &Device) -> Self {
        let h = config.hidden;
        let c = config.time_embedding_dim + cond_dim;
        Self {
            input: LinearConfig::new(POSE_DIM, h).init(device),
            blocks: (0..config.depth)
                .map(|_| DenoiserBlock {
                    film: LinearConfig::new(c, 2 * h).init(device),
                    fc1: LinearConfig::new(h, h).init(device),
                    fc2: LinearConfig::new(h, h).init(device),
                })
                .collect(),
            out: LinearConfig::new(h, POSE_DIM).init(device),
            time_embedding_dim: config.time_embedding_dim,
        }
    }

    /// `x` `[B, 9]` (noised, normalised), `steps` (one `k` per row), `cond` `[B, D]` → x̂₀ `[B, 9]`.
    pub fn forward(&self, x: Tensor<2>, steps: &[f64], cond: Tensor<2>) -> Tensor<2> {
        let device = x.device();
        let temb = time_embedding(steps, self.time_embedding_dim, &device);
        let c = silu(Tensor::cat(vec![temb, cond], 1));
        let mut h = self.input.forward(x);
        let width = h.dims()[1];
        for b in &self.blocks {
            let film = b.film.forward(c.clone());
            let gamma = film.clone().narrow(1, 0, width);
            let beta = film.narrow(1, width, width);
            let y = layer_norm_no_affine(h.clone(), 1e-5) * gamma.add_scalar(1.0) + beta;
            h = h + b.fc2.forward(silu(b.fc1.forward(y)));
        }
        self.out.forward(layer_norm_no_affine(h, 1e-5))
    }
}

/// What one diffusion training draw uses: steps `k` and noise `ε` per example.
#[derive(Debug, Clone)]
pub struct NoiseDraw {
    /// `k` per example, in `1..=T`.
    pub steps: Vec<usize>,
    /// `ε` `[B × 9]`, row-major.
    pub noise: Vec<f32>,
}

/// Draws `k ~ U{1..T}` and `ε ~ N(0, I)` for `b` examples.
pub fn draw_noise(schedule: &NoiseSchedule, b: usize, rng: &mut ChaCha8Rng) -> NoiseDraw {
    let t = schedule.steps();
    let steps = (0..b).map(|_| rng.random_range(1..=t)).collect();
    let noise = initial_noise(b, rng);
    NoiseDraw { steps, noise }
}

/// The denoising loss: mean over batch and the 9 dimensions of `‖x̂₀(x_k, k, c) − x₀‖²`, with
/// `x0` `[B, 9]` the normalised target poses and `x_k` noised by `draw`.
pub fn diffusion_loss(
    denoiser: &PoseDenoiser,
    schedule: &NoiseSchedule,
    x0: Tensor<2>,
    cond: Tensor<2>,
    draw: &NoiseDraw,
) -> Tensor<1> {
    let [b, d] = x0.dims();
    let device = x0.device();
    let (sa, sb): (Vec<f32>, Vec<f32>) = draw
        .steps
        .iter()
        .map(|&k| {
            let a = schedule.alpha_bar[k];
            (a.sqrt() as f32, (1.0 - a).sqrt() as f32)
        })
        .unzip();
    let sa = Tensor::<2>::from_data(TensorData::new(sa, [b, 1]), &device);
    let sb = Tensor::<2>::from_data(TensorData::new(sb, [b, 1]), &device);
    let eps = Tensor::<2>::from_data(TensorData::new(draw.noise.clone(), [b, d]), &device);
    let xk = x0.clone() * sa + eps * sb;
    let ks: Vec<f64> = draw.steps.iter().map(|&k| k as f64).collect();
    let pred = denoiser.forward(xk, &ks, cond);
    (pred - x0).powi_scalar(2).mean()
}

/// Deterministic DDIM (η = 0): from `x_T = ε` (`[B × 9]` initial noise, row-major) to the
/// normalised clean poses `[B, 9]`, the predicted `x̂_0` clipped to `±x0_clip` at every step.
pub fn ddim_sample(
    denoiser: &PoseDenoiser,
    schedule: &NoiseSchedule,
    sample_steps: usize,
    x0_clip: f64,
    cond: Tensor<2>,
    initial_noise: Vec<f32>,
) -> Tensor<2> {
    let [b, _] = cond.dims();
    let device = cond.device();
    let mut x = Tensor::<2>::from_data(TensorData::new(initial_noise, [b, POSE_DIM]), &device);
    let ks = schedule.ddim_steps(sample_steps);
    let mut x0 = x.clone();
    for (i, &k) in ks.iter().enumerate() {
        let a = schedule.alpha_bar[k];
        let a_prev = ks.get(i + 1).map_or(1.0, |&kp| schedule.alpha_bar[kp]);
        x0 = denoiser
            .forward(x.clone(), &vec![k as f64; b], cond.clone())
            .clamp(-x0_clip, x0_clip);
        // The ε implied by x̂_0 (k >= 1, so ᾱ < 1).
        let eps = (x - x0.clone().mul_scalar(a.sqrt())).div_scalar((1.0 - a).sqrt());
        x = x0.clone().mul_scalar(a_prev.sqrt()) + eps.mul_scalar((1.0 - a_prev).sqrt());
    }
    x0
}

/// `b × 9` standard-normal values from `rng` (the DDIM start).
pub fn initial_noise(b: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    (0..b * POSE_DIM)
        .map(|_| {
            let v: f64 = StandardNormal.sample(rng);
            v as f32
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cosine_schedule_runs_from_data_to_noise_and_ddim_steps_descend() {
        let s = NoiseSchedule::cosine(100);
        assert_eq!(s.alpha_bar.len(), 101);
        assert!((s.alpha_bar[0] - 1.0).abs() < 1e-12);
        assert!(s.alpha_bar[1] > 0.99, "{}", s.alpha_bar[1]);
        assert!(s.alpha_bar[100] < 1e-3, "{}", s.alpha_bar[100]);
        assert!(s.alpha_bar.windows(2).all(|w| w[1] < w[0]));
        let ks = s.ddim_steps(20);
        assert_eq!(ks.len(), 20);
        assert_eq!(ks[0], 100);
        assert!(ks.windows(2).all(|w| w[1] < w[0]) && *ks.last().unwrap() >= 1);
    }
}
