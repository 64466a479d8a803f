//! `opendexgrasp objects`: the built-in procedural object pool (`list`, `show`, `export`),
//! importers (`import`) and the meshing benchmark (`bench`).

use anyhow::{Context, bail};
use clap::Subcommand;
use odg_objects::import::{ImportConfig, ImportTarget, Units};
use odg_objects::{Exposure, Functionality, ObjectAsset, ObjectPool, PoolConfig};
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
        /// Write each imported solid as `<dir>/<id>.obj` (+ sidecar).
        #[arg(long)]
        out_dir: Option<PathBuf>,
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
        ObjectsCommand::Show { id, pool, json } => show(&pool, &id, json),
        ObjectsCommand::Export { id, out, pool } => export(&pool, &id, &out),
        ObjectsCommand::Import {
            manifest,
            omni6dpose,
            mesh,
            category,
            units,
            out_dir,
            json,
        } => import(manifest, omni6dpose, mesh, &category, &units, out_dir, json),
        ObjectsCommand::Bench { pool } => bench(&pool),
    }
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
            categories: pool.categories(),
        };
        println_checked(&serde_json::to_string_pretty(&out)?)?;
        return Ok(());
    }
    let mut s = format!(
        "{} categories × {} instances (seed {}), {} category-size pairs\n{:<18} {:<22} {:>7} {:>6}  {:<22} representatives\n",
        pool.categories().len(),
        cfg.instances_per_category,
        cfg.seed,
        pool.pairs().len(),
        "category",
        "split",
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
            "{:<18} {:<22} {:>7.2} {:>6}  {:<22} {}\n",
            c.name,
            split_name(c.functionality, c.exposure),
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

fn show(args: &PoolArgs, id: &str, json: bool) -> anyhow::Result<()> {
    let pool = args.pool()?;
    let info = pool
        .info(id)
        .with_context(|| format!("looking up {id:?} (see `opendexgrasp objects list`)"))?;
    let asset = pool.asset(id).with_context(|| format!("meshing {id}"))?;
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

fn import(
    manifest: Option<PathBuf>,
    omni: Option<PathBuf>,
    mesh: Option<PathBuf>,
    category: &str,
    units: &str,
    out_dir: Option<PathBuf>,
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
        let target = ImportTarget {
            id: path
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or("mesh")
                .to_string(),
            category: category.to_string(),
            functionality: builtin
                .map(|b| b.functionality)
                .unwrap_or(Functionality::NonFunctional),
            exposure: builtin.map(|b| b.exposure).unwrap_or(Exposure::Seen),
            parts: vec![],
            canonical_frame: "as in the file, centred".into(),
            units,
            expected_bbox_diagonal_m: None,
            up_axis: None,
            split: None,
        };
        vec![
            odg_objects::import::import_mesh_file(&path, &target, None, &cfg)
                .with_context(|| format!("importing {}", path.display()))?,
        ]
    } else {
        bail!("give one of --manifest, --omni6dpose or --mesh");
    };
    if let Some(dir) = &out_dir {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        for a in &assets {
            let name = a.id.replace(['/', '\\'], "_");
            odg_objects::export::write_asset(a, &dir.join(format!("{name}.obj")))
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
