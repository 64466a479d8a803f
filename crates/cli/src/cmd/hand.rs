//! `opendexgrasp hand`: inspect a hand model (`info`) and measure forward kinematics and
//! Jacobian throughput (`bench`).

use anyhow::{Context, bail};
use clap::Subcommand;
use odg_hand::points::{ContactCandidatesConfig, SurfacePointsConfig};
use odg_hand::{HandLoadOptions, HandModel};
use serde::Serialize;
use std::path::PathBuf;

/// Flags of `hand`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    command: HandCommand,
}

#[derive(Subcommand, Debug)]
enum HandCommand {
    /// Joints with limits, links, and the point sets generated from the link meshes.
    Info(InfoArgs),
    /// Forward kinematics and point-Jacobian throughput (poses per second, one thread).
    Bench(BenchArgs),
}

/// Which hand to load.
#[derive(clap::Args, Debug)]
struct HandSource {
    /// An MJCF file (default: the Shadow Hand installed by `bash scripts/setup`, root
    /// `robot0:palm`, wrist joints dropped).
    #[arg(long)]
    mjcf: Option<PathBuf>,
    /// With --mjcf: the body whose frame is the hand root (default: the single top-level body).
    #[arg(long, requires = "mjcf")]
    root: Option<String>,
    /// With --mjcf: a joint to hold at its reference value and leave out of q (repeatable).
    #[arg(long = "drop-joint", requires = "mjcf")]
    drop_joints: Vec<String>,
}

impl HandSource {
    fn load(&self) -> anyhow::Result<HandModel> {
        match &self.mjcf {
            None => HandModel::try_shadow_default().context("loading the default Shadow Hand"),
            Some(path) => {
                let options = HandLoadOptions {
                    root_body: self.root.clone(),
                    drop_joints: self.drop_joints.clone(),
                };
                HandModel::try_load_mjcf(path, &options)
                    .with_context(|| format!("loading the hand {}", path.display()))
            }
        }
    }
}

#[derive(clap::Args, Debug)]
struct InfoArgs {
    #[command(flatten)]
    hand: HandSource,
    /// Print JSON instead of tables.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args, Debug)]
struct BenchArgs {
    #[command(flatten)]
    hand: HandSource,
    /// Number of random in-limit poses to time.
    #[arg(long, default_value_t = 20_000)]
    poses: usize,
    /// Seed of the random poses.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    match args.command {
        HandCommand::Info(a) => info(a),
        HandCommand::Bench(a) => bench(a),
    }
}

#[derive(Serialize)]
struct JointInfo {
    name: String,
    kind: odg_hand::JointKind,
    link: String,
    lower_rad: f64,
    upper_rad: f64,
    limited: bool,
    reference: f64,
    mujoco_qpos_adr: usize,
}

#[derive(Serialize)]
struct LinkInfo {
    name: String,
    parent: Option<String>,
    joints: Vec<String>,
    geoms: usize,
    surface_area_cm2: f64,
    surface_points: usize,
    contact_candidates: usize,
    collision_spheres: usize,
}

#[derive(Serialize)]
struct PointCounts {
    surface_points: usize,
    contact_candidates: usize,
    collision_spheres: usize,
    self_collision_link_pairs: usize,
}

#[derive(Serialize)]
struct HandInfo {
    mjcf: String,
    root_link: String,
    num_joints: usize,
    num_links: usize,
    mujoco_nq: usize,
    joints: Vec<JointInfo>,
    links: Vec<LinkInfo>,
    point_counts: PointCounts,
    surface_points_config: SurfacePointsConfig,
    contact_candidates_config: ContactCandidatesConfig,
}

fn info(a: InfoArgs) -> anyhow::Result<()> {
    let hand = a.hand.load()?;
    let surface_cfg = SurfacePointsConfig::default();
    let contact_cfg = ContactCandidatesConfig::default();
    let surface = hand.surface_points(&surface_cfg);
    let contacts = hand.contact_candidates(&contact_cfg);
    let spheres = hand.collision_spheres();
    let links = hand.links();
    let report = HandInfo {
        mjcf: hand.source_path().display().to_string(),
        root_link: links[0].name.clone(),
        num_joints: hand.num_joints(),
        num_links: links.len(),
        mujoco_nq: hand.mujoco_nq(),
        joints: hand
            .joints()
            .iter()
            .map(|j| JointInfo {
                name: j.name.clone(),
                kind: j.kind,
                link: links[j.link].name.clone(),
                lower_rad: j.range.0,
                upper_rad: j.range.1,
                limited: j.limited,
                reference: j.reference,
                mujoco_qpos_adr: j.mujoco_qpos_adr,
            })
            .collect(),
        links: links
            .iter()
            .enumerate()
            .map(|(l, link)| LinkInfo {
                name: link.name.clone(),
                parent: link.parent.map(|p| links[p].name.clone()),
                joints: link
                    .joints
                    .iter()
                    .map(|&j| hand.joint_names()[j].clone())
                    .collect(),
                geoms: link.geoms.len(),
                surface_area_cm2: link.surface_mesh.area() * 1e4,
                surface_points: surface.count_on(l),
                contact_candidates: contacts.count_on(l),
                collision_spheres: spheres.spheres.iter().filter(|s| s.link == l).count(),
            })
            .collect(),
        point_counts: PointCounts {
            surface_points: surface.len(),
            contact_candidates: contacts.len(),
            collision_spheres: spheres.spheres.len(),
            self_collision_link_pairs: spheres.link_pairs.len(),
        },
        surface_points_config: surface_cfg,
        contact_candidates_config: contact_cfg,
    };
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!(
        "hand {} (root link {}), {} joints, {} links, MuJoCo nq = {}",
        report.mjcf, report.root_link, report.num_joints, report.num_links, report.mujoco_nq
    );
    println!();
    println!(
        "{:<3} {:<16} {:<6} {:<20} {:>10} {:>10} {:>5}",
        "q", "joint", "kind", "link", "lower", "upper", "qpos"
    );
    for (i, j) in report.joints.iter().enumerate() {
        let kind = format!("{:?}", j.kind).to_lowercase();
        println!(
            "{i:<3} {:<16} {kind:<6} {:<20} {:>10.4} {:>10.4} {:>5}",
            j.name, j.link, j.lower_rad, j.upper_rad, j.mujoco_qpos_adr
        );
    }
    println!();
    println!(
        "{:<20} {:<20} {:>5} {:>9} {:>8} {:>8} {:>8}",
        "link", "parent", "geoms", "area cm2", "surface", "contact", "spheres"
    );
    for l in &report.links {
        println!(
            "{:<20} {:<20} {:>5} {:>9.2} {:>8} {:>8} {:>8}",
            l.name,
            l.parent.as_deref().unwrap_or("-"),
            l.geoms,
            l.surface_area_cm2,
            l.surface_points,
            l.contact_candidates,
            l.collision_spheres
        );
    }
    let c = &report.point_counts;
    println!();
    println!(
        "{} surface points ({} per cm2), {} contact candidates, {} collision spheres, {} link pairs checked for self-penetration",
        c.surface_points,
        report.surface_points_config.points_per_cm2,
        c.contact_candidates,
        c.collision_spheres,
        c.self_collision_link_pairs
    );
    Ok(())
}

fn bench(a: BenchArgs) -> anyhow::Result<()> {
    if a.poses == 0 {
        bail!("--poses 0: expected at least 1 pose");
    }
    let hand = a.hand.load()?;
    let report = odg_hand::bench::run_kinematics_bench(&hand, a.poses, a.seed)
        .with_context(|| format!("timing the kinematics of {}", hand.source_path().display()))?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!(
        "hand {} ({} links), {} random poses, one thread, {} build",
        report.mjcf, report.links, report.poses, report.build
    );
    println!(
        "forward kinematics (all links):               {:>12.0} poses/s",
        report.fk_poses_per_s
    );
    println!(
        "forward kinematics + {:>3} point Jacobians:     {:>12.0} poses/s",
        report.jacobian_points_per_pose, report.fk_and_jacobians_poses_per_s
    );
    println!(
        "one point Jacobian (3 x 31):                  {:>12.1} ns",
        report.ns_per_point_jacobian
    );
    Ok(())
}
