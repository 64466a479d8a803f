//! `opendexgrasp baseline`: train the paper's learned baseline (DexGraspNet 2.0*, `--method
//! dgn2`) on a dataset folder, and sample grasps from it.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Subcommand;
use odg_baselines::dexgraspnet2::{
    Dgn2Config, Dgn2Sampler, Dgn2TrainConfig, Dgn2TrainOptions, data::read_training_examples,
    train_dgn2,
};

/// Flags of `baseline`.
#[derive(clap::Args, Debug)]
#[command(
    long_about = "The paper's baselines. `--method dgn2` is DexGraspNet 2.0* (the appendix's \
        language-conditioned DexGraspNet 2.0): PointNet++ point features (in place of ResUNet14) \
        with the MiniLM sentence embedding (in place of CLIP) concatenated to every point, a \
        graspness head trained on the grasps' contact maps, seed points (top graspness + FPS), \
        a DDPM wrist-pose generator on the seed feature (DDIM sampling) and a joint MLP. \
        `baseline train` trains it on an `opendexgrasp dataset build` folder (resumable); \
        `baseline sample` writes grasps for a pool object and an instruction. Evaluate with \
        the eval harness (docs/BASELINES.md)."
)]
pub struct Args {
    #[command(subcommand)]
    command: BaselineCommand,
}

#[derive(Subcommand, Debug)]
enum BaselineCommand {
    /// Train a baseline on a dataset folder (checkpoint in OUT/checkpoint, metrics in OUT/metrics.jsonl).
    Train(TrainArgs),
    /// Sample grasps from a trained baseline for a built-in pool object and an instruction.
    Sample(SampleArgs),
}

#[derive(clap::Args, Debug)]
struct TrainArgs {
    /// The baseline: dgn2 (DexGraspNet 2.0*).
    #[arg(long)]
    method: String,
    /// Dataset folder written by `opendexgrasp dataset build` (its `train` rows are used).
    #[arg(long)]
    scale: PathBuf,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Seed of every random draw.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Optimisation steps (default: the config's, 400).
    #[arg(long)]
    steps: Option<u64>,
    /// Examples per step (default 8).
    #[arg(long)]
    batch_size: Option<usize>,
    /// Model config JSON (a `Dgn2Config`); default: the small CPU configuration.
    #[arg(long, conflicts_with = "tiny")]
    config: Option<PathBuf>,
    /// The tiny test configuration (64 points; for smoke tests only).
    #[arg(long)]
    tiny: bool,
    /// Continue from OUT/checkpoint (same settings and data required).
    #[arg(long)]
    resume: bool,
}

#[derive(clap::Args, Debug)]
struct SampleArgs {
    /// The baseline: dgn2 (DexGraspNet 2.0*).
    #[arg(long)]
    method: String,
    /// Checkpoint folder (dgn2.json + model.safetensors), e.g. OUT/checkpoint of `baseline train`.
    #[arg(long)]
    model: PathBuf,
    /// Built-in pool object id (`mug/000`).
    #[arg(long)]
    object: String,
    /// The task instruction.
    #[arg(long)]
    instruction: String,
    /// Grasps to sample.
    #[arg(short = 'n', long, default_value_t = 10)]
    num: usize,
    /// Sampler seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output grasp file (opendexgrasp.grasps/1 JSON).
    #[arg(long)]
    out: PathBuf,
}

fn check_method(method: &str) -> Result<()> {
    match method {
        "dgn2" => Ok(()),
        other => bail!(
            "--method {other:?}: expected dgn2 (DexGraspNet 2.0*); the Affordance + Optimization \
             baseline has no training of its own (it uses the model's checkpoint)"
        ),
    }
}

/// Runs `baseline`.
pub fn run(a: Args) -> Result<()> {
    match a.command {
        BaselineCommand::Train(t) => train(t),
        BaselineCommand::Sample(s) => sample(s),
    }
}

fn train(a: TrainArgs) -> Result<()> {
    check_method(&a.method)?;
    if !a.scale.join("manifest.json").is_file() {
        bail!(
            "--scale {}: no manifest.json there; expected a folder written by `opendexgrasp dataset build`",
            a.scale.display()
        );
    }
    let config = match (&a.config, a.tiny) {
        (Some(p), _) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("--config {}: cannot read", p.display()))?;
            serde_json::from_str::<Dgn2Config>(&text).with_context(|| {
                format!("--config {}: not a DexGraspNet 2.0* config", p.display())
            })?
        }
        (None, true) => Dgn2Config::tiny_for_tests(),
        (None, false) => Dgn2Config::default(),
    };
    config.validate().context("the model config")?;
    let mut tc = Dgn2TrainConfig {
        seed: a.seed,
        ..Default::default()
    };
    if let Some(s) = a.steps {
        if s == 0 {
            bail!("--steps 0: expected at least 1");
        }
        tc.steps = s;
        tc.warmup_steps = tc.warmup_steps.min(s / 10);
        tc.checkpoint_every = tc.checkpoint_every.min(s);
    }
    if let Some(b) = a.batch_size {
        if b == 0 {
            bail!("--batch-size 0: expected at least 1");
        }
        tc.batch_size = b;
    }
    let examples = read_training_examples(&a.scale)
        .with_context(|| format!("reading the dataset {}", a.scale.display()))?;
    let n_points = examples[0].points.len() / 6;
    if n_points != config.num_points {
        bail!(
            "the dataset's objects have {n_points} points, the model config expects num_points = {} \
             (the default config takes the dataset's 2048; --tiny takes 64 and fits no dataset)",
            config.num_points
        );
    }
    let hand = odg_hand::HandModel::try_shadow_default()
        .context("loading the Shadow Hand (run bash scripts/setup)")?;
    eprintln!(
        "DexGraspNet 2.0*: {} training examples (grasp × instruction), {} steps of batch {}; out {}",
        examples.len(),
        tc.steps,
        tc.batch_size,
        a.out.display()
    );
    let outcome = train_dgn2(
        &config,
        &tc,
        &examples,
        hand.joint_limits_rad(),
        &Dgn2TrainOptions {
            out_dir: a.out.clone(),
            resume: a.resume,
            stop_after: None,
            progress: true,
            minilm_dir: odg_core::paths::minilm_dir(),
        },
    )
    .context("training DexGraspNet 2.0*")?;
    if let Some(l) = outcome.losses.last() {
        println!(
            "step {}: loss {:.4} (graspness {:.4}, pose {:.4}, joints {:.4})",
            outcome.steps, l.total, l.graspness, l.pose, l.joints
        );
    } else {
        println!("step {}: nothing left to train", outcome.steps);
    }
    println!("checkpoint: {}", outcome.checkpoint_dir.display());
    Ok(())
}

fn sample(a: SampleArgs) -> Result<()> {
    check_method(&a.method)?;
    let mut sampler = Dgn2Sampler::load(&a.model, &odg_core::paths::minilm_dir())
        .with_context(|| format!("loading --model {}", a.model.display()))?;
    let object = odg_infer::ObjectInput::from_pool(&a.object, sampler.num_points())
        .with_context(|| format!("--object {}", a.object))?;
    let out = sampler
        .sample(&object.points, &a.instruction, a.num, a.seed)
        .context("sampling")?;
    let file = odg_core::grasp_file::GraspFile::from_actions(Some(a.object.clone()), &out.actions);
    file.write(&a.out)
        .with_context(|| format!("writing {}", a.out.display()))?;
    println!("{} grasps -> {}", out.actions.len(), a.out.display());
    Ok(())
}
