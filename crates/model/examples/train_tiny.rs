//! End to end on the tiny configuration: real MiniLM instruction states, synthetic coloured
//! boxes, a few hundred AdamW steps, a checkpoint saved and reloaded, Euler samples.
//!
//! ```text
//! cargo run -p odg-model --example train_tiny -- [steps] [checkpoint-dir]
//! ```
//! Needs `.deps/minilm` (`bash scripts/setup`).

use burn::prelude::*;
use burn::tensor::TensorData;
use odg_model::config::OdgModelConfig;
use odg_model::data::ActionNormalizer;
use odg_model::inference::sample_actions;
use odg_model::model::encoder::text::InstructionEncoder;
use odg_model::model::{Observation, OdgModel};
use odg_model::training::{Checkpoint, OptimizerConfig, Trainer, TrainingBatch};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let steps: usize = args.get(1).map(|s| s.parse()).transpose()?.unwrap_or(1000);
    let dir = std::path::PathBuf::from(
        args.get(2)
            .cloned()
            .unwrap_or_else(|| "/tmp/odg-model-tiny".into()),
    );
    let config = OdgModelConfig::tiny_for_tests();
    let device = Device::flex().autodiff();
    device.seed(0);
    let mut rng = ChaCha8Rng::seed_from_u64(0);

    let instructions = [
        "pour tea from the teapot",
        "hand the knife over safely",
        "lift the mug by its handle",
        "squeeze the lemon",
    ];
    let text = InstructionEncoder::load(&odg_core::paths::minilm_dir(), 16, &device)?;
    let (text_hidden, text_valid) = text.encode(&instructions, &device);
    let b = instructions.len();
    let n = config.num_points;
    let mut points = Vec::new();
    for i in 0..b {
        for _ in 0..n {
            let s = 0.03 + 0.01 * i as f32;
            points.extend([
                rng.random_range(-s..s),
                rng.random_range(-s..s),
                rng.random_range(-s..s),
                0.2 * i as f32,
                0.5,
                0.5,
            ]);
        }
    }
    let raw_actions: Vec<Vec<f64>> = (0..b)
        .map(|_| (0..31).map(|_| rng.random_range(-0.5..0.5)).collect())
        .collect();
    let normalizer = ActionNormalizer::try_from_actions(&raw_actions)?;
    let normed: Vec<f32> = raw_actions
        .iter()
        .flat_map(|a| normalizer.normalize(a))
        .map(|v| v as f32)
        .collect();
    let observation = Observation {
        points: Tensor::from_data(TensorData::new(points, [b, n, 6]), &device),
        views: Tensor::random(
            [b, 3, 3, 16, 16],
            burn::tensor::Distribution::Uniform(0.0, 1.0),
            &device,
        ),
        text_hidden,
        text_valid,
        qwen3_vl_prompt: None,
    };
    let batch = TrainingBatch {
        observation: observation.clone(),
        actions: Tensor::from_data(TensorData::new(normed, [b, 31]), &device),
        affordance: None,
    };
    let mut model = OdgModel::try_new(&config, &device)?;
    let mut trainer = Trainer::new(OptimizerConfig {
        learning_rate: 3e-3,
        ..OptimizerConfig::default()
    });
    for step in 0..steps {
        let (m, losses) = trainer.step(model, &config, &batch, &mut rng)?;
        model = m;
        if step % 50 == 0 || step + 1 == steps {
            println!("step {step:4}: flow loss {:.4}", losses.action);
        }
    }
    Checkpoint {
        config: config.clone(),
        action_normalizer: normalizer,
    }
    .save(&model, &dir)?;
    let plain = Device::flex();
    let (checkpoint, loaded) = Checkpoint::load(&dir, &plain)?;
    let obs = Observation {
        points: observation.points.without_autodiff(),
        views: observation.views.without_autodiff(),
        text_hidden: observation.text_hidden.without_autodiff(),
        text_valid: observation.text_valid.without_autodiff(),
        qwen3_vl_prompt: None,
    };
    let sampled = sample_actions(
        &loaded,
        &obs,
        &checkpoint.action_normalizer,
        config.flow.num_euler_steps,
        7,
    )?;
    for (i, (s, a)) in sampled.iter().zip(&raw_actions).enumerate() {
        let err = s.iter().zip(a).map(|(x, y)| (x - y).abs()).sum::<f64>() / 31.0;
        println!("{:32} mean |sampled - target| = {err:.4}", instructions[i]);
    }
    println!("checkpoint in {}", dir.display());
    Ok(())
}
