//! Inference and training benchmark of the default CPU configuration
//! (`OdgModelConfig::default()`), in one process:
//!
//! 1. the CPU's f32 matmul peak, measured with a large burn matmul (burn-flex → gemm, all
//!    rayon threads) and with the same matmul restricted to one thread;
//! 2. `Generator::generate_timed` for 10 grasps of mug/000, "pour water from the mug",
//!    32 Euler steps: per-stage times, total latency, with the Euler loop split over all
//!    cores (the default) and on one core; the sampling loop's FLOP count (matmuls, counted
//!    from the config: [`odg_infer::sampling_matmul_flops`]) and its share of the peak;
//! 3. training samples/s: `odg_train::train` with the CPU schedule's batch (8) on copies of
//!    the mug observation, median seconds per optimiser step after the first;
//! 4. peak resident memory (`VmHWM`) of the inference part and of the training part (the
//!    high-water mark is reset between the parts through `/proc/self/clear_refs`).
//!
//! The weights are freshly initialised (latency and throughput do not depend on their
//! values). Prints a human summary and one JSON line.
//!
//! `cargo run --release -p odg-infer --example latency -- [repeats] [train_steps]`

use std::time::Instant;

use burn::prelude::*;
use odg_model::config::OdgModelConfig;
use odg_model::data::ActionNormalizer;
use odg_model::model::OdgModel;
use odg_model::training::Checkpoint;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// `VmHWM` of this process in MiB, if /proc says.
fn peak_rss_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

/// Resets the `VmHWM` high-water mark to the current RSS (Linux ≥ 4.0); false if refused.
fn reset_peak_rss() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

/// Best GFLOP/s of `reps` `[n, n] × [n, n]` f32 burn matmuls.
fn matmul_peak_gflops(n: usize, reps: usize, device: &Device) -> f64 {
    let a = Tensor::<2>::random(
        [n, n],
        burn::tensor::Distribution::Uniform(-1.0, 1.0),
        device,
    );
    let b = Tensor::<2>::random(
        [n, n],
        burn::tensor::Distribution::Uniform(-1.0, 1.0),
        device,
    );
    let _ = a.clone().matmul(b.clone()).into_data(); // warm-up
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        let t = Instant::now();
        let c = a.clone().matmul(b.clone());
        let _ = c.narrow(0, 0, 1).into_data();
        best = best.min(t.elapsed().as_secs_f64());
    }
    2.0 * (n as f64).powi(3) / best / 1e9
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let repeats: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(5);
    let train_steps: u64 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(6);
    if repeats == 0 || train_steps < 2 {
        return Err(
            "repeats must be >= 1 and train_steps >= 2 (the first step is a warm-up)".into(),
        );
    }
    let config = OdgModelConfig::default();
    let device = Device::flex();
    device.seed(0);
    let threads = rayon::current_num_threads();

    // 1. Peak.
    let peak_all = matmul_peak_gflops(2048, 5, &device);
    let single = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let peak_one = single.install(|| matmul_peak_gflops(2048, 3, &device));
    println!(
        "f32 matmul peak (2048³ burn matmul, best of runs): {peak_all:.1} GFLOP/s on {threads} threads, {peak_one:.1} GFLOP/s on 1"
    );

    // 2. Inference.
    reset_peak_rss();
    let model = OdgModel::try_new(&config, &device)?;
    let trainable_params = model.num_params();
    let dir = std::env::temp_dir().join(format!("odg-latency-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    odg_train::params::save_safetensors(
        &dir.join(odg_train::checkpoint::WEIGHTS_FILE),
        &odg_train::params::snapshot(&model),
        None,
    )?;
    let meta = Checkpoint {
        config: config.clone(),
        action_normalizer: ActionNormalizer::identity(config.action_dim),
    };
    std::fs::write(
        dir.join(odg_train::checkpoint::META_FILE),
        serde_json::to_string(&meta)?,
    )?;
    let mut generator = odg_infer::Generator::load(&dir)?;
    let object = odg_infer::ObjectInput::from_pool("mug/000", generator.num_points())?;
    let views = odg_infer::render_views(&object, generator.view_size_px())?;
    let instruction = "pour water from the mug";
    let n = 10;
    let runs = |generator: &odg_infer::Generator| -> Result<Vec<odg_infer::StageTimes>, odg_infer::InferError> {
        let mut out = Vec::new();
        for r in 0..=repeats {
            let (g, t) = generator.generate_timed(&object, &views, instruction, n, r as u64)?;
            assert_eq!(g.actions.len(), n);
            if r > 0 {
                out.push(t);
            }
        }
        Ok(out)
    };
    let parallel = runs(&generator)?;
    let default_threads = generator.sampling_threads;
    generator.sampling_threads = 1;
    let serial = runs(&generator)?;
    generator.sampling_threads = default_threads;
    let inference_peak_mib = peak_rss_mib();
    let pick = |ts: &[odg_infer::StageTimes], f: fn(&odg_infer::StageTimes) -> f64| {
        median(ts.iter().map(f).collect())
    };
    let context_tokens = parallel[0].context_tokens;
    let flops = odg_infer::sampling_matmul_flops(&config, n, context_tokens);
    let gflop = flops as f64 / 1e9;
    for (name, ts) in [
        (
            format!("Euler loop split over {default_threads} threads"),
            &parallel,
        ),
        ("Euler loop on 1 thread".to_string(), &serial),
    ] {
        let sampling = pick(ts, |t| t.sampling_s);
        println!(
            "{name}: total median {:.1} ms (min {:.1}) | text {:.1} | encoder {:.1} | pointnet {:.1} | dit k/v {:.1} | sampling {:.1} | affordance {:.1} ms | sampling {:.1} GFLOP/s = {:.1}% of the {threads}-thread peak, {:.1}% of the 1-thread peak",
            pick(ts, |t| t.total_s) * 1e3,
            ts.iter().map(|t| t.total_s).fold(f64::INFINITY, f64::min) * 1e3,
            pick(ts, |t| t.text_s) * 1e3,
            pick(ts, |t| t.encoder_s) * 1e3,
            pick(ts, |t| t.pointnet_s) * 1e3,
            pick(ts, |t| t.dit_context_s) * 1e3,
            sampling * 1e3,
            pick(ts, |t| t.affordance_s) * 1e3,
            gflop / sampling,
            100.0 * gflop / sampling / peak_all,
            100.0 * gflop / sampling / peak_one,
        );
    }
    println!(
        "sampling loop: {gflop:.3} GFLOP of matmuls ({n} samples × {} steps, context {context_tokens} tokens)",
        config.flow.num_euler_steps
    );
    std::fs::remove_dir_all(&dir).ok();
    drop(generator);

    // 3. Training.
    let reset_ok = reset_peak_rss();
    let train_config = {
        let mut c = odg_train::config::TrainConfig::small();
        c.coverage.steps = train_steps;
        c.coverage.warmup_steps = 1;
        c.alignment.steps = 0;
        c.alignment.warmup_steps = 0;
        c.frozen_steps = 0; // every group trains, as after the frozen stage
        c.checkpoint_every = train_steps;
        c
    };
    let batch = train_config.batch_size;
    let points: Vec<f32> = object.points.iter().flatten().copied().collect();
    let points = std::sync::Arc::new(points);
    let views = std::sync::Arc::new(views);
    let base = odg_core::GraspAction::from_pose(
        &odg_core::math::Iso3::translation(0.0, -0.12, 0.05),
        [0.2; 22],
    );
    let examples: Vec<odg_train::batch::TrainingExample> = (0..2 * batch)
        .map(|i| {
            let mut action = base.to_vec();
            action[0] += 0.005 * i as f64; // distinct targets so the normaliser has spread
            action[9 + i % 22] += 0.1;
            odg_train::batch::TrainingExample {
                object_id: "mug/000".into(),
                points: points.clone(),
                views: views.clone(),
                instruction: instruction.into(),
                action,
                affordance: Some(
                    object
                        .points
                        .iter()
                        .map(|p| if p[1] < 0.0 { 1.0 } else { 0.0 })
                        .collect(),
                ),
            }
        })
        .collect();
    let out_dir = std::env::temp_dir().join(format!("odg-train-bench-{}", std::process::id()));
    let started = Instant::now();
    odg_train::trainer::train(
        &config,
        &train_config,
        &odg_train::trainer::TrainData {
            coverage: examples,
            alignment: Vec::new(),
        },
        &odg_train::trainer::TrainOptions {
            out_dir: out_dir.clone(),
            resume: false,
            stop_after: None,
            progress: false,
            minilm_dir: odg_core::paths::minilm_dir(),
        },
    )?;
    let train_wall_s = started.elapsed().as_secs_f64();
    let train_peak_mib = peak_rss_mib();
    let step_s: Vec<f64> = std::fs::read_to_string(out_dir.join("metrics.jsonl"))?
        .lines()
        .skip(1) // the first step warms allocations up
        .map(|l| -> Result<f64, Box<dyn std::error::Error>> {
            let v: serde_json::Value = serde_json::from_str(l)?;
            v["seconds"]
                .as_f64()
                .ok_or_else(|| "metrics line without seconds".into())
        })
        .collect::<Result<_, _>>()?;
    let step_median_s = median(step_s.clone());
    std::fs::remove_dir_all(&out_dir).ok();
    println!(
        "training: batch {batch}, median {:.3} s per optimiser step over {} steps after the first = {:.2} samples/s ({train_wall_s:.1} s wall incl. MiniLM load and checkpoint)",
        step_median_s,
        step_s.len(),
        batch as f64 / step_median_s
    );
    let mib = |m: Option<f64>| m.map_or("null".to_string(), |v| format!("{v:.1}"));
    println!(
        "peak RSS (VmHWM): inference {} MiB, training {} MiB{}",
        mib(inference_peak_mib),
        mib(train_peak_mib),
        if reset_ok {
            ""
        } else {
            " (clear_refs refused: the training figure is the whole process's peak)"
        }
    );
    let s = |ts: &[odg_infer::StageTimes], f: fn(&odg_infer::StageTimes) -> f64| pick(ts, f);
    println!(
        "{{\"grasps\": {n}, \"euler_steps\": {}, \"trainable_params\": {}, \"threads\": {threads}, \"peak_gflops_all_threads\": {peak_all:.2}, \"peak_gflops_one_thread\": {peak_one:.2}, \"sampling_gflop\": {gflop:.4}, \"context_tokens\": {context_tokens}, \"total_median_s\": {:.4}, \"sampling_median_s\": {:.4}, \"total_median_s_one_thread\": {:.4}, \"sampling_median_s_one_thread\": {:.4}, \"text_s\": {:.4}, \"encoder_s\": {:.4}, \"pointnet_s\": {:.4}, \"dit_context_s\": {:.4}, \"affordance_s\": {:.4}, \"repeats\": {repeats}, \"train_batch\": {batch}, \"train_step_median_s\": {step_median_s:.4}, \"train_samples_per_s\": {:.3}, \"inference_peak_rss_mib\": {}, \"train_peak_rss_mib\": {}}}",
        config.flow.num_euler_steps,
        trainable_params,
        s(&parallel, |t| t.total_s),
        s(&parallel, |t| t.sampling_s),
        s(&serial, |t| t.total_s),
        s(&serial, |t| t.sampling_s),
        s(&parallel, |t| t.text_s),
        s(&parallel, |t| t.encoder_s),
        s(&parallel, |t| t.pointnet_s),
        s(&parallel, |t| t.dit_context_s),
        s(&parallel, |t| t.affordance_s),
        batch as f64 / step_median_s,
        mib(inference_peak_mib),
        mib(train_peak_mib),
    );
    Ok(())
}
