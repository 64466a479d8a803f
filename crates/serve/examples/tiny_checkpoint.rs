//! Writes the tests' tiny random-weight checkpoint (3 training steps on synthetic examples)
//! to a folder, for `opendexgrasp serve bench` when no trained model exists:
//! `cargo run -p odg-serve --example tiny_checkpoint -- OUT_DIR`. Its grasps are meaningless;
//! its cost per request is the tiny model's, not the paper-size model's.

#[path = "../tests/common/mod.rs"]
mod common;

fn main() {
    let Some(out) = std::env::args().nth(1) else {
        eprintln!("usage: tiny_checkpoint OUT_DIR");
        std::process::exit(2);
    };
    let (_tmp, ckpt) = common::train_tiny_checkpoint();
    let out = std::path::PathBuf::from(out);
    std::fs::create_dir_all(&out).unwrap_or_else(|e| panic!("creating {}: {e}", out.display()));
    for entry in std::fs::read_dir(&ckpt).expect("checkpoint folder") {
        let p = entry.expect("entry").path();
        if p.is_file() {
            let to = out.join(p.file_name().expect("name"));
            std::fs::copy(&p, &to).unwrap_or_else(|e| panic!("copying to {}: {e}", to.display()));
        }
    }
    println!("tiny checkpoint in {}", out.display());
}
