//! all-MiniLM-L6-v2 (a 6-layer, 384-wide BERT) ported to burn, loaded from the Hugging Face
//! safetensors that `bash scripts/setup` installs into `.deps/minilm`. Frozen in this model:
//! it turns an instruction into token states `[B, T, 384]` (and, for the parity test, the
//! sentence-transformers embedding: attention-masked mean pooling + L2 normalisation).
//!
//! # Weight-name mapping (Hugging Face → this module)
//!
//! | Hugging Face                           | burn                                      |
//! |----------------------------------------|-------------------------------------------|
//! | `embeddings.{word,position,token_type}_embeddings.weight` | same                   |
//! | `*.LayerNorm.{weight,bias}`            | `*.layer_norm.{gamma,beta}`               |
//! | `encoder.layer.{i}.attention.self.{query,key,value}` | `….attention.self_attention.…` |
//! | `*.dense.weight` `[out, in]`           | `*.dense.weight` `[in, out]` (transposed) |
//! | `embeddings.position_ids`              | unused (positions are `0..T`)             |
//! | `pooler.dense.{weight,bias}`           | unused (sentence-transformers mean-pools) |
//!
//! Renames are regexes on the store; the transposes and `weight/bias → gamma/beta` come from
//! burn-store's `PyTorchToBurnAdapter`.

use std::path::Path;

use burn::module::Param;
use burn::nn::{Embedding, EmbeddingConfig, LayerNorm, LayerNormConfig, Linear, LinearConfig};
use burn::prelude::*;
use burn::store::{ModuleSnapshot, PyTorchToBurnAdapter, SafetensorsStore};
use burn::tensor::activation::{gelu, softmax};
use burn::tensor::{Int, TensorData};

use crate::error::{ModelError, Result};
use crate::model::attention::padding_bias;

/// BERT settings (those of all-MiniLM-L6-v2 by default).
#[derive(Debug, Clone, PartialEq)]
pub struct MiniLmConfig {
    /// Vocabulary size.
    pub vocab_size: usize,
    /// Hidden size.
    pub hidden_size: usize,
    /// Layers.
    pub num_layers: usize,
    /// Heads.
    pub num_heads: usize,
    /// MLP size.
    pub intermediate_size: usize,
    /// Position embeddings (longest input).
    pub max_positions: usize,
    /// LayerNorm epsilon.
    pub layer_norm_eps: f64,
}

impl Default for MiniLmConfig {
    fn default() -> Self {
        Self {
            vocab_size: 30_522,
            hidden_size: 384,
            num_layers: 6,
            num_heads: 12,
            intermediate_size: 1536,
            max_positions: 512,
            layer_norm_eps: 1e-12,
        }
    }
}

/// Token, position and segment embeddings, summed and normalised.
#[derive(Module, Debug)]
pub struct BertEmbeddings {
    word_embeddings: Embedding,
    position_embeddings: Embedding,
    token_type_embeddings: Embedding,
    layer_norm: LayerNorm,
}

/// Query/key/value projections.
#[derive(Module, Debug)]
pub struct BertSelfAttention {
    query: Linear,
    key: Linear,
    value: Linear,
}

/// Dense + residual LayerNorm.
#[derive(Module, Debug)]
pub struct BertOutput {
    dense: Linear,
    layer_norm: LayerNorm,
}

/// Self-attention with its output block.
#[derive(Module, Debug)]
pub struct BertAttention {
    self_attention: BertSelfAttention,
    output: BertOutput,
}

/// The MLP's first half.
#[derive(Module, Debug)]
pub struct BertIntermediate {
    dense: Linear,
}

/// One encoder layer.
#[derive(Module, Debug)]
pub struct BertLayer {
    attention: BertAttention,
    intermediate: BertIntermediate,
    output: BertOutput,
}

/// The layer stack.
#[derive(Module, Debug)]
pub struct BertEncoder {
    layer: Vec<BertLayer>,
}

/// The MiniLM (BERT) model.
#[derive(Module, Debug)]
pub struct MiniLm {
    embeddings: BertEmbeddings,
    encoder: BertEncoder,
    num_heads: usize,
}

impl MiniLmConfig {
    /// Builds randomly initialised weights (use [`MiniLm::load`] for the pretrained ones).
    pub fn init(&self, device: &Device) -> MiniLm {
        let h = self.hidden_size;
        let ln = || {
            LayerNormConfig::new(h)
                .with_epsilon(self.layer_norm_eps)
                .init(device)
        };
        let output = |d_in: usize| BertOutput {
            dense: LinearConfig::new(d_in, h).init(device),
            layer_norm: ln(),
        };
        MiniLm {
            embeddings: BertEmbeddings {
                word_embeddings: EmbeddingConfig::new(self.vocab_size, h).init(device),
                position_embeddings: EmbeddingConfig::new(self.max_positions, h).init(device),
                token_type_embeddings: EmbeddingConfig::new(2, h).init(device),
                layer_norm: ln(),
            },
            encoder: BertEncoder {
                layer: (0..self.num_layers)
                    .map(|_| BertLayer {
                        attention: BertAttention {
                            self_attention: BertSelfAttention {
                                query: LinearConfig::new(h, h).init(device),
                                key: LinearConfig::new(h, h).init(device),
                                value: LinearConfig::new(h, h).init(device),
                            },
                            output: output(h),
                        },
                        intermediate: BertIntermediate {
                            dense: LinearConfig::new(h, self.intermediate_size).init(device),
                        },
                        output: output(self.intermediate_size),
                    })
                    .collect(),
            },
            num_heads: self.num_heads,
        }
    }
}

/// Seeded BERT initialisation (Hugging Face `BertPreTrainedModel._init_weights` with
/// `initializer_range` 0.02): matrices and embeddings `N(0, 0.02)`, biases 0, LayerNorm 1/0.
/// A local ChaCha8 generator, not burn's global RNG, so the weights depend on the seed only.
struct SeededInit<'d> {
    rng: rand_chacha::ChaCha8Rng,
    device: &'d Device,
}

impl SeededInit<'_> {
    const STD: f32 = 0.02;

    fn normal(&mut self, shape: [usize; 2]) -> Param<Tensor<2>> {
        use rand::Rng;
        let normal = rand_distr::Normal::new(0.0f32, Self::STD).expect("positive std");
        let values: Vec<f32> = (0..shape[0] * shape[1])
            .map(|_| self.rng.sample(normal))
            .collect();
        Param::from_tensor(Tensor::from_data(
            TensorData::new(values, shape),
            self.device,
        ))
    }

    /// A `d_in → d_out` linear layer (burn stores the weight `[d_in, d_out]`).
    fn linear(&mut self, d_in: usize, d_out: usize) -> Linear {
        Linear {
            weight: self.normal([d_in, d_out]),
            bias: Some(Param::from_tensor(Tensor::zeros([d_out], self.device))),
        }
    }

    fn embedding(&mut self, n: usize, d: usize) -> Embedding {
        Embedding {
            weight: self.normal([n, d]),
        }
    }
}

impl MiniLmConfig {
    /// Builds the architecture with seeded random weights (see [`SeededInit`]): the same
    /// `seed` gives the same weights, independent of burn's global RNG and of the device.
    pub fn init_seeded(&self, seed: u64, device: &Device) -> MiniLm {
        use rand::SeedableRng;
        let mut init = SeededInit {
            rng: rand_chacha::ChaCha8Rng::seed_from_u64(seed),
            device,
        };
        let h = self.hidden_size;
        let ln = || {
            LayerNormConfig::new(h)
                .with_epsilon(self.layer_norm_eps)
                .init(device)
        };
        let embeddings = BertEmbeddings {
            word_embeddings: init.embedding(self.vocab_size, h),
            position_embeddings: init.embedding(self.max_positions, h),
            token_type_embeddings: init.embedding(2, h),
            layer_norm: ln(),
        };
        let layer = (0..self.num_layers)
            .map(|_| BertLayer {
                attention: BertAttention {
                    self_attention: BertSelfAttention {
                        query: init.linear(h, h),
                        key: init.linear(h, h),
                        value: init.linear(h, h),
                    },
                    output: BertOutput {
                        dense: init.linear(h, h),
                        layer_norm: ln(),
                    },
                },
                intermediate: BertIntermediate {
                    dense: init.linear(h, self.intermediate_size),
                },
                output: BertOutput {
                    dense: init.linear(self.intermediate_size, h),
                    layer_norm: ln(),
                },
            })
            .collect();
        MiniLm {
            embeddings,
            encoder: BertEncoder { layer },
            num_heads: self.num_heads,
        }
    }
}

impl MiniLm {
    /// all-MiniLM-L6-v2's architecture with seeded random weights
    /// ([`MiniLmConfig::init_seeded`]), frozen like [`MiniLm::load`]'s: the text encoder of
    /// the "without the pretrained text encoder" ablation.
    pub fn random(seed: u64, device: &Device) -> Self {
        MiniLmConfig::default().init_seeded(seed, device).no_grad()
    }

    /// Loads all-MiniLM-L6-v2 from `dir/model.safetensors`, frozen (no gradients).
    ///
    /// Errors: [`ModelError::Weights`] if the file is missing (run `bash scripts/setup`), or a
    /// weight is missing, misshapen or left over.
    pub fn load(dir: &Path, device: &Device) -> Result<Self> {
        let path = dir.join("model.safetensors");
        if !path.is_file() {
            return Err(ModelError::Weights {
                path: path.clone(),
                reason: odg_core::paths::missing_deps_hint("all-MiniLM-L6-v2 weights", &path),
            });
        }
        let mut model = MiniLmConfig::default().init(device);
        let mut store = SafetensorsStore::from_file(&path)
            .with_from_adapter(PyTorchToBurnAdapter)
            .with_key_remapping(r"\.LayerNorm\.", ".layer_norm.")
            .with_key_remapping(r"attention\.self\.", "attention.self_attention.")
            .allow_partial(true);
        let result = model
            .load_from(&mut store)
            .map_err(|e| ModelError::Weights {
                path: path.clone(),
                reason: format!("cannot read: {e}"),
            })?;
        // The pooler (a dense layer on [CLS]) is not part of the sentence-transformers model.
        let unexpected_unused: Vec<&String> = result
            .unused
            .iter()
            .filter(|k| !k.contains("position_ids") && !k.starts_with("pooler."))
            .collect();
        if !result.missing.is_empty() || !result.errors.is_empty() || !unexpected_unused.is_empty()
        {
            return Err(ModelError::Weights {
                path,
                reason: format!(
                    "name mapping mismatch: missing {:?}, unused {:?}, errors {:?}",
                    result.missing.iter().map(|(p, _)| p).collect::<Vec<_>>(),
                    unexpected_unused,
                    result.errors
                ),
            });
        }
        Ok(model.no_grad())
    }

    /// Token states `[B, T, 384]` of `token_ids` `[B, T]` with validity `valid` `[B, T]`
    /// (1 = token, 0 = padding).
    pub fn forward(&self, token_ids: Tensor<2, Int>, valid: Tensor<2>) -> Tensor<3> {
        let [b, t] = token_ids.dims();
        let device = token_ids.device();
        let positions = Tensor::<1, Int>::arange(0..t as i64, &device)
            .reshape([1, t])
            .expand([b, t]);
        let types = Tensor::<2, Int>::zeros([b, t], &device);
        let e = &self.embeddings;
        let x = e.word_embeddings.forward(token_ids)
            + e.position_embeddings.forward(positions)
            + e.token_type_embeddings.forward(types);
        let mut x = e.layer_norm.forward(x);
        let bias = padding_bias(valid);
        for layer in &self.encoder.layer {
            x = layer.forward(x, bias.clone(), self.num_heads);
        }
        x
    }

    /// The sentence-transformers embedding `[B, 384]`: masked mean of the token states, L2-normalised.
    pub fn sentence_embedding(&self, token_ids: Tensor<2, Int>, valid: Tensor<2>) -> Tensor<2> {
        let states = self.forward(token_ids, valid.clone());
        let [b, t, h] = states.dims();
        let mask = valid.reshape([b, t, 1]);
        let summed = (states * mask.clone()).sum_dim(1).reshape([b, h]);
        let counts = mask.sum_dim(1).reshape([b, 1]).clamp_min(1e-9);
        let mean = summed / counts;
        let norm = mean
            .clone()
            .powi_scalar(2)
            .sum_dim(1)
            .sqrt()
            .clamp_min(1e-12);
        mean / norm
    }
}

impl BertLayer {
    fn forward(&self, x: Tensor<3>, bias: Tensor<4>, num_heads: usize) -> Tensor<3> {
        let [b, t, h] = x.dims();
        let dh = h / num_heads;
        let split = |y: Tensor<3>| y.reshape([b, t, num_heads, dh]).swap_dims(1, 2);
        let sa = &self.attention.self_attention;
        let q = split(sa.query.forward(x.clone()));
        let k = split(sa.key.forward(x.clone()));
        let v = split(sa.value.forward(x.clone()));
        let w = softmax(
            q.matmul(k.swap_dims(2, 3)).div_scalar((dh as f64).sqrt()) + bias,
            3,
        );
        let ctx = w.matmul(v).swap_dims(1, 2).reshape([b, t, h]);
        let out = &self.attention.output;
        let x = out.layer_norm.forward(out.dense.forward(ctx) + x);
        let inter = gelu(self.intermediate.dense.forward(x.clone()));
        self.output
            .layer_norm
            .forward(self.output.dense.forward(inter) + x)
    }
}
