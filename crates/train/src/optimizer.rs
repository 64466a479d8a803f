//! AdamW with parameter groups and global-norm clipping, on host copies of the parameters.
//!
//! burn's `GradientClippingConfig::Norm` clips each tensor's norm on its own; the paper (torch
//! `clip_grad_norm_`) clips the norm of all gradients together, which is what this does: one
//! scale `min(1, c / ‖g‖₂)` for every trained gradient. The state (moments and step count per
//! parameter) is keyed by module path so it can be saved and restored exactly.

use std::collections::BTreeMap;

use burn::module::{Module, ParamId};
use burn::optim::GradientsParams;
use burn::prelude::*;
use serde::{Deserialize, Serialize};

use crate::config::{AdamWSettings, GroupLearningRates};
use crate::params::{HostTensor, param_ids, snapshot, write_back};

/// The parameter groups (by the top-level field of `OdgModel`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ParamGroup {
    /// `encoder.*`: view patch encoder + fusion transformer (minilm-views), or `qwen3_vl.*`:
    /// the Qwen3-VL backbone when it is trainable (the paper's vision-language interface).
    VlInterface,
    /// `pointnet.*`.
    PointNet,
    /// `dit.*`.
    ActionHead,
    /// `affordance.*`.
    AffordanceDecoder,
}

impl ParamGroup {
    /// The group of a parameter path.
    pub fn of(path: &str) -> ParamGroup {
        let head = path.split('.').next().unwrap_or("");
        match head {
            "encoder" | "qwen3_vl" => ParamGroup::VlInterface,
            "pointnet" => ParamGroup::PointNet,
            "dit" => ParamGroup::ActionHead,
            "affordance" => ParamGroup::AffordanceDecoder,
            other => panic!(
                "ParamGroup::of: OdgModel has the fields encoder/qwen3_vl/pointnet/dit/affordance, got parameter {path:?} under {other:?}"
            ),
        }
    }

    /// Its peak learning rate.
    pub fn rate(self, lr: &GroupLearningRates) -> f64 {
        match self {
            ParamGroup::VlInterface => lr.vl_interface,
            ParamGroup::PointNet => lr.pointnet,
            ParamGroup::ActionHead => lr.action_head,
            ParamGroup::AffordanceDecoder => lr.affordance_decoder,
        }
    }
}

/// AdamW state of one parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct MomentState {
    /// First moment.
    pub m: Vec<f32>,
    /// Second moment.
    pub v: Vec<f32>,
    /// Updates applied so far (bias correction).
    pub t: u64,
}

/// What one step did.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepStats {
    /// Global L2 norm of the trained gradients before clipping.
    pub grad_norm: f64,
    /// The factor applied to every gradient (1 when not clipped).
    pub clip_scale: f64,
    /// Parameters updated.
    pub updated_params: usize,
}

/// AdamW over path-keyed host state.
#[derive(Debug, Clone, Default)]
pub struct GroupedAdamW {
    /// Settings.
    pub settings: AdamWSettings,
    /// Per-parameter state by path.
    pub state: BTreeMap<String, MomentState>,
}

fn grad_values(grads: &GradientsParams, id: ParamId, rank: usize) -> Option<Vec<f32>> {
    fn host<const D: usize>(t: Tensor<D>) -> Vec<f32> {
        t.into_data()
            .convert::<f32>()
            .try_into_vec::<f32>()
            .expect("gradient to f32")
    }
    match rank {
        1 => grads.get::<1>(id).map(host),
        2 => grads.get::<2>(id).map(host),
        3 => grads.get::<3>(id).map(host),
        4 => grads.get::<4>(id).map(host),
        5 => grads.get::<5>(id).map(host),
        6 => grads.get::<6>(id).map(host),
        r => panic!("grad_values: OdgModel parameters have rank 1..=6, got {r}"),
    }
}

impl GroupedAdamW {
    /// A fresh optimiser.
    pub fn new(settings: AdamWSettings) -> Self {
        Self {
            settings,
            state: BTreeMap::new(),
        }
    }

    /// One update. `lr_of(group)` is the learning rate of each group at this step (already
    /// scheduled); groups in `frozen` are neither updated nor advanced. Parameters without a
    /// gradient are left alone. Returns the model and what was done.
    pub fn step<M: Module>(
        &mut self,
        model: M,
        grads: &GradientsParams,
        lr_of: impl Fn(ParamGroup) -> f64,
        frozen: &[ParamGroup],
        clip_global_norm: f64,
    ) -> (M, StepStats) {
        let ids = param_ids(&model);
        let mut trained: Vec<(String, ParamGroup, Vec<f32>)> = Vec::new();
        for (path, (id, shape)) in &ids {
            let group = ParamGroup::of(path);
            if frozen.contains(&group) {
                continue;
            }
            if let Some(g) = grad_values(grads, *id, shape.len()) {
                trained.push((path.clone(), group, g));
            }
        }
        let norm = trained
            .iter()
            .flat_map(|(_, _, g)| g.iter())
            .map(|&x| (x as f64) * (x as f64))
            .sum::<f64>()
            .sqrt();
        let clip_scale = if norm > clip_global_norm {
            clip_global_norm / (norm + 1e-6)
        } else {
            1.0
        };
        let mut params = snapshot(&model);
        let s = self.settings;
        let mut updated: BTreeMap<String, HostTensor> = BTreeMap::new();
        for (path, group, g) in trained {
            let lr = lr_of(group);
            let p = params
                .remove(&path)
                .expect("snapshot holds every visited parameter");
            let st = self
                .state
                .entry(path.clone())
                .or_insert_with(|| MomentState {
                    m: vec![0.0; g.len()],
                    v: vec![0.0; g.len()],
                    t: 0,
                });
            st.t += 1;
            let bc1 = 1.0 - s.beta_1.powi(st.t as i32);
            let bc2 = 1.0 - s.beta_2.powi(st.t as i32);
            let decay = 1.0 - lr * s.weight_decay;
            let mut values = p.values;
            for i in 0..values.len() {
                let gi = g[i] as f64 * clip_scale;
                let m = s.beta_1 * st.m[i] as f64 + (1.0 - s.beta_1) * gi;
                let v = s.beta_2 * st.v[i] as f64 + (1.0 - s.beta_2) * gi * gi;
                st.m[i] = m as f32;
                st.v[i] = v as f32;
                let update = (m / bc1) / ((v / bc2).sqrt() + s.epsilon);
                values[i] = (values[i] as f64 * decay - lr * update) as f32;
            }
            updated.insert(
                path,
                HostTensor {
                    shape: p.shape,
                    values,
                },
            );
        }
        let count = updated.len();
        (
            write_back(model, &updated),
            StepStats {
                grad_norm: norm,
                clip_scale,
                updated_params: count,
            },
        )
    }
}
