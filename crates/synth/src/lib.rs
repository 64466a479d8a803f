//! # odg-synth
//!
//! OpenDex-Scale grasp synthesis: energy-based optimisation of the 31-D action
//! `[p, r6d, q]` with analytic gradients, filtered by simulation (see `docs/SYNTH.md`).
//!
//! Where to start:
//! - [`kinematics`]: the [`Kinematics`] trait and [`HandGeometry`] (what the energies need from
//!   a hand; the CLI adapts `odg-hand` to it);
//! - [`surface`]: the [`SurfaceQuery`] trait (signed distance) and a point grid;
//! - [`energy`]: the energy terms and [`energy::evaluate`], the gradient by the chain rule
//!   through the hand's point Jacobians.

pub mod adapters;
pub mod energy;
pub mod error;
pub mod init;
pub mod kinematics;
pub mod manifest;
pub mod merge;
pub mod optimize;
pub mod pipeline;
pub mod report;
pub mod run;
pub mod shard;
pub mod surface;
#[cfg(test)]
pub(crate) mod test_hand;

pub use energy::{EnergyTerms, EnergyWeights, Evaluation, SynthHand, SynthObject, evaluate};
pub use error::SynthError;
pub use kinematics::{HandGeometry, Kinematics, LinkPoint, LinkSphere, PalmFrame, PointJacobian};
pub use surface::{BoxSolid, PointGrid, SphereSolid, SurfaceQuery, SurfaceSample};
