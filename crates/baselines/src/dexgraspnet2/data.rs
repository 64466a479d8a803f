//! Training examples of DexGraspNet 2.0*, read from an `opendexgrasp dataset build` folder with
//! `odg-data` (the same rows the main model trains on), and the sentence embeddings of their
//! instructions.

use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use burn::prelude::*;
use burn::tensor::TensorData;
use odg_core::GraspAction;
use odg_data::Dataset;
use odg_model::model::encoder::text::InstructionEncoder;

use super::config::TEXT_EMBEDDING_DIM;
use super::error::{Dgn2Error, Result};

/// Instructions are cut to this many WordPiece tokens before MiniLM (as the main model's
/// default config does).
pub const MAX_TEXT_TOKENS: usize = 64;

/// One supervised example: an object cloud, an instruction and a grasp for it, and the grasp's
/// per-point contact labels (the graspness target).
#[derive(Debug, Clone, PartialEq)]
pub struct Dgn2Example {
    /// The object (for messages).
    pub object_id: String,
    /// `N × [x y z r g b]` flattened: metres in the object frame, part colours in [0, 1].
    pub points: Arc<Vec<f32>>,
    /// The instruction.
    pub instruction: String,
    /// The grasp (hand-root pose in the object frame + 22 joints).
    pub grasp: GraspAction,
    /// Soft contact labels in [0, 1], one per point (the dataset's per-grasp contact map).
    pub contact: Arc<Vec<f32>>,
}

impl Dgn2Example {
    /// Checks lengths and values; the error names the example and the field.
    pub fn validate(&self, index: usize, num_points: usize) -> Result<()> {
        let bad = |field: &str, reason: String| Dgn2Error::BadInput {
            what: format!("example {index} ({}) {field}", self.object_id),
            reason,
        };
        if self.points.len() != num_points * 6 {
            return Err(bad(
                "points",
                format!("{} values, expected {num_points} × 6", self.points.len()),
            ));
        }
        if let Some(i) = self.points.iter().position(|v| !v.is_finite()) {
            return Err(bad("points", format!("value {i} is {}", self.points[i])));
        }
        if self.contact.len() != num_points {
            return Err(bad(
                "contact",
                format!("{} labels, expected {num_points}", self.contact.len()),
            ));
        }
        if let Some(i) = self.contact.iter().position(|v| !(0.0..=1.0).contains(v)) {
            return Err(bad(
                "contact",
                format!("label {i} is {}, expected [0, 1]", self.contact[i]),
            ));
        }
        odg_train::batch::check_instruction(&self.instruction)
            .map_err(|r| bad("instruction", r))?;
        if let Some(i) = self.grasp.to_vec().iter().position(|v| !v.is_finite()) {
            return Err(bad("grasp", format!("value {i} is not finite")));
        }
        self.grasp
            .try_rotation()
            .map_err(|e| bad("grasp rotation", e.to_string()))?;
        Ok(())
    }
}

/// Examples of the rows of `split` (`train`, say): one per (grasp row, instruction). Points come
/// from the dataset's objects table (2048 per object, the order of the contact maps), coloured
/// by part with the built-in pool's part colours when the object is a pool object with the same
/// part names, else uniform grey 0.5.
///
/// Errors: [`Dgn2Error::NoTrainingData`] when no row of `split` has an instruction;
/// [`Dgn2Error::BadInput`] when a row's object is missing from the objects table or its contact
/// map has another length than the object's points.
pub fn examples_from_dataset(dataset: &Dataset, split: &str) -> Result<Vec<Dgn2Example>> {
    let pool = odg_objects::pool::ObjectPool::builtin();
    let mut clouds: HashMap<&str, Arc<Vec<f32>>> = HashMap::new();
    for o in &dataset.objects {
        let n = o.points.len() / 3;
        let colours: Vec<[f32; 3]> = match pool.asset(&o.object_id) {
            Ok(asset)
                if o.part_names.len() <= asset.parts.len()
                    && o.part_names
                        .iter()
                        .zip(&asset.parts)
                        .all(|(a, b)| *a == b.name) =>
            {
                o.part_ids
                    .iter()
                    .map(|&p| {
                        let c = asset
                            .parts
                            .get(p as usize)
                            .map_or([128; 3], |p| p.colour_rgb);
                        [
                            c[0] as f32 / 255.0,
                            c[1] as f32 / 255.0,
                            c[2] as f32 / 255.0,
                        ]
                    })
                    .collect()
            }
            _ => vec![[0.5; 3]; n],
        };
        let mut pts = Vec::with_capacity(n * 6);
        for i in 0..n {
            pts.extend(o.points[i * 3..i * 3 + 3].iter().map(|&v| v as f32));
            pts.extend(colours.get(i).copied().unwrap_or([0.5; 3]));
        }
        clouds.insert(o.object_id.as_str(), Arc::new(pts));
    }
    let mut out = Vec::new();
    for (r, row) in dataset.rows.iter().enumerate() {
        if row.split != split || row.instructions.is_empty() {
            continue;
        }
        let Some(points) = clouds.get(row.object_id.as_str()) else {
            return Err(Dgn2Error::BadInput {
                what: format!("{} row {r} object_id", dataset.dir.display()),
                reason: format!("{:?} is not in the objects table", row.object_id),
            });
        };
        if row.affordance.len() * 6 != points.len() {
            return Err(Dgn2Error::BadInput {
                what: format!(
                    "{} row {r} ({}) affordance",
                    dataset.dir.display(),
                    row.object_id
                ),
                reason: format!(
                    "{} labels for {} object points",
                    row.affordance.len(),
                    points.len() / 6
                ),
            });
        }
        let grasp = GraspAction::try_from_slice(
            &row.grasp,
            &format!("{} row {r} grasp", dataset.dir.display()),
        )
        .map_err(|e| Dgn2Error::BadInput {
            what: format!("{} row {r} grasp", dataset.dir.display()),
            reason: e.to_string(),
        })?;
        let contact = Arc::new(row.affordance.iter().map(|v| v.clamp(0.0, 1.0)).collect());
        for instruction in &row.instructions {
            out.push(Dgn2Example {
                object_id: row.object_id.clone(),
                points: points.clone(),
                instruction: instruction.clone(),
                grasp,
                contact: Arc::clone(&contact),
            });
        }
    }
    if out.is_empty() {
        return Err(Dgn2Error::NoTrainingData {
            path: dataset.dir.clone(),
            reason: format!(
                "no {split:?} row with an instruction among {} rows (annotate the shards before `dataset build`)",
                dataset.rows.len()
            ),
        });
    }
    Ok(out)
}

/// Opens a dataset folder and returns its `train` examples.
pub fn read_training_examples(dir: &Path) -> Result<Vec<Dgn2Example>> {
    let ds = Dataset::open(dir)?;
    examples_from_dataset(&ds, "train")
}

/// all-MiniLM-L6-v2 sentence embeddings (masked mean of the token states, L2-normalised: the
/// sentence-transformers pooling), cached per instruction. Stands in for the paper's CLIP text
/// encoder, as MiniLM stands in for the main model's language side.
#[derive(Debug)]
pub struct SentenceEncoder {
    encoder: InstructionEncoder,
    cache: HashMap<String, Vec<f32>>,
    device: Device,
}

impl SentenceEncoder {
    /// Loads MiniLM from `dir` (`odg_core::paths::minilm_dir()`; run `bash scripts/setup`).
    pub fn load(dir: &Path) -> Result<Self> {
        let device = Device::flex();
        Ok(Self {
            encoder: InstructionEncoder::load(dir, MAX_TEXT_TOKENS, &device)?,
            cache: HashMap::new(),
            device,
        })
    }

    /// The embedding of `text` (384 values, unit length).
    pub fn embed(&mut self, text: &str) -> &[f32] {
        if !self.cache.contains_key(text) {
            let (states, valid) = self.encoder.encode(&[text], &self.device);
            let [_, t, h] = states.dims();
            let s: Vec<f32> = states
                .into_data()
                .convert::<f32>()
                .try_to_vec()
                .expect("f32");
            let v: Vec<f32> = valid
                .into_data()
                .convert::<f32>()
                .try_to_vec()
                .expect("f32");
            let mut mean = vec![0f32; h];
            let count: f32 = v.iter().sum::<f32>().max(1e-9);
            for k in 0..t {
                for j in 0..h {
                    mean[j] += s[k * h + j] * v[k];
                }
            }
            mean.iter_mut().for_each(|m| *m /= count);
            let norm = mean.iter().map(|m| m * m).sum::<f32>().sqrt().max(1e-12);
            mean.iter_mut().for_each(|m| *m /= norm);
            self.cache.insert(text.to_string(), mean);
        }
        &self.cache[text]
    }

    /// Embeddings of `texts` as `[B, 384]` on `device`.
    pub fn batch(&mut self, texts: &[&str], device: &Device) -> Tensor<2> {
        let mut v = Vec::with_capacity(texts.len() * TEXT_EMBEDDING_DIM);
        for t in texts {
            v.extend_from_slice(self.embed(t));
        }
        Tensor::from_data(
            TensorData::new(v, [texts.len(), TEXT_EMBEDDING_DIM]),
            device,
        )
    }
}
