//! Helpers shared by the CLI end-to-end tests that need a trained checkpoint.

use std::path::PathBuf;
use std::sync::Arc;

use odg_model::config::OdgModelConfig;
use odg_train::batch::TrainingExample;
use odg_train::config::{StageConfig, TrainConfig};
use odg_train::trainer::{TrainData, TrainOptions, train};

/// Trains a 3-step tiny checkpoint on four synthetic examples that all carry `instruction`;
/// returns the temporary folder (kept alive by the caller) and the checkpoint folder in it.
pub fn train_tiny_checkpoint(instruction: &str) -> (tempfile::TempDir, PathBuf) {
    let minilm = odg_core::paths::minilm_dir();
    assert!(
        minilm.join("model.safetensors").exists(),
        "{} missing: run bash scripts/setup",
        minilm.display()
    );
    let mc = OdgModelConfig::tiny_for_tests();
    let view_len = 3 * 3 * 16 * 16;
    let ex = |i: usize| TrainingExample {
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
    let tmp = tempfile::tempdir().expect("tempdir");
    let out = train(
        &mc,
        &tc,
        &TrainData {
            coverage: (0..4).map(ex).collect(),
            alignment: vec![],
        },
        &TrainOptions {
            out_dir: tmp.path().to_path_buf(),
            resume: false,
            stop_after: None,
            progress: false,
            minilm_dir: minilm,
        },
    )
    .expect("tiny training run");
    (tmp, out.checkpoint_dir)
}
