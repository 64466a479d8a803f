//! Errors of the evaluation harness.

use std::path::PathBuf;

/// Everything that can go wrong in `odg-eval`.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// The split name is not one of the six accepted ones. Fix: pass one of them.
    #[error(
        "unknown split {0:?}: expected func-seen, func-unseen, nonfunc-seen, nonfunc-unseen, all or reserve"
    )]
    UnknownSplit(String),
    /// A file could not be read or written. Fix: check the path and permissions.
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A line of an instructions file is not a valid instruction object. Fix: one JSON object a
    /// line with "category", "instruction" and one of "target_part" / "target_role": "use".
    #[error("{path}: line {line}: {reason}")]
    BadInstructionLine {
        path: PathBuf,
        line: usize,
        reason: String,
    },
    /// A line of a results file is not a sample record (the file was edited or truncated
    /// other than at its last line). Fix: delete the line or the file.
    #[error("{path}: line {line}: not a sample record: {reason}")]
    BadResultLine {
        path: PathBuf,
        line: usize,
        reason: String,
    },
    /// A results folder was given to the report with no `results.jsonl` in it. Fix: pass a
    /// folder written by `opendexgrasp eval`.
    #[error("{0}: no results.jsonl (pass a folder written by `opendexgrasp eval --out DIR`)")]
    NoResults(PathBuf),
    /// The object pool or an object could not be built. Fix: see the reason.
    #[error("object {id}: {reason}")]
    Object { id: String, reason: String },
    /// The Shadow Hand could not be loaded. Fix: run `bash scripts/setup`.
    #[error("loading the Shadow Hand (run bash scripts/setup): {0}")]
    Hand(String),
    /// The output folder holds results of a run with other settings (model, trials, seed,
    /// squeeze). Fix: use a new --out folder, or the same settings to resume.
    #[error(
        "{path}: this folder holds a run with {found}; this run has {expected} (use another --out, or the same settings to resume)"
    )]
    RunMismatch {
        path: PathBuf,
        found: String,
        expected: String,
    },
    /// The VLM judge could not be set up (bad endpoint settings, view size). Fix: see the
    /// reason.
    #[error("VLM judge: {0}")]
    Judge(String),
    /// The number of trials is outside 1..=256. Fix: pass a count in that range.
    #[error("--trials {0}: expected 1 to 256 grasps per sample")]
    BadTrials(usize),
}

/// Result alias.
pub type Result<T> = std::result::Result<T, EvalError>;
