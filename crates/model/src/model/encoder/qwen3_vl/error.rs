//! Errors of the Qwen3-VL port: one variant per cause, each saying when it occurs and the fix.

use std::path::PathBuf;

use crate::error::ModelError;

/// Everything that can go wrong reading a Hugging Face Qwen3-VL folder or feeding the port.
#[derive(Debug, thiserror::Error)]
pub enum Qwen3VlError {
    /// A file of the model folder could not be read.
    /// Fix: check the path; the folder must hold `config.json` and the safetensors files.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// `config.json` or `model.safetensors.index.json` is not valid JSON of the expected form.
    /// Fix: use the files exactly as Hugging Face publishes them.
    #[error("cannot parse {path}: {source}")]
    Json {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: serde_json::Error,
    },
    /// A value of `config.json` is outside what this port implements (e.g. an activation other
    /// than `silu`, a RoPE type other than `default`, an `mrope_section` that does not sum to
    /// `head_dim / 2`). Fix: use a Qwen3-VL config; the message names the field.
    #[error("{path}: field `{field}` = {value}: {expected}")]
    UnsupportedConfig {
        /// The config file.
        path: PathBuf,
        /// The dotted field name, e.g. `text_config.hidden_act`.
        field: String,
        /// The value found.
        value: String,
        /// What this port supports.
        expected: String,
    },
    /// The model config (`encoder` of the OpenDexGrasp config) disagrees with the folder's
    /// `config.json`. Fix: make the named field of the model config equal to the file's value
    /// (or point `weights_dir` at the checkpoint the config describes).
    #[error("config mismatch: `encoder.{field}` is {in_model_config} but {path} says {in_file}")]
    ConfigMismatch {
        /// The `config.json` read.
        path: PathBuf,
        /// The field of [`crate::config::Qwen3VlConfig`].
        field: String,
        /// The value in the model config.
        in_model_config: String,
        /// The value in `config.json`.
        in_file: String,
    },
    /// The folder has neither `model.safetensors` nor `model.safetensors.index.json`.
    /// Fix: download the whole Hugging Face repository (safetensors, config.json).
    #[error("no weights in {dir}: expected model.safetensors or model.safetensors.index.json")]
    NoWeights {
        /// The folder.
        dir: PathBuf,
    },
    /// A safetensors file is truncated or its header is invalid.
    /// Fix: download the file again.
    #[error("invalid safetensors file {path}: {reason}")]
    BadSafetensors {
        /// The file.
        path: PathBuf,
        /// What the parser said.
        reason: String,
    },
    /// A tensor the architecture needs is in no weights file.
    /// Fix: check that the checkpoint is a Qwen3-VL one (names as Hugging Face saves them,
    /// `model.language_model.*`, `model.visual.*`) and that every shard is present.
    #[error("tensor `{name}` is missing from {place}")]
    MissingTensor {
        /// The Hugging Face name searched for.
        name: String,
        /// The file (or index) searched.
        place: PathBuf,
    },
    /// A tensor has a shape other than the one `config.json` implies.
    /// Fix: the weights and `config.json` come from different models; use matching files.
    #[error(
        "tensor `{name}` in {path} has shape {found:?}, expected {expected:?} (from config.json)"
    )]
    TensorShape {
        /// The file.
        path: PathBuf,
        /// The tensor name.
        name: String,
        /// The shape in the file.
        found: Vec<usize>,
        /// The shape the config implies.
        expected: Vec<usize>,
    },
    /// A tensor is stored in a dtype other than F32, BF16 or F16.
    /// Fix: convert the checkpoint to one of those (quantised checkpoints are not supported).
    #[error("tensor `{name}` in {path} has dtype {dtype}, expected F32, BF16 or F16")]
    TensorDtype {
        /// The file.
        path: PathBuf,
        /// The tensor name.
        name: String,
        /// The dtype found.
        dtype: String,
    },
    /// An input does not fit the model or the other inputs (shape, token id range, image
    /// token count against `image_grid_thw`). Fix: build the input as its doc comment says.
    #[error("input `{name}`: {reason}")]
    BadInput {
        /// The input's name.
        name: String,
        /// What is wrong, with the values found and expected.
        reason: String,
    },
}

impl From<Qwen3VlError> for ModelError {
    fn from(e: Qwen3VlError) -> Self {
        match e {
            Qwen3VlError::Io { path, source } => ModelError::Io { path, source },
            Qwen3VlError::Json { path, source } => ModelError::Json { path, source },
            Qwen3VlError::UnsupportedConfig { .. } | Qwen3VlError::ConfigMismatch { .. } => {
                ModelError::InvalidConfig {
                    field: "encoder".into(),
                    value: "qwen3-vl".into(),
                    expected: e.to_string(),
                }
            }
            Qwen3VlError::BadInput { name, reason } => ModelError::BadInputShape {
                name,
                found: vec![],
                expected: reason,
            },
            other => ModelError::Weights {
                path: match &other {
                    Qwen3VlError::NoWeights { dir } => dir.clone(),
                    Qwen3VlError::BadSafetensors { path, .. }
                    | Qwen3VlError::TensorShape { path, .. }
                    | Qwen3VlError::TensorDtype { path, .. } => path.clone(),
                    Qwen3VlError::MissingTensor { place, .. } => place.clone(),
                    _ => PathBuf::new(),
                },
                reason: other.to_string(),
            },
        }
    }
}
