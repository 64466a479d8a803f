//! `opendexgrasp annotate`: label every grasp of an OpenDex-Scale folder with the paper's
//! schema `{functional, descriptions[5], instructions[5]}`.

use anyhow::{Context, Result, bail};
use odg_annotate::vlm::{ENV_API_KEY, ENV_BASE_URL, ENV_MODEL};
use odg_annotate::{OfflineAnnotator, VlmClient, VlmConfig};
use odg_data::{AnnotateOptions, Annotator, HandContext, annotate_scale};
use odg_objects::ObjectPool;
use std::path::PathBuf;

/// Which annotator.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Which {
    /// `vlm` when a VLM base URL and model are configured (flags or environment), else
    /// `offline`.
    Auto,
    /// The offline stand-in for a VLM: labels from part semantics and measured contacts.
    Offline,
    /// A VLM over the OpenAI-compatible chat-completions API.
    Vlm,
}

/// Flags of `annotate`.
#[derive(clap::Args, Debug)]
#[command(
    long_about = "Annotates the grasps of an OpenDex-Scale folder (the output of `opendexgrasp synth`) \
in the paper's schema {functional, descriptions[5], instructions[5]}; results go to DIR/annotations/<shard>.jsonl, \
one line per grasp, written as each finishes. A re-run skips annotated grasps (resumable). Grasps that cannot be \
annotated (no contact, a failed render, a VLM that never gives a valid answer) are reported with the reason and \
listed in DIR/annotations/skipped.jsonl; they are never written as records.\n\n\
`--annotator vlm` sends the six views (palm, back, finger, front, side, top; PNG as base64 data URLs) and the \
paper's full prompt with the contact summary to POST <base-url>/chat/completions (vLLM, llama.cpp server, \
Ollama, OpenAI), validates the JSON strictly (five distinct one-sentence English items per list) and retries \
with exponential backoff and jitter on errors, timeouts and invalid answers.\n\n\
`--annotator offline` is a deterministic STAND-IN FOR A VLM, for machines without one: it derives the same JSON \
from the object's part roles and afforded tasks and the measured hand–part contacts (grasp type from which \
links touch; functional when the use part is held with opposition and no avoid part is touched). It does not \
look at the images."
)]
pub struct Args {
    /// The OpenDex-Scale folder (Parquet shards + summaries from `opendexgrasp synth`).
    #[arg(long = "in", value_name = "DIR")]
    input: PathBuf,
    /// The annotator.
    #[arg(long, value_enum, default_value_t = Which::Auto)]
    annotator: Which,
    /// Wording seed of the offline annotator.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Grasps annotated at once (VLM requests in flight).
    #[arg(long, default_value_t = 4)]
    concurrency: usize,
    /// Annotate at most this many new grasps.
    #[arg(long)]
    limit: Option<usize>,
    /// VLM API base URL, e.g. http://127.0.0.1:8000/v1 (env OPENDEXGRASP_VLM_BASE_URL).
    #[arg(long, value_name = "URL")]
    vlm_base_url: Option<String>,
    /// VLM model name (env OPENDEXGRASP_VLM_MODEL).
    #[arg(long)]
    vlm_model: Option<String>,
    /// VLM API key (env OPENDEXGRASP_VLM_API_KEY; none sends no Authorization header).
    #[arg(long)]
    vlm_api_key: Option<String>,
    /// Per-request timeout, seconds.
    #[arg(long, default_value_t = 120.0)]
    vlm_timeout_s: f64,
    /// Requests per grasp in all.
    #[arg(long, default_value_t = 5)]
    vlm_max_attempts: u32,
    /// First retry backoff, seconds (doubles per retry, capped at 30 s, jittered ×[0.5, 1)).
    #[arg(long, default_value_t = 1.0)]
    vlm_backoff_s: f64,
    /// Side of the six views sent to the VLM, pixels.
    #[arg(long, default_value_t = 448)]
    vlm_view_px: u32,
    /// PEM file of the CA an https VLM endpoint's certificate must chain to, instead of the
    /// public roots (a self-hosted server with a private or self-signed CA).
    #[arg(long, value_name = "PEM")]
    vlm_ca_cert: Option<PathBuf>,
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
}

fn env(name: &str) -> Option<String> {
    std::env::var(name).ok().filter(|v| !v.trim().is_empty())
}

pub fn run(args: Args) -> Result<()> {
    let base_url = args.vlm_base_url.clone().or_else(|| env(ENV_BASE_URL));
    let model = args.vlm_model.clone().or_else(|| env(ENV_MODEL));
    let key = args.vlm_api_key.clone().or_else(|| env(ENV_API_KEY));
    let which = match args.annotator {
        Which::Auto if base_url.is_some() && model.is_some() => Which::Vlm,
        Which::Auto => {
            eprintln!(
                "no VLM configured (--vlm-base-url/--vlm-model or {ENV_BASE_URL}/{ENV_MODEL}): using the offline stand-in annotator"
            );
            Which::Offline
        }
        w => w,
    };
    let annotator = match which {
        Which::Vlm => {
            let (Some(url), Some(model)) = (base_url, model) else {
                bail!(
                    "--annotator vlm needs --vlm-base-url (or {ENV_BASE_URL}) and --vlm-model (or {ENV_MODEL})"
                );
            };
            let mut c = VlmConfig::new(&url, &model, key);
            c.timeout_s = args.vlm_timeout_s;
            c.max_attempts = args.vlm_max_attempts;
            c.backoff_base_s = args.vlm_backoff_s;
            c.backoff_max_s = c.backoff_max_s.max(args.vlm_backoff_s);
            c.ca_cert_pem = args.vlm_ca_cert.clone();
            Annotator::Vlm(VlmClient::try_new(c).context("VLM settings")?)
        }
        _ => Annotator::Offline(OfflineAnnotator {
            seed: args.seed,
            ..Default::default()
        }),
    };
    let mut options = AnnotateOptions::new(annotator);
    options.concurrency = args.concurrency.max(1);
    options.vlm_view_px = args.vlm_view_px;
    options.limit = args.limit;
    let hand = HandContext::try_shadow_default().context("loading the Shadow Hand")?;
    let pool = ObjectPool::builtin();
    let report = annotate_scale(&args.input, &pool, &hand, &options)
        .with_context(|| format!("annotating {}", args.input.display()))?;
    for s in &report.skipped {
        eprintln!("skipped {}: {}", s.what, s.reason);
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!(
            "annotated {} grasp(s) ({} functional) in {} shard(s); {} already annotated; {} skipped",
            report.annotated,
            report.functional,
            report.shards,
            report.already_annotated,
            report.skipped.len()
        );
    }
    Ok(())
}
