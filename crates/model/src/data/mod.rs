//! Data-side pieces the model needs: action normalisation statistics and the MiniLM tokenizer.

pub mod normalization;
pub mod tokenizer;

pub use normalization::ActionNormalizer;
pub use tokenizer::{TokenBatch, WordPieceTokenizer};
