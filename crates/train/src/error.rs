//! Errors of the trainer.

use std::path::PathBuf;

/// Everything that can go wrong while training or loading a checkpoint.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    /// A model operation failed (bad shapes, bad config). Fix the input the message names.
    #[error(transparent)]
    Model(#[from] odg_model::ModelError),
    /// A file could not be read or written. Check the path and permissions.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A JSON file did not parse or has unknown fields.
    #[error("{path}: {reason}")]
    Json {
        /// The file.
        path: PathBuf,
        /// What was wrong.
        reason: String,
    },
    /// A safetensors file is malformed, lacks a tensor, or has a tensor of another shape: it
    /// was written for another model configuration. Use a checkpoint of this configuration.
    #[error("checkpoint {path}: {reason}")]
    Checkpoint {
        /// The file.
        path: PathBuf,
        /// What did not match.
        reason: String,
    },
    /// A training setting is out of range. Fix the named field.
    #[error("training config: {field} = {value}: expected {expected}")]
    InvalidConfig {
        /// The field.
        field: String,
        /// Its value.
        value: String,
        /// What is accepted.
        expected: String,
    },
    /// A training example is malformed (wrong length, NaN, empty instruction). The message
    /// names the example and the field.
    #[error("training example {index} ({what}): {reason}")]
    BadExample {
        /// Index of the example in its stage's list.
        index: usize,
        /// Which stage / field.
        what: String,
        /// What was wrong.
        reason: String,
    },
    /// A dataset folder could not be opened: no or a foreign `manifest.json`, a shard that the
    /// manifest does not list or that has another schema. Rebuild it with `opendexgrasp
    /// dataset build`, or remove the foreign file the message names.
    #[error("dataset {path}: {reason}")]
    Dataset {
        /// The folder or file.
        path: PathBuf,
        /// What was wrong.
        reason: String,
    },
    /// A dataset row or object lacks a field the loader needs, or it has the wrong length or
    /// size (a view of another size, an affordance map for other points). The message names
    /// the file, the row and the field.
    #[error("dataset {path}: field {field}: {reason}")]
    DatasetField {
        /// The file (shard, objects table or view).
        path: PathBuf,
        /// The field.
        field: String,
        /// What was wrong.
        reason: String,
    },
    /// `--resume` found a checkpoint whose training config differs from the requested one.
    #[error("cannot resume from {path}: {reason}")]
    ResumeMismatch {
        /// The checkpoint folder.
        path: PathBuf,
        /// What differs.
        reason: String,
    },
}

/// Result alias.
pub type Result<T> = std::result::Result<T, TrainError>;

impl TrainError {
    pub(crate) fn io(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> TrainError + '_ {
        move |source| TrainError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}
