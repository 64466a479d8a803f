//! Parity with Hugging Face transformers on the tiny random fixture made by
//! `scripts/qwen3_vl_fixture.py`, and the loader's errors on broken folders.

use std::path::PathBuf;

use burn::prelude::*;
use burn::tensor::TensorData;
use safetensors::{Dtype, SafeTensors};

use super::*;

fn fixture_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/qwen3_vl_tiny")
}

/// The fixture's input and output tensors.
struct Fixture {
    inputs: Vec<u8>,
    outputs: Vec<u8>,
}

impl Fixture {
    fn load() -> Self {
        let dir = fixture_dir();
        let read = |name: &str| {
            std::fs::read(dir.join(name)).unwrap_or_else(|e| {
                panic!(
                    "fixture {name} unreadable in {}: {e} (run scripts/qwen3_vl_fixture.py)",
                    dir.display()
                )
            })
        };
        Self {
            inputs: read("inputs.safetensors"),
            outputs: read("outputs.safetensors"),
        }
    }

    fn tensor(bytes: &[u8], name: &str) -> (Vec<usize>, Dtype, Vec<u8>) {
        let st = SafeTensors::deserialize(bytes).expect("fixture safetensors parse");
        let v = st
            .tensor(name)
            .unwrap_or_else(|e| panic!("fixture tensor {name}: {e}"));
        (v.shape().to_vec(), v.dtype(), v.data().to_vec())
    }

    fn f32(bytes: &[u8], name: &str) -> (Vec<usize>, Vec<f32>) {
        let (shape, dtype, data) = Self::tensor(bytes, name);
        (
            shape,
            loader::decode_f32(dtype, &data).expect("f32 fixture tensor"),
        )
    }

    fn i64(bytes: &[u8], name: &str) -> (Vec<usize>, Vec<i64>) {
        let (shape, dtype, data) = Self::tensor(bytes, name);
        assert_eq!(dtype, Dtype::I64, "{name} dtype");
        let v = data
            .chunks_exact(8)
            .map(|c| i64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        (shape, v)
    }

    fn input(&self, device: &Device) -> Qwen3VlInput {
        let (ids_shape, ids) = Self::i64(&self.inputs, "input_ids");
        let (_, grid) = Self::i64(&self.inputs, "image_grid_thw");
        let (px_shape, px) = Self::f32(&self.inputs, "pixel_values");
        Qwen3VlInput {
            input_ids: ids
                .chunks(ids_shape[1])
                .map(|r| r.iter().map(|&x| x as u32).collect())
                .collect(),
            valid: None,
            pixel_values: Some(Tensor::from_data(
                TensorData::new(px, [px_shape[0], px_shape[1]]),
                device,
            )),
            image_grid_thw: grid
                .chunks(3)
                .map(|g| [g[0] as usize, g[1] as usize, g[2] as usize])
                .collect(),
        }
    }
}

fn max_abs_diff(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}

fn values<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data().try_to_vec::<f32>().unwrap()
}

#[test]
fn rope_index_matches_hf() {
    let device = Device::flex();
    let model = Qwen3Vl::load(&fixture_dir(), &device).expect("load the tiny fixture");
    let fx = Fixture::load();
    let input = fx.input(&device);
    let positions = model.rope_index(&input).unwrap();
    let (shape, expected) = Fixture::i64(&fx.outputs, "position_ids");
    assert_eq!(shape, vec![3, 1, input.input_ids[0].len()]);
    let n = shape[2];
    for axis in 0..3 {
        assert_eq!(
            positions.ids[axis],
            expected[axis * n..(axis + 1) * n].to_vec(),
            "axis {axis}"
        );
    }
    // The property M-RoPE exists for: inside an image the H and W ids differ from T.
    assert_ne!(positions.ids[1], positions.ids[2]);
}

#[test]
fn hidden_states_match_hf() {
    let device = Device::flex();
    let model = Qwen3Vl::load(&fixture_dir(), &device).expect("load the tiny fixture");
    let fx = Fixture::load();
    let input = fx.input(&device);

    // Vision tower and DeepStack mergers against HF's get_image_features.
    let vision = model
        .vision
        .forward(input.pixel_values.clone().unwrap(), &input.image_grid_thw)
        .unwrap();
    let (_, image_embeds) = Fixture::f32(&fx.outputs, "image_embeds");
    let diff = max_abs_diff(&values(vision.image_embeds), &image_embeds);
    assert!(diff < 1e-4, "image embeds differ from HF by {diff}");
    assert_eq!(vision.deepstack_embeds.len(), 2);
    for (k, e) in vision.deepstack_embeds.into_iter().enumerate() {
        let (_, hf) = Fixture::f32(&fx.outputs, &format!("deepstack_{k}"));
        let diff = max_abs_diff(&values(e), &hf);
        assert!(
            diff < 1e-4,
            "DeepStack merger {k} differs from HF by {diff}"
        );
    }

    // Every text hidden state.
    let states = model.hidden_states(&input).unwrap();
    let (shape, hf) = Fixture::f32(&fx.outputs, "hidden_states");
    assert_eq!(states.len(), shape[0], "number of hidden states");
    let per = shape[1] * shape[2] * shape[3];
    for (l, state) in states.into_iter().enumerate() {
        assert_eq!(state.dims().to_vec(), shape[1..].to_vec());
        let expected = &hf[l * per..(l + 1) * per];
        let diff = max_abs_diff(&values(state), expected);
        let scale = expected.iter().map(|x| x.abs()).fold(0.0, f32::max);
        eprintln!("hidden state {l}: max abs diff to HF {diff:.2e} (values up to {scale:.2})");
        assert!(
            diff < 1e-4,
            "hidden state {l} differs from HF by {diff} (values up to {scale})"
        );
    }
}

#[test]
fn encoder_returns_the_selected_layers() {
    let device = Device::flex();
    let dir = fixture_dir();
    let encoder = Qwen3VlEncoder::try_from_dir(&dir, 2, &device).unwrap();
    let fx = Fixture::load();
    let input = fx.input(&device);
    let cond = encoder.encode(&input).unwrap();
    assert_eq!(cond.hidden_states.len(), 2);
    let all = encoder.backbone.hidden_states(&input).unwrap();
    for (l, h) in cond.hidden_states.into_iter().enumerate() {
        assert_eq!(h.dims(), [1, input.input_ids[0].len(), 64]);
        // Conditioning state l is the output of text layer l + 1.
        let diff = max_abs_diff(&values(h), &values(all[l + 1].clone()));
        assert!(
            diff == 0.0,
            "conditioning {l} is not layer {} output ({diff})",
            l + 1
        );
    }
}

#[test]
fn right_padding_leaves_real_tokens_unchanged() {
    // Causality plus the padding mask: appending padding must not change earlier states.
    let device = Device::flex();
    let model = Qwen3Vl::load(&fixture_dir(), &device).unwrap();
    let fx = Fixture::load();
    let input = fx.input(&device);
    let s = input.input_ids[0].len();
    let mut padded = input.clone();
    padded.input_ids[0].extend([0, 0, 0]);
    padded.valid = Some(vec![(0..s + 3).map(|i| i < s).collect()]);
    let a = model.hidden_states(&input).unwrap();
    let b = model.hidden_states(&padded).unwrap();
    for (l, (x, y)) in a.into_iter().zip(b).enumerate() {
        let y = y.narrow(1, 0, s);
        let diff = max_abs_diff(&values(x), &values(y));
        assert!(
            diff < 1e-5,
            "layer {l} changed by {diff} under right padding"
        );
    }
}

#[test]
fn bad_inputs_are_named() {
    let device = Device::flex();
    let model = Qwen3Vl::load(&fixture_dir(), &device).unwrap();
    let fx = Fixture::load();
    let good = fx.input(&device);

    let mut ids = good.clone();
    ids.input_ids[0][0] = 500;
    let e = model.hidden_states(&ids).unwrap_err().to_string();
    assert!(
        e.contains("input_ids") && e.contains("token 500") && e.contains("vocabulary of 128"),
        "{e}"
    );

    let mut px = good.clone();
    px.pixel_values = Some(px.pixel_values.unwrap().narrow(0, 0, 20));
    let e = model.hidden_states(&px).unwrap_err().to_string();
    assert!(
        e.contains("pixel_values") && e.contains("[20, 96]") && e.contains("[28, 96]"),
        "{e}"
    );

    let mut grid = good.clone();
    grid.image_grid_thw[1] = [1, 2, 5];
    let e = model.hidden_states(&grid).unwrap_err().to_string();
    assert!(
        e.contains("input_ids") || e.contains("image_grid_thw"),
        "{e}"
    );

    let mut missing = good;
    missing.pixel_values = None;
    let e = model.hidden_states(&missing).unwrap_err().to_string();
    assert!(e.contains("pixel_values") && e.contains("missing"), "{e}");
}

/// Copies the fixture to a temporary folder, lets `edit` break it, and returns the load error.
fn load_error(tag: &str, edit: impl FnOnce(&std::path::Path)) -> String {
    let dir = std::env::temp_dir().join(format!("odg-qwen3vl-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for f in ["config.json", "model.safetensors"] {
        std::fs::copy(fixture_dir().join(f), dir.join(f)).unwrap();
    }
    edit(&dir);
    let err = Qwen3Vl::load(&dir, &Device::flex())
        .map(|_| ())
        .unwrap_err()
        .to_string();
    std::fs::remove_dir_all(&dir).ok();
    err
}

fn rewrite_weights(dir: &std::path::Path, change: impl Fn(&str, Vec<usize>) -> Option<Vec<usize>>) {
    let bytes = std::fs::read(dir.join("model.safetensors")).unwrap();
    let st = SafeTensors::deserialize(&bytes).unwrap();
    let mut kept: Vec<(String, Vec<usize>, Vec<u8>)> = Vec::new();
    for (name, view) in st.tensors() {
        if let Some(shape) = change(&name, view.shape().to_vec()) {
            let n: usize = shape.iter().product();
            kept.push((name, shape, vec![0u8; 4 * n]));
        }
    }
    let views: Vec<(String, safetensors::tensor::TensorView)> = kept
        .iter()
        .map(|(n, s, d)| {
            (
                n.clone(),
                safetensors::tensor::TensorView::new(Dtype::F32, s.clone(), d).unwrap(),
            )
        })
        .collect();
    safetensors::serialize_to_file(views, None, &dir.join("model.safetensors")).unwrap();
}

#[test]
fn loader_errors_name_the_problem() {
    let e = load_error("missing", |d| {
        rewrite_weights(d, |n, s| {
            (!n.ends_with("layers.1.self_attn.k_norm.weight")).then_some(s)
        })
    });
    assert!(
        e.contains("model.language_model.layers.1.self_attn.k_norm.weight")
            && e.contains("missing"),
        "{e}"
    );

    let e = load_error("shape", |d| {
        rewrite_weights(d, |n, s| {
            Some(if n.ends_with("visual.merger.linear_fc2.weight") {
                vec![64, 63]
            } else {
                s
            })
        })
    });
    assert!(
        e.contains("model.visual.merger.linear_fc2.weight")
            && e.contains("[64, 63]")
            && e.contains("[64, 64]"),
        "{e}"
    );

    let e = load_error("noweights", |d| {
        std::fs::remove_file(d.join("model.safetensors")).unwrap()
    });
    assert!(
        e.contains("no weights") && e.contains("model.safetensors"),
        "{e}"
    );

    let e = load_error("truncated", |d| {
        let p = d.join("model.safetensors");
        let b = std::fs::read(&p).unwrap();
        std::fs::write(&p, &b[..b.len() / 2]).unwrap();
    });
    assert!(e.contains("invalid safetensors"), "{e}");

    let e = load_error("act", |d| {
        let p = d.join("config.json");
        let t = std::fs::read_to_string(&p)
            .unwrap()
            .replace("\"silu\"", "\"relu\"");
        std::fs::write(&p, t).unwrap();
    });
    assert!(
        e.contains("text_config.hidden_act") && e.contains("relu"),
        "{e}"
    );

    let e = load_error("section", |d| {
        let p = d.join("config.json");
        let t = std::fs::read_to_string(&p).unwrap();
        let t = t.replacen(
            "\"mrope_section\": [\n        4,",
            "\"mrope_section\": [\n        5,",
            1,
        );
        std::fs::write(&p, t).unwrap();
    });
    assert!(
        e.contains("mrope_section") && e.contains("[5, 2, 2]"),
        "{e}"
    );

    let e = load_error("json", |d| {
        std::fs::write(d.join("config.json"), "{ not json").unwrap()
    });
    assert!(
        e.contains("cannot parse") && e.contains("config.json"),
        "{e}"
    );
}

#[test]
fn config_mismatch_names_the_field() {
    let device = Device::flex();
    let arch = Qwen3VlArch::from_file(&fixture_dir().join("config.json")).unwrap();
    let mut config = arch.to_model_config(2, Some(fixture_dir()));
    config.num_key_value_heads = 4;
    let e = Qwen3VlEncoder::try_from_config(&config, &device)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("encoder.num_key_value_heads") && e.contains("is 4") && e.contains("says 2"),
        "{e}"
    );

    let mut config = arch.to_model_config(4, Some(fixture_dir()));
    let e = Qwen3VlEncoder::try_from_config(&config, &device)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("num_conditioning_layers") && e.contains("1..=3"),
        "{e}"
    );

    config.weights_dir = None;
    let e = Qwen3VlEncoder::try_from_config(&config, &device)
        .unwrap_err()
        .to_string();
    assert!(e.contains("weights_dir"), "{e}");

    // The paper config describes Qwen3-VL-4B, not the tiny checkpoint.
    let mut paper = crate::config::Qwen3VlConfig::qwen3_vl_4b();
    paper.weights_dir = Some(fixture_dir());
    let e = Qwen3VlEncoder::try_from_config(&paper, &device)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("encoder.vocab_size") && e.contains("151936"),
        "{e}"
    );
}

#[test]
fn patches_match_the_hf_processor() {
    let bytes = std::fs::read(fixture_dir().join("processor.safetensors"))
        .expect("processor fixture (run scripts/qwen3_vl_fixture.py)");
    let (shape, image) = Fixture::f32(&bytes, "image");
    let (pshape, expected) = Fixture::f32(&bytes, "patches");
    let arch = Qwen3VlArch::from_file(&fixture_dir().join("config.json")).unwrap();
    let patcher = processor::ImagePatcher::for_vision(&arch.vision);
    let (patches, grid) = patcher.patchify(&image, shape[1], shape[2]).unwrap();
    assert_eq!(grid, [1, 2, 4]);
    assert_eq!(pshape, vec![8, 96]);
    let diff = max_abs_diff(&patches, &expected);
    assert!(
        diff < 1e-6,
        "patches differ from the HF processor by {diff}"
    );

    let e = patcher.patchify(&image, 8, 12).unwrap_err().to_string();
    assert!(e.contains("8 x 12") && e.contains("multiples of 8"), "{e}");
    let e = patcher
        .patchify(&image[..100], 8, 16)
        .unwrap_err()
        .to_string();
    assert!(e.contains("100 values"), "{e}");
}

#[test]
fn left_padded_batch_matches_hf() {
    let device = Device::flex();
    let model = Qwen3Vl::load(&fixture_dir(), &device).unwrap();
    let bytes = std::fs::read(fixture_dir().join("batch.safetensors"))
        .expect("batch fixture (run scripts/qwen3_vl_fixture.py)");
    let (shape, ids) = Fixture::i64(&bytes, "input_ids");
    let (_, mask) = Fixture::i64(&bytes, "attention_mask");
    let (_, grid) = Fixture::i64(&bytes, "image_grid_thw");
    let (px_shape, px) = Fixture::f32(&bytes, "pixel_values");
    let (b, s) = (shape[0], shape[1]);
    let input = Qwen3VlInput {
        input_ids: ids
            .chunks(s)
            .map(|r| r.iter().map(|&x| x as u32).collect())
            .collect(),
        valid: Some(
            mask.chunks(s)
                .map(|r| r.iter().map(|&x| x == 1).collect())
                .collect(),
        ),
        pixel_values: Some(Tensor::from_data(
            TensorData::new(px, [px_shape[0], px_shape[1]]),
            &device,
        )),
        image_grid_thw: grid
            .chunks(3)
            .map(|g| [g[0] as usize, g[1] as usize, g[2] as usize])
            .collect(),
    };
    assert!(mask.contains(&0), "the fixture's second row is padded");

    let positions = model.rope_index(&input).unwrap();
    let (_, hf_pos) = Fixture::i64(&bytes, "position_ids");
    for axis in 0..3 {
        assert_eq!(
            positions.ids[axis],
            hf_pos[axis * b * s..(axis + 1) * b * s].to_vec(),
            "axis {axis}"
        );
    }

    let states = model.hidden_states(&input).unwrap();
    let (hshape, hf) = Fixture::f32(&bytes, "hidden_states");
    let d = hshape[3];
    assert_eq!(states.len(), hshape[0]);
    for (l, state) in states.into_iter().enumerate() {
        let ours = values(state);
        let theirs = &hf[l * b * s * d..(l + 1) * b * s * d];
        // Padding positions hold garbage on both sides: compare the valid ones.
        let mut diff = 0f32;
        for (p, &m) in mask.iter().enumerate() {
            if m == 1 {
                diff = diff.max(max_abs_diff(
                    &ours[p * d..(p + 1) * d],
                    &theirs[p * d..(p + 1) * d],
                ));
            }
        }
        assert!(
            diff < 1e-4,
            "batched hidden state {l} differs from HF by {diff} at valid positions"
        );
    }
}
