//! Index gathers over batched point sets, in burn (so gradients flow through the features).

use burn::prelude::*;
use burn::tensor::{Int, TensorData};

/// Gathers rows: `values` `[B, N, C]`, `indices` holding `B * M` per-example point indices
/// (row-major, each `< N`) → `[B, M, C]`.
pub fn gather_points(values: Tensor<3>, indices: &[usize], m: usize) -> Tensor<3> {
    let [b, n, c] = values.dims();
    assert_eq!(
        indices.len(),
        b * m,
        "gather_points: {} indices for B={b} x M={m}",
        indices.len()
    );
    let device = values.device();
    let global: Vec<i64> = indices
        .iter()
        .enumerate()
        .map(|(k, &i)| {
            debug_assert!(i < n, "gather_points: index {i} >= N={n}");
            ((k / m) * n + i) as i64
        })
        .collect();
    let idx = Tensor::<1, Int>::from_data(TensorData::new(global, [b * m]), &device);
    values.reshape([b * n, c]).select(0, idx).reshape([b, m, c])
}

/// Gathers `K` neighbours per centre: `indices` holds `B * M * K` per-example indices →
/// `[B, M, K, C]`.
pub fn gather_neighbours(values: Tensor<3>, indices: &[usize], m: usize, k: usize) -> Tensor<4> {
    let [b, _, c] = values.dims();
    gather_points(values, indices, m * k).reshape([b, m, k, c])
}

/// Host copy of the xyz of a `[B, N, >=3]` tensor, one `Vec` per example.
pub fn host_xyz(points: &Tensor<3>) -> Vec<Vec<[f32; 3]>> {
    let [b, n, _] = points.dims();
    let data: Vec<f32> = points
        .clone()
        .narrow(2, 0, 3)
        .into_data()
        .convert::<f32>()
        .try_to_vec()
        .expect("host_xyz: float tensor converts to f32");
    (0..b)
        .map(|bi| {
            (0..n)
                .map(|i| {
                    let o = (bi * n + i) * 3;
                    [data[o], data[o + 1], data[o + 2]]
                })
                .collect()
        })
        .collect()
}
