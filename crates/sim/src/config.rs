//! Typed settings of scenes and protocols, with documented defaults.
//!
//! The physics defaults follow DexGraspBench (timestep 4 ms, implicit-fast integrator,
//! elliptic cones, impratio 10, 2 no-slip iterations; see `../shared/peer/dexgraspbench-example/README.md`)
//! and are used for every protocol, so the paper's test and the six-direction test differ
//! only in gravity, forces and thresholds.

use crate::error::SimError;
use serde::{Deserialize, Serialize};

/// Everything a [`crate::Simulator`] needs besides the hand and the object.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimConfig {
    pub physics: PhysicsConfig,
    pub object: ObjectConfig,
    pub drive: DriveConfig,
    pub paper: PaperProtocolConfig,
    pub six_dir: SixDirProtocolConfig,
    pub settle: SettleConfig,
}

/// MuJoCo's numerical integrator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    Euler,
    Rk4,
    Implicit,
    ImplicitFast,
}

impl Integrator {
    pub(crate) fn mjcf(self) -> &'static str {
        match self {
            Integrator::Euler => "Euler",
            Integrator::Rk4 => "RK4",
            Integrator::Implicit => "implicit",
            Integrator::ImplicitFast => "implicitfast",
        }
    }
}

/// MuJoCo's friction cone model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FrictionCone {
    Pyramidal,
    Elliptic,
}

/// Solver and integrator settings (`<option>`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PhysicsConfig {
    /// Simulation step, seconds. Default 0.004 (DexGraspBench).
    pub timestep_s: f64,
    /// Default `implicit_fast`.
    pub integrator: Integrator,
    /// Default `elliptic`.
    pub cone: FrictionCone,
    /// Ratio of frictional to normal constraint impedance. Default 10.
    pub impratio: f64,
    /// No-slip solver iterations after the main solver. Default 2.
    pub noslip_iterations: u32,
    /// Main solver iterations. Default 100 (MuJoCo's default).
    pub solver_iterations: u32,
    /// Arena of each simulation state (`<size memory>`), KiB: contacts, constraint rows and
    /// MuJoCo's stack. Default 65,536 (64 MiB): MuJoCo's own sizing (15 MiB for these scenes)
    /// overflowed on a contact-rich step of a deeply penetrating sampled grasp (330 contacts,
    /// 1,336 constraint rows). An overflow is [`crate::SimError::MujocoFatal`] for that grasp.
    pub arena_kib: u32,
}

impl Default for PhysicsConfig {
    fn default() -> Self {
        PhysicsConfig {
            timestep_s: 0.004,
            integrator: Integrator::ImplicitFast,
            cone: FrictionCone::Elliptic,
            impratio: 10.0,
            noslip_iterations: 2,
            solver_iterations: 100,
            arena_kib: 64 * 1024,
        }
    }
}

/// The simulated object.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ObjectConfig {
    /// Mass, kg (uniform density over the mesh's solid). Default 0.1 (the paper).
    pub mass_kg: f64,
    /// Sliding friction coefficient. Default 1.0 (the paper). MuJoCo takes the larger of the
    /// two geoms' coefficients; the hand's is 1.0 too.
    pub sliding_friction: f64,
    /// Torsional friction, metres. Default 0.02 (DexGraspBench).
    pub torsional_friction_m: f64,
    /// Rolling friction, metres. Default 0.0001.
    pub rolling_friction_m: f64,
    /// Contact dimensionality: 3 (sliding) or 4 (plus torsional), 6 (plus rolling). Default 4.
    pub condim: u32,
    /// Convex decomposition of non-convex meshes.
    pub decomposition: DecompositionConfig,
}

impl Default for ObjectConfig {
    fn default() -> Self {
        ObjectConfig {
            mass_kg: 0.1,
            sliding_friction: 1.0,
            torsional_friction_m: 0.02,
            rolling_friction_m: 0.0001,
            condim: 4,
            decomposition: DecompositionConfig::default(),
        }
    }
}

/// How a non-convex object mesh is cut into convex pieces (see [`crate::decompose`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DecompositionConfig {
    /// A mesh whose vertices all lie within this distance behind every face plane is treated
    /// as convex and simulated as one piece (MuJoCo's convex hull of the mesh), metres.
    /// Default 0.001.
    pub convex_tolerance_m: f64,
    /// Cells along the longest side of the bounding box for non-convex meshes (the other
    /// sides get cells of the same size). Default 8.
    pub cells_along_longest_side: u32,
    /// Pieces thinner than this (smallest principal extent) are dropped, metres. Default 0.0005.
    pub min_piece_thickness_m: f64,
}

impl Default for DecompositionConfig {
    fn default() -> Self {
        DecompositionConfig {
            convex_tolerance_m: 0.001,
            cells_along_longest_side: 8,
            min_piece_thickness_m: 0.0005,
        }
    }
}

/// The per-finger-joint position drives added to the hand (one per joint, 22 in all).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DriveConfig {
    /// Position gain, N·m/rad. Default 5 (as DexGraspBench's Shadow Hand).
    pub kp_nm_per_rad: f64,
    /// Torque limit of each drive, N·m. Default 3 (as DexGraspBench's Shadow Hand). With a
    /// 5 cm lever this is 60 N at the fingertip, far above the 0.98 N weight of a 0.1 kg object.
    pub force_limit_nm: f64,
}

impl Default for DriveConfig {
    fn default() -> Self {
        DriveConfig {
            kp_nm_per_rad: 5.0,
            force_limit_nm: 3.0,
        }
    }
}

/// The paper's protocol: hand fixed at the grasp, fingers driven to the grasp's joint targets
/// (then to its squeeze target, if it has one), gravity on, 2 s.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PaperProtocolConfig {
    /// Rollout length, seconds. Default 2.
    pub duration_s: f64,
    /// Gravity along −z of the object frame, m/s². Default 9.81.
    pub gravity_mps2: f64,
    /// Success when the object's centre of mass moves less than this, metres. Default 0.2.
    pub max_displacement_m: f64,
    /// Drive to the grasp's squeeze target after the grasp (when the grasp has one). Default true.
    pub use_squeeze: bool,
    /// Waypoints of the linear grasp → squeeze ramp. Default 10.
    pub squeeze_waypoints: u32,
    /// Steps per waypoint. Default 10.
    pub steps_per_waypoint: u32,
    /// End the rollout early once the object has moved `max_displacement_m` (checked every
    /// `steps_per_waypoint` steps after the squeeze ramp): the grasp has failed and the rest of
    /// the 2 s cannot change that in practice (a dropped object does not come back). The
    /// reported displacement is then the one at the stop. Default false (the full rollout).
    pub stop_when_dropped: bool,
}

impl Default for PaperProtocolConfig {
    fn default() -> Self {
        PaperProtocolConfig {
            duration_s: 2.0,
            gravity_mps2: 9.81,
            max_displacement_m: 0.2,
            use_squeeze: true,
            squeeze_waypoints: 10,
            steps_per_waypoint: 10,
            stop_when_dropped: false,
        }
    }
}

/// The six-direction protocol in the manner of DexGraspBench.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SixDirProtocolConfig {
    /// External force per kg of object mass, N/kg (DexGraspBench: 10, i.e. 1 N on 0.1 kg,
    /// about the object's weight). Default 10.
    pub force_per_kg_n: f64,
    /// How long each direction's force acts, seconds. Default 2.
    pub duration_s: f64,
    /// Steps between displacement checks while the force acts. Default 50.
    pub check_every_steps: u32,
    /// Waypoints of each linear stage (pregrasp → grasp, grasp → squeeze). Default 10.
    pub waypoints: u32,
    /// Steps per waypoint. Default 10.
    pub steps_per_waypoint: u32,
    /// A direction fails once the object has moved this far, metres. Default 0.05.
    pub max_displacement_m: f64,
    /// A direction fails once the object has turned this far, degrees. Default 15.
    pub max_rotation_deg: f64,
    /// The grasp fails at once if the initial (pregrasp) penetration exceeds this, metres.
    /// Default 0.01.
    pub max_initial_penetration_m: f64,
    /// Stop at the first failed direction (the grasp has failed; the remaining directions are
    /// not run and not reported). Default false (all six are run and reported).
    pub stop_at_first_failure: bool,
}

impl Default for SixDirProtocolConfig {
    fn default() -> Self {
        SixDirProtocolConfig {
            force_per_kg_n: 10.0,
            duration_s: 2.0,
            check_every_steps: 50,
            waypoints: 10,
            steps_per_waypoint: 10,
            max_displacement_m: 0.05,
            max_rotation_deg: 15.0,
            max_initial_penetration_m: 0.01,
            stop_at_first_failure: false,
        }
    }
}

/// Position-drive settling (OpenDex-Align): the object held fixed, the fingers driven to the
/// given joints for a number of steps, so that penetration is pushed out.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SettleConfig {
    /// Steps of position drive. Default 300 (the paper).
    pub steps: u32,
}

impl Default for SettleConfig {
    fn default() -> Self {
        SettleConfig { steps: 300 }
    }
}

impl SimConfig {
    /// Checks every field against its documented range.
    pub fn validate(&self) -> Result<(), SimError> {
        let positive = |field: &'static str, v: f64| -> Result<(), SimError> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(SimError::Config {
                    field,
                    value: v.to_string(),
                    expected: "expected a finite number > 0",
                })
            }
        };
        let nonneg = |field: &'static str, v: f64| -> Result<(), SimError> {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(SimError::Config {
                    field,
                    value: v.to_string(),
                    expected: "expected a finite number >= 0",
                })
            }
        };
        let count = |field: &'static str, v: u32| -> Result<(), SimError> {
            if v > 0 {
                Ok(())
            } else {
                Err(SimError::Config {
                    field,
                    value: v.to_string(),
                    expected: "expected at least 1",
                })
            }
        };
        positive("physics.timestep_s", self.physics.timestep_s)?;
        nonneg("physics.impratio", self.physics.impratio)?;
        count("physics.solver_iterations", self.physics.solver_iterations)?;
        count("physics.arena_kib", self.physics.arena_kib)?;
        positive("object.mass_kg", self.object.mass_kg)?;
        nonneg("object.sliding_friction", self.object.sliding_friction)?;
        nonneg(
            "object.torsional_friction_m",
            self.object.torsional_friction_m,
        )?;
        nonneg("object.rolling_friction_m", self.object.rolling_friction_m)?;
        if ![1, 3, 4, 6].contains(&self.object.condim) {
            return Err(SimError::Config {
                field: "object.condim",
                value: self.object.condim.to_string(),
                expected: "expected 1, 3, 4 or 6",
            });
        }
        positive(
            "object.decomposition.convex_tolerance_m",
            self.object.decomposition.convex_tolerance_m,
        )?;
        count(
            "object.decomposition.cells_along_longest_side",
            self.object.decomposition.cells_along_longest_side,
        )?;
        nonneg(
            "object.decomposition.min_piece_thickness_m",
            self.object.decomposition.min_piece_thickness_m,
        )?;
        positive("drive.kp_nm_per_rad", self.drive.kp_nm_per_rad)?;
        positive("drive.force_limit_nm", self.drive.force_limit_nm)?;
        positive("paper.duration_s", self.paper.duration_s)?;
        nonneg("paper.gravity_mps2", self.paper.gravity_mps2)?;
        positive("paper.max_displacement_m", self.paper.max_displacement_m)?;
        count("paper.squeeze_waypoints", self.paper.squeeze_waypoints)?;
        count("paper.steps_per_waypoint", self.paper.steps_per_waypoint)?;
        nonneg("six_dir.force_per_kg_n", self.six_dir.force_per_kg_n)?;
        positive("six_dir.duration_s", self.six_dir.duration_s)?;
        count("six_dir.check_every_steps", self.six_dir.check_every_steps)?;
        count("six_dir.waypoints", self.six_dir.waypoints)?;
        count(
            "six_dir.steps_per_waypoint",
            self.six_dir.steps_per_waypoint,
        )?;
        positive(
            "six_dir.max_displacement_m",
            self.six_dir.max_displacement_m,
        )?;
        positive("six_dir.max_rotation_deg", self.six_dir.max_rotation_deg)?;
        nonneg(
            "six_dir.max_initial_penetration_m",
            self.six_dir.max_initial_penetration_m,
        )?;
        count("settle.steps", self.settle.steps)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_match_the_documented_protocols() {
        let c = SimConfig::default();
        c.validate().unwrap();
        assert_eq!(c.physics.timestep_s, 0.004);
        assert_eq!(c.object.mass_kg, 0.1);
        assert_eq!(c.object.sliding_friction, 1.0);
        assert_eq!(c.paper.max_displacement_m, 0.2);
        assert_eq!(c.six_dir.max_displacement_m, 0.05);
        assert_eq!(c.six_dir.max_rotation_deg, 15.0);
        assert_eq!(c.settle.steps, 300);
        // 10 checks of 50 steps of 4 ms = the 2 s of each direction.
        let steps = (c.six_dir.duration_s / c.physics.timestep_s).round() as u32;
        assert_eq!(steps, 10 * c.six_dir.check_every_steps);
    }

    #[test]
    fn unknown_keys_and_bad_values_are_rejected() {
        assert!(serde_json::from_str::<SimConfig>(r#"{"paper": {"duration": 2}}"#).is_err());
        let c: SimConfig = serde_json::from_str(r#"{"object": {"mass_kg": -1}}"#).unwrap();
        let e = c.validate().unwrap_err().to_string();
        assert!(e.contains("object.mass_kg") && e.contains("-1"), "{e}");
    }
}
