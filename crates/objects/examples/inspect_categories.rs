//! For category authors: meshes every instance of the named categories (or `all`), checks what
//! the pool's tests check (closed, outward, one piece, every face labelled, every part present,
//! size classes as designed), prints sizes, the spread between instances, and writes a sheet of
//! front, side and top views per category to `<out>/<category>.png`.
//!
//!     cargo run --release -p odg-objects --example inspect_categories -- dish camera --out /tmp/inspect

use odg_objects::validate::{check_closed_manifold, connected_components};
use odg_objects::{ObjectPool, find_category};
use odg_render::{ColouredMesh, Image, ObjectView, RenderConfig, object_view};
use rayon::prelude::*;
use std::path::PathBuf;

fn main() {
    if let Err(e) = run() {
        eprintln!("inspect_categories: {e}");
        std::process::exit(2);
    }
}

fn run() -> Result<(), String> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let mut out = PathBuf::from("/tmp/inspect");
    if let Some(i) = args.iter().position(|a| a == "--out") {
        out = PathBuf::from(args.get(i + 1).ok_or("--out needs a folder: --out DIR")?);
        args.drain(i..i + 2);
    }
    std::fs::create_dir_all(&out).map_err(|e| format!("creating {}: {e}", out.display()))?;
    let pool = ObjectPool::builtin();
    let names: Vec<String> = if args.is_empty() || args[0] == "all" {
        pool.categories().iter().map(|c| c.name.clone()).collect()
    } else {
        args
    };
    let mut failures = 0;
    for name in &names {
        let c = match pool.category(name) {
            Ok(c) => c,
            Err(e) => {
                println!("{e}");
                failures += 1;
                continue;
            }
        };
        let spec = find_category(name).ok_or(format!("{name}: no such category"))?;
        println!(
            "== {} ({:?}, {:?}, role {:?}): σ(diagonal) = {:.2} cm, {} size classes (designed {})",
            c.name,
            c.functionality,
            c.exposure,
            c.benchmark_role,
            c.diagonal_std_m * 100.0,
            c.size_class_count,
            spec.designed_size_classes
        );
        if c.size_class_count != spec.designed_size_classes {
            println!("   FAIL: size classes differ from designed_size_classes");
            failures += 1;
        }
        let cfg = RenderConfig {
            size_px: 160,
            ..RenderConfig::default()
        };
        let results: Vec<(String, Vec<Image>)> = c
            .instances
            .par_iter()
            .map(|i| {
                let a = match pool.asset(&i.id) {
                    Ok(a) => a,
                    Err(e) => return (format!("FAIL {}: {e}", i.id), vec![]),
                };
                let mut problems = Vec::new();
                if let Err(e) = check_closed_manifold(&a.mesh) {
                    problems.push(e.to_string());
                }
                if a.mesh.signed_volume() <= 0.0 {
                    problems.push("volume not positive".into());
                }
                let comps = connected_components(&a.mesh);
                if comps != 1 {
                    problems.push(format!("{comps} connected components"));
                }
                for (k, n) in a.faces_per_part().iter().enumerate() {
                    if *n == 0 {
                        problems.push(format!("part {:?} has no faces", a.parts[k].name));
                    }
                }
                let e = i.extents_m;
                let line = format!(
                    "{} {:<6} {:<14} extents {:5.1} × {:5.1} × {:5.1} cm, diagonal {:5.1} cm, {} faces{}",
                    if problems.is_empty() { "ok  " } else { "FAIL" },
                    i.size_class.as_str(),
                    i.split.as_str(),
                    e[0] * 100.0,
                    e[1] * 100.0,
                    e[2] * 100.0,
                    i.max_diagonal_m * 100.0,
                    a.mesh.faces.len(),
                    if problems.is_empty() {
                        String::new()
                    } else {
                        format!(": {}", problems.join("; "))
                    }
                );
                let coloured = [ColouredMesh {
                    mesh: &a.mesh,
                    face_colours: a.face_colours(),
                }];
                let views = ObjectView::ALL
                    .iter()
                    .filter_map(|v| object_view(&coloured, *v, &cfg).ok())
                    .collect();
                (format!("   {} {line}", i.id), views)
            })
            .collect();
        let mut images = Vec::new();
        for (line, views) in results {
            if line.contains("FAIL") {
                failures += 1;
            }
            println!("{line}");
            images.extend(views);
        }
        if let Some(sheet) = Image::tile(&images, 6, 4, [255, 255, 255]) {
            let path = out.join(format!("{}.png", c.name));
            sheet
                .save_png(&path)
                .map_err(|e| format!("writing {}: {e}", path.display()))?;
            println!(
                "   views (front, side, top per instance): {}",
                path.display()
            );
        }
        match odg_objects::variation::category_spread(&pool, name) {
            Ok(s) => println!(
                "   spread: mean Chamfer / diagonal {:.3}, closest pair {:.3} (mean Chamfer {:.1} mm)",
                s.mean_relative_chamfer,
                s.min_relative_chamfer,
                s.mean_chamfer_m * 1000.0
            ),
            Err(e) => println!("   spread: {e}"),
        }
    }
    println!("{failures} failures");
    if failures > 0 {
        std::process::exit(1);
    }
    Ok(())
}
