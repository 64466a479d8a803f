//! Training: flow-matching inputs, losses, the optimiser step and checkpoints.

pub mod checkpoint;
pub mod diagnostics;
pub mod flow;
pub mod loss;
pub mod step;

pub use checkpoint::Checkpoint;
pub use diagnostics::{FlowDiagnostics, TimeBin, flow_diagnostics, pool_diagnostics};
pub use step::{
    LossBreakdown, LossValues, OptimizerConfig, Trainer, TrainingBatch, predict_affordance,
    training_loss,
};
