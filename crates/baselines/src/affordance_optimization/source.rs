//! [`AffOptSource`]: the baseline as a [`GraspSource`] over the trained model's predicted
//! affordance (same checkpoint, object points, views and instruction as the model's grasps).

use odg_core::grasp_file::ParsedGrasp;
use odg_core::math::Point3;
use odg_eval::run::GraspSource;
use odg_eval::samples::Sample;
use odg_geom::Solid;
use odg_hand::HandModel;
use odg_synth::SynthHand;

use super::AffOptConfig;
use super::energy::{Anchor, fingertip_anchors};
use super::object::AffordanceObject;
use super::optimize::optimize_grasps;
use crate::error::{BaselineError, Result};

struct CachedObject {
    id: String,
    input: odg_infer::ObjectInput,
    views: Vec<f32>,
    solid: Solid,
}

/// Affordance + Optimization over a checkpoint's predicted affordance.
pub struct AffOptSource {
    generator: odg_infer::Generator,
    hand: SynthHand<HandModel>,
    anchors: Vec<Anchor>,
    config: AffOptConfig,
    limits_rad: Vec<(f64, f64)>,
    squeeze: bool,
    cached: Option<CachedObject>,
}

impl std::fmt::Debug for AffOptSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AffOptSource")
            .field("checkpoint", &self.generator.dir)
            .field("config", &self.config)
            .finish_non_exhaustive()
    }
}

impl AffOptSource {
    /// Wraps a loaded checkpoint with the default Shadow Hand. With `squeeze`, each grasp's
    /// simulation squeeze target is the paper's squeezing refinement (as for the model).
    pub fn try_new(
        generator: odg_infer::Generator,
        config: AffOptConfig,
        squeeze: bool,
    ) -> Result<Self> {
        config.try_validate()?;
        let model = HandModel::try_shadow_default().map_err(|e| {
            BaselineError::Model(format!(
                "loading the Shadow Hand (run bash scripts/setup): {e}"
            ))
        })?;
        let limits_rad = model.joint_limits_rad().to_vec();
        let hand = odg_synth::adapters::hand::synth_hand(model)
            .map_err(|e| BaselineError::Model(format!("the hand's point sets: {e}")))?;
        let anchors = fingertip_anchors(&hand.geometry);
        Ok(AffOptSource {
            generator,
            hand,
            anchors,
            config,
            limits_rad,
            squeeze,
            cached: None,
        })
    }

    /// Predicted affordance, then `n` optimised grasps for one sample.
    pub fn grasps(
        &mut self,
        object_id: &str,
        instruction: &str,
        n: usize,
        seed: u64,
    ) -> Result<Vec<ParsedGrasp>> {
        if self.cached.as_ref().is_none_or(|c| c.id != object_id) {
            let input = odg_infer::ObjectInput::from_pool(object_id, self.generator.num_points())
                .map_err(|e| BaselineError::Model(e.to_string()))?;
            let views = odg_infer::render_views(&input, self.generator.view_size_px())
                .map_err(|e| BaselineError::Model(e.to_string()))?;
            let solid = odg_geom::try_solid(&input.mesh, object_id).map_err(|e| {
                BaselineError::BadObject {
                    object: object_id.into(),
                    reason: e.to_string(),
                }
            })?;
            self.cached = Some(CachedObject {
                id: object_id.into(),
                input,
                views,
                solid,
            });
        }
        let c = self.cached.as_ref().expect("filled above");
        let generated = self
            .generator
            .generate(&c.input, &c.views, instruction, 1, seed)
            .map_err(|e| BaselineError::Model(e.to_string()))?;
        let points: Vec<Point3> = c
            .input
            .points
            .iter()
            .map(|p| Point3::new(p[0] as f64, p[1] as f64, p[2] as f64))
            .collect();
        let affordance: Vec<f64> = generated.affordance.iter().map(|&a| a as f64).collect();
        let object =
            AffordanceObject::try_new(object_id, &c.solid, points, affordance, &self.config)?;
        let grasps = optimize_grasps(&self.hand, &self.anchors, &object, &self.config, n, seed)?;
        Ok(grasps
            .into_iter()
            .map(|g| ParsedGrasp {
                squeeze: self
                    .squeeze
                    .then(|| odg_infer::squeeze(&g.action, &self.limits_rad)),
                grasp: g.action,
                pregrasp: None,
            })
            .collect())
    }
}

impl GraspSource for AffOptSource {
    fn name(&self) -> String {
        format!(
            "affopt(steps={}):{}",
            self.config.max_steps,
            self.generator.dir.display()
        )
    }
    fn generate(
        &mut self,
        sample: &Sample,
        n: usize,
        seed: u64,
    ) -> std::result::Result<Vec<ParsedGrasp>, String> {
        self.grasps(&sample.object_id, &sample.instruction, n, seed)
            .map_err(|e| e.to_string())
    }
}
