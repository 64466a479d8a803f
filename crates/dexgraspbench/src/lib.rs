//! # odg-dexgraspbench
//!
//! Interoperability with DexGraspBench (the MuJoCo benchmark of the BODex authors):
//!
//! - [`qpos`]: its 29-number Shadow Hand qpos ↔ this project's 31-D [`odg_core::GraspAction`];
//! - [`record`] and [`npy`]: its grasp records (the peer-example JSONL, and the `.npy` pickled
//!   dict `obj_path`, `obj_scale`, `obj_pose`, `pregrasp_qpos`, `grasp_qpos`, `squeeze_qpos`);
//! - [`scene`], [`config`], [`protocol`]: its six-direction MuJoCo evaluation, reimplemented
//!   (real MuJoCo through `mujoco-rs`), with the shared-approach speed-up;
//! - [`agreement`]: running it over a peer data folder and comparing with the peer's verdicts;
//! - [`convert`]: its records ↔ this project's grasp file (`peer import` / `peer export`).

pub mod agreement;
pub mod config;
pub mod convert;
pub mod error;
pub mod npy;
pub mod protocol;
pub mod qpos;
pub mod record;
pub mod scene;

pub use agreement::{
    AgreementReport, Confusion, PeerData, RunOptions, compare_with_peer, evaluate_grasps, run_batch,
};
pub use config::{ApproachMode, Direction, PieceOrder, ProtocolConfig, SettledStop};
pub use convert::{ImportedGroup, grasp_file_to_records, records_to_grasp_files};
pub use error::DgbError;
pub use protocol::{Evaluator, HoldTrajectories, Verdict};
pub use qpos::{DGB_JOINT_ORDER, QPOS_DIM, QposMapping};
pub use record::{GraspRecord, JsonlRecord, PeerVerdict};
pub use scene::{DgbScene, ObjectAssets};
