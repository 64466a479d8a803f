//! Instruction text → frozen MiniLM token states, the text input of
//! [`crate::model::Observation`]: tokenizer and model loaded together from `.deps/minilm`.

use std::path::Path;

use burn::prelude::*;
use burn::tensor::{Int, TensorData};

use super::minilm::MiniLm;
use crate::data::WordPieceTokenizer;
use crate::error::Result;

/// The frozen text side of `minilm-views`.
#[derive(Debug)]
pub struct InstructionEncoder {
    tokenizer: WordPieceTokenizer,
    model: MiniLm,
    max_tokens: usize,
}

impl InstructionEncoder {
    /// Loads `dir/tokenizer.json` and `dir/model.safetensors` (e.g. `odg_core::paths::minilm_dir()`),
    /// cutting instructions to `max_tokens` WordPiece tokens.
    pub fn load(dir: &Path, max_tokens: usize, device: &Device) -> Result<Self> {
        Ok(Self {
            tokenizer: WordPieceTokenizer::from_file(&dir.join("tokenizer.json"))?,
            model: MiniLm::load(dir, device)?,
            max_tokens,
        })
    }

    /// Token states `[B, T, 384]` and validity `[B, T]` of a batch of instructions, without
    /// gradient (MiniLM is frozen), on `device`.
    pub fn encode(&self, instructions: &[&str], device: &Device) -> (Tensor<3>, Tensor<2>) {
        let batch = self.tokenizer.encode_batch(instructions, self.max_tokens);
        let (b, t) = (batch.ids.len(), batch.ids.first().map_or(0, Vec::len));
        let ids: Vec<i64> = batch.ids.concat().into_iter().map(i64::from).collect();
        let valid: Vec<f32> = batch.valid.concat().into_iter().map(f32::from).collect();
        let ids = Tensor::<2, Int>::from_data(TensorData::new(ids, [b, t]), device);
        let valid = Tensor::<2>::from_data(TensorData::new(valid, [b, t]), device);
        let states = self.model.forward(ids, valid.clone()).detach();
        (states, valid)
    }
}
