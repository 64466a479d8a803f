//! # odg-infer
//!
//! Grasp generation with a trained checkpoint (`odg-train` folder: `model.safetensors` +
//! `model.json`): an object (built-in pool id, or a mesh file) and an instruction in; `n`
//! 31-D grasps (object frame, or a robot base frame), MuJoCo `qpos`, the per-point affordance
//! map, and a PNG of each grasp out.
//!
//! ```no_run
//! # fn main() -> Result<(), odg_infer::InferError> {
//! let generator = odg_infer::Generator::load(std::path::Path::new("models/default"))?;
//! let object = odg_infer::ObjectInput::from_pool("mug/000", generator.num_points())?;
//! let views = odg_infer::render_views(&object, generator.view_size_px())?;
//! let out = generator.generate(&object, &views, "pour water from the mug", 10, 0)?;
//! println!("{} grasps", out.actions.len());
//! # Ok(()) }
//! ```

use std::path::{Path, PathBuf};

use burn::prelude::*;
use burn::tensor::TensorData;
use odg_core::GraspAction;
use odg_core::math::{Iso3, Real};
use odg_core::mesh::Mesh;
use odg_model::model::Observation;
use odg_model::model::OdgModel;
use odg_model::model::encoder::text::InstructionEncoder;
use odg_model::training::Checkpoint;
use odg_render::{ColouredMesh, Image, ObjectView, RenderConfig, object_view};
use serde::{Deserialize, Serialize};

/// The paper's fixed squeezing refinement, radians per joint towards closing.
pub const SQUEEZE_RAD: f64 = 0.05;

/// Everything that can go wrong in inference.
#[derive(Debug, thiserror::Error)]
pub enum InferError {
    /// The checkpoint could not be loaded (missing, malformed, or from another configuration).
    #[error(transparent)]
    Train(#[from] odg_train::TrainError),
    /// A model error (bad shapes).
    #[error(transparent)]
    Model(#[from] odg_model::ModelError),
    /// The object id is not in the built-in pool. `opendexgrasp objects list` shows the ids.
    #[error("object {id:?}: {reason}")]
    UnknownObject {
        /// The id given.
        id: String,
        /// Why.
        reason: String,
    },
    /// The mesh file could not be read.
    #[error("mesh {path}: {reason}")]
    Mesh {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// The point cloud has a non-finite coordinate (from NaN/inf mesh vertices).
    #[error(
        "{what}: point {index} has a non-finite coordinate {value}; every coordinate must be a finite number of metres"
    )]
    NonFinitePoint {
        /// Which object.
        what: String,
        /// Point index.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The instruction is empty or too long.
    #[error("instruction: {0}")]
    BadInstruction(String),
    /// A views folder lacks a view, or a view has the wrong size.
    #[error("views {path}: {reason}")]
    Views {
        /// The file or folder.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// Rendering failed.
    #[error("render: {0}")]
    Render(String),
    /// The hand model could not be loaded or posed (run `bash scripts/setup`).
    #[error("hand: {0}")]
    Hand(String),
    /// `--to-frame` file is missing, malformed, or has a non-unit quaternion.
    #[error("frame file {path}: {reason}")]
    Frame {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// `n` out of range.
    #[error("number of grasps {0}: expected 1 to 256")]
    BadCount(usize),
}

/// Result alias.
pub type Result<T> = std::result::Result<T, InferError>;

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
            mesh: asset.mesh,
            points,
        })
    }

    /// A mesh file (OBJ, PLY, STL, glTF; metres, object frame), `n` surface points by
    /// area-weighted sampling + farthest-point sampling, uniform grey (a mesh file has no part
    /// colours).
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
        let grey = 0.6f32;
        let points: Vec<[f32; 6]> =
            odg_geom::sample::farthest_point_sampling(&samples.points, n, 0)
                .into_iter()
                .map(|i| {
                    let p = samples.points[i];
                    [p.x as f32, p.y as f32, p.z as f32, grey, grey, grey]
                })
                .collect();
        check_points(&what, &points)?;
        Ok(ObjectInput {
            id: path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "mesh".into()),
            face_colours: vec![[153, 153, 153]; mesh.faces.len()],
            mesh,
            points,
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

/// A loaded checkpoint and the frozen instruction encoder.
pub struct Generator {
    /// Config + action statistics.
    pub checkpoint: Checkpoint,
    model: OdgModel,
    text: InstructionEncoder,
    device: Device,
    /// The checkpoint folder.
    pub dir: PathBuf,
}

impl std::fmt::Debug for Generator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Generator")
            .field("dir", &self.dir)
            .finish_non_exhaustive()
    }
}

/// What [`Generator::generate`] returns.
#[derive(Debug, Clone)]
pub struct Generated {
    /// The grasps, object frame.
    pub actions: Vec<GraspAction>,
    /// Per-point affordance `m̂ ∈ [0, 1]`, in `ObjectInput::points` order.
    pub affordance: Vec<f32>,
}

impl Generator {
    /// Loads a checkpoint folder and MiniLM (`odg_core::paths::minilm_dir()`).
    pub fn load(dir: &Path) -> Result<Generator> {
        let device = Device::flex();
        let (checkpoint, model) = odg_train::checkpoint::load_model(dir, &device)?;
        let max_tokens = match &checkpoint.config.encoder {
            odg_model::config::EncoderConfig::MinilmViews(e) => e.max_text_tokens,
            _ => unreachable!("load_model built the model, so the encoder is minilm-views"),
        };
        let text = InstructionEncoder::load(&odg_core::paths::minilm_dir(), max_tokens, &device)?;
        Ok(Generator {
            checkpoint,
            model,
            text,
            device,
            dir: dir.into(),
        })
    }

    /// The views' side in pixels this model takes.
    pub fn view_size_px(&self) -> u32 {
        self.model.encoder.expected_view_shape()[2] as u32
    }

    /// Points the model takes.
    pub fn num_points(&self) -> usize {
        self.checkpoint.config.num_points
    }

    /// `n` grasps for `instruction` on `object` (seeded), with `views` from [`render_views`]
    /// or [`load_views`]; 32 (the config's) Euler steps.
    pub fn generate(
        &self,
        object: &ObjectInput,
        views: &[f32],
        instruction: &str,
        n: usize,
        seed: u64,
    ) -> Result<Generated> {
        odg_train::batch::check_instruction(instruction).map_err(InferError::BadInstruction)?;
        if n == 0 || n > 256 {
            return Err(InferError::BadCount(n));
        }
        check_points(&object.id, &object.points)?;
        let np = self.num_points();
        if object.points.len() != np {
            return Err(InferError::Model(odg_model::ModelError::BadInputShape {
                name: "points".into(),
                found: vec![object.points.len(), 6],
                expected: format!("[{np}, 6]"),
            }));
        }
        let [v, c, h, w] = self.model.encoder.expected_view_shape();
        if views.len() != v * c * h * w {
            return Err(InferError::Views {
                path: PathBuf::from("<views>"),
                reason: format!("{} values, expected {v}×{c}×{h}×{w}", views.len()),
            });
        }
        let obs = |b: usize| {
            let points: Vec<f32> = (0..b)
                .flat_map(|_| object.points.iter().flatten().copied())
                .collect();
            let vs: Vec<f32> = (0..b).flat_map(|_| views.iter().copied()).collect();
            let texts: Vec<&str> = vec![instruction; b];
            let (text_hidden, text_valid) = self.text.encode(&texts, &self.device);
            Observation {
                points: Tensor::from_data(TensorData::new(points, [b, np, 6]), &self.device),
                views: Tensor::from_data(TensorData::new(vs, [b, v, c, h, w]), &self.device),
                text_hidden,
                text_valid,
            }
        };
        let raw = odg_model::inference::sample_actions(
            &self.model,
            &obs(n),
            &self.checkpoint.action_normalizer,
            self.checkpoint.config.flow.num_euler_steps,
            seed,
        )?;
        let actions = raw
            .iter()
            .enumerate()
            .map(|(i, a)| {
                GraspAction::try_from_slice(a, &format!("sampled grasp {i}"))
                    .and_then(|g| g.try_canonical())
                    .map_err(|e| InferError::Hand(e.to_string()))
            })
            .collect::<Result<Vec<_>>>()?;
        let aff = odg_model::training::predict_affordance(&self.model, &obs(1))?;
        let affordance = aff
            .into_data()
            .convert::<f32>()
            .try_into_vec::<f32>()
            .expect("affordance to f32");
        Ok(Generated {
            actions,
            affordance,
        })
    }
}

/// The paper's squeezing refinement: each of the 22 joints moves [`SQUEEZE_RAD`] towards the
/// power-grasp closing targets (`odg_sim::demo::demo_closing_targets`: flexion to the upper
/// limit, thumb into opposition), never past them nor past a joint limit.
pub fn squeeze(action: &GraspAction, limits_rad: &[(f64, f64)]) -> GraspAction {
    let close = odg_sim::demo::demo_closing_targets();
    let mut out = *action;
    for j in 0..out.joints_rad.len() {
        let q = out.joints_rad[j];
        let d = close[j] - q;
        let step = d.signum() * SQUEEZE_RAD.min(d.abs());
        let (lo, hi) = limits_rad[j];
        // Never past a limit in the direction of motion; a joint already outside its range
        // (raw model output is not clamped) is left where it is rather than jumped back.
        out.joints_rad[j] = if step > 0.0 {
            (q + step).min(hi.max(q))
        } else {
            (q + step).max(lo.min(q))
        };
    }
    out
}

/// `--to-frame` file: the object's pose in the robot base frame.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameFile {
    /// Translation of the object frame's origin in the base frame, metres.
    pub translation_m: [f64; 3],
    /// Rotation base ← object as a unit quaternion `[w, x, y, z]`.
    pub rotation_wxyz: [f64; 4],
}

/// Reads a [`FrameFile`] as `base_from_object`.
pub fn read_frame(path: &Path) -> Result<Iso3> {
    let err = |reason: String| InferError::Frame {
        path: path.into(),
        reason,
    };
    let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
    let f: FrameFile = serde_json::from_str(&text).map_err(|e| {
        err(format!(
            "{e}; expected {{\"translation_m\": [x, y, z], \"rotation_wxyz\": [w, x, y, z]}}"
        ))
    })?;
    let q = f.rotation_wxyz;
    let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !f.translation_m.iter().chain(&q).all(|v| v.is_finite()) || (norm - 1.0).abs() > 1e-3 {
        return Err(err(format!(
            "rotation_wxyz has norm {norm}; expected a finite unit quaternion"
        )));
    }
    let rot = odg_core::math::UnitQuat::from_quaternion(nalgebra_quat(q));
    Ok(Iso3::from_parts(
        odg_core::math::Vec3::new(f.translation_m[0], f.translation_m[1], f.translation_m[2])
            .into(),
        rot,
    ))
}

fn nalgebra_quat(q: [f64; 4]) -> nalgebra::Quaternion<f64> {
    nalgebra::Quaternion::new(q[0], q[1], q[2], q[3])
}

/// The grasp expressed in the base frame: root pose `base_from_object · object_from_root`.
pub fn to_frame(action: &GraspAction, base_from_object: &Iso3) -> Result<GraspAction> {
    let root = action
        .try_root_pose()
        .map_err(|e| InferError::Hand(e.to_string()))?;
    Ok(GraspAction::from_pose(
        &(base_from_object * root),
        action.joints_rad,
    ))
}

/// A PNG of a grasp: the object (part colours) and the posed Shadow Hand (grey), seen from the
/// front view's direction, `size_px` square.
pub fn grasp_picture(
    hand: &odg_hand::HandModel,
    object: &ObjectInput,
    action: &GraspAction,
    size_px: u32,
) -> Result<Image> {
    let pose = hand
        .forward(action)
        .map_err(|e| InferError::Hand(e.to_string()))?;
    let hand_mesh = hand.posed_hand_mesh(&pose);
    let meshes = [
        ColouredMesh {
            mesh: &object.mesh,
            face_colours: object.face_colours.clone(),
        },
        ColouredMesh::uniform(&hand_mesh, [200, 170, 140]),
    ];
    object_view(
        &meshes,
        ObjectView::Front,
        &RenderConfig::with_size(size_px),
    )
    .map_err(|e| InferError::Render(e.to_string()))
}

/// Floats of a grasp for output.
pub fn action_values(action: &GraspAction) -> Vec<Real> {
    action.to_vec()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn squeeze_moves_each_joint_at_most_5_centiradians_towards_closing_within_limits() {
        let close = odg_sim::demo::demo_closing_targets();
        let mut limits: Vec<(f64, f64)> = (0..22).map(|_| (-0.5, 1.6)).collect();
        limits[2] = (-0.5, 1.0);
        let mut a = GraspAction::from_pose(&Iso3::identity(), [0.0; 22]);
        a.joints_rad[1] = close[1] - 0.01; // 1 cm-rad short of its target: stops at it
        a.joints_rad[2] = 1.0; // at its upper limit, short of the target: stays
        a.joints_rad[3] = 1.7; // outside its range (raw output): not moved back by more than 0.05
        let s = squeeze(&a, &limits);
        for j in 0..22 {
            let d = s.joints_rad[j] - a.joints_rad[j];
            assert!(d.abs() <= SQUEEZE_RAD + 1e-12, "joint {j} moved {d}");
            assert!(
                d == 0.0 || d.signum() == (close[j] - a.joints_rad[j]).signum(),
                "joint {j} moved away from closing"
            );
        }
        assert!((s.joints_rad[1] - close[1]).abs() < 1e-12);
        assert_eq!(s.joints_rad[2], 1.0);
        assert!(s.joints_rad[3] >= 1.7 - SQUEEZE_RAD - 1e-12);
        // A flexion joint at 0 closes by exactly 0.05.
        assert!((s.joints_rad[5] - 0.05).abs() < 1e-12);
        assert_eq!(s.translation_m, a.translation_m);
    }

    #[test]
    fn frame_file_rejects_a_non_unit_quaternion_and_moves_the_root() {
        let dir = std::env::temp_dir().join(format!("odg-infer-frame-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("mkdir");
        let p = dir.join("t.json");
        std::fs::write(
            &p,
            r#"{"translation_m": [1, 2, 3], "rotation_wxyz": [2, 0, 0, 0]}"#,
        )
        .expect("write");
        let e = read_frame(&p).unwrap_err().to_string();
        assert!(e.contains("unit quaternion") && e.contains("t.json"), "{e}");
        std::fs::write(
            &p,
            r#"{"translation_m": [1, 2, 3], "rotation_wxyz": [1, 0, 0, 0]}"#,
        )
        .expect("write");
        let t = read_frame(&p).expect("valid frame");
        let a = GraspAction::from_pose(&Iso3::identity(), [0.1; 22]);
        let b = to_frame(&a, &t).expect("moves");
        assert_eq!(b.translation_m, [1.0, 2.0, 3.0]);
        assert_eq!(b.joints_rad, a.joints_rad);
        std::fs::remove_dir_all(&dir).ok();
    }
}
