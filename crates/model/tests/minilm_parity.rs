//! Parity of the burn MiniLM port and WordPiece tokenizer with Hugging Face transformers.
//! Fixture: `tests/fixtures/minilm_golden.json`, written by `scripts/model_minilm_golden.py`.
//! Needs `.deps/minilm` (run `bash scripts/setup`).

use std::path::PathBuf;

use burn::prelude::*;
use burn::tensor::{Int, TensorData};
use odg_model::data::WordPieceTokenizer;
use odg_model::model::encoder::minilm::MiniLm;

#[derive(serde::Deserialize)]
struct Golden {
    max_length: usize,
    cases: Vec<Case>,
}

#[derive(serde::Deserialize)]
struct Case {
    text: String,
    token_ids: Vec<u32>,
    hidden_head: Vec<Vec<f32>>,
    embedding: Vec<f32>,
}

fn golden() -> Golden {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/minilm_golden.json");
    serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap()
}

fn minilm_dir() -> PathBuf {
    let dir = odg_core::paths::minilm_dir();
    assert!(
        dir.join("model.safetensors").is_file(),
        "{}",
        odg_core::paths::missing_deps_hint("all-MiniLM-L6-v2", &dir)
    );
    dir
}

#[test]
fn tokenizer_reproduces_hugging_face_ids() {
    let g = golden();
    let tok = WordPieceTokenizer::from_file(&minilm_dir().join("tokenizer.json")).unwrap();
    for case in &g.cases {
        assert_eq!(
            tok.encode(&case.text, g.max_length),
            case.token_ids,
            "text {:?}",
            case.text
        );
    }
}

#[test]
fn pretrained_minilm_reproduces_golden_hidden_states_and_embeddings() {
    let g = golden();
    let device = Device::flex();
    let model = MiniLm::load(&minilm_dir(), &device).unwrap();
    let tok = WordPieceTokenizer::from_file(&minilm_dir().join("tokenizer.json")).unwrap();
    let texts: Vec<&str> = g.cases.iter().map(|c| c.text.as_str()).collect();
    let batch = tok.encode_batch(&texts, g.max_length);
    let (b, t) = (batch.ids.len(), batch.ids[0].len());
    let ids: Vec<i64> = batch.ids.concat().iter().map(|&i| i as i64).collect();
    let valid: Vec<f32> = batch.valid.concat().iter().map(|&v| v as f32).collect();
    let ids = Tensor::<2, Int>::from_data(TensorData::new(ids, [b, t]), &device);
    let valid = Tensor::<2>::from_data(TensorData::new(valid, [b, t]), &device);
    let hidden: Vec<f32> = model
        .forward(ids.clone(), valid.clone())
        .into_data()
        .try_to_vec()
        .unwrap();
    let emb: Vec<f32> = model
        .sentence_embedding(ids, valid)
        .into_data()
        .try_to_vec()
        .unwrap();
    let mut worst_hidden = 0.0f32;
    let mut worst_emb = 0.0f32;
    for (i, case) in g.cases.iter().enumerate() {
        for (ti, row) in case.hidden_head.iter().enumerate() {
            for (k, want) in row.iter().enumerate() {
                worst_hidden = worst_hidden.max((hidden[(i * t + ti) * 384 + k] - want).abs());
            }
        }
        for (k, want) in case.embedding.iter().enumerate() {
            worst_emb = worst_emb.max((emb[i * 384 + k] - want).abs());
        }
    }
    assert!(
        worst_hidden < 1e-4,
        "hidden states differ by up to {worst_hidden}"
    );
    assert!(worst_emb < 1e-5, "embeddings differ by up to {worst_emb}");
}

#[test]
fn missing_weights_say_run_setup() {
    let err = MiniLm::load(std::path::Path::new("/nonexistent/minilm"), &Device::flex())
        .unwrap_err()
        .to_string();
    assert!(err.contains("bash scripts/setup"), "{err}");
}

#[test]
fn instructions_condition_the_model_end_to_end() {
    use odg_model::config::OdgModelConfig;
    use odg_model::data::ActionNormalizer;
    use odg_model::inference::sample_actions;
    use odg_model::model::encoder::text::InstructionEncoder;
    use odg_model::model::{Observation, OdgModel};

    let device = Device::flex();
    device.seed(9);
    let config = OdgModelConfig::tiny_for_tests();
    let text = InstructionEncoder::load(&minilm_dir(), 16, &device).unwrap();
    let (states, valid) = text.encode(
        &["pour tea from the teapot", "hand over the knife"],
        &device,
    );
    assert_eq!(states.dims()[0], 2);
    assert_eq!(states.dims()[2], 384);
    let model = OdgModel::try_new(&config, &device).unwrap();
    let points = Tensor::<3>::random(
        [1, 64, 6],
        burn::tensor::Distribution::Uniform(0.0, 0.1),
        &device,
    );
    let views = Tensor::<5>::random(
        [1, 3, 3, 16, 16],
        burn::tensor::Distribution::Uniform(0.0, 1.0),
        &device,
    );
    let observe = |i: usize| Observation {
        points: points.clone(),
        views: views.clone(),
        text_hidden: states.clone().narrow(0, i, 1),
        text_valid: valid.clone().narrow(0, i, 1),
        qwen3_vl_prompt: None,
    };
    let norm = ActionNormalizer::identity(31);
    let first = sample_actions(&model, &observe(0), &norm, 4, 0).unwrap();
    let again = sample_actions(&model, &observe(0), &norm, 4, 0).unwrap();
    let second = sample_actions(&model, &observe(1), &norm, 4, 0).unwrap();
    assert!(first[0].iter().all(|v| v.is_finite()));
    // Same cloud, views and seed: only the instruction differs, and so does the sample.
    assert_eq!(first, again);
    assert_ne!(first, second);
}
