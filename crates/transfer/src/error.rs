//! Errors of the transfer stage.

/// Everything that can go wrong in demonstrations and transfer.
#[derive(Debug, thiserror::Error)]
pub enum TransferError {
    /// An object id is not in the pool, or its shape could not be built.
    /// Fix: use an id from `opendexgrasp objects list`.
    #[error("object {id}: {reason}")]
    Object { id: String, reason: String },
    /// A configuration value is out of range. Fix: use a value in the stated range.
    #[error("config field `{field}` = {value}: expected {expected}")]
    BadConfig {
        field: &'static str,
        value: String,
        expected: &'static str,
    },
    /// A demonstration file is unreadable or malformed. Fix: follow the format in
    /// `docs/DATASET.md` (demonstration import).
    #[error("demonstration file {path}: {reason}")]
    DemoFile { path: String, reason: String },
    /// Training or evaluating the DeepSDF decoder failed (non-finite loss, no samples).
    #[error("DeepSDF ({what}): {reason}")]
    DeepSdf { what: String, reason: String },
    /// Synthesis, kinematics or simulation failed underneath.
    #[error("{stage}: {reason}")]
    Stage { stage: &'static str, reason: String },
    /// A saved pair decoder (`OUT/decoders/<pair>.json` / `.safetensors`) is unreadable or
    /// inconsistent. Fix: delete both files of that pair; the rerun trains it again.
    #[error(
        "saved DeepSDF decoder {path}: {reason} (delete it and its .safetensors/.json twin to train again)"
    )]
    SavedDecoder { path: String, reason: String },
    /// An output folder was made with other settings (finished pairs would mix them).
    /// Fix: rerun with the folder's settings, or choose another `--out`.
    #[error("{path}: {reason}; rerun with those settings or choose another --out")]
    FolderSettings { path: String, reason: String },
    /// Reading or writing an output file failed.
    #[error("{path}: {reason}")]
    Io { path: String, reason: String },
}

impl TransferError {
    /// An I/O failure on `path`.
    pub(crate) fn io(path: &std::path::Path, e: impl std::fmt::Display) -> Self {
        TransferError::Io {
            path: path.display().to_string(),
            reason: e.to_string(),
        }
    }

    pub(crate) fn stage(stage: &'static str, e: impl std::fmt::Display) -> Self {
        TransferError::Stage {
            stage,
            reason: e.to_string(),
        }
    }
}
