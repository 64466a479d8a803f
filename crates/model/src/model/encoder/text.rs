//! Instruction text → frozen MiniLM token states, the text input of
//! [`crate::model::Observation`]: tokenizer and model loaded together from `.deps/minilm`.

use std::path::Path;

use burn::prelude::*;
use burn::tensor::{Int, TensorData};

use super::minilm::MiniLm;
use crate::config::{MinilmViewsConfig, TextInit};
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

    /// The text encoder a `minilm-views` config asks for: the tokenizer from
    /// `dir/tokenizer.json` always; the weights from `dir/model.safetensors` for
    /// [`TextInit::Pretrained`], or seeded random ones ([`MiniLm::random`]) for
    /// [`TextInit::Random`] (then the safetensors are not read). Cuts instructions to
    /// `config.max_text_tokens`.
    pub fn from_config(config: &MinilmViewsConfig, dir: &Path, device: &Device) -> Result<Self> {
        let model = match config.text_init {
            TextInit::Pretrained => MiniLm::load(dir, device)?,
            TextInit::Random { seed } => MiniLm::random(seed, device),
        };
        Ok(Self {
            tokenizer: WordPieceTokenizer::from_file(&dir.join("tokenizer.json"))?,
            model,
            max_tokens: config.max_text_tokens,
        })
    }

    /// Token ids `[B, T]` and validity `[B, T]` of a batch, padded to its longest member.
    fn token_tensors(&self, texts: &[&str], device: &Device) -> (Tensor<2, Int>, Tensor<2>) {
        let batch = self.tokenizer.encode_batch(texts, self.max_tokens);
        let (b, t) = (batch.ids.len(), batch.ids.first().map_or(0, Vec::len));
        let ids: Vec<i64> = batch.ids.concat().into_iter().map(i64::from).collect();
        let valid: Vec<f32> = batch.valid.concat().into_iter().map(f32::from).collect();
        (
            Tensor::<2, Int>::from_data(TensorData::new(ids, [b, t]), device),
            Tensor::<2>::from_data(TensorData::new(valid, [b, t]), device),
        )
    }

    /// Token states `[B, T, 384]` and validity `[B, T]` of a batch of instructions, without
    /// gradient (MiniLM is frozen), on `device`.
    pub fn encode(&self, instructions: &[&str], device: &Device) -> (Tensor<3>, Tensor<2>) {
        let (ids, valid) = self.token_tensors(instructions, device);
        let states = self.model.forward(ids, valid.clone()).detach();
        (states, valid)
    }

    /// Sentence embeddings (sentence-transformers: masked mean, L2-normalised), one
    /// 384-vector per text, without gradient. Cosine similarity is their dot product.
    pub fn sentence_embeddings(&self, texts: &[&str], device: &Device) -> Result<Vec<Vec<f32>>> {
        if texts.is_empty() {
            return Ok(Vec::new());
        }
        let (ids, valid) = self.token_tensors(texts, device);
        let e = self.model.sentence_embedding(ids, valid).detach();
        let [b, h] = e.dims();
        let flat =
            e.into_data()
                .try_to_vec::<f32>()
                .map_err(|e| crate::ModelError::BadInputShape {
                    name: "sentence embeddings".into(),
                    found: vec![b, h],
                    expected: format!("f32 values ({e:?})"),
                })?;
        Ok(flat.chunks(h).map(<[f32]>::to_vec).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn encode(init: TextInit) -> Vec<f32> {
        let device = Device::flex();
        let config = MinilmViewsConfig {
            text_init: init,
            ..MinilmViewsConfig::default()
        };
        let encoder =
            InstructionEncoder::from_config(&config, &odg_core::paths::minilm_dir(), &device)
                .unwrap();
        let (states, valid) = encoder.encode(&["pour the tea", "hand over the knife"], &device);
        assert_eq!(states.dims()[0], 2);
        assert_eq!(states.dims()[2], 384);
        assert_eq!(valid.dims(), [2, states.dims()[1]]);
        states.into_data().try_to_vec::<f32>().unwrap()
    }

    #[test]
    fn random_text_init_is_deterministic_per_seed_and_differs_from_pretrained() {
        let pretrained = encode(TextInit::Pretrained);
        let random_7 = encode(TextInit::Random { seed: 7 });
        let random_7_again = encode(TextInit::Random { seed: 7 });
        let random_8 = encode(TextInit::Random { seed: 8 });
        assert_eq!(random_7, random_7_again, "same seed, same states");
        let mean_abs_diff = |a: &[f32], b: &[f32]| {
            a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum::<f32>() / a.len() as f32
        };
        // LayerNorm-ed states are O(1): unrelated weights differ by O(1) per value.
        assert!(mean_abs_diff(&random_7, &random_8) > 0.1);
        assert!(mean_abs_diff(&random_7, &pretrained) > 0.1);
        assert!(random_7.iter().all(|v| v.is_finite()));
        // Pretrained states (the default) are the safetensors' (see `InstructionEncoder::load`).
        let device = Device::flex();
        let loaded = InstructionEncoder::load(&odg_core::paths::minilm_dir(), 64, &device).unwrap();
        let (states, _) = loaded.encode(&["pour the tea", "hand over the knife"], &device);
        assert_eq!(states.into_data().try_to_vec::<f32>().unwrap(), pretrained);
    }

    #[test]
    fn sentence_embeddings_rank_a_paraphrase_above_an_unrelated_phrase() {
        let device = Device::flex();
        let encoder =
            InstructionEncoder::load(&odg_core::paths::minilm_dir(), 64, &device).unwrap();
        let e = encoder
            .sentence_embeddings(
                &[
                    "pour water from the mug",
                    "pour some tea out of the cup",
                    "cut the bread",
                ],
                &device,
            )
            .unwrap();
        assert_eq!(e.len(), 3);
        let dot = |a: &[f32], b: &[f32]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f32>();
        assert!((dot(&e[0], &e[0]) - 1.0).abs() < 1e-4, "unit length");
        assert!(dot(&e[0], &e[1]) > dot(&e[0], &e[2]) + 0.1);
        assert!(
            encoder
                .sentence_embeddings(&[], &device)
                .unwrap()
                .is_empty()
        );
    }

    #[test]
    fn text_init_is_saved_in_the_config_and_defaults_to_pretrained() {
        let config = MinilmViewsConfig {
            text_init: TextInit::Random { seed: 3 },
            ..MinilmViewsConfig::default()
        };
        let json = serde_json::to_value(&config).unwrap();
        assert_eq!(
            json["text_init"],
            serde_json::json!({"random": {"seed": 3}})
        );
        let back: MinilmViewsConfig = serde_json::from_value(json.clone()).unwrap();
        assert_eq!(back, config);
        let mut old = json;
        old.as_object_mut().unwrap().remove("text_init");
        let old: MinilmViewsConfig = serde_json::from_value(old).unwrap();
        assert_eq!(old.text_init, TextInit::Pretrained);
        let pretrained = serde_json::to_value(MinilmViewsConfig::default()).unwrap();
        assert_eq!(pretrained["text_init"], "pretrained");
        let typo = serde_json::json!({"random": {"sead": 3}});
        let err = serde_json::from_value::<TextInit>(typo)
            .unwrap_err()
            .to_string();
        assert!(err.contains("sead"), "{err}");
    }
}
