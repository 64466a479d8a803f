//! Output: what is done to a grasp before it is handed out — the paper's squeezing
//! refinement, a change of frame to the robot base, its picture, its numbers.

use crate::input::ObjectInput;
use crate::{InferError, Result};
use odg_core::GraspAction;
use odg_core::math::{Iso3, Real};
use odg_render::{ColouredMesh, Image, ObjectView, RenderConfig, object_view};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The paper's fixed squeezing refinement, radians per joint towards closing.
pub const SQUEEZE_RAD: f64 = 0.05;

/// The paper's squeezing refinement: each of the 22 joints moves [`SQUEEZE_RAD`] towards the
/// power-grasp closing targets (`odg_sim::demo::demo_closing_targets`: flexion to the upper
/// limit, thumb into opposition), never past them nor past a joint limit.
pub fn squeeze(action: &GraspAction, limits_rad: &[(f64, f64)]) -> GraspAction {
    let close = odg_sim::demo::demo_closing_targets();
    let mut out = *action;
    for j in 0..out.joints_rad.len() {
        let q = out.joints_rad[j];
        let d = close[j] - q;
        let step = d.signum() * SQUEEZE_RAD.min(d.abs());
        let (lo, hi) = limits_rad[j];
        // Never past a limit in the direction of motion; a joint already outside its range
        // (raw model output is not clamped) is left where it is rather than jumped back.
        out.joints_rad[j] = if step > 0.0 {
            (q + step).min(hi.max(q))
        } else {
            (q + step).max(lo.min(q))
        };
    }
    out
}

/// `--to-frame` file: the object's pose in the robot base frame.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameFile {
    /// Translation of the object frame's origin in the base frame, metres.
    pub translation_m: [f64; 3],
    /// Rotation base ← object as a unit quaternion `[w, x, y, z]`.
    pub rotation_wxyz: [f64; 4],
}

/// Reads a [`FrameFile`] as `base_from_object`.
pub fn read_frame(path: &Path) -> Result<Iso3> {
    let err = |reason: String| InferError::Frame {
        path: path.into(),
        reason,
    };
    let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
    let f: FrameFile = serde_json::from_str(&text).map_err(|e| {
        err(format!(
            "{e}; expected {{\"translation_m\": [x, y, z], \"rotation_wxyz\": [w, x, y, z]}}"
        ))
    })?;
    let q = f.rotation_wxyz;
    let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !f.translation_m.iter().chain(&q).all(|v| v.is_finite()) || (norm - 1.0).abs() > 1e-3 {
        return Err(err(format!(
            "rotation_wxyz has norm {norm}; expected a finite unit quaternion"
        )));
    }
    let rot = odg_core::math::UnitQuat::from_quaternion(nalgebra_quat(q));
    Ok(Iso3::from_parts(
        odg_core::math::Vec3::new(f.translation_m[0], f.translation_m[1], f.translation_m[2])
            .into(),
        rot,
    ))
}

fn nalgebra_quat(q: [f64; 4]) -> nalgebra::Quaternion<f64> {
    nalgebra::Quaternion::new(q[0], q[1], q[2], q[3])
}

/// The grasp expressed in the base frame: root pose `base_from_object · object_from_root`.
pub fn to_frame(action: &GraspAction, base_from_object: &Iso3) -> Result<GraspAction> {
    let root = action
        .try_root_pose()
        .map_err(|e| InferError::Hand(e.to_string()))?;
    Ok(GraspAction::from_pose(
        &(base_from_object * root),
        action.joints_rad,
    ))
}

/// A PNG of a grasp: the object (part colours) and the posed Shadow Hand (grey), seen from the
/// front view's direction, `size_px` square.
pub fn grasp_picture(
    hand: &odg_hand::HandModel,
    object: &ObjectInput,
    action: &GraspAction,
    size_px: u32,
) -> Result<Image> {
    let pose = hand
        .forward(action)
        .map_err(|e| InferError::Hand(e.to_string()))?;
    let hand_mesh = hand.posed_hand_mesh(&pose);
    let meshes = [
        ColouredMesh {
            mesh: &object.mesh,
            face_colours: object.face_colours.clone(),
        },
        ColouredMesh::uniform(&hand_mesh, [200, 170, 140]),
    ];
    object_view(
        &meshes,
        ObjectView::Front,
        &RenderConfig::with_size(size_px),
    )
    .map_err(|e| InferError::Render(e.to_string()))
}

/// Floats of a grasp for output.
pub fn action_values(action: &GraspAction) -> Vec<Real> {
    action.to_vec()
}
