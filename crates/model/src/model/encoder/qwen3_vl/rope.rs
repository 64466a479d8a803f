//! Rotary position embeddings: the text model's interleaved M-RoPE with the 3-D position ids of
//! `get_rope_index`, the vision tower's 2-D (row, column) RoPE, and the bilinear resampling of
//! the learned vision position grid. Index bookkeeping runs on the host in plain Rust (it is
//! integer work on a few thousand positions); the angles become `[.., head_dim]` cos/sin tensors.

use burn::prelude::*;
use burn::tensor::TensorData;

use super::error::Qwen3VlError;

/// 3-D (temporal, height, width) position ids of a token batch, `[3][B * S]` row-major
/// (Hugging Face's `position_ids` `[3, B, S]`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MropePositions {
    /// Batch size `B`.
    pub batch: usize,
    /// Sequence length `S`.
    pub seq: usize,
    /// The T, H and W ids, each `B * S` long.
    pub ids: [Vec<i64>; 3],
}

/// `get_rope_index` of Hugging Face Qwen3-VL for images: text tokens advance all three axes
/// together; a run of image tokens (one image, `t * h * w / merge²` tokens) gets
/// `T = start + t_index`, `H = start + row`, `W = start + col` on the merged grid, and the
/// next token starts at `max + 1`. Padding positions (`valid` false) get 0, as in HF.
///
/// `input_ids` `[B][S]`; `image_grid_thw` one `[t, h, w]` (in patches) per image, in the
/// order the images appear, row by row.
///
/// Errors: [`Qwen3VlError::BadInput`] if the rows differ in length, the image-token runs do not
/// match the grids (count or size), or `valid` has another shape.
pub fn rope_index(
    input_ids: &[Vec<u32>],
    valid: Option<&[Vec<bool>]>,
    image_grid_thw: &[[usize; 3]],
    image_token_id: u32,
    spatial_merge_size: usize,
) -> Result<MropePositions, Qwen3VlError> {
    let bad = |reason: String| Qwen3VlError::BadInput {
        name: "input_ids".into(),
        reason,
    };
    let batch = input_ids.len();
    let seq = input_ids.first().map_or(0, Vec::len);
    if batch == 0 || seq == 0 {
        return Err(bad(format!(
            "shape [{batch}, {seq}]: expected [B >= 1, S >= 1]"
        )));
    }
    if let Some(row) = input_ids.iter().position(|r| r.len() != seq) {
        return Err(bad(format!(
            "row {row} has {} tokens, row 0 has {seq}: rows must have one length (pad them)",
            input_ids[row].len()
        )));
    }
    if let Some(v) = valid
        && (v.len() != batch || v.iter().any(|r| r.len() != seq))
    {
        return Err(Qwen3VlError::BadInput {
            name: "valid".into(),
            reason: format!("expected [{batch}, {seq}] like input_ids"),
        });
    }
    let m2 = spatial_merge_size * spatial_merge_size;
    let mut grids = image_grid_thw.iter().enumerate();
    let mut ids = [
        vec![0i64; batch * seq],
        vec![0; batch * seq],
        vec![0; batch * seq],
    ];
    for (b, row) in input_ids.iter().enumerate() {
        // Only valid tokens take part (HF compresses the row by the attention mask).
        let kept: Vec<usize> = (0..seq)
            .filter(|&s| valid.is_none_or(|v| v[b][s]))
            .collect();
        let mut current: i64 = 0;
        let mut k = 0;
        while k < kept.len() {
            let s = kept[k];
            if row[s] != image_token_id {
                for a in &mut ids {
                    a[b * seq + s] = current;
                }
                current += 1;
                k += 1;
                continue;
            }
            let run_end = (k..kept.len())
                .find(|&j| row[kept[j]] != image_token_id)
                .unwrap_or(kept.len());
            let Some((image, &[t, h, w])) = grids.next() else {
                return Err(bad(format!(
                    "row {b} has more image-token runs than the {} images of image_grid_thw",
                    image_grid_thw.len()
                )));
            };
            let (gh, gw) = (h / spatial_merge_size, w / spatial_merge_size);
            let expected = t * h * w / m2;
            if run_end - k != expected {
                return Err(bad(format!(
                    "row {b}: image {image} (grid [{t}, {h}, {w}]) needs {expected} consecutive image \
                     tokens (t*h*w/{m2}), found a run of {}",
                    run_end - k
                )));
            }
            let mut max = current;
            for (j, &pos) in kept[k..run_end].iter().enumerate() {
                let (ti, rest) = (j / (gh * gw), j % (gh * gw));
                let (hi, wi) = (rest / gw, rest % gw);
                let tpw = [
                    current + ti as i64,
                    current + hi as i64,
                    current + wi as i64,
                ];
                for (a, v) in ids.iter_mut().zip(tpw) {
                    a[b * seq + pos] = v;
                    max = max.max(v);
                }
            }
            current = max + 1;
            k = run_end;
        }
    }
    if grids.next().is_some() {
        return Err(bad(format!(
            "image_grid_thw lists {} images but input_ids has fewer image-token runs",
            image_grid_thw.len()
        )));
    }
    Ok(MropePositions { batch, seq, ids })
}

/// Inverse frequencies `1 / theta^(2i / dim)`, `i < dim / 2`, in f32 as PyTorch computes them.
pub fn inv_freq(dim: usize, theta: f64) -> Vec<f32> {
    (0..dim / 2)
        .map(|i| 1.0 / (theta as f32).powf((2 * i) as f32 / dim as f32))
        .collect()
}

/// Which position axis (0 = T, 1 = H, 2 = W) rotary frequency `j` of `head_dim / 2` follows
/// under Qwen3-VL's interleaved M-RoPE: H at `1, 4, …` below `3 * section[1]`, W at
/// `2, 5, …` below `3 * section[2]`, T everywhere else.
pub fn mrope_axis(j: usize, mrope_section: [usize; 3]) -> usize {
    if j % 3 == 1 && j < 3 * mrope_section[1] {
        1
    } else if j % 3 == 2 && j < 3 * mrope_section[2] {
        2
    } else {
        0
    }
}

/// Text M-RoPE cos and sin `[B, 1, S, head_dim]` (broadcast over heads); both halves of the
/// head dimension repeat the `head_dim / 2` angles (the `rotate_half` convention).
pub fn mrope_cos_sin(
    positions: &MropePositions,
    head_dim: usize,
    theta: f64,
    mrope_section: [usize; 3],
    device: &Device,
) -> (Tensor<4>, Tensor<4>) {
    let freq = inv_freq(head_dim, theta);
    let half = head_dim / 2;
    let n = positions.batch * positions.seq;
    let mut cos = vec![0f32; n * head_dim];
    let mut sin = vec![0f32; n * head_dim];
    for p in 0..n {
        for j in 0..half {
            let axis = mrope_axis(j, mrope_section);
            let angle = positions.ids[axis][p] as f32 * freq[j];
            let (s, c) = angle.sin_cos();
            for base in [p * head_dim + j, p * head_dim + half + j] {
                cos[base] = c;
                sin[base] = s;
            }
        }
    }
    let shape = [positions.batch, 1, positions.seq, head_dim];
    (
        Tensor::from_data(TensorData::new(cos, shape), device),
        Tensor::from_data(TensorData::new(sin, shape), device),
    )
}

/// `(row, column)` of every patch of every image, in the order the vision tower holds them:
/// per image and frame, merge-window-major (`block_row, block_col, in_row, in_col`).
pub fn vision_patch_coords(image_grid_thw: &[[usize; 3]], merge: usize) -> Vec<(usize, usize)> {
    let mut coords = Vec::new();
    for &[t, h, w] in image_grid_thw {
        for _ in 0..t {
            for br in 0..h / merge {
                for bc in 0..w / merge {
                    for ir in 0..merge {
                        for ic in 0..merge {
                            coords.push((br * merge + ir, bc * merge + ic));
                        }
                    }
                }
            }
        }
    }
    coords
}

/// Vision 2-D RoPE cos and sin `[N, 1, head_dim]` (broadcast over heads): the first
/// `head_dim / 4` angles follow the row, the next `head_dim / 4` the column, and the two halves
/// of the head dimension repeat them.
pub fn vision_cos_sin(
    coords: &[(usize, usize)],
    head_dim: usize,
    theta: f64,
    device: &Device,
) -> (Tensor<3>, Tensor<3>) {
    let freq = inv_freq(head_dim / 2, theta);
    let quarter = freq.len();
    let half = 2 * quarter;
    let mut cos = vec![0f32; coords.len() * head_dim];
    let mut sin = vec![0f32; coords.len() * head_dim];
    for (p, &(row, col)) in coords.iter().enumerate() {
        for (axis, pos) in [row, col].into_iter().enumerate() {
            for (j, f) in freq.iter().enumerate() {
                let (s, c) = (pos as f32 * f).sin_cos();
                for base in [
                    p * head_dim + axis * quarter + j,
                    p * head_dim + half + axis * quarter + j,
                ] {
                    cos[base] = c;
                    sin[base] = s;
                }
            }
        }
    }
    let shape = [coords.len(), 1, head_dim];
    (
        Tensor::from_data(TensorData::new(cos, shape), device),
        Tensor::from_data(TensorData::new(sin, shape), device),
    )
}

/// The bilinear (align-corners) resampling of the learned `side x side` position grid to every
/// patch, as a dense matrix `[N, side * side]` (four non-zero weights per row) to multiply with
/// the embedding table. Matches `F.interpolate(mode="bilinear", align_corners=True)`.
pub fn position_interpolation(
    image_grid_thw: &[[usize; 3]],
    merge: usize,
    side: usize,
    device: &Device,
) -> Tensor<2> {
    let axis = |index: usize, size: usize| -> [(usize, f32); 2] {
        let src = index as f32 * (side - 1) as f32 / (size.max(2) - 1) as f32;
        let floor = src.floor();
        let f = floor as usize;
        [0usize, 1].map(|o| {
            let tap = (f + o).min(side - 1);
            let weight = (1.0 - (src - floor - o as f32).abs()).max(0.0);
            (tap, weight)
        })
    };
    let mut rows = Vec::new();
    for &[t, h, w] in image_grid_thw {
        let coords = vision_patch_coords(&[[t, h, w]], merge);
        for (r, c) in coords {
            let mut row = vec![0f32; side * side];
            for (ht, hw) in axis(r, h) {
                for (wt, ww) in axis(c, w) {
                    row[ht * side + wt] += hw * ww;
                }
            }
            rows.extend(row);
        }
    }
    let n = rows.len() / (side * side);
    Tensor::from_data(TensorData::new(rows, [n, side * side]), device)
}

/// `x * cos + rotate_half(x) * sin`, with `rotate_half(x) = [-x2, x1]` over the last dimension.
pub fn apply_rotary<const D: usize>(x: Tensor<D>, cos: Tensor<D>, sin: Tensor<D>) -> Tensor<D> {
    let d = x.dims()[D - 1];
    let x1 = x.clone().narrow(D - 1, 0, d / 2);
    let x2 = x.clone().narrow(D - 1, d / 2, d - d / 2);
    let rotated = Tensor::cat(vec![x2.neg(), x1], D - 1);
    x * cos + rotated * sin
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interleaved_axes_follow_the_section() {
        // Qwen3-VL-4B: head_dim 128, section [24, 20, 20].
        let axes: Vec<usize> = (0..64).map(|j| mrope_axis(j, [24, 20, 20])).collect();
        assert_eq!(&axes[..6], &[0, 1, 2, 0, 1, 2]);
        assert_eq!(axes.iter().filter(|&&a| a == 1).count(), 20);
        assert_eq!(axes.iter().filter(|&&a| a == 2).count(), 20);
        assert_eq!(axes.iter().filter(|&&a| a == 0).count(), 24);
        // Past 3 * 20 = 60 only T remains.
        assert_eq!(&axes[60..], &[0, 0, 0, 0]);
    }

    #[test]
    fn rope_index_of_text_only_is_arange() {
        let p = rope_index(&[vec![1, 2, 3]], None, &[], 100, 2).unwrap();
        assert_eq!(p.ids, [vec![0, 1, 2], vec![0, 1, 2], vec![0, 1, 2]]);
    }

    #[test]
    fn rope_index_rejects_mismatched_images() {
        // One image of grid [1, 4, 4] needs 4 image tokens; 3 are given.
        let err = rope_index(&[vec![1, 100, 100, 100, 2]], None, &[[1, 4, 4]], 100, 2)
            .unwrap_err()
            .to_string();
        assert!(err.contains("needs 4 consecutive image tokens"), "{err}");
        let err = rope_index(&[vec![1, 2]], None, &[[1, 4, 4]], 100, 2)
            .unwrap_err()
            .to_string();
        assert!(err.contains("fewer image-token runs"), "{err}");
        let err = rope_index(&[vec![1, 2], vec![1]], None, &[], 100, 2)
            .unwrap_err()
            .to_string();
        assert!(err.contains("row 1 has 1 tokens"), "{err}");
    }

    #[test]
    fn interpolation_rows_sum_to_one_and_hit_corners() {
        let device = Device::flex();
        let m = position_interpolation(&[[1, 2, 6]], 2, 4, &device);
        let v = m.into_data().try_to_vec::<f32>().unwrap();
        for row in v.chunks(16) {
            let s: f32 = row.iter().sum();
            assert!((s - 1.0).abs() < 1e-6, "row sums to {s}");
        }
        // The first patch (row 0, col 0) is the grid's corner 0; the last of the first merge
        // window is (1, 1): row 1 of 2 -> src 3 (last grid row), col 1 of 6 -> src 0.6.
        assert!((v[0] - 1.0).abs() < 1e-6);
        let last = &v[3 * 16..4 * 16];
        assert!(
            (last[12] - 0.4).abs() < 1e-6 && (last[13] - 0.6).abs() < 1e-6,
            "{last:?}"
        );
    }
}
