//! # odg-sim
//!
//! MuJoCo scenes for the Shadow Hand plus one object, and the protocols that judge grasps
//! in them (see `docs/SIM.md`):
//! - [`Simulator::evaluate`] / [`Simulator::evaluate_batch`]: the paper's protocol (gravity
//!   on, 2 s, success when the object moves < 0.2 m; displacement in cm over successes) and the
//!   six-direction protocol in the manner of DexGraspBench (gravity off, ±x ±y ±z forces of
//!   the object's weight, < 5 cm and < 15° each), per grasp, deterministic, on all cores;
//! - [`Simulator::settle`]: 300 steps of position drive against the fixed object, returning
//!   the settled joints and the remaining penetration.
//!
//! Where to start: [`Simulator::try_new`] with an [`odg_core::Mesh`] and [`SimConfig::default`].
//! Scene assembly is in [`scene`] (the hand cut at the palm in [`hand_mjcf`], the object in
//! [`object`] and [`decompose`]); one MuJoCo state per worker is a [`rollout::Rollout`].

pub mod config;
pub mod decompose;
pub mod demo;
pub mod error;
pub mod fatal;
pub mod hand_mjcf;
pub mod object;
pub mod result;
pub mod rollout;
pub mod scene;
pub mod simulator;
#[cfg(test)]
mod tests;

pub use config::SimConfig;
pub use error::SimError;
pub use result::{
    BatchSummary, Direction, DirectionOutcome, GraspEvaluation, PaperOutcome, Protocol,
    SixDirOutcome,
};
pub use simulator::{SettleOutcome, Simulator};

/// Runs `f` on a rayon pool of `threads` workers (`None`: rayon's global pool, all cores), so
/// [`Simulator::evaluate_batch`] and [`Simulator::settle_batch`] inside it use that many.
/// Results do not depend on the number of threads.
pub fn run_on_threads<R: Send>(
    threads: Option<usize>,
    f: impl FnOnce() -> R + Send,
) -> Result<R, SimError> {
    match threads {
        None => Ok(f()),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n.max(1))
                .build()
                .map_err(|e| SimError::ThreadPool {
                    threads: n,
                    reason: e.to_string(),
                })?;
            Ok(pool.install(f))
        }
    }
}

#[cfg(test)]
mod link_smoke {
    /// libmujoco from scripts/setup links and steps a free body under gravity.
    #[test]
    fn libmujoco_loads_and_steps() {
        let xml = r#"<mujoco><worldbody><body pos="0 0 1"><freejoint/><geom size="0.1"/></body></worldbody></mujoco>"#;
        let model = mujoco_rs::wrappers::MjModel::from_xml_string(xml).expect("model");
        let mut data = model.make_data();
        for _ in 0..100 {
            data.step();
        }
        assert!(
            data.qpos()[2] < 1.0,
            "the body fell: z = {}",
            data.qpos()[2]
        );
    }
}
