//! Errors of scene building and simulation.

use std::path::PathBuf;

/// Why a scene could not be built or a grasp could not be simulated.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A Shadow Hand MJCF file or the mesh folder is absent. Fix: run `bash scripts/setup`.
    #[error("Shadow Hand model file {} not found: run `bash scripts/setup` first", path.display())]
    HandModelMissing { path: PathBuf },
    /// A Shadow Hand MJCF file exists but is not the expected gymnasium-robotics model.
    /// Fix: reinstall with `bash scripts/setup`.
    #[error("Shadow Hand model file {}: {reason}", path.display())]
    HandModel { path: PathBuf, reason: String },
    /// The object mesh cannot be simulated (empty, flat, non-finite, or rejected by MuJoCo).
    /// Fix: pass a closed triangle mesh in metres with a non-zero volume.
    #[error("object mesh cannot be simulated: {reason}")]
    ObjectMesh { reason: String },
    /// MuJoCo rejected the generated scene (a bug in the scene builder or an unusable object).
    #[error("MuJoCo could not compile the {scene} scene: {reason}")]
    Compile { scene: &'static str, reason: String },
    /// A grasp (or its pregrasp / squeeze) has a non-finite number or a degenerate rotation.
    /// Fix: check the producer of the grasp.
    #[error("{what}: {reason}")]
    InvalidGrasp { what: String, reason: String },
    /// The simulation produced non-finite state or MuJoCo raised an instability warning
    /// (bad qpos / qvel / qacc): the grasp is recorded as failed with this error.
    #[error("simulation diverged during {stage}: {reason}")]
    Diverged { stage: String, reason: String },
    /// MuJoCo raised a fatal error (`mju_error`: stack or arena overflow, corrupt data) while
    /// stepping; the grasp is recorded as failed with this error and the run goes on.
    /// Fix: if it recurs, raise the scene arena (`<size memory>`, see docs/SIM.md).
    #[error("MuJoCo fatal error during {stage}: {message}")]
    MujocoFatal { stage: String, message: String },
    /// A configuration value is out of its documented range. Fix: use the documented range.
    #[error("config field {field} = {value}: {expected}")]
    Config {
        field: &'static str,
        value: String,
        expected: &'static str,
    },
    /// The worker thread pool could not be started. Fix: ask for fewer threads.
    #[error("could not start {threads} worker threads: {reason}")]
    ThreadPool { threads: usize, reason: String },
}
