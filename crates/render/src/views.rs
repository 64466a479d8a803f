//! The paper's six views (appendix "Text Description Generation"):
//! - object-only reference views [`ObjectView`] front, side, top, in the object's canonical
//!   frame (z up): front looks along +y from the −y side, side looks along −x from the +x
//!   side (both 14° from above), top looks down −z with +y up in the image;
//! - grasp views [`GraspView`] relative to the hand, from a [`GraspFrame`]: palm (from the
//!   palm side, tilted back towards the wrist like a first-person view), back (from the
//!   dorsal side, offset 20° sideways), finger (from beyond the fingertips, raised towards
//!   the palm side, so the fingertips and their contacts face the camera).
//!
//! Every view is orthographic, centred on the bounding sphere of everything drawn, framed
//! with a 5% margin.

use crate::error::RenderError;
use crate::image::Image;
use crate::raster::{Camera, ColouredMesh, RenderConfig, render};
use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

/// An object-only reference view.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObjectView {
    Front,
    Side,
    Top,
}

impl ObjectView {
    /// The three, in the prompt's order.
    pub const ALL: [ObjectView; 3] = [ObjectView::Front, ObjectView::Side, ObjectView::Top];

    /// `front`, `side`, `top`.
    pub fn name(self) -> &'static str {
        match self {
            ObjectView::Front => "front",
            ObjectView::Side => "side",
            ObjectView::Top => "top",
        }
    }

    /// `(towards_eye, up)` in the object frame.
    fn direction(self) -> (Vector3<f64>, Vector3<f64>) {
        match self {
            ObjectView::Front => (Vector3::new(0.0, -1.0, 0.25), Vector3::z()),
            ObjectView::Side => (Vector3::new(1.0, 0.0, 0.25), Vector3::z()),
            ObjectView::Top => (Vector3::z(), Vector3::y()),
        }
    }
}

/// A grasp view.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GraspView {
    Palm,
    Back,
    Finger,
}

impl GraspView {
    /// The three, in the prompt's order.
    pub const ALL: [GraspView; 3] = [GraspView::Palm, GraspView::Back, GraspView::Finger];

    /// `palm`, `back`, `finger`.
    pub fn name(self) -> &'static str {
        match self {
            GraspView::Palm => "palm",
            GraspView::Back => "back",
            GraspView::Finger => "finger",
        }
    }
}

/// The hand's directions in the object frame that place the grasp views.
#[derive(Clone, Debug, PartialEq)]
pub struct GraspFrame {
    /// Out of the palm, towards what the palm holds (unit or not; normalised here).
    pub palm_normal_in_object: Vector3<f64>,
    /// From the wrist towards the fingertips (made orthogonal to the palm normal here).
    pub finger_direction_in_object: Vector3<f64>,
}

impl GraspFrame {
    /// `(palm normal, finger direction, side = finger × normal)`, orthonormal.
    fn try_basis(&self) -> Result<[Vector3<f64>; 3], RenderError> {
        let n = self
            .palm_normal_in_object
            .try_normalize(1e-12)
            .ok_or_else(|| RenderError::BadCamera("zero palm normal".into()))?;
        let f = (self.finger_direction_in_object - n * n.dot(&self.finger_direction_in_object))
            .try_normalize(1e-9)
            .ok_or_else(|| {
                RenderError::BadCamera("finger direction parallel to the palm normal".into())
            })?;
        Ok([n, f, f.cross(&n)])
    }
}

/// Centre and radius of the bounding box's circumscribed sphere of all vertices.
fn bounds(meshes: &[ColouredMesh]) -> Result<(Point3<f64>, f64), RenderError> {
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for m in meshes {
        for v in &m.mesh.vertices {
            let v = Vector3::from(*v);
            lo = lo.inf(&v);
            hi = hi.sup(&v);
        }
    }
    if !(lo.iter().all(|c| c.is_finite()) && hi.iter().all(|c| c.is_finite())) {
        return Err(RenderError::EmptyScene);
    }
    let centre = Point3::from((lo + hi) / 2.0);
    Ok((centre, ((hi - lo).norm() / 2.0).max(1e-6)))
}

fn framed(
    meshes: &[ColouredMesh],
    towards_eye: Vector3<f64>,
    up: Vector3<f64>,
    config: &RenderConfig,
) -> Result<Image, RenderError> {
    let (target, radius) = bounds(meshes)?;
    let camera = Camera {
        target,
        towards_eye,
        up,
        half_extent_m: radius * 1.05,
    };
    render(meshes, &camera, config)
}

/// Renders an object-only view of `meshes` (normally the object in its part colours).
pub fn object_view(
    meshes: &[ColouredMesh],
    view: ObjectView,
    config: &RenderConfig,
) -> Result<Image, RenderError> {
    let (eye, up) = view.direction();
    framed(meshes, eye, up, config)
}

/// Renders a grasp view of `meshes` (the object and the posed hand links) placed by `frame`.
pub fn grasp_view(
    meshes: &[ColouredMesh],
    frame: &GraspFrame,
    view: GraspView,
    config: &RenderConfig,
) -> Result<Image, RenderError> {
    let [n, f, s] = frame.try_basis()?;
    // The palm faces +n; a camera on that side sees the palm (through the gaps of the grip).
    let (eye, up) = match view {
        GraspView::Palm => (n - f * 0.5, f),
        GraspView::Back => (-n + s * 0.36, f),
        GraspView::Finger => (f + n * 0.6, n - f * 0.6),
    };
    framed(meshes, eye, up, config)
}

#[cfg(test)]
mod tests {
    use super::*;
    use odg_core::Mesh;

    /// An axis-aligned box with distinct colours on its ±x, ±y, ±z faces.
    fn cube() -> (Mesh, Vec<[u8; 3]>) {
        let mut vertices = Vec::new();
        let mut faces = Vec::new();
        let mut colours = Vec::new();
        let palette = [
            [255, 0, 0],
            [0, 255, 0],
            [0, 0, 255],
            [255, 255, 0],
            [0, 255, 255],
            [255, 0, 255],
        ];
        for axis in 0..3 {
            for (si, sign) in [1.0, -1.0].into_iter().enumerate() {
                let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                let base = vertices.len() as u32;
                for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                    let mut p = [0.0; 3];
                    let half = [0.05, 0.04, 0.03];
                    p[axis] = sign * half[axis];
                    p[u] = a * half[u];
                    p[v] = b * half[v];
                    vertices.push(p);
                }
                faces.push([base, base + 1, base + 2]);
                faces.push([base, base + 2, base + 3]);
                colours.extend([palette[axis * 2 + si]; 2]);
            }
        }
        (Mesh { vertices, faces }, colours)
    }

    #[test]
    fn object_views_are_non_empty_distinct_and_see_the_expected_faces() {
        let (m, c) = cube();
        let meshes = [ColouredMesh {
            mesh: &m,
            face_colours: c,
        }];
        let cfg = RenderConfig::with_size(64);
        let ims: Vec<Image> = ObjectView::ALL
            .iter()
            .map(|&v| object_view(&meshes, v, &cfg).unwrap())
            .collect();
        for (v, im) in ObjectView::ALL.iter().zip(&ims) {
            assert!(
                im.count_not(cfg.background_rgb) > 64 * 64 / 10,
                "{v:?} is nearly empty"
            );
        }
        for i in 0..3 {
            for j in i + 1..3 {
                assert!(
                    ims[i].mean_abs_difference(&ims[j]).unwrap() > 5.0,
                    "views {i} and {j} look alike"
                );
            }
        }
        // The top view's centre shows the +z face (cyan, index 4: axis 2, sign +), shaded.
        let p = ims[2].pixel(32, 32);
        assert!(p[1] > 150 && p[2] > 150 && p[0] < 20, "{p:?}");
        // The front view's centre shows the -y face (axis 1, sign −: yellow-ish [255,255,0]).
        let p = ims[0].pixel(32, 34);
        assert!(p[0] > 100 && p[1] > 100 && p[2] < 20, "{p:?}");
    }

    #[test]
    fn grasp_views_differ_and_reject_a_degenerate_frame() {
        let (m, c) = cube();
        let meshes = [ColouredMesh {
            mesh: &m,
            face_colours: c,
        }];
        let frame = GraspFrame {
            palm_normal_in_object: Vector3::new(0.0, 0.0, -1.0),
            finger_direction_in_object: Vector3::new(1.0, 0.2, 0.0),
        };
        let cfg = RenderConfig::with_size(48);
        let ims: Vec<Image> = GraspView::ALL
            .iter()
            .map(|&v| grasp_view(&meshes, &frame, v, &cfg).unwrap())
            .collect();
        assert!(ims[0].mean_abs_difference(&ims[1]).unwrap() > 5.0);
        assert!(ims[1].mean_abs_difference(&ims[2]).unwrap() > 5.0);
        let bad = GraspFrame {
            palm_normal_in_object: Vector3::z(),
            finger_direction_in_object: Vector3::z() * 2.0,
        };
        assert!(
            grasp_view(&meshes, &bad, GraspView::Palm, &cfg)
                .unwrap_err()
                .to_string()
                .contains("parallel")
        );
    }
}
