//! `opendexgrasp serve`: start-up refusals (no model, non-loopback address, bad flags).

use std::process::Command;

fn serve(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_opendexgrasp"))
        .arg("serve")
        .args(args)
        .output()
        .expect("the binary runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn serve_refuses_a_missing_checkpoint_a_remote_address_and_a_bad_timeout() {
    let (ok, err) = serve(&["--model", "/nonexistent/ckpt", "--addr", "127.0.0.1:0"]);
    assert!(!ok);
    assert!(
        err.contains("/nonexistent/ckpt") && err.contains("model.json"),
        "{err}"
    );
    let (ok, err) = serve(&["--model", "/nonexistent/ckpt", "--addr", "0.0.0.0:0"]);
    assert!(!ok);
    assert!(
        err.contains("0.0.0.0:0") && err.contains("--allow-remote"),
        "{err}"
    );
    let (ok, err) = serve(&["--model", "/nonexistent/ckpt", "--timeout-s=-1"]);
    assert!(!ok);
    assert!(err.contains("--timeout-s"), "{err}");
    let (ok, err) = serve(&["--addr", "not-an-address"]);
    assert!(!ok);
    assert!(err.contains("--addr"), "{err}");
}
