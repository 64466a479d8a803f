//! The OpenDexGrasp model with a Qwen3-VL folder as its encoder, end to end: chat prompts from
//! the folder's `tokenizer.json`, synthetic coloured boxes and random views, AdamW steps
//! (backbone frozen unless `--trainable`), a checkpoint saved and reloaded, Euler samples.
//!
//! ```text
//! cargo run --release -p odg-model --example train_qwen3_vl -- WEIGHTS_DIR \
//!     [--heads tiny|default|paper] [--image-size PX] [--steps N] [--out DIR] [--seed S] [--trainable]
//! ```
//!
//! `WEIGHTS_DIR` is a Hugging Face Qwen3-VL folder (`config.json`, safetensors,
//! `tokenizer.json`), e.g. a download of `Qwen/Qwen3-VL-4B-Instruct` (then `--heads paper
//! --image-size 224`), or the tiny test fixture `crates/model/tests/fixtures/qwen3_vl_tiny_odg`
//! (`--heads tiny --image-size 16`). The heads (PointNet++, DiT, affordance) come from the named
//! configuration; the conditioning is the outputs of the first `min(18, text layers)` layers,
//! and the DiT depth is cut to that many if it is deeper.

use std::path::PathBuf;
use std::time::Instant;

use burn::prelude::*;
use burn::tensor::TensorData;
use odg_model::config::{EncoderConfig, OdgModelConfig};
use odg_model::data::ActionNormalizer;
use odg_model::inference::sample_actions;
use odg_model::model::encoder::qwen3_vl::Qwen3VlArch;
use odg_model::model::{Observation, OdgModel};
use odg_model::training::{Checkpoint, OptimizerConfig, Trainer, TrainingBatch};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

struct Args {
    weights_dir: PathBuf,
    heads: String,
    image_size: usize,
    steps: usize,
    out: PathBuf,
    seed: u64,
    trainable: bool,
}

fn parse_args() -> Result<Args, String> {
    let mut it = std::env::args().skip(1);
    let mut args = Args {
        weights_dir: PathBuf::new(),
        heads: "default".into(),
        image_size: 224,
        steps: 20,
        out: PathBuf::from("/tmp/odg-model-qwen3-vl"),
        seed: 0,
        trainable: false,
    };
    let mut dir = None;
    while let Some(a) = it.next() {
        let mut value = |name: &str| it.next().ok_or(format!("{name} needs a value"));
        match a.as_str() {
            "--heads" => args.heads = value("--heads")?,
            "--image-size" => {
                args.image_size = value("--image-size")?
                    .parse()
                    .map_err(|e| format!("--image-size: {e}"))?
            }
            "--steps" => {
                args.steps = value("--steps")?
                    .parse()
                    .map_err(|e| format!("--steps: {e}"))?
            }
            "--out" => args.out = value("--out")?.into(),
            "--seed" => {
                args.seed = value("--seed")?
                    .parse()
                    .map_err(|e| format!("--seed: {e}"))?
            }
            "--trainable" => args.trainable = true,
            other if other.starts_with("--") => return Err(format!("unknown flag {other}")),
            other => dir = Some(PathBuf::from(other)),
        }
    }
    args.weights_dir =
        dir.ok_or("usage: train_qwen3_vl WEIGHTS_DIR [flags] (see the file's docs)")?;
    Ok(args)
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args = parse_args()?;
    let mut config = match args.heads.as_str() {
        "tiny" => OdgModelConfig::tiny_for_tests(),
        "default" => OdgModelConfig::default(),
        "paper" => OdgModelConfig::paper(),
        other => return Err(format!("--heads {other}: expected tiny, default or paper").into()),
    };
    let arch = Qwen3VlArch::from_file(&args.weights_dir.join("config.json"))?;
    let layers = arch.text.num_hidden_layers.min(18);
    let mut q = arch.to_model_config(layers, Some(args.weights_dir.clone()));
    q.image_size = args.image_size;
    q.trainable = args.trainable;
    config.dit.depth = config.dit.depth.min(layers);
    config.encoder = EncoderConfig::Qwen3Vl(q.clone());
    config.validate()?;

    let device = Device::flex().autodiff();
    device.seed(args.seed);
    let mut rng = ChaCha8Rng::seed_from_u64(args.seed);
    let started = Instant::now();
    let mut model = OdgModel::try_new(&config, &device)?;
    println!(
        "built the model in {:.1} s: {} parameters ({} conditioning layers of width {}, backbone {})",
        started.elapsed().as_secs_f64(),
        model.num_params(),
        layers,
        q.hidden_size,
        if args.trainable {
            "trainable"
        } else {
            "frozen"
        }
    );
    let prompter = model.prompter(&config)?;

    let instructions = [
        "pour tea from the teapot",
        "hand the knife over safely",
        "lift the mug by its handle",
        "squeeze the lemon",
    ];
    let b = instructions.len();
    let n = config.num_points;
    let mut points = Vec::with_capacity(b * n * 6);
    for i in 0..b {
        let s = 0.03 + 0.01 * i as f32;
        for _ in 0..n {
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
        .map(|_| {
            (0..config.action_dim)
                .map(|_| rng.random_range(-0.5..0.5))
                .collect()
        })
        .collect();
    let normalizer = ActionNormalizer::try_from_actions(&raw_actions)?;
    let normed: Vec<f32> = raw_actions
        .iter()
        .flat_map(|a| normalizer.normalize(a))
        .map(|v| v as f32)
        .collect();
    let [v, c, h, w] = model.expected_view_shape();
    let views: Vec<f32> = (0..b * v * c * h * w)
        .map(|_| rng.random_range(0.0..1.0))
        .collect();
    let observation = Observation::with_prompt(
        Tensor::from_data(TensorData::new(points, [b, n, 6]), &device),
        Tensor::from_data(TensorData::new(views, [b, v, c, h, w]), &device),
        prompter.prompt(&instructions),
    );
    let batch = TrainingBatch {
        observation: observation.clone(),
        actions: Tensor::from_data(TensorData::new(normed, [b, config.action_dim]), &device),
        affordance: None,
    };
    let mut trainer = Trainer::new(OptimizerConfig {
        learning_rate: 1e-3,
        ..OptimizerConfig::default()
    });
    for step in 0..args.steps {
        let t = Instant::now();
        let (m, losses) = trainer.step(model, &config, &batch, &mut rng)?;
        model = m;
        if step % 10 == 0 || step + 1 == args.steps {
            println!(
                "step {step:4}: flow loss {:.4} ({:.2} s/step, batch {b})",
                losses.action,
                t.elapsed().as_secs_f64()
            );
        }
    }
    Checkpoint {
        config: config.clone(),
        action_normalizer: normalizer,
    }
    .save(&model, &args.out)?;
    let plain = Device::flex();
    let (checkpoint, loaded) = Checkpoint::load(&args.out, &plain)?;
    let obs = Observation::with_prompt(
        observation.points.without_autodiff(),
        observation.views.without_autodiff(),
        observation.qwen3_vl_prompt.clone().expect("set"),
    );
    let t = Instant::now();
    let sampled = sample_actions(
        &loaded,
        &obs,
        &checkpoint.action_normalizer,
        config.flow.num_euler_steps,
        args.seed + 7,
    )?;
    println!(
        "sampled {b} grasps with {} Euler steps in {:.2} s",
        config.flow.num_euler_steps,
        t.elapsed().as_secs_f64()
    );
    for (i, (s, a)) in sampled.iter().zip(&raw_actions).enumerate() {
        let err = s.iter().zip(a).map(|(x, y)| (x - y).abs()).sum::<f64>() / s.len() as f64;
        println!("{:32} mean |sampled - target| = {err:.4}", instructions[i]);
    }
    println!("checkpoint in {}", args.out.display());
    Ok(())
}
