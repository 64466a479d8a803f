//! `opendexgrasp sim`: MuJoCo evaluation (the paper's and the six-direction protocols),
//! position-drive settling, the built-in cylinder grasp and a throughput benchmark.

use anyhow::{Context, Result, bail};
use clap::{Subcommand, ValueEnum};
use odg_core::grasp_file::{GraspEntry, GraspFile, ParsedGrasp};
use odg_core::{GraspAction, Mesh};
use odg_sim::demo::{demo_cylinder, design_cylinder_grasp};
use odg_sim::{BatchSummary, GraspEvaluation, Protocol, SimConfig, Simulator};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The id of the built-in test cylinder (radius 3 cm, height 12 cm).
const DEMO_CYLINDER_ID: &str = "demo-cylinder";

/// Flags of `sim`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    command: SimCommand,
}

#[derive(Subcommand, Debug)]
enum SimCommand {
    /// Judge grasps in MuJoCo: success, displacement, per-direction results.
    #[command(long_about = "Judge grasps in MuJoCo with the Shadow Hand.\n\n\
        paper: hand fixed at the grasp, fingers driven to the grasp's joints (then its squeeze \
        target), gravity on, 2 s; success when the object moves < 0.2 m; displacement = mean \
        centre-of-mass displacement in cm over successful grasps.\n\
        six-dir: gravity off, a 1 N force (10 N/kg) along -x, +x, -y, +y, -z, +z in turn for 2 s \
        each, after pregrasp -> grasp -> squeeze; success when every direction keeps the object \
        within 5 cm and 15 degrees; an initial penetration over 1 cm fails.\n\
        A grasp with bad numbers is reported as a failure with its error; the others still run.")]
    Eval(EvalArgs),
    /// Settle grasps: 300 steps of position drive against the fixed object; write the settled grasps.
    Settle(SettleArgs),
    /// Write the built-in cylinder grasp (closed onto `demo-cylinder` in simulation) to a grasp file.
    DemoGrasp(DemoGraspArgs),
    /// Rollouts per second of both protocols on the built-in cylinder.
    Bench(BenchArgs),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum ProtocolArg {
    Paper,
    SixDir,
    Both,
}

impl From<ProtocolArg> for Protocol {
    fn from(p: ProtocolArg) -> Self {
        match p {
            ProtocolArg::Paper => Protocol::Paper,
            ProtocolArg::SixDir => Protocol::SixDir,
            ProtocolArg::Both => Protocol::Both,
        }
    }
}

#[derive(clap::Args, Debug)]
struct ObjectArgs {
    /// The object: `demo-cylinder`, a built-in pool id (`mug/003`), or a mesh file
    /// (OBJ/PLY/STL/GLB, metres, object frame). Default: the grasp file's `object` field.
    #[arg(long)]
    object: Option<String>,
    /// Simulation settings as JSON (`SimConfig`; unknown keys are rejected). Default: the
    /// documented defaults (docs/SIM.md).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
}

#[derive(clap::Args, Debug)]
struct EvalArgs {
    #[command(flatten)]
    object: ObjectArgs,
    /// The grasp file (docs/GRASP_FORMAT.md).
    #[arg(long)]
    grasps: PathBuf,
    /// Which protocol(s) to run.
    #[arg(long, value_enum, default_value = "both")]
    protocol: ProtocolArg,
    /// Print one JSON document (config, summary, per-grasp results) instead of the table.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args, Debug)]
struct SettleArgs {
    #[command(flatten)]
    object: ObjectArgs,
    /// The grasp file to settle (each grasp's `action`).
    #[arg(long)]
    grasps: PathBuf,
    /// Where to write the settled grasps (a grasp file; roots unchanged, joints settled).
    #[arg(long)]
    out: PathBuf,
    /// Print per-grasp penetrations as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args, Debug)]
struct DemoGraspArgs {
    /// Where to write the grasp file.
    #[arg(long)]
    out: PathBuf,
    /// Write the same hand pose with the fingers open and no squeeze (a grasp that must fail).
    #[arg(long)]
    open: bool,
}

#[derive(clap::Args, Debug)]
struct BenchArgs {
    /// Grasps per protocol (alternately the closed and the open cylinder grasp).
    #[arg(long, default_value_t = 32)]
    grasps: usize,
    /// Worker threads.
    #[arg(long, default_value_t = 2)]
    threads: usize,
}

pub fn run(args: Args) -> Result<()> {
    match args.command {
        SimCommand::Eval(a) => eval(a),
        SimCommand::Settle(a) => settle(a),
        SimCommand::DemoGrasp(a) => demo_grasp(a),
        SimCommand::Bench(a) => bench(a),
    }
}

/// `--config` / `--sim-config`: a `SimConfig` JSON file, parsed and validated, or the defaults.
pub(crate) fn load_config(path: Option<&Path>) -> Result<SimConfig> {
    let Some(path) = path else {
        return Ok(SimConfig::default());
    };
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading the sim config {}", path.display()))?;
    let config: SimConfig = serde_json::from_str(&text).with_context(|| {
        format!(
            "parsing the sim config {} (see docs/SIM.md)",
            path.display()
        )
    })?;
    config
        .validate()
        .with_context(|| format!("checking the sim config {}", path.display()))?;
    Ok(config)
}

/// Resolves `--object` (or the grasp file's `object`) to a mesh.
fn load_object(
    object: Option<&str>,
    from_file: Option<&str>,
    grasps: &Path,
) -> Result<(String, Mesh)> {
    let Some(spec) = object.or(from_file) else {
        bail!(
            "no object: pass --object demo-cylinder|<pool id>|<mesh file>, or set \"object\" in {}",
            grasps.display()
        )
    };
    if spec == DEMO_CYLINDER_ID {
        return Ok((spec.to_string(), demo_cylinder()));
    }
    let path = Path::new(spec);
    if path.is_file() {
        let mesh =
            odg_geom::load_mesh(path).with_context(|| format!("loading the object mesh {spec}"))?;
        return Ok((spec.to_string(), mesh));
    }
    if spec.contains('.') && !spec.contains('/') || path.extension().is_some() {
        bail!(
            "object mesh file {spec} not found (expected `{DEMO_CYLINDER_ID}`, a pool id like mug/003, or an existing OBJ/PLY/STL/GLB file)"
        );
    }
    let pool = odg_objects::pool::ObjectPool::builtin();
    let asset = pool.asset(spec).with_context(|| {
        format!("object {spec:?} is neither `{DEMO_CYLINDER_ID}`, an existing mesh file, nor a built-in pool id")
    })?;
    Ok((spec.to_string(), asset.mesh))
}

/// Reads a grasp file entry by entry: a malformed entry becomes an error for that grasp only.
fn read_grasps(path: &Path) -> Result<(GraspFile, Vec<Result<ParsedGrasp, String>>)> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading the grasp file {}", path.display()))?;
    let value: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("grasp file {} is not valid JSON", path.display()))?;
    let (header, entries): (GraspFile, Vec<serde_json::Value>) = match value {
        serde_json::Value::Object(mut map) if map.contains_key("grasps") => {
            let entries = match map.remove("grasps") {
                Some(serde_json::Value::Array(a)) => a,
                _ => bail!("grasp file {}: \"grasps\" must be a list", path.display()),
            };
            map.insert("grasps".into(), serde_json::Value::Array(Vec::new()));
            let header: GraspFile = serde_json::from_value(serde_json::Value::Object(map))
                .with_context(|| format!("grasp file {}: bad header", path.display()))?;
            (header, entries)
        }
        single => (GraspFile::default(), vec![single]),
    };
    if let Some(frame) = &header.frame {
        if frame != "object" {
            bail!(
                "grasp file {}: frame {frame:?} is not supported; expected \"object\"",
                path.display()
            );
        }
    }
    if let Some(hand) = &header.hand {
        bail!(
            "grasp file {}: its grasps drive the hand {hand:?}, but `sim` simulates the default \
             gymnasium Shadow Hand; evaluate them with that hand's tools (for DexGraspBench \
             grasps: `opendexgrasp peer export`, then `peer eval`)",
            path.display()
        );
    }
    if entries.is_empty() {
        bail!("grasp file {}: no grasps", path.display());
    }
    let parsed = entries
        .into_iter()
        .enumerate()
        .map(|(i, v)| {
            let entry: GraspEntry =
                serde_json::from_value(v).map_err(|e| format!("grasps[{i}]: {e}"))?;
            let one = |v: &Vec<f64>, field: &str| {
                GraspAction::try_from_slice(v, &format!("grasps[{i}].{field}"))
                    .map_err(|e| e.to_string())
            };
            Ok(ParsedGrasp {
                grasp: one(&entry.action, "action")?,
                pregrasp: entry
                    .pregrasp
                    .as_ref()
                    .map(|v| one(v, "pregrasp"))
                    .transpose()?,
                squeeze: entry
                    .squeeze
                    .as_ref()
                    .map(|v| one(v, "squeeze"))
                    .transpose()?,
            })
        })
        .collect();
    Ok((header, parsed))
}

/// Evaluates the valid grasps as one batch and merges in the entries that failed to parse.
fn evaluate_all(
    sim: &Simulator,
    grasps: &[Result<ParsedGrasp, String>],
    protocol: Protocol,
    threads: Option<usize>,
) -> Result<Vec<GraspEvaluation>> {
    let valid: Vec<(usize, ParsedGrasp)> = grasps
        .iter()
        .enumerate()
        .filter_map(|(i, g)| g.as_ref().ok().map(|g| (i, *g)))
        .collect();
    let batch: Vec<ParsedGrasp> = valid.iter().map(|(_, g)| *g).collect();
    let evaluated = odg_sim::run_on_threads(threads, || {
        sim.evaluate_batch_with_progress(&batch, protocol, "sim eval")
    })?;
    let mut results: Vec<GraspEvaluation> = grasps
        .iter()
        .enumerate()
        .map(|(i, g)| GraspEvaluation::from_error(i, g.as_ref().err().cloned().unwrap_or_default()))
        .collect();
    for ((i, _), mut e) in valid.into_iter().zip(evaluated) {
        e.index = i;
        results[i] = e;
    }
    Ok(results)
}

fn eval(a: EvalArgs) -> Result<()> {
    let config = load_config(a.object.config.as_deref())?;
    let (header, grasps) = read_grasps(&a.grasps)?;
    let (object_name, mesh) = load_object(
        a.object.object.as_deref(),
        header.object.as_deref(),
        &a.grasps,
    )?;
    let sim = Simulator::try_new(&mesh, &config)
        .with_context(|| format!("building the MuJoCo scenes for {object_name}"))?;
    let protocol: Protocol = a.protocol.into();
    let results = evaluate_all(&sim, &grasps, protocol, a.object.threads)?;
    let summary = BatchSummary::from_results(&results, protocol);
    if a.json {
        let doc = serde_json::json!({
            "object": object_name,
            "grasps_file": a.grasps.display().to_string(),
            "protocol": protocol,
            "config": config,
            "summary": summary,
            "results": results,
        });
        println!("{}", serde_json::to_string_pretty(&doc)?);
        return Ok(());
    }
    println!(
        "object {object_name}: {} convex piece(s), {:.1} cm³",
        sim.object().pieces.len(),
        sim.object().volume_m3 * 1e6
    );
    for r in &results {
        let mut line = format!("grasp {:>4}:", r.index);
        if let Some(e) = &r.error {
            line.push_str(&format!(" FAILED with error: {e}"));
        }
        if let Some(p) = &r.paper {
            line.push_str(&format!(
                " paper {} (moved {:.2} cm, turned {:.1}°)",
                if p.success { "success" } else { "failure" },
                p.displacement_m * 100.0,
                p.rotation_deg
            ));
        }
        if let Some(s) = &r.six_dir {
            if s.rejected_for_penetration {
                line.push_str(" | six-dir failure (initial penetration over the limit)");
            } else {
                let failed: Vec<String> = s
                    .directions
                    .iter()
                    .filter(|d| !d.success)
                    .map(|d| format!("{:?}", d.direction))
                    .collect();
                line.push_str(&format!(
                    " | six-dir {} (max {:.2} cm, {:.1}°{})",
                    if s.success { "success" } else { "failure" },
                    s.displacement_m * 100.0,
                    s.rotation_deg,
                    if failed.is_empty() {
                        String::new()
                    } else {
                        format!("; failed {}", failed.join(" "))
                    }
                ));
            }
        }
        if let Some(p) = r.initial_penetration_m {
            line.push_str(&format!(" | initial penetration {:.1} mm", p * 1000.0));
        }
        println!("{line}");
        for w in &r.warnings {
            println!("      warning: {w}");
        }
    }
    let pct = |x: f64| format!("{:.1}%", 100.0 * x);
    println!("grasps {}, errors {}", summary.grasps, summary.errors);
    if let Some(rate) = summary.paper_success_rate {
        let disp = summary
            .paper_mean_displacement_cm
            .map(|d| format!("{d:.2} cm"))
            .unwrap_or_else(|| "n/a (no success)".into());
        println!(
            "paper protocol: success rate {}, simulation displacement {disp}",
            pct(rate)
        );
    }
    if let Some(rate) = summary.six_dir_success_rate {
        println!("six-direction protocol: success rate {}", pct(rate));
    }
    Ok(())
}

fn settle(a: SettleArgs) -> Result<()> {
    let config = load_config(a.object.config.as_deref())?;
    let (header, grasps) = read_grasps(&a.grasps)?;
    let (object_name, mesh) = load_object(
        a.object.object.as_deref(),
        header.object.as_deref(),
        &a.grasps,
    )?;
    let sim = Simulator::try_new(&mesh, &config)
        .with_context(|| format!("building the MuJoCo scenes for {object_name}"))?;
    let poses: Vec<GraspAction> = grasps
        .iter()
        .filter_map(|g| g.as_ref().ok().map(|g| g.grasp))
        .collect();
    let settled = odg_sim::run_on_threads(a.object.threads, || sim.settle_batch(&poses))?;
    let mut settled = settled.into_iter();
    let mut out_actions = Vec::new();
    let mut failures = Vec::new();
    let mut report = Vec::new();
    for (i, g) in grasps.iter().enumerate() {
        let outcome = match g {
            Err(e) => Err(e.clone()),
            Ok(_) => settled
                .next()
                .expect("one settle result per valid grasp")
                .map_err(|e| e.to_string()),
        };
        match outcome {
            Ok(o) => {
                report.push(serde_json::json!({"index": i, "initial_penetration_m": o.initial_penetration_m, "penetration_m": o.penetration_m, "warnings": o.warnings}));
                if !a.json {
                    println!(
                        "grasp {i:>4}: penetration {:.1} mm -> {:.1} mm",
                        o.initial_penetration_m * 1000.0,
                        o.penetration_m * 1000.0
                    );
                    for w in &o.warnings {
                        println!("      warning: {w}");
                    }
                }
                out_actions.push(o.settled);
            }
            Err(e) => {
                report.push(serde_json::json!({"index": i, "error": e}));
                failures.push((i, e));
            }
        }
    }
    let file = GraspFile::from_actions(Some(object_name), &out_actions);
    file.write(&a.out)
        .with_context(|| format!("writing the settled grasps to {}", a.out.display()))?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!(
            "wrote {} settled grasp(s) to {}",
            out_actions.len(),
            a.out.display()
        );
    }
    if !failures.is_empty() {
        let list: Vec<String> = failures
            .iter()
            .map(|(i, e)| format!("grasps[{i}]: {e}"))
            .collect();
        bail!(
            "{} grasp(s) could not be settled and were left out of {}:\n  {}",
            failures.len(),
            a.out.display(),
            list.join("\n  ")
        );
    }
    Ok(())
}

fn demo_grasp(a: DemoGraspArgs) -> Result<()> {
    let sim = Simulator::try_new(&demo_cylinder(), &SimConfig::default())
        .context("building the demo-cylinder scenes")?;
    let g = design_cylinder_grasp(&sim).context("closing the hand onto the cylinder")?;
    let entry = if a.open {
        let open = GraspAction {
            joints_rad: [0.0; odg_core::NUM_FINGER_JOINTS],
            ..g.grasp
        };
        GraspEntry {
            action: open.to_vec(),
            ..Default::default()
        }
    } else {
        GraspEntry {
            action: g.grasp.to_vec(),
            pregrasp: None,
            squeeze: g.squeeze.map(|s| s.to_vec()),
            ..Default::default()
        }
    };
    let file = GraspFile {
        format: Some(GraspFile::FORMAT.into()),
        object: Some(DEMO_CYLINDER_ID.into()),
        frame: Some("object".into()),
        hand: None,
        object_scale: None,
        world_from_object_xyz_wxyz: None,
        generation: None,
        grasps: vec![entry],
    };
    file.write(&a.out)
        .with_context(|| format!("writing {}", a.out.display()))?;
    println!(
        "wrote the {} cylinder grasp to {} (object `{DEMO_CYLINDER_ID}`)",
        if a.open { "open-hand" } else { "closed" },
        a.out.display()
    );
    Ok(())
}

fn bench(a: BenchArgs) -> Result<()> {
    if a.grasps == 0 {
        bail!("--grasps must be at least 1");
    }
    let config = SimConfig::default();
    let t = Instant::now();
    let sim = Simulator::try_new(&demo_cylinder(), &config)
        .context("building the demo-cylinder scenes")?;
    let build_s = t.elapsed().as_secs_f64();
    let closed = design_cylinder_grasp(&sim).context("closing the hand onto the cylinder")?;
    let open = ParsedGrasp {
        grasp: GraspAction {
            joints_rad: [0.0; odg_core::NUM_FINGER_JOINTS],
            ..closed.grasp
        },
        pregrasp: None,
        squeeze: None,
    };
    let grasps: Vec<ParsedGrasp> = (0..a.grasps)
        .map(|i| if i % 2 == 0 { closed } else { open })
        .collect();
    println!(
        "sim bench: Shadow Hand + demo-cylinder, {} grasps per protocol (closed / open alternating), {} threads; scene build {:.3} s",
        a.grasps, a.threads, build_s
    );
    for protocol in [Protocol::Paper, Protocol::SixDir] {
        let cpu_before = process_cpu_s();
        let t = Instant::now();
        let results =
            odg_sim::run_on_threads(Some(a.threads), || sim.evaluate_batch(&grasps, protocol))?;
        let s = t.elapsed().as_secs_f64();
        let cpu = match (cpu_before, process_cpu_s()) {
            (Some(a), Some(b)) if b > a => format!(
                ", {:.2} rollouts per CPU-second ({:.2} CPU-s used)",
                grasps.len() as f64 / (b - a),
                b - a
            ),
            _ => String::new(),
        };
        let summary = BatchSummary::from_results(&results, protocol);
        let rate = summary
            .paper_success_rate
            .or(summary.six_dir_success_rate)
            .unwrap_or(0.0);
        println!(
            "{:<8} {:>8.2} rollouts/s ({} rollouts in {:.2} s; success {:.0}%{cpu})",
            match protocol {
                Protocol::Paper => "paper",
                _ => "six-dir",
            },
            a.grasps as f64 / s,
            a.grasps,
            s,
            100.0 * rate
        );
    }
    Ok(())
}

/// CPU time (user + system) of this process so far, seconds; `None` off Linux. Lets the
/// benchmark report a figure that does not depend on how busy the shared cores are.
fn process_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = stat.rsplit_once(')')?.1;
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let utime: f64 = fields.get(11)?.parse().ok()?;
    let stime: f64 = fields.get(12)?.parse().ok()?;
    // Linux reports clock ticks; USER_HZ is 100 on every mainstream configuration.
    Some((utime + stime) / 100.0)
}
