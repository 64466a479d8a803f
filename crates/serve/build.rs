//! Builds the web viewer (`web/`, three.js + vite from npm) into `web/dist` when it is missing
//! or older than its sources, then embeds every file of `web/dist` into the binary
//! (`$OUT_DIR/web_assets.rs`, read by `src/assets.rs`).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::SystemTime;

fn newest_mtime(path: &Path) -> Option<SystemTime> {
    let meta = std::fs::metadata(path).ok()?;
    if meta.is_file() {
        return meta.modified().ok();
    }
    let mut newest = None;
    for entry in std::fs::read_dir(path).ok()?.flatten() {
        if let Some(t) = newest_mtime(&entry.path()) {
            newest = Some(newest.map_or(t, |n: SystemTime| n.max(t)));
        }
    }
    newest
}

fn files_under(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<PathBuf> = entries.flatten().map(|e| e.path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            files_under(&p, out);
        } else {
            out.push(p);
        }
    }
}

fn fail(message: &str) -> ! {
    println!("cargo::error={message}");
    eprintln!("error: {message}");
    std::process::exit(1);
}

fn npm(web: &Path, args: &[&str]) {
    let status = Command::new("npm")
        .args(args)
        .current_dir(web)
        .status()
        .unwrap_or_else(|e| {
            fail(&format!(
                "odg-serve embeds the web viewer built from {} with npm, but `npm` could not be started ({e}); install Node.js 20+ with npm (Debian: apt-get install nodejs npm) or run bash scripts/setup",
                web.display()
            ))
        });
    if !status.success() {
        fail(&format!(
            "`npm {}` in {} failed ({status}); run it there by hand to see why",
            args.join(" "),
            web.display()
        ));
    }
}

fn main() {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let web = manifest.join("../../web");
    let dist = web.join("dist");
    let inputs = [
        "src",
        "index.html",
        "package.json",
        "package-lock.json",
        "vite.config.js",
    ];
    for i in inputs {
        println!("cargo::rerun-if-changed={}", web.join(i).display());
    }
    println!(
        "cargo::rerun-if-changed={}",
        dist.join("index.html").display()
    );
    let newest_input = inputs
        .iter()
        .filter_map(|i| newest_mtime(&web.join(i)))
        .max()
        .unwrap_or_else(|| fail(&format!("{} has no viewer sources", web.display())));
    let built = std::fs::metadata(dist.join("index.html"))
        .and_then(|m| m.modified())
        .ok();
    if built.is_none_or(|b| b < newest_input) {
        let lock = newest_mtime(&web.join("package-lock.json"));
        let installed = newest_mtime(&web.join("node_modules/.package-lock.json"));
        if installed.is_none() || installed < lock {
            npm(&web, &["ci", "--no-audit", "--no-fund"]);
        }
        npm(&web, &["run", "build"]);
    }
    let mut files = Vec::new();
    files_under(&dist, &mut files);
    if !files.iter().any(|f| f.ends_with("index.html")) {
        fail(&format!(
            "{} has no index.html after the build",
            dist.display()
        ));
    }
    let mut code = String::from(
        "/// Every file of web/dist: (path relative to dist, bytes).\npub static WEB_ASSETS: &[(&str, &[u8])] = &[\n",
    );
    for f in &files {
        let rel = f
            .strip_prefix(&dist)
            .expect("under dist")
            .to_string_lossy()
            .replace('\\', "/");
        let abs = f.canonicalize().expect("dist file exists");
        code.push_str(&format!(
            "    ({rel:?}, include_bytes!({:?})),\n",
            abs.display().to_string()
        ));
    }
    code.push_str("];\n");
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets it")).join("web_assets.rs");
    std::fs::write(&out, code).expect("writing web_assets.rs");
}
