//! Demonstrations: the import format and the built-in curated synthetic source.
//!
//! The built-in source is **not teleoperation** (no rig here): per category-size pair, grasps
//! synthesised by odg-synth on the representative instance with the initial poses drawn
//! around the use part only (its surface samples' hull), kept under stricter filters than the
//! Scale set — six-direction success, penetration depth under 1 mm, at least 70 % of the
//! contacts on the use part. Every such record is labelled `curated-synthetic`.

use crate::error::TransferError;
use odg_core::GraspAction;
use odg_core::math::{Iso3, Point3, UnitQuat};
use odg_synth::pipeline::{PreparedObject, SynthConfig, synthesize_object};
use odg_synth::shard::GraspRecord;
use odg_synth::{Kinematics, SynthHand};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The format tag of a demonstration file.
pub const DEMO_FORMAT: &str = "opendexgrasp-demos/1";

/// A demonstrated hand pose: the 31-D action, or MuJoCo-style root pose plus hand qpos.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum DemoPose {
    /// `[t 3, rot6d 6, joints 22]`, object frame.
    Action(Vec<f64>),
    /// Root pose in the object frame and the Shadow Hand's MuJoCo joint positions.
    Qpos {
        translation_m: [f64; 3],
        quat_wxyz: [f64; 4],
        hand_qpos: Vec<f64>,
    },
}

/// One demonstration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Demonstration {
    /// Object id (`category/NNN`).
    pub object_id: String,
    /// The grasp.
    pub pose: DemoPose,
    /// Task instructions, possibly empty (annotated later).
    #[serde(default)]
    pub instructions: Vec<String>,
    /// `teleoperation` or `curated-synthetic`.
    pub provenance: String,
}

/// A demonstration file: `{"format": "opendexgrasp-demos/1", "demonstrations": [...]}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemoFile {
    pub format: String,
    pub demonstrations: Vec<Demonstration>,
}

impl Demonstration {
    /// The 31-D action, checked.
    pub fn try_action(&self, hand: &odg_hand::HandModel) -> Result<GraspAction, String> {
        match &self.pose {
            DemoPose::Action(v) => GraspAction::try_from_slice(v, "action")
                .and_then(|a| a.try_canonical())
                .map_err(|e| e.to_string()),
            DemoPose::Qpos {
                translation_m,
                quat_wxyz,
                hand_qpos,
            } => {
                let [w, x, y, z] = *quat_wxyz;
                let n = (w * w + x * x + y * y + z * z).sqrt();
                if !(n.is_finite() && n > 1e-9) {
                    return Err(format!("quat_wxyz {quat_wxyz:?} is not a rotation"));
                }
                let q = UnitQuat::from_quaternion(nalgebra::Quaternion::new(w, x, y, z));
                let joints = hand
                    .joints_from_qpos(hand_qpos)
                    .map_err(|e| e.to_string())?;
                let joints: [f64; odg_core::NUM_FINGER_JOINTS] = joints
                    .try_into()
                    .map_err(|v: Vec<f64>| format!("{} joints, expected 22", v.len()))?;
                let t = nalgebra::Translation3::new(
                    translation_m[0],
                    translation_m[1],
                    translation_m[2],
                );
                Ok(GraspAction::from_pose(&Iso3::from_parts(t, q), joints))
            }
        }
    }
}

/// Reads and checks a demonstration file (format tag, finite 31-D actions).
pub fn read_demo_file(path: &Path, hand: &odg_hand::HandModel) -> Result<DemoFile, TransferError> {
    let err = |reason: String| TransferError::DemoFile {
        path: path.display().to_string(),
        reason,
    };
    let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
    let file: DemoFile = serde_json::from_str(&text).map_err(|e| err(e.to_string()))?;
    if file.format != DEMO_FORMAT {
        return Err(err(format!(
            "field `format` is {:?}, expected {DEMO_FORMAT:?}",
            file.format
        )));
    }
    for (i, d) in file.demonstrations.iter().enumerate() {
        d.try_action(hand)
            .map_err(|e| err(format!("demonstrations[{i}].pose: {e}")))?;
    }
    Ok(file)
}

/// Strictness of the curated demonstrations.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DemoConfig {
    /// Demonstrations per pair (default 10).
    pub per_pair: usize,
    /// Largest penetration depth, metres (default 0.001).
    pub max_penetration_depth_m: f64,
    /// Smallest share of contacts on the use part(s) (default 0.7).
    pub min_use_part_share: f64,
    /// Synthesis rounds tried per pair (each `per_pair × max_candidates_per_grasp`
    /// candidates) (default 3).
    pub max_rounds: usize,
}

impl Default for DemoConfig {
    fn default() -> Self {
        DemoConfig {
            per_pair: 10,
            max_penetration_depth_m: 0.001,
            min_use_part_share: 0.7,
            max_rounds: 3,
        }
    }
}

/// Share of a record's contacts on the named parts.
pub fn share_on(record: &GraspRecord, parts: &[String]) -> f64 {
    record
        .contact_parts
        .iter()
        .zip(&record.contact_shares)
        .filter(|(p, _)| parts.contains(p))
        .map(|(_, s)| s)
        .sum()
}

/// Curated demonstrations of one representative instance and the count of candidates tried.
#[derive(Clone, Debug)]
pub struct CuratedDemos {
    pub records: Vec<GraspRecord>,
    pub candidates: usize,
    pub rounds: usize,
}

/// Synthesises the curated demonstrations of `object` whose use parts are `use_parts`.
pub fn curate_demos<K: Kinematics>(
    hand: &SynthHand<K>,
    object: &mut PreparedObject,
    use_parts: &[String],
    config: &DemoConfig,
    synth: &SynthConfig,
    seed: u64,
) -> Result<CuratedDemos, TransferError> {
    // Initial poses around the use part: the hull of its surface samples.
    let samples = object.surface_points.points().to_vec();
    let use_points: Vec<Point3> = samples
        .iter()
        .filter(|p| {
            let q = object.solid.query(p);
            use_parts
                .contains(&object.parts.names[object.parts.face_part[q.face as usize] as usize])
        })
        .copied()
        .collect();
    if use_points.len() >= 8
        && let Ok(h) = odg_synth::init::Hull::try_from_points(&use_points, &object.id)
    {
        object.hull = h;
    }
    let mut strict = synth.clone();
    strict.filters.max_penetration_depth_m = config.max_penetration_depth_m;
    strict.filters.require_six_direction_success = true;
    let mut records = Vec::new();
    let mut candidates = 0;
    let mut rounds = 0;
    while records.len() < config.per_pair && rounds < config.max_rounds {
        let round_seed = seed.wrapping_add(1_000_003 * rounds as u64);
        let (kept, summary, _) =
            synthesize_object(hand, object, &strict, config.per_pair, round_seed)
                .map_err(|e| TransferError::stage("demonstration synthesis", e))?;
        candidates += summary.candidates;
        rounds += 1;
        for r in kept {
            if records.len() < config.per_pair
                && share_on(&r, use_parts) >= config.min_use_part_share
            {
                records.push(r);
            }
        }
    }
    Ok(CuratedDemos {
        records,
        candidates,
        rounds,
    })
}
