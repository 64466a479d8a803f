//! The point backbone: the project's PointNet++ MSG with feature propagation
//! (`odg_model::model::pointnet`), standing in for DexGraspNet 2.0's ResUNet14 sparse-convolution
//! U-Net. Both give a per-point local-geometry feature; PointNet++ works on the raw cloud
//! without voxelisation.
//!
//! The project's propagation stages concatenate a per-example conditioning vector (the main
//! model's fused affordance feature). The original backbone is language-free, so this one passes
//! a single constant zero channel there: the language enters only after the backbone, as the
//! paper's baseline describes.

use burn::prelude::*;
use odg_model::model::pointnet::PointNet;

use super::config::Dgn2Config;

/// PointNet++ → per-point features.
#[derive(Module, Debug)]
pub struct PointBackbone {
    net: PointNet,
}

/// Output of [`PointBackbone::forward`].
#[derive(Debug, Clone)]
pub struct PointFeatures {
    /// Host xyz of the input points (metres), one `Vec` per example.
    pub xyz_host: Vec<Vec<[f32; 3]>>,
    /// Per-point features `[B, N, C]`, `C = config.point_feature_dim()`.
    pub features: Tensor<3>,
}

impl PointBackbone {
    /// Builds the backbone of `config.backbone`.
    pub fn init(config: &Dgn2Config, device: &Device) -> Self {
        Self {
            net: PointNet::init(&config.backbone, 1, device),
        }
    }

    /// `points` `[B, N, 6]` (xyz metres, RGB in [0, 1]; `N >= backbone.stage1.num_centres`,
    /// checked by [`super::model::Dgn2Model::encode`]) → features `[B, N, C]`.
    pub fn forward(&self, points: Tensor<3>) -> PointFeatures {
        let [b, _, _] = points.dims();
        let device = points.device();
        let enc = self.net.encode(points);
        let no_condition = Tensor::<2>::zeros([b, 1], &device);
        let features = self.net.propagate(&enc, no_condition);
        PointFeatures {
            xyz_host: enc.xyz_host,
            features,
        }
    }
}
