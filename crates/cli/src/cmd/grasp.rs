//! `opendexgrasp grasp`: grasps for an object and an instruction from a trained checkpoint.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, bail};
use odg_core::grasp_file::{Generation, GraspEntry, GraspFile};

/// Flags of `grasp`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A built-in pool id (`opendexgrasp objects list`) or a mesh file (OBJ/PLY/STL/glTF,
    /// metres, object frame).
    #[arg(long)]
    object: String,
    /// A folder with front.png, side.png, top.png at the model's view size (default: rendered
    /// from the mesh).
    #[arg(long)]
    views: Option<PathBuf>,
    /// The task, e.g. "pour water from the mug".
    #[arg(long)]
    instruction: String,
    /// Number of grasps.
    #[arg(short = 'n', long = "num", default_value_t = 10)]
    num: usize,
    /// Seed of the sampler's noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output folder: grasps.json and grasp_NN.png.
    #[arg(long)]
    out: PathBuf,
    /// Checkpoint folder (model.safetensors + model.json); default models/default.
    #[arg(long)]
    model: Option<PathBuf>,
    /// Apply the paper's squeezing refinement (+0.05 rad per joint towards closing).
    #[arg(long)]
    squeeze: bool,
    /// JSON {"translation_m": [..3], "rotation_wxyz": [..4]}: the object's pose in the robot
    /// base frame; grasps are then written in the base frame.
    #[arg(long = "to-frame")]
    to_frame: Option<PathBuf>,
    /// Side of each grasp PNG in pixels (0: no PNGs).
    #[arg(long, default_value_t = 256)]
    png_px: u32,
}

/// Runs `grasp`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let model_dir = a
        .model
        .clone()
        .unwrap_or_else(|| odg_core::paths::repo_root().join("models/default"));
    if !model_dir.join("model.json").exists() {
        bail!(
            "no checkpoint at {} (model.json missing): pass --model DIR with a folder written by the trainer",
            model_dir.display()
        );
    }
    odg_train::batch::check_instruction(&a.instruction)
        .map_err(|r| anyhow::anyhow!("--instruction: {r}"))?;
    let generator = odg_infer::Generator::load(&model_dir)
        .with_context(|| format!("loading the checkpoint {}", model_dir.display()))?;
    let as_path = PathBuf::from(&a.object);
    let object = if as_path.is_file() {
        odg_infer::ObjectInput::from_mesh_file(&as_path, generator.num_points())
    } else {
        odg_infer::ObjectInput::from_pool(&a.object, generator.num_points())
    }
    .with_context(|| format!("--object {}", a.object))?;
    let views = match &a.views {
        Some(dir) => odg_infer::load_views(dir, generator.view_size_px()),
        None => odg_infer::render_views(&object, generator.view_size_px()),
    }
    .context("views")?;
    let base_from_object = a
        .to_frame
        .as_ref()
        .map(|p| odg_infer::read_frame(p))
        .transpose()?;
    let started = Instant::now();
    let generated = generator
        .generate(&object, &views, &a.instruction, a.num, a.seed)
        .context("generating grasps")?;
    let model_seconds = started.elapsed().as_secs_f64();
    let hand = odg_hand::HandModel::try_shadow_default()
        .context("loading the Shadow Hand (run bash scripts/setup)")?;
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let mut grasps = Vec::new();
    for (i, g) in generated.actions.iter().enumerate() {
        let g = if a.squeeze {
            odg_infer::squeeze(g, hand.joint_limits_rad())
        } else {
            g.clone()
        };
        let png = if a.png_px > 0 {
            let name = format!("grasp_{i:02}.png");
            let img = odg_infer::grasp_picture(&hand, &object, &g, a.png_px)?;
            let path = a.out.join(&name);
            img.save_png(&path)
                .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
            Some(name)
        } else {
            None
        };
        let qpos = hand.qpos_from_joints(&g.joints_rad)?;
        let g = match &base_from_object {
            Some(t) => odg_infer::to_frame(&g, t)?,
            None => g,
        };
        grasps.push(GraspEntry {
            action: g.to_vec(),
            qpos: Some(qpos),
            png,
            ..Default::default()
        });
    }
    // The one grasp file every command reads (`sim eval`, `metrics`, `peer export`, the
    // viewer): the object as given (a pool id, or the mesh path), the generation's record.
    let out = GraspFile {
        format: Some(GraspFile::FORMAT.into()),
        object: Some(if as_path.is_file() {
            as_path.display().to_string()
        } else {
            object.id.clone()
        }),
        frame: Some(
            if base_from_object.is_some() {
                "base"
            } else {
                "object"
            }
            .into(),
        ),
        generation: Some(Generation {
            instruction: a.instruction.clone(),
            seed: a.seed,
            model: model_dir.display().to_string(),
            squeezed: a.squeeze,
            euler_steps: generator.checkpoint.config.flow.num_euler_steps,
            model_seconds,
            points: object.points.iter().map(|p| [p[0], p[1], p[2]]).collect(),
            affordance: generated.affordance,
        }),
        grasps,
        ..Default::default()
    };
    let path = a.out.join("grasps.json");
    out.write(&path)
        .with_context(|| format!("writing {}", path.display()))?;
    println!(
        "{} grasps for {:?} on {} in {:.3} s (model) -> {}",
        out.grasps.len(),
        a.instruction,
        object.id,
        model_seconds,
        path.display()
    );
    Ok(())
}
