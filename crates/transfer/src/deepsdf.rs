//! Steps 2–3: a DeepSDF auto-decoder per category-size pair (burn, CPU `flex` backend) and
//! its reconstruction check.
//!
//! `f(z_i, x) ≈ sdf_i(x)`: one latent code `z_i` per instance, one MLP shared by the pair,
//! trained jointly on the instances' SDF samples with DeepSDF's clamped L1 loss
//! `|clamp(f, ±δ) − clamp(s, ±δ)|` plus `λ‖z‖²`. Coordinates are normalised per pair
//! (centre of the pair's bounds, scale to the unit ball) so one set of defaults fits small
//! and large categories. After training the weights are copied into [`Decoder`], a plain-Rust
//! evaluator that returns the SDF and its analytic gradient in metres (what contact tracking
//! projects along).

use crate::error::TransferError;
use crate::samples::SdfSamples;
use burn::module::Param;
use burn::nn::{Linear, LinearConfig};
use burn::optim::{AdamConfig, GradientsParams};
use burn::prelude::*;
use burn::tensor::activation::relu;
use burn::tensor::{Int, TensorData};
use odg_core::math::{Point3, Vec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// DeepSDF size and training schedule.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DeepSdfConfig {
    /// Latent code size (default 32).
    pub latent_dim: usize,
    /// Hidden width (default 128).
    pub hidden: usize,
    /// Hidden layers (default 4).
    pub layers: usize,
    /// Adam steps (default 600).
    pub steps: usize,
    /// Samples per step over all instances (default 4096).
    pub batch: usize,
    /// Adam learning rate of weights and codes (default 2e-3, halved at 50 % and 75 %).
    pub learning_rate: f64,
    /// Clamp δ of the L1 loss, in normalised units (default 0.1, DeepSDF's).
    pub clamp: f64,
    /// Latent regulariser λ (default 1e-4).
    pub latent_reg: f64,
    /// Standard deviation of the initial codes (default 0.01).
    pub latent_init_std: f64,
    /// Auto-decoding steps for a new shape (default 300).
    pub decode_steps: usize,
}

impl Default for DeepSdfConfig {
    fn default() -> Self {
        DeepSdfConfig {
            latent_dim: 32,
            hidden: 128,
            layers: 4,
            steps: 600,
            batch: 4096,
            learning_rate: 2e-3,
            clamp: 0.1,
            latent_reg: 1e-4,
            latent_init_std: 0.01,
            decode_steps: 300,
        }
    }
}

impl DeepSdfConfig {
    /// Checks the sizes are usable.
    pub fn try_validate(&self) -> Result<(), TransferError> {
        let bad = |field, value: String, expected| {
            Err(TransferError::BadConfig {
                field,
                value,
                expected,
            })
        };
        if self.latent_dim == 0 || self.hidden == 0 || self.layers == 0 {
            return bad(
                "deepsdf.latent_dim/hidden/layers",
                format!("{}/{}/{}", self.latent_dim, self.hidden, self.layers),
                "all ≥ 1",
            );
        }
        if self.batch == 0 {
            return bad("deepsdf.batch", "0".into(), "≥ 1");
        }
        if !(self.learning_rate > 0.0 && self.clamp > 0.0) {
            return bad(
                "deepsdf.learning_rate/clamp",
                format!("{}/{}", self.learning_rate, self.clamp),
                "both > 0",
            );
        }
        Ok(())
    }
}

#[derive(Module, Debug)]
struct SdfNet {
    hidden: Vec<Linear>,
    out: Linear,
}

impl SdfNet {
    fn new(config: &DeepSdfConfig, device: &Device) -> Self {
        let mut hidden = Vec::new();
        let mut d_in = config.latent_dim + 3;
        for _ in 0..config.layers {
            hidden.push(LinearConfig::new(d_in, config.hidden).init(device));
            d_in = config.hidden;
        }
        SdfNet {
            hidden,
            out: LinearConfig::new(d_in, 1).init(device),
        }
    }

    fn forward(&self, input: Tensor<2>) -> Tensor<2> {
        let mut h = input;
        for l in &self.hidden {
            h = relu(l.forward(h));
        }
        self.out.forward(h)
    }
}

#[derive(Module, Debug)]
struct AutoDecoder {
    net: SdfNet,
    codes: Param<Tensor<2>>,
}

#[derive(Module, Debug)]
struct LatentOnly {
    code: Param<Tensor<2>>,
}

/// Normalisation of a pair's coordinates: `x_n = (x − centre) · scale`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Normalisation {
    /// Centre of the pair's bounds, metres.
    pub centre_m: [f64; 3],
    /// Scale, 1/metres.
    pub scale_per_m: f64,
}

impl Normalisation {
    /// From the union of the instances' bounds: the centre and `1 / (1.1 · half-diagonal)`.
    pub fn from_bounds(lo: &Point3, hi: &Point3) -> Self {
        let c = nalgebra::center(lo, hi);
        let r = 0.5 * (hi - lo).norm();
        Normalisation {
            centre_m: [c.x, c.y, c.z],
            scale_per_m: 1.0 / (1.1 * r.max(1e-6)),
        }
    }

    fn apply(&self, p: &Point3) -> [f32; 3] {
        [
            ((p.x - self.centre_m[0]) * self.scale_per_m) as f32,
            ((p.y - self.centre_m[1]) * self.scale_per_m) as f32,
            ((p.z - self.centre_m[2]) * self.scale_per_m) as f32,
        ]
    }
}

/// A dense layer, `y = x W + b`, `W` row-major `[d_in][d_out]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Dense {
    pub(crate) d_in: usize,
    pub(crate) d_out: usize,
    pub(crate) weight: Vec<f32>,
    pub(crate) bias: Vec<f32>,
}

/// A trained pair decoder: the MLP weights, the instances' codes and the normalisation.
/// Evaluation is plain Rust (f32 weights), deterministic and thread-safe.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Decoder {
    /// Latent size.
    pub latent_dim: usize,
    /// Coordinate normalisation.
    pub normalisation: Normalisation,
    /// Instance ids, in code order.
    pub instance_ids: Vec<String>,
    /// One code per instance.
    pub codes: Vec<Vec<f32>>,
    pub(crate) layers: Vec<Dense>,
    /// Final training loss (clamped L1, normalised units).
    pub final_loss: f64,
}

/// SDF and gradient of a decoded shape at one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DecodedSample {
    /// Signed distance, metres.
    pub signed_distance_m: f64,
    /// ∂sdf/∂x (dimensionless; unit length for a true SDF).
    pub gradient: Vec3,
}

fn tensor_to_vec(t: Tensor<2>) -> Vec<f32> {
    t.into_data()
        .convert::<f32>()
        .try_to_vec::<f32>()
        .expect("f32 tensor data")
}

fn dense_from(l: &Linear) -> Dense {
    let w = l.weight.val();
    let [d_in, d_out] = w.dims();
    let bias = match &l.bias {
        Some(b) => b
            .val()
            .into_data()
            .convert::<f32>()
            .try_to_vec::<f32>()
            .expect("f32 bias"),
        None => vec![0.0; d_out],
    };
    Dense {
        d_in,
        d_out,
        weight: tensor_to_vec(w),
        bias,
    }
}

fn batch_tensors(
    codes_idx: &[i64],
    xyz: &[f32],
    sdf: &[f32],
    device: &Device,
) -> (Tensor<1, Int>, Tensor<2>, Tensor<2>) {
    let n = codes_idx.len();
    (
        Tensor::<1, Int>::from_data(TensorData::new(codes_idx.to_vec(), [n]), device),
        Tensor::<2>::from_data(TensorData::new(xyz.to_vec(), [n, 3]), device),
        Tensor::<2>::from_data(TensorData::new(sdf.to_vec(), [n, 1]), device),
    )
}

fn clamped_l1(pred: Tensor<2>, target: Tensor<2>, clamp: f64) -> Tensor<1> {
    let c = clamp as f32;
    (pred.clamp(-c, c) - target.clamp(-c, c)).abs().mean()
}

fn scalar(t: &Tensor<1>) -> f64 {
    t.clone().into_scalar::<f32>() as f64
}

/// Trains a pair's auto-decoder on `instances` (`(id, samples)`), deterministic in `seed`.
pub fn train_pair(
    instances: &[(String, SdfSamples)],
    normalisation: Normalisation,
    config: &DeepSdfConfig,
    seed: u64,
) -> Result<Decoder, TransferError> {
    config.try_validate()?;
    if instances.is_empty() || instances.iter().any(|(_, s)| s.points.is_empty()) {
        return Err(TransferError::DeepSdf {
            what: "training".into(),
            reason: "every instance needs at least one SDF sample".into(),
        });
    }
    let device = Device::flex().autodiff();
    device.seed(seed);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // Flattened samples: instance index, normalised xyz, normalised sdf.
    let mut all_idx = Vec::new();
    let mut all_xyz = Vec::new();
    let mut all_sdf = Vec::new();
    for (i, (_, s)) in instances.iter().enumerate() {
        for (p, d) in s.points.iter().zip(&s.signed_distance_m) {
            all_idx.push(i as i64);
            all_xyz.extend_from_slice(&normalisation.apply(p));
            all_sdf.push((d * normalisation.scale_per_m) as f32);
        }
    }
    let total = all_idx.len();
    let n_codes = instances.len();
    let init: Vec<f32> = (0..n_codes * config.latent_dim)
        .map(|_| {
            let g: f64 = rand_distr::Distribution::sample(&rand_distr::StandardNormal, &mut rng);
            (g * config.latent_init_std) as f32
        })
        .collect();
    let mut model = AutoDecoder {
        net: SdfNet::new(config, &device),
        codes: Param::from_tensor(Tensor::<2>::from_data(
            TensorData::new(init, [n_codes, config.latent_dim]),
            &device,
        )),
    };
    let mut optimizer = AdamConfig::new().init();
    let batch = config.batch.min(total);
    let mut last = f64::NAN;
    let (mut idx, mut xyz, mut sdf) = (
        Vec::with_capacity(batch),
        Vec::with_capacity(3 * batch),
        Vec::with_capacity(batch),
    );
    for step in 0..config.steps {
        idx.clear();
        xyz.clear();
        sdf.clear();
        for _ in 0..batch {
            let k = rng.random_range(0..total);
            idx.push(all_idx[k]);
            xyz.extend_from_slice(&all_xyz[3 * k..3 * k + 3]);
            sdf.push(all_sdf[k]);
        }
        let (ti, tx, ts) = batch_tensors(&idx, &xyz, &sdf, &device);
        let z = model.codes.val().select(0, ti);
        let pred = model.net.forward(Tensor::cat(vec![z.clone(), tx], 1));
        let data = clamped_l1(pred, ts, config.clamp);
        let reg = z
            .powf_scalar(2.0)
            .sum_dim(1)
            .mean()
            .mul_scalar(config.latent_reg);
        let loss = data.clone() + reg;
        last = scalar(&data);
        if !last.is_finite() {
            return Err(TransferError::DeepSdf {
                what: "training".into(),
                reason: format!("loss became {last} at step {step}"),
            });
        }
        let grads = GradientsParams::from_grads(loss.backward(), &model);
        let lr = lr_at(config, step, config.steps);
        model = optimizer.step(lr, model, grads);
    }
    let codes = tensor_to_vec(model.codes.val());
    Ok(Decoder {
        latent_dim: config.latent_dim,
        normalisation,
        instance_ids: instances.iter().map(|(id, _)| id.clone()).collect(),
        codes: codes
            .chunks(config.latent_dim)
            .map(|c| c.to_vec())
            .collect(),
        layers: model
            .net
            .hidden
            .iter()
            .chain(std::iter::once(&model.net.out))
            .map(dense_from)
            .collect(),
        final_loss: last,
    })
}

fn lr_at(config: &DeepSdfConfig, step: usize, steps: usize) -> f64 {
    let f = step as f64 / steps.max(1) as f64;
    config.learning_rate
        * if f < 0.5 {
            1.0
        } else if f < 0.75 {
            0.5
        } else {
            0.25
        }
}

impl Decoder {
    /// The code of instance `id`.
    pub fn code(&self, id: &str) -> Option<&[f32]> {
        self.instance_ids
            .iter()
            .position(|i| i == id)
            .map(|k| self.codes[k].as_slice())
    }

    /// SDF (metres) and its gradient of the shape with code `code` at `p_m` (object frame).
    pub fn evaluate(&self, code: &[f32], p_m: &Point3) -> DecodedSample {
        assert_eq!(
            code.len(),
            self.latent_dim,
            "a code has latent_dim = {} numbers",
            self.latent_dim
        );
        let x = self.normalisation.apply(p_m);
        let mut h: Vec<f32> = code.iter().copied().chain(x).collect();
        // Keep each layer's ReLU mask for the backward pass.
        let mut masks: Vec<Vec<bool>> = Vec::with_capacity(self.layers.len());
        let last = self.layers.len() - 1;
        for (li, l) in self.layers.iter().enumerate() {
            let mut y = l.bias.clone();
            for i in 0..l.d_in {
                let hi = h[i];
                if hi == 0.0 {
                    continue;
                }
                let row = &l.weight[i * l.d_out..(i + 1) * l.d_out];
                for (yo, w) in y.iter_mut().zip(row) {
                    *yo += hi * w;
                }
            }
            if li < last {
                let m: Vec<bool> = y.iter().map(|v| *v > 0.0).collect();
                for (v, on) in y.iter_mut().zip(&m) {
                    if !on {
                        *v = 0.0;
                    }
                }
                masks.push(m);
            }
            h = y;
        }
        let sdf_n = h[0] as f64;
        // Backward: g = ∂out/∂h, through the layers down to the xyz inputs.
        let mut g: Vec<f32> = vec![1.0];
        for li in (0..self.layers.len()).rev() {
            let l = &self.layers[li];
            if li < last {
                for (gv, on) in g.iter_mut().zip(&masks[li]) {
                    if !on {
                        *gv = 0.0;
                    }
                }
            }
            let mut gi = vec![0.0f32; l.d_in];
            for i in 0..l.d_in {
                let row = &l.weight[i * l.d_out..(i + 1) * l.d_out];
                gi[i] = row.iter().zip(&g).map(|(w, gv)| w * gv).sum();
            }
            g = gi;
        }
        let n = self.latent_dim;
        DecodedSample {
            signed_distance_m: sdf_n / self.normalisation.scale_per_m,
            gradient: Vec3::new(g[n] as f64, g[n + 1] as f64, g[n + 2] as f64),
        }
    }

    /// Finds a code for a new shape from its SDF samples with the decoder frozen (DeepSDF's
    /// auto-decoding), starting from the mean of the trained codes. Deterministic in `seed`.
    pub fn auto_decode(
        &self,
        samples: &SdfSamples,
        config: &DeepSdfConfig,
        seed: u64,
    ) -> Result<(Vec<f32>, f64), TransferError> {
        if samples.points.is_empty() {
            return Err(TransferError::DeepSdf {
                what: "auto-decoding".into(),
                reason: "no SDF samples".into(),
            });
        }
        let device = Device::flex().autodiff();
        device.seed(seed);
        let net = self.to_net(config, &device);
        let mut mean = vec![0.0f32; self.latent_dim];
        for c in &self.codes {
            for (m, v) in mean.iter_mut().zip(c) {
                *m += v / self.codes.len() as f32;
            }
        }
        let mut latent = LatentOnly {
            code: Param::from_tensor(Tensor::<2>::from_data(
                TensorData::new(mean, [1, self.latent_dim]),
                &device,
            )),
        };
        let mut optimizer = AdamConfig::new().init();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let total = samples.points.len();
        let batch = config.batch.min(total);
        let mut last = f64::NAN;
        for step in 0..config.decode_steps {
            let mut xyz = Vec::with_capacity(3 * batch);
            let mut sdf = Vec::with_capacity(batch);
            for _ in 0..batch {
                let k = rng.random_range(0..total);
                xyz.extend_from_slice(&self.normalisation.apply(&samples.points[k]));
                sdf.push((samples.signed_distance_m[k] * self.normalisation.scale_per_m) as f32);
            }
            let (ti, tx, ts) = batch_tensors(&vec![0i64; batch], &xyz, &sdf, &device);
            let z = latent.code.val().select(0, ti);
            let pred = net.forward(Tensor::cat(vec![z.clone(), tx], 1));
            let data = clamped_l1(pred, ts, config.clamp);
            let loss = data.clone()
                + z.powf_scalar(2.0)
                    .sum_dim(1)
                    .mean()
                    .mul_scalar(config.latent_reg);
            last = scalar(&data);
            let grads = GradientsParams::from_grads(loss.backward(), &latent);
            latent = optimizer.step(lr_at(config, step, config.decode_steps), latent, grads);
        }
        Ok((tensor_to_vec(latent.code.val()), last))
    }

    fn to_net(&self, config: &DeepSdfConfig, device: &Device) -> SdfNet {
        let mut net = SdfNet::new(
            &DeepSdfConfig {
                latent_dim: self.latent_dim,
                hidden: self.layers[0].d_out,
                layers: self.layers.len() - 1,
                ..*config
            },
            device,
        );
        let load = |l: &mut Linear, d: &Dense| {
            l.weight = Param::from_tensor(Tensor::<2>::from_data(
                TensorData::new(d.weight.clone(), [d.d_in, d.d_out]),
                device,
            ))
            .set_require_grad(false);
            l.bias = Some(
                Param::from_tensor(Tensor::<1>::from_data(
                    TensorData::new(d.bias.clone(), [d.d_out]),
                    device,
                ))
                .set_require_grad(false),
            );
        };
        let n = self.layers.len();
        for (l, d) in net.hidden.iter_mut().zip(&self.layers[..n - 1]) {
            load(l, d);
        }
        load(&mut net.out, &self.layers[n - 1]);
        net
    }

    /// Reconstructs the surface of the shape with `code` as a mesh (marching tetrahedra of the
    /// decoder on a grid of `cell_m` over `bounds` padded by two cells).
    pub fn reconstruct(
        &self,
        code: &[f32],
        bounds: (Point3, Point3),
        cell_m: f64,
    ) -> Result<odg_core::Mesh, TransferError> {
        let (lo, hi) = bounds;
        let origin = lo - Vec3::repeat(2.0 * cell_m);
        let n: [usize; 3] = std::array::from_fn(|k| ((hi[k] - lo[k]) / cell_m).ceil() as usize + 5);
        use rayon::prelude::*;
        let values: Vec<f64> = (0..n[0] * n[1] * n[2])
            .into_par_iter()
            .map(|idx| {
                let i = idx % n[0];
                let j = (idx / n[0]) % n[1];
                let k = idx / (n[0] * n[1]);
                let v = self
                    .evaluate(
                        code,
                        &(origin + Vec3::new(i as f64, j as f64, k as f64) * cell_m),
                    )
                    .signed_distance_m;
                let boundary =
                    i == 0 || j == 0 || k == 0 || i + 1 == n[0] || j + 1 == n[1] || k + 1 == n[2];
                // The grid's faces must be outside for a closed surface.
                if boundary { v.max(cell_m) } else { v }
            })
            .collect();
        odg_objects::mesher::extract_surface_from_grid(&values, n, origin, cell_m).map_err(|e| {
            TransferError::DeepSdf {
                what: "reconstruction".into(),
                reason: e.to_string(),
            }
        })
    }
}

/// Symmetric Chamfer distance between two point sets: the mean of the two directed mean
/// nearest-neighbour distances, metres.
pub fn chamfer_distance_m(a: &[Point3], b: &[Point3]) -> f64 {
    use rayon::prelude::*;
    let directed = |from: &[Point3], to: &[Point3]| -> f64 {
        let s: f64 = from
            .par_iter()
            .map(|p| {
                to.iter()
                    .map(|q| (p - q).norm_squared())
                    .fold(f64::INFINITY, f64::min)
                    .sqrt()
            })
            .sum();
        s / from.len().max(1) as f64
    };
    0.5 * (directed(a, b) + directed(b, a))
}
