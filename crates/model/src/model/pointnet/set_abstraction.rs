//! Multi-scale-grouping set abstraction (PointNet++ MSG) and the global abstraction.

use burn::prelude::*;

use super::gather::{gather_neighbours, gather_points};
use super::sampling::{ball_query, farthest_point_sample};
use super::shared_mlp::SharedMlp;
use crate::config::SetAbstractionConfig;

/// One MSG stage: FPS centres, a ball query and shared MLP per scale, max-pooled, concatenated.
#[derive(Module, Debug)]
pub struct SetAbstractionMsg {
    scales: Vec<SharedMlp>,
    num_centres: usize,
    radii_m: Vec<f32>,
    num_neighbours: Vec<usize>,
}

/// Output of a stage: centre coordinates (host and tensor) and their features.
#[derive(Debug, Clone)]
pub struct SampledPoints {
    /// Centre coordinates per example, metres.
    pub xyz_host: Vec<Vec<[f32; 3]>>,
    /// Centre coordinates `[B, M, 3]`, metres.
    pub xyz: Tensor<3>,
    /// Centre features `[B, M, C_out]`.
    pub features: Tensor<3>,
}

impl SetAbstractionMsg {
    /// Builds a stage taking `d_in` feature channels per point.
    pub fn init(config: &SetAbstractionConfig, d_in: usize, device: &Device) -> Self {
        Self {
            scales: config
                .mlp_widths
                .iter()
                .map(|w| SharedMlp::init(d_in + 3, w, device))
                .collect(),
            num_centres: config.num_centres,
            radii_m: config.radii_m.clone(),
            num_neighbours: config.num_neighbours.clone(),
        }
    }

    /// Shapes: `xyz` `[B, N, 3]` (metres, host copy in `xyz_host`), `features` `[B, N, C]`
    /// → centres `[B, M, 3]` and features `[B, M, Σ widths.last()]`, `M = num_centres <= N`.
    pub fn forward(
        &self,
        xyz_host: &[Vec<[f32; 3]>],
        xyz: Tensor<3>,
        features: Tensor<3>,
    ) -> SampledPoints {
        let [b, n, _] = xyz.dims();
        assert_eq!(
            features.dims()[..2],
            [b, n],
            "set abstraction: features {:?} vs xyz {:?}",
            features.dims(),
            xyz.dims()
        );
        let m = self.num_centres;
        let centre_idx: Vec<Vec<usize>> = xyz_host
            .iter()
            .map(|p| farthest_point_sample(p, m))
            .collect();
        let centres_host: Vec<Vec<[f32; 3]>> = xyz_host
            .iter()
            .zip(&centre_idx)
            .map(|(p, idx)| idx.iter().map(|&i| p[i]).collect())
            .collect();
        let flat: Vec<usize> = centre_idx.concat();
        let centres = gather_points(xyz.clone(), &flat, m);
        let mut pooled = Vec::with_capacity(self.scales.len());
        for (s, mlp) in self.scales.iter().enumerate() {
            let k = self.num_neighbours[s];
            let radius = self.radii_m[s];
            let idx: Vec<usize> = xyz_host
                .iter()
                .zip(&centres_host)
                .flat_map(|(p, c)| ball_query(p, c, radius, k))
                .collect();
            let grouped_xyz =
                gather_neighbours(xyz.clone(), &idx, m, k) - centres.clone().unsqueeze_dim::<4>(2);
            let grouped = Tensor::cat(
                vec![grouped_xyz, gather_neighbours(features.clone(), &idx, m, k)],
                3,
            );
            let h = mlp.forward(grouped); // [B, M, K, C_s]
            let c_s = h.dims()[3];
            pooled.push(h.max_dim(2).reshape([b, m, c_s]));
        }
        SampledPoints {
            xyz_host: centres_host,
            xyz: centres,
            features: Tensor::cat(pooled, 2),
        }
    }
}

/// Global abstraction: one group of all points, shared MLP, max-pool → `[B, C]`.
#[derive(Module, Debug)]
pub struct GlobalAbstraction {
    mlp: SharedMlp,
}

impl GlobalAbstraction {
    /// Builds it for `d_in` feature channels per point.
    pub fn init(d_in: usize, widths: &[usize], device: &Device) -> Self {
        Self {
            mlp: SharedMlp::init(d_in + 3, widths, device),
        }
    }

    /// `xyz` `[B, M, 3]`, `features` `[B, M, C]` → `[B, widths.last()]`.
    pub fn forward(&self, xyz: Tensor<3>, features: Tensor<3>) -> Tensor<2> {
        let h = self.mlp.forward(Tensor::cat(vec![xyz, features], 2));
        let [b, _, c] = h.dims();
        h.max_dim(1).reshape([b, c])
    }
}
