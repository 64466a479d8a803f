//! The optimisation loop: Adam with a reduce-on-plateau schedule, best configuration kept.
//!
//! Per step: evaluate `E(x)` and `∂E/∂x`, keep `x` if it is the best so far, take an Adam
//! step. When the best energy has not improved by `plateau_min_improvement` (relative) for
//! `plateau_patience` steps, every learning rate is multiplied by `plateau_factor`; after
//! `max_reductions` reductions, or `max_steps` steps, the best configuration is returned.
//! Grasp `i` draws from its own ChaCha8 stream (seed, i), so results do not depend on threads.

use odg_core::GraspAction;
use odg_synth::SynthHand;
use odg_synth::kinematics::Kinematics;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::AffOptConfig;
use super::adam::Adam;
use super::energy::{AffOptTerms, Anchor, evaluate};
use super::init::initial_configuration;
use super::object::AffordanceObject;
use super::parametrization::CONFIG_DIM;
use crate::error::Result;

/// One optimised grasp.
#[derive(Clone, Debug, PartialEq)]
pub struct OptimizedGrasp {
    /// The initial action (object frame).
    pub initial: GraspAction,
    /// The lowest-energy action met.
    pub action: GraspAction,
    /// Terms at the initial and at the returned action.
    pub initial_terms: AffOptTerms,
    pub terms: AffOptTerms,
    /// Steps taken (≤ `max_steps`).
    pub steps: usize,
    /// Learning-rate reductions made.
    pub reductions: usize,
}

fn stream_seed(seed: u64, index: usize) -> u64 {
    // SplitMix64 of (seed, index).
    let mut z = seed ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Optimises grasp `index` of `object`.
pub fn optimize_one<K: Kinematics>(
    hand: &SynthHand<K>,
    anchors: &[Anchor],
    object: &AffordanceObject<'_>,
    config: &AffOptConfig,
    index: usize,
    seed: u64,
) -> Result<OptimizedGrasp> {
    let mut rng = ChaCha8Rng::seed_from_u64(stream_seed(seed, index));
    let (param, mut x) = initial_configuration(&hand.geometry, object, config, index, &mut rng);
    let eval = |x: &[f64; CONFIG_DIM]| {
        evaluate(
            hand,
            anchors,
            object,
            &config.weights,
            config.alignment_gamma,
            &param,
            x,
        )
    };
    let lr0: [f64; CONFIG_DIM] = std::array::from_fn(|k| match k {
        0..3 => config.learning_rate[0],
        3..6 => config.learning_rate[1],
        _ => config.learning_rate[2],
    });
    let mut scale = 1.0;
    let mut adam = Adam::new(config.adam_betas[0], config.adam_betas[1]);
    let x0 = x;
    let (initial_terms, _) = eval(&x)?;
    let mut best = (initial_terms, x);
    let mut plateau_best = initial_terms.total;
    let mut since = 0usize;
    let mut reductions = 0usize;
    let mut steps = 0usize;
    while steps < config.max_steps {
        let (terms, g) = eval(&x)?;
        if terms.total < best.0.total {
            best = (terms, x);
        }
        if terms.total < plateau_best - config.plateau_min_improvement * plateau_best.abs() {
            plateau_best = terms.total;
            since = 0;
        } else {
            since += 1;
            if since >= config.plateau_patience {
                reductions += 1;
                if reductions > config.max_reductions {
                    break;
                }
                scale *= config.plateau_factor;
                since = 0;
            }
        }
        let lr: [f64; CONFIG_DIM] = std::array::from_fn(|k| lr0[k] * scale);
        adam.step(&mut x, &g, &lr);
        steps += 1;
    }
    let (last, _) = eval(&x)?;
    if last.total < best.0.total {
        best = (last, x);
    }
    Ok(OptimizedGrasp {
        initial: param.to_action(&x0),
        action: param.to_action(&best.1),
        initial_terms,
        terms: best.0,
        steps,
        reductions: reductions.min(config.max_reductions),
    })
}

/// `n` grasps for `object`, in parallel, deterministic for `seed`.
pub fn optimize_grasps<K: Kinematics + Sync>(
    hand: &SynthHand<K>,
    anchors: &[Anchor],
    object: &AffordanceObject<'_>,
    config: &AffOptConfig,
    n: usize,
    seed: u64,
) -> Result<Vec<OptimizedGrasp>> {
    config.try_validate()?;
    (0..n)
        .into_par_iter()
        .map(|i| optimize_one(hand, anchors, object, config, i, seed))
        .collect()
}
