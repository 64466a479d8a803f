//! `opendexgrasp annotate`: label every grasp of an OpenDex-Scale folder with the paper's
//! schema `{functional, descriptions[5], instructions[5]}`.

use super::vlm_args::VlmArgs;
use anyhow::{Context, Result, bail};
use odg_annotate::vlm::{ENV_BASE_URL, ENV_MODEL};
use odg_annotate::{OfflineAnnotator, VlmClient};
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
    #[command(flatten)]
    vlm: VlmArgs,
    /// Side of the six views sent to the VLM, pixels.
    #[arg(long, default_value_t = 448)]
    vlm_view_px: u32,
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> Result<()> {
    let vlm = args.vlm.config();
    let which = match args.annotator {
        Which::Auto if vlm.is_some() => Which::Vlm,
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
            let Some(c) = vlm else {
                bail!(
                    "--annotator vlm needs --vlm-base-url (or {ENV_BASE_URL}) and --vlm-model (or {ENV_MODEL})"
                );
            };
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
        if report.stale_replaced > 0 {
            println!(
                "{} of them had a line for an earlier grasp under the same key (the shard was \
                 written again): annotated again; the dataset build uses the new lines",
                report.stale_replaced
            );
        }
    }
    Ok(())
}
