//! The rasteriser: orthographic camera, z-buffer, flat Lambert + ambient shading,
//! `supersample²` samples per pixel averaged (box filter).
//!
//! Determinism: every step is f64 arithmetic in a fixed order (meshes, then faces, then
//! pixels row by row); a depth tie keeps the first triangle drawn.

use crate::error::RenderError;
use crate::image::Image;
use nalgebra::{Point3, Vector3};
use odg_core::Mesh;
use serde::{Deserialize, Serialize};

/// A mesh with one sRGB colour per face.
#[derive(Clone, Debug)]
pub struct ColouredMesh<'a> {
    /// The mesh, in the scene frame (metres).
    pub mesh: &'a Mesh,
    /// One colour per face.
    pub face_colours: Vec<[u8; 3]>,
}

impl<'a> ColouredMesh<'a> {
    /// Every face in one colour.
    pub fn uniform(mesh: &'a Mesh, rgb: [u8; 3]) -> Self {
        ColouredMesh {
            mesh,
            face_colours: vec![rgb; mesh.faces.len()],
        }
    }
}

/// An orthographic camera looking at `target` from direction `towards_eye`.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    /// The point at the image centre, scene frame, metres.
    pub target: Point3<f64>,
    /// Unit-able vector from the target towards the eye (the view looks along its negative).
    pub towards_eye: Vector3<f64>,
    /// Approximate up direction of the image (made orthogonal to the view direction).
    pub up: Vector3<f64>,
    /// Half the side of the square seen, metres.
    pub half_extent_m: f64,
}

impl Camera {
    /// Orthonormal `(right, up, back)` of the image, back pointing towards the eye.
    pub fn try_basis(&self) -> Result<[Vector3<f64>; 3], RenderError> {
        let back = self.towards_eye.try_normalize(1e-12).ok_or_else(|| {
            RenderError::BadCamera(format!("view direction {:?} is zero", self.towards_eye))
        })?;
        let right = self.up.cross(&back).try_normalize(1e-9).ok_or_else(|| {
            RenderError::BadCamera(format!(
                "up {:?} is parallel to the view direction",
                self.up
            ))
        })?;
        let up = back.cross(&right);
        if !(self.half_extent_m.is_finite() && self.half_extent_m > 0.0) {
            return Err(RenderError::BadCamera(format!(
                "half extent {} m, expected a positive number",
                self.half_extent_m
            )));
        }
        Ok([right, up, back])
    }
}

/// Rendering settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RenderConfig {
    /// Output width and height, pixels (square). Default 128 (model input); the annotator
    /// uses 448. Range 8–4096.
    pub size_px: u32,
    /// Samples per pixel along each axis (anti-aliasing); 1 disables it. Default 2. Range 1–4.
    pub supersample: u32,
    /// Background colour. Default white.
    pub background_rgb: [u8; 3],
    /// Ambient share of the colour. Default 0.35.
    pub ambient: f64,
    /// Diffuse share (× |n·l|). Default 0.65.
    pub diffuse: f64,
    /// Light direction in the camera frame `(right, up, back)`, towards the light; default
    /// from the upper left behind the eye `(-0.4, 0.5, 1.0)`.
    pub light_in_camera: [f64; 3],
}

impl Default for RenderConfig {
    fn default() -> Self {
        RenderConfig {
            size_px: 128,
            supersample: 2,
            background_rgb: [255, 255, 255],
            ambient: 0.35,
            diffuse: 0.65,
            light_in_camera: [-0.4, 0.5, 1.0],
        }
    }
}

impl RenderConfig {
    /// `size_px` set, the rest default.
    pub fn with_size(size_px: u32) -> Self {
        RenderConfig {
            size_px,
            ..Default::default()
        }
    }

    /// Checks every field's range.
    pub fn validate(&self) -> Result<(), RenderError> {
        let bad = |field, value: String, expected| {
            Err(RenderError::BadConfig {
                field,
                value,
                expected,
            })
        };
        if !(8..=4096).contains(&self.size_px) {
            return bad("size_px", self.size_px.to_string(), "8 to 4096");
        }
        if !(1..=4).contains(&self.supersample) {
            return bad("supersample", self.supersample.to_string(), "1 to 4");
        }
        for (f, v) in [("ambient", self.ambient), ("diffuse", self.diffuse)] {
            if !(0.0..=1.0).contains(&v) {
                return bad(f, v.to_string(), "0 to 1");
            }
        }
        if Vector3::from(self.light_in_camera).norm() < 1e-9
            || self.light_in_camera.iter().any(|v| !v.is_finite())
        {
            return bad(
                "light_in_camera",
                format!("{:?}", self.light_in_camera),
                "a finite non-zero vector",
            );
        }
        Ok(())
    }
}

/// Renders `meshes` through `camera`.
///
/// Errors: an invalid config or camera, no faces at all, a non-finite vertex, a colour count
/// that differs from the face count, an out-of-range face index.
pub fn render(
    meshes: &[ColouredMesh],
    camera: &Camera,
    config: &RenderConfig,
) -> Result<Image, RenderError> {
    config.validate()?;
    let [right, up, back] = camera.try_basis()?;
    let mut any = false;
    for (mi, m) in meshes.iter().enumerate() {
        if m.face_colours.len() != m.mesh.faces.len() {
            return Err(RenderError::ColourCountMismatch {
                mesh: mi,
                colours: m.face_colours.len(),
                faces: m.mesh.faces.len(),
            });
        }
        for (vi, v) in m.mesh.vertices.iter().enumerate() {
            if v.iter().any(|c| !c.is_finite()) {
                return Err(RenderError::NonFiniteVertex {
                    mesh: mi,
                    vertex: vi,
                    value: *v,
                });
            }
        }
        let nv = m.mesh.vertices.len();
        if let Some(fi) = m
            .mesh
            .faces
            .iter()
            .position(|f| f.iter().any(|&k| k as usize >= nv))
        {
            return Err(RenderError::BadFaceIndex {
                mesh: mi,
                face: fi,
                vertices: nv,
            });
        }
        any |= !m.mesh.faces.is_empty();
    }
    if !any {
        return Err(RenderError::EmptyScene);
    }
    let ss = config.supersample as usize;
    let n = config.size_px as usize * ss;
    let light = Vector3::from(config.light_in_camera).normalize();
    let scale = n as f64 / (2.0 * camera.half_extent_m);
    let mut depth = vec![f64::NEG_INFINITY; n * n];
    let bg = config.background_rgb.map(|c| c as f64);
    let mut colour = vec![bg; n * n];
    for m in meshes {
        // Screen coordinates of every vertex: x right, y down, z towards the eye.
        let screen: Vec<[f64; 3]> = m
            .mesh
            .vertices
            .iter()
            .map(|v| {
                let d = Point3::from(*v) - camera.target;
                [
                    d.dot(&right) * scale + n as f64 / 2.0,
                    n as f64 / 2.0 - d.dot(&up) * scale,
                    d.dot(&back),
                ]
            })
            .collect();
        for (fi, f) in m.mesh.faces.iter().enumerate() {
            let [a, b, c] = f.map(|k| screen[k as usize]);
            let [pa, pb, pc] = f.map(|k| Point3::from(m.mesh.vertices[k as usize]));
            let normal = (pb - pa).cross(&(pc - pa));
            let Some(normal) = normal.try_normalize(1e-18) else {
                continue;
            };
            // Two-sided: hand meshes are not all consistently wound.
            let n_cam = Vector3::new(normal.dot(&right), normal.dot(&up), normal.dot(&back));
            let lambert = n_cam.dot(&light).abs();
            let shade = (config.ambient + config.diffuse * lambert).min(1.0);
            let rgb = m.face_colours[fi].map(|c| c as f64 * shade);
            raster_triangle(a, b, c, n, &mut depth, &mut colour, rgb);
        }
    }
    // Box-filter the samples down to pixels.
    let size = config.size_px as usize;
    let mut out = Vec::with_capacity(size * size * 3);
    let inv = 1.0 / (ss * ss) as f64;
    for y in 0..size {
        for x in 0..size {
            let mut acc = [0.0; 3];
            for sy in 0..ss {
                for sx in 0..ss {
                    let c = colour[(y * ss + sy) * n + x * ss + sx];
                    for k in 0..3 {
                        acc[k] += c[k];
                    }
                }
            }
            for k in 0..3 {
                out.push((acc[k] * inv).round().clamp(0.0, 255.0) as u8);
            }
        }
    }
    Ok(Image {
        width: config.size_px,
        height: config.size_px,
        rgb: out,
    })
}

/// Fills the samples whose centres lie inside triangle `abc` (either winding) and in front of
/// the z-buffer. Edges shared by two triangles are covered once (top-left rule by sign test
/// with the edge's direction as tie-break).
fn raster_triangle(
    a: [f64; 3],
    b: [f64; 3],
    c: [f64; 3],
    n: usize,
    depth: &mut [f64],
    colour: &mut [[f64; 3]],
    rgb: [f64; 3],
) {
    let edge = |p: [f64; 3], q: [f64; 3], x: f64, y: f64| {
        (q[0] - p[0]) * (y - p[1]) - (q[1] - p[1]) * (x - p[0])
    };
    let area = edge(a, b, c[0], c[1]);
    if area.abs() < 1e-12 {
        return;
    }
    let (b, c) = if area < 0.0 { (c, b) } else { (b, c) };
    let area = area.abs();
    let min_x = a[0].min(b[0]).min(c[0]).floor().max(0.0) as usize;
    let max_x = (a[0].max(b[0]).max(c[0]).ceil() as i64).min(n as i64 - 1);
    let min_y = a[1].min(b[1]).min(c[1]).floor().max(0.0) as usize;
    let max_y = (a[1].max(b[1]).max(c[1]).ceil() as i64).min(n as i64 - 1);
    if max_x < 0 || max_y < 0 {
        return;
    }
    // A sample exactly on an edge belongs to the triangle when the edge is a "top" or "left"
    // one, so that neighbours never both draw it.
    let owns = |p: [f64; 3], q: [f64; 3]| {
        let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
        dy < 0.0 || (dy == 0.0 && dx > 0.0)
    };
    let (o0, o1, o2) = (owns(b, c), owns(c, a), owns(a, b));
    for y in min_y..=max_y as usize {
        let py = y as f64 + 0.5;
        for x in min_x..=max_x as usize {
            let px = x as f64 + 0.5;
            let w0 = edge(b, c, px, py);
            let w1 = edge(c, a, px, py);
            let w2 = edge(a, b, px, py);
            let inside = (w0 > 0.0 || (w0 == 0.0 && o0))
                && (w1 > 0.0 || (w1 == 0.0 && o1))
                && (w2 > 0.0 || (w2 == 0.0 && o2));
            if !inside {
                continue;
            }
            let z = (w0 * a[2] + w1 * b[2] + w2 * c[2]) / area;
            let i = y * n + x;
            if z > depth[i] {
                depth[i] = z;
                colour[i] = rgb;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad(z: f64, half: f64) -> Mesh {
        Mesh {
            vertices: vec![
                [-half, -half, z],
                [half, -half, z],
                [half, half, z],
                [-half, half, z],
            ],
            faces: vec![[0, 1, 2], [0, 2, 3]],
        }
    }

    fn top_camera() -> Camera {
        Camera {
            target: Point3::origin(),
            towards_eye: Vector3::z(),
            up: Vector3::y(),
            half_extent_m: 1.0,
        }
    }

    #[test]
    fn z_buffer_keeps_the_nearer_surface_whatever_the_order() {
        let near = quad(0.5, 0.5);
        let far = quad(-0.5, 0.9);
        let cfg = RenderConfig {
            size_px: 32,
            supersample: 1,
            ambient: 1.0,
            diffuse: 0.0,
            ..Default::default()
        };
        let a = [
            ColouredMesh::uniform(&far, [0, 0, 255]),
            ColouredMesh::uniform(&near, [255, 0, 0]),
        ];
        let b = [a[1].clone(), a[0].clone()];
        let ia = render(&a, &top_camera(), &cfg).unwrap();
        let ib = render(&b, &top_camera(), &cfg).unwrap();
        assert_eq!(ia, ib, "draw order must not matter");
        assert_eq!(
            ia.pixel(16, 16),
            [255, 0, 0],
            "the nearer red quad covers the centre"
        );
        assert_eq!(
            ia.pixel(3, 3),
            [0, 0, 255],
            "only the far blue quad reaches the corner region"
        );
        assert_eq!(ia.pixel(0, 0), [255, 255, 255], "background outside both");
        // Coverage of the near quad: side 1 m of a 2 m view → a quarter of the pixels, with
        // the shared diagonal drawn once (no gaps, no double cover visible as colour change).
        let red = ia.rgb.chunks_exact(3).filter(|p| *p == [255, 0, 0]).count();
        assert_eq!(red, 16 * 16);
    }

    #[test]
    fn lambert_shading_darkens_oblique_faces_and_is_deterministic() {
        let flat = quad(0.0, 0.5);
        let mut tilted = quad(0.0, 0.5);
        for v in &mut tilted.vertices {
            // Rotate 60° about x: the normal leans away from the light's direction.
            let (y, z) = (v[1], v[2]);
            v[1] = y * 0.5;
            v[2] = y * 0.866_025_403_784_438_6 + z * 0.0;
        }
        let cfg = RenderConfig {
            size_px: 32,
            supersample: 2,
            light_in_camera: [0.0, 0.0, 1.0],
            ..Default::default()
        };
        let i1 = render(
            &[ColouredMesh::uniform(&flat, [200, 200, 200])],
            &top_camera(),
            &cfg,
        )
        .unwrap();
        let i2 = render(
            &[ColouredMesh::uniform(&tilted, [200, 200, 200])],
            &top_camera(),
            &cfg,
        )
        .unwrap();
        let lit = i1.pixel(16, 16)[0] as f64;
        let oblique = i2.pixel(16, 16)[0] as f64;
        assert!((lit - 200.0).abs() <= 1.0, "{lit}");
        assert!(
            (oblique - 200.0 * (0.35 + 0.65 * 0.5)).abs() <= 1.5,
            "{oblique}"
        );
        assert_eq!(
            i1,
            render(
                &[ColouredMesh::uniform(&flat, [200, 200, 200])],
                &top_camera(),
                &cfg
            )
            .unwrap()
        );
    }

    #[test]
    fn bad_inputs_are_named() {
        let q = quad(0.0, 0.5);
        let cfg = RenderConfig::default();
        let e = render(
            &[ColouredMesh {
                mesh: &q,
                face_colours: vec![[0; 3]],
            }],
            &top_camera(),
            &cfg,
        )
        .unwrap_err();
        assert!(e.to_string().contains("1 face colours for 2 faces"), "{e}");
        let mut nan = q.clone();
        nan.vertices[2][1] = f64::NAN;
        let e = render(&[ColouredMesh::uniform(&nan, [0; 3])], &top_camera(), &cfg).unwrap_err();
        assert!(e.to_string().contains("vertex 2"), "{e}");
        let empty = Mesh::default();
        assert!(matches!(
            render(
                &[ColouredMesh::uniform(&empty, [0; 3])],
                &top_camera(),
                &cfg
            ),
            Err(RenderError::EmptyScene)
        ));
        let e = render(
            &[ColouredMesh::uniform(&q, [0; 3])],
            &top_camera(),
            &RenderConfig::with_size(2),
        )
        .unwrap_err();
        assert!(e.to_string().contains("size_px"), "{e}");
        let cam = Camera {
            up: Vector3::z(),
            ..top_camera()
        };
        assert!(
            render(&[ColouredMesh::uniform(&q, [0; 3])], &cam, &cfg)
                .unwrap_err()
                .to_string()
                .contains("parallel")
        );
    }
}
