//! The Qwen3-VL vision tower: Conv3d patch embedding (a linear map of each flattened
//! `C x T x P x P` patch), learned positions resampled to each image's grid, pre-LayerNorm
//! blocks with 2-D RoPE attention inside each image, the final patch merger and the DeepStack
//! mergers on the listed blocks.
//!
//! Input `pixel_values` `[N, C * T * P * P]` is the Hugging Face processor's output: patches of
//! all images concatenated, each image merge-window-major (see
//! [`super::rope::vision_patch_coords`]); `image_grid_thw` gives each image's `[t, h, w]` in
//! patches. Output: merged image tokens `[N / merge², d_text]` and one `[N / merge², d_text]`
//! per DeepStack merger.

use burn::nn::{Embedding, LayerNorm, Linear};
use burn::prelude::*;
use burn::tensor::activation::{gelu, gelu_approximate, softmax};

use super::config::VisionArch;
use super::error::Qwen3VlError;
use super::loader::{Part, WeightFiles};
use super::merger::PatchMerger;
use super::rope::{apply_rotary, position_interpolation, vision_cos_sin, vision_patch_coords};

/// One vision block: `x + attn(norm1(x))`, then `x + mlp(norm2(x))`.
#[derive(Module, Debug)]
pub struct VisionBlock {
    norm1: LayerNorm,
    norm2: LayerNorm,
    qkv: Linear,
    proj: Linear,
    linear_fc1: Linear,
    linear_fc2: Linear,
}

/// The vision tower.
#[derive(Module, Debug)]
pub struct VisionModel {
    /// Patch projection `[C*T*P*P, d_v]` (the Conv3d kernel, flattened).
    patch_embed: Linear,
    /// Learned positions `[side², d_v]`.
    pos_embed: Embedding,
    blocks: Vec<VisionBlock>,
    merger: PatchMerger,
    deepstack_mergers: Vec<PatchMerger>,
    deepstack_visual_indexes: Vec<usize>,
    num_heads: usize,
    gelu_tanh: bool,
    patch_len: usize,
    merge: usize,
    side: usize,
    rope_theta: f64,
}

/// What the vision tower gives the text model.
#[derive(Debug, Clone)]
pub struct VisionOutput {
    /// Merged image tokens `[N / merge², d_text]`, all images in order.
    pub image_embeds: Tensor<2>,
    /// One `[N / merge², d_text]` per DeepStack merger, added after text layers `0, 1, …`.
    pub deepstack_embeds: Vec<Tensor<2>>,
}

impl VisionModel {
    /// Loads the vision tower (`model.visual.*`) described by `arch`.
    pub fn load(
        files: &WeightFiles,
        arch: &VisionArch,
        device: &Device,
    ) -> Result<Self, Qwen3VlError> {
        let d = arch.hidden_size;
        let (c, t, p) = (arch.in_channels, arch.temporal_patch_size, arch.patch_size);
        let patch_len = c * t * p * p;
        // Conv3d weight [d, C, T, P, P] with stride = kernel: a linear map of the flat patch.
        let kernel = files.read(Part::Vision, "patch_embed.proj.weight", &[d, c, t, p, p])?;
        let mut patch_embed = burn::nn::LinearConfig::new(patch_len, d).init(device);
        patch_embed.weight = burn::module::Param::from_tensor(
            Tensor::<2>::from_data(
                burn::tensor::TensorData::new(kernel, [d, patch_len]),
                device,
            )
            .transpose(),
        );
        patch_embed.bias = Some(burn::module::Param::from_tensor(files.vector(
            Part::Vision,
            "patch_embed.proj.bias",
            d,
            device,
        )?));
        let side = (arch.num_position_embeddings as f64).sqrt().round() as usize;
        let blocks = (0..arch.depth)
            .map(|i| {
                let b = format!("blocks.{i}");
                Ok(VisionBlock {
                    norm1: files.layer_norm(
                        Part::Vision,
                        &format!("{b}.norm1"),
                        d,
                        1e-6,
                        device,
                    )?,
                    norm2: files.layer_norm(
                        Part::Vision,
                        &format!("{b}.norm2"),
                        d,
                        1e-6,
                        device,
                    )?,
                    qkv: files.linear(
                        Part::Vision,
                        &format!("{b}.attn.qkv"),
                        d,
                        3 * d,
                        true,
                        device,
                    )?,
                    proj: files.linear(
                        Part::Vision,
                        &format!("{b}.attn.proj"),
                        d,
                        d,
                        true,
                        device,
                    )?,
                    linear_fc1: files.linear(
                        Part::Vision,
                        &format!("{b}.mlp.linear_fc1"),
                        d,
                        arch.intermediate_size,
                        true,
                        device,
                    )?,
                    linear_fc2: files.linear(
                        Part::Vision,
                        &format!("{b}.mlp.linear_fc2"),
                        arch.intermediate_size,
                        d,
                        true,
                        device,
                    )?,
                })
            })
            .collect::<Result<Vec<_>, Qwen3VlError>>()?;
        let deepstack_mergers = (0..arch.deepstack_visual_indexes.len())
            .map(|k| {
                PatchMerger::load(
                    files,
                    &format!("deepstack_merger_list.{k}"),
                    arch,
                    true,
                    device,
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            patch_embed,
            pos_embed: files.embedding(Part::Vision, "pos_embed.weight", side * side, d, device)?,
            blocks,
            merger: PatchMerger::load(files, "merger", arch, false, device)?,
            deepstack_mergers,
            deepstack_visual_indexes: arch.deepstack_visual_indexes.clone(),
            num_heads: arch.num_heads,
            gelu_tanh: arch.gelu_tanh,
            patch_len,
            merge: arch.spatial_merge_size,
            side,
            rope_theta: arch.rope_theta,
        })
    }

    /// Length of one flattened patch, `C * T * P * P`.
    pub fn patch_len(&self) -> usize {
        self.patch_len
    }

    /// Side of the merge window.
    pub fn merge(&self) -> usize {
        self.merge
    }

    /// Runs the tower on `pixel_values` `[N, C*T*P*P]` with per-image grids `[t, h, w]`.
    ///
    /// Errors: [`Qwen3VlError::BadInput`] if a grid is empty or not a multiple of the merge
    /// window, or `N` or the patch length disagree with the grids and the config.
    pub fn forward(
        &self,
        pixel_values: Tensor<2>,
        image_grid_thw: &[[usize; 3]],
    ) -> Result<VisionOutput, Qwen3VlError> {
        let [n, len] = pixel_values.dims();
        let bad = |name: &str, reason: String| Qwen3VlError::BadInput {
            name: name.into(),
            reason,
        };
        for (i, &[t, h, w]) in image_grid_thw.iter().enumerate() {
            if t == 0 || h == 0 || w == 0 || h % self.merge != 0 || w % self.merge != 0 {
                return Err(bad(
                    "image_grid_thw",
                    format!(
                        "image {i} has grid [{t}, {h}, {w}]: expected t >= 1 and h, w positive multiples of {}",
                        self.merge
                    ),
                ));
            }
        }
        let total: usize = image_grid_thw.iter().map(|g| g[0] * g[1] * g[2]).sum();
        if n != total || len != self.patch_len || n == 0 {
            return Err(bad(
                "pixel_values",
                format!(
                    "shape [{n}, {len}], expected [{total}, {}] (sum of t*h*w over image_grid_thw, C*T*P*P)",
                    self.patch_len
                ),
            ));
        }
        let device = pixel_values.device();
        let coords = vision_patch_coords(image_grid_thw, self.merge);
        let interp = position_interpolation(image_grid_thw, self.merge, self.side, &device);
        let mut x =
            self.patch_embed.forward(pixel_values) + interp.matmul(self.pos_embed.weight.val());
        let d = x.dims()[1];
        let head_dim = d / self.num_heads;
        let (cos, sin) = vision_cos_sin(&coords, head_dim, self.rope_theta, &device);
        let mask = block_diagonal_bias(image_grid_thw, &device);
        let mut deepstack = Vec::new();
        for (i, block) in self.blocks.iter().enumerate() {
            x = block.forward(x, &cos, &sin, &mask, self.num_heads, self.gelu_tanh);
            if let Some(k) = self.deepstack_visual_indexes.iter().position(|&j| j == i) {
                deepstack.push((k, self.deepstack_mergers[k].forward(x.clone())));
            }
        }
        deepstack.sort_by_key(|(k, _)| *k);
        Ok(VisionOutput {
            image_embeds: self.merger.forward(x),
            deepstack_embeds: deepstack.into_iter().map(|(_, e)| e).collect(),
        })
    }
}

/// Additive attention bias `[1, N, N]`: 0 within one frame of one image, `-inf` across
/// (Hugging Face's `cu_seqlens`: attention never crosses frames or images).
fn block_diagonal_bias(image_grid_thw: &[[usize; 3]], device: &Device) -> Tensor<3> {
    let mut segment = Vec::new();
    for &[t, h, w] in image_grid_thw {
        for _ in 0..t {
            let id = segment.last().map_or(0, |&s: &usize| s + 1);
            segment.extend(std::iter::repeat_n(id, h * w));
        }
    }
    let n = segment.len();
    let mut bias = vec![0f32; n * n];
    for i in 0..n {
        for j in 0..n {
            if segment[i] != segment[j] {
                bias[i * n + j] = f32::NEG_INFINITY;
            }
        }
    }
    Tensor::from_data(burn::tensor::TensorData::new(bias, [1, n, n]), device)
}

impl VisionBlock {
    fn forward(
        &self,
        x: Tensor<2>,
        cos: &Tensor<3>,
        sin: &Tensor<3>,
        mask: &Tensor<3>,
        num_heads: usize,
        gelu_tanh: bool,
    ) -> Tensor<2> {
        let [n, d] = x.dims();
        let dh = d / num_heads;
        let qkv = self
            .qkv
            .forward(self.norm1.forward(x.clone()))
            .reshape([n, 3, num_heads, dh]);
        let part = |i: usize| qkv.clone().narrow(1, i, 1).reshape([n, num_heads, dh]);
        // [N, H, dh] -> rotate -> [H, N, dh].
        let q = apply_rotary(part(0), cos.clone(), sin.clone()).swap_dims(0, 1);
        let k = apply_rotary(part(1), cos.clone(), sin.clone()).swap_dims(0, 1);
        let v = part(2).swap_dims(0, 1);
        let scores = q.matmul(k.swap_dims(1, 2)).div_scalar((dh as f64).sqrt()) + mask.clone();
        let ctx = softmax(scores, 2).matmul(v).swap_dims(0, 1).reshape([n, d]);
        let x = x + self.proj.forward(ctx);
        let h = self.linear_fc1.forward(self.norm2.forward(x.clone()));
        let h = if gelu_tanh {
            gelu_approximate(h)
        } else {
            gelu(h)
        };
        x + self.linear_fc2.forward(h)
    }
}
