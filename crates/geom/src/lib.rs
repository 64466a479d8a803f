//! # odg-geom
//!
//! Geometry for opendexgrasp, on [`odg_core::Mesh`] (metres, counter-clockwise faces seen from
//! outside):
//!
//! - [`align`]: rigid alignment of two clouds of similar objects (principal axes + ICP).
//! - [`io`]: load OBJ / PLY / STL / glTF by extension ([`io::load_mesh`]); write OBJ and PLY
//!   ([`io::save_mesh`]).
//! - [`validate`](mod@validate): watertightness, manifoldness, degenerate faces, winding, orientation
//!   ([`validate::validate`]), and the repairs (welding, flipping).
//! - [`parts`]: per-face part labels.
//! - [`primitives`]: boxes and icospheres for tests and checks.
//! - [`solid`]: [`try_solid`] → [`Solid`]: inside tests, signed distance (negative inside),
//!   closest point and outward normal, batched in parallel; [`MeshQuery`] for open meshes.
//! - [`sample`]: area-weighted surface sampling, farthest point sampling (seeded).
//! - [`voxel`]: exact voxel-centre occupancy of closed meshes on a global lattice.
//! - [`hull`]: convex hulls as closed meshes.
//! - [`metrics`]: penetration depth, solid intersection volume, contact summary.
//!
//! All lengths are metres; areas m², volumes m³. Only the CLI converts to cm / cm³.

pub mod align;
mod column_index;
pub mod error;
pub mod hull;
pub mod io;
pub mod metrics;
pub mod nearest;
pub mod parts;
pub mod primitives;
pub mod sample;
pub mod sdf_grid;
pub mod solid;
pub mod validate;
pub mod voxel;

pub use error::GeomError;
pub use io::{load_mesh, save_mesh};
pub use parts::PartLabels;
pub use solid::{MeshQuery, Solid, SurfacePoint, try_solid};
pub use validate::{MeshReport, validate};
pub use voxel::{VoxelGrid, voxelise};
