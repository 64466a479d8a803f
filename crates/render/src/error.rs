//! Errors of rendering.

/// Why a view could not be rendered.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The scene has no triangle to draw. Fix: pass at least one mesh with faces.
    #[error("nothing to render: the scene has no faces")]
    EmptyScene,
    /// A vertex coordinate is NaN or infinite. Fix: check the pose or mesh that produced it.
    #[error("mesh {mesh}: vertex {vertex} is not finite: {value:?}")]
    NonFiniteVertex {
        mesh: usize,
        vertex: usize,
        value: [f64; 3],
    },
    /// A face indexes past the vertex list. Fix: build meshes with `Mesh::try_new`.
    #[error("mesh {mesh}: face {face} indexes past its {vertices} vertices")]
    BadFaceIndex {
        mesh: usize,
        face: usize,
        vertices: usize,
    },
    /// The per-face colours do not match the faces. Fix: one colour per face.
    #[error("mesh {mesh}: {colours} face colours for {faces} faces")]
    ColourCountMismatch {
        mesh: usize,
        colours: usize,
        faces: usize,
    },
    /// A configuration value is out of range.
    #[error("render config `{field}` = {value}: expected {expected}")]
    BadConfig {
        field: &'static str,
        value: String,
        expected: &'static str,
    },
    /// The camera is degenerate (zero view direction, up parallel to it, zero extent).
    #[error("degenerate camera: {0}")]
    BadCamera(String),
    /// PNG encoding or writing failed.
    #[error("PNG {path}: {reason}")]
    Png { path: String, reason: String },
}
