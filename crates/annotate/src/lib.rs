//! # odg-annotate
//!
//! Natural-language labels for grasps in the paper's schema (appendix "Text Description
//! Generation"): `{"functional": bool, "descriptions": [5], "instructions": [5]}`.
//!
//! - [`facts`]: what an annotator is told about one grasp ([`GraspFacts`]: object, parts
//!   with roles and afforded tasks, measured link–part contacts and their prompt text).
//! - [`schema`]: the strict parser/validator every answer passes ([`parse_annotation`]).
//! - [`prompt`]: the paper's full annotation prompt, verbatim.
//! - [`vlm`]: a VLM annotator over the OpenAI-compatible chat-completions API (six PNG views
//!   as base64 data URLs + the prompt + the contact text), with retries (exponential backoff
//!   and jitter) on errors, timeouts and invalid answers; [`run_concurrent`] bounds the
//!   number of requests in flight.
//! - [`offline`]: a deterministic stand-in for the VLM where none is reachable, deriving the
//!   same JSON from part semantics and the measured contacts.
//! - [`record`]: [`AnnotationRecord`], what is stored per grasp (the annotation, who wrote it,
//!   the instructions' target part).

pub mod concurrency;
pub mod error;
pub mod facts;
pub mod offline;
pub mod prompt;
pub mod record;
pub mod schema;
pub mod test_server;
pub mod vlm;

pub use concurrency::run_concurrent;
pub use error::AnnotateError;
pub use facts::{
    Finger, GraspFacts, LinkContactFact, PartFact, PartRoleFact, Segment, link_anatomy,
};
pub use offline::{GraspType, OFFLINE_ANNOTATOR_ID, OfflineAnnotator};
pub use prompt::{annotation_prompt, user_message_text};
pub use record::AnnotationRecord;
pub use schema::{Annotation, ITEMS_PER_LIST, parse_annotation, validate_annotation};
pub use vlm::{AttemptFailure, VlmClient, VlmConfig, VlmFailure, VlmSuccess};
