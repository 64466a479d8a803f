//! Errors of the dataset stage.

use std::path::PathBuf;

/// Why a dataset step failed.
#[derive(Debug, thiserror::Error)]
pub enum DataError {
    /// A file or folder could not be read or written. Fix: check the path and permissions.
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A Parquet file could not be written or read, or has another schema.
    /// Fix: the file must be one this version wrote (see docs/DATASET.md).
    #[error("Parquet {path}: {reason}")]
    Parquet { path: PathBuf, reason: String },
    /// A JSON file (manifest, annotation line) is malformed.
    #[error("{path}: {reason}")]
    Json { path: PathBuf, reason: String },
    /// The hand model could not be loaded (run `bash scripts/setup`).
    #[error("hand model: {0}")]
    Hand(String),
    /// An object of a shard is not in the pool, or its mesh is unusable.
    #[error("object {object}: {reason}")]
    Object { object: String, reason: String },
    /// An input folder is missing or holds nothing usable.
    #[error("{path}: {reason}")]
    BadInput { path: PathBuf, reason: String },
    /// An option is out of range.
    #[error("option `{field}` = {value}: expected {expected}")]
    BadOption {
        field: &'static str,
        value: String,
        expected: &'static str,
    },
}

impl DataError {
    pub(crate) fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> DataError {
        let path = path.into();
        move |source| DataError::Io { path, source }
    }
}
