//! `odg-eval`: the evaluation harness of the paper's main results.
//!
//! - [`samples`]: the test samples (3 test instances per test category × the category's
//!   instructions, or instructions read from a JSONL file).
//! - [`measure`]: the per-grasp and per-sample metrics as the paper's appendix defines them
//!   (penetration depth, solid intersection volume, SR/SD, six-direction SR, style diversity)
//!   plus functional alignment, the objective stand-in for the paper's GPT-5/human scores.
//! - [`run`]: evaluates samples through any [`run::GraspSource`], appending one JSON line per
//!   sample to `results.jsonl` as it completes; a rerun skips the samples already there.
//! - [`judge`]: the optional VLM judge (a perceptual score 0–10 per grasp from renders and
//!   the instruction, through `odg-annotate`'s OpenAI-compatible client).
//! - [`report`]: aggregates result folders into markdown and LaTeX tables laid out like the
//!   paper's main table (functional / non-functional × seen / unseen).

pub mod error;
pub mod judge;
pub mod measure;
pub mod report;
pub mod run;
pub mod samples;

pub use error::EvalError;
