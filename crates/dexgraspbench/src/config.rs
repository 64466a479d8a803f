//! The DexGraspBench protocol's settings (its `config/task/eval.yaml` and `MjHO` constants).

use crate::error::DgbError;
use serde::{Deserialize, Serialize};

/// How the six directions share the approach.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ApproachMode {
    /// Simulate pregrasp → grasp → squeeze once and branch the six directions from a copy of
    /// that state. MuJoCo is deterministic and DexGraspBench resets to the same state before
    /// each direction, so this gives the same numbers with about a quarter fewer steps.
    Shared,
    /// Redo the reset and the approach before every direction, literally as DexGraspBench.
    PerDirection,
}

/// One of the six force directions (world frame), named as DexGraspBench's order lists them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Direction {
    /// −x.
    #[serde(rename = "-x")]
    NegX,
    /// +x.
    #[serde(rename = "+x")]
    PosX,
    /// −y.
    #[serde(rename = "-y")]
    NegY,
    /// +y.
    #[serde(rename = "+y")]
    PosY,
    /// −z.
    #[serde(rename = "-z")]
    NegZ,
    /// +z.
    #[serde(rename = "+z")]
    PosZ,
}

impl Direction {
    /// DexGraspBench's order: −x, +x, −y, +y, −z, +z (`protocol::DIRECTIONS`).
    pub const DEXGRASPBENCH_ORDER: [Direction; 6] = [
        Direction::NegX,
        Direction::PosX,
        Direction::NegY,
        Direction::PosY,
        Direction::NegZ,
        Direction::PosZ,
    ];

    /// Index into `protocol::DIRECTIONS` (DexGraspBench's order).
    pub fn index(self) -> usize {
        self as usize
    }

    /// The direction at `index` of DexGraspBench's order (`None` past 5).
    pub fn from_index(index: usize) -> Option<Self> {
        Self::DEXGRASPBENCH_ORDER.get(index).copied()
    }
}

/// Settings of the six-direction protocol. Defaults are DexGraspBench's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ProtocolConfig {
    /// Simulation timestep, seconds. Default 0.004.
    pub timestep_s: f64,
    /// Sliding and torsional friction of every geom. Default `[0.6, 0.02]`.
    pub friction: [f64; 2],
    /// Contact dimensionality of every geom. Default 4.
    pub condim: i32,
    /// Impedance ratio of elliptic cones. Default 10.
    pub impratio: f64,
    /// No-slip solver iterations. Default 2.
    pub noslip_iterations: i32,
    /// First three solimp numbers of every hand geom. Default `[0.5, 0.99, 0.0001]`.
    pub hand_solimp: [f64; 3],
    /// solref of every hand geom. Default `[0.005, 1]`.
    pub hand_solref: [f64; 2],
    /// solimp of the mocap weld. Default `[0.9, 0.95, 0.001, 0.5, 2]`.
    pub weld_solimp: [f64; 5],
    /// Nominal object mass, kg (sets the density; the force is `force_per_kg · obj_mass_kg`).
    /// Default 0.1.
    pub obj_mass_kg: f64,
    /// Force magnitude per nominal kg, N/kg. Default 10.
    pub force_per_kg: f64,
    /// Deepest allowed pregrasp penetration (hand–object or hand–hand), metres. Default 0.01.
    pub max_penetration_m: f64,
    /// Displacement at which a grasp fails, metres. Default 0.05.
    pub trans_threshold_m: f64,
    /// Rotation at which a grasp fails, degrees. Default 15.
    pub angle_threshold_deg: f64,
    /// Waypoints of each interpolation stage (pregrasp → grasp, grasp → squeeze). Default 10.
    pub interp_waypoints: usize,
    /// Steps per waypoint. Default 10.
    pub steps_per_waypoint: usize,
    /// Checks under the force. Default 10.
    pub checks: usize,
    /// Steps between checks. Default 50 (10 × 50 × 4 ms = 2 s).
    pub steps_per_check: usize,
    /// Interpolate the root position in f32, as NumPy does on BODex's float32 qpos arrays.
    /// Default true.
    pub root_position_interp_f32: bool,
    /// Order of the object's convex pieces in the scene. Default `directory`.
    pub piece_order: PieceOrder,
    /// Whether the approach is simulated once or per direction. Default `shared`.
    pub approach: ApproachMode,
    /// Stop a direction early once the object has come to rest under the force (see
    /// [`SettledStop`]). Default `None`: every check runs, as in DexGraspBench.
    pub settled_stop: Option<SettledStop>,
    /// The order the six directions are tried in; a grasp stops at its first failing
    /// direction. Every direction starts from the same approached state, so any permutation
    /// gives the same verdict and, on success, the same Δ (that of +z, DexGraspBench's last
    /// direction); on failure the reported Δ and `failed_direction` are those of the first
    /// failing direction *in this order*. Default [`Direction::DEXGRASPBENCH_ORDER`], which
    /// reports exactly what DexGraspBench reports: on its 400 example grasps no order saves
    /// more than 1% of the steps (failing grasps mostly fail in every direction within 50
    /// steps; docs/BENCHMARKS.md, odg-dexgraspbench).
    pub direction_order: [Direction; 6],
}

/// An early stop for a direction whose object has come to rest under the force: at a check
/// (from the `min_checks`-th on), when the object moved less than `max_creep_m` and turned less
/// than `max_creep_deg` since the previous check, and even creeping at that rate for every
/// remaining check would keep it inside both thresholds, the direction counts as held with the
/// displacement measured at that check. Not part of DexGraspBench: it trades the last digits of
/// `delta_pos` for fewer steps on held grasps; its agreement is measured in docs/BENCHMARKS.md.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SettledStop {
    /// Checks that always run before a stop is considered (≥ 2: one to compare with).
    pub min_checks: usize,
    /// Largest object displacement between two consecutive checks that counts as at rest, m.
    pub max_creep_m: f64,
    /// Largest object rotation between two consecutive checks that counts as at rest, degrees.
    pub max_creep_deg: f64,
}

impl Default for SettledStop {
    fn default() -> Self {
        // The loosest creep bounds that changed no verdict on the 400 peer-example grasps
        // (0.15° already changes one); docs/BENCHMARKS.md, odg-dexgraspbench.
        SettledStop {
            min_checks: 2,
            max_creep_m: 2e-4,
            max_creep_deg: 0.1,
        }
    }
}

/// The order in which the convex pieces become geoms. The order changes MuJoCo's contact order
/// and thus the last bits of the simulation (and through the contact-rich squeeze, sometimes
/// more).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PieceOrder {
    /// The order the file system lists them (`read_dir`, which is what DexGraspBench's
    /// `os.listdir` sees on the same machine). Stable for one copy of the folder, not across
    /// copies.
    Directory,
    /// Sorted by file name: the same on every machine.
    Sorted,
}

impl Default for ProtocolConfig {
    fn default() -> Self {
        ProtocolConfig {
            timestep_s: 0.004,
            friction: [0.6, 0.02],
            condim: 4,
            impratio: 10.0,
            noslip_iterations: 2,
            hand_solimp: [0.5, 0.99, 0.0001],
            hand_solref: [0.005, 1.0],
            weld_solimp: [0.9, 0.95, 0.001, 0.5, 2.0],
            obj_mass_kg: 0.1,
            force_per_kg: 10.0,
            max_penetration_m: 0.01,
            trans_threshold_m: 0.05,
            angle_threshold_deg: 15.0,
            interp_waypoints: 10,
            steps_per_waypoint: 10,
            checks: 10,
            steps_per_check: 50,
            root_position_interp_f32: true,
            piece_order: PieceOrder::Directory,
            approach: ApproachMode::Shared,
            settled_stop: None,
            direction_order: Direction::DEXGRASPBENCH_ORDER,
        }
    }
}

impl ProtocolConfig {
    /// Rejects values the protocol cannot run with.
    pub fn try_validate(&self) -> Result<(), DgbError> {
        let bad = |field: &str, value: String, reason: &str| {
            Err(DgbError::Config {
                field: field.into(),
                value,
                reason: reason.into(),
            })
        };
        let positive = [
            ("timestep_s", self.timestep_s),
            ("obj_mass_kg", self.obj_mass_kg),
            ("trans_threshold_m", self.trans_threshold_m),
            ("angle_threshold_deg", self.angle_threshold_deg),
        ];
        for (f, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return bad(f, v.to_string(), "must be a positive number");
            }
        }
        for (f, v) in [
            ("force_per_kg", self.force_per_kg),
            ("max_penetration_m", self.max_penetration_m),
            ("impratio", self.impratio),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(f, v.to_string(), "must be a non-negative number");
            }
        }
        for (f, v) in [
            ("interp_waypoints", self.interp_waypoints),
            ("steps_per_waypoint", self.steps_per_waypoint),
            ("checks", self.checks),
            ("steps_per_check", self.steps_per_check),
        ] {
            if v == 0 {
                return bad(f, v.to_string(), "must be at least 1");
            }
        }
        if let Some(st) = &self.settled_stop {
            if st.min_checks < 2 {
                return bad(
                    "settled_stop.min_checks",
                    st.min_checks.to_string(),
                    "must be at least 2 (the first check has nothing to compare with)",
                );
            }
            for (f, v) in [
                ("settled_stop.max_creep_m", st.max_creep_m),
                ("settled_stop.max_creep_deg", st.max_creep_deg),
            ] {
                if !(v.is_finite() && v >= 0.0) {
                    return bad(f, v.to_string(), "must be a non-negative number");
                }
            }
        }
        let mut seen = [false; 6];
        for d in self.direction_order {
            if std::mem::replace(&mut seen[d.index()], true) {
                return bad(
                    "direction_order",
                    format!("{:?}", self.direction_order),
                    "must name each of -x, +x, -y, +y, -z, +z exactly once",
                );
            }
        }
        if !(1..=6).contains(&self.condim) || self.condim == 2 || self.condim == 5 {
            return bad("condim", self.condim.to_string(), "must be 1, 3, 4 or 6");
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_settled_stop_without_a_previous_check_is_refused() {
        let mut c = ProtocolConfig {
            settled_stop: Some(SettledStop::default()),
            ..Default::default()
        };
        c.try_validate().unwrap();
        c.settled_stop = Some(SettledStop {
            min_checks: 1,
            ..Default::default()
        });
        let e = c.try_validate().unwrap_err().to_string();
        assert!(e.contains("settled_stop.min_checks"), "{e}");
    }

    #[test]
    fn a_direction_order_must_be_a_permutation() {
        let c: ProtocolConfig =
            serde_json::from_str(r#"{"direction_order": ["+z", "-z", "+y", "-y", "+x", "-x"]}"#)
                .unwrap();
        c.try_validate().unwrap();
        assert_eq!(c.direction_order[0], Direction::PosZ);
        assert_eq!(c.direction_order[5].index(), 0);
        let c: ProtocolConfig =
            serde_json::from_str(r#"{"direction_order": ["+z", "+z", "+y", "-y", "+x", "-x"]}"#)
                .unwrap();
        let e = c.try_validate().unwrap_err().to_string();
        assert!(e.contains("direction_order"), "{e}");
        assert!(serde_json::from_str::<ProtocolConfig>(r#"{"direction_order": ["up"]}"#).is_err());
        ProtocolConfig::default().try_validate().unwrap();
    }

    #[test]
    fn defaults_validate_and_unknown_fields_are_rejected() {
        ProtocolConfig::default().try_validate().unwrap();
        let e = serde_json::from_str::<ProtocolConfig>("{\"timestep\": 0.002}")
            .unwrap_err()
            .to_string();
        assert!(e.contains("timestep"), "{e}");
        let c: ProtocolConfig = serde_json::from_str("{\"checks\": 3}").unwrap();
        assert_eq!(c.checks, 3);
        assert_eq!(c.steps_per_check, 50);
    }

    #[test]
    fn bad_values_are_named() {
        let c = ProtocolConfig {
            steps_per_check: 0,
            ..Default::default()
        };
        assert!(
            c.try_validate()
                .unwrap_err()
                .to_string()
                .contains("steps_per_check")
        );
        let c = ProtocolConfig {
            timestep_s: -1.0,
            ..Default::default()
        };
        assert!(
            c.try_validate()
                .unwrap_err()
                .to_string()
                .contains("timestep_s")
        );
        let c = ProtocolConfig {
            condim: 2,
            ..Default::default()
        };
        assert!(c.try_validate().unwrap_err().to_string().contains("condim"));
    }
}
