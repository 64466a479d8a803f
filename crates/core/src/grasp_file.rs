//! The grasp JSON file (documented in `docs/GRASP_FORMAT.md`).
//!
//! Accepted shapes:
//! - one grasp: `{"action": [31 numbers]}`
//! - many grasps: `{"grasps": [{"action": [...]}, ...]}` with optional `"object"` and `"frame"`.
//!
//! `action` is `[translation_m 3, rot6d 6, joints_rad 22]` in the object frame.

use crate::action::GraspAction;
use crate::error::CoreError;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One grasp entry as stored in the file.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraspEntry {
    /// `[t 3, r6d 6, q 22]`, object frame.
    pub action: Vec<f64>,
    /// Optional pregrasp (opened and backed off) in the same layout.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pregrasp: Option<Vec<f64>>,
    /// Optional squeeze target in the same layout.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub squeeze: Option<Vec<f64>>,
    /// MuJoCo `qpos` of the Shadow Hand for this grasp (written by `grasp`; informative, the
    /// action is what readers use).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub qpos: Option<Vec<f64>>,
    /// The grasp's picture, a file name beside the grasp file (written by `grasp`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub png: Option<String>,
    /// Where the grasp comes from: `model` (the sampler), `model+refine` (refined after
    /// sampling), `retrieval` (a training grasp of the nearest object).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    /// What validation found (written by `grasp --validate`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub check: Option<GraspCheck>,
}

/// The checks one grasp went through (`grasp --validate`): the synthesis's filters and both
/// MuJoCo protocols.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraspCheck {
    /// `kept` (passed everything), or the first check it failed: `energy`, `penetration`,
    /// `dropped`, `sim-error`.
    pub verdict: String,
    /// The paper's protocol held, and the object's displacement under it, metres.
    pub paper_success: bool,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paper_displacement_m: Option<f64>,
    /// All six directions held.
    pub six_direction_success: bool,
    /// Deepest hand surface point inside the object, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub penetration_depth_m: Option<f64>,
    /// Force-closure energy and contact distance at the grasp (the synthesis's E_fc, E_dis).
    pub force_closure: f64,
    pub contact_distance_m: f64,
    /// The object parts the hand touches (distinct, in order of first contact share).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub contact_parts: Vec<String>,
}

/// A file of grasps on one object.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraspFile {
    /// Format tag, `opendexgrasp.grasps/1` when written by this project.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub format: Option<String>,
    /// The object the grasps are for (a built-in id or a mesh path), if known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub object: Option<String>,
    /// The frame of the actions; only `"object"` is accepted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame: Option<String>,
    /// The hand the actions drive, when it is not the default gymnasium-robotics Shadow Hand:
    /// the MJCF path (e.g. the Menagerie `right_hand.xml` of grasps imported from DexGraspBench,
    /// whose root frame is its `rh_palm` link).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hand: Option<String>,
    /// Uniform scale of the object's mesh file the actions were made for (DexGraspBench's
    /// `obj_scale`), when the object is a mesh file used at a scale other than 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub object_scale: Option<f64>,
    /// Pose of the object in the world of the scene the grasps were made or judged in,
    /// `[x, y, z, qw, qx, qy, qz]` (DexGraspBench's `obj_pose`: its six test forces are in that
    /// world). Absent means the identity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub world_from_object_xyz_wxyz: Option<[f64; 7]>,
    /// How the grasps were generated, when a model made them (`grasp`, `serve`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub generation: Option<Generation>,
    /// The grasps.
    pub grasps: Vec<GraspEntry>,
}

/// What `grasp` records about a generation: enough to rerun it and to show the model's view.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Generation {
    /// The instruction the grasps were generated for.
    pub instruction: String,
    /// Sampler seed.
    pub seed: u64,
    /// The checkpoint folder.
    pub model: String,
    /// Whether the paper's squeezing refinement was applied.
    #[serde(default)]
    pub squeezed: bool,
    /// Euler steps of the flow sampler.
    pub euler_steps: usize,
    /// Seconds for the model (text encoding, sampling, affordance), not the pictures.
    pub model_seconds: f64,
    /// The model's input points `[x, y, z]`, object frame, metres.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub points: Vec<[f32; 3]>,
    /// Predicted affordance per point, in `points` order, in `[0, 1]`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub affordance: Vec<f32>,
    /// Whether the samples were refined (`--refine`), and the seconds it took.
    #[serde(default)]
    pub refined: bool,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub refine_seconds: Option<f64>,
    /// With `--validate`: how many candidates were drawn and checked, how many passed, and the
    /// seconds the checks took; the file holds the best that passed, never a failure.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub candidates_tried: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub candidates_passed: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub validate_seconds: Option<f64>,
    /// With `--validate`: how many candidates failed at each check (`energy`, `penetration`,
    /// `dropped`, `sim-error`).
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub failed_checks: std::collections::BTreeMap<String, usize>,
    /// The parts the instruction asks the hand to hold (empty: any part), matched on the
    /// object's category; absent when the category is unknown.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target_parts: Option<Vec<String>>,
    /// The category's parts to keep the hand off.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub avoid_parts: Option<Vec<String>>,
}

/// A parsed grasp with its optional pregrasp and squeeze.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParsedGrasp {
    pub grasp: GraspAction,
    pub pregrasp: Option<GraspAction>,
    pub squeeze: Option<GraspAction>,
}

impl GraspFile {
    /// The current format tag.
    pub const FORMAT: &'static str = "opendexgrasp.grasps/1";

    /// Builds a file from parsed grasps.
    pub fn from_actions(object: Option<String>, grasps: &[GraspAction]) -> Self {
        GraspFile {
            format: Some(Self::FORMAT.into()),
            object,
            frame: Some("object".into()),
            hand: None,
            object_scale: None,
            world_from_object_xyz_wxyz: None,
            generation: None,
            grasps: grasps
                .iter()
                .map(|a| GraspEntry {
                    action: a.to_vec(),
                    pregrasp: None,
                    ..Default::default()
                })
                .collect(),
        }
    }

    /// Reads either shape from `path`, validating every action.
    pub fn read(path: &Path) -> Result<(Self, Vec<ParsedGrasp>), CoreError> {
        let err = |reason: String| CoreError::GraspFile {
            path: path.display().to_string(),
            reason,
        };
        let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
        Self::parse(&text).map_err(|e| match e {
            CoreError::GraspFile { reason, .. } => err(reason),
            other => err(other.to_string()),
        })
    }

    /// Parses either shape from a string (errors name the grasp index).
    pub fn parse(text: &str) -> Result<(Self, Vec<ParsedGrasp>), CoreError> {
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| CoreError::GraspFile {
                path: "<input>".into(),
                reason: format!("not valid JSON: {e}"),
            })?;
        let file: GraspFile = if value.get("grasps").is_some() {
            serde_json::from_value(value)
        } else {
            serde_json::from_value::<GraspEntry>(value).map(|g| GraspFile {
                grasps: vec![g],
                ..Default::default()
            })
        }
        .map_err(|e| CoreError::GraspFile {
            path: "<input>".into(),
            reason: e.to_string(),
        })?;
        if let Some(frame) = &file.frame {
            if frame != "object" {
                return Err(CoreError::GraspFile {
                    path: "<input>".into(),
                    reason: format!("frame {frame:?} is not supported; expected \"object\""),
                });
            }
        }
        if let Some(scale) = file.object_scale
            && !(scale.is_finite() && scale > 0.0)
        {
            return Err(CoreError::GraspFile {
                path: "<input>".into(),
                reason: format!("object_scale {scale} is not a positive number"),
            });
        }
        if let Some(pose) = &file.world_from_object_xyz_wxyz
            && (pose.iter().any(|v| !v.is_finite())
                || pose[3..].iter().map(|v| v * v).sum::<f64>().sqrt() < 1e-9)
        {
            return Err(CoreError::GraspFile {
                path: "<input>".into(),
                reason: format!(
                    "world_from_object_xyz_wxyz {pose:?} must be finite with a non-zero quaternion"
                ),
            });
        }
        if let Some(g) = &file.generation {
            let bad = |what: String| CoreError::GraspFile {
                path: "<input>".into(),
                reason: what,
            };
            if !(g.model_seconds.is_finite() && g.model_seconds >= 0.0) {
                return Err(bad(format!(
                    "generation.model_seconds {} is not a non-negative number",
                    g.model_seconds
                )));
            }
            if !g.affordance.is_empty() && g.affordance.len() != g.points.len() {
                return Err(bad(format!(
                    "generation.affordance has {} values for {} points",
                    g.affordance.len(),
                    g.points.len()
                )));
            }
            if let Some(i) = g
                .points
                .iter()
                .position(|p| p.iter().any(|v| !v.is_finite()))
            {
                return Err(bad(format!("generation.points[{i}] is not finite")));
            }
            if let Some(i) = g
                .affordance
                .iter()
                .position(|v| !(v.is_finite() && (0.0..=1.0).contains(v)))
            {
                return Err(bad(format!(
                    "generation.affordance[{i}] = {} is not in [0, 1]",
                    g.affordance[i]
                )));
            }
        }
        for (i, g) in file.grasps.iter().enumerate() {
            if let Some(c) = &g.check {
                let finite = [
                    Some(c.force_closure),
                    Some(c.contact_distance_m),
                    c.paper_displacement_m,
                    c.penetration_depth_m,
                ]
                .into_iter()
                .flatten()
                .all(f64::is_finite);
                if !finite {
                    return Err(CoreError::GraspFile {
                        path: "<input>".into(),
                        reason: format!("grasps[{i}].check has a non-finite number: {c:?}"),
                    });
                }
            }
            if let Some(q) = &g.qpos
                && let Some(k) = q.iter().position(|v| !v.is_finite())
            {
                return Err(CoreError::GraspFile {
                    path: "<input>".into(),
                    reason: format!("grasps[{i}].qpos[{k}] is not finite"),
                });
            }
        }
        if file.grasps.is_empty() {
            return Err(CoreError::GraspFile {
                path: "<input>".into(),
                reason: "no grasps in the file".into(),
            });
        }
        let mut parsed = Vec::with_capacity(file.grasps.len());
        for (i, g) in file.grasps.iter().enumerate() {
            let one = |v: &Vec<f64>, field: &str| {
                GraspAction::try_from_slice(v, &format!("grasps[{i}].{field}"))
            };
            parsed.push(ParsedGrasp {
                grasp: one(&g.action, "action")?,
                pregrasp: g
                    .pregrasp
                    .as_ref()
                    .map(|v| one(v, "pregrasp"))
                    .transpose()?,
                squeeze: g.squeeze.as_ref().map(|v| one(v, "squeeze")).transpose()?,
            });
        }
        Ok((file, parsed))
    }

    /// Writes the file atomically (temporary name, then rename).
    pub fn write(&self, path: &Path) -> Result<(), CoreError> {
        let err = |reason: String| CoreError::GraspFile {
            path: path.display().to_string(),
            reason,
        };
        let text = serde_json::to_string_pretty(self).map_err(|e| err(e.to_string()))?;
        let tmp = path.with_extension("json.part");
        std::fs::write(&tmp, text).map_err(|e| err(e.to_string()))?;
        std::fs::rename(&tmp, path).map_err(|e| err(e.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn action_json(n: usize) -> String {
        let mut v = vec![0.0; n];
        if n > 7 {
            v[3] = 1.0;
            v[7] = 1.0;
        }
        serde_json::to_string(&v).unwrap()
    }

    #[test]
    fn single_and_many_shapes_parse() {
        let (_, one) = GraspFile::parse(&format!("{{\"action\": {}}}", action_json(31))).unwrap();
        assert_eq!(one.len(), 1);
        let many = format!(
            "{{\"grasps\": [{{\"action\": {a}}}, {{\"action\": {a}}}]}}",
            a = action_json(31)
        );
        assert_eq!(GraspFile::parse(&many).unwrap().1.len(), 2);
    }

    #[test]
    fn errors_name_the_grasp_and_the_problem() {
        let bad = format!(
            "{{\"grasps\": [{{\"action\": {}}}, {{\"action\": {}}}]}}",
            action_json(31),
            action_json(30)
        );
        let e = GraspFile::parse(&bad).unwrap_err().to_string();
        assert!(e.contains("grasps[1].action") && e.contains("30"), "{e}");
        let e = GraspFile::parse("{\"action\": [1, 2,")
            .unwrap_err()
            .to_string();
        assert!(e.contains("not valid JSON"), "{e}");
        let e = GraspFile::parse(&format!(
            "{{\"grasps\": [{{\"action\": {}, \"extra\": 1}}]}}",
            action_json(31)
        ))
        .unwrap_err()
        .to_string();
        assert!(e.contains("extra"), "{e}");
    }

    #[test]
    fn a_generated_file_with_its_metadata_reads_back_and_bad_metadata_is_named() {
        let mut file = GraspFile::from_actions(Some("mug/000".into()), &[]);
        file.generation = Some(Generation {
            instruction: "pour water from the mug".into(),
            seed: 3,
            model: "models/default".into(),
            squeezed: false,
            euler_steps: 10,
            model_seconds: 0.5,
            points: vec![[0.0, 0.0, 0.1], [0.0, 0.1, 0.0]],
            affordance: vec![0.25, 0.75],
            ..Default::default()
        });
        let mut v: serde_json::Value = serde_json::to_value(&file).unwrap();
        v["grasps"] = serde_json::json!([{
            "action": serde_json::from_str::<serde_json::Value>(&action_json(31)).unwrap(),
            "qpos": [0.0, 1.0],
            "png": "grasp_00.png"
        }]);
        let text = v.to_string();
        let (back, parsed) = GraspFile::parse(&text).unwrap();
        assert_eq!(parsed.len(), 1);
        assert_eq!(back.generation, file.generation);
        assert_eq!(back.grasps[0].png.as_deref(), Some("grasp_00.png"));
        let e = GraspFile::parse(&text.replace("0.75", "1.5"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("generation.affordance[1]"), "{e}");
        let e = GraspFile::parse(&text.replace("\"png\"", "\"picture\""))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("picture"),
            "unknown fields are still refused: {e}"
        );
    }

    #[test]
    fn hand_scale_and_pose_are_kept_and_checked() {
        let text = format!(
            "{{\"hand\": \"right_hand.xml\", \"object_scale\": 0.06, \
             \"world_from_object_xyz_wxyz\": [0, 0, 0.1, 1, 0, 0, 0], \
             \"grasps\": [{{\"action\": {}}}]}}",
            action_json(31)
        );
        let (file, _) = GraspFile::parse(&text).unwrap();
        assert_eq!(file.hand.as_deref(), Some("right_hand.xml"));
        assert_eq!(file.object_scale, Some(0.06));
        assert_eq!(
            file.world_from_object_xyz_wxyz,
            Some([0.0, 0.0, 0.1, 1.0, 0.0, 0.0, 0.0])
        );
        let e = GraspFile::parse(&text.replace("0.06", "-1"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("object_scale -1"), "{e}");
        let e = GraspFile::parse(&text.replace("0.1, 1, 0, 0, 0", "0.1, 0, 0, 0, 0"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("world_from_object_xyz_wxyz"), "{e}");
    }
}
