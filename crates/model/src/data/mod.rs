//! Data-side pieces the model needs: action normalisation statistics, the MiniLM WordPiece
//! tokenizer and the Qwen byte-level BPE tokenizer.

pub mod bpe;
pub mod normalization;
pub mod tokenizer;

pub use bpe::BpeTokenizer;
pub use normalization::ActionNormalizer;
pub use tokenizer::{TokenBatch, WordPieceTokenizer};
