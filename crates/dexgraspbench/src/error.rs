//! Errors of the DexGraspBench interoperability layer.

/// Why a DexGraspBench record, file or scene could not be read, built or evaluated.
#[derive(Debug, thiserror::Error)]
pub enum DgbError {
    /// A file could not be opened, read or written. Fix: check the path and permissions.
    #[error("{path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    /// A JSONL line is not valid JSON or lacks a required field.
    /// Fix: each line must be one object with `id`, `object`, `obj_scale`, `obj_pose_xyz_wxyz`,
    /// `pregrasp_qpos`, `grasp_qpos`, `squeeze_qpos` (and optionally `dexgraspbench`).
    #[error("{path}, line {line}: {reason}")]
    JsonLine {
        path: String,
        line: usize,
        reason: String,
    },
    /// A numeric field has the wrong length, a NaN, a zero quaternion or a non-positive scale.
    /// Fix: qpos fields are 29 numbers, `obj_pose` 7 (`xyz wxyz`), `obj_scale` > 0.
    #[error("{what}: field `{field}`: {reason}")]
    BadField {
        what: String,
        field: String,
        reason: String,
    },
    /// A `.npy` file is not in the NumPy format this crate reads (magic, version, header,
    /// dtype, shape or the pickled dict). The reason names the part.
    #[error("{path}: not a readable DexGraspBench .npy: {reason}")]
    Npy { path: String, reason: String },
    /// The pickle stream inside a `.npy` uses an opcode or a global this crate does not
    /// implement (only a dict of strings, floats and float/int NumPy arrays is supported).
    #[error("{path}: unsupported pickle content: {reason}")]
    Pickle { path: String, reason: String },
    /// An object folder lacks its convex pieces or `info/simplified.json`.
    /// Fix: point at a DexGraspBench object folder (`urdf/meshes/convex_piece_*.obj`, `info/simplified.json`).
    #[error("object folder {path}: {reason}")]
    Object { path: String, reason: String },
    /// The hand MJCF lacks a joint, actuator or body the protocol needs.
    #[error("hand model {path}: {reason}")]
    Hand { path: String, reason: String },
    /// MuJoCo refused to parse or compile the scene; `reason` is MuJoCo's message.
    #[error("MuJoCo could not build the scene for {what}: {reason}")]
    MuJoCo { what: String, reason: String },
    /// The peer data folder lacks `grasps.jsonl`, `objects/` or `hand/right_hand.xml`.
    /// Fix: pass the folder that holds them (`../shared/peer/dexgraspbench-example`).
    #[error("peer data folder {path}: {reason}")]
    PeerData { path: String, reason: String },
    /// A protocol configuration value is out of range (zero steps, a negative threshold).
    #[error("protocol config: `{field}` = {value}: {reason}")]
    Config {
        field: String,
        value: String,
        reason: String,
    },
}

impl DgbError {
    pub(crate) fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        DgbError::Io {
            path: path.display().to_string(),
            source,
        }
    }
}
