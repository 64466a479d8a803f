//! `opendexgrasp render`: the dataset's views of a built-in object, or of a grasp of a Scale
//! shard, as PNG files (software rasteriser, docs/DATASET.md).

use anyhow::{Context, Result, bail};
use odg_data::{GraspScene, HandContext, ObjectContext};
use odg_objects::ObjectPool;
use odg_render::{GraspView, ObjectView, RenderConfig};
use std::path::PathBuf;

/// Flags of `render`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    command: Sub,
}

#[derive(clap::Subcommand, Debug)]
enum Sub {
    /// Front, side and top views of a built-in object in its part colours.
    Object(ObjectArgs),
    /// The six views (palm, back, finger, front, side, top) of one grasp of a Scale shard.
    Grasp(GraspArgs),
}

#[derive(clap::Args, Debug)]
struct ObjectArgs {
    /// Object id in the built-in pool (`mug/000`).
    #[arg(long)]
    id: String,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Image side, pixels (128 for model input, 448 for annotation).
    #[arg(long, default_value_t = 448)]
    size: u32,
}

#[derive(clap::Args, Debug)]
struct GraspArgs {
    /// The Scale shard (`.parquet` from `opendexgrasp synth`).
    #[arg(long)]
    shard: PathBuf,
    /// Row's grasp index.
    #[arg(long)]
    grasp_index: u32,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Image side, pixels.
    #[arg(long, default_value_t = 448)]
    size: u32,
}

pub fn run(args: Args) -> Result<()> {
    let pool = ObjectPool::builtin();
    match args.command {
        Sub::Object(a) => {
            let object = ObjectContext::try_new(
                pool.asset(&a.id)
                    .with_context(|| format!("object `{}`", a.id))?,
            )?;
            std::fs::create_dir_all(&a.out).with_context(|| a.out.display().to_string())?;
            for (im, v) in object
                .object_views(&RenderConfig::with_size(a.size))?
                .iter()
                .zip(ObjectView::ALL)
            {
                let p = a.out.join(format!("object_{}.png", v.name()));
                im.save_png(&p)?;
                println!("{}", p.display());
            }
        }
        Sub::Grasp(a) => {
            let records = odg_synth::shard::read_parquet(&a.shard)
                .with_context(|| format!("reading {}", a.shard.display()))?;
            let Some(r) = records.iter().find(|r| r.grasp_index == a.grasp_index) else {
                bail!(
                    "{} has no grasp with index {} ({} rows)",
                    a.shard.display(),
                    a.grasp_index,
                    records.len()
                );
            };
            let object = ObjectContext::try_new(
                pool.asset(&r.object_id)
                    .with_context(|| format!("object `{}`", r.object_id))?,
            )?;
            let hand = HandContext::try_shadow_default().context("loading the Shadow Hand")?;
            let key = odg_data::scene::grasp_key(&r.object_id, r.grasp_index, r.seed);
            let scene = GraspScene::try_new(&hand, &object, &key, &r.grasp)
                .map_err(|s| anyhow::anyhow!("{}: {}", s.what, s.reason))?;
            let cfg = RenderConfig::with_size(a.size);
            std::fs::create_dir_all(&a.out).with_context(|| a.out.display().to_string())?;
            let views = scene
                .grasp_views(&object, &cfg)
                .map_err(|s| anyhow::anyhow!("{}: {}", s.what, s.reason))?;
            for (im, v) in views.iter().zip(GraspView::ALL) {
                let p = a.out.join(format!("grasp_{}.png", v.name()));
                im.save_png(&p)?;
                println!("{}", p.display());
            }
            for (im, v) in object.object_views(&cfg)?.iter().zip(ObjectView::ALL) {
                let p = a.out.join(format!("object_{}.png", v.name()));
                im.save_png(&p)?;
                println!("{}", p.display());
            }
            println!("{}", scene.contacts.to_text(&object.name));
        }
    }
    Ok(())
}
