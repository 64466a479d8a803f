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
//! | `reduced-scale[:F]` | reduced OpenDex-Scale | keep a seeded share `F` (default 10%) of the Scale examples ([`AblatedSetup::scale_fraction`], [`subsample`]) |
//! | `no-pretrained-text` | w/o pretrained VLM | the `minilm-views` text encoder starts from seeded random BERT weights (`TextInit::Random`, seed = the training seed) instead of all-MiniLM-L6-v2's; it stays frozen as in the default model |

use odg_model::config::{EncoderConfig, OdgModelConfig, TextInit};
use odg_train::config::TrainConfig;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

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
    /// `reduced-scale:F` with `F` outside (0, 1], or `:F` after another ablation.
    #[error("ablation {spec:?}: {reason}")]
    BadFraction { spec: String, reason: String },
}

/// One of the paper's ablations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Ablation {
    #[serde(rename = "no-affordance")]
    NoAffordanceGrounding,
    NoAlign,
    ReducedScale,
    NoPretrainedText,
}

/// An ablation as named on the command line: `no-affordance`, `no-align`,
/// `reduced-scale[:FRACTION]`, `no-pretrained-text`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AblationSpec {
    /// Which ablation.
    pub ablation: Ablation,
    /// Share of the Scale examples kept (`reduced-scale` only; [`REDUCED_SCALE_FRACTION`]
    /// when the name has no `:FRACTION`).
    pub scale_fraction: Option<f64>,
}

impl AblationSpec {
    /// Parses `NAME` or `reduced-scale:FRACTION` (0 < FRACTION <= 1).
    pub fn try_parse(s: &str) -> Result<Self, AblationError> {
        let (name, fraction) = match s.split_once(':') {
            Some((n, f)) => (n, Some(f)),
            None => (s, None),
        };
        let ablation = Ablation::try_parse(name)?;
        let scale_fraction = match (ablation, fraction) {
            (Ablation::ReducedScale, None) => Some(REDUCED_SCALE_FRACTION),
            (Ablation::ReducedScale, Some(f)) => {
                let v: f64 = f.trim().parse().map_err(|_| AblationError::BadFraction {
                    spec: s.into(),
                    reason: format!(
                        "{f:?} is not a number; expected a share in (0, 1], like reduced-scale:0.25"
                    ),
                })?;
                if !(v > 0.0 && v <= 1.0) {
                    return Err(AblationError::BadFraction {
                        spec: s.into(),
                        reason: format!(
                            "{v} is outside (0, 1]; expected the share of the Scale examples to keep"
                        ),
                    });
                }
                Some(v)
            }
            (_, Some(_)) => {
                return Err(AblationError::BadFraction {
                    spec: s.into(),
                    reason: "only reduced-scale takes a :FRACTION".into(),
                });
            }
            (_, None) => None,
        };
        Ok(AblationSpec {
            ablation,
            scale_fraction,
        })
    }

    /// The ablated setup ([`Ablation::apply`], with this spec's fraction).
    pub fn apply(
        &self,
        train: &TrainConfig,
        model: &OdgModelConfig,
    ) -> Result<AblatedSetup, AblationError> {
        let mut s = self.ablation.apply(train, model)?;
        if let Some(f) = self.scale_fraction {
            s.scale_fraction = f;
        }
        Ok(s)
    }

    /// The row label: the paper's, with the kept share for `reduced-scale`.
    pub fn label(&self) -> String {
        match self.scale_fraction {
            Some(f) => format!(
                "{} ({:.0}% of the examples)",
                self.ablation.paper_label(),
                f * 100.0
            ),
            None => self.ablation.paper_label().to_string(),
        }
    }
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
            Ablation::NoPretrainedText => match &mut s.model.encoder {
                EncoderConfig::MinilmViews(c) => {
                    c.text_init = TextInit::Random { seed: train.seed };
                }
                EncoderConfig::Qwen3Vl(_) => {
                    return Err(AblationError::Unsupported {
                        name: "no-pretrained-text",
                        reason: "implemented for the minilm-views encoder only (its text encoder gets \
                                 seeded random weights); this configuration uses qwen3-vl",
                    });
                }
            },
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
        let d = Ablation::try_parse("no-pretrained-text")
            .expect("name")
            .apply(&train, &model)
            .expect("applies");
        match &d.model.encoder {
            EncoderConfig::MinilmViews(c) => {
                assert_eq!(c.text_init, TextInit::Random { seed: train.seed })
            }
            other => panic!("encoder changed kind: {other:?}"),
        }
        assert_eq!(d.train, train);
        let mut reverted = d.model.clone();
        if let EncoderConfig::MinilmViews(c) = &mut reverted.encoder {
            c.text_init = TextInit::Pretrained;
        }
        assert_eq!(reverted, model, "only the text encoder's init changes");
        let e = Ablation::NoPretrainedText
            .apply(&train, &OdgModelConfig::paper())
            .expect_err("qwen3-vl");
        assert!(e.to_string().contains("qwen3-vl"), "{e}");
        let e = Ablation::try_parse("no-vlm").expect_err("unknown");
        assert!(
            e.to_string().contains("\"no-vlm\"") && e.to_string().contains("no-align"),
            "{e}"
        );
    }

    #[test]
    fn specs_parse_a_fraction_for_reduced_scale_only() {
        let train = TrainConfig::small();
        let model = OdgModelConfig::default();
        let r = AblationSpec::try_parse("reduced-scale").expect("default share");
        assert_eq!(r.scale_fraction, Some(REDUCED_SCALE_FRACTION));
        let q = AblationSpec::try_parse("reduced-scale:0.25").expect("share");
        assert_eq!(
            q.apply(&train, &model).expect("applies").scale_fraction,
            0.25
        );
        assert!(q.label().contains("25%"), "{}", q.label());
        let n = AblationSpec::try_parse("no-align").expect("name");
        assert_eq!((n.ablation, n.scale_fraction), (Ablation::NoAlign, None));
        assert_eq!(n.label(), "w/o OpenDex-Align alignment");
        for (bad, needle) in [
            ("reduced-scale:0", "outside (0, 1]"),
            ("reduced-scale:1.5", "outside (0, 1]"),
            ("reduced-scale:half", "not a number"),
            ("no-align:0.5", "only reduced-scale"),
            ("no-vlm:0.5", "unknown ablation"),
        ] {
            let e = AblationSpec::try_parse(bad).expect_err(bad);
            assert!(e.to_string().contains(needle), "{bad}: {e}");
        }
        for a in Ablation::ALL {
            assert_eq!(serde_json::to_value(a).expect("json"), a.name(), "{a:?}");
        }
        let json = serde_json::to_string(&q).expect("json");
        assert_eq!(
            serde_json::from_str::<AblationSpec>(&json).expect("back"),
            q,
            "{json}"
        );
        assert!(json.contains("\"reduced-scale\""), "{json}");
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
