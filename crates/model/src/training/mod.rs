//! Training: flow-matching inputs, losses, the optimiser step and checkpoints.

pub mod checkpoint;
pub mod flow;
pub mod loss;
pub mod step;

pub use checkpoint::Checkpoint;
pub use step::{
    LossBreakdown, LossValues, OptimizerConfig, Trainer, TrainingBatch, predict_affordance,
    training_loss,
};
