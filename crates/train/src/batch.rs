//! Training examples and their assembly into [`odg_model::training::TrainingBatch`]es.

use std::collections::HashMap;
use std::sync::Arc;

use burn::prelude::*;
use burn::tensor::TensorData;
use odg_model::data::ActionNormalizer;
use odg_model::model::Observation;
use odg_model::model::encoder::qwen3_vl::Qwen3VlPrompter;
use odg_model::model::encoder::text::InstructionEncoder;
use odg_model::training::TrainingBatch;

use crate::error::{Result, TrainError};

/// Longest instruction accepted, in characters (MiniLM reads at most the config's token
/// limit; anything this long is not an instruction).
pub const MAX_INSTRUCTION_CHARS: usize = 2_000;

/// One supervised example: an observation of an object, an instruction and a grasp.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainingExample {
    /// The object (for reports).
    pub object_id: String,
    /// Coloured points `N × [x, y, z, r, g, b]` flattened; metres in the object frame, RGB in [0, 1].
    pub points: Arc<Vec<f32>>,
    /// Views `V × 3 × H × W` flattened, RGB in [0, 1].
    pub views: Arc<Vec<f32>>,
    /// The instruction.
    pub instruction: String,
    /// The 31-D grasp action (physical units: metres, 6D rotation, radians), object frame.
    pub action: Vec<f64>,
    /// Per-point affordance labels in [0, 1] (length `N`), when the data has them.
    pub affordance: Option<Vec<f32>>,
}

/// Shapes every example must have.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ExampleShape {
    /// Points `N`.
    pub num_points: usize,
    /// `[V, 3, H, W]`.
    pub views: [usize; 4],
    /// Action dimension (31).
    pub action_dim: usize,
}

/// Checks an instruction: non-empty after trimming, at most [`MAX_INSTRUCTION_CHARS`].
pub fn check_instruction(text: &str) -> std::result::Result<(), String> {
    if text.trim().is_empty() {
        return Err(
            "the instruction is empty; give a task such as \"pour water from the mug\"".into(),
        );
    }
    let n = text.chars().count();
    if n > MAX_INSTRUCTION_CHARS {
        return Err(format!(
            "the instruction has {n} characters; at most {MAX_INSTRUCTION_CHARS} are accepted"
        ));
    }
    Ok(())
}

impl TrainingExample {
    /// Checks lengths and values; the error names the example and the field.
    pub fn validate(&self, index: usize, stage: &str, shape: &ExampleShape) -> Result<()> {
        let bad = |what: &str, reason: String| TrainError::BadExample {
            index,
            what: format!("{stage} {} {what}", self.object_id),
            reason,
        };
        if self.points.len() != shape.num_points * 6 {
            return Err(bad(
                "points",
                format!(
                    "{} values, expected {} × 6",
                    self.points.len(),
                    shape.num_points
                ),
            ));
        }
        if let Some(i) = self.points.iter().position(|v| !v.is_finite()) {
            return Err(bad("points", format!("value {i} is {}", self.points[i])));
        }
        let nv: usize = shape.views.iter().product();
        if self.views.len() != nv {
            return Err(bad(
                "views",
                format!("{} values, expected {:?}", self.views.len(), shape.views),
            ));
        }
        check_instruction(&self.instruction).map_err(|r| bad("instruction", r))?;
        if self.action.len() != shape.action_dim {
            return Err(bad(
                "action",
                format!(
                    "{} values, expected {}",
                    self.action.len(),
                    shape.action_dim
                ),
            ));
        }
        if let Some(i) = self.action.iter().position(|v| !v.is_finite()) {
            return Err(bad("action", format!("value {i} is {}", self.action[i])));
        }
        if let Some(a) = &self.affordance {
            if a.len() != shape.num_points {
                return Err(bad(
                    "affordance",
                    format!("{} labels, expected {}", a.len(), shape.num_points),
                ));
            }
            if let Some(i) = a.iter().position(|v| !(0.0..=1.0).contains(v)) {
                return Err(bad(
                    "affordance",
                    format!("label {i} is {}, expected [0, 1]", a[i]),
                ));
            }
        }
        Ok(())
    }
}

/// What the model reads of an instruction: for `minilm-views`, MiniLM token states per
/// distinct instruction, computed once (MiniLM is frozen); for `qwen3-vl`, the chat prompt's
/// token ids (the backbone itself runs inside the model, with the views).
pub struct TextCache {
    source: InstructionSource,
}

enum InstructionSource {
    MiniLm {
        encoder: InstructionEncoder,
        device: Device,
        states: HashMap<String, (Vec<f32>, usize)>,
    },
    Qwen3Vl(Qwen3VlPrompter),
}

impl std::fmt::Debug for TextCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.source {
            InstructionSource::MiniLm { states, .. } => f
                .debug_struct("TextCache")
                .field("instructions", &states.len())
                .finish_non_exhaustive(),
            InstructionSource::Qwen3Vl(_) => f
                .debug_struct("TextCache")
                .field("prompter", &"qwen3-vl")
                .finish_non_exhaustive(),
        }
    }
}

impl TextCache {
    /// Wraps a MiniLM encoder living on `device` (a plain device: no gradient flows into
    /// MiniLM).
    pub fn new(encoder: InstructionEncoder, device: Device) -> Self {
        Self {
            source: InstructionSource::MiniLm {
                encoder,
                device,
                states: HashMap::new(),
            },
        }
    }

    /// Prompts for a `qwen3-vl` model ([`odg_model::model::OdgModel::prompter`]).
    pub fn qwen3_vl(prompter: Qwen3VlPrompter) -> Self {
        Self {
            source: InstructionSource::Qwen3Vl(prompter),
        }
    }

    /// Token states `[T × 384]` (flattened) and `T` of one instruction (MiniLM only).
    fn get(&mut self, text: &str) -> &(Vec<f32>, usize) {
        let InstructionSource::MiniLm {
            encoder,
            device,
            states,
        } = &mut self.source
        else {
            unreachable!("TextCache::get is only called for MiniLM sources")
        };
        if !states.contains_key(text) {
            let (h, _valid) = encoder.encode(&[text], device);
            let t = h.dims()[1];
            let v = h
                .into_data()
                .convert::<f32>()
                .try_into_vec::<f32>()
                .expect("MiniLM states to f32");
            states.insert(text.to_string(), (v, t));
        }
        &states[text]
    }

    /// `[B, T, 384]` states and `[B, T]` validity of a batch of instructions (zero-padded;
    /// MiniLM only).
    fn batch(&mut self, texts: &[&str], device: &Device) -> (Tensor<3>, Tensor<2>) {
        let parts: Vec<(Vec<f32>, usize)> = texts.iter().map(|t| self.get(t).clone()).collect();
        let t_max = parts.iter().map(|p| p.1).max().unwrap_or(1).max(1);
        let b = texts.len();
        let mut h = vec![0f32; b * t_max * 384];
        let mut valid = vec![0f32; b * t_max];
        for (i, (v, t)) in parts.iter().enumerate() {
            h[i * t_max * 384..i * t_max * 384 + t * 384].copy_from_slice(v);
            for j in 0..*t {
                valid[i * t_max + j] = 1.0;
            }
        }
        (
            Tensor::from_data(TensorData::new(h, [b, t_max, 384]), device),
            Tensor::from_data(TensorData::new(valid, [b, t_max]), device),
        )
    }
}

/// The observation of examples `idx` on `device`.
pub fn observation(
    examples: &[&TrainingExample],
    shape: &ExampleShape,
    text: &mut TextCache,
    device: &Device,
) -> Observation {
    let b = examples.len();
    let n = shape.num_points;
    let [v, c, h, w] = shape.views;
    let points: Vec<f32> = examples
        .iter()
        .flat_map(|e| e.points.iter().copied())
        .collect();
    let views: Vec<f32> = examples
        .iter()
        .flat_map(|e| e.views.iter().copied())
        .collect();
    let texts: Vec<&str> = examples.iter().map(|e| e.instruction.as_str()).collect();
    let points = Tensor::from_data(TensorData::new(points, [b, n, 6]), device);
    let views = Tensor::from_data(TensorData::new(views, [b, v, c, h, w]), device);
    if let InstructionSource::Qwen3Vl(prompter) = &text.source {
        return Observation::with_prompt(points, views, prompter.prompt(&texts));
    }
    let (text_hidden, text_valid) = text.batch(&texts, device);
    Observation {
        points,
        views,
        text_hidden,
        text_valid,
        qwen3_vl_prompt: None,
    }
}

/// A training batch: normalised actions, and affordance labels when every example has them.
pub fn training_batch(
    examples: &[&TrainingExample],
    shape: &ExampleShape,
    normalizer: &ActionNormalizer,
    text: &mut TextCache,
    device: &Device,
) -> TrainingBatch {
    let b = examples.len();
    let observation = observation(examples, shape, text, device);
    let actions: Vec<f32> = examples
        .iter()
        .flat_map(|e| normalizer.normalize(&e.action))
        .map(|v| v as f32)
        .collect();
    let affordance = examples.iter().all(|e| e.affordance.is_some()).then(|| {
        let m: Vec<f32> = examples
            .iter()
            .flat_map(|e| e.affordance.as_ref().expect("checked").iter().copied())
            .collect();
        Tensor::from_data(TensorData::new(m, [b, shape.num_points]), device)
    });
    TrainingBatch {
        observation,
        actions: Tensor::from_data(TensorData::new(actions, [b, shape.action_dim]), device),
        affordance,
    }
}
