//! The image side of the Hugging Face Qwen2-VL / Qwen3-VL processor, without resizing:
//! an RGB image in [0, 1] (`[3, H, W]`, `H` and `W` multiples of `patch_size * merge_size`)
//! is normalised with the processor's mean and std and cut into the flat patch layout the
//! vision tower reads (`[grid_h * grid_w, C * T * P * P]`, merge-window-major, the single frame
//! repeated `T` times). Resize rendered views to a multiple of 32 pixels (Qwen3-VL: patch 16,
//! merge 2) before calling it; the processor's bicubic `smart_resize` is not ported.

use super::config::VisionArch;
use super::error::Qwen3VlError;

/// Normalisation and patch geometry of the processor.
#[derive(Debug, Clone, PartialEq)]
pub struct ImagePatcher {
    /// Patch side, pixels.
    pub patch_size: usize,
    /// Merge window side.
    pub merge_size: usize,
    /// Frames per temporal patch (an image is repeated to fill it).
    pub temporal_patch_size: usize,
    /// Per-channel mean subtracted from values in [0, 1] (Qwen3-VL: 0.5).
    pub image_mean: [f32; 3],
    /// Per-channel std the result is divided by (Qwen3-VL: 0.5).
    pub image_std: [f32; 3],
}

impl ImagePatcher {
    /// The patcher matching a checkpoint's vision tower, with Qwen3-VL's
    /// `preprocessor_config.json` normalisation (mean = std = 0.5 per channel).
    pub fn for_vision(arch: &VisionArch) -> Self {
        Self {
            patch_size: arch.patch_size,
            merge_size: arch.spatial_merge_size,
            temporal_patch_size: arch.temporal_patch_size,
            image_mean: [0.5; 3],
            image_std: [0.5; 3],
        }
    }

    /// Patches of one RGB image `rgb` (`[3, height, width]` row-major, values in [0, 1]):
    /// `(values [grid_h * grid_w * 3 * T * P * P], [1, grid_h, grid_w])`.
    ///
    /// Errors: [`Qwen3VlError::BadInput`] if `rgb` has another length, a side is not a positive
    /// multiple of `patch_size * merge_size`, or a value is not finite.
    pub fn patchify(
        &self,
        rgb: &[f32],
        height: usize,
        width: usize,
    ) -> Result<(Vec<f32>, [usize; 3]), Qwen3VlError> {
        let bad = |reason: String| Qwen3VlError::BadInput {
            name: "image".into(),
            reason,
        };
        let (p, m, t) = (self.patch_size, self.merge_size, self.temporal_patch_size);
        let unit = p * m;
        if height == 0 || width == 0 || !height.is_multiple_of(unit) || !width.is_multiple_of(unit)
        {
            return Err(bad(format!(
                "size {height} x {width}: both sides must be positive multiples of {unit} (patch {p} x merge {m}); resize first"
            )));
        }
        if rgb.len() != 3 * height * width {
            return Err(bad(format!(
                "{} values, expected 3 * {height} * {width} = {} ([3, H, W] RGB)",
                rgb.len(),
                3 * height * width
            )));
        }
        if let Some(i) = rgb.iter().position(|v| !v.is_finite()) {
            return Err(bad(format!(
                "value {} at flat index {i} is not finite",
                rgb[i]
            )));
        }
        let (gh, gw) = (height / p, width / p);
        let mut out = Vec::with_capacity(rgb.len() * t);
        // Patch order (block_row, block_col, in_row, in_col); inside a patch (C, T, py, px).
        for br in 0..gh / m {
            for bc in 0..gw / m {
                for ir in 0..m {
                    for ic in 0..m {
                        let (row0, col0) = ((br * m + ir) * p, (bc * m + ic) * p);
                        for c in 0..3 {
                            let (mean, std) = (self.image_mean[c], self.image_std[c]);
                            for _ in 0..t {
                                for py in 0..p {
                                    let base = (c * height + row0 + py) * width + col0;
                                    out.extend(
                                        rgb[base..base + p].iter().map(|v| (v - mean) / std),
                                    );
                                }
                            }
                        }
                    }
                }
            }
        }
        Ok((out, [1, gh, gw]))
    }
}
