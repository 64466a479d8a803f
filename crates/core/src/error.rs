//! Errors of the core types.

/// Why a core value could not be built.
#[derive(Debug, thiserror::Error)]
pub enum CoreError {
    /// A vector had the wrong number of entries (for example an action that is not 31 long).
    /// Fix: pass `[translation 3, rot6d 6, joints 22]`.
    #[error("{what}: expected {expected} numbers, got {got}")]
    WrongLength {
        what: String,
        expected: usize,
        got: usize,
    },
    /// A value was NaN or infinite. Fix: check the producer of the value.
    #[error("{what}: entry {index} is not finite ({value})")]
    NotFinite {
        what: String,
        index: usize,
        value: f64,
    },
    /// The two 6D rotation columns are (nearly) parallel or zero, so Gram–Schmidt is undefined.
    #[error("6D rotation is degenerate: its two columns are zero or parallel")]
    DegenerateRotation,
    /// A mesh index points past the vertex list, or the mesh is empty.
    #[error("invalid mesh: {0}")]
    InvalidMesh(String),
    /// A grasp file could not be read or parsed.
    #[error("grasp file {path}: {reason}")]
    GraspFile { path: String, reason: String },
}
