//! Errors of the baselines.

/// Everything that can go wrong in `odg-baselines` (Affordance + Optimization).
#[derive(Debug, thiserror::Error)]
pub enum BaselineError {
    /// A setting is outside its range. Fix: use a value in the range named.
    #[error("affordance-optimization config: {field} = {value}: expected {expected}")]
    BadConfig {
        field: &'static str,
        value: String,
        expected: &'static str,
    },
    /// The affordance does not match the points (length), or a value is not a finite number
    /// in [0, 1]. Fix: pass one affordance value in [0, 1] per object point.
    #[error("object {object}: affordance {reason}")]
    BadAffordance { object: String, reason: String },
    /// The object's points are empty or not finite. Fix: pass finite surface points.
    #[error("object {object}: {reason}")]
    BadObject { object: String, reason: String },
    /// Forward kinematics failed for a configuration (a broken hand model or a NaN).
    #[error("hand kinematics: {0}")]
    Kinematics(String),
    /// The grasp source could not load or run the model. Fix: see the reason.
    #[error("{0}")]
    Model(String),
    /// The retrieval baseline's data folder or objects could not be read. Fix: see the reason.
    #[error("retrieval: {0}")]
    Retrieval(String),
}

impl BaselineError {
    /// A retrieval error with its reason.
    pub(crate) fn msg(reason: impl Into<String>) -> Self {
        BaselineError::Retrieval(reason.into())
    }
}

/// Result alias.
pub type Result<T> = std::result::Result<T, BaselineError>;
