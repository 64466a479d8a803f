//! Feature propagation: three-nearest-neighbour interpolation from a sparser level, concatenated
//! with the denser level's own features and the fused affordance feature, then a shared MLP.

use burn::prelude::*;
use burn::tensor::TensorData;

use super::gather::gather_points;
use super::sampling::three_nearest;
use super::shared_mlp::SharedMlp;

/// One feature-propagation stage.
#[derive(Module, Debug)]
pub struct FeaturePropagation {
    mlp: SharedMlp,
}

impl FeaturePropagation {
    /// Builds a stage whose MLP input has `d_in` channels.
    pub fn init(d_in: usize, widths: &[usize], device: &Device) -> Self {
        Self {
            mlp: SharedMlp::init(d_in, widths, device),
        }
    }

    /// Runs the shared MLP on `[B, N, d_in]` features already concatenated by the caller.
    pub fn forward(&self, x: Tensor<3>) -> Tensor<3> {
        self.mlp.forward(x)
    }
}

/// Interpolates `features` `[B, S, C]` living on `sources` onto `targets` → `[B, N, C]`
/// with inverse-distance weights of the three nearest sources.
pub fn interpolate(
    features: Tensor<3>,
    sources: &[Vec<[f32; 3]>],
    targets: &[Vec<[f32; 3]>],
) -> Tensor<3> {
    let [b, _, c] = features.dims();
    let n = targets[0].len();
    let mut idx = Vec::with_capacity(b * n * 3);
    let mut w = Vec::with_capacity(b * n * 3);
    for (s, t) in sources.iter().zip(targets) {
        let (i, wi) = three_nearest(s, t);
        idx.extend(i);
        w.extend(wi);
    }
    let device = features.device();
    let weights = Tensor::<4>::from_data(TensorData::new(w, [b, n, 3, 1]), &device);
    let gathered = gather_points(features, &idx, n * 3).reshape([b, n, 3, c]);
    (gathered * weights).sum_dim(2).reshape([b, n, c])
}

/// Broadcasts a per-example vector `[B, C]` to every point: `[B, N, C]`.
pub fn broadcast_to_points(v: Tensor<2>, n: usize) -> Tensor<3> {
    let [b, c] = v.dims();
    v.reshape([b, 1, c]).expand([b, n, c])
}
