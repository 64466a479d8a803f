//! Checkpoint folders:
//!
//! | file | what |
//! |---|---|
//! | `model.safetensors` | every float parameter (f32), named by module path |
//! | `model.json` | [`odg_model::training::Checkpoint`]: model config + action statistics |
//! | `optimizer.safetensors` | AdamW moments `m.<path>`, `v.<path>` |
//! | `train_state.json` | [`TrainState`]: step, per-parameter update counts, train config, data fingerprint |
//!
//! `model.safetensors` + `model.json` are all inference needs ([`load_model`]).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use burn::prelude::*;
use odg_model::model::OdgModel;
use odg_model::training::Checkpoint;
use serde::{Deserialize, Serialize};

use crate::config::TrainConfig;
use crate::error::{Result, TrainError};
use crate::optimizer::{GroupedAdamW, MomentState};
use crate::params::{HostTensor, load_into, load_safetensors, save_safetensors, snapshot};

/// Weights file.
pub const WEIGHTS_FILE: &str = "model.safetensors";
/// Model metadata file.
pub const META_FILE: &str = "model.json";
/// Optimiser moments file.
pub const OPTIMIZER_FILE: &str = "optimizer.safetensors";
/// Training state file.
pub const STATE_FILE: &str = "train_state.json";

/// Where training stands.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainState {
    /// Steps done over both stages.
    pub global_step: u64,
    /// AdamW update count per parameter path.
    pub param_steps: BTreeMap<String, u64>,
    /// The settings the run uses.
    pub train_config: TrainConfig,
    /// Examples per stage and a hash of their content, so a resume on other data is refused.
    pub data_fingerprint: String,
}

fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<()> {
    let text = serde_json::to_string_pretty(value).map_err(|e| TrainError::Json {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })?;
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, text).map_err(TrainError::io(&tmp))?;
    std::fs::rename(&tmp, path).map_err(TrainError::io(path))
}

fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T> {
    let text = std::fs::read_to_string(path).map_err(TrainError::io(path))?;
    serde_json::from_str(&text).map_err(|e| TrainError::Json {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })
}

/// Writes a full checkpoint to `dir` (replacing it: files go to `dir.partial` first).
pub fn save_checkpoint(
    dir: &Path,
    model: &OdgModel,
    meta: &Checkpoint,
    optimizer: &GroupedAdamW,
    state: &TrainState,
) -> Result<()> {
    let partial = PathBuf::from(format!("{}.partial", dir.display()));
    if partial.exists() {
        std::fs::remove_dir_all(&partial).map_err(TrainError::io(&partial))?;
    }
    std::fs::create_dir_all(&partial).map_err(TrainError::io(&partial))?;
    save_safetensors(&partial.join(WEIGHTS_FILE), &snapshot(model), None)?;
    write_json(&partial.join(META_FILE), meta)?;
    let mut moments = BTreeMap::new();
    for (path, s) in &optimizer.state {
        let shape = vec![s.m.len()];
        moments.insert(
            format!("m.{path}"),
            HostTensor {
                shape: shape.clone(),
                values: s.m.clone(),
            },
        );
        moments.insert(
            format!("v.{path}"),
            HostTensor {
                shape,
                values: s.v.clone(),
            },
        );
    }
    save_safetensors(&partial.join(OPTIMIZER_FILE), &moments, None)?;
    write_json(&partial.join(STATE_FILE), state)?;
    if dir.exists() {
        std::fs::remove_dir_all(dir).map_err(TrainError::io(dir))?;
    }
    std::fs::rename(&partial, dir).map_err(TrainError::io(dir))
}

/// Reads `model.json` + `model.safetensors` and rebuilds the model on `device`.
///
/// Errors: a missing file, a `model.json` that does not parse, a config the model rejects, or
/// weights of another configuration ([`TrainError::Checkpoint`] naming the tensor).
pub fn load_model(dir: &Path, device: &Device) -> Result<(Checkpoint, OdgModel)> {
    let meta_path = dir.join(META_FILE);
    let meta: Checkpoint = read_json(&meta_path)?;
    if meta.action_normalizer.dim() != meta.config.action_dim {
        return Err(TrainError::Checkpoint {
            path: meta_path,
            reason: format!(
                "action_normalizer has {} dimensions, config.action_dim is {}",
                meta.action_normalizer.dim(),
                meta.config.action_dim
            ),
        });
    }
    let model = OdgModel::try_new(&meta.config, device)?;
    let weights_path = dir.join(WEIGHTS_FILE);
    let tensors = load_safetensors(&weights_path)?;
    let model = load_into(model, &tensors, &weights_path)?;
    Ok((meta, model))
}

/// Reads a full checkpoint: the model (on `device`), its metadata, the optimiser and the state.
pub fn load_checkpoint(
    dir: &Path,
    device: &Device,
    settings: crate::config::AdamWSettings,
) -> Result<(Checkpoint, OdgModel, GroupedAdamW, TrainState)> {
    let (meta, model) = load_model(dir, device)?;
    let state: TrainState = read_json(&dir.join(STATE_FILE))?;
    let opt_path = dir.join(OPTIMIZER_FILE);
    let mut moments = load_safetensors(&opt_path)?;
    let mut optimizer = GroupedAdamW::new(settings);
    for (path, t) in &state.param_steps {
        let (Some(m), Some(v)) = (
            moments.remove(&format!("m.{path}")),
            moments.remove(&format!("v.{path}")),
        ) else {
            return Err(TrainError::Checkpoint {
                path: opt_path,
                reason: format!("no moments for parameter {path}"),
            });
        };
        optimizer.state.insert(
            path.clone(),
            MomentState {
                m: m.values,
                v: v.values,
                t: *t,
            },
        );
    }
    Ok((meta, model, optimizer, state))
}
