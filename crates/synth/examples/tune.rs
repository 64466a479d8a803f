//! Tuning aid: optimises candidates on one pool object and prints the energy terms and how
//! many pass the filters (no simulation). `cargo run --release -p odg-synth --example tune --
//! OBJECT N ITERATIONS [config.json]`.
use odg_synth::pipeline::{PreparedObject, SynthConfig};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let id = args.get(1).map(String::as_str).unwrap_or("ball/000");
    let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(16);
    let iters: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(400);
    let mut config: SynthConfig = match args.get(4) {
        Some(p) => serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap(),
        None => SynthConfig::default(),
    };
    config.optimizer.iterations = iters;
    let pool = odg_objects::ObjectPool::builtin();
    let asset = pool.asset(id).unwrap();
    let names: Vec<String> = asset.parts.iter().map(|p| p.name.clone()).collect();
    let hand =
        odg_synth::adapters::hand::synth_hand(odg_hand::HandModel::try_shadow_default().unwrap())
            .unwrap();
    let t = Instant::now();
    let prepared = PreparedObject::try_new(
        id,
        &asset.category,
        &asset.mesh,
        &asset.face_parts,
        &names,
        &config,
        0,
    )
    .unwrap();
    println!(
        "prepared in {:.2} s; hull width {:.3} m",
        t.elapsed().as_secs_f64(),
        prepared.hull.min_width_m()
    );
    let surface = prepared.energy_surface();
    let obj = prepared.synth_object(&surface);
    let t = Instant::now();
    let batch = odg_synth::optimize::optimize_batch(
        &hand,
        &obj,
        &prepared.hull,
        &config.weights,
        &config.init,
        &config.optimizer,
        1,
        0,
        n,
    )
    .unwrap();
    let secs = t.elapsed().as_secs_f64();
    println!(
        "{n} candidates × {iters} iterations in {secs:.2} s ({:.1} µs per iteration)",
        secs * 1e6 / (n * iters) as f64
    );
    let f = &config.filters;
    let mut pass = 0;
    for c in &batch {
        let t = &c.terms;
        let (depth, contacts) =
            odg_synth::pipeline::grasp_contacts(&hand, &prepared, &c.action, &config.post).unwrap();
        let ok = t.force_closure <= f.max_force_closure && t.distance_m <= f.max_distance_m;
        pass += (ok && depth <= f.max_penetration_depth_m) as usize;
        println!(
            "#{:2} E {:7.3} fc {:6.3} dis {:6.4} penO {:6.4} penH {:6.4} spen {:6.4} jl {:6.3} acc {:.2} depth {:5.1} mm contacts {}",
            c.index,
            t.total,
            t.force_closure,
            t.distance_m,
            t.penetration_object_m,
            t.penetration_hand_m,
            t.self_penetration_m,
            t.joint_limits_rad,
            c.acceptance_rate,
            depth * 1e3,
            contacts.len()
        );
    }
    println!("pass energy+depth: {pass}/{n}");
}
