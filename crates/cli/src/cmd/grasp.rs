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
    /// Refine each sample with a short run of the synthesis energies (force closure, contact
    /// distance, penetration, self-penetration, joint limits) plus a pull of the contacts onto
    /// the predicted affordance region (docs/MODEL.md, Refinement).
    #[arg(long)]
    refine: bool,
    /// With --refine: its settings as JSON (`RefineConfig`: optimizer schedule, task_weight,
    /// task_radius_m, affordance_threshold, min_task_points; unknown keys rejected).
    #[arg(long, value_name = "FILE")]
    refine_config: Option<PathBuf>,
    /// Check each grasp as synthesis checks its own (energies, penetration depth, the paper's
    /// and the six-direction MuJoCo protocols) and return only those that pass, best first,
    /// each with its verdicts.
    #[arg(long)]
    validate: bool,
    /// With --validate: draw this many candidates and return the best `-n` that pass
    /// (default: `-n`). Fewer may pass: those are returned, and the output says so.
    #[arg(long)]
    candidates: Option<usize>,
    /// With --validate: check every candidate. By default the checks run on eight
    /// candidates at a time, retrieved ones first (they pass several times as often as the
    /// model's: docs/MODEL.md), and stop once `-n` have passed; the best are then chosen
    /// among those checked.
    #[arg(long)]
    validate_all: bool,
    /// Also take this many candidates from the synthesised grasps of the nearest training
    /// objects in --data (the retrieval baseline, docs/BASELINES.md): copied unchanged onto a
    /// pool object; aligned onto a mesh file's shape first (principal axes + ICP, rigid), so a
    /// mesh in any pose gets them in its own frame. Each returned grasp's `source` says
    /// `retrieval:<training object>`. Refined and validated with the model's candidates when
    /// --refine / --validate are given.
    #[arg(long, value_name = "K", default_value_t = 0)]
    retrieval: usize,
    /// With --retrieval: a sealed OpenDex-Scale folder (default data/opendex-scale).
    #[arg(long, value_name = "DIR")]
    data: Option<PathBuf>,
    /// With --retrieval on a mesh file: retrieve from this category's training objects
    /// ("frying pan", "frying-pan" and "frying_pan" are one name); default every category.
    #[arg(long)]
    category: Option<String>,
}

/// Runs `grasp`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let request_start = Instant::now();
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
    if a.refine_config.is_some() && !a.refine {
        bail!("--refine-config needs --refine");
    }
    let drawn = match a.candidates {
        Some(c) if !a.validate => {
            bail!("--candidates {c} needs --validate: candidates are ranked by the checks")
        }
        Some(c) if c < a.num => bail!("--candidates {c} is fewer than -n {}", a.num),
        Some(c) => c,
        None => a.num,
    };
    if a.validate_all && !a.validate {
        bail!("--validate-all needs --validate");
    }
    if (a.data.is_some() || a.category.is_some()) && a.retrieval == 0 {
        bail!("--data and --category choose retrieval candidates: they need --retrieval K");
    }
    if a.category.is_some() && !as_path.is_file() {
        bail!(
            "--category is for a mesh file; the pool object {} has its own category",
            a.object
        );
    }
    let category = a
        .category
        .as_deref()
        .map(|c| {
            odg_objects::ObjectPool::builtin()
                .category(c)
                .map(|info| info.name.clone())
                .map_err(|e| anyhow::anyhow!("--category: {e}"))
        })
        .transpose()?;
    // The instruction's parts on this object's category (a pool object's own, or --category):
    // retrieval prefers training grasps on them, and ranking prefers passes that touch them.
    let pool = odg_objects::ObjectPool::builtin();
    // A mesh file with a parts sidecar (`objects import --out-dir`) brings its own part table.
    let sidecar = if as_path.is_file() {
        odg_objects::export::read_sidecar(&as_path, object.mesh.faces.len())?
    } else {
        None
    };
    let category = category.or_else(|| {
        let c = sidecar.as_ref()?;
        pool.category(&c.category)
            .ok()
            .map(|info| info.name.clone())
    });
    let object_category = match &category {
        Some(c) => Some(c.clone()),
        None if !as_path.is_file() => Some(pool.info(&object.id)?.category.clone()),
        None => sidecar.as_ref().map(|s| s.category.clone()),
    };
    let resolver =
        if object_category.is_some() || a.retrieval > 0 {
            Some(odg_infer::instruction::PartResolver::load().context(
                "loading MiniLM to match the instruction to parts (run bash scripts/setup)",
            )?)
        } else {
            None
        };
    let instructed = match (&resolver, &object_category, &sidecar) {
        // The object's own table (an imported labelled mesh); functional when a part is
        // gripped for use.
        (Some(r), Some(c), Some(side)) => Some(
            r.resolve_parts(
                &a.instruction,
                c,
                pool.category(c).map(|info| info.functionality).unwrap_or(
                    if side
                        .parts
                        .iter()
                        .any(|p| p.role == odg_objects::PartRole::Use)
                    {
                        odg_objects::Functionality::Functional
                    } else {
                        odg_objects::Functionality::NonFunctional
                    },
                ),
                &side.parts,
            ),
        ),
        (Some(r), Some(c), None) => Some(r.resolve(&a.instruction, pool.category(c)?)),
        _ => None,
    }
    .transpose()
    .context("matching the instruction to the object's parts")?;
    if let Some(p) = &instructed {
        println!(
            "instruction's parts on a {}: hold {}; keep off {}",
            p.category.replace('_', " "),
            if p.target.is_empty() {
                "any part".to_string()
            } else {
                p.target.join(", ")
            },
            if p.avoid.is_empty() {
                "nothing".to_string()
            } else {
                p.avoid.join(", ")
            }
        );
    }
    let setup_seconds = request_start.elapsed().as_secs_f64();
    let started = Instant::now();
    let generated = generator
        .generate(&object, &views, &a.instruction, drawn, a.seed)
        .context("generating grasps")?;
    let model_seconds = started.elapsed().as_secs_f64();
    let hand = odg_hand::HandModel::try_shadow_default()
        .context("loading the Shadow Hand (run bash scripts/setup)")?;
    let mut samples: Vec<odg_core::GraspAction> = generated
        .actions
        .iter()
        .map(|g| {
            if a.squeeze {
                odg_infer::squeeze(g, hand.joint_limits_rad())
            } else {
                *g
            }
        })
        .collect();
    // Where each candidate comes from, in the order of `samples`.
    let mut sources: Vec<String> = vec!["model".to_string(); samples.len()];
    let mut retrieval_seconds = None;
    if a.retrieval > 0 {
        let t = Instant::now();
        let data = a
            .data
            .clone()
            .unwrap_or_else(|| odg_core::paths::repo_root().join("data/opendex-scale"));
        let mut retrieval = odg_baselines::retrieval::RetrievalSource::try_new(&data, false)
            .with_context(|| format!("--data {}", data.display()))?;
        // Each training object's grasps on the instruction's parts (of its own category) first.
        let prefer = |training_category: &str| {
            let info = pool.category(training_category).ok()?;
            resolver.as_ref()?.resolve(&a.instruction, info).ok()
        };
        let retrieved = if as_path.is_file() {
            let cloud = odg_baselines::retrieval::mesh_cloud(&object.mesh)
                .map_err(|e| anyhow::anyhow!("sampling the mesh for retrieval: {e}"))?;
            retrieval.retrieve_for_cloud(
                &cloud,
                category.as_deref(),
                a.retrieval,
                a.seed,
                Some(&prefer),
            )
        } else {
            retrieval.retrieve_for_pool_object(&object.id, a.retrieval, a.seed, Some(&prefer))
        }
        .map_err(|e| anyhow::anyhow!("retrieving grasps from {}: {e}", data.display()))?;
        for r in retrieved {
            samples.push(r.grasp.grasp);
            sources.push(format!("retrieval:{}", r.object_id));
        }
        retrieval_seconds = Some(t.elapsed().as_secs_f64());
    }
    let prepare_start = Instant::now();
    let checker = if a.refine || a.validate {
        Some(
            odg_infer::refine::GraspChecker::new(
                &object,
                &object.face_parts,
                &object.part_names,
                odg_infer::refine::validation_config(),
            )
            .context("preparing the object for refinement and validation")?,
        )
    } else {
        None
    };
    let prepare_seconds = checker
        .as_ref()
        .map(|_| prepare_start.elapsed().as_secs_f64());
    let mut refine_seconds = None;
    if let Some(checker) = checker.as_ref().filter(|_| a.refine) {
        let t = Instant::now();
        let config = read_refine_config(a.refine_config.as_deref())?;
        let task = odg_infer::refine::task_region(&object.points, &generated.affordance, &config);
        samples = checker
            .refine(&samples, &task, &config, a.seed)
            .context("refining the samples")?;
        refine_seconds = Some(t.elapsed().as_secs_f64());
    }
    if a.refine {
        for s in sources.iter_mut() {
            s.push_str("+refine");
        }
    }
    let mut validation = None;
    // (grasp, pregrasp, squeeze, check) in the order they are written.
    let mut chosen: Vec<Chosen> = samples
        .iter()
        .zip(&sources)
        .take(a.num)
        .map(|(g, source)| Chosen {
            action: *g,
            pregrasp: None,
            squeeze: None,
            check: None,
            source: source.clone(),
        })
        .collect();
    // Per source ("model", "retrieval"): candidates validated and passed.
    let mut passed_by_source: std::collections::BTreeMap<String, (usize, usize)> =
        Default::default();
    if let Some(checker) = checker.as_ref().filter(|_| a.validate) {
        let t = Instant::now();
        let order = validation_order(&sources);
        let wanted = if a.validate_all { usize::MAX } else { a.num };
        let results = checker
            .validate_until(&samples, &order, wanted, VALIDATION_CHUNK)
            .context("validating the grasps")?;
        if results.len() != samples.len() {
            bail!(
                "validation returned {} checks for {} candidates (expected one each, in order)",
                results.len(),
                samples.len()
            );
        }
        // The candidates checked, with their sources, in the order they were drawn.
        let (checked, sources): (Vec<odg_infer::refine::Checked>, Vec<String>) = results
            .into_iter()
            .zip(&sources)
            .filter_map(|(c, source)| c.map(|c| (c, source.clone())))
            .unzip();
        let seconds = t.elapsed().as_secs_f64();
        for (c, source) in checked.iter().zip(&sources) {
            // "model" or "retrieval", whatever the object and refinement.
            let key = odg_eval::report::source_kind(source).to_string();
            let entry = passed_by_source.entry(key).or_insert((0usize, 0usize));
            entry.0 += 1;
            entry.1 += usize::from(c.verdict == odg_synth::pipeline::Verdict::Kept);
        }
        let mut failed = std::collections::BTreeMap::new();
        for c in &checked {
            if c.verdict != odg_synth::pipeline::Verdict::Kept {
                *failed.entry(c.verdict.as_str().to_string()).or_insert(0) += 1;
            }
        }
        // Best first: on the instruction's parts (where this object has part labels), then the
        // smallest displacement under gravity, then the shallowest (odg_infer::rank).
        let labelled = instructed
            .as_ref()
            .filter(|_| !object.part_names.is_empty());
        let passed: Vec<(&odg_infer::refine::Checked, &String)> =
            odg_infer::rank::rank_checked(&checked, labelled)
                .into_iter()
                .map(|i| (&checked[i], &sources[i]))
                .filter(|(c, _)| c.verdict == odg_synth::pipeline::Verdict::Kept)
                .collect();
        if let Some(parts) = labelled {
            let on_target = passed
                .iter()
                .filter(|(c, _)| {
                    odg_infer::rank::tier_of(c, parts)
                        == odg_infer::instruction::ContactTier::Aligned
                })
                .count();
            println!(
                "{on_target} of {} passing grasps hold the instruction's parts",
                passed.len()
            );
        }
        let num_passed = passed.len();
        chosen = passed
            .into_iter()
            .take(a.num)
            .map(|(c, source)| Chosen::from_checked(c, source))
            .collect();
        validation = Some((checked.len(), num_passed, seconds, failed));
    }
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let mut grasps = Vec::new();
    for (i, c) in chosen.iter().enumerate() {
        let g = c.action;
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
        let in_frame = |g: &odg_core::GraspAction| -> anyhow::Result<Vec<f64>> {
            Ok(match &base_from_object {
                Some(t) => odg_infer::to_frame(g, t)?,
                None => *g,
            }
            .to_vec())
        };
        grasps.push(GraspEntry {
            action: in_frame(&g)?,
            pregrasp: c.pregrasp.as_ref().map(in_frame).transpose()?,
            squeeze: c.squeeze.as_ref().map(in_frame).transpose()?,
            qpos: Some(qpos),
            png,
            source: Some(c.source.clone()),
            check: c.check.clone(),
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
            refined: a.refine,
            refine_seconds,
            candidates_tried: validation.as_ref().map(|v| v.0),
            candidates_passed: validation.as_ref().map(|v| v.1),
            validate_seconds: validation.as_ref().map(|v| v.2),
            failed_checks: validation.as_ref().map(|v| v.3.clone()).unwrap_or_default(),
            target_parts: instructed.as_ref().map(|p| p.target.clone()),
            avoid_parts: instructed.as_ref().map(|p| p.avoid.clone()),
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
    if let Some(s) = retrieval_seconds {
        println!(
            "retrieved {} candidates from the nearest training objects in {s:.2} s",
            a.retrieval
        );
    }
    if let Some(s) = refine_seconds {
        println!("refined {} samples in {s:.2} s", samples.len());
    }
    if passed_by_source.len() > 1 {
        let parts: Vec<String> = passed_by_source
            .iter()
            .map(|(k, (tried, passed))| format!("{k} {passed} of {tried}"))
            .collect();
        println!("passed by source: {}", parts.join(", "));
    }
    if let Some(p) = prepare_seconds {
        // Where a checked request spends its time (docs/MODEL.md, the ≤ 5 s target).
        println!(
            "request: {:.2} s in all; before the model {setup_seconds:.2} s (checkpoint, object, views, instruction), object prepared for the checks in {p:.2} s",
            request_start.elapsed().as_secs_f64()
        );
    }
    let drawn_total = samples.len();
    if let Some((tried, passed, seconds, failed)) = &validation {
        let reasons: Vec<String> = failed.iter().map(|(k, v)| format!("{k} {v}")).collect();
        println!(
            "validated {tried} candidates{} in {seconds:.2} s: {passed} passed both MuJoCo protocols{}",
            if *tried < drawn_total {
                format!(
                    " of {drawn_total} (stopped once {} passed; --validate-all checks every one)",
                    a.num
                )
            } else {
                String::new()
            },
            if reasons.is_empty() {
                String::new()
            } else {
                format!("; failed: {}", reasons.join(", "))
            }
        );
        if *passed < a.num {
            println!(
                "only {passed} of the {} grasps asked for passed; the file holds those {passed} (no failed grasp is returned). More candidates (--candidates) or --refine may find more.",
                a.num
            );
        }
    }
    Ok(())
}

/// Candidates checked at a time by a staged `--validate` (a multiple of the cores, so that
/// each chunk keeps them busy; small, so that it stops soon after `-n` have passed).
const VALIDATION_CHUNK: usize = 8;

/// The order `--validate` checks candidates in: retrieved ones first, then the model's, each
/// in the order drawn (retrieved training grasps passed seven times as often as the model's
/// samples: 142 against 19 of 544, docs/MODEL.md).
fn validation_order(sources: &[String]) -> Vec<usize> {
    let retrieved = |i: &usize| odg_eval::report::source_kind(&sources[*i]) == "retrieval";
    let (mut first, rest): (Vec<usize>, Vec<usize>) = (0..sources.len()).partition(retrieved);
    first.extend(rest);
    first
}

/// The refinement settings of `--refine-config` (default: the documented defaults).
pub fn read_refine_config(
    path: Option<&std::path::Path>,
) -> anyhow::Result<odg_infer::refine::RefineConfig> {
    let Some(path) = path else {
        return Ok(odg_infer::refine::RefineConfig::default());
    };
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading --refine-config {}", path.display()))?;
    let config: odg_infer::refine::RefineConfig = serde_json::from_str(&text).with_context(|| {
        format!(
            "--refine-config {} is not a refinement config (keys: optimizer, task_weight, task_radius_m, affordance_threshold, min_task_points)",
            path.display()
        )
    })?;
    config
        .optimizer
        .try_validate()
        .with_context(|| format!("--refine-config {}: optimizer", path.display()))?;
    if !(config.task_weight.is_finite() && config.task_weight >= 0.0)
        || !(config.task_radius_m.is_finite() && config.task_radius_m >= 0.0)
    {
        bail!(
            "--refine-config {}: task_weight and task_radius_m must be non-negative numbers",
            path.display()
        );
    }
    Ok(config)
}

/// A grasp to write, with what validation found (None without --validate).
struct Chosen {
    action: odg_core::GraspAction,
    pregrasp: Option<odg_core::GraspAction>,
    squeeze: Option<odg_core::GraspAction>,
    check: Option<odg_core::grasp_file::GraspCheck>,
    /// `model`, `retrieval:<object>`, with `+refine` when refined.
    source: String,
}

impl Chosen {
    fn from_checked(c: &odg_infer::refine::Checked, source: &str) -> Chosen {
        let mut parts: Vec<String> = Vec::new();
        let mut by_share: Vec<&(String, String, f64)> = c.contacts.iter().collect();
        by_share.sort_by(|x, y| y.2.total_cmp(&x.2));
        for (_, part, _) in by_share {
            if !parts.contains(part) {
                parts.push(part.clone());
            }
        }
        Chosen {
            action: c.action,
            pregrasp: c.pregrasp,
            squeeze: c.squeeze,
            check: Some(odg_core::grasp_file::GraspCheck {
                verdict: c.verdict.as_str().into(),
                paper_success: c.paper_success,
                paper_displacement_m: c.paper_displacement_m,
                six_direction_success: c.six_direction_success,
                penetration_depth_m: c.penetration_depth_m,
                force_closure: c.force_closure,
                contact_distance_m: c.contact_distance_m,
                contact_parts: parts,
            }),
            source: source.to_string(),
        }
    }
}
