//! Errors of grasp synthesis.

/// Why a synthesis step could not run.
#[derive(Debug, thiserror::Error)]
pub enum SynthError {
    /// The hand model could not evaluate an action (a degenerate 6D rotation, a NaN).
    /// Fix: canonicalise the action; the optimiser does so after every step.
    #[error("hand kinematics failed for {what}: {reason}")]
    Kinematics { what: String, reason: String },
    /// A configuration value is outside its allowed range.
    /// Fix: use a value in the range the message names.
    #[error("synthesis config field `{field}` = {value}: expected {expected}")]
    BadConfig {
        field: &'static str,
        value: String,
        expected: &'static str,
    },
    /// The object mesh is unusable for synthesis (no faces, a degenerate hull).
    /// Fix: check the mesh (it must be a closed solid with a non-flat hull).
    #[error("object {object}: {reason}")]
    BadObject { object: String, reason: String },
    /// The hand description lacks a part the energies need (no contact candidates, no spheres).
    /// Fix: use a hand model with contact candidates and collision spheres.
    #[error("hand geometry: {0}")]
    BadHand(String),
    /// A shard could not be written or read.
    /// Fix: check the output folder is writable and the file is a shard this version wrote.
    #[error("shard {path}: {reason}")]
    Shard { path: String, reason: String },
}
