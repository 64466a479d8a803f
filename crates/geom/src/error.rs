//! Errors of the geometry crate. One variant per cause; each names the mesh (a file path or
//! the label the caller gave an in-memory mesh) and says what was expected.

use std::path::PathBuf;

/// Why a mesh could not be loaded, written, validated or queried.
#[derive(Debug, thiserror::Error)]
pub enum GeomError {
    /// The file name does not end in a mesh extension this crate reads or writes.
    /// Fix: convert the mesh to `.obj`, `.ply`, `.stl`, `.glb` or `.gltf`.
    #[error("{path}: unknown mesh format (extension {extension:?}); expected .obj, .ply, .stl, .glb or .gltf", path = path.display())]
    UnknownFormat { path: PathBuf, extension: String },

    /// The file could not be opened or read. Fix: check the path and its permissions.
    #[error("{path}: cannot read the file", path = path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    /// The file could not be written. Fix: check that the folder exists and is writable.
    #[error("{path}: cannot write the file", path = path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    /// The file's content does not follow its format. `location` says where (a line, a header
    /// field, a byte offset). Fix: re-export the mesh from its source tool.
    #[error("{path}: {location}: {reason}", path = path.display())]
    Parse {
        path: PathBuf,
        location: String,
        reason: String,
    },

    /// A vertex has a NaN or infinite coordinate. Fix: repair the mesh at its source.
    #[error("{what}: vertex {index} is not finite: {value:?}")]
    NonFiniteVertex {
        what: String,
        index: usize,
        value: [f64; 3],
    },

    /// The mesh has no triangles (for example a point cloud, or only lines).
    /// Fix: pass a triangle mesh.
    #[error("{what}: the mesh has no faces")]
    NoFaces { what: String },

    /// A face refers to a vertex that does not exist.
    #[error(
        "{what}: face {face} uses vertex index {index}, but there are only {num_vertices} vertices"
    )]
    IndexOutOfRange {
        what: String,
        face: usize,
        index: i64,
        num_vertices: usize,
    },

    /// A solid (closed, consistently wound surface) was needed but the mesh has boundary or
    /// non-manifold edges. Fix: repair the mesh (close holes), or weld duplicate vertices first
    /// ([`crate::validate::weld_vertices`]) if it is an STL-like triangle soup.
    #[error(
        "{what}: not a closed solid: {boundary_edges} boundary edge(s) (used by one face) and \
         {non_manifold_edges} non-manifold edge(s) (used by three or more faces); every edge must be \
         shared by exactly two faces; first offending edges (vertex pairs): {examples:?}"
    )]
    NotWatertight {
        what: String,
        boundary_edges: usize,
        non_manifold_edges: usize,
        examples: Vec<[u32; 2]>,
    },

    /// Two faces sharing an edge traverse it in the same direction, so the surface has no
    /// consistent inside. Fix: re-orient the faces in a mesh tool.
    #[error(
        "{what}: {count} edge(s) have inconsistent winding (both faces traverse them the same way); first: {examples:?}"
    )]
    InconsistentWinding {
        what: String,
        count: usize,
        examples: Vec<[u32; 2]>,
    },

    /// The surface is closed but its faces point inward (signed volume ≤ 0).
    /// Fix: flip the faces ([`crate::validate::flip_faces`]).
    #[error(
        "{what}: faces point inward (signed volume {signed_volume_m3:e} m³ ≤ 0); expected counter-clockwise faces seen from outside"
    )]
    InwardOrientation { what: String, signed_volume_m3: f64 },

    /// parry refused the mesh topology while building the oriented TriMesh.
    #[error("{what}: the mesh topology was refused: {reason}")]
    Topology { what: String, reason: String },

    /// A numeric argument is out of its allowed range (for example a voxel size ≤ 0).
    #[error("{what}: {reason}")]
    InvalidArgument { what: String, reason: String },

    /// The convex hull of a point set could not be computed (too few or coplanar points).
    #[error("{what}: convex hull failed: {reason}")]
    ConvexHull { what: String, reason: String },
}
