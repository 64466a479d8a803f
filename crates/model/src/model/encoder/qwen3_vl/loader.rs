//! Reads Hugging Face Qwen3-VL safetensors (one `model.safetensors`, or the shards listed in
//! `model.safetensors.index.json`) by their Hugging Face names, checking every shape against
//! the one `config.json` implies, and turns them into burn parameters.
//!
//! Names are those Hugging Face saves for `Qwen3VLForConditionalGeneration`:
//! `model.language_model.*` (text) and `model.visual.*` (vision). The pre-4.52 layout
//! (`model.*` for text, `visual.*` for vision) is accepted too. F32, BF16 and F16 tensors are
//! read and widened to f32; `lm_head.weight` is never read (the port returns hidden states).

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use burn::module::Param;
use burn::nn::{Embedding, EmbeddingConfig, LayerNorm, LayerNormConfig, Linear, LinearConfig};
use burn::prelude::*;
use burn::tensor::TensorData;
use safetensors::{Dtype, SafeTensors};

use super::error::Qwen3VlError;

type Result<T> = std::result::Result<T, Qwen3VlError>;

/// Which part of the model a name belongs to (each has its own prefixes).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// The text decoder: `model.language_model.` (or legacy `model.`).
    Text,
    /// The vision tower: `model.visual.` (or legacy `visual.`).
    Vision,
}

impl Part {
    fn prefixes(self) -> &'static [&'static str] {
        match self {
            Part::Text => &["model.language_model.", "model.", "language_model."],
            Part::Vision => &["model.visual.", "visual."],
        }
    }
}

/// The safetensors files of one checkpoint folder, indexed by tensor name.
#[derive(Debug)]
pub struct WeightFiles {
    dir: PathBuf,
    shards: Vec<(PathBuf, Vec<u8>)>,
    index: HashMap<String, usize>,
}

/// `model.safetensors.index.json`: `weight_map` name -> shard file.
#[derive(serde::Deserialize)]
struct ShardIndex {
    weight_map: HashMap<String, String>,
}

impl WeightFiles {
    /// Opens `dir/model.safetensors`, or every shard named by `dir/model.safetensors.index.json`.
    ///
    /// Errors: [`Qwen3VlError::NoWeights`], [`Qwen3VlError::Io`], [`Qwen3VlError::Json`],
    /// [`Qwen3VlError::BadSafetensors`].
    pub fn open(dir: &Path) -> Result<Self> {
        let single = dir.join("model.safetensors");
        let index_path = dir.join("model.safetensors.index.json");
        let shard_names: Vec<String> = if index_path.is_file() {
            let text = std::fs::read_to_string(&index_path).map_err(|source| Qwen3VlError::Io {
                path: index_path.clone(),
                source,
            })?;
            let index: ShardIndex =
                serde_json::from_str(&text).map_err(|source| Qwen3VlError::Json {
                    path: index_path.clone(),
                    source,
                })?;
            let mut names: Vec<String> = index.weight_map.into_values().collect();
            names.sort();
            names.dedup();
            names
        } else if single.is_file() {
            vec!["model.safetensors".to_string()]
        } else {
            return Err(Qwen3VlError::NoWeights {
                dir: dir.to_path_buf(),
            });
        };
        let mut shards = Vec::with_capacity(shard_names.len());
        let mut index = HashMap::new();
        for name in shard_names {
            let path = dir.join(&name);
            let bytes = std::fs::read(&path).map_err(|source| Qwen3VlError::Io {
                path: path.clone(),
                source,
            })?;
            let (_, metadata) =
                SafeTensors::read_metadata(&bytes).map_err(|e| Qwen3VlError::BadSafetensors {
                    path: path.clone(),
                    reason: e.to_string(),
                })?;
            for tensor_name in metadata.tensors().keys() {
                index.insert(tensor_name.clone(), shards.len());
            }
            shards.push((path, bytes));
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            shards,
            index,
        })
    }

    /// Whether a tensor `name` (relative to `part`) exists under any accepted prefix.
    pub fn contains(&self, part: Part, name: &str) -> bool {
        part.prefixes()
            .iter()
            .any(|p| self.index.contains_key(&format!("{p}{name}")))
    }

    /// The values of tensor `name` (relative to `part`, e.g. `layers.0.mlp.up_proj.weight`),
    /// row-major, widened to f32, after checking its shape is `expected`.
    ///
    /// Errors: [`Qwen3VlError::MissingTensor`] (names the preferred full name),
    /// [`Qwen3VlError::TensorShape`], [`Qwen3VlError::TensorDtype`],
    /// [`Qwen3VlError::BadSafetensors`].
    pub fn read(&self, part: Part, name: &str, expected: &[usize]) -> Result<Vec<f32>> {
        let prefixes = part.prefixes();
        let Some((full, shard)) = prefixes.iter().find_map(|p| {
            let full = format!("{p}{name}");
            self.index.get(&full).map(|&s| (full, s))
        }) else {
            return Err(Qwen3VlError::MissingTensor {
                name: format!("{}{name}", prefixes[0]),
                place: self.place(),
            });
        };
        let (path, bytes) = &self.shards[shard];
        let tensors =
            SafeTensors::deserialize(bytes).map_err(|e| Qwen3VlError::BadSafetensors {
                path: path.clone(),
                reason: e.to_string(),
            })?;
        let view = tensors
            .tensor(&full)
            .map_err(|e| Qwen3VlError::BadSafetensors {
                path: path.clone(),
                reason: e.to_string(),
            })?;
        if view.shape() != expected {
            return Err(Qwen3VlError::TensorShape {
                path: path.clone(),
                name: full,
                found: view.shape().to_vec(),
                expected: expected.to_vec(),
            });
        }
        decode_f32(view.dtype(), view.data()).ok_or_else(|| Qwen3VlError::TensorDtype {
            path: path.clone(),
            name: full,
            dtype: format!("{:?}", view.dtype()),
        })
    }

    fn place(&self) -> PathBuf {
        if self.shards.len() == 1 {
            self.shards[0].0.clone()
        } else {
            self.dir.join("model.safetensors.index.json")
        }
    }

    /// A 1-D tensor `[n]`.
    pub fn vector(&self, part: Part, name: &str, n: usize, device: &Device) -> Result<Tensor<1>> {
        let v = self.read(part, name, &[n])?;
        Ok(Tensor::from_data(TensorData::new(v, [n]), device))
    }

    /// A 2-D tensor `[rows, cols]`, as stored.
    pub fn matrix(
        &self,
        part: Part,
        name: &str,
        shape: [usize; 2],
        device: &Device,
    ) -> Result<Tensor<2>> {
        let v = self.read(part, name, &shape)?;
        Ok(Tensor::from_data(TensorData::new(v, shape), device))
    }

    /// `prefix.weight` `[d_out, d_in]` (PyTorch layout, transposed here to burn's `[d_in, d_out]`)
    /// and, if `bias`, `prefix.bias` `[d_out]`.
    pub fn linear(
        &self,
        part: Part,
        prefix: &str,
        d_in: usize,
        d_out: usize,
        bias: bool,
        device: &Device,
    ) -> Result<Linear> {
        let weight = self
            .matrix(part, &format!("{prefix}.weight"), [d_out, d_in], device)?
            .transpose();
        let mut linear = LinearConfig::new(d_in, d_out).with_bias(bias).init(device);
        linear.weight = Param::from_tensor(weight);
        if bias {
            linear.bias = Some(Param::from_tensor(self.vector(
                part,
                &format!("{prefix}.bias"),
                d_out,
                device,
            )?));
        }
        Ok(linear)
    }

    /// A LayerNorm `prefix.{weight,bias}` `[d]` with epsilon `eps`.
    pub fn layer_norm(
        &self,
        part: Part,
        prefix: &str,
        d: usize,
        eps: f64,
        device: &Device,
    ) -> Result<LayerNorm> {
        let mut ln = LayerNormConfig::new(d).with_epsilon(eps).init(device);
        ln.gamma = Param::from_tensor(self.vector(part, &format!("{prefix}.weight"), d, device)?);
        ln.beta = Some(Param::from_tensor(self.vector(
            part,
            &format!("{prefix}.bias"),
            d,
            device,
        )?));
        Ok(ln)
    }

    /// An embedding table `name` `[n, d]`.
    pub fn embedding(
        &self,
        part: Part,
        name: &str,
        n: usize,
        d: usize,
        device: &Device,
    ) -> Result<Embedding> {
        let mut e = EmbeddingConfig::new(n, d).init(device);
        e.weight = Param::from_tensor(self.matrix(part, name, [n, d], device)?);
        Ok(e)
    }
}

/// Little-endian F32 / BF16 / F16 bytes to f32; `None` for any other dtype.
pub fn decode_f32(dtype: Dtype, bytes: &[u8]) -> Option<Vec<f32>> {
    match dtype {
        Dtype::F32 => Some(
            bytes
                .chunks_exact(4)
                .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                .collect(),
        ),
        // bfloat16 is the upper half of an f32.
        Dtype::BF16 => Some(
            bytes
                .chunks_exact(2)
                .map(|c| f32::from_bits((u16::from_le_bytes([c[0], c[1]]) as u32) << 16))
                .collect(),
        ),
        Dtype::F16 => Some(
            bytes
                .chunks_exact(2)
                .map(|c| f16_to_f32(u16::from_le_bytes([c[0], c[1]])))
                .collect(),
        ),
        _ => None,
    }
}

/// IEEE 754 half precision to f32 (subnormals, infinities and NaN included).
fn f16_to_f32(h: u16) -> f32 {
    let sign = ((h >> 15) as u32) << 31;
    let exp = ((h >> 10) & 0x1f) as u32;
    let mant = (h & 0x3ff) as u32;
    let bits = match (exp, mant) {
        (0, 0) => sign,
        (0, m) => {
            // Subnormal: value = m * 2^-24.
            let v = m as f32 * (1.0 / 16_777_216.0);
            return if sign != 0 { -v } else { v };
        }
        (0x1f, m) => sign | 0x7f80_0000 | (m << 13),
        (e, m) => sign | ((e + 112) << 23) | (m << 13),
    };
    f32::from_bits(bits)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_precision_decodes_exactly() {
        // 1.0, -2.0, 0.5, 65504 (max f16), smallest subnormal 2^-24.
        let f16: [u16; 5] = [0x3c00, 0xc000, 0x3800, 0x7bff, 0x0001];
        let bytes: Vec<u8> = f16.iter().flat_map(|h| h.to_le_bytes()).collect();
        let v = decode_f32(Dtype::F16, &bytes).unwrap();
        assert_eq!(v, vec![1.0, -2.0, 0.5, 65504.0, 2f32.powi(-24)]);
        // bf16 of 1.5 and -3.25 (upper halves of their f32 bits).
        let bf: Vec<u8> = [1.5f32, -3.25]
            .iter()
            .flat_map(|x| ((x.to_bits() >> 16) as u16).to_le_bytes())
            .collect();
        assert_eq!(decode_f32(Dtype::BF16, &bf).unwrap(), vec![1.5, -3.25]);
        assert!(decode_f32(Dtype::I64, &[0; 8]).is_none());
    }
}
