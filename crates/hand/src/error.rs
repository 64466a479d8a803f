//! Errors of hand loading and kinematics.

use std::path::PathBuf;

/// Why a hand could not be loaded or posed.
///
/// Every variant that comes from a file names the file; the `what` fields name the MJCF
/// element and attribute (with its line) so a user can find the problem.
#[derive(Debug, thiserror::Error)]
pub enum HandError {
    /// An installed piece (the Shadow Hand MJCF from `scripts/setup`) is absent.
    /// Fix: run `bash scripts/setup`.
    #[error("{what} not found at {}: run `bash scripts/setup` first", path.display())]
    MissingDeps { what: String, path: PathBuf },
    /// The MJCF file (or a file it includes) could not be read. Fix: check the path.
    #[error("cannot read MJCF file {}", path.display())]
    MjcfRead {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The MJCF file is not well-formed XML. Fix: repair the XML at the given position.
    #[error("MJCF file {} is not well-formed XML: {message}", path.display())]
    MjcfSyntax { path: PathBuf, message: String },
    /// The XML is well-formed but an element or attribute is not valid MJCF for this loader
    /// (a bad number, an unknown default class, an unsupported element, ...).
    /// Fix: correct the named element or attribute.
    #[error("MJCF file {}: {what}: {message}", path.display())]
    MjcfInvalid {
        path: PathBuf,
        what: String,
        message: String,
    },
    /// `<include>` files form a cycle. Fix: remove the recursive include.
    #[error("MJCF file {}: include cycle through {}", path.display(), included.display())]
    IncludeCycle { path: PathBuf, included: PathBuf },
    /// A geom names a mesh asset that no `<mesh>` element defines. Fix: add the asset or fix
    /// the geom's `mesh` attribute.
    #[error("MJCF file {}: geom {geom} uses mesh '{mesh}', which no <mesh> asset defines", path.display())]
    UnknownMesh {
        path: PathBuf,
        geom: String,
        mesh: String,
    },
    /// A mesh file could not be read (missing file, I/O error). Fix: check `meshdir` and the
    /// mesh's `file` attribute.
    #[error("cannot read mesh file {}", path.display())]
    MeshRead {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A mesh file was read but is unusable: unknown format, parse error, NaN vertices, no
    /// faces, an index out of range. Fix: repair or re-export the mesh.
    #[error("mesh file {}: {message}", path.display())]
    MeshInvalid { path: PathBuf, message: String },
    /// The body chosen as the hand root does not exist. Fix: pass one of the listed bodies.
    #[error("MJCF file {}: no body named '{name}' to use as the hand root (bodies: {available})", path.display())]
    RootBodyNotFound {
        path: PathBuf,
        name: String,
        available: String,
    },
    /// A joint listed to be dropped does not exist in the model. Fix: check the name.
    #[error("MJCF file {}: joint '{name}' listed in drop_joints does not exist", path.display())]
    UnknownDroppedJoint { path: PathBuf, name: String },
    /// A joint of the hand subtree is of a type this loader cannot put in `q` (free, ball).
    /// Fix: drop it with `drop_joints`, or choose a root below it.
    #[error("MJCF file {}: joint '{name}' of type {kind} cannot be a hand joint (only hinge and slide)", path.display())]
    UnsupportedJoint {
        path: PathBuf,
        name: String,
        kind: String,
    },
    /// A joint vector's length differs from the hand's joint count (or a 31-D action, with
    /// its 22 joints, was given to a hand with another count). Fix: pass one value per joint
    /// of `q`; for hands without 22 joints use the `(root pose, joints)` entry points.
    #[error("the hand has {hand} joints, but {given} joint values were given")]
    JointCountMismatch { hand: usize, given: usize },
    /// A joint value or root pose was NaN or infinite, or the 6D rotation was degenerate.
    #[error("invalid hand pose input: {0}")]
    InvalidInput(String),
    /// An action could not be decoded.
    #[error(transparent)]
    Core(#[from] odg_core::CoreError),
}
