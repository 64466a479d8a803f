//! Where the installed external pieces (`scripts/setup` → `.deps/`) and the shared assets
//! (`../shared`) are.
//!
//! `.deps` is found from `$OPENDEXGRASP_DEPS` if set, else beside the checkout this binary was
//! built from. `../shared` from `$OPENDEXGRASP_SHARED`, else beside the checkout.

use std::path::PathBuf;

/// The repository root this crate was compiled in.
pub fn repo_root() -> PathBuf {
    // crates/core → ../..
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The folder `scripts/setup` installs into.
pub fn deps_dir() -> PathBuf {
    match std::env::var_os("OPENDEXGRASP_DEPS") {
        Some(p) => PathBuf::from(p),
        None => repo_root().join(".deps"),
    }
}

/// The shared folder beside the checkout (test assets, peer data, the paper), if present.
pub fn shared_dir() -> Option<PathBuf> {
    let p = match std::env::var_os("OPENDEXGRASP_SHARED") {
        Some(p) => PathBuf::from(p),
        None => repo_root().join("../shared"),
    };
    p.is_dir().then_some(p)
}

/// The gymnasium-robotics Shadow Hand MJCF folder (`hand/`), installed by `scripts/setup`.
pub fn shadow_hand_mjcf_dir() -> PathBuf {
    deps_dir().join("gymnasium_robotics/assets/hand")
}

/// The all-MiniLM-L6-v2 folder (safetensors, tokenizer.json, config.json).
pub fn minilm_dir() -> PathBuf {
    deps_dir().join("minilm")
}

/// A message for a missing installed piece.
pub fn missing_deps_hint(what: &str, path: &std::path::Path) -> String {
    format!(
        "{what} not found at {}: run `bash scripts/setup` first",
        path.display()
    )
}
