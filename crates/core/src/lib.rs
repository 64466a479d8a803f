//! # odg-core
//!
//! The small set of types every opendexgrasp stage speaks: scalar and pose aliases
//! ([`math`]), the 6D rotation ([`rotation`]), the 31-D grasp action ([`action`]), plain
//! triangle meshes ([`mesh`]) and the grasp JSON file ([`grasp_file`]).
//!
//! Conventions (fixed once, used everywhere):
//! - SI units inside the code: metres, radians, kilograms, seconds.
//! - Right-handed frames, z up for objects in their canonical frame; a grasp is expressed in
//!   the object's frame.
//! - 6D rotation = the first two columns of the rotation matrix (Zhou et al. 2019), decoded
//!   by Gram–Schmidt. Quaternions, where stored, are `wxyz` ([`math::QuatWxyz`]).
//! - Joint order: the MJCF order of the hand's 22 finger joints.

pub mod action;
pub mod digest;
pub mod error;
pub mod grasp_file;
pub mod math;
pub mod mesh;
pub mod paths;
pub mod rotation;

pub use action::{ACTION_DIM, GraspAction, NUM_FINGER_JOINTS};
pub use error::CoreError;
pub use mesh::Mesh;
pub use rotation::Rot6d;
