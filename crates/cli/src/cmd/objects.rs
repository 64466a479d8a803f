//! `opendexgrasp objects`: the built-in procedural object pool (`list`, `show`, `sheet`, `export`),
//! importers (`import`) and the meshing benchmark (`bench`).

use anyhow::{Context, bail};
use clap::Subcommand;
use odg_objects::import::{ImportConfig, ImportTarget, Units};
use odg_objects::{
    BenchmarkRole, Exposure, Functionality, ObjectAsset, ObjectPool, PoolConfig, Split,
};
use serde::Serialize;
use std::path::PathBuf;

/// Flags of `objects`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    command: ObjectsCommand,
}

/// Which pool.
#[derive(clap::Args, Debug, Clone)]
struct PoolArgs {
    /// Pool seed (same seed, same pool).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Instances per category (at least 4: 3 are held out for testing).
    #[arg(long, default_value_t = 12)]
    instances: usize,
}

impl PoolArgs {
    fn pool(&self) -> anyhow::Result<ObjectPool> {
        ObjectPool::try_builtin(PoolConfig {
            seed: self.seed,
            instances_per_category: self.instances,
            ..PoolConfig::default()
        })
        .context("building the object pool")
    }
}

#[derive(Subcommand, Debug)]
enum ObjectsCommand {
    /// Categories with split, size classes and representatives (no meshing).
    List {
        #[command(flatten)]
        pool: PoolArgs,
        /// Print JSON (every category with its instances) instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// One instance: category, parts with roles, dimensions, size class, split, mesh summary.
    Show {
        /// Instance id, e.g. `mug/003`.
        id: String,
        #[command(flatten)]
        pool: PoolArgs,
        /// Print JSON.
        #[arg(long)]
        json: bool,
        /// Also write its front, side and top views side by side (part colours) to this PNG.
        #[arg(long)]
        png: Option<PathBuf>,
    },
    /// A contact sheet: one instance per category (its first test instance, else its first),
    /// front, side and top views, one PNG per category in `--out-dir` and a markdown table
    /// (`--markdown`) that shows them under their names.
    Sheet {
        /// Categories (comma-separated) or `all`.
        #[arg(long, default_value = "all")]
        categories: String,
        /// Folder for `<category>.png`.
        #[arg(long)]
        out_dir: PathBuf,
        /// Write a markdown table of the pictures here (image links relative to its folder).
        #[arg(long)]
        markdown: Option<PathBuf>,
        /// Pixels per view.
        #[arg(long, default_value_t = 160)]
        size: u32,
        #[command(flatten)]
        pool: PoolArgs,
    },
    /// How far apart each category's instances are: the mean and the smallest pairwise
    /// Chamfer distance between instances over their mean diagonal (meshes every instance).
    Spread {
        /// Categories (comma-separated) or `all`.
        #[arg(long, default_value = "all")]
        categories: String,
        /// Print JSON.
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        pool: PoolArgs,
    },
    /// Write an instance's mesh (`.obj` with part groups, or `.ply`) and a `.parts.json` sidecar.
    Export {
        /// Instance id, e.g. `mug/003`.
        id: String,
        /// Output file; the extension picks the format (`.obj` or `.ply`).
        #[arg(long)]
        out: PathBuf,
        #[command(flatten)]
        pool: PoolArgs,
    },
    /// Import real meshes (a manifest folder, an Omni6DPose tree, or one mesh file), repairing
    /// each into a watertight solid or rejecting it; prints what was done to each.
    Import {
        /// A `manifest.json` (see docs/OBJECTS.md).
        #[arg(long, conflicts_with_all = ["omni6dpose", "mesh"])]
        manifest: Option<PathBuf>,
        /// The root of an Omni6DPose tree (`Meta/obj_meta.json`, `PAM/object_meshes/`).
        #[arg(long, conflicts_with = "mesh")]
        omni6dpose: Option<PathBuf>,
        /// One mesh file (OBJ, PLY, STL, GLB).
        #[arg(long)]
        mesh: Option<PathBuf>,
        /// With --mesh: the category name to record.
        #[arg(long, requires = "mesh", default_value = "imported")]
        category: String,
        /// With --mesh: units of the file (auto, m, cm, mm).
        #[arg(long, requires = "mesh", default_value = "auto")]
        units: String,
        /// With --mesh: the id to record (default: the file stem, or the folder's name when the
        /// stem names no object: `mesh`, `model`, `textured`, ...).
        #[arg(long, requires = "mesh")]
        id: Option<String>,
        /// With --mesh: keep the file's origin (no recentring), so that the solid, and the
        /// grasps made on it, are in the file's frame (in metres after --units).
        #[arg(long, requires = "mesh")]
        keep_frame: bool,
        /// With --mesh: a labelled point cloud (PLY, the mesh file's frame and units) whose
        /// per-point label property gives the mesh its parts: each vertex takes its nearest
        /// point's label. Needs --label-parts.
        #[arg(long, requires_all = ["mesh", "label_parts"], value_name = "CLOUD.ply")]
        labels_cloud: Option<PathBuf>,
        /// With --labels-cloud: JSON {"property": NAME, "parts": [{"label": 1, "name":
        /// "handle", "role": "use", "affords": [..]}, ..]} mapping label values to parts
        /// (role and tasks default to the --category's part of that name; docs/OBJECTS.md).
        #[arg(long, requires = "labels_cloud", value_name = "FILE")]
        label_parts: Option<PathBuf>,
        /// Write each imported solid as `<dir>/<id>.obj` (+ `.parts.json` sidecar). An existing
        /// file there is refused unless --replace is given; a source file is never overwritten.
        #[arg(long)]
        out_dir: Option<PathBuf>,
        /// Replace existing outputs in --out-dir (never a file being imported).
        #[arg(long, requires = "out_dir")]
        replace: bool,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Time meshing: the first instance of every category (milliseconds per instance).
    Bench {
        #[command(flatten)]
        pool: PoolArgs,
    },
}

pub fn run(args: Args) -> anyhow::Result<()> {
    match args.command {
        ObjectsCommand::List { pool, json } => list(&pool, json),
        ObjectsCommand::Show {
            id,
            pool,
            json,
            png,
        } => show(&pool, &id, json, png.as_deref()),
        ObjectsCommand::Spread {
            categories,
            json,
            pool,
        } => spread(&pool, &categories, json),
        ObjectsCommand::Sheet {
            categories,
            out_dir,
            markdown,
            size,
            pool,
        } => sheet(&pool, &categories, &out_dir, markdown.as_deref(), size),
        ObjectsCommand::Export { id, out, pool } => export(&pool, &id, &out),
        ObjectsCommand::Import {
            manifest,
            omni6dpose,
            mesh,
            category,
            units,
            id,
            keep_frame,
            labels_cloud,
            label_parts,
            out_dir,
            replace,
            json,
        } => import(
            manifest,
            omni6dpose,
            mesh,
            &category,
            &units,
            id,
            keep_frame,
            labels_cloud.zip(label_parts),
            out_dir.map(|dir| (dir, replace)),
            json,
        ),
        ObjectsCommand::Bench { pool } => bench(&pool),
    }
}

fn count_split(pool: &ObjectPool, split: Split) -> usize {
    pool.categories()
        .iter()
        .flat_map(|c| &c.instances)
        .filter(|i| i.split == split)
        .count()
}

fn split_name(f: Functionality, e: Exposure) -> &'static str {
    match (f, e) {
        (Functionality::Functional, Exposure::Seen) => "functional/seen",
        (Functionality::Functional, Exposure::Unseen) => "functional/unseen",
        (Functionality::NonFunctional, Exposure::Seen) => "non-functional/seen",
        (Functionality::NonFunctional, Exposure::Unseen) => "non-functional/unseen",
    }
}

#[derive(Serialize)]
struct ListJson<'a> {
    seed: u64,
    instances_per_category: usize,
    test_instances_per_category: usize,
    size_class_rule: SizeRuleJson,
    num_categories: usize,
    num_category_size_pairs: usize,
    /// Instances in the test split (the paper's: 243).
    num_test_instances: usize,
    /// Instances in the real-robot reserve split.
    num_reserve_instances: usize,
    categories: &'a [odg_objects::CategoryInfo],
}

#[derive(Serialize)]
struct SizeRuleJson {
    class_span_m: f64,
    one_class_max_std_m: f64,
    two_class_max_std_m: f64,
}

fn list(args: &PoolArgs, json: bool) -> anyhow::Result<()> {
    let pool = args.pool()?;
    let cfg = pool.config();
    if json {
        let out = ListJson {
            seed: cfg.seed,
            instances_per_category: cfg.instances_per_category,
            test_instances_per_category: cfg.test_instances_per_category,
            size_class_rule: SizeRuleJson {
                class_span_m: cfg.size_classes.class_span_m,
                one_class_max_std_m: cfg.size_classes.one_class_max_std_m(),
                two_class_max_std_m: cfg.size_classes.two_class_max_std_m(),
            },
            num_categories: pool.categories().len(),
            num_category_size_pairs: pool.pairs().len(),
            num_test_instances: count_split(&pool, Split::Test),
            num_reserve_instances: count_split(&pool, Split::Reserve),
            categories: pool.categories(),
        };
        println_checked(&serde_json::to_string_pretty(&out)?)?;
        return Ok(());
    }
    let mut s = format!(
        "{} categories × {} instances (seed {}), {} category-size pairs; {} test categories, {} test instances, {} reserve instances\n{:<18} {:<22} {:<13} {:>7} {:>6}  {:<22} representatives\n",
        pool.categories().len(),
        cfg.instances_per_category,
        cfg.seed,
        pool.pairs().len(),
        pool.categories()
            .iter()
            .filter(|c| matches!(c.benchmark_role, BenchmarkRole::Test { .. }))
            .count(),
        count_split(&pool, Split::Test),
        count_split(&pool, Split::Reserve),
        "category",
        "split",
        "benchmark",
        "σ(cm)",
        "sizes",
        "parts"
    );
    for c in pool.categories() {
        let parts: Vec<&str> = c.parts.iter().map(|p| p.name.as_str()).collect();
        let reps: Vec<String> = c
            .pairs
            .iter()
            .map(|p| format!("{}={}", p.size_class.as_str(), p.representative_id))
            .collect();
        s.push_str(&format!(
            "{:<18} {:<22} {:<13} {:>7.2} {:>6}  {:<22} {}\n",
            c.name,
            split_name(c.functionality, c.exposure),
            match c.benchmark_role {
                BenchmarkRole::Test { real_robot: false } => "test",
                BenchmarkRole::Test { real_robot: true } => "test+reserve",
                BenchmarkRole::TrainOnly => "train only",
                BenchmarkRole::RealRobot => "reserve",
            },
            c.diagonal_std_m * 100.0,
            c.size_class_count,
            parts.join(","),
            reps.join(" ")
        ));
    }
    print_checked(&s)
}

#[derive(Serialize)]
struct ShowJson<'a> {
    id: &'a str,
    category: &'a str,
    functionality: Functionality,
    exposure: Exposure,
    split: odg_objects::Split,
    size_class: odg_objects::SizeClass,
    representative: bool,
    canonical_frame: &'a str,
    extents_m: [f64; 3],
    max_diagonal_m: f64,
    parts: Vec<PartJson<'a>>,
    mesh: MeshJson,
}

#[derive(Serialize)]
struct PartJson<'a> {
    name: &'a str,
    role: odg_objects::PartRole,
    affords: &'a [String],
    colour_rgb: [u8; 3],
    faces: usize,
}

#[derive(Serialize)]
struct MeshJson {
    vertices: usize,
    faces: usize,
    cell_m: f64,
    volume_m3: f64,
    area_m2: f64,
    watertight: bool,
}

/// Front, side and top views of `asset` in its part colours, side by side.
fn three_views(asset: &ObjectAsset, size_px: u32) -> anyhow::Result<odg_render::Image> {
    let config = odg_render::RenderConfig {
        size_px,
        ..odg_render::RenderConfig::default()
    };
    config.validate().context("--size")?;
    let coloured = [odg_render::ColouredMesh {
        mesh: &asset.mesh,
        face_colours: asset.face_colours(),
    }];
    let views = odg_render::ObjectView::ALL
        .iter()
        .map(|v| odg_render::object_view(&coloured, *v, &config))
        .collect::<Result<Vec<_>, _>>()
        .with_context(|| format!("rendering {}", asset.id))?;
    odg_render::Image::tile(&views, 3, 2, config.background_rgb).context("tiling the three views")
}

/// The categories named by a `--categories` value (`all`, or names separated by commas).
fn category_names(pool: &ObjectPool, categories: &str) -> anyhow::Result<Vec<String>> {
    if categories == "all" {
        return Ok(pool.categories().iter().map(|c| c.name.clone()).collect());
    }
    let mut v = Vec::new();
    for n in categories
        .split(',')
        .map(str::trim)
        .filter(|n| !n.is_empty())
    {
        v.push(pool.category(n).context("--categories")?.name.clone());
    }
    if v.is_empty() {
        bail!("--categories {categories:?}: no category named");
    }
    Ok(v)
}

/// A progress bar over categories (drawn on a terminal only).
fn category_bar(len: usize) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} categories  {msg}")
            .expect("template is valid"),
    );
    bar
}

fn spread(args: &PoolArgs, categories: &str, json: bool) -> anyhow::Result<()> {
    let pool = args.pool()?;
    let names = category_names(&pool, categories)?;
    let bar = category_bar(names.len());
    let mut rows = Vec::with_capacity(names.len());
    for name in &names {
        bar.set_message(name.clone());
        rows.push(
            odg_objects::variation::category_spread(&pool, name)
                .with_context(|| format!("measuring the spread of {name}"))?,
        );
        bar.inc(1);
    }
    bar.finish_and_clear();
    if json {
        return println_checked(&serde_json::to_string_pretty(&rows)?);
    }
    let mut s = format!(
        "{:<18} {:>9} {:>16} {:>14}\n",
        "category", "instances", "mean Chamfer/d", "closest pair"
    );
    for r in &rows {
        s.push_str(&format!(
            "{:<18} {:>9} {:>16.3} {:>14.3}\n",
            r.category, r.instances, r.mean_relative_chamfer, r.min_relative_chamfer
        ));
    }
    print_checked(&s)
}

fn sheet(
    args: &PoolArgs,
    categories: &str,
    out_dir: &std::path::Path,
    markdown: Option<&std::path::Path>,
    size_px: u32,
) -> anyhow::Result<()> {
    let pool = args.pool()?;
    let names = category_names(&pool, categories)?;
    std::fs::create_dir_all(out_dir).with_context(|| format!("creating {}", out_dir.display()))?;
    let mut table =
        String::from("| category | split | instance | front · side · top |\n|---|---|---|---|\n");
    let link_dir = markdown
        .and_then(|m| m.parent())
        .and_then(|parent| out_dir.strip_prefix(parent).ok())
        .map(|p| p.to_path_buf())
        .unwrap_or_else(|| out_dir.to_path_buf());
    let bar = category_bar(names.len());
    for name in &names {
        bar.set_message(name.clone());
        let c = pool.category(name)?;
        let inst = c
            .instances
            .iter()
            .find(|i| i.split == odg_objects::Split::Test)
            .unwrap_or(&c.instances[0]);
        let asset = pool
            .asset(&inst.id)
            .with_context(|| format!("meshing {}", inst.id))?;
        let image = three_views(&asset, size_px)?;
        let path = out_dir.join(format!("{name}.png"));
        image
            .save_png(&path)
            .with_context(|| format!("writing {}", path.display()))?;
        table.push_str(&format!(
            "| {name} | {} | {} | ![{name}]({}) |\n",
            split_name(c.functionality, c.exposure),
            inst.id,
            link_dir.join(format!("{name}.png")).display()
        ));
        bar.inc(1);
    }
    bar.finish_and_clear();
    if let Some(m) = markdown {
        std::fs::write(m, &table).with_context(|| format!("writing {}", m.display()))?;
        eprintln!(
            "{} categories: pictures in {}, table in {}",
            names.len(),
            out_dir.display(),
            m.display()
        );
    } else {
        print_checked(&table)?;
    }
    Ok(())
}

fn show(
    args: &PoolArgs,
    id: &str,
    json: bool,
    png: Option<&std::path::Path>,
) -> anyhow::Result<()> {
    let pool = args.pool()?;
    let info = pool
        .info(id)
        .with_context(|| format!("looking up {id:?} (see `opendexgrasp objects list`)"))?;
    let asset = pool.asset(id).with_context(|| format!("meshing {id}"))?;
    if let Some(path) = png {
        three_views(&asset, 256)?
            .save_png(path)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    let report = odg_geom::validate(&asset.mesh);
    let cell_m = match &asset.source {
        odg_objects::asset::AssetSource::Procedural { cell_m, .. } => *cell_m,
        _ => 0.0,
    };
    let faces = asset.faces_per_part();
    let out = ShowJson {
        id: &info.id,
        category: &asset.category,
        functionality: asset.functionality,
        exposure: asset.exposure,
        split: info.split,
        size_class: info.size_class,
        representative: info.representative,
        canonical_frame: &asset.canonical_frame,
        extents_m: info.extents_m,
        max_diagonal_m: info.max_diagonal_m,
        parts: asset
            .parts
            .iter()
            .zip(&faces)
            .map(|(p, &n)| PartJson {
                name: &p.name,
                role: p.role,
                affords: &p.affords,
                colour_rgb: p.colour_rgb,
                faces: n,
            })
            .collect(),
        mesh: MeshJson {
            vertices: asset.mesh.vertices.len(),
            faces: asset.mesh.faces.len(),
            cell_m,
            volume_m3: report.signed_volume_m3,
            area_m2: report.area_m2,
            watertight: report.is_watertight()
                && report.is_consistently_wound()
                && report.is_outward(),
        },
    };
    if json {
        return println_checked(&serde_json::to_string_pretty(&out)?);
    }
    let mut s = format!(
        "{}  ({}, {}, size class {}{}, split {})\nframe: {}\nextents: {:.1} × {:.1} × {:.1} cm, max diagonal {:.1} cm\n",
        out.id,
        out.category,
        split_name(out.functionality, out.exposure),
        info.size_class.as_str(),
        if out.representative {
            ", representative"
        } else {
            ""
        },
        out.split.as_str(),
        out.canonical_frame,
        out.extents_m[0] * 100.0,
        out.extents_m[1] * 100.0,
        out.extents_m[2] * 100.0,
        out.max_diagonal_m * 100.0
    );
    for p in &out.parts {
        s.push_str(&format!(
            "  part {:<12} {:<8} {:>7} faces  {}\n",
            p.name,
            format!("{:?}", p.role).to_lowercase(),
            p.faces,
            p.affords.join("; ")
        ));
    }
    s.push_str(&format!(
        "mesh: {} vertices, {} faces, {:.2} mm cells, volume {:.1} cm³, {}\n",
        out.mesh.vertices,
        out.mesh.faces,
        cell_m * 1e3,
        out.mesh.volume_m3 * 1e6,
        if out.mesh.watertight {
            "watertight"
        } else {
            "NOT watertight"
        }
    ));
    print_checked(&s)
}

fn export(args: &PoolArgs, id: &str, out: &std::path::Path) -> anyhow::Result<()> {
    let pool = args.pool()?;
    let asset = pool
        .asset(id)
        .with_context(|| format!("meshing {id:?} (see `opendexgrasp objects list`)"))?;
    let side = odg_objects::export::write_asset(&asset, out)
        .with_context(|| format!("exporting {id} to {}", out.display()))?;
    println!(
        "wrote {} ({} faces) and {}",
        out.display(),
        asset.mesh.faces.len(),
        side.display()
    );
    Ok(())
}

#[derive(Serialize)]
struct ImportedJson<'a> {
    id: &'a str,
    category: &'a str,
    faces: usize,
    max_diagonal_m: f64,
    extents_m: [f64; 3],
    size_class: Option<odg_objects::SizeClass>,
    split: Option<odg_objects::Split>,
    repairs: &'a [String],
}

/// File stems that name no object: datasets call every file `mesh.ply` or `model.obj`, so
/// the id comes from the folder instead.
const GENERIC_STEMS: [&str; 7] = [
    "mesh",
    "model",
    "textured",
    "textured_simple_reoriented",
    "scan",
    "object",
    "nontextured",
];

/// The id of a single imported mesh file: its stem, or its folder's name for a generic stem.
fn import_id(path: &std::path::Path) -> String {
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("mesh");
    if GENERIC_STEMS.contains(&stem.to_ascii_lowercase().as_str())
        && let Some(folder) = path
            .canonicalize()
            .ok()
            .as_deref()
            .and_then(|p| p.parent())
            .and_then(|p| p.file_name())
            .and_then(|s| s.to_str())
    {
        return folder.to_string();
    }
    stem.to_string()
}

/// Where each asset goes in `dir`, checked before anything is written: two assets with one
/// name, an output that is a file being imported (never replaced), or an existing output
/// without `replace` are errors naming the file.
fn planned_outputs(
    assets: &[ObjectAsset],
    dir: &std::path::Path,
    replace: bool,
) -> anyhow::Result<Vec<PathBuf>> {
    let sources: Vec<PathBuf> = assets
        .iter()
        .filter_map(|a| match &a.source {
            odg_objects::asset::AssetSource::Imported { path, .. } => {
                std::path::Path::new(path).canonicalize().ok()
            }
            _ => None,
        })
        .collect();
    let mut outputs: Vec<PathBuf> = Vec::with_capacity(assets.len());
    for a in assets {
        let name = a.id.replace(['/', '\\'], "_");
        let path = dir.join(format!("{name}.obj"));
        if let Some(k) = outputs.iter().position(|p| *p == path) {
            bail!(
                "{} and {} would both be written to {}: give them distinct ids (--id with --mesh)",
                assets[k].id,
                a.id,
                path.display()
            );
        }
        for file in [path.clone(), odg_objects::export::sidecar_path(&path)] {
            if let Ok(canonical) = file.canonicalize() {
                if sources.contains(&canonical) {
                    bail!(
                        "{} is a file being imported: it is never overwritten; choose another --out-dir or --id",
                        file.display()
                    );
                }
                if !replace {
                    bail!(
                        "{} exists: pass --replace to overwrite it, or --id / another --out-dir to keep it",
                        file.display()
                    );
                }
            }
        }
        outputs.push(path);
    }
    Ok(outputs)
}

fn import(
    manifest: Option<PathBuf>,
    omni: Option<PathBuf>,
    mesh: Option<PathBuf>,
    category: &str,
    units: &str,
    id: Option<String>,
    keep_frame: bool,
    cloud_labels: Option<(PathBuf, PathBuf)>,
    out_dir: Option<(PathBuf, bool)>,
    json: bool,
) -> anyhow::Result<()> {
    let cfg = ImportConfig::default();
    let sizes = odg_objects::SizeClassConfig::default();
    let assets: Vec<ObjectAsset> = if let Some(m) = manifest {
        odg_objects::import::manifest::import_manifest(&m, &cfg, &sizes)
            .with_context(|| format!("importing the manifest {}", m.display()))?
    } else if let Some(root) = omni {
        odg_objects::import::omni6dpose::import_omni6dpose(&root, &cfg, &sizes)
            .with_context(|| format!("importing the Omni6DPose tree {}", root.display()))?
    } else if let Some(path) = mesh {
        let units = match units {
            "auto" => Units::Auto,
            "m" => Units::M,
            "cm" => Units::Cm,
            "mm" => Units::Mm,
            other => bail!("--units {other:?} is not one of auto, m, cm, mm"),
        };
        let builtin = odg_objects::find_category(category);
        let labelled = cloud_labels
            .as_ref()
            .map(|(cloud, parts)| -> anyhow::Result<_> {
                let manifest =
                    odg_objects::import::cloud_labels::read_label_manifest(parts, builtin.as_ref())
                        .with_context(|| format!("--label-parts {}", parts.display()))?;
                let labels =
                    odg_objects::import::cloud_labels::read_labelled_cloud(cloud, &manifest)
                        .with_context(|| format!("--labels-cloud {}", cloud.display()))?;
                Ok((manifest.parts, labels))
            })
            .transpose()?;
        let target = ImportTarget {
            id: id.unwrap_or_else(|| import_id(&path)),
            category: builtin
                .map(|b| b.name.to_string())
                .unwrap_or_else(|| category.to_string()),
            functionality: builtin
                .map(|b| b.functionality)
                .unwrap_or(Functionality::NonFunctional),
            exposure: builtin.map(|b| b.exposure).unwrap_or(Exposure::Seen),
            parts: labelled
                .as_ref()
                .map(|(parts, _)| parts.clone())
                .unwrap_or_default(),
            canonical_frame: if keep_frame {
                "as in the file".into()
            } else {
                "as in the file, centred".into()
            },
            units,
            expected_bbox_diagonal_m: None,
            up_axis: None,
            split: None,
            keep_frame,
        };
        vec![
            odg_objects::import::import_mesh_file(
                &path,
                &target,
                labelled.as_ref().map(|(_, labels)| labels),
                &cfg,
            )
            .with_context(|| format!("importing {}", path.display()))?,
        ]
    } else {
        bail!("give one of --manifest, --omni6dpose or --mesh");
    };
    if let Some((dir, replace)) = &out_dir {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let outputs = planned_outputs(&assets, dir, *replace)?;
        for (a, path) in assets.iter().zip(&outputs) {
            odg_objects::export::write_asset(a, path)
                .with_context(|| format!("writing {}", a.id))?;
        }
    }
    let rows: Vec<ImportedJson> = assets
        .iter()
        .map(|a| {
            let repairs = match &a.source {
                odg_objects::asset::AssetSource::Imported { repairs, .. } => repairs.as_slice(),
                _ => &[],
            };
            ImportedJson {
                id: &a.id,
                category: &a.category,
                faces: a.mesh.faces.len(),
                max_diagonal_m: a.max_diagonal_m,
                extents_m: a.extents_m(),
                size_class: a.size_class,
                split: a.split,
                repairs,
            }
        })
        .collect();
    if json {
        return println_checked(&serde_json::to_string_pretty(&rows)?);
    }
    let mut s = String::new();
    for r in &rows {
        s.push_str(&format!(
            "{} ({}): {} faces, diagonal {:.1} cm, size class {}\n",
            r.id,
            r.category,
            r.faces,
            r.max_diagonal_m * 100.0,
            r.size_class.map(|c| c.as_str()).unwrap_or("-")
        ));
        for line in r.repairs {
            s.push_str(&format!("    {line}\n"));
        }
    }
    print_checked(&s)
}

fn bench(args: &PoolArgs) -> anyhow::Result<()> {
    let pool = args.pool()?;
    let t_list = std::time::Instant::now();
    let _ = args.pool()?;
    let list_ms = t_list.elapsed().as_secs_f64() * 1e3;
    let mut times = Vec::new();
    let mut faces = 0usize;
    for c in pool.categories() {
        let id = &c.instances[0].id;
        let t = std::time::Instant::now();
        let a = pool.asset(id).with_context(|| format!("meshing {id}"))?;
        times.push((t.elapsed().as_secs_f64() * 1e3, id.clone()));
        faces += a.mesh.faces.len();
    }
    times.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mean = times.iter().map(|t| t.0).sum::<f64>() / times.len() as f64;
    let (max, max_id) = times.last().cloned().unwrap_or_default();
    println!(
        "pool metadata ({} categories × {}): {list_ms:.0} ms\nmeshing the first instance of each category: mean {mean:.0} ms, median {:.0} ms, max {max:.0} ms ({max_id}), mean {} faces",
        pool.categories().len(),
        pool.config().instances_per_category,
        times[times.len() / 2].0,
        faces / times.len().max(1)
    );
    Ok(())
}

fn print_checked(s: &str) -> anyhow::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    out.write_all(s.as_bytes())?;
    out.flush()?;
    Ok(())
}

fn println_checked(s: &str) -> anyhow::Result<()> {
    print_checked(&format!("{s}\n"))
}
