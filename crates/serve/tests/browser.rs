//! End to end: the viewer in headless Chromium (Debian `chromium`, playwright-core from
//! `web/node_modules`) asks the real server for grasps; the canvas must show them.
//! Skipped (with a message) only when Chromium or playwright-core is missing and `CI` is
//! unset; under `CI=true` it must run.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn web_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../web")
}

fn chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    ["/usr/bin/chromium", "/usr/bin/chromium-browser"]
        .iter()
        .map(PathBuf::from)
        .find(|p| p.exists())
}

/// Standard deviation of the luminance of an RGB(A) PNG, and its pixel count.
fn luminance_std(png_path: &Path) -> (f64, usize) {
    let file = std::fs::File::open(png_path).expect("screenshot file");
    let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().expect("a PNG");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut buf).expect("a frame");
    let channels = info.color_type.samples();
    assert!(
        channels >= 3,
        "an RGB screenshot, got {:?}",
        info.color_type
    );
    let lum: Vec<f64> = buf[..info.buffer_size()]
        .chunks_exact(channels)
        .map(|p| 0.299 * p[0] as f64 + 0.587 * p[1] as f64 + 0.114 * p[2] as f64)
        .collect();
    let mean = lum.iter().sum::<f64>() / lum.len() as f64;
    let var = lum.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / lum.len() as f64;
    (var.sqrt(), lum.len())
}

#[test]
fn the_viewer_draws_generated_grasps_in_headless_chromium() {
    let in_ci = std::env::var("CI").is_ok_and(|v| !v.is_empty() && v != "false" && v != "0");
    let web = web_dir();
    let playwright = web.join("node_modules/playwright-core");
    let chromium = chromium();
    let node_ok = Command::new("node").arg("--version").output().is_ok();
    if chromium.is_none() || !playwright.exists() || !node_ok {
        let what = format!(
            "chromium: {:?}, {}: {}, node: {}",
            chromium,
            playwright.display(),
            playwright.exists(),
            node_ok
        );
        assert!(
            !in_ci,
            "CI=true but the browser test cannot run ({what}): run bash scripts/setup (installs Debian chromium and web/node_modules)"
        );
        eprintln!(
            "SKIPPED: the headless-Chromium viewer test needs chromium, node and playwright-core ({what}); run bash scripts/setup"
        );
        return;
    }
    let s = common::start(|_| {});
    let out_dir = tempfile::tempdir().expect("tempdir");
    let shot = out_dir.path().join("canvas.png");
    let n = 3;
    let output = Command::new("node")
        .arg(web.join("e2e/viewer.mjs"))
        .arg(s.url("/"))
        .arg(&shot)
        .arg(n.to_string())
        .arg("mug/000")
        .arg("pick up the mug by its handle")
        .env("CHROMIUM", chromium.expect("checked"))
        .current_dir(&web)
        .output()
        .expect("node starts");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success(),
        "the browser script failed ({}):\n{stdout}\n{stderr}",
        output.status
    );
    let line = stdout
        .lines()
        .find_map(|l| l.strip_prefix("ODG_STATE "))
        .unwrap_or_else(|| panic!("no ODG_STATE line:\n{stdout}\n{stderr}"));
    let st: serde_json::Value = serde_json::from_str(line).expect("state JSON");
    let g = &st["generated"];
    assert!(g["error"].is_null(), "the page reported an error: {st}");
    assert_eq!(g["grasps"], n, "{st}");
    assert_eq!(g["drawn"], true, "{st}");
    assert_eq!(g["points"], 64, "the affordance points are drawn: {st}");
    assert!(g["handLinksDrawn"].as_u64().expect("links") >= 16, "{st}");
    assert_eq!(
        st["stepped"]["current"], 1,
        "stepping shows the next grasp: {st}"
    );
    assert_eq!(st["stepped"]["drawn"], true, "{st}");
    assert_eq!(st["metricsRows"], 5, "the metrics table is shown: {st}");
    let (std, pixels) = luminance_std(&shot);
    assert!(
        pixels > 100_000,
        "a full canvas screenshot, got {pixels} pixels"
    );
    assert!(
        std > 8.0,
        "the canvas is blank-ish (luminance std {std:.2}); stdout:\n{stdout}"
    );
}
