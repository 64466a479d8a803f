//! `opendexgrasp eval`: the paper's metrics on the test samples, resumable; `eval report`:
//! the paper-style tables from result folders.

use std::path::PathBuf;

use super::vlm_args::VlmArgs;

use anyhow::{Context, Result, bail};
use clap::Subcommand;
use odg_core::grasp_file::ParsedGrasp;
use odg_eval::run::{GraspJudge, GraspSource, RunSettings, run_eval_judged};
use odg_eval::samples::Sample;
use odg_eval::samples::{SplitSel, build_samples, default_instructions, read_instructions};

/// Flags of `eval`.
#[derive(clap::Args, Debug)]
#[command(
    args_conflicts_with_subcommands = true,
    long_about = "Evaluate a method (--method ours: the OpenDexGrasp checkpoint; affopt: the \
        Affordance + Optimization baseline over that checkpoint's predicted affordance; dgn2: a \
        DexGraspNet 2.0* checkpoint) on the test samples (3 test instances per test category, \
        each with its category's instructions, or those of --instructions): per sample, --trials \
        grasps; SIV (cm³, 1 mm voxels), penetration depth (cm), SR / SD under the paper's MuJoCo \
        protocol, SR under the six-direction protocol, style diversity, functional alignment \
        (share of grasps with >= 70% of contacts on the target part and none on an avoid part: \
        an objective stand-in for the paper's GPT-5 and human scores), seconds per grasp.\n\
        One JSON line per sample goes to DIR/results.jsonl as it completes; rerunning the same \
        command resumes. `eval report DIR...` writes the tables. --vlm-judge (off by default) \
        also asks a VLM (OpenAI-compatible chat API) for a 0-10 score of every grasp from its \
        renders and the instruction."
)]
pub struct Args {
    #[command(subcommand)]
    command: Option<EvalCommand>,
    #[command(flatten)]
    run: RunArgs,
}

#[derive(Subcommand, Debug)]
enum EvalCommand {
    /// Markdown and LaTeX tables (functional / non-functional × seen / unseen) from result folders.
    Report(ReportArgs),
}

#[derive(clap::Args, Debug)]
struct RunArgs {
    /// Which method makes the grasps: ours (the OpenDexGrasp checkpoint), affopt (Affordance +
    /// Optimization: Adam on the 28-D hand configuration against the checkpoint's predicted
    /// affordance), dgn2 (DexGraspNet 2.0*, a checkpoint of `opendexgrasp baseline train`),
    /// retrieval (the synthesised grasps of the 5 nearest training objects by Chamfer distance,
    /// unchanged; --data) or retrieval-scaled (the same, translations scaled by the size ratio).
    #[arg(long, default_value = "ours")]
    method: String,
    /// Checkpoint folder: for ours and affopt an OpenDexGrasp checkpoint (model.json +
    /// model.safetensors; default models/default), for dgn2 a DexGraspNet 2.0* checkpoint
    /// (default models/dgn2).
    #[arg(long)]
    model: Option<PathBuf>,
    /// retrieval only: the synthesis folder whose training objects' grasps are retrieved
    /// (default data/opendex-scale).
    #[arg(long)]
    data: Option<PathBuf>,
    /// affopt only: Adam steps per grasp at most (default 300, the paper's).
    #[arg(long)]
    affopt_steps: Option<usize>,
    /// func-seen, func-unseen, nonfunc-seen, nonfunc-unseen, all (the paper's 81 test categories,
    /// 3 instances each), or reserve (the paper's real-robot objects, which no model trains on).
    #[arg(long, default_value = "all")]
    split: String,
    /// Grasps per sample (the paper: 10).
    #[arg(long, default_value_t = 10)]
    trials: usize,
    /// Output folder (run.json, results.jsonl).
    #[arg(long)]
    out: Option<PathBuf>,
    /// JSONL of external instructions: {"category", "instruction", "target_part" | "target_role": "use"}.
    #[arg(long)]
    instructions: Option<PathBuf>,
    /// Base seed of the sampler.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Keep only the samples of these categories (comma-separated names; spaces and hyphens
    /// count as underscores). An unknown name is refused naming the closest known ones.
    #[arg(long, value_delimiter = ',', value_name = "NAMES")]
    categories: Vec<String>,
    /// Evaluate only the first N samples (quick checks; after --sample-every).
    #[arg(long)]
    max_samples: Option<usize>,
    /// Keep every K-th sample of the split (samples 0, K, 2K, ...: a subset spread over the
    /// split's categories, for runs that cannot afford every sample).
    #[arg(long, value_name = "K")]
    sample_every: Option<usize>,
    /// Do not give the grasps the paper's squeezing refinement in simulation.
    #[arg(long)]
    no_squeeze: bool,
    /// ours only: refine each sample with the synthesis energies and the affordance term, as
    /// `grasp --refine` does (the row's source name says `+refine`).
    #[arg(long)]
    refine: bool,
    /// With --refine: the refinement's settings as JSON (`odg_infer::refine::RefineConfig`,
    /// unknown keys rejected; default docs/MODEL.md § Refinement), recorded in the source name.
    #[arg(long, value_name = "FILE")]
    refine_config: Option<PathBuf>,
    /// ours only: draw this many candidates per sample, check them as `grasp --validate` does
    /// and keep the --trials best; where fewer pass, the best of the failures fill the
    /// remaining trials (so the row's success counts them), never more passes than were found.
    #[arg(long, value_name = "N")]
    validate: Option<usize>,
    /// ours with --validate only: also K candidates per sample from the synthesised grasps of
    /// the nearest training objects (--data), checked with the model's, as `grasp --retrieval`
    /// does; each grasp's source is recorded and the report counts them by source.
    #[arg(long, value_name = "K")]
    retrieval: Option<usize>,
    /// Simulation settings as JSON (`SimConfig`, unknown keys rejected; docs/SIM.md), recorded
    /// in run.json. Default: the documented defaults.
    #[arg(long, value_name = "FILE")]
    sim_config: Option<PathBuf>,
    /// Also score every grasp 0–10 with a VLM judge (off by default): the grasp views (palm,
    /// back, finger) and the object views (front, side, top) with the instruction, through the
    /// OpenAI-compatible chat API; per-grasp scores in results.jsonl, means in the tables.
    #[arg(long)]
    vlm_judge: bool,
    // The judge's endpoint: the annotator's flags (`--vlm-url` is an alias of `--vlm-base-url`).
    #[command(flatten)]
    vlm: VlmArgs,
    /// Side of the six views sent to the judge, pixels.
    #[arg(long, default_value_t = odg_eval::judge::JUDGE_VIEW_PX)]
    vlm_view_px: u32,
    /// Print the samples the flags select (one JSON line each: key, object, category, group,
    /// instruction) and a count per group and instance on stderr, then stop: no model, no
    /// simulation, no --out needed.
    #[arg(long)]
    list_samples: bool,
}

/// The VLM judge of `--vlm-judge` (flags, else the annotator's environment variables).
fn make_judge(a: &RunArgs) -> Result<Option<odg_eval::judge::VlmJudge>> {
    use odg_annotate::vlm::{ENV_BASE_URL, ENV_MODEL};
    if !a.vlm_judge {
        if a.vlm.any_flag_given() {
            bail!("--vlm-url / --vlm-model need --vlm-judge (the judge is off by default)");
        }
        return Ok(None);
    }
    let Some(c) = a.vlm.config() else {
        bail!("--vlm-judge needs --vlm-url (or {ENV_BASE_URL}) and --vlm-model (or {ENV_MODEL})");
    };
    Ok(Some(
        odg_eval::judge::VlmJudge::try_new(c, a.vlm_view_px).context("--vlm-judge settings")?,
    ))
}

#[derive(clap::Args, Debug)]
struct ReportArgs {
    /// Result folders written by `opendexgrasp eval --out DIR` (one table row each).
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Where results.md, results.tex and results.json go (default: the first folder).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// The trained model through `odg-infer` (views rendered from the mesh, as `opendexgrasp
/// grasp` does); with `squeeze`, each grasp's simulation squeeze target is the paper's
/// squeezing refinement.
struct InferSource {
    generator: odg_infer::Generator,
    limits_rad: Vec<(f64, f64)>,
    squeeze: bool,
    /// `--refine` (with its settings), and `--validate N`'s candidates per sample.
    refine: bool,
    refine_config: odg_infer::refine::RefineConfig,
    refine_config_path: Option<PathBuf>,
    validate: Option<usize>,
    /// `--retrieval K`: the training grasps and how many candidates to take from them.
    retrieval: Option<(odg_baselines::retrieval::RetrievalSource, usize)>,
    /// The sources of the last `generate`'s grasps (with --retrieval).
    last_sources: Vec<String>,
    cached: Option<CachedObject>,
    /// Matches each sample's instruction to its category's parts (retrieval preference and
    /// ranking, as `grasp` does; never the sample's ground-truth target).
    resolver: odg_infer::instruction::PartResolver,
    pool: odg_objects::ObjectPool,
}

/// The current object's model input, views, and (for --refine / --validate) its checker.
struct CachedObject {
    id: String,
    input: odg_infer::ObjectInput,
    views: Vec<f32>,
    checker: Option<odg_infer::refine::GraspChecker>,
}

impl GraspSource for InferSource {
    fn name(&self) -> String {
        let mut name = self.generator.dir.display().to_string();
        if self.refine {
            name.push_str(" +refine");
            if let Some(p) = &self.refine_config_path {
                name.push_str(&format!("({})", p.display()));
            }
        }
        if let Some(n) = self.validate {
            name.push_str(&format!(" +validate({n})"));
        }
        if let Some((_, k)) = &self.retrieval {
            name.push_str(&format!(" +retrieval({k})"));
        }
        name
    }

    fn last_sources(&self) -> Option<Vec<String>> {
        self.retrieval.as_ref().map(|_| self.last_sources.clone())
    }
    fn generate(
        &mut self,
        sample: &Sample,
        n: usize,
        seed: u64,
    ) -> std::result::Result<Vec<ParsedGrasp>, String> {
        if self
            .cached
            .as_ref()
            .is_none_or(|c| c.id != sample.object_id)
        {
            let input =
                odg_infer::ObjectInput::from_pool(&sample.object_id, self.generator.num_points())
                    .map_err(|e| e.to_string())?;
            let views = odg_infer::render_views(&input, self.generator.view_size_px())
                .map_err(|e| e.to_string())?;
            let checker = if self.refine || self.validate.is_some() {
                Some(
                    odg_infer::refine::GraspChecker::new(
                        &input,
                        &input.face_parts,
                        &input.part_names,
                        odg_infer::refine::validation_config(),
                    )
                    .map_err(|e| e.to_string())?,
                )
            } else {
                None
            };
            self.cached = Some(CachedObject {
                id: sample.object_id.clone(),
                input,
                views,
                checker,
            });
        }
        let c = self.cached.as_ref().expect("filled above");
        let drawn = self.validate.unwrap_or(n).max(n);
        let generated = self
            .generator
            .generate(&c.input, &c.views, &sample.instruction, drawn, seed)
            .map_err(|e| e.to_string())?;
        let mut actions = generated.actions;
        let mut sources = vec!["model".to_string(); actions.len()];
        let resolve = |category: &str| -> Option<odg_infer::instruction::InstructedParts> {
            let info = self.pool.category(category).ok()?;
            self.resolver.resolve(&sample.instruction, info).ok()
        };
        let instructed = resolve(&sample.category);
        if let Some((retrieval, k)) = self.retrieval.as_mut() {
            for r in
                retrieval.retrieve_for_pool_object(&sample.object_id, *k, seed, Some(&resolve))?
            {
                actions.push(r.grasp.grasp);
                sources.push(format!("retrieval:{}", r.object_id));
            }
        }
        if self.refine {
            for s in sources.iter_mut() {
                s.push_str("+refine");
            }
        }
        if let (true, Some(checker)) = (self.refine, c.checker.as_ref()) {
            let config = self.refine_config;
            let task =
                odg_infer::refine::task_region(&c.input.points, &generated.affordance, &config);
            actions = checker
                .refine(&actions, &task, &config, seed)
                .map_err(|e| e.to_string())?;
        }
        let paper_squeeze = |a: &odg_core::GraspAction| {
            self.squeeze
                .then(|| odg_infer::squeeze(a, &self.limits_rad))
        };
        let Some(checker) = c.checker.as_ref().filter(|_| self.validate.is_some()) else {
            self.last_sources = sources.into_iter().take(n).collect();
            return Ok(actions
                .into_iter()
                .take(n)
                .map(|a| ParsedGrasp {
                    squeeze: paper_squeeze(&a),
                    grasp: a,
                    pregrasp: None,
                })
                .collect());
        };
        let checked = checker.validate(&actions).map_err(|e| e.to_string())?;
        // Passes first, then failures by how far they got; on the instruction's parts first;
        // then the smallest displacement (odg_infer::rank).
        let mut order = odg_infer::rank::rank_checked(&checked, instructed.as_ref());
        order.truncate(n);
        self.last_sources = order.iter().map(|&i| sources[i].clone()).collect();
        Ok(order
            .into_iter()
            .map(|i| &checked[i])
            .map(|k| ParsedGrasp {
                // A checked grasp keeps the pregrasp and squeeze its checks simulated.
                squeeze: k.squeeze.or_else(|| paper_squeeze(&k.action)),
                pregrasp: k.pregrasp,
                grasp: k.action,
            })
            .collect())
    }
}

/// Runs `eval`.
pub fn run(a: Args) -> Result<()> {
    match a.command {
        Some(EvalCommand::Report(r)) => report(r),
        None => evaluate(a.run),
    }
}

/// `--list-samples`: the samples on stdout, the counts on stderr.
fn list_samples(samples: &[Sample], split: &str) -> Result<()> {
    use std::collections::{BTreeMap, BTreeSet};
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    let mut per_group: BTreeMap<&str, (BTreeSet<&str>, BTreeSet<&str>, usize)> = BTreeMap::new();
    for s in samples {
        let line = serde_json::json!({
            "key": s.key,
            "object": s.object_id,
            "category": s.category,
            "group": s.group.name(),
            "instruction": s.instruction,
        });
        writeln!(stdout, "{line}").context("writing to stdout")?;
        let e = per_group.entry(s.group.name()).or_default();
        e.0.insert(&s.category);
        e.1.insert(&s.object_id);
        e.2 += 1;
    }
    let instances: BTreeSet<&str> = samples.iter().map(|s| s.object_id.as_str()).collect();
    eprintln!(
        "{} samples on {} instances (--split {split}):",
        samples.len(),
        instances.len()
    );
    for (group, (cats, objects, n)) in &per_group {
        eprintln!(
            "  {group:<15} {:>3} categories {:>4} instances {:>5} samples",
            cats.len(),
            objects.len(),
            n
        );
    }
    Ok(())
}

fn evaluate(a: RunArgs) -> Result<()> {
    let split = SplitSel::try_parse(&a.split).context("--split")?;
    let out = match a.out.clone() {
        Some(out) => out,
        None if a.list_samples => PathBuf::new(),
        None => bail!("--out DIR is required (results.jsonl and run.json are written there)"),
    };
    if a.trials == 0 || a.trials > 256 {
        bail!("--trials {}: expected 1 to 256 grasps per sample", a.trials);
    }
    let pool = odg_objects::pool::ObjectPool::builtin();
    let instructions = match &a.instructions {
        Some(p) => read_instructions(p, &pool).context("--instructions")?,
        None => default_instructions(&pool),
    };
    let mut samples = build_samples(&pool, split, &instructions);
    if !a.categories.is_empty() {
        let mut keep = std::collections::BTreeSet::new();
        for name in &a.categories {
            keep.insert(pool.category(name).context("--categories")?.name.clone());
        }
        samples.retain(|s| keep.contains(&s.category));
    }
    if let Some(k) = a.sample_every {
        if k == 0 {
            bail!("--sample-every 0: expected K >= 1 (1 keeps every sample)");
        }
        samples = samples.into_iter().step_by(k).collect();
    }
    if let Some(n) = a.max_samples {
        if n == 0 {
            bail!("--max-samples 0: expected at least 1 (leave it out for every sample)");
        }
        samples.truncate(n);
    }
    if samples.is_empty() {
        bail!(
            "no test samples for --split {} with these instructions and --categories (their \
             categories are outside the split)",
            a.split
        );
    }
    if a.list_samples {
        return list_samples(&samples, &a.split);
    }
    let squeeze = !a.no_squeeze;
    let judge = make_judge(&a)?;
    let mut source = make_source(&a, squeeze)?;
    let settings = RunSettings {
        source: source.name(),
        trials: a.trials,
        seed: a.seed,
        squeeze,
        ablation: checkpoint_ablation(&a)?,
        judge: judge.as_ref().map(|j| j.name()),
        sim: match &a.sim_config {
            Some(path) => Some(crate::cmd::sim::load_config(Some(path))?),
            None => None,
        },
    };
    eprintln!(
        "{} samples × {} trials ({} split); results in {}",
        samples.len(),
        a.trials,
        a.split,
        out.display()
    );
    let outcome = run_eval_judged(
        source.as_mut(),
        judge.as_ref().map(|j| j as &dyn GraspJudge),
        &samples,
        &settings,
        &out,
        true,
    )
    .context("evaluating")?;
    eprintln!(
        "{} samples evaluated, {} already done; results in {}",
        outcome.evaluated,
        outcome.skipped,
        outcome.results_path.display()
    );
    let rows =
        odg_eval::report::write_report(&[out.as_path()], &out).context("writing the tables")?;
    print!("{}", odg_eval::report::markdown_all(&rows));
    let by_source = odg_eval::report::by_source(&out).context("counting grasps by source")?;
    print!("{}", odg_eval::report::markdown_by_source(&by_source));
    Ok(())
}

/// The ablation label of an OpenDexGrasp checkpoint trained with `train --ablation`
/// (`ablation.json` beside its weights), for `ours` and `affopt`.
fn checkpoint_ablation(a: &RunArgs) -> Result<Option<String>> {
    if a.method == "dgn2" {
        return Ok(None);
    }
    let dir = a
        .model
        .clone()
        .unwrap_or_else(|| odg_core::paths::repo_root().join("models/default"));
    let path = dir.join(super::train::ABLATION_FILE);
    if !path.exists() {
        return Ok(None);
    }
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("{}: not JSON", path.display()))?;
    match v["label"].as_str() {
        Some(l) => Ok(Some(l.to_string())),
        None => bail!(
            "{}: no \"label\" string (written by `opendexgrasp train --ablation`)",
            path.display()
        ),
    }
}

/// The grasp source of `--method`, loaded from `--model` (or the method's default folder).
fn make_source(a: &RunArgs, squeeze: bool) -> Result<Box<dyn GraspSource>> {
    let root = odg_core::paths::repo_root();
    if a.refine_config.is_some() && !a.refine {
        bail!("--refine-config needs --refine");
    }
    if (a.refine || a.validate.is_some()) && a.method != "ours" {
        bail!(
            "--refine and --validate apply to --method ours only (this is --method {})",
            a.method
        );
    }
    if a.retrieval.is_some() && (a.method != "ours" || a.validate.is_none()) {
        bail!(
            "--retrieval K adds validated candidates: it needs --method ours and --validate N (this is --method {}{})",
            a.method,
            if a.validate.is_none() {
                ", without --validate"
            } else {
                ""
            }
        );
    }
    if a.data.is_some() && !a.method.starts_with("retrieval") && a.retrieval.is_none() {
        bail!(
            "--data applies to --method retrieval / retrieval-scaled, or to ours with --retrieval K (this is --method {})",
            a.method
        );
    }
    if a.affopt_steps.is_some() && a.method != "affopt" {
        bail!(
            "--affopt-steps applies to --method affopt only (this is --method {})",
            a.method
        );
    }
    match a.method.as_str() {
        "ours" | "affopt" => {
            let model_dir = a
                .model
                .clone()
                .unwrap_or_else(|| root.join("models/default"));
            if !model_dir.join("model.json").exists() {
                bail!(
                    "no checkpoint at {} (model.json missing): pass --model DIR with a folder written by the trainer",
                    model_dir.display()
                );
            }
            let generator = odg_infer::Generator::load(&model_dir)
                .with_context(|| format!("loading the checkpoint {}", model_dir.display()))?;
            if a.method == "ours" {
                let hand = odg_hand::HandModel::try_shadow_default()
                    .context("loading the Shadow Hand (run bash scripts/setup)")?;
                if a.validate.is_some_and(|v| v < a.trials) {
                    bail!(
                        "--validate {} draws fewer candidates than --trials {}",
                        a.validate.unwrap_or(0),
                        a.trials
                    );
                }
                return Ok(Box::new(InferSource {
                    generator,
                    limits_rad: hand.joint_limits_rad().to_vec(),
                    squeeze,
                    refine: a.refine,
                    refine_config: crate::cmd::grasp::read_refine_config(
                        a.refine_config.as_deref(),
                    )?,
                    refine_config_path: a.refine_config.clone(),
                    validate: a.validate,
                    retrieval: match a.retrieval {
                        Some(k) => {
                            let dir = a
                                .data
                                .clone()
                                .unwrap_or_else(|| root.join("data/opendex-scale"));
                            let source =
                                odg_baselines::retrieval::RetrievalSource::try_new(&dir, false)
                                    .with_context(|| {
                                        format!("--retrieval: reading {}", dir.display())
                                    })?;
                            Some((source, k))
                        }
                        None => None,
                    },
                    last_sources: Vec::new(),
                    cached: None,
                    resolver: odg_infer::instruction::PartResolver::load().context(
                        "loading MiniLM to match instructions to parts (run bash scripts/setup)",
                    )?,
                    pool: odg_objects::ObjectPool::builtin(),
                }));
            }
            let mut config = odg_baselines::affordance_optimization::AffOptConfig::default();
            if let Some(steps) = a.affopt_steps {
                config.max_steps = steps;
            }
            config
                .try_validate()
                .with_context(|| format!("--affopt-steps {}", config.max_steps))?;
            let source = odg_baselines::affordance_optimization::AffOptSource::try_new(
                generator, config, squeeze,
            )
            .context("setting up the Affordance + Optimization baseline")?;
            Ok(Box::new(source))
        }
        "dgn2" => {
            let model_dir = a.model.clone().unwrap_or_else(|| root.join("models/dgn2"));
            let source = odg_baselines::dexgraspnet2::Dgn2Source::load(&model_dir, squeeze)
                .with_context(|| {
                    format!(
                        "loading the DexGraspNet 2.0* checkpoint {} (train one with `opendexgrasp baseline train --method dgn2`)",
                        model_dir.display()
                    )
                })?;
            Ok(Box::new(source))
        }
        "retrieval" | "retrieval-scaled" => {
            let dir = a
                .data
                .clone()
                .unwrap_or_else(|| root.join("data/opendex-scale"));
            let source = odg_baselines::retrieval::RetrievalSource::try_new(
                &dir,
                a.method == "retrieval-scaled",
            )
            .with_context(|| {
                format!(
                    "loading the retrieval baseline's grasps from {}",
                    dir.display()
                )
            })?;
            eprintln!(
                "retrieval: {} training objects with grasps in {}",
                source.num_training_objects(),
                dir.display()
            );
            Ok(Box::new(source))
        }
        other => {
            bail!("--method {other:?}: expected ours, affopt, dgn2, retrieval or retrieval-scaled")
        }
    }
}

fn report(r: ReportArgs) -> Result<()> {
    let out = r.out.clone().unwrap_or_else(|| r.dirs[0].clone());
    let dirs: Vec<&std::path::Path> = r.dirs.iter().map(|d| d.as_path()).collect();
    let rows = odg_eval::report::write_report(&dirs, &out).context("eval report")?;
    print!("{}", odg_eval::report::markdown_all(&rows));
    eprintln!(
        "wrote {}/results.md, results.tex, results.json",
        out.display()
    );
    Ok(())
}
