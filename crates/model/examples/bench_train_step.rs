//! Times training steps of the default configuration on the CPU (burn `flex`).
//!
//! The batch matches `scripts/model_bench_torch.py` in shapes: B coloured clouds of 2048 points
//! in a 0.2 m cube, 3 views of 64×64, 16 MiniLM token states, 31-D actions, affordance labels.
//! Prints one JSON line: `{"impl":"burn", "params", "batch", "steps", "median_ms", "mean_ms", ...}`.
//!
//! ```text
//! cargo run --release -p odg-model --example bench_train_step -- --batch 8 --steps 10
//! ```

use std::time::Instant;

use burn::prelude::*;
use burn::tensor::TensorData;
use odg_model::config::{EncoderConfig, OdgModelConfig};
use odg_model::model::{Observation, OdgModel};
use odg_model::training::{OptimizerConfig, Trainer, TrainingBatch};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

fn arg(args: &[String], name: &str, default: usize) -> usize {
    match args.iter().position(|a| a == name) {
        Some(i) => args
            .get(i + 1)
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("{name} needs a positive integer")),
        None => default,
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let b = arg(&args, "--batch", 8);
    let steps = arg(&args, "--steps", 10);
    let warmup = arg(&args, "--warmup", 2);
    let config = OdgModelConfig::default();
    let EncoderConfig::MinilmViews(enc) = &config.encoder else {
        unreachable!()
    };
    let device = Device::flex().autodiff();
    device.seed(0);
    let mut model = OdgModel::try_new(&config, &device)?;
    let params = model.num_params();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let n = config.num_points;
    let mut points = Vec::with_capacity(b * n * 6);
    let mut labels = Vec::with_capacity(b * n);
    for _ in 0..b * n {
        let x: f32 = rng.random_range(-0.1..0.1);
        points.extend([x, rng.random_range(-0.1..0.1), rng.random_range(-0.1..0.1)]);
        points.extend([
            rng.random_range(0.0..1.0),
            rng.random_range(0.0..1.0),
            rng.random_range(0.0..1.0),
        ]);
        labels.push(if x > 0.0 { 1.0f32 } else { 0.0 });
    }
    let s = enc.image_size;
    let views: Vec<f32> = (0..b * 3 * 3 * s * s)
        .map(|_| rng.random_range(0.0..1.0))
        .collect();
    let text: Vec<f32> = (0..b * 16 * 384)
        .map(|_| rng.sample(StandardNormal))
        .collect();
    let actions: Vec<f32> = (0..b * 31).map(|_| rng.sample(StandardNormal)).collect();
    let batch = TrainingBatch {
        observation: Observation {
            points: Tensor::from_data(TensorData::new(points, [b, n, 6]), &device),
            views: Tensor::from_data(TensorData::new(views, [b, 3, 3, s, s]), &device),
            text_hidden: Tensor::from_data(TensorData::new(text, [b, 16, 384]), &device),
            text_valid: Tensor::ones([b, 16], &device),
            qwen3_vl_prompt: None,
        },
        actions: Tensor::from_data(TensorData::new(actions, [b, 31]), &device),
        affordance: Some(Tensor::from_data(TensorData::new(labels, [b, n]), &device)),
    };
    let mut trainer = Trainer::new(OptimizerConfig::default());
    let mut times = Vec::with_capacity(steps);
    let mut last_loss = 0.0;
    for i in 0..warmup + steps {
        let start = Instant::now();
        let (m, losses) = trainer.step(model, &config, &batch, &mut rng)?;
        model = m;
        last_loss = losses.total;
        if i >= warmup {
            times.push(start.elapsed().as_secs_f64());
        }
    }
    times.sort_by(f64::total_cmp);
    let median_ms = 1000.0 * times[times.len() / 2];
    let mean_ms = 1000.0 * times.iter().sum::<f64>() / times.len() as f64;
    println!(
        "{{\"impl\":\"burn\",\"version\":\"0.22.1 flex\",\"params\":{params},\"batch\":{b},\"steps\":{steps},\"median_ms\":{median_ms:.3},\"mean_ms\":{mean_ms:.3},\"last_loss\":{last_loss:.5}}}"
    );
    Ok(())
}
