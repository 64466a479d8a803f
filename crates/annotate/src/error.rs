//! Errors of annotation.

/// Why an annotation was rejected or could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnnotateError {
    /// The answer is not a JSON object (after stripping code fences and surrounding text).
    /// Fix (VLM): the request is retried; a model that never answers JSON needs another prompt
    /// format or model.
    #[error("answer is not JSON: {0}")]
    NotJson(String),
    /// The JSON does not have the schema `{functional: bool, descriptions: [5 strings],
    /// instructions: [5 strings]}` (a missing, extra or mistyped field).
    #[error("answer has the wrong schema: {0}")]
    Schema(String),
    /// A list does not hold exactly five distinct items.
    #[error("`{field}`: {reason}")]
    ItemCount { field: &'static str, reason: String },
    /// An item is not one short sentence (empty, too long, several sentences).
    #[error("`{field}[{index}]` = {text:?}: {reason}")]
    BadItem {
        field: &'static str,
        index: usize,
        text: String,
        reason: String,
    },
    /// An item is not in English (non-Latin letters or no English function word).
    #[error("`{field}[{index}]` = {text:?} is not English: {reason}")]
    NotEnglish {
        field: &'static str,
        index: usize,
        text: String,
        reason: String,
    },
    /// The grasp facts do not allow an annotation (no contact, a part name the object lacks).
    #[error("grasp {grasp}: {reason}")]
    BadFacts { grasp: String, reason: String },
    /// A VLM setting is missing or invalid (no base URL, an https URL without the `tls`
    /// feature, zero attempts).
    #[error("VLM config `{field}`: {reason}")]
    BadConfig { field: &'static str, reason: String },
}
