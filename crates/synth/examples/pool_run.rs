//! The `opendexgrasp synth` run without the CLI binary (for benchmarking this crate alone):
//! `cargo run --release -p odg-synth --example pool_run -- OUT_DIR PER_OBJECT SEED CONFIG.json|- ID...`
//! Same library call (`run::run_objects`), same folder layout, resumable; prints the run's
//! figures and failure counts.
use odg_synth::pipeline::SynthConfig;
use odg_synth::run::{ObjectInput, run_objects};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 6 {
        eprintln!("usage: pool_run OUT_DIR PER_OBJECT SEED CONFIG.json|- ID...");
        std::process::exit(2);
    }
    let out = std::path::PathBuf::from(&args[1]);
    let per_object: usize = args[2].parse().expect("PER_OBJECT: a positive integer");
    let seed: u64 = args[3].parse().expect("SEED: an integer");
    let config: SynthConfig = if args[4] == "-" {
        SynthConfig::default()
    } else {
        serde_json::from_str(&std::fs::read_to_string(&args[4]).expect("CONFIG: readable"))
            .expect("CONFIG: a SynthConfig")
    };
    let pool = odg_objects::ObjectPool::builtin();
    let ids: Vec<String> = if args[5] == "all" {
        pool.ids()
    } else {
        args[5..].to_vec()
    };
    let hand =
        odg_synth::adapters::hand::synth_hand(odg_hand::HandModel::try_shadow_default().unwrap())
            .unwrap();
    let load = |id: &str| -> Result<ObjectInput, String> {
        let asset = pool.asset(id).map_err(|e| e.to_string())?;
        Ok(ObjectInput {
            id: asset.id,
            category: asset.category,
            mesh: asset.mesh,
            face_parts: asset.face_parts,
            part_names: asset.parts.iter().map(|p| p.name.clone()).collect(),
        })
    };
    let report =
        run_objects(&hand, &ids, load, &out, per_object, seed, &config, false).expect("run");
    println!(
        "objects {} done, {} skipped, {} without grasp; kept {} of {} candidates in {:.1} s: {:.4} grasps/s",
        report.objects_done,
        report.objects_skipped,
        report.objects_without_grasp.len(),
        report.kept,
        report.candidates,
        report.seconds,
        report.grasps_per_second()
    );
    let s = report.stage_seconds;
    println!(
        "time: optimise {:.1} s, post {:.1} s, simulate {:.1} s",
        s.optimize, s.postprocess, s.simulate
    );
    println!("failures: {:?}", report.failures);
    for (id, reason) in &report.objects_without_grasp {
        println!("  {id}: {reason}");
    }
}
