//! Saved pair shape spaces, so a rerun reuses a pair's trained DeepSDF instead of training it
//! again (training is the slowest step of a pair).
//!
//! Two files per pair in the decoder folder (`OUT/decoders/` for `transfer`):
//! - `<category>__<size>.safetensors`: f32 tensors `layer<k>.weight` (`[d_in, d_out]`),
//!   `layer<k>.bias` (`[d_out]`) for k = 0..layers (the last one is the output layer), and
//!   `codes` (`[instances, latent_dim]`, the latent codes in the order of `instance_ids`);
//! - `<category>__<size>.json`: [`SavedDecoderMeta`] — format tag, instance ids, the
//!   coordinate normalisation, the final training loss, the reconstruction check's Chamfer
//!   distance per instance, and what it was trained from (seed and settings).
//!
//! A saved decoder is reused only when its instances, seed and settings equal the current
//! run's ([`TrainedFrom`], compared as their exact JSON text); otherwise it is trained again
//! and overwritten. Both files are written through `.part` files and renamed, the JSON last,
//! so a killed run never leaves a half-written decoder that looks finished.

use crate::deepsdf::{Decoder, DeepSdfConfig, Dense, Normalisation};
use crate::error::TransferError;
use crate::pipeline::{PairShapes, TransferConfig};
use crate::samples::SampleConfig;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Format tag of a saved decoder's JSON.
pub const DECODER_FORMAT: &str = "opendexgrasp-deepsdf/1";

/// What a pair's decoder was trained from; a saved decoder is reused only for an equal one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainedFrom {
    /// Instance ids, in code order.
    pub instance_ids: Vec<String>,
    /// Run seed.
    pub seed: u64,
    pub samples: SampleConfig,
    pub deepsdf: DeepSdfConfig,
    /// Grid cell of the reconstruction check, metres.
    pub reconstruction_cell_m: f64,
    /// Surface samples per shape for the Chamfer distance.
    pub chamfer_points: usize,
}

impl TrainedFrom {
    /// The settings of `config` for `instance_ids` and `seed`.
    pub fn new(instance_ids: &[String], config: &TransferConfig, seed: u64) -> Self {
        TrainedFrom {
            instance_ids: instance_ids.to_vec(),
            seed,
            samples: config.samples,
            deepsdf: config.deepsdf,
            reconstruction_cell_m: config.reconstruction_cell_m,
            chamfer_points: config.chamfer_points,
        }
    }

    fn key(&self) -> String {
        serde_json::to_string(self).expect("plain data")
    }
}

/// The JSON half of a saved decoder.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SavedDecoderMeta {
    /// [`DECODER_FORMAT`].
    pub format: String,
    /// File name of the tensors, beside this file.
    pub weights_file: String,
    pub latent_dim: usize,
    pub normalisation: Normalisation,
    /// Instance ids, in the order of the rows of `codes`.
    pub instance_ids: Vec<String>,
    /// `[d_in, d_out]` of each layer, input first.
    pub layer_shapes: Vec<[usize; 2]>,
    /// Final clamped-L1 training loss (normalised units).
    pub final_loss: f64,
    /// Reconstruction Chamfer distance per instance, metres.
    pub chamfer_m: BTreeMap<String, f64>,
    /// Seconds the training and the reconstruction check took.
    pub fit_seconds: f64,
    pub trained_from: TrainedFrom,
    /// `trained_from` as compact JSON text: the exact key a rerun compares (floats read back
    /// from JSON need not be bit-equal).
    pub trained_from_key: String,
}

/// What [`load_pair_shapes`] found.
#[derive(Debug)]
pub enum CachedShapes {
    /// A decoder trained from the same instances, seed and settings.
    Reused {
        shapes: PairShapes,
        fit_seconds: f64,
    },
    /// No saved decoder.
    Absent,
    /// A saved decoder from other instances, seed or settings (the reason says which).
    Stale(String),
}

fn paths(dir: &Path, stem: &str) -> (PathBuf, PathBuf) {
    (
        dir.join(format!("{stem}.json")),
        dir.join(format!("{stem}.safetensors")),
    )
}

fn corrupt(path: &Path, reason: impl std::fmt::Display) -> TransferError {
    TransferError::SavedDecoder {
        path: path.display().to_string(),
        reason: reason.to_string(),
    }
}

/// Saves `shapes` as `<dir>/<stem>.safetensors` + `<dir>/<stem>.json`.
pub fn save_pair_shapes(
    dir: &Path,
    stem: &str,
    shapes: &PairShapes,
    from: &TrainedFrom,
    fit_seconds: f64,
) -> Result<(), TransferError> {
    std::fs::create_dir_all(dir).map_err(|e| TransferError::io(dir, e))?;
    let (json_path, weights_path) = paths(dir, stem);
    let dec = &shapes.decoder;
    let le = |v: &[f32]| -> Vec<u8> { v.iter().flat_map(|x| x.to_le_bytes()).collect() };
    let mut tensors: Vec<(String, Vec<u8>, Vec<usize>)> = Vec::new();
    for (k, l) in dec.layers.iter().enumerate() {
        tensors.push((
            format!("layer{k}.weight"),
            le(&l.weight),
            vec![l.d_in, l.d_out],
        ));
        tensors.push((format!("layer{k}.bias"), le(&l.bias), vec![l.d_out]));
    }
    let codes: Vec<f32> = dec.codes.iter().flatten().copied().collect();
    tensors.push((
        "codes".into(),
        le(&codes),
        vec![dec.codes.len(), dec.latent_dim],
    ));
    let views: Vec<(String, safetensors::tensor::TensorView<'_>)> = tensors
        .iter()
        .map(|(name, bytes, shape)| {
            (
                name.clone(),
                safetensors::tensor::TensorView::new(safetensors::Dtype::F32, shape.clone(), bytes)
                    .expect("f32 view of matching length"),
            )
        })
        .collect();
    let tmp = PathBuf::from(format!("{}.part", weights_path.display()));
    safetensors::serialize_to_file(views, None, &tmp).map_err(|e| TransferError::io(&tmp, e))?;
    std::fs::rename(&tmp, &weights_path).map_err(|e| TransferError::io(&weights_path, e))?;
    let meta = SavedDecoderMeta {
        format: DECODER_FORMAT.into(),
        weights_file: weights_path
            .file_name()
            .expect("a file name")
            .to_string_lossy()
            .into_owned(),
        latent_dim: dec.latent_dim,
        normalisation: dec.normalisation,
        instance_ids: dec.instance_ids.clone(),
        layer_shapes: dec.layers.iter().map(|l| [l.d_in, l.d_out]).collect(),
        final_loss: dec.final_loss,
        chamfer_m: shapes.chamfer_m.clone(),
        fit_seconds,
        trained_from: from.clone(),
        trained_from_key: from.key(),
    };
    let tmp = PathBuf::from(format!("{}.part", json_path.display()));
    std::fs::write(
        &tmp,
        serde_json::to_string_pretty(&meta).expect("plain data"),
    )
    .map_err(|e| TransferError::io(&tmp, e))?;
    std::fs::rename(&tmp, &json_path).map_err(|e| TransferError::io(&json_path, e))
}

/// Loads the saved decoder of `stem` from `dir` if it was trained from `from`.
///
/// Errors (naming the file) when the files exist but are unreadable or inconsistent — a
/// damaged cache is not silently replaced; delete the two files to train again.
pub fn load_pair_shapes(
    dir: &Path,
    stem: &str,
    from: &TrainedFrom,
) -> Result<CachedShapes, TransferError> {
    let (json_path, weights_path) = paths(dir, stem);
    if !json_path.exists() {
        return Ok(CachedShapes::Absent);
    }
    let text = std::fs::read_to_string(&json_path).map_err(|e| TransferError::io(&json_path, e))?;
    let meta: SavedDecoderMeta = serde_json::from_str(&text).map_err(|e| corrupt(&json_path, e))?;
    if meta.format != DECODER_FORMAT {
        return Err(corrupt(
            &json_path,
            format!(
                "field `format` is {:?}, expected {DECODER_FORMAT:?}",
                meta.format
            ),
        ));
    }
    if meta.trained_from_key != from.key() {
        let why = if meta.trained_from.instance_ids != from.instance_ids {
            "other instances"
        } else if meta.trained_from.seed != from.seed {
            "another seed"
        } else {
            "other settings"
        };
        return Ok(CachedShapes::Stale(format!(
            "{} was trained from {why}",
            json_path.display()
        )));
    }
    let bytes = std::fs::read(&weights_path).map_err(|e| TransferError::io(&weights_path, e))?;
    let file = safetensors::SafeTensors::deserialize(&bytes)
        .map_err(|e| corrupt(&weights_path, format!("not a safetensors file: {e}")))?;
    let read = |name: &str, shape: &[usize]| -> Result<Vec<f32>, TransferError> {
        let v = file
            .tensor(name)
            .map_err(|e| corrupt(&weights_path, format!("tensor {name}: {e}")))?;
        if v.dtype() != safetensors::Dtype::F32 || v.shape() != shape {
            return Err(corrupt(
                &weights_path,
                format!(
                    "tensor {name} is {:?} {:?}, expected F32 {shape:?}",
                    v.dtype(),
                    v.shape()
                ),
            ));
        }
        Ok(v.data()
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect())
    };
    let expected_tensors = 2 * meta.layer_shapes.len() + 1;
    if file.len() != expected_tensors {
        return Err(corrupt(
            &weights_path,
            format!(
                "{} tensors, expected {expected_tensors} ({} layers and the codes)",
                file.len(),
                meta.layer_shapes.len()
            ),
        ));
    }
    let mut layers = Vec::new();
    for (k, [d_in, d_out]) in meta.layer_shapes.iter().copied().enumerate() {
        layers.push(Dense {
            d_in,
            d_out,
            weight: read(&format!("layer{k}.weight"), &[d_in, d_out])?,
            bias: read(&format!("layer{k}.bias"), &[d_out])?,
        });
    }
    let shape_ok = !layers.is_empty()
        && layers[0].d_in == meta.latent_dim + 3
        && layers.windows(2).all(|w| w[0].d_out == w[1].d_in)
        && layers.last().is_some_and(|l| l.d_out == 1);
    if !shape_ok {
        return Err(corrupt(
            &json_path,
            format!(
                "layer_shapes {:?} do not chain from latent_dim + 3 = {} to 1",
                meta.layer_shapes,
                meta.latent_dim + 3
            ),
        ));
    }
    let codes = read("codes", &[meta.instance_ids.len(), meta.latent_dim])?;
    let decoder = Decoder {
        latent_dim: meta.latent_dim,
        normalisation: meta.normalisation,
        instance_ids: meta.instance_ids.clone(),
        codes: codes.chunks(meta.latent_dim).map(|c| c.to_vec()).collect(),
        layers,
        final_loss: meta.final_loss,
    };
    Ok(CachedShapes::Reused {
        shapes: PairShapes {
            decoder,
            chamfer_m: meta.chamfer_m,
        },
        fit_seconds: meta.fit_seconds,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shapes() -> PairShapes {
        let layer = |d_in: usize, d_out: usize, k: f32| Dense {
            d_in,
            d_out,
            weight: (0..d_in * d_out).map(|i| k * i as f32 * 1e-3).collect(),
            bias: (0..d_out).map(|i| -k * i as f32).collect(),
        };
        PairShapes {
            decoder: Decoder {
                latent_dim: 2,
                normalisation: Normalisation {
                    centre_m: [0.01, -0.02, 0.03],
                    scale_per_m: 7.5,
                },
                instance_ids: vec!["can/001".into(), "can/005".into()],
                codes: vec![vec![0.1, -0.2], vec![0.3, 0.4]],
                layers: vec![layer(5, 4, 1.0), layer(4, 1, 2.0)],
                final_loss: 0.0016,
            },
            chamfer_m: BTreeMap::from([("can/001".into(), 0.0021), ("can/005".into(), 0.0023)]),
        }
    }

    #[test]
    fn a_saved_decoder_loads_back_equal_and_only_for_the_same_training() {
        let dir = tempfile::tempdir().unwrap();
        let s = shapes();
        let config = TransferConfig::default();
        let from = TrainedFrom::new(&s.decoder.instance_ids, &config, 7);
        save_pair_shapes(dir.path(), "can__small", &s, &from, 12.5).unwrap();
        match load_pair_shapes(dir.path(), "can__small", &from).unwrap() {
            CachedShapes::Reused {
                shapes,
                fit_seconds,
            } => {
                assert_eq!(shapes.decoder, s.decoder);
                assert_eq!(shapes.chamfer_m, s.chamfer_m);
                assert_eq!(fit_seconds, 12.5);
                let p = odg_core::math::Point3::new(0.01, 0.0, 0.02);
                assert_eq!(
                    shapes.decoder.evaluate(&[0.1, -0.2], &p),
                    s.decoder.evaluate(&[0.1, -0.2], &p)
                );
            }
            other => panic!("expected the saved decoder, got {other:?}"),
        }
        assert!(matches!(
            load_pair_shapes(dir.path(), "mug__small", &from).unwrap(),
            CachedShapes::Absent
        ));
        let other_seed = TrainedFrom::new(&s.decoder.instance_ids, &config, 8);
        match load_pair_shapes(dir.path(), "can__small", &other_seed).unwrap() {
            CachedShapes::Stale(why) => assert!(why.contains("another seed"), "{why}"),
            other => panic!("expected stale, got {other:?}"),
        }
        let mut steps = config.clone();
        steps.deepsdf.steps += 1;
        let other_cfg = TrainedFrom::new(&s.decoder.instance_ids, &steps, 7);
        assert!(matches!(
            load_pair_shapes(dir.path(), "can__small", &other_cfg).unwrap(),
            CachedShapes::Stale(_)
        ));
        // A damaged tensor file is an error naming it, not a silent retrain.
        std::fs::write(dir.path().join("can__small.safetensors"), b"garbage").unwrap();
        let e = load_pair_shapes(dir.path(), "can__small", &from)
            .unwrap_err()
            .to_string();
        assert!(e.contains("can__small.safetensors"), "{e}");
    }
}
