//! What is stored per annotated grasp.

use crate::schema::Annotation;
use serde::{Deserialize, Serialize};

/// One grasp's annotation with its provenance.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnnotationRecord {
    /// Who wrote it: [`crate::OFFLINE_ANNOTATOR_ID`] or `vlm:<model>`.
    pub annotator: String,
    /// The validated annotation.
    pub annotation: Annotation,
    /// The object part each instruction targets (same length as the instructions). The
    /// offline annotator knows it; for a VLM answer it is the part with the most contact
    /// (the VLM is not asked for it).
    pub instruction_parts: Vec<String>,
    /// The grasp type the offline annotator derived from the contacts (`power`, `precision`,
    /// `pinch`, `lateral`, `hook`, `support`); `None` for VLM answers.
    pub grasp_type: Option<String>,
    /// Requests made to get it (1 for the offline annotator).
    pub attempts: u32,
}
