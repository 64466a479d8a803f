//! # odg-hand
//!
//! A dexterous hand loaded from MJCF: kinematic tree, joints and limits, forward kinematics
//! from the 31-D action with analytic Jacobians, link meshes, dense surface points,
//! automatically generated contact candidates, self-collision spheres, and the action ↔
//! MuJoCo `qpos` map. See `docs/HAND.md` for how each piece is built.
//!
//! Where to start:
//! - [`HandModel::try_shadow_default`]: the project's Shadow Hand (gymnasium-robotics MJCF from
//!   `scripts/setup`), root = the `robot0:palm` frame, `q` = its 22 finger joints.
//! - [`HandModel::try_load_mjcf`] with [`HandLoadOptions`]: any MJCF hand.
//! - [`HandModel::forward`] → [`HandPose`]; [`HandModel::point_jacobian`].
//! - [`points`]: surface points, contact candidates, collision spheres.

pub mod bench;
pub mod error;
pub mod kinematics;
pub mod mesh_io;
pub(crate) mod mjcf;
pub mod model;
pub mod points;
pub mod primitives;
pub mod qpos;

pub use error::HandError;
pub use kinematics::HandPose;
pub use mjcf::JointKind;
pub use model::HandModel;
pub use model::{GeomShape, HandJoint, HandLoadOptions, Link, LinkGeom};

use std::path::{Path, PathBuf};

/// The entry file of the gymnasium-robotics Shadow Hand: `reach.xml` holds the hand
/// (`robot.xml`), its defaults, tendons and actuators (`shared.xml`) and mesh assets
/// (`shared_asset.xml`), and nothing else but a floor and marker sites.
pub const SHADOW_ENTRY_FILE: &str = "reach.xml";
/// The Shadow Hand root body: the action's root frame is this body's frame.
pub const SHADOW_ROOT_BODY: &str = "robot0:palm";
/// The Shadow Hand's wrist joints, left out of `q`.
pub const SHADOW_WRIST_JOINTS: [&str; 2] = ["robot0:WRJ1", "robot0:WRJ0"];
/// The root body of the MuJoCo Menagerie Shadow Hand (`right_hand.xml`).
pub const MENAGERIE_ROOT_BODY: &str = "rh_palm";

/// The path of the default Shadow Hand MJCF (it may not exist before `scripts/setup`).
pub fn shadow_default_mjcf_path() -> PathBuf {
    odg_core::paths::shadow_hand_mjcf_dir().join(SHADOW_ENTRY_FILE)
}

/// Load options of the default Shadow Hand.
pub fn shadow_load_options() -> HandLoadOptions {
    HandLoadOptions {
        root_body: Some(SHADOW_ROOT_BODY.into()),
        drop_joints: SHADOW_WRIST_JOINTS.iter().map(|s| s.to_string()).collect(),
    }
}

impl HandModel {
    /// The project's hand: the gymnasium-robotics Shadow Hand installed by `scripts/setup`,
    /// root frame = `robot0:palm`, wrist joints dropped, `q` = the 22 finger joints in MJCF
    /// order (the J1/J0 tendon coupling is not modelled: they are independent joints).
    ///
    /// Fails with [`HandError::MissingDeps`] ("run `bash scripts/setup`") when not installed.
    pub fn try_shadow_default() -> Result<HandModel, HandError> {
        HandModel::try_shadow_from_dir(&odg_core::paths::shadow_hand_mjcf_dir())
    }

    /// The gymnasium-robotics Shadow Hand from its `hand/` asset folder `dir` (the folder
    /// holding `reach.xml`), with the options of [`HandModel::try_shadow_default`].
    pub fn try_shadow_from_dir(dir: &Path) -> Result<HandModel, HandError> {
        let path = dir.join(SHADOW_ENTRY_FILE);
        if !path.is_file() {
            return Err(HandError::MissingDeps {
                what: "the Shadow Hand MJCF (gymnasium-robotics)".into(),
                path,
            });
        }
        HandModel::try_load_mjcf(&path, &shadow_load_options())
    }

    /// The MuJoCo Menagerie Shadow Hand (`right_hand.xml`: `rh_` prefix, root `rh_palm`,
    /// OBJ meshes, tendon-coupled J1/J2 modelled as independent joints).
    pub fn try_load_menagerie_shadow(path: &Path) -> Result<HandModel, HandError> {
        HandModel::try_load_mjcf(
            path,
            &HandLoadOptions {
                root_body: Some(MENAGERIE_ROOT_BODY.into()),
                drop_joints: Vec::new(),
            },
        )
    }
}
