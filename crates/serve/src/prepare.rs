//! Turns a request's object (pool id, uploaded mesh, or point cloud) and optional views into
//! what the model takes, with every bad input answered as an [`ApiError`] naming its field.

use std::io::Write;
use std::sync::Arc;

use base64::Engine;
use odg_core::math::Point3;
use odg_core::mesh::Mesh;
use odg_geom::solid::Solid;
use odg_infer::{InferError, ObjectInput};

use crate::api::{MeshFormat, MeshUpload, ObjectSpec, ViewsSpec};
use crate::error::ApiError;

/// An object ready for the model, with its views and (when it is closed) its solid.
#[derive(Debug)]
pub struct Prepared {
    /// Mesh, colours, model points.
    pub input: ObjectInput,
    /// Rendered views `3 × 3 × H × W`.
    pub views: Vec<f32>,
    /// The solid for penetration depth; `None` for open meshes and point clouds.
    pub solid: Option<Solid>,
    /// `builtin`, `mesh` or `points`.
    pub source: &'static str,
}

/// Fewest points a point-cloud upload may have.
pub const MIN_UPLOAD_POINTS: usize = 16;

/// Limits that apply while preparing.
#[derive(Debug, Clone, Copy)]
pub struct PrepareLimits {
    /// Points the model takes.
    pub num_points: usize,
    /// Views' side in pixels.
    pub view_size_px: u32,
    /// Largest mesh upload in bytes (decoded).
    pub max_mesh_bytes: usize,
    /// Largest point-cloud upload.
    pub max_points: usize,
}

/// Checks that exactly one of `id`, `mesh`, `points` is set.
pub fn check_one_object(spec: &ObjectSpec) -> Result<(), ApiError> {
    let set = [
        spec.id.is_some(),
        spec.mesh.is_some(),
        spec.points.is_some(),
    ]
    .iter()
    .filter(|s| **s)
    .count();
    if set != 1 {
        return Err(ApiError::bad(
            "object",
            format!(
                "{set} of id, mesh, points given; give exactly one: {{\"id\": \"mug/000\"}}, {{\"mesh\": {{\"format\": \"obj\", \"text\": \"...\"}}}} or {{\"points\": [[x, y, z, r, g, b], ...]}}"
            ),
        ));
    }
    Ok(())
}

/// A built-in pool object: meshed, sampled, rendered, solid built.
pub fn prepare_builtin(id: &str, limits: &PrepareLimits) -> Result<Prepared, ApiError> {
    let input = ObjectInput::from_pool(id, limits.num_points).map_err(|e| match e {
        InferError::UnknownObject { .. } => ApiError::not_found(
            "object.id",
            format!("{e}; GET /v1/objects lists the built-in ids"),
        ),
        other => ApiError::internal(format!("preparing built-in object {id:?}: {other}")),
    })?;
    let views = odg_infer::render_views(&input, limits.view_size_px)
        .map_err(|e| ApiError::internal(format!("rendering the views of {id:?}: {e}")))?;
    let solid = odg_geom::solid::try_solid(&input.mesh, id).ok();
    Ok(Prepared {
        input,
        views,
        solid,
        source: "builtin",
    })
}

/// An uploaded mesh: decoded, size-checked, read by `odg-geom` (through a temporary file of
/// the right extension, the readers' entry point), sampled and rendered.
pub fn prepare_mesh(
    upload: &MeshUpload,
    limits: &PrepareLimits,
    views: Option<&ViewsSpec>,
) -> Result<Prepared, ApiError> {
    let bytes: Vec<u8> = match (&upload.text, &upload.base64) {
        (Some(t), None) => {
            check_mesh_size(t.len(), limits)?;
            t.as_bytes().to_vec()
        }
        (None, Some(b)) => {
            // base64 is 4/3 of the bytes: refuse before decoding a huge string.
            check_mesh_size(b.len() / 4 * 3, limits)?;
            base64::engine::general_purpose::STANDARD
                .decode(b.trim())
                .map_err(|e| {
                    ApiError::bad(
                        "object.mesh.base64",
                        format!("not valid base64 (standard alphabet, padded): {e}"),
                    )
                })?
        }
        _ => {
            return Err(ApiError::bad(
                "object.mesh",
                "give exactly one of text (the file's text) or base64 (the file's bytes)",
            ));
        }
    };
    check_mesh_size(bytes.len(), limits)?;
    let ext = match upload.format {
        MeshFormat::Obj => "obj",
        MeshFormat::Ply => "ply",
    };
    let name = upload.name.clone().unwrap_or_else(|| "upload".into());
    if name.is_empty() || name.len() > 64 || name.chars().any(|c| c.is_control()) {
        return Err(ApiError::bad(
            "object.mesh.name",
            "expected 1 to 64 printable characters",
        ));
    }
    let dir = tempfile::tempdir()
        .map_err(|e| ApiError::internal(format!("creating a temporary folder: {e}")))?;
    let path = dir.path().join(format!("upload.{ext}"));
    std::fs::File::create(&path)
        .and_then(|mut f| f.write_all(&bytes))
        .map_err(|e| {
            ApiError::internal(format!("writing the upload to {}: {e}", path.display()))
        })?;
    let mut input = ObjectInput::from_mesh_file(&path, limits.num_points).map_err(|e| match e {
        InferError::Mesh { reason, .. } => {
            ApiError::bad("object.mesh", format!("the {ext} upload: {reason}"))
        }
        InferError::NonFinitePoint { index, value, .. } => ApiError::bad(
            "object.mesh",
            format!(
                "the {ext} upload: vertex {index} has a non-finite coordinate {value}; every coordinate must be a finite number of metres"
            ),
        ),
        other => ApiError::bad("object.mesh", format!("the {ext} upload: {other}")),
    })?;
    input.id = name;
    let solid = odg_geom::solid::try_solid(&input.mesh, &input.id).ok();
    let views = match views {
        Some(v) => decode_views(v, limits.view_size_px)?,
        None => odg_infer::render_views(&input, limits.view_size_px)
            .map_err(|e| ApiError::bad("object.mesh", format!("rendering its views: {e}")))?,
    };
    Ok(Prepared {
        input,
        views,
        solid,
        source: "mesh",
    })
}

fn check_mesh_size(len: usize, limits: &PrepareLimits) -> Result<(), ApiError> {
    if len > limits.max_mesh_bytes {
        return Err(ApiError::too_large(
            "object.mesh",
            format!(
                "the mesh upload is {len} bytes; this service takes at most {} bytes",
                limits.max_mesh_bytes
            ),
        ));
    }
    Ok(())
}

/// A coloured point cloud: checked (finite coordinates, colours in [0, 1]), resampled to the
/// model's count; its views are rendered from the points drawn as octahedra (a stand-in for
/// camera images, which a point cloud does not carry) unless the request gives views.
pub fn prepare_points(
    points: &[[f64; 6]],
    limits: &PrepareLimits,
    views: Option<&ViewsSpec>,
) -> Result<Prepared, ApiError> {
    if points.len() > limits.max_points {
        return Err(ApiError::too_large(
            "object.points",
            format!(
                "{} points; this service takes at most {}",
                points.len(),
                limits.max_points
            ),
        ));
    }
    if points.len() < MIN_UPLOAD_POINTS {
        return Err(ApiError::bad(
            "object.points",
            format!(
                "{} points; give at least {MIN_UPLOAD_POINTS} points [x, y, z, r, g, b]",
                points.len()
            ),
        ));
    }
    for (i, p) in points.iter().enumerate() {
        for (k, v) in p.iter().enumerate() {
            if !v.is_finite() {
                return Err(ApiError::bad(
                    &format!("object.points[{i}][{k}]"),
                    format!(
                        "{v} is not a finite number; every coordinate and colour must be finite"
                    ),
                ));
            }
            if k >= 3 && !(0.0..=1.0).contains(v) {
                return Err(ApiError::bad(
                    &format!("object.points[{i}][{k}]"),
                    format!("colour {v} outside [0, 1]"),
                ));
            }
        }
        if p[..3].iter().any(|v| v.abs() > 10.0) {
            return Err(ApiError::bad(
                &format!("object.points[{i}]"),
                "a coordinate beyond 10 m; points are metres in the object frame",
            ));
        }
    }
    let n = limits.num_points;
    let chosen: Vec<usize> = if points.len() > n {
        let xyz: Vec<Point3> = points
            .iter()
            .map(|p| Point3::new(p[0], p[1], p[2]))
            .collect();
        odg_geom::sample::farthest_point_sampling(&xyz, n, 0)
    } else {
        (0..n).map(|i| i % points.len()).collect()
    };
    let model_points: Vec<[f32; 6]> = chosen
        .iter()
        .map(|&i| points[i].map(|v| v as f32))
        .collect();
    let (mesh, face_colours) = splat_mesh(points);
    let input = ObjectInput {
        id: "points".into(),
        mesh,
        face_colours,
        points: model_points,
        face_parts: Vec::new(),
        part_names: Vec::new(),
    };
    let views = match views {
        Some(v) => decode_views(v, limits.view_size_px)?,
        None => odg_infer::render_views(&input, limits.view_size_px)
            .map_err(|e| ApiError::bad("object.points", format!("rendering its views: {e}")))?,
    };
    Ok(Prepared {
        input,
        views,
        solid: None,
        source: "points",
    })
}

/// Each point as an octahedron of radius 1 % of the cloud's bounding-box diagonal (at least
/// 1 mm), in the point's colour: what the renderer draws for a point cloud.
fn splat_mesh(points: &[[f64; 6]]) -> (Mesh, Vec<[u8; 3]>) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let diag = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f64>().sqrt();
    let r = (diag * 0.01).max(1e-3);
    let dirs = [
        [r, 0.0, 0.0],
        [-r, 0.0, 0.0],
        [0.0, r, 0.0],
        [0.0, -r, 0.0],
        [0.0, 0.0, r],
        [0.0, 0.0, -r],
    ];
    // Outward (counter-clockwise) faces of the octahedron over its six tips.
    let tris: [[u32; 3]; 8] = [
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    let mut vertices = Vec::with_capacity(points.len() * 6);
    let mut faces = Vec::with_capacity(points.len() * 8);
    let mut colours = Vec::with_capacity(points.len() * 8);
    for p in points {
        let base = vertices.len() as u32;
        for d in dirs {
            vertices.push([p[0] + d[0], p[1] + d[1], p[2] + d[2]]);
        }
        let c = [
            (p[3] * 255.0).round() as u8,
            (p[4] * 255.0).round() as u8,
            (p[5] * 255.0).round() as u8,
        ];
        for t in tris {
            faces.push([base + t[0], base + t[1], base + t[2]]);
            colours.push(c);
        }
    }
    (Mesh { vertices, faces }, colours)
}

/// Decodes the three base64 PNG views and checks their size (through `odg_infer::load_views`
/// on a temporary folder, so the checks are the CLI's).
pub fn decode_views(v: &ViewsSpec, size_px: u32) -> Result<Vec<f32>, ApiError> {
    let dir = tempfile::tempdir()
        .map_err(|e| ApiError::internal(format!("creating a temporary folder: {e}")))?;
    for (name, b64) in [("front", &v.front), ("side", &v.side), ("top", &v.top)] {
        let field = format!("views.{name}");
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(b64.trim())
            .map_err(|e| ApiError::bad(&field, format!("not valid base64: {e}")))?;
        std::fs::write(dir.path().join(format!("{name}.png")), bytes)
            .map_err(|e| ApiError::internal(format!("writing a view: {e}")))?;
    }
    odg_infer::load_views(dir.path(), size_px).map_err(|e| match e {
        InferError::Views { path, reason } => {
            let name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            ApiError::bad(&format!("views.{name}"), reason)
        }
        other => ApiError::bad("views", other.to_string()),
    })
}

/// A cache of prepared built-in objects (meshing and rendering take seconds).
#[derive(Debug, Default)]
pub struct ObjectCache {
    entries: std::sync::Mutex<std::collections::HashMap<String, Arc<Prepared>>>,
}

impl ObjectCache {
    /// The prepared built-in object `id`, prepared on first use. Two first requests at once
    /// may both prepare it; the results are identical (deterministic) and one is kept.
    pub fn get(&self, id: &str, limits: &PrepareLimits) -> Result<Arc<Prepared>, ApiError> {
        if let Some(p) = self.lock().get(id) {
            return Ok(p.clone());
        }
        let p = Arc::new(prepare_builtin(id, limits)?);
        Ok(self.lock().entry(id.to_string()).or_insert(p).clone())
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, std::collections::HashMap<String, Arc<Prepared>>> {
        // A panic while holding the lock cannot leave a half-written entry (insert is one
        // call), so a poisoned lock's data is still sound.
        self.entries.lock().unwrap_or_else(|p| p.into_inner())
    }
}
