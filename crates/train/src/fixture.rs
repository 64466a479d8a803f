//! A tiny trained checkpoint for other crates' tests (the CLI's and the server's end-to-end
//! tests need a real checkpoint folder, not a trained model): 3 training steps of
//! [`OdgModelConfig::tiny_for_tests`] on four synthetic examples. Real code, meaningless grasps.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use odg_model::config::OdgModelConfig;

use crate::Result;
use crate::batch::TrainingExample;
use crate::config::{StageConfig, TrainConfig};
use crate::trainer::{TrainData, TrainOptions, train};

/// Trains the tiny checkpoint into `out_dir` on four synthetic examples that all carry
/// `instruction`, with the MiniLM weights in `minilm_dir`; returns the checkpoint folder.
pub fn train_tiny_checkpoint(
    out_dir: &Path,
    instruction: &str,
    minilm_dir: &Path,
) -> Result<PathBuf> {
    train_checkpoint_of(
        &OdgModelConfig::tiny_for_tests(),
        out_dir,
        instruction,
        minilm_dir,
    )
}

/// [`train_tiny_checkpoint`] for another (small) model configuration, e.g. the tiny one with
/// another encoder.
pub fn train_checkpoint_of(
    mc: &OdgModelConfig,
    out_dir: &Path,
    instruction: &str,
    minilm_dir: &Path,
) -> Result<PathBuf> {
    let view_len: usize = crate::data::example_shape(mc)?.views.iter().product();
    let example = |i: usize| TrainingExample {
        object_id: format!("o{i}"),
        points: Arc::new(
            (0..mc.num_points * 6)
                .map(|k| ((k * 7 + i) % 13) as f32 / 200.0)
                .collect(),
        ),
        views: Arc::new(vec![0.5; view_len]),
        instruction: instruction.into(),
        action: (0..31).map(|k| ((k + i) % 5) as f64 * 0.1).collect(),
        affordance: None,
    };
    let mut tc = TrainConfig::small();
    tc.batch_size = 2;
    tc.coverage = StageConfig {
        steps: 3,
        warmup_steps: 1,
        min_lr_ratio: 0.01,
    };
    tc.alignment = StageConfig {
        steps: 0,
        warmup_steps: 0,
        min_lr_ratio: 0.01,
    };
    let out = train(
        mc,
        &tc,
        &TrainData {
            coverage: (0..4).map(example).collect(),
            alignment: vec![],
        },
        &TrainOptions {
            out_dir: out_dir.to_path_buf(),
            resume: false,
            stop_after: None,
            progress: false,
            minilm_dir: minilm_dir.to_path_buf(),
        },
    )?;
    Ok(out.checkpoint_dir)
}

/// The tiny config with odg-model's tiny random Qwen3-VL fixture
/// (`crates/model/tests/fixtures/qwen3_vl_tiny_odg`, read from the source tree) as its encoder:
/// three 16-px views, all three text layers as conditioning; backbone `trainable` or frozen.
pub fn tiny_qwen3_vl_config(trainable: bool) -> Result<OdgModelConfig> {
    use odg_model::config::EncoderConfig;
    use odg_model::model::encoder::qwen3_vl::Qwen3VlArch;
    let dir =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../model/tests/fixtures/qwen3_vl_tiny_odg");
    let arch =
        Qwen3VlArch::from_file(&dir.join("config.json")).map_err(odg_model::ModelError::from)?;
    let mut q = arch.to_model_config(3, Some(dir));
    q.num_views = 3;
    q.image_size = 16;
    q.max_text_tokens = 16;
    q.trainable = trainable;
    let mut config = OdgModelConfig::tiny_for_tests();
    config.encoder = EncoderConfig::Qwen3Vl(q);
    Ok(config)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tiny_checkpoint_folder_holds_weights_and_config() {
        let minilm = odg_core::paths::minilm_dir();
        if !minilm.join("model.safetensors").exists() {
            panic!("{} missing: run bash scripts/setup", minilm.display());
        }
        let tmp = tempfile::tempdir().unwrap();
        let ckpt = train_tiny_checkpoint(tmp.path(), "pour water", &minilm).unwrap();
        assert!(ckpt.join("model.safetensors").is_file());
        assert!(ckpt.join("model.json").is_file());
    }
}
