//! Input: the object as the model sees it (a pool id or a mesh file: mesh, face colours and
//! the coloured point cloud) and its three views (rendered, or a folder of PNGs).

use crate::{InferError, Result};
use odg_core::mesh::Mesh;
use odg_render::{ColouredMesh, Image, ObjectView, RenderConfig, object_view};
use std::path::Path;

/// An object ready for the model: mesh (for pictures), face colours, coloured points.
#[derive(Debug, Clone)]
pub struct ObjectInput {
    /// Id (pool id or file stem).
    pub id: String,
    /// The mesh, object frame, metres.
    pub mesh: Mesh,
    /// One colour per face.
    pub face_colours: Vec<[u8; 3]>,
    /// Points `N × [x y z r g b]`, metres / [0, 1].
    pub points: Vec<[f32; 6]>,
    /// Part index per face into `part_names` (empty: no part labels, one part).
    pub face_parts: Vec<u16>,
    pub part_names: Vec<String>,
}

/// Checks every coordinate is finite; the error names the point.
pub fn check_points(what: &str, points: &[[f32; 6]]) -> Result<()> {
    for (i, p) in points.iter().enumerate() {
        if let Some(v) = p.iter().find(|v| !v.is_finite()) {
            return Err(InferError::NonFinitePoint {
                what: what.into(),
                index: i,
                value: *v as f64,
            });
        }
    }
    Ok(())
}

impl ObjectInput {
    /// A built-in pool object with its part-coloured `n`-point cloud (seed 0; the model's
    /// default is 2048).
    pub fn from_pool(id: &str, n: usize) -> Result<ObjectInput> {
        let pool = odg_objects::ObjectPool::builtin();
        let asset = pool.asset(id).map_err(|e| InferError::UnknownObject {
            id: id.into(),
            reason: e.to_string(),
        })?;
        let pc = asset.point_cloud(n, 0);
        let points: Vec<[f32; 6]> = pc
            .points
            .iter()
            .zip(&pc.colours_rgb)
            .map(|(p, c)| {
                [
                    p[0] as f32,
                    p[1] as f32,
                    p[2] as f32,
                    c[0] as f32 / 255.0,
                    c[1] as f32 / 255.0,
                    c[2] as f32 / 255.0,
                ]
            })
            .collect();
        check_points(id, &points)?;
        Ok(ObjectInput {
            id: id.into(),
            face_colours: asset.face_colours(),
            part_names: asset.parts.iter().map(|p| p.name.clone()).collect(),
            face_parts: asset.face_parts,
            mesh: asset.mesh,
            points,
        })
    }

    /// A mesh file (OBJ, PLY, STL, glTF; metres, object frame), `n` surface points by
    /// area-weighted sampling + farthest-point sampling. Uniform grey, one part, unless the
    /// file has a parts sidecar (`<file>.parts.json`, as `objects import --out-dir` and
    /// `objects export` write it): then its part labels, and points in their part's colour as
    /// the pool's are.
    pub fn from_mesh_file(path: &Path, n: usize) -> Result<ObjectInput> {
        let mesh = odg_geom::io::load_mesh(path).map_err(|e| InferError::Mesh {
            path: path.into(),
            reason: e.to_string(),
        })?;
        if mesh.faces.is_empty() {
            return Err(InferError::Mesh {
                path: path.into(),
                reason: "the mesh has no faces; give a triangle mesh (a point cloud cannot be grasped from)".into(),
            });
        }
        let what = path.display().to_string();
        for (i, v) in mesh.vertices.iter().enumerate() {
            if let Some(c) = v.iter().find(|c| !c.is_finite()) {
                return Err(InferError::NonFinitePoint {
                    what: format!("{what} vertex"),
                    index: i,
                    value: *c,
                });
            }
        }
        let samples =
            odg_geom::sample::sample_surface(&mesh, n * 8, 0).map_err(|e| InferError::Mesh {
                path: path.into(),
                reason: e.to_string(),
            })?;
        let sidecar = odg_objects::export::read_sidecar(path, mesh.faces.len()).map_err(|e| {
            InferError::Mesh {
                path: path.into(),
                reason: e.to_string(),
            }
        })?;
        let grey = 0.6f32;
        let colour_of_face = |face: u32| -> [f32; 3] {
            match &sidecar {
                Some(r) => {
                    let c = r.parts[r.face_parts[face as usize] as usize].colour_rgb;
                    c.map(|v| v as f32 / 255.0)
                }
                None => [grey; 3],
            }
        };
        let points: Vec<[f32; 6]> =
            odg_geom::sample::farthest_point_sampling(&samples.points, n, 0)
                .into_iter()
                .map(|i| {
                    let p = samples.points[i];
                    let c = colour_of_face(samples.faces[i]);
                    [p.x as f32, p.y as f32, p.z as f32, c[0], c[1], c[2]]
                })
                .collect();
        check_points(&what, &points)?;
        let (face_parts, part_names, face_colours) = match sidecar {
            Some(r) => (
                r.face_parts.clone(),
                r.parts.iter().map(|p| p.name.clone()).collect(),
                r.face_parts
                    .iter()
                    .map(|&f| r.parts[f as usize].colour_rgb)
                    .collect(),
            ),
            None => (
                Vec::new(),
                Vec::new(),
                vec![[153, 153, 153]; mesh.faces.len()],
            ),
        };
        Ok(ObjectInput {
            id: path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "mesh".into()),
            face_colours,
            mesh,
            points,
            face_parts,
            part_names,
        })
    }
}

/// The three object views (front, side, top) at `size_px`, as `3 × 3 × H × W` floats.
pub fn render_views(object: &ObjectInput, size_px: u32) -> Result<Vec<f32>> {
    let config = RenderConfig::with_size(size_px);
    let meshes = [ColouredMesh {
        mesh: &object.mesh,
        face_colours: object.face_colours.clone(),
    }];
    let mut images = Vec::new();
    for v in ObjectView::ALL {
        images
            .push(object_view(&meshes, v, &config).map_err(|e| InferError::Render(e.to_string()))?);
    }
    Ok(images_to_chw(&images))
}

fn images_to_chw(images: &[Image]) -> Vec<f32> {
    let mut out = Vec::new();
    for img in images {
        let (w, h) = (img.width as usize, img.height as usize);
        for c in 0..3 {
            for y in 0..h {
                for x in 0..w {
                    out.push(img.rgb[(y * w + x) * 3 + c] as f32 / 255.0);
                }
            }
        }
    }
    out
}

/// Reads `dir/{front,side,top}.png`, each `size_px × size_px`.
pub fn load_views(dir: &Path, size_px: u32) -> Result<Vec<f32>> {
    let mut images = Vec::new();
    for v in ObjectView::ALL {
        let path = dir.join(format!("{}.png", v.name()));
        let bytes = std::fs::read(&path).map_err(|e| InferError::Views {
            path: path.clone(),
            reason: format!("{e} (a views folder holds front.png, side.png, top.png)"),
        })?;
        let img = Image::from_png(&bytes, &path.display().to_string()).map_err(|e| {
            InferError::Views {
                path: path.clone(),
                reason: e.to_string(),
            }
        })?;
        if img.width != size_px || img.height != size_px {
            return Err(InferError::Views {
                path,
                reason: format!(
                    "{}×{} pixels; this model takes {size_px}×{size_px}",
                    img.width, img.height
                ),
            });
        }
        images.push(img);
    }
    Ok(images_to_chw(&images))
}
