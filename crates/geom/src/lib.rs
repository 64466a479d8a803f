//! # odg-geom
//!
//! Geometry for opendexgrasp, on [`odg_core::Mesh`] (metres, counter-clockwise faces seen from
//! outside):
//!
//! - [`io`]: load OBJ / PLY / STL / glTF by extension ([`io::load_mesh`]); write OBJ and PLY
//!   ([`io::save_mesh`]).
//! - [`validate`]: watertightness, manifoldness, degenerate faces, winding, orientation
//!   ([`validate::validate`]), and the repairs (welding, flipping).
//! - [`parts`]: per-face part labels.
//! - [`primitives`]: boxes and icospheres for tests and checks.
//!
//! All lengths are metres; areas m², volumes m³. Only the CLI converts to cm / cm³.

pub mod error;
pub mod io;
pub mod parts;
pub mod primitives;
pub mod validate;

pub use error::GeomError;
pub use io::{load_mesh, save_mesh};
pub use parts::PartLabels;
pub use validate::{MeshReport, validate};
