//! The paper's ablations (Table 3) as modifications of a training setup.
//!
//! `opendexgrasp train` (odg-train's CLI) applies one with [`Ablation::apply`]; each ablated
//! checkpoint is then evaluated like the default model and its folder given to `eval report`,
//! whose ablation table pools the four splits (docs/EVAL.md).
//!
//! | name | paper | change |
//! |---|---|---|
//! | `no-affordance` | w/o affordance grounding | `loss.affordance_weight = 0` and the affordance decoder's learning rate 0 (the head is never trained) |
//! | `no-align` | w/o OpenDex-Align alignment | `alignment.steps = 0` (coverage stage only) |
//! | `reduced-scale` | reduced OpenDex-Scale | keep a seeded 10% of the Scale examples ([`AblatedSetup::scale_fraction`], [`subsample`]) |
//! | `no-pretrained-text` | w/o pretrained VLM | not available: the model always loads the pretrained MiniLM weights; refused with [`AblationError::Unsupported`] |

use odg_model::config::OdgModelConfig;
use odg_train::config::TrainConfig;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

/// Share of the OpenDex-Scale examples kept by `reduced-scale` (the paper gives no figure).
pub const REDUCED_SCALE_FRACTION: f64 = 0.1;

/// Why an ablation could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum AblationError {
    /// The name is not one of the four. Fix: pass one of those listed.
    #[error(
        "unknown ablation {0:?}: expected no-affordance, no-align, reduced-scale or no-pretrained-text"
    )]
    Unknown(String),
    /// The ablation needs something the model does not have. Fix: see the reason.
    #[error("ablation {name}: {reason}")]
    Unsupported {
        name: &'static str,
        reason: &'static str,
    },
}

/// One of the paper's ablations.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ablation {
    NoAffordanceGrounding,
    NoAlign,
    ReducedScale,
    NoPretrainedText,
}

/// A training setup after an ablation.
#[derive(Clone, Debug, PartialEq)]
pub struct AblatedSetup {
    pub train: TrainConfig,
    pub model: OdgModelConfig,
    /// Share of the Scale examples to train on (1 unless `reduced-scale`).
    pub scale_fraction: f64,
}

impl Ablation {
    /// The four, in the paper's table order.
    pub const ALL: [Ablation; 4] = [
        Ablation::NoAffordanceGrounding,
        Ablation::NoAlign,
        Ablation::ReducedScale,
        Ablation::NoPretrainedText,
    ];

    /// Parses `no-affordance`, `no-align`, `reduced-scale`, `no-pretrained-text`.
    pub fn try_parse(s: &str) -> Result<Self, AblationError> {
        Ablation::ALL
            .into_iter()
            .find(|a| a.name() == s)
            .ok_or_else(|| AblationError::Unknown(s.into()))
    }

    /// The CLI name.
    pub fn name(self) -> &'static str {
        match self {
            Ablation::NoAffordanceGrounding => "no-affordance",
            Ablation::NoAlign => "no-align",
            Ablation::ReducedScale => "reduced-scale",
            Ablation::NoPretrainedText => "no-pretrained-text",
        }
    }

    /// The row label of the paper's table.
    pub fn paper_label(self) -> &'static str {
        match self {
            Ablation::NoAffordanceGrounding => "w/o affordance grounding",
            Ablation::NoAlign => "w/o OpenDex-Align alignment",
            Ablation::ReducedScale => "reduced OpenDex-Scale scale",
            Ablation::NoPretrainedText => "w/o pretrained VLM (text encoder)",
        }
    }

    /// The ablated setup (see the module table).
    pub fn apply(
        self,
        train: &TrainConfig,
        model: &OdgModelConfig,
    ) -> Result<AblatedSetup, AblationError> {
        let mut s = AblatedSetup {
            train: train.clone(),
            model: model.clone(),
            scale_fraction: 1.0,
        };
        match self {
            Ablation::NoAffordanceGrounding => {
                s.model.loss.affordance_weight = 0.0;
                s.train.learning_rates.affordance_decoder = 0.0;
            }
            Ablation::NoAlign => s.train.alignment.steps = 0,
            Ablation::ReducedScale => s.scale_fraction = REDUCED_SCALE_FRACTION,
            Ablation::NoPretrainedText => {
                return Err(AblationError::Unsupported {
                    name: "no-pretrained-text",
                    reason: "odg-model's minilm-views encoder always loads the pretrained all-MiniLM-L6-v2 \
                             weights; a randomly initialised text encoder is not implemented, so this \
                             ablation cannot be trained",
                });
            }
        }
        Ok(s)
    }
}

/// Indices of the examples a `fraction` keeps out of `n` (seeded shuffle, at least 1 when
/// `n > 0`, returned sorted).
pub fn subsample(n: usize, fraction: f64, seed: u64) -> Vec<usize> {
    let keep = ((n as f64 * fraction.clamp(0.0, 1.0)).round() as usize).clamp(n.min(1), n);
    let mut idx: Vec<usize> = (0..n).collect();
    idx.shuffle(&mut ChaCha8Rng::seed_from_u64(seed));
    idx.truncate(keep);
    idx.sort_unstable();
    idx
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_ablation_changes_exactly_its_setting() {
        let train = TrainConfig::small();
        let model = OdgModelConfig::default();
        let a = Ablation::try_parse("no-affordance")
            .expect("name")
            .apply(&train, &model)
            .expect("applies");
        assert_eq!(a.model.loss.affordance_weight, 0.0);
        assert_eq!(a.train.learning_rates.affordance_decoder, 0.0);
        assert_eq!(a.train.alignment, train.alignment);
        let b = Ablation::try_parse("no-align")
            .expect("name")
            .apply(&train, &model)
            .expect("applies");
        assert_eq!(b.train.alignment.steps, 0);
        assert_eq!(b.train.coverage, train.coverage);
        assert_eq!(b.model, model);
        let c = Ablation::try_parse("reduced-scale")
            .expect("name")
            .apply(&train, &model)
            .expect("applies");
        assert_eq!(
            (c.train.clone(), c.model.clone()),
            (train.clone(), model.clone())
        );
        assert!((c.scale_fraction - REDUCED_SCALE_FRACTION).abs() < 1e-12);
        let e = Ablation::try_parse("no-pretrained-text")
            .expect("name")
            .apply(&train, &model)
            .expect_err("unsupported");
        assert!(e.to_string().contains("not implemented"), "{e}");
        let e = Ablation::try_parse("no-vlm").expect_err("unknown");
        assert!(
            e.to_string().contains("\"no-vlm\"") && e.to_string().contains("no-align"),
            "{e}"
        );
    }

    #[test]
    fn subsample_is_seeded_sized_and_sorted() {
        let a = subsample(1000, 0.1, 3);
        assert_eq!(a.len(), 100);
        assert!(a.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(a, subsample(1000, 0.1, 3));
        assert_ne!(a, subsample(1000, 0.1, 4));
        assert_eq!(subsample(5, 0.01, 0).len(), 1);
        assert!(subsample(0, 0.5, 0).is_empty());
    }
}
