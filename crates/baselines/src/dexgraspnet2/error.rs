//! Errors of the DexGraspNet 2.0* baseline.

use std::path::PathBuf;

/// Result alias of this module.
pub type Result<T> = std::result::Result<T, Dgn2Error>;

/// What can go wrong building, training, loading or sampling DexGraspNet 2.0*.
#[derive(Debug, thiserror::Error)]
pub enum Dgn2Error {
    /// A configuration field is out of range (on `validate`, i.e. before building a model or
    /// training). Fix: set the field as the message says.
    #[error("DexGraspNet 2.0* config: {field} = {value}, expected {expected}")]
    InvalidConfig {
        /// The field (dotted path).
        field: String,
        /// Its value.
        value: String,
        /// What is accepted.
        expected: String,
    },
    /// A training example or a sampling input has the wrong shape or a non-finite value.
    /// Fix: rebuild the dataset or pass the input the message names.
    #[error("{what}: {reason}")]
    BadInput {
        /// The input (example index and field, or the argument).
        what: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The dataset has no usable training example (no `train` rows with instructions).
    /// Fix: build the dataset from annotated OpenDex-Scale shards (`opendexgrasp dataset build`).
    #[error("dataset {path}: {reason}")]
    NoTrainingData {
        /// The dataset folder.
        path: PathBuf,
        /// Why nothing could be used.
        reason: String,
    },
    /// A checkpoint folder is missing a file, or its files do not fit together (another
    /// format, another configuration). Fix: pass a folder written by `baseline train --method dgn2`.
    #[error("DexGraspNet 2.0* checkpoint {path}: {reason}")]
    Checkpoint {
        /// The file or folder.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A resume found a checkpoint made with other settings or other data. Fix: use a fresh
    /// `--out` folder or the original settings.
    #[error("cannot resume from {path}: {reason}")]
    ResumeMismatch {
        /// The checkpoint folder.
        path: PathBuf,
        /// What differs.
        reason: String,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// The model crate failed (MiniLM weights missing: run `bash scripts/setup`).
    #[error(transparent)]
    Model(#[from] odg_model::ModelError),
    /// The trainer crate's parameter IO failed.
    #[error(transparent)]
    Train(#[from] odg_train::TrainError),
    /// The dataset could not be read.
    #[error(transparent)]
    Data(#[from] odg_data::DataError),
}

impl Dgn2Error {
    /// A closure making [`Dgn2Error::Io`] for `path`.
    pub fn io(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> Dgn2Error + '_ {
        move |source| Dgn2Error::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}
