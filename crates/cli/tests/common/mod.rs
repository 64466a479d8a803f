//! Helpers shared by the CLI end-to-end tests that need a trained checkpoint.

use std::path::PathBuf;

/// Trains a 3-step tiny checkpoint ([`odg_train::fixture::train_tiny_checkpoint`]) on four
/// synthetic examples that all carry `instruction`; returns the temporary folder (kept alive by
/// the caller) and the checkpoint folder in it.
pub fn train_tiny_checkpoint(instruction: &str) -> (tempfile::TempDir, PathBuf) {
    let minilm = odg_core::paths::minilm_dir();
    assert!(
        minilm.join("model.safetensors").exists(),
        "{} missing: run bash scripts/setup",
        minilm.display()
    );
    let tmp = tempfile::tempdir().expect("tempdir");
    let ckpt = odg_train::fixture::train_tiny_checkpoint(tmp.path(), instruction, &minilm)
        .expect("tiny training run");
    (tmp, ckpt)
}
