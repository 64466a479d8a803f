//! `opendexgrasp peer`: DexGraspBench interoperability — run its six-direction protocol on its
//! own grasps and compare with its verdicts, and convert its grasp records.

use anyhow::{Context, bail};
use clap::Subcommand;
use odg_core::grasp_file::GraspFile;
use odg_dexgraspbench::npy::GraspNpy;
use odg_dexgraspbench::record::{read_jsonl, write_jsonl};
use odg_dexgraspbench::{
    ApproachMode, GraspRecord, JsonlRecord, PeerData, ProtocolConfig, QposMapping, RunOptions,
    SettledStop, compare_with_peer, grasp_file_to_records, records_to_grasp_files,
};
use std::path::{Path, PathBuf};

/// Flags of `peer`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    command: PeerCommand,
}

#[derive(Subcommand, Debug)]
enum PeerCommand {
    /// Re-evaluate a DexGraspBench data folder's grasps with its protocol (real MuJoCo) and
    /// print the agreement with its recorded verdicts.
    Eval(EvalArgs),
    /// Convert DexGraspBench grasp records (a `grasps.jsonl`, one `.npy`, or a folder searched
    /// for `.npy` files, as BODex and DexGraspNet write them) into this project's grasp files:
    /// one file per object, scale and pose, with pregrasp, grasp and squeeze as 31-D actions.
    Import(ImportArgs),
    /// Convert grasp files written by `peer import` (or any grasp file naming its `hand`,
    /// `object` folder and `object_scale`) back to DexGraspBench records: a `.jsonl`, or a
    /// folder of `.npy` dicts.
    Export(ExportArgs),
}

#[derive(clap::Args, Debug)]
struct ImportArgs {
    /// A `.jsonl` of records (as in ../shared/peer/dexgraspbench-example), a `.npy` grasp dict,
    /// or a folder searched recursively for `.npy` files.
    #[arg(long)]
    from: PathBuf,
    /// Folder holding the object folders the records name (default: `objects/` beside a
    /// `.jsonl`; for `.npy` the stored `obj_path` is used as it is).
    #[arg(long)]
    objects: Option<PathBuf>,
    /// The hand's MJCF (the Menagerie Shadow Hand DexGraspBench uses; default:
    /// `hand/right_hand.xml` beside a `.jsonl`).
    #[arg(long)]
    hand: Option<PathBuf>,
    /// Output folder for the grasp files.
    #[arg(long)]
    out: PathBuf,
}

#[derive(clap::Args, Debug)]
struct ExportArgs {
    /// Grasp files to convert.
    #[arg(long = "grasps", required = true, num_args = 1..)]
    grasps: Vec<PathBuf>,
    /// `FILE.jsonl` for one JSONL file, or a folder for one `.npy` per grasp.
    #[arg(long)]
    out: PathBuf,
    /// The hand's MJCF (default: the `hand` the files name).
    #[arg(long)]
    hand: Option<PathBuf>,
}

#[derive(clap::Args, Debug)]
struct EvalArgs {
    /// Folder with `grasps.jsonl`, `objects/` and `hand/right_hand.xml`
    /// (e.g. ../shared/peer/dexgraspbench-example).
    #[arg(long)]
    data: PathBuf,
    /// Evaluate only this many grasps, spread evenly over the file.
    #[arg(long)]
    limit: Option<usize>,
    /// Print the report as JSON (with every grasp's verdicts) instead of tables.
    #[arg(long)]
    json: bool,
    /// Redo the approach for each direction, literally as DexGraspBench (slower; same numbers).
    #[arg(long)]
    per_direction: bool,
    /// Stop a direction early once the object is at rest under the force (moved < 0.2 mm and
    /// turned < 0.1° since the previous check, and could not reach a threshold creeping at that
    /// rate). Not in DexGraspBench: fewer steps on held grasps, `delta_pos` read earlier; its
    /// measured agreement and speed are in docs/BENCHMARKS.md (odg-dexgraspbench).
    #[arg(long)]
    settled_stop: bool,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Protocol settings as a JSON file (fields of ProtocolConfig; unknown fields are errors).
    #[arg(long)]
    config: Option<PathBuf>,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    match args.command {
        PeerCommand::Eval(a) => eval(a),
        PeerCommand::Import(a) => import(a),
        PeerCommand::Export(a) => export(a),
    }
}

fn menagerie_mapping(hand: &Path) -> anyhow::Result<QposMapping> {
    let model = odg_hand::HandModel::try_load_menagerie_shadow(hand)
        .with_context(|| format!("loading the hand {}", hand.display()))?;
    QposMapping::try_from_hand(&model, "rh_")
        .with_context(|| format!("mapping the joints of {}", hand.display()))
}

fn npy_files_below(dir: &Path, out: &mut Vec<PathBuf>) -> anyhow::Result<()> {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("listing {}", dir.display()))?
        .map(|e| e.map(|e| e.path()))
        .collect::<Result<_, _>>()
        .with_context(|| format!("listing {}", dir.display()))?;
    entries.sort();
    for p in entries {
        if p.is_dir() {
            npy_files_below(&p, out)?;
        } else if p.extension().is_some_and(|x| x == "npy") {
            out.push(p);
        }
    }
    Ok(())
}

fn import(a: ImportArgs) -> anyhow::Result<()> {
    let is_jsonl = a.from.extension().is_some_and(|x| x == "jsonl");
    let beside = a.from.parent().unwrap_or(Path::new("."));
    let records: Vec<GraspRecord> = if is_jsonl {
        let objects = a.objects.clone().unwrap_or_else(|| beside.join("objects"));
        read_jsonl(&a.from)?
            .iter()
            .map(|r| r.try_to_record(&objects))
            .collect::<Result<_, _>>()
            .with_context(|| format!("reading the records of {}", a.from.display()))?
    } else {
        let mut files = Vec::new();
        if a.from.is_dir() {
            npy_files_below(&a.from, &mut files)?;
        } else if a.from.extension().is_some_and(|x| x == "npy") {
            files.push(a.from.clone());
        } else {
            bail!(
                "--from {}: expected a .jsonl file, a .npy file or a folder of .npy files",
                a.from.display()
            );
        }
        if files.is_empty() {
            bail!("--from {}: no .npy files below it", a.from.display());
        }
        files
            .iter()
            .map(|p| {
                GraspNpy::try_read(p)?.try_to_record(&p.display().to_string(), a.objects.as_deref())
            })
            .collect::<Result<_, _>>()
            .with_context(|| format!("reading the .npy records below {}", a.from.display()))?
    };
    let hand = match &a.hand {
        Some(h) => h.clone(),
        None if is_jsonl => beside.join("hand/right_hand.xml"),
        None => bail!("--hand MJCF is required for .npy input (the Menagerie right_hand.xml)"),
    };
    let hand = hand
        .canonicalize()
        .with_context(|| format!("--hand {}: no such file", hand.display()))?;
    let mapping = menagerie_mapping(&hand)?;
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let groups = records_to_grasp_files(&records, &mapping, &hand);
    for g in &groups {
        let path = a.out.join(format!("{}.json", g.file_stem));
        g.file
            .write(&path)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    println!(
        "imported {} grasps into {} grasp files in {} (hand {})",
        records.len(),
        groups.len(),
        a.out.display(),
        hand.display()
    );
    Ok(())
}

fn export(a: ExportArgs) -> anyhow::Result<()> {
    let mut records = Vec::new();
    for path in &a.grasps {
        let (file, parsed) =
            GraspFile::read(path).with_context(|| format!("reading {}", path.display()))?;
        let hand = match (&a.hand, &file.hand) {
            (Some(h), _) => h.clone(),
            (None, Some(h)) => PathBuf::from(h),
            (None, None) => bail!(
                "{}: the file names no `hand`; pass --hand (the Menagerie right_hand.xml)",
                path.display()
            ),
        };
        let mapping = menagerie_mapping(&hand)?;
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "grasps".into());
        records.extend(
            grasp_file_to_records(&file, &parsed, &mapping, &stem)
                .with_context(|| format!("converting {}", path.display()))?,
        );
    }
    if a.out.extension().is_some_and(|x| x == "jsonl") {
        let lines: Vec<JsonlRecord> = records
            .iter()
            .map(|r| JsonlRecord::from_record(r, None))
            .collect();
        write_jsonl(&a.out, &lines).with_context(|| format!("writing {}", a.out.display()))?;
    } else {
        std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
        for r in &records {
            let path = a.out.join(format!("{}.npy", r.id.replace('/', "__")));
            GraspNpy::from_record(r, &r.obj_path.display().to_string())
                .write(&path)
                .with_context(|| format!("writing {}", path.display()))?;
        }
    }
    println!("exported {} grasps to {}", records.len(), a.out.display());
    Ok(())
}

fn eval(a: EvalArgs) -> anyhow::Result<()> {
    let mut cfg = match &a.config {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("reading the protocol config {}", p.display()))?;
            serde_json::from_str::<ProtocolConfig>(&text)
                .with_context(|| format!("parsing the protocol config {}", p.display()))?
        }
        None => ProtocolConfig::default(),
    };
    if a.per_direction {
        cfg.approach = ApproachMode::PerDirection;
    }
    if a.settled_stop {
        cfg.settled_stop = Some(SettledStop::default());
    }
    if a.limit == Some(0) {
        bail!("--limit 0: expected at least 1 grasp");
    }
    if a.threads == Some(0) {
        bail!("--threads 0: expected at least 1 thread");
    }
    let data = PeerData::try_load(&a.data)
        .with_context(|| format!("loading the peer data folder {}", a.data.display()))?;
    let indices = data.spread_sample(a.limit.unwrap_or(usize::MAX));
    let run = RunOptions {
        threads: a.threads,
        progress: !a.json,
    };
    let report = compare_with_peer(&data, &indices, &cfg, run)
        .with_context(|| format!("evaluating the grasps of {}", a.data.display()))?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    let c = &report.confusion;
    println!(
        "DexGraspBench protocol on {} grasps of {} (approach: {:?}, directions tried {}{})",
        report.grasps,
        a.data.display(),
        cfg.approach,
        cfg.direction_order
            .map(|d| odg_dexgraspbench::protocol::DIRECTION_NAMES[d.index()])
            .join(" "),
        if cfg.settled_stop.is_some() {
            ", settled-object early stop"
        } else {
            ""
        }
    );
    println!();
    println!("                 peer success  peer failure");
    println!(
        "ours success     {:>12}  {:>12}",
        c.both_success, c.ours_success_peer_failure
    );
    println!(
        "ours failure     {:>12}  {:>12}",
        c.ours_failure_peer_success, c.both_failure
    );
    println!();
    println!(
        "agreement        {:.2}% ({} of {})",
        100.0 * report.agreement,
        c.both_success + c.both_failure,
        c.total()
    );
    println!("success (ours)   {:.2}%", 100.0 * report.ours_success_rate);
    println!("success (peer)   {:.2}%", 100.0 * report.peer_success_rate);
    match (
        report.mean_abs_delta_pos_diff_m,
        report.mean_abs_delta_angle_diff_deg,
    ) {
        (Some(dp), Some(da)) => println!(
            "mean |Δ delta_pos| {:.4} mm, mean |Δ delta_angle| {:.3}° (grasps both call successful)",
            dp * 1e3,
            da
        ),
        _ => println!("mean |Δ delta_pos|: no grasp both call successful"),
    }
    println!(
        "throughput       {:.2} grasps/s ({:.1} s wall, {} threads)",
        report.grasps_per_s, report.wall_s, report.threads
    );
    if report.simulation_errors > 0 {
        println!(
            "MuJoCo errors    {} grasp(s), counted as our failures:",
            report.simulation_errors
        );
        for d in report.details.iter().filter(|d| d.ours.error.is_some()) {
            println!(
                "  {}: {}",
                d.id,
                d.ours.error.as_deref().unwrap_or_default()
            );
        }
    }
    println!();
    println!(
        "{:<52} {:>6} {:>8} {:>8} {:>7}",
        "object", "grasps", "ours %", "peer %", "agree %"
    );
    for (name, r) in &report.per_object {
        let pct = |k: usize| 100.0 * k as f64 / r.grasps.max(1) as f64;
        println!(
            "{:<52} {:>6} {:>8.2} {:>8.2} {:>7.2}",
            name,
            r.grasps,
            pct(r.ours_success),
            pct(r.peer_success),
            pct(r.agree)
        );
    }
    let disagreements: Vec<_> = report
        .details
        .iter()
        .filter(|d| d.ours.success != d.peer.success)
        .collect();
    if !disagreements.is_empty() {
        println!();
        println!("disagreements (ours Δpos mm / Δangle° vs peer's):");
        for d in disagreements {
            println!(
                "  {:<62} ours {:<7} {:>8.2} / {:>7.2}   peer {:<7} {:>8.2} / {:>7.2}",
                d.id,
                if d.ours.success { "success" } else { "failure" },
                d.ours.delta_pos_m * 1e3,
                d.ours.delta_angle_deg,
                if d.peer.success { "success" } else { "failure" },
                d.peer.delta_pos_m * 1e3,
                d.peer.delta_angle_deg
            );
        }
    }
    Ok(())
}
