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

pub mod refine;

use std::path::{Path, PathBuf};

use burn::prelude::*;
use burn::tensor::TensorData;
use odg_core::GraspAction;
use odg_core::math::{Iso3, Real};
use odg_core::mesh::Mesh;
use std::time::Instant;

use burn::tensor::activation::sigmoid;
use odg_model::config::OdgModelConfig;
use odg_model::model::encoder::qwen3_vl::Qwen3VlPrompter;
use odg_model::model::encoder::text::InstructionEncoder;
use odg_model::model::{EncodedObservation, Observation, OdgModel};
use odg_model::training::Checkpoint;
use odg_render::{ColouredMesh, Image, ObjectView, RenderConfig, object_view};
use rayon::prelude::*;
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
    /// Refinement or validation failed at a stage (the object could not be prepared for the
    /// synthesis energies or MuJoCo, or the hand could not be posed).
    #[error("{stage}: {reason}")]
    Check {
        /// Which stage.
        stage: &'static str,
        /// Why.
        reason: String,
    },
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
            face_parts: Vec::new(),
            part_names: Vec::new(),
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

/// How a generator turns an instruction into model input.
enum InstructionInput {
    /// `minilm-views`: frozen MiniLM token states.
    MiniLm(InstructionEncoder),
    /// `qwen3-vl`: the chat prompt's token ids (the backbone runs inside the model).
    Qwen3Vl(Qwen3VlPrompter),
}

/// A loaded checkpoint and the frozen instruction encoder (or the Qwen3-VL prompt builder).
pub struct Generator {
    /// Config + action statistics.
    pub checkpoint: Checkpoint,
    model: OdgModel,
    text: InstructionInput,
    device: Device,
    /// The checkpoint folder.
    pub dir: PathBuf,
    /// Row chunks the Euler loop is split into, run on rayon's pool (default: rayon's thread
    /// count, i.e. the cores). burn-flex runs matmuls this small on one thread, so without
    /// the split a request uses one core. 1 = no split.
    pub sampling_threads: usize,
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
        let text = match &checkpoint.config.encoder {
            // `from_config` honours the checkpoint's `text_init` (pretrained or seeded random).
            odg_model::config::EncoderConfig::MinilmViews(e) => InstructionInput::MiniLm(
                InstructionEncoder::from_config(e, &odg_core::paths::minilm_dir(), &device)?,
            ),
            odg_model::config::EncoderConfig::Qwen3Vl(_) => {
                InstructionInput::Qwen3Vl(model.prompter(&checkpoint.config)?)
            }
        };
        Ok(Generator {
            checkpoint,
            model,
            text,
            device,
            dir: dir.into(),
            sampling_threads: rayon::current_num_threads(),
        })
    }

    /// The views' side in pixels this model takes.
    pub fn view_size_px(&self) -> u32 {
        self.model.expected_view_shape()[2] as u32
    }

    /// Points the model takes.
    pub fn num_points(&self) -> usize {
        self.checkpoint.config.num_points
    }

    /// `n` grasps for `instruction` on `object` (seeded), with `views` from [`render_views`]
    /// or [`load_views`]; 32 (the config's) Euler steps.
    ///
    /// The observation is encoded once (MiniLM, views, PointNet++, DiT keys/values) and shared
    /// by the `n` samples; the same seed gives the same grasps whatever
    /// [`Generator::sampling_threads`] is.
    pub fn generate(
        &self,
        object: &ObjectInput,
        views: &[f32],
        instruction: &str,
        n: usize,
        seed: u64,
    ) -> Result<Generated> {
        Ok(self.generate_timed(object, views, instruction, n, seed)?.0)
    }

    /// [`Generator::generate`] and the wall time of each stage.
    pub fn generate_timed(
        &self,
        object: &ObjectInput,
        views: &[f32],
        instruction: &str,
        n: usize,
        seed: u64,
    ) -> Result<(Generated, StageTimes)> {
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
        let [v, c, h, w] = self.model.expected_view_shape();
        if views.len() != v * c * h * w {
            return Err(InferError::Views {
                path: PathBuf::from("<views>"),
                reason: format!("{} values, expected {v}×{c}×{h}×{w}", views.len()),
            });
        }
        let started = Instant::now();
        let mut times = StageTimes::default();
        // One observation (batch 1): MiniLM, the view encoder and fusion, PointNet++ and the
        // DiT keys/values run once per request and are shared by the n samples.
        let points = Tensor::from_data(
            TensorData::new(
                object
                    .points
                    .iter()
                    .flatten()
                    .copied()
                    .collect::<Vec<f32>>(),
                [1, np, 6],
            ),
            &self.device,
        );
        let views = Tensor::from_data(
            TensorData::new(views.to_vec(), [1, v, c, h, w]),
            &self.device,
        );
        let obs = match &self.text {
            InstructionInput::MiniLm(encoder) => {
                let (text_hidden, text_valid) = encoder.encode(&[instruction], &self.device);
                Observation {
                    points,
                    views,
                    text_hidden,
                    text_valid,
                    qwen3_vl_prompt: None,
                }
            }
            InstructionInput::Qwen3Vl(prompter) => {
                Observation::with_prompt(points, views, prompter.prompt(&[instruction]))
            }
        };
        times.text_s = lap(&started, 0.0);
        let conditioning = self.model.encode_conditioning(&obs)?;
        sync(&conditioning.hidden_states[conditioning.hidden_states.len() - 1]);
        times.encoder_s = lap(&started, times.text_s);
        let points = self.model.pointnet.encode(obs.points.clone());
        sync(&points.token);
        times.pointnet_s = lap(&started, times.text_s + times.encoder_s);
        let dit_context = self
            .model
            .dit
            .context(&conditioning.hidden_states, conditioning.valid.clone());
        for kv in dit_context.key_values.iter().flatten() {
            sync(&kv.value);
        }
        let encoded = EncodedObservation {
            conditioning,
            points,
            dit_context,
        };
        times.context_tokens = encoded.conditioning.hidden_states[0].dims()[1];
        let before_sampling = started.elapsed().as_secs_f64();
        times.dit_context_s = before_sampling - (times.text_s + times.encoder_s + times.pointnet_s);

        let steps = self.checkpoint.config.flow.num_euler_steps;
        let noise = odg_model::inference::initial_noise(
            n,
            self.checkpoint.action_normalizer.dim(),
            seed,
            &self.device,
        );
        let normalized = self.integrate(&encoded, noise, steps)?;
        let raw =
            odg_model::inference::denormalize_rows(normalized, &self.checkpoint.action_normalizer);
        let after_sampling = started.elapsed().as_secs_f64();
        times.sampling_s = after_sampling - before_sampling;
        let actions = raw
            .iter()
            .enumerate()
            .map(|(i, a)| {
                GraspAction::try_from_slice(a, &format!("sampled grasp {i}"))
                    .and_then(|g| g.try_canonical())
                    .map_err(|e| InferError::Hand(e.to_string()))
            })
            .collect::<Result<Vec<_>>>()?;
        let affordance = sigmoid(self.model.affordance_logits(&encoded))
            .into_data()
            .convert::<f32>()
            .try_into_vec::<f32>()
            .expect("affordance to f32");
        times.affordance_s = started.elapsed().as_secs_f64() - after_sampling;
        times.total_s = started.elapsed().as_secs_f64();
        Ok((
            Generated {
                actions,
                affordance,
            },
            times,
        ))
    }

    /// The Euler loop over `noise` rows, split into [`Generator::sampling_threads`] contiguous
    /// chunks run in parallel (rows are independent, so the split does not change them).
    fn integrate(
        &self,
        encoded: &EncodedObservation,
        noise: Tensor<2>,
        steps: usize,
    ) -> Result<Tensor<2>> {
        let [n, _] = noise.dims();
        let chunks = self.sampling_threads.clamp(1, n);
        if chunks == 1 {
            return Ok(odg_model::inference::integrate_shared(
                &self.model,
                encoded,
                noise,
                steps,
            )?);
        }
        let bounds: Vec<(usize, usize)> = (0..chunks)
            .map(|i| (i * n / chunks, (i + 1) * n / chunks))
            .collect();
        let parts = bounds
            .par_iter()
            .map(|&(lo, hi)| {
                odg_model::inference::integrate_shared(
                    &self.model,
                    encoded,
                    noise.clone().narrow(0, lo, hi - lo),
                    steps,
                )
            })
            .collect::<std::result::Result<Vec<_>, _>>()?;
        Ok(Tensor::cat(parts, 0))
    }
}

/// Seconds since `started` minus the stages already counted.
fn lap(started: &Instant, counted_s: f64) -> f64 {
    started.elapsed().as_secs_f64() - counted_s
}

/// Waits until a tensor is computed (flex is eager; this keeps stage timers honest on a lazy
/// backend too).
fn sync<const D: usize>(t: &Tensor<D>) {
    let _ = t.clone().narrow(0, 0, 1).into_data();
}

/// Wall time of each stage of one [`Generator::generate_timed`] call, seconds.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct StageTimes {
    /// Tokenizer + frozen MiniLM on the instruction (once).
    pub text_s: f64,
    /// Patch encoder + fusion transformer (once).
    pub encoder_s: f64,
    /// PointNet++ encoding to the global token (once).
    pub pointnet_s: f64,
    /// DiT cross-attention keys/values of the hidden states (once).
    pub dit_context_s: f64,
    /// The Euler loop: all steps for all samples, plus denormalisation.
    pub sampling_s: f64,
    /// Affordance map: fusion, feature propagation, point head, sigmoid (once).
    pub affordance_s: f64,
    /// The whole call.
    pub total_s: f64,
    /// Conditioning tokens `S` the DiT cross-attends to (instruction tokens + view patches).
    pub context_tokens: usize,
}

/// Floating-point operations (2 per multiply–add) of the matrix products of the Euler loop
/// for `n` samples of one observation with a conditioning of `context_tokens` tokens:
/// `config.flow.num_euler_steps` steps, each with the per-sample products (action
/// projection; per block the query/key/value/output projections, attention logits and
/// weighted values, the MLP; the decoder) and the per-step products computed once for all
/// samples (time MLP, point-token projection, adaLN modulations). Element-wise work
/// (LayerNorm, softmax, GELU, residuals) is not counted.
pub fn sampling_matmul_flops(config: &OdgModelConfig, n: usize, context_tokens: usize) -> u64 {
    let h = config.dit.hidden_size as u64;
    let l = config.dit.num_future_queries as u64 + 2;
    let s = context_tokens as u64;
    let a = config.action_dim as u64;
    let r = config.dit.mlp_ratio as u64;
    let mlp = 2 * 2 * l * h * (r * h);
    let mut per_sample = 2 * a * h; // action_in
    let mut per_step = 2 * config.dit.time_embedding_dim as u64 * h + 2 * h * h; // time MLP
    per_step += 2 * config.pointnet.token_dim() as u64 * h; // point_in
    for i in 0..config.dit.depth {
        per_step += 2 * h * 4 * h; // modulation
        per_sample += if i % 2 == 0 {
            // cross: q and out projections (k/v are cached), logits and weighted values over S
            2 * 2 * l * h * h + 2 * 2 * l * s * h + mlp
        } else {
            // causal self-attention: q, k, v, out projections, logits and values over L
            4 * 2 * l * h * h + 2 * 2 * l * l * h + mlp
        };
    }
    per_step += 2 * h * 2 * h; // final modulation
    per_sample += 2 * h * h + 2 * h * a; // decoder
    config.flow.num_euler_steps as u64 * (per_step + n as u64 * per_sample)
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
    use odg_model::data::ActionNormalizer;

    /// A tiny-config checkpoint (fresh seeded weights) in a temp folder, loaded.
    fn tiny_generator(tag: &str) -> (Generator, PathBuf) {
        assert!(
            odg_core::paths::minilm_dir()
                .join("model.safetensors")
                .exists(),
            "MiniLM is missing from {}: run bash scripts/setup",
            odg_core::paths::minilm_dir().display()
        );
        let config = odg_model::config::OdgModelConfig::tiny_for_tests();
        let device = Device::flex();
        device.seed(21);
        let model = OdgModel::try_new(&config, &device).expect("tiny model");
        let dir = std::env::temp_dir().join(format!("odg-infer-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("mkdir");
        odg_train::params::save_safetensors(
            &dir.join(odg_train::checkpoint::WEIGHTS_FILE),
            &odg_train::params::snapshot(&model),
            None,
        )
        .expect("weights");
        // A non-identity normaliser, so denormalisation is part of the comparison.
        let actions: Vec<Vec<f64>> = (0..4)
            .map(|i| {
                (0..config.action_dim)
                    .map(|j| (i * j) as f64 * 0.01 + 0.1 * i as f64)
                    .collect()
            })
            .collect();
        let meta = Checkpoint {
            config: config.clone(),
            action_normalizer: ActionNormalizer::try_from_actions(&actions).expect("stats"),
        };
        std::fs::write(
            dir.join(odg_train::checkpoint::META_FILE),
            serde_json::to_string(&meta).expect("json"),
        )
        .expect("meta");
        (Generator::load(&dir).expect("loads"), dir)
    }

    fn max_diff(a: &[f64], b: &[f64]) -> f64 {
        assert_eq!(a.len(), b.len());
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn one_encoding_per_request_gives_the_grasps_of_the_replicated_observation() {
        let (generator, dir) = tiny_generator("fast");
        let object = ObjectInput::from_pool("mug/000", generator.num_points()).expect("mug");
        let views = render_views(&object, generator.view_size_px()).expect("views");
        let instruction = "pour water from the mug";
        let n = 5;
        let fast = generator
            .generate(&object, &views, instruction, n, 9)
            .expect("generates");
        // The straightforward path: n copies of the observation, one sample per copy, each
        // copy encoded on its own, then the affordance of a fresh encoding of one copy.
        let np = generator.num_points();
        let [v, c, h, w] = generator.model.expected_view_shape();
        let obs = |b: usize| {
            let points: Vec<f32> = (0..b)
                .flat_map(|_| object.points.iter().flatten().copied())
                .collect();
            let vs: Vec<f32> = (0..b).flat_map(|_| views.iter().copied()).collect();
            let InstructionInput::MiniLm(encoder) = &generator.text else {
                panic!("the test checkpoint is minilm-views");
            };
            let (text_hidden, text_valid) =
                encoder.encode(&vec![instruction; b], &generator.device);
            Observation {
                points: Tensor::from_data(TensorData::new(points, [b, np, 6]), &generator.device),
                views: Tensor::from_data(TensorData::new(vs, [b, v, c, h, w]), &generator.device),
                text_hidden,
                text_valid,
                qwen3_vl_prompt: None,
            }
        };
        let raw = odg_model::inference::sample_actions(
            &generator.model,
            &obs(n),
            &generator.checkpoint.action_normalizer,
            generator.checkpoint.config.flow.num_euler_steps,
            9,
        )
        .expect("samples");
        assert_eq!(fast.actions.len(), n);
        for (i, (got, want)) in fast.actions.iter().zip(&raw).enumerate() {
            let want = GraspAction::try_from_slice(want, "replicated")
                .and_then(|g| g.try_canonical())
                .expect("valid");
            let d = max_diff(&got.to_vec(), &want.to_vec());
            assert!(
                d < 1e-4,
                "grasp {i} differs from the replicated path by {d}"
            );
        }
        // Distinct samples: the comparison is not between constants.
        let gap = max_diff(&fast.actions[0].to_vec(), &fast.actions[1].to_vec());
        assert!(gap > 1e-3, "grasps 0 and 1 coincide ({gap})");
        let aff = odg_model::training::predict_affordance(&generator.model, &obs(1))
            .expect("affordance")
            .into_data()
            .convert::<f64>()
            .try_into_vec::<f64>()
            .expect("f64");
        let got: Vec<f64> = fast.affordance.iter().map(|&a| a as f64).collect();
        assert!(max_diff(&got, &aff) < 1e-5, "affordance differs");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn splitting_the_euler_loop_over_threads_does_not_change_the_grasps() {
        let (mut generator, dir) = tiny_generator("threads");
        let object = ObjectInput::from_pool("mug/000", generator.num_points()).expect("mug");
        let views = render_views(&object, generator.view_size_px()).expect("views");
        let mut runs = Vec::new();
        for threads in [1, 2, 3] {
            generator.sampling_threads = threads;
            let (g, t) = generator
                .generate_timed(&object, &views, "lift the mug", 7, 4)
                .expect("generates");
            assert!(t.total_s >= t.sampling_s && t.sampling_s > 0.0, "{t:?}");
            assert_eq!(t.context_tokens, 5 + 3 * 4, "{t:?}"); // [CLS] lift the mug [SEP] + 3 views × 2×2 patches
            runs.push(g);
        }
        for r in &runs[1..] {
            for (a, b) in runs[0].actions.iter().zip(&r.actions) {
                let d = max_diff(&a.to_vec(), &b.to_vec());
                assert!(d < 1e-6, "a thread split moved a grasp by {d}");
            }
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn bad_requests_get_errors_naming_the_input() {
        let (generator, dir) = tiny_generator("bad");
        let object = ObjectInput::from_pool("mug/000", generator.num_points()).expect("mug");
        let views = render_views(&object, generator.view_size_px()).expect("views");
        let err = |r: Result<Generated>| r.expect_err("must be refused").to_string();
        // Empty / blank and 10,000-character instructions.
        let e = err(generator.generate(&object, &views, "", 10, 0));
        assert!(e.contains("instruction is empty"), "{e}");
        let e = err(generator.generate(&object, &views, "  \t ", 10, 0));
        assert!(e.contains("instruction is empty"), "{e}");
        let long = "pour ".repeat(2_000);
        let e = err(generator.generate(&object, &views, &long, 10, 0));
        assert!(
            e.contains("10000 characters") && e.contains("at most"),
            "{e}"
        );
        // A point cloud with NaN (given directly, not through a mesh).
        let mut nan = object.clone();
        nan.points[17][1] = f32::NAN;
        let e = err(generator.generate(&nan, &views, "lift", 10, 0));
        assert!(e.contains("point 17") && e.contains("non-finite"), "{e}");
        // A point cloud of the wrong size, views of the wrong size, a bad count.
        let mut short = object.clone();
        short.points.truncate(10);
        let e = err(generator.generate(&short, &views, "lift", 10, 0));
        assert!(e.contains("points") && e.contains("[10, 6]"), "{e}");
        let e = err(generator.generate(&object, &views[1..], "lift", 10, 0));
        assert!(
            e.contains("views") && e.contains("expected 3×3×16×16"),
            "{e}"
        );
        let e = err(generator.generate(&object, &views, "lift", 0, 0));
        assert!(e.contains("number of grasps 0"), "{e}");
        // A mesh with no faces.
        let mesh = dir.join("points_only.obj");
        std::fs::write(&mesh, "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\n").expect("write");
        let e = ObjectInput::from_mesh_file(&mesh, 64)
            .expect_err("no faces")
            .to_string();
        assert!(
            e.contains("points_only.obj") && e.contains("no faces"),
            "{e}"
        );
        // A checkpoint from another configuration: model.json says a wider DiT than the
        // weights hold.
        let other = dir.join("other");
        std::fs::create_dir_all(&other).expect("mkdir");
        std::fs::copy(
            dir.join(odg_train::checkpoint::WEIGHTS_FILE),
            other.join(odg_train::checkpoint::WEIGHTS_FILE),
        )
        .expect("copy");
        let mut meta = generator.checkpoint.clone();
        meta.config.dit.hidden_size *= 2;
        std::fs::write(
            other.join(odg_train::checkpoint::META_FILE),
            serde_json::to_string(&meta).expect("json"),
        )
        .expect("meta");
        let e = Generator::load(&other)
            .expect_err("another configuration")
            .to_string();
        assert!(
            e.contains("model.safetensors") && e.contains("another model configuration"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).ok();
    }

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

    #[test]
    fn a_qwen3_vl_checkpoint_generates_grasps_from_prompts() {
        let config = odg_train::fixture::tiny_qwen3_vl_config(false).expect("fixture config");
        let dir = tempfile::tempdir().expect("tempdir");
        let ckpt = odg_train::fixture::train_checkpoint_of(
            &config,
            dir.path(),
            "pour water from the mug",
            &odg_core::paths::minilm_dir(),
        )
        .expect("tiny qwen3-vl training run");
        let generator = Generator::load(&ckpt).expect("loads");
        let object = ObjectInput::from_pool("mug/000", generator.num_points()).expect("mug");
        let views = render_views(&object, generator.view_size_px()).expect("views");
        let a = generator
            .generate(&object, &views, "pour water from the mug", 3, 4)
            .expect("generates");
        assert_eq!(a.actions.len(), 3);
        assert!(
            a.actions
                .iter()
                .all(|g| g.to_vec().iter().all(|v| v.is_finite()))
        );
        assert_eq!(a.affordance.len(), generator.num_points());
        let b = generator
            .generate(&object, &views, "pour water from the mug", 3, 4)
            .expect("generates");
        assert_eq!(a.actions, b.actions, "same seed, same grasps");
        let c = generator
            .generate(&object, &views, "hand the mug over by its body", 3, 4)
            .expect("generates");
        assert_ne!(a.actions, c.actions, "the instruction reaches the model");
    }
}
