//! Errors of the model crate: one variant per cause, each saying when it occurs and the fix.

use std::path::PathBuf;

/// Everything that can go wrong building, loading or feeding the OpenDexGrasp model.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// A configuration value is out of range or inconsistent with another one.
    /// Fix: change the named field (see `docs/MODEL.md` for the constraints).
    #[error("invalid model config: field `{field}` = {value}: {expected}")]
    InvalidConfig {
        /// The dotted path of the offending field, e.g. `dit.num_heads`.
        field: String,
        /// The value found.
        value: String,
        /// What was expected instead.
        expected: String,
    },
    /// An input tensor or slice has the wrong shape.
    /// Fix: build the batch with the shapes listed in the function's doc comment.
    #[error("input `{name}` has shape {found:?}, expected {expected}")]
    BadInputShape {
        /// The input's name.
        name: String,
        /// The shape found.
        found: Vec<usize>,
        /// The expected shape, in words.
        expected: String,
    },
    /// An input value is not finite or out of its range (e.g. an affordance label outside [0, 1]).
    #[error("input `{name}` has invalid value {value} at flat index {index}: {expected}")]
    BadInputValue {
        /// The input's name.
        name: String,
        /// Flat (row-major) index of the first offending value.
        index: usize,
        /// The offending value.
        value: f64,
        /// What was expected.
        expected: String,
    },
    /// Action-normalisation statistics were asked for from no actions.
    /// Fix: pass at least one action.
    #[error("cannot compute action normalisation statistics from an empty set of actions")]
    EmptyActionSet,
    /// A file could not be read or written.
    #[error("cannot access {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A JSON file (tokenizer, config, checkpoint metadata) could not be parsed.
    #[error("cannot parse JSON file {path}: {source}")]
    Json {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: serde_json::Error,
    },
    /// The tokenizer file lacks a field or holds an unsupported tokenizer type.
    /// Fix: use the all-MiniLM-L6-v2 `tokenizer.json` that `bash scripts/setup` installs.
    #[error("tokenizer file {path}: {reason}")]
    Tokenizer {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// Pretrained weights are missing, or a tensor in them is missing or misshapen.
    /// Fix: run `bash scripts/setup` (it installs `.deps/minilm`).
    #[error("weights {path}: {reason}")]
    Weights {
        /// The weights file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A burnpack checkpoint could not be saved or loaded.
    #[error("checkpoint {path}: {reason}")]
    Checkpoint {
        /// The checkpoint file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
}

/// Shorthand for results of this crate.
pub type Result<T, E = ModelError> = std::result::Result<T, E>;
