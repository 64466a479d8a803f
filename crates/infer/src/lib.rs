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

pub mod generate;
pub mod input;
pub mod instruction;
pub mod output;
pub mod rank;
pub mod refine;

pub use generate::{Generated, Generator, StageTimes, sampling_matmul_flops};
pub use input::{ObjectInput, check_points, load_views, render_views};
pub use output::{
    FrameFile, SQUEEZE_RAD, action_values, grasp_picture, read_frame, squeeze, to_frame,
};

#[cfg(test)]
use generate::InstructionInput;
use std::path::PathBuf;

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

#[cfg(test)]
mod tests {
    use super::*;
    use burn::prelude::*;
    use burn::tensor::TensorData;
    use odg_core::GraspAction;
    use odg_core::math::Iso3;
    use odg_model::data::ActionNormalizer;
    use odg_model::model::{Observation, OdgModel};
    use odg_model::training::Checkpoint;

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
