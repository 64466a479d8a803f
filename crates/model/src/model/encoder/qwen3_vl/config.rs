//! The architecture read from a Hugging Face Qwen3-VL `config.json`, and its mapping to (and
//! check against) the model-level [`Qwen3VlConfig`].
//!
//! Both the transformers >= 5 layout (`text_config.rope_parameters`) and the 4.57 layout that
//! Qwen3-VL-4B-Instruct ships (`text_config.rope_scaling` + `text_config.rope_theta`) are read.

use std::path::{Path, PathBuf};

use serde_json::Value;

use super::error::Qwen3VlError;
use crate::config::Qwen3VlConfig;

type Result<T> = std::result::Result<T, Qwen3VlError>;

/// Text-decoder settings (`text_config`).
#[derive(Debug, Clone, PartialEq)]
pub struct TextArch {
    /// Vocabulary size.
    pub vocab_size: usize,
    /// Hidden size `d`.
    pub hidden_size: usize,
    /// SwiGLU intermediate size.
    pub intermediate_size: usize,
    /// Decoder layers.
    pub num_hidden_layers: usize,
    /// Query heads.
    pub num_attention_heads: usize,
    /// Key/value heads (GQA groups).
    pub num_key_value_heads: usize,
    /// Head dimension (rotary over all of it).
    pub head_dim: usize,
    /// RMSNorm epsilon.
    pub rms_norm_eps: f64,
    /// RoPE base.
    pub rope_theta: f64,
    /// Rotary frequencies given to the T, H, W position axes (sums to `head_dim / 2`),
    /// interleaved as in Qwen3-VL (H at `1, 4, 7, …`, W at `2, 5, 8, …`, T elsewhere).
    pub mrope_section: [usize; 3],
    /// Whether q/k/v/o projections have biases (false for every Qwen3-VL release).
    pub attention_bias: bool,
}

/// Vision-tower settings (`vision_config`).
#[derive(Debug, Clone, PartialEq)]
pub struct VisionArch {
    /// Blocks.
    pub depth: usize,
    /// Hidden size.
    pub hidden_size: usize,
    /// MLP intermediate size.
    pub intermediate_size: usize,
    /// Attention heads.
    pub num_heads: usize,
    /// Input channels (3).
    pub in_channels: usize,
    /// Patch side, pixels.
    pub patch_size: usize,
    /// Frames per temporal patch (2; an image is repeated to fill it).
    pub temporal_patch_size: usize,
    /// Side of the patch-merge window (2: four patches make one text token).
    pub spatial_merge_size: usize,
    /// Width of the merged tokens (= the text hidden size).
    pub out_hidden_size: usize,
    /// Learned position embeddings (a square grid, resampled bilinearly to each image).
    pub num_position_embeddings: usize,
    /// Blocks whose outputs feed the DeepStack mergers (merger `k` is added after text layer `k`).
    pub deepstack_visual_indexes: Vec<usize>,
    /// Whether the block MLP uses the tanh GELU approximation (`gelu_pytorch_tanh`) or exact GELU.
    pub gelu_tanh: bool,
    /// 2-D rotary base.
    pub rope_theta: f64,
}

/// The whole architecture of one Hugging Face Qwen3-VL checkpoint.
#[derive(Debug, Clone, PartialEq)]
pub struct Qwen3VlArch {
    /// The text decoder.
    pub text: TextArch,
    /// The vision tower.
    pub vision: VisionArch,
    /// Placeholder token of one merged image patch.
    pub image_token_id: u32,
    /// Placeholder token of one merged video patch (videos are not supported by this port).
    pub video_token_id: u32,
    /// Whether the LM head is tied to the token embeddings (only affects parameter counts).
    pub tie_word_embeddings: bool,
}

struct Reader<'a> {
    path: &'a Path,
}

impl Reader<'_> {
    fn unsupported(
        &self,
        field: &str,
        value: impl std::fmt::Display,
        expected: &str,
    ) -> Qwen3VlError {
        Qwen3VlError::UnsupportedConfig {
            path: self.path.to_path_buf(),
            field: field.to_string(),
            value: value.to_string(),
            expected: expected.to_string(),
        }
    }

    fn get<'v>(&self, obj: &'v Value, section: &str, key: &str) -> Result<&'v Value> {
        obj.get(key)
            .filter(|v| !v.is_null())
            .ok_or_else(|| self.unsupported(&format!("{section}{key}"), "missing", "a value"))
    }

    fn usize(&self, obj: &Value, section: &str, key: &str) -> Result<usize> {
        let v = self.get(obj, section, key)?;
        v.as_u64().map(|x| x as usize).ok_or_else(|| {
            self.unsupported(&format!("{section}{key}"), v, "a non-negative integer")
        })
    }

    fn usize_or(&self, obj: &Value, section: &str, key: &str, default: usize) -> Result<usize> {
        if obj.get(key).is_none_or(Value::is_null) {
            Ok(default)
        } else {
            self.usize(obj, section, key)
        }
    }

    fn f64_or(&self, obj: &Value, section: &str, key: &str, default: f64) -> Result<f64> {
        match obj.get(key) {
            None | Some(Value::Null) => Ok(default),
            Some(v) => v
                .as_f64()
                .ok_or_else(|| self.unsupported(&format!("{section}{key}"), v, "a number")),
        }
    }

    fn str_or<'v>(&self, obj: &'v Value, key: &str, default: &'v str) -> &'v str {
        obj.get(key).and_then(Value::as_str).unwrap_or(default)
    }
}

impl Qwen3VlArch {
    /// Reads `path` (a Qwen3-VL `config.json`).
    ///
    /// Errors: [`Qwen3VlError::Io`], [`Qwen3VlError::Json`], and
    /// [`Qwen3VlError::UnsupportedConfig`] naming the field for a missing value or one this port
    /// does not implement.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| Qwen3VlError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let root: Value = serde_json::from_str(&text).map_err(|source| Qwen3VlError::Json {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_json(&root, path)
    }

    /// Reads an already parsed `config.json`; `path` only names the file in errors.
    pub fn from_json(root: &Value, path: &Path) -> Result<Self> {
        let r = Reader { path };
        let model_type = r.str_or(root, "model_type", "");
        if model_type != "qwen3_vl" {
            return Err(r.unsupported("model_type", format!("{model_type:?}"), "\"qwen3_vl\""));
        }
        let t = r.get(root, "", "text_config")?;
        let v = r.get(root, "", "vision_config")?;
        let ts = "text_config.";
        let vs = "vision_config.";

        let hidden_act = r.str_or(t, "hidden_act", "silu");
        if hidden_act != "silu" {
            return Err(r.unsupported("text_config.hidden_act", hidden_act, "\"silu\""));
        }
        // transformers >= 5: rope_parameters {rope_type, rope_theta, mrope_section}; 4.57:
        // rope_scaling {rope_type, mrope_section, mrope_interleaved} + rope_theta.
        let (rope, rope_field) = match (t.get("rope_parameters"), t.get("rope_scaling")) {
            (Some(p), _) if p.is_object() => (p, "text_config.rope_parameters"),
            (_, Some(s)) if s.is_object() => (s, "text_config.rope_scaling"),
            _ => {
                return Err(r.unsupported(
                    "text_config.rope_parameters",
                    "missing",
                    "an object with mrope_section (or rope_scaling)",
                ));
            }
        };
        let rope_type = rope
            .get("rope_type")
            .or_else(|| rope.get("type"))
            .and_then(Value::as_str)
            .unwrap_or("default");
        if rope_type != "default" {
            return Err(r.unsupported(
                &format!("{rope_field}.rope_type"),
                rope_type,
                "\"default\" (plain M-RoPE; no scaling)",
            ));
        }
        if rope.get("mrope_interleaved").and_then(Value::as_bool) == Some(false) {
            return Err(r.unsupported(
                &format!("{rope_field}.mrope_interleaved"),
                false,
                "true (Qwen3-VL interleaves the T/H/W frequencies)",
            ));
        }
        let rope_theta = match rope.get("rope_theta").and_then(Value::as_f64) {
            Some(x) => x,
            None => r.f64_or(t, ts, "rope_theta", 5_000_000.0)?,
        };
        let section_field = format!("{rope_field}.mrope_section");
        let section: Vec<usize> = rope
            .get("mrope_section")
            .and_then(Value::as_array)
            .map(|a| {
                a.iter()
                    .filter_map(|x| x.as_u64().map(|x| x as usize))
                    .collect()
            })
            .ok_or_else(|| r.unsupported(&section_field, "missing", "three integers [T, H, W]"))?;
        let num_attention_heads = r.usize(t, ts, "num_attention_heads")?;
        let hidden_size = r.usize(t, ts, "hidden_size")?;
        let head_dim = r.usize_or(t, ts, "head_dim", hidden_size / num_attention_heads.max(1))?;
        if section.len() != 3 || section.iter().sum::<usize>() != head_dim / 2 {
            return Err(r.unsupported(
                &section_field,
                format!("{section:?}"),
                &format!("three integers summing to head_dim / 2 = {}", head_dim / 2),
            ));
        }
        // Interleaving needs H and W frequencies at 1+3i and 2+3i below head_dim / 2.
        if 3 * section[1] > head_dim / 2 + 1 || 3 * section[2] > head_dim / 2 + 2 {
            return Err(r.unsupported(
                &section_field,
                format!("{section:?}"),
                "H and W sections of at most (head_dim / 2) / 3 frequencies each",
            ));
        }
        let num_key_value_heads = r.usize_or(t, ts, "num_key_value_heads", num_attention_heads)?;
        if num_attention_heads == 0
            || num_key_value_heads == 0
            || num_attention_heads % num_key_value_heads != 0
        {
            return Err(r.unsupported(
                "text_config.num_key_value_heads",
                num_key_value_heads,
                &format!("a non-zero divisor of num_attention_heads = {num_attention_heads}"),
            ));
        }
        let text = TextArch {
            vocab_size: r.usize(t, ts, "vocab_size")?,
            hidden_size,
            intermediate_size: r.usize(t, ts, "intermediate_size")?,
            num_hidden_layers: r.usize(t, ts, "num_hidden_layers")?,
            num_attention_heads,
            num_key_value_heads,
            head_dim,
            rms_norm_eps: r.f64_or(t, ts, "rms_norm_eps", 1e-6)?,
            rope_theta,
            mrope_section: [section[0], section[1], section[2]],
            attention_bias: t
                .get("attention_bias")
                .and_then(Value::as_bool)
                .unwrap_or(false),
        };

        let vision_act = r.str_or(v, "hidden_act", "gelu_pytorch_tanh");
        let gelu_tanh = match vision_act {
            "gelu_pytorch_tanh" => true,
            "gelu" => false,
            other => {
                return Err(r.unsupported(
                    "vision_config.hidden_act",
                    other,
                    "\"gelu_pytorch_tanh\" or \"gelu\"",
                ));
            }
        };
        let vision_rope_theta = match v.get("rope_parameters").and_then(|p| p.get("rope_theta")) {
            Some(x) => x.as_f64().ok_or_else(|| {
                r.unsupported("vision_config.rope_parameters.rope_theta", x, "a number")
            })?,
            None => 10_000.0,
        };
        let num_position_embeddings = r.usize(v, vs, "num_position_embeddings")?;
        let side = (num_position_embeddings as f64).sqrt().round() as usize;
        if side * side != num_position_embeddings || side < 2 {
            return Err(r.unsupported(
                "vision_config.num_position_embeddings",
                num_position_embeddings,
                "a square number of at least 4 (a square learned grid)",
            ));
        }
        let vision_hidden = r.usize(v, vs, "hidden_size")?;
        let num_heads = r.usize(v, vs, "num_heads")?;
        if num_heads == 0 || vision_hidden % num_heads != 0 || (vision_hidden / num_heads) % 4 != 0
        {
            return Err(r.unsupported(
                "vision_config.num_heads",
                num_heads,
                &format!(
                    "a divisor of hidden_size = {vision_hidden} with a head dimension divisible by 4"
                ),
            ));
        }
        let depth = r.usize(v, vs, "depth")?;
        let deepstack: Vec<usize> = match v.get("deepstack_visual_indexes") {
            Some(Value::Array(a)) => a
                .iter()
                .map(|x| {
                    x.as_u64()
                        .map(|x| x as usize)
                        .filter(|&x| x < depth)
                        .ok_or_else(|| {
                            r.unsupported(
                                "vision_config.deepstack_visual_indexes",
                                x,
                                &format!("block indices below depth = {depth}"),
                            )
                        })
                })
                .collect::<Result<_>>()?,
            _ => {
                return Err(r.unsupported(
                    "vision_config.deepstack_visual_indexes",
                    "missing",
                    "a list of block indices",
                ));
            }
        };
        if deepstack.len() > text.num_hidden_layers {
            return Err(r.unsupported(
                "vision_config.deepstack_visual_indexes",
                format!("{deepstack:?}"),
                "no more entries than text layers",
            ));
        }
        let vision = VisionArch {
            depth,
            hidden_size: vision_hidden,
            intermediate_size: r.usize(v, vs, "intermediate_size")?,
            num_heads,
            in_channels: r.usize_or(v, vs, "in_channels", 3)?,
            patch_size: r.usize(v, vs, "patch_size")?,
            temporal_patch_size: r.usize_or(v, vs, "temporal_patch_size", 2)?,
            spatial_merge_size: r.usize_or(v, vs, "spatial_merge_size", 2)?,
            out_hidden_size: r.usize(v, vs, "out_hidden_size")?,
            num_position_embeddings,
            deepstack_visual_indexes: deepstack,
            gelu_tanh,
            rope_theta: vision_rope_theta,
        };
        if vision.out_hidden_size != text.hidden_size {
            return Err(r.unsupported(
                "vision_config.out_hidden_size",
                vision.out_hidden_size,
                &format!("text_config.hidden_size = {}", text.hidden_size),
            ));
        }
        let token = |key: &str, default: usize| -> Result<u32> {
            let id = r.usize_or(root, "", key, default)?;
            u32::try_from(id).map_err(|_| r.unsupported(key, id, "a token id below 2^32"))
        };
        Ok(Self {
            image_token_id: token("image_token_id", 151_655)?,
            video_token_id: token("video_token_id", 151_656)?,
            tie_word_embeddings: root
                .get("tie_word_embeddings")
                .or_else(|| t.get("tie_word_embeddings"))
                .and_then(Value::as_bool)
                .unwrap_or(false),
            text,
            vision,
        })
    }

    /// The model-level config this checkpoint corresponds to, taking the outputs of text layers
    /// `1..=num_conditioning_layers` as conditioning.
    pub fn to_model_config(
        &self,
        num_conditioning_layers: usize,
        weights_dir: Option<PathBuf>,
    ) -> Qwen3VlConfig {
        Qwen3VlConfig {
            vocab_size: self.text.vocab_size,
            hidden_size: self.text.hidden_size,
            intermediate_size: self.text.intermediate_size,
            num_hidden_layers: self.text.num_hidden_layers,
            num_attention_heads: self.text.num_attention_heads,
            num_key_value_heads: self.text.num_key_value_heads,
            head_dim: self.text.head_dim,
            tie_word_embeddings: self.tie_word_embeddings,
            vision_depth: self.vision.depth,
            vision_hidden_size: self.vision.hidden_size,
            vision_intermediate_size: self.vision.intermediate_size,
            vision_patch_size: self.vision.patch_size,
            vision_temporal_patch_size: self.vision.temporal_patch_size,
            vision_spatial_merge_size: self.vision.spatial_merge_size,
            vision_num_position_embeddings: self.vision.num_position_embeddings,
            deepstack_visual_indexes: self.vision.deepstack_visual_indexes.clone(),
            num_conditioning_layers,
            weights_dir,
            ..Qwen3VlConfig::qwen3_vl_4b()
        }
    }

    /// Checks that `config` describes this checkpoint, field by field (all but `weights_dir`),
    /// and that `num_conditioning_layers` is in `1..=num_hidden_layers`.
    ///
    /// Errors: [`Qwen3VlError::ConfigMismatch`] naming the first differing field.
    pub fn check(&self, config: &Qwen3VlConfig, path: &Path) -> Result<()> {
        let file = self.to_model_config(config.num_conditioning_layers, config.weights_dir.clone());
        let mismatch = |field: &str, ours: String, theirs: String| Qwen3VlError::ConfigMismatch {
            path: path.to_path_buf(),
            field: field.to_string(),
            in_model_config: ours,
            in_file: theirs,
        };
        macro_rules! same {
            ($($f:ident),*) => {$(
                if config.$f != file.$f {
                    return Err(mismatch(stringify!($f), format!("{:?}", config.$f), format!("{:?}", file.$f)));
                }
            )*};
        }
        same!(
            vocab_size,
            hidden_size,
            intermediate_size,
            num_hidden_layers,
            num_attention_heads,
            num_key_value_heads,
            head_dim,
            tie_word_embeddings,
            vision_depth,
            vision_hidden_size,
            vision_intermediate_size,
            vision_patch_size,
            vision_temporal_patch_size,
            vision_spatial_merge_size,
            vision_num_position_embeddings,
            deepstack_visual_indexes
        );
        if config.num_conditioning_layers == 0
            || config.num_conditioning_layers > self.text.num_hidden_layers
        {
            return Err(mismatch(
                "num_conditioning_layers",
                config.num_conditioning_layers.to_string(),
                format!("1..={} text layers", self.text.num_hidden_layers),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The layout of Qwen3-VL-4B-Instruct's `config.json` (transformers 4.57: `rope_scaling`
    /// + an integer `rope_theta`; the vision `model_type` of early checkpoints).
    const QWEN3_VL_4B_CONFIG: &str = r#"{
      "architectures": ["Qwen3VLForConditionalGeneration"],
      "image_token_id": 151655, "model_type": "qwen3_vl",
      "text_config": {
        "attention_bias": false, "attention_dropout": 0.0, "bos_token_id": 151643,
        "dtype": "bfloat16", "eos_token_id": 151645, "head_dim": 128, "hidden_act": "silu",
        "hidden_size": 2560, "initializer_range": 0.02, "intermediate_size": 9728,
        "max_position_embeddings": 262144, "model_type": "qwen3_vl_text",
        "num_attention_heads": 32, "num_hidden_layers": 36, "num_key_value_heads": 8,
        "rms_norm_eps": 1e-06,
        "rope_scaling": {"mrope_interleaved": true, "mrope_section": [24, 20, 20], "rope_type": "default"},
        "rope_theta": 5000000, "tie_word_embeddings": true, "use_cache": true, "vocab_size": 151936
      },
      "tie_word_embeddings": true, "transformers_version": "4.57.0.dev0", "video_token_id": 151656,
      "vision_config": {
        "deepstack_visual_indexes": [5, 11, 17], "depth": 24, "hidden_act": "gelu_pytorch_tanh",
        "hidden_size": 1024, "in_channels": 3, "initializer_range": 0.02, "intermediate_size": 4096,
        "model_type": "qwen3_vl", "num_heads": 16, "num_position_embeddings": 2304,
        "out_hidden_size": 2560, "patch_size": 16, "spatial_merge_size": 2, "temporal_patch_size": 2
      },
      "vision_end_token_id": 151653, "vision_start_token_id": 151652
    }"#;

    #[test]
    fn the_4b_config_layout_is_read_and_matches_the_paper_config() {
        let path = Path::new("Qwen3-VL-4B-Instruct/config.json");
        let root: Value = serde_json::from_str(QWEN3_VL_4B_CONFIG).unwrap();
        let arch = Qwen3VlArch::from_json(&root, path).unwrap();
        assert_eq!(arch.text.mrope_section, [24, 20, 20]);
        assert_eq!(arch.text.rope_theta, 5_000_000.0);
        assert_eq!(arch.vision.rope_theta, 10_000.0);
        assert!(arch.vision.gelu_tanh && arch.tie_word_embeddings);
        arch.check(&Qwen3VlConfig::qwen3_vl_4b(), path).unwrap();
        assert_eq!(arch.to_model_config(18, None), Qwen3VlConfig::qwen3_vl_4b());
    }

    #[test]
    fn unsupported_values_name_the_field() {
        let path = Path::new("config.json");
        let with = |edit: &dyn Fn(&mut Value)| {
            let mut root: Value = serde_json::from_str(QWEN3_VL_4B_CONFIG).unwrap();
            edit(&mut root);
            Qwen3VlArch::from_json(&root, path).unwrap_err().to_string()
        };
        let e = with(&|r| r["text_config"]["rope_scaling"]["rope_type"] = "yarn".into());
        assert!(
            e.contains("text_config.rope_scaling.rope_type") && e.contains("yarn"),
            "{e}"
        );
        let e = with(&|r| r["text_config"]["rope_scaling"]["mrope_interleaved"] = false.into());
        assert!(e.contains("mrope_interleaved"), "{e}");
        let e = with(&|r| r["model_type"] = "qwen2_5_vl".into());
        assert!(e.contains("model_type") && e.contains("qwen2_5_vl"), "{e}");
        let e =
            with(&|r| r["vision_config"]["deepstack_visual_indexes"] = serde_json::json!([5, 30]));
        assert!(
            e.contains("deepstack_visual_indexes") && e.contains("below depth = 24"),
            "{e}"
        );
        let e = with(&|r| r["vision_config"]["num_position_embeddings"] = 2300.into());
        assert!(
            e.contains("num_position_embeddings") && e.contains("square"),
            "{e}"
        );
        let e = with(&|r| {
            r["text_config"]
                .as_object_mut()
                .unwrap()
                .remove("hidden_size");
        });
        assert!(
            e.contains("text_config.hidden_size") && e.contains("missing"),
            "{e}"
        );
        let e = with(&|r| r["text_config"]["num_key_value_heads"] = 7.into());
        assert!(
            e.contains("num_key_value_heads") && e.contains("divisor"),
            "{e}"
        );
    }
}
