//! Errors of the object pool and the importers.

use std::path::PathBuf;

/// Why an object could not be found, generated or imported.
#[derive(Debug, thiserror::Error)]
pub enum ObjectsError {
    /// An id is not of the form `category/NNN`. Fix: use an id from `objects list`.
    #[error("object id {id:?} is not of the form <category>/<index>, e.g. mug/003")]
    BadId { id: String },
    /// A category name is not built in (nor declared in the manifest being read).
    /// Fix: use one of the listed names or declare the category in the manifest.
    #[error("unknown category {name:?}{}: {known}", context.as_ref().map(|c| format!(" in {c}")).unwrap_or_default())]
    UnknownCategory {
        name: String,
        context: Option<String>,
        known: String,
    },
    /// The instance index is past the category's instance count.
    #[error("{category} has {count} instances (000..{last:03}), so index {index} does not exist", last = count.saturating_sub(1))]
    NoSuchInstance {
        category: String,
        index: usize,
        count: usize,
    },
    /// A pool setting is out of range. Fix: see the field's documentation.
    #[error("pool setting {field} = {value} is invalid: {expected}")]
    BadConfig {
        field: &'static str,
        value: String,
        expected: &'static str,
    },
    /// Meshing a procedural instance failed (a generator bug; report it).
    #[error("meshing {id} failed: {source}")]
    Meshing {
        id: String,
        #[source]
        source: crate::mesher::MesherError,
    },
    /// A generated mesh broke the closed-manifold invariant (a mesher bug; report it).
    #[error("the mesh of {id} is not a closed manifold: {source}")]
    NotClosed {
        id: String,
        #[source]
        source: crate::validate::TopologyError,
    },
    /// A file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A mesh file could not be loaded (unknown format, unreadable, malformed, NaN vertices).
    #[error("cannot load mesh {path}: {reason}")]
    MeshLoad { path: PathBuf, reason: String },
    /// A manifest or metadata file is not valid JSON of the expected shape.
    #[error("{path}: {reason}")]
    Manifest { path: PathBuf, reason: String },
    /// A manifest lists no objects.
    #[error("{path}: the manifest lists no objects; add entries to \"objects\"")]
    EmptyManifest { path: PathBuf },
    /// Two entries share an id.
    #[error(
        "{path}: duplicate object id {id:?} (entries {first} and {second}); ids must be unique"
    )]
    DuplicateId {
        path: PathBuf,
        id: String,
        first: usize,
        second: usize,
    },
    /// Part labels do not match the mesh or the part list.
    #[error("{path}: object {id:?}: {reason}")]
    InconsistentLabels {
        path: PathBuf,
        id: String,
        reason: String,
    },
    /// The mesh's units could not be told from its size. Fix: set `units` explicitly.
    #[error(
        "{path}: cannot tell the units of a mesh whose bounding diagonal is {diagonal} (file units); set \"units\" to \"m\", \"cm\" or \"mm\""
    )]
    AmbiguousUnits { path: PathBuf, diagonal: f64 },
    /// The mesh is too damaged to repair into one solid (no inside found, or the solid is far
    /// smaller than the mesh's bounds suggest).
    #[error("{path}: cannot repair the mesh into a watertight solid: {reason}")]
    Unrepairable { path: PathBuf, reason: String },
}
