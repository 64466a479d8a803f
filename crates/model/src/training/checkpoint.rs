//! Checkpoints: `model.bpk` (burnpack weights) + `model.json` (the model config and the action
//! normalisation statistics), so inference rebuilds exactly what was trained.

use std::path::{Path, PathBuf};

use burn::prelude::*;
use serde::{Deserialize, Serialize};

use crate::config::OdgModelConfig;
use crate::data::ActionNormalizer;
use crate::error::{ModelError, Result};
use crate::model::OdgModel;

/// Weights file name inside a checkpoint folder.
pub const WEIGHTS_FILE: &str = "model.bpk";
/// Metadata file name inside a checkpoint folder.
pub const META_FILE: &str = "model.json";

/// What is saved beside the weights.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checkpoint {
    /// The architecture.
    pub config: OdgModelConfig,
    /// Action statistics of the training data.
    pub action_normalizer: ActionNormalizer,
}

impl Checkpoint {
    /// Writes `dir/model.json` and `dir/model.bpk` (creating `dir`).
    pub fn save(&self, model: &OdgModel, dir: &Path) -> Result<()> {
        std::fs::create_dir_all(dir).map_err(|source| ModelError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        let meta = dir.join(META_FILE);
        let text = serde_json::to_string_pretty(self).map_err(|source| ModelError::Json {
            path: meta.clone(),
            source,
        })?;
        let tmp = dir.join(format!("{META_FILE}.tmp"));
        std::fs::write(&tmp, text).map_err(|source| ModelError::Io {
            path: tmp.clone(),
            source,
        })?;
        std::fs::rename(&tmp, &meta).map_err(|source| ModelError::Io {
            path: meta.clone(),
            source,
        })?;
        let weights = dir.join(WEIGHTS_FILE);
        model
            .clone()
            .save_file(&weights)
            .map_err(|e| ModelError::Checkpoint {
                path: weights,
                reason: e.to_string(),
            })
    }

    /// Reads a checkpoint folder and rebuilds the model on `device`.
    pub fn load(dir: &Path, device: &Device) -> Result<(Self, OdgModel)> {
        let meta: PathBuf = dir.join(META_FILE);
        let text = std::fs::read_to_string(&meta).map_err(|source| ModelError::Io {
            path: meta.clone(),
            source,
        })?;
        let checkpoint: Self = serde_json::from_str(&text).map_err(|source| ModelError::Json {
            path: meta.clone(),
            source,
        })?;
        if checkpoint.action_normalizer.dim() != checkpoint.config.action_dim {
            return Err(ModelError::Checkpoint {
                path: meta,
                reason: format!(
                    "action_normalizer has {} dimensions, config.action_dim is {}",
                    checkpoint.action_normalizer.dim(),
                    checkpoint.config.action_dim
                ),
            });
        }
        let model = OdgModel::try_new(&checkpoint.config, device)?;
        let weights = dir.join(WEIGHTS_FILE);
        let model = model
            .try_load_file(&weights)
            .map_err(|e| ModelError::Checkpoint {
                path: weights,
                reason: e.to_string(),
            })?;
        Ok((checkpoint, model))
    }
}
