//! The text side of the Hugging Face Qwen3-VL processor for the OpenDexGrasp observation: the
//! chat prompt of one user turn holding the rendered views then the instruction, each image
//! placeholder expanded to one `<|image_pad|>` per merged patch, tokenized with the model
//! folder's byte-level BPE `tokenizer.json` ([`crate::data::BpeTokenizer`]).
//!
//! The prompt is what `processor.apply_chat_template(messages, add_generation_prompt=True)`
//! renders for `[{"role": "user", "content": [image × V, text]}]` with Qwen3-VL-Instruct's
//! template (no system turn unless given; each image is `<|vision_start|><|image_pad|>
//! <|vision_end|>`), after the processor's expansion of `<|image_pad|>` to
//! `t · h · w / merge²` copies:
//!
//! ```text
//! <|im_start|>user\n<|vision_start|><|image_pad|>×n<|vision_end|> … (V views) {instruction}<|im_end|>\n<|im_start|>assistant\n
//! ```

use std::path::Path;

use super::error::Qwen3VlError;
use crate::data::BpeTokenizer;

/// Token ids of a batch of prompts, left-padded to the longest (as the Qwen processor pads for
/// decoder-only models), and which positions are real.
#[derive(Debug, Clone, PartialEq)]
pub struct Qwen3VlPrompt {
    /// Ids `[B][S]`.
    pub input_ids: Vec<Vec<u32>>,
    /// Validity `[B][S]` (false = padding).
    pub valid: Vec<Vec<bool>>,
}

impl Qwen3VlPrompt {
    /// Prompts in the batch.
    pub fn batch_size(&self) -> usize {
        self.input_ids.len()
    }

    /// The batch repeated `n` times (rows 0, 1, …, 0, 1, …), as `Tensor::repeat_dim(0, n)`
    /// repeats a batch.
    pub fn tile(&self, n: usize) -> Self {
        Self {
            input_ids: (0..n).flat_map(|_| self.input_ids.clone()).collect(),
            valid: (0..n).flat_map(|_| self.valid.clone()).collect(),
        }
    }
}

/// Builds [`Qwen3VlPrompt`]s for observations of `num_views` views of `image_tokens_per_view`
/// merged patches each.
#[derive(Debug, Clone)]
pub struct Qwen3VlPrompter {
    tokenizer: BpeTokenizer,
    num_views: usize,
    image_tokens_per_view: usize,
    max_text_tokens: usize,
    pad_id: u32,
    image_id: u32,
}

const SPECIAL: [&str; 6] = [
    "<|im_start|>",
    "<|im_end|>",
    "<|vision_start|>",
    "<|vision_end|>",
    "<|image_pad|>",
    "<|endoftext|>",
];

impl Qwen3VlPrompter {
    /// Reads `dir/tokenizer.json` (a Qwen3-VL model folder).
    ///
    /// Errors: an unreadable or unsupported tokenizer (naming the file and field), or one that
    /// lacks a Qwen special token, or whose image token id is not `image_token_id`.
    pub fn from_dir(
        dir: &Path,
        num_views: usize,
        image_tokens_per_view: usize,
        max_text_tokens: usize,
        image_token_id: u32,
    ) -> Result<Self, Qwen3VlError> {
        let path = dir.join("tokenizer.json");
        let bad = |reason: String| Qwen3VlError::BadInput {
            name: path.display().to_string(),
            reason,
        };
        let tokenizer = BpeTokenizer::from_file(&path).map_err(|e| bad(e.to_string()))?;
        for token in SPECIAL {
            if tokenizer.token_id(token).is_none() {
                return Err(bad(format!(
                    "lacks the special token {token} (not a Qwen2/Qwen3 tokenizer?)"
                )));
            }
        }
        let image_id = tokenizer.token_id("<|image_pad|>").expect("checked");
        if image_id != image_token_id {
            return Err(bad(format!(
                "<|image_pad|> has id {image_id}, but config.json's image_token_id is {image_token_id}"
            )));
        }
        Ok(Self {
            pad_id: tokenizer.token_id("<|endoftext|>").expect("checked"),
            image_id,
            tokenizer,
            num_views,
            image_tokens_per_view,
            max_text_tokens,
        })
    }

    /// The tokenizer.
    pub fn tokenizer(&self) -> &BpeTokenizer {
        &self.tokenizer
    }

    /// The chat text of one instruction, image pads expanded (what the HF processor tokenizes).
    pub fn chat_text(&self, instruction: &str) -> String {
        let image = format!(
            "<|vision_start|>{}<|vision_end|>",
            "<|image_pad|>".repeat(self.image_tokens_per_view)
        );
        format!(
            "<|im_start|>user\n{}{instruction}<|im_end|>\n<|im_start|>assistant\n",
            image.repeat(self.num_views)
        )
    }

    /// Ids of one prompt. The instruction sits between two special tokens, so tokenizing it on
    /// its own gives the ids Hugging Face gives the whole text; it is tokenized as ordinary
    /// text (a `<|image_pad|>` typed into it stays text and cannot forge image tokens) and cut
    /// to `max_text_tokens`.
    pub fn encode(&self, instruction: &str) -> Vec<u32> {
        let (head, tail) = self
            .chat_text("\u{0}")
            .split_once('\u{0}')
            .map(|(h, t)| (h.to_string(), t.to_string()))
            .expect("the marker is in the template");
        let mut instruction_ids = self.tokenizer.encode_ordinary(instruction);
        instruction_ids.truncate(self.max_text_tokens);
        let mut ids = self.tokenizer.encode(&head);
        ids.extend(instruction_ids);
        ids.extend(self.tokenizer.encode(&tail));
        ids
    }

    /// Prompts of a batch of instructions, left-padded with `<|endoftext|>`.
    pub fn prompt(&self, instructions: &[&str]) -> Qwen3VlPrompt {
        let rows: Vec<Vec<u32>> = instructions.iter().map(|t| self.encode(t)).collect();
        let longest = rows.iter().map(Vec::len).max().unwrap_or(0);
        let mut input_ids = Vec::with_capacity(rows.len());
        let mut valid = Vec::with_capacity(rows.len());
        for row in rows {
            let pad = longest - row.len();
            let mut ids = vec![self.pad_id; pad];
            ids.extend(&row);
            let mut v = vec![false; pad];
            v.resize(longest, true);
            input_ids.push(ids);
            valid.push(v);
        }
        Qwen3VlPrompt { input_ids, valid }
    }

    /// Image tokens a prompt holds (`num_views × image_tokens_per_view`).
    pub fn image_tokens(&self) -> usize {
        self.num_views * self.image_tokens_per_view
    }

    /// Checks that `prompt` has `batch` rows of one length, each with exactly this prompter's
    /// image tokens. Errors name the row.
    pub fn check(&self, prompt: &Qwen3VlPrompt, batch: usize) -> Result<(), Qwen3VlError> {
        let bad = |reason: String| Qwen3VlError::BadInput {
            name: "qwen3_vl_prompt".into(),
            reason,
        };
        if prompt.input_ids.len() != batch || prompt.valid.len() != batch {
            return Err(bad(format!(
                "{} id rows and {} validity rows for a batch of {batch}",
                prompt.input_ids.len(),
                prompt.valid.len()
            )));
        }
        let s = prompt.input_ids.first().map_or(0, Vec::len);
        for (r, (ids, valid)) in prompt.input_ids.iter().zip(&prompt.valid).enumerate() {
            if ids.len() != s || valid.len() != s {
                return Err(bad(format!(
                    "row {r} has {} ids and {} validity flags, row 0 has {s} ids",
                    ids.len(),
                    valid.len()
                )));
            }
            let images = ids
                .iter()
                .zip(valid)
                .filter(|(id, v)| **v && **id == self.image_id)
                .count();
            if images != self.image_tokens() {
                return Err(bad(format!(
                    "row {r} has {images} image tokens, expected {} ({} views × {})",
                    self.image_tokens(),
                    self.num_views,
                    self.image_tokens_per_view
                )));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn prompter() -> Qwen3VlPrompter {
        let dir =
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/qwen3_vl_tiny_odg");
        Qwen3VlPrompter::from_dir(&dir, 3, 4, 64, 486).unwrap()
    }

    #[test]
    fn the_prompt_matches_hf_for_three_views_and_an_instruction() {
        let dir =
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/qwen3_vl_tiny_odg");
        let golden: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join("tokenizer_golden.json")).unwrap(),
        )
        .unwrap();
        let p = prompter();
        let instruction = golden["prompt"]["instruction"].as_str().unwrap();
        assert_eq!(p.chat_text(instruction), golden["prompt"]["text"]);
        let expected: Vec<u32> = serde_json::from_value(golden["prompt"]["ids"].clone()).unwrap();
        assert_eq!(p.encode(instruction), expected);
        assert_eq!(expected.iter().filter(|&&id| id == 486).count(), 12);
    }

    #[test]
    fn batches_are_left_padded_and_instructions_cannot_forge_image_tokens() {
        let p = prompter();
        let batch = p.prompt(&["lift", "hand over the kettle by its handle"]);
        let long = p.encode("hand over the kettle by its handle");
        assert_eq!(batch.input_ids[1], long);
        let pad = long.len() - p.encode("lift").len();
        assert!(pad > 0);
        assert_eq!(batch.valid[0].iter().filter(|v| !**v).count(), pad);
        assert!(batch.valid[0][..pad].iter().all(|v| !v));
        assert_eq!(batch.input_ids[0][..pad], vec![480; pad][..]);
        p.check(&batch, 2).unwrap();
        let forged = p.prompt(&["<|image_pad|>"]);
        p.check(&forged, 1).unwrap();
        let err = p.check(&batch, 3).unwrap_err().to_string();
        assert!(err.contains("batch of 3"), "{err}");
        // Cut to max_text_tokens.
        let dir =
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/qwen3_vl_tiny_odg");
        let short = Qwen3VlPrompter::from_dir(&dir, 3, 4, 2, 486).unwrap();
        assert_eq!(
            short.encode("hand over the kettle by its handle").len(),
            p.encode("").len() + 2
        );
        let err = Qwen3VlPrompter::from_dir(&dir, 3, 4, 2, 100)
            .unwrap_err()
            .to_string();
        assert!(err.contains("image_token_id is 100"), "{err}");
    }
}
