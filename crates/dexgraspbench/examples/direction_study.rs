//! Development driver for choosing the direction order and early-stop settings:
//! `cargo run --release -p odg-dexgraspbench --example direction_study -- <data dir> <out.jsonl> [N]`.
//!
//! For each grasp (all, or `N` spread over the file) runs the shared approach and then every
//! direction through all its checks (no early stop) and appends one JSON line: the id, the
//! initial object pose and the object pose after every check of every direction
//! (`Evaluator::hold_trajectories`); `null` trajectories for a pregrasp rejected for
//! penetration. The verdict of any direction order or settled-stop rule follows from these
//! poses without simulating again (`scripts/dexgraspbench_direction_study.py`). Ids already in
//! `out.jsonl` are skipped, so a killed run resumes. Also prints each scene's build time.
use odg_dexgraspbench::{Evaluator, ObjectAssets, PeerData, ProtocolConfig, scene::DgbScene};
use rayon::prelude::*;
use std::collections::{BTreeMap, HashSet};
use std::io::{BufRead, Write};
use std::sync::Mutex;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let data = PeerData::try_load(std::path::Path::new(&args[1])).expect("peer data");
    let out_path = std::path::PathBuf::from(&args[2]);
    let n = args
        .get(3)
        .map(|s| s.parse::<usize>().expect("N"))
        .unwrap_or(data.grasps.len());
    let done: HashSet<String> = std::fs::File::open(&out_path)
        .map(|f| {
            std::io::BufReader::new(f)
                .lines()
                .map_while(Result::ok)
                .filter_map(|l| {
                    serde_json::from_str::<serde_json::Value>(&l)
                        .ok()
                        .and_then(|v| v["id"].as_str().map(str::to_string))
                })
                .collect()
        })
        .unwrap_or_default();
    let todo: Vec<usize> = data
        .spread_sample(n)
        .into_iter()
        .filter(|&i| !done.contains(&data.grasps[i].id))
        .collect();
    eprintln!("{} done, {} to do", done.len(), todo.len());
    let cfg = ProtocolConfig::default();
    let mut keys: Vec<(std::path::PathBuf, u64)> = todo
        .iter()
        .map(|&i| {
            (
                data.grasps[i].obj_path.clone(),
                data.grasps[i].obj_scale.to_bits(),
            )
        })
        .collect();
    keys.sort();
    keys.dedup();
    let t0 = Instant::now();
    let scenes: Vec<DgbScene> = keys
        .par_iter()
        .map(|(dir, bits)| {
            let t = Instant::now();
            let assets = ObjectAssets::try_load(dir, cfg.piece_order).expect("object");
            let s = DgbScene::try_build(&data.hand_xml, &assets, f64::from_bits(*bits), &cfg)
                .expect("scene");
            eprintln!(
                "scene {} x{}: {:.2} s",
                dir.file_name().unwrap().to_string_lossy(),
                f64::from_bits(*bits),
                t.elapsed().as_secs_f64()
            );
            s
        })
        .collect();
    eprintln!("all scenes: {:.2} s wall", t0.elapsed().as_secs_f64());
    let index: BTreeMap<_, _> = keys.into_iter().enumerate().map(|(i, k)| (k, i)).collect();
    let out = Mutex::new(
        std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&out_path)
            .expect("output file"),
    );
    let count = std::sync::atomic::AtomicUsize::new(0);
    todo.par_iter().with_max_len(1).for_each(|&i| {
        let g = &data.grasps[i];
        let scene = &scenes[index[&(g.obj_path.clone(), g.obj_scale.to_bits())]];
        let t = Instant::now();
        let line = match Evaluator::new(scene, &cfg).hold_trajectories(g) {
            Ok(tr) => serde_json::json!({"id": g.id, "seconds": t.elapsed().as_secs_f64(), "trajectories": tr}),
            Err(e) => serde_json::json!({"id": g.id, "seconds": t.elapsed().as_secs_f64(), "error": e.to_string()}),
        };
        writeln!(out.lock().unwrap(), "{line}").expect("write");
        let k = count.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        if k % 20 == 0 {
            eprintln!("{k}/{} in {:.0} s", todo.len(), t0.elapsed().as_secs_f64());
        }
    });
    eprintln!("total {:.1} s wall", t0.elapsed().as_secs_f64());
}
