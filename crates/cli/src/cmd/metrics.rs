//! `opendexgrasp metrics`: penetration depth, solid intersection volume and contact summary
//! of grasps (a grasp JSON, docs/GRASP_FORMAT.md) against an object mesh, with the Shadow
//! Hand of `scripts/setup`; and `metrics bench`, the cost of each metric per grasp.

use anyhow::{Context, Result, bail};
use odg_core::grasp_file::GraspFile;
use odg_core::math::{Iso3, Mat3, Point3, Vec3};
use odg_core::{GraspAction, Mesh, NUM_FINGER_JOINTS};
use odg_geom::metrics::{
    ContactConfig, GraspMetrics, HandGeometry, LinkSolid, LinkSolidSource, MetricsConfig,
    MetricsObject, grasp_metrics,
};
use odg_geom::validate::weld_vertices;
use odg_hand::HandModel;
use odg_hand::points::{ContactCandidatesConfig, HandPoints, SurfacePointsConfig};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Flags of `metrics`.
#[derive(clap::Args, Debug)]
#[command(args_conflicts_with_subcommands = true)]
#[command(
    long_about = "Penetration depth (cm), solid intersection volume (cm³, both solids voxelised at 1 mm) \
and the contact summary of each grasp in GRASP.json against the object mesh, for the Shadow Hand installed by \
`bash scripts/setup`.\n\nThe object must be a closed, outward-wound mesh (OBJ, PLY, STL, GLB/glTF, metres); a \
triangle soup whose corners differ by rounding can be welded with --weld-mm. Hand links whose meshes are not \
closed are replaced by their convex hulls for the volume (listed in the output)."
)]
pub struct Args {
    #[command(subcommand)]
    command: Option<Sub>,
    #[command(flatten)]
    eval: EvalArgs,
}

#[derive(clap::Subcommand, Debug)]
enum Sub {
    /// Time the depth, volume and contact metrics per grasp on one object (for docs/BENCHMARKS.md).
    Bench(BenchArgs),
}

/// Options shared by `metrics` and `metrics bench`.
#[derive(clap::Args, Debug, Clone)]
struct ObjectArgs {
    /// The object: a mesh file (.obj, .ply, .stl, .glb, .gltf; metres, in the frame of the
    /// grasps) or a built-in pool id (`mug/003`, meshed with its part labels). Default: the
    /// grasp file's `object` field.
    #[arg(long, value_name = "MESH|ID")]
    object: Option<String>,
    /// Object name in the contact text. Default: the file stem, or the folder name when the
    /// stem is a generic one (textured_simple_reoriented, textured, model, mesh).
    #[arg(long)]
    name: Option<String>,
    /// Merge object vertices closer than this (millimetres) before the solid check: a
    /// documented repair for soups whose shared corners differ by rounding. Default: no weld.
    #[arg(long, value_name = "MM")]
    weld_mm: Option<f64>,
    /// Contact threshold in millimetres: a keypoint within this signed distance of the object
    /// (or inside it) is in contact.
    #[arg(long, default_value_t = 5.0, value_name = "MM")]
    contact_threshold_mm: f64,
    /// Voxel edge for the intersection volume, millimetres (the paper: 1).
    #[arg(long, default_value_t = 1.0, value_name = "MM")]
    voxel_mm: f64,
    /// Which hand points are each link's keypoints for the contact summary: `surface` (dense
    /// surface samples, the whole link) or `contact` (the palmar contact candidates).
    #[arg(long, value_enum, default_value_t = Keypoints::Surface)]
    keypoints: Keypoints,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum Keypoints {
    Surface,
    Contact,
}

#[derive(clap::Args, Debug)]
struct EvalArgs {
    #[command(flatten)]
    object: ObjectArgs,
    /// The grasp JSON (docs/GRASP_FORMAT.md): `{"action": [31 numbers]}` or `{"grasps": [...]}`.
    #[arg(long, value_name = "GRASP.json")]
    grasp: Option<PathBuf>,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args, Debug)]
struct BenchArgs {
    #[command(flatten)]
    object: ObjectArgs,
    /// Number of synthetic grasps (palm placed 1 cm inside the surface at seeded surface
    /// samples, fingers at mid range).
    #[arg(long, default_value_t = 50)]
    grasps: usize,
    /// Seed of the surface samples the grasps are placed at.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> Result<()> {
    match args.command {
        Some(Sub::Bench(b)) => bench(b),
        None => evaluate(args.eval),
    }
}

/// The default object name for the contact text.
fn default_object_name(path: &Path) -> String {
    let stem = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("object");
    if ["textured_simple_reoriented", "textured", "model", "mesh"].contains(&stem) {
        if let Some(dir) = path
            .parent()
            .and_then(|p| p.file_name())
            .and_then(|s| s.to_str())
        {
            return dir.to_string();
        }
    }
    stem.to_string()
}

fn metrics_config(o: &ObjectArgs) -> Result<MetricsConfig> {
    if !(o.voxel_mm > 0.0 && o.voxel_mm.is_finite()) {
        bail!(
            "--voxel-mm {}: expected a positive number of millimetres",
            o.voxel_mm
        );
    }
    if !(o.contact_threshold_mm >= 0.0 && o.contact_threshold_mm.is_finite()) {
        bail!(
            "--contact-threshold-mm {}: expected a number of millimetres ≥ 0",
            o.contact_threshold_mm
        );
    }
    Ok(MetricsConfig {
        voxel_size_m: o.voxel_mm * 1e-3,
        contact: ContactConfig {
            threshold_m: o.contact_threshold_mm * 1e-3,
        },
    })
}

/// Loads, optionally welds, checks and voxelises the object: `object` (the flag, else the
/// grasp file's field) is a mesh file or a built-in pool id.
fn load_object(
    o: &ObjectArgs,
    from_grasp_file: Option<&str>,
    config: &MetricsConfig,
) -> Result<(PathBuf, MetricsObject)> {
    let Some(given) = o.object.as_deref().or(from_grasp_file) else {
        bail!(
            "--object MESH|ID is required (a .obj, .ply, .stl, .glb or .gltf file in metres, or a built-in id such as mug/003)"
        );
    };
    let path = PathBuf::from(given);
    // A pool id has a slash and no extension, and names no file; anything else is a mesh
    // path, and the loader names what is wrong with it (missing, unknown format, NaN).
    let is_pool_id = given.contains('/') && path.extension().is_none() && !path.exists();
    let (mut mesh, mut parts, default_name): (Mesh, _, String) = if !is_pool_id {
        let loaded =
            odg_geom::io::load_mesh_with_parts(&path).context("loading the object mesh")?;
        (loaded.mesh, loaded.parts, default_object_name(&path))
    } else {
        let pool = odg_objects::ObjectPool::builtin();
        let asset = pool.asset(given).with_context(|| {
            format!("--object {given:?}: neither a mesh file nor a built-in pool id (see `opendexgrasp objects list`)")
        })?;
        let labels = odg_geom::parts::PartLabels {
            names: asset.parts.iter().map(|p| p.name.clone()).collect(),
            face_part: asset.face_parts.clone(),
        };
        (asset.mesh, Some(labels), asset.category.clone())
    };
    if let Some(mm) = o.weld_mm {
        let w = weld_vertices(&mesh, mm * 1e-3).with_context(|| format!("--weld-mm {mm}"))?;
        if w.removed_faces > 0 {
            // Face labels no longer line up with the welded faces.
            parts = None;
        }
        mesh = w.mesh;
    }
    let name = o.name.clone().unwrap_or(default_name);
    let object = MetricsObject::try_new(&mesh, given, parts, config.voxel_size_m)
        .context("the object must be a closed solid for inside tests and volumes (try --weld-mm 0.01 for a soup)")?;
    Ok((path, MetricsObject { name, ..object }))
}

/// The Shadow Hand with everything the metrics need, computed once.
struct MetricsHand {
    model: HandModel,
    surface: HandPoints,
    keypoints: HandPoints,
    /// (link index, solid) for every link with a surface.
    solids: Vec<(usize, LinkSolid)>,
}

impl MetricsHand {
    fn try_new(keypoints: Keypoints) -> Result<Self> {
        let model = HandModel::try_shadow_default()
            .context("loading the Shadow Hand (run `bash scripts/setup` first)")?;
        let surface = model.surface_points(&SurfacePointsConfig::default());
        let keypoints = match keypoints {
            Keypoints::Surface => surface.clone(),
            Keypoints::Contact => model.contact_candidates(&ContactCandidatesConfig::default()),
        };
        let mut solids = Vec::new();
        for (i, link) in model.links().iter().enumerate() {
            if link.surface_mesh.faces.is_empty() {
                continue;
            }
            let solid = LinkSolid::try_new(&link.name, &link.surface_mesh)
                .with_context(|| format!("building the solid of hand link {}", link.name))?;
            solids.push((i, solid));
        }
        Ok(MetricsHand {
            model,
            surface,
            keypoints,
            solids,
        })
    }

    fn hulled_links(&self) -> Vec<&str> {
        self.solids
            .iter()
            .filter(|(_, s)| s.source == LinkSolidSource::ConvexHull)
            .map(|(_, s)| s.link.as_str())
            .collect()
    }

    /// The posed hand in the object frame: surface samples plus link mesh vertices for the
    /// depth, link solids for the volume, keypoints grouped by link for the contacts.
    fn geometry(&self, action: &GraspAction) -> Result<HandGeometry> {
        let pose = self
            .model
            .forward(action)
            .context("forward kinematics of the grasp")?;
        let mut surface_points = self.surface.posed(&pose);
        for (i, link) in self.model.links().iter().enumerate() {
            let t = pose.object_from_link[i];
            surface_points.extend(
                link.surface_mesh
                    .vertices
                    .iter()
                    .map(|v| t * Point3::from(*v)),
            );
        }
        let solids = self
            .solids
            .iter()
            .map(|(i, s)| s.posed(&pose.object_from_link[*i]))
            .collect();
        let posed_keypoints = self.keypoints.posed(&pose);
        let mut by_link: Vec<(String, Vec<Point3>)> = self
            .model
            .links()
            .iter()
            .map(|l| (l.name.clone(), Vec::new()))
            .collect();
        for (&l, p) in self.keypoints.link.iter().zip(posed_keypoints) {
            by_link[l].1.push(p);
        }
        by_link.retain(|(_, p)| !p.is_empty());
        Ok(HandGeometry {
            surface_points,
            solids,
            link_keypoints: by_link,
        })
    }
}

#[derive(serde::Serialize)]
struct GraspReport {
    index: usize,
    penetration_depth_cm: f64,
    intersection_volume_cm3: f64,
    contact_text: String,
    metrics: GraspMetrics,
}

fn evaluate(args: EvalArgs) -> Result<()> {
    let config = metrics_config(&args.object)?;
    let Some(grasp_path) = args.grasp.clone() else {
        bail!(
            "--grasp GRASP.json is required (see docs/GRASP_FORMAT.md), or run `metrics bench --object MESH`"
        );
    };
    let (file, grasps) = GraspFile::read(&grasp_path).context("reading the grasp file")?;
    if let Some(hand) = &file.hand {
        bail!(
            "{}: its grasps drive the hand {hand:?}; `metrics` poses the default gymnasium \
             Shadow Hand, so its numbers would be wrong for them",
            grasp_path.display()
        );
    }
    let (object_path, object) = load_object(&args.object, file.object.as_deref(), &config)?;
    let hand = MetricsHand::try_new(args.object.keypoints)?;
    let mut reports = Vec::with_capacity(grasps.len());
    for (index, g) in grasps.iter().enumerate() {
        let geometry = hand
            .geometry(&g.grasp)
            .with_context(|| format!("{}: grasps[{index}]", grasp_path.display()))?;
        let metrics = grasp_metrics(&object, &geometry, &config);
        reports.push(GraspReport {
            index,
            penetration_depth_cm: metrics.penetration.depth_m * 100.0,
            intersection_volume_cm3: metrics.intersection.volume_m3 * 1e6,
            contact_text: metrics.contacts.to_text(&object.name),
            metrics,
        });
    }
    let report = object.solid.report();
    if args.json {
        let out = serde_json::json!({
            "object": {
                "path": object_path.display().to_string(),
                "name": object.name,
                "faces": report.num_faces,
                "volume_cm3": report.signed_volume_m3 * 1e6,
                "voxel_size_m": config.voxel_size_m,
                "voxel_volume_cm3": object.voxels.volume_m3() * 1e6,
            },
            "hand": {
                "mjcf": hand.model.source_path().display().to_string(),
                "links_as_convex_hull": hand.hulled_links(),
                "surface_points": hand.surface.len(),
                "keypoints": hand.keypoints.len(),
                "contact_threshold_m": config.contact.threshold_m,
            },
            "grasps": reports,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    println!(
        "object: {} ({}), {} faces, {:.1} cm³ (voxelised at {} mm: {:.1} cm³)",
        object_path.display(),
        object.name,
        report.num_faces,
        report.signed_volume_m3 * 1e6,
        config.voxel_size_m * 1e3,
        object.voxels.volume_m3() * 1e6
    );
    println!(
        "hand: {} ({} surface points; links as convex hulls for the volume: {})",
        hand.model.source_path().display(),
        hand.surface.len(),
        hand.hulled_links().join(", ")
    );
    for r in &reports {
        println!(
            "grasp {}: penetration depth {:.3} cm, intersection volume {:.3} cm³",
            r.index, r.penetration_depth_cm, r.intersection_volume_cm3
        );
        println!("  {}", r.contact_text);
    }
    Ok(())
}

/// A rotation whose third column is `z` (the palm normal of the Shadow Hand palm frame is
/// not assumed: the bench only needs deterministic, varied, overlapping poses).
fn frame_with_z(z: Vec3, roll_rad: f64) -> Mat3 {
    let z = z.normalize();
    let helper = if z.x.abs() < 0.9 {
        Vec3::x()
    } else {
        Vec3::y()
    };
    let x0 = helper.cross(&z).normalize();
    let y0 = z.cross(&x0);
    let (s, c) = roll_rad.sin_cos();
    let x = x0 * c + y0 * s;
    Mat3::from_columns(&[x, z.cross(&x), z])
}

fn bench(args: BenchArgs) -> Result<()> {
    let config = metrics_config(&args.object)?;
    if args.grasps == 0 {
        bail!("--grasps 0: expected at least one grasp");
    }
    let t0 = Instant::now();
    let (object_path, object) = load_object(&args.object, None, &config)?;
    let prepare_s = t0.elapsed().as_secs_f64();
    let hand = MetricsHand::try_new(args.object.keypoints)?;
    // Palm centre in the root frame: the centroid of the root link's surface vertices.
    let root_mesh = &hand.model.links()[0].surface_mesh;
    let palm_centre = root_mesh
        .vertices
        .iter()
        .fold(Vec3::zeros(), |a, v| a + Vec3::from(*v))
        / root_mesh.vertices.len().max(1) as f64;
    let samples = odg_geom::sample::sample_surface(object.solid.mesh(), args.grasps, args.seed)
        .context("sampling grasp sites on the object")?;
    let mid = hand.model.mid_joints();
    let mut joints = [0.0; NUM_FINGER_JOINTS];
    joints.copy_from_slice(&mid[..NUM_FINGER_JOINTS]);
    let actions: Vec<GraspAction> = (0..args.grasps)
        .map(|i| {
            let n = samples.normals[i];
            let r = frame_with_z(-n, i as f64 * 2.399_963);
            let target = samples.points[i] - n * 0.01;
            let t = target.coords - r * palm_centre;
            GraspAction::from_pose(
                &Iso3::from_parts(t.into(), odg_core::math::UnitQuat::from_matrix(&r)),
                joints,
            )
        })
        .collect();
    let (mut fk_s, mut depth_s, mut volume_s, mut contact_s) = (0.0, 0.0, 0.0, 0.0);
    let (mut sum_depth, mut sum_volume, mut depth_points) = (0.0, 0.0, 0usize);
    for a in &actions {
        let t = Instant::now();
        let g = hand.geometry(a)?;
        fk_s += t.elapsed().as_secs_f64();
        let t = Instant::now();
        let pd = odg_geom::metrics::penetration_depth(&object.solid, &g.surface_points);
        depth_s += t.elapsed().as_secs_f64();
        let t = Instant::now();
        let solids: Vec<&Mesh> = g.solids.iter().collect();
        let siv = odg_geom::metrics::solid_intersection_volume(&object.voxels, &solids);
        volume_s += t.elapsed().as_secs_f64();
        let t = Instant::now();
        let kp: Vec<_> = g
            .link_keypoints
            .iter()
            .map(|(l, p)| odg_geom::metrics::LinkKeypoints {
                link: l,
                points_in_object: p,
            })
            .collect();
        let _ =
            odg_geom::metrics::contact_summary(&object.solid, &object.parts, &kp, &config.contact);
        contact_s += t.elapsed().as_secs_f64();
        sum_depth += pd.depth_m;
        sum_volume += siv.volume_m3;
        depth_points = g.surface_points.len();
    }
    // Raw query throughput on the same points: inside tests and closest-point queries.
    let all_points: Vec<Point3> = actions
        .iter()
        .take(10)
        .map(|a| hand.geometry(a).map(|g| g.surface_points))
        .collect::<Result<Vec<_>>>()?
        .concat();
    let t = Instant::now();
    let inside = object.solid.contains_many(&all_points);
    let inside_per_s = all_points.len() as f64 / t.elapsed().as_secs_f64();
    let t = Instant::now();
    let queries = object.solid.query_many(&all_points);
    let closest_per_s = all_points.len() as f64 / t.elapsed().as_secs_f64();
    let _ = (inside.len(), queries.len());
    let n = args.grasps as f64;
    let threads = std::thread::available_parallelism().map_or(1, |p| p.get());
    let out = serde_json::json!({
        "object": object_path.display().to_string(),
        "faces": object.solid.report().num_faces,
        "grasps": args.grasps,
        "threads": threads,
        "object_prepare_ms": prepare_s * 1e3,
        "hand_points_for_depth": depth_points,
        "posing_ms_per_grasp": fk_s / n * 1e3,
        "depth_ms_per_grasp": depth_s / n * 1e3,
        "volume_ms_per_grasp": volume_s / n * 1e3,
        "contacts_ms_per_grasp": contact_s / n * 1e3,
        "mean_depth_cm": sum_depth / n * 100.0,
        "mean_volume_cm3": sum_volume / n * 1e6,
        "voxel_size_mm": config.voxel_size_m * 1e3,
        "inside_tests_per_s": inside_per_s,
        "closest_point_queries_per_s": closest_per_s,
    });
    if args.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "object {} ({} faces): load + solid + {} mm voxels {:.1} ms (once per object)",
            object_path.display(),
            object.solid.report().num_faces,
            config.voxel_size_m * 1e3,
            prepare_s * 1e3
        );
        println!(
            "{} grasps, {threads} threads, {depth_points} hand points per grasp for the depth",
            args.grasps
        );
        println!(
            "  posing (FK + points + link solids): {:.2} ms/grasp",
            fk_s / n * 1e3
        );
        println!(
            "  penetration depth:                  {:.2} ms/grasp",
            depth_s / n * 1e3
        );
        println!(
            "  intersection volume:                {:.2} ms/grasp",
            volume_s / n * 1e3
        );
        println!(
            "  contact summary:                    {:.2} ms/grasp",
            contact_s / n * 1e3
        );
        println!(
            "  mean depth {:.3} cm, mean volume {:.3} cm³",
            sum_depth / n * 100.0,
            sum_volume / n * 1e6
        );
        println!(
            "  raw queries on {} hand points: {:.0} inside tests/s, {:.0} closest points/s",
            all_points.len(),
            inside_per_s,
            closest_per_s
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_names() {
        assert_eq!(
            default_object_name(Path::new("/a/ycb/Banana/textured_simple_reoriented.obj")),
            "Banana"
        );
        assert_eq!(default_object_name(Path::new("/a/mug.ply")), "mug");
    }

    #[test]
    fn frame_with_z_is_a_rotation_with_that_z() {
        let r = frame_with_z(Vec3::new(0.3, -0.2, 0.9), 0.7);
        assert!((r.transpose() * r - Mat3::identity()).norm() < 1e-12);
        assert!((r.determinant() - 1.0).abs() < 1e-12);
        assert!((r.column(2) - Vec3::new(0.3, -0.2, 0.9).normalize()).norm() < 1e-12);
    }
}
