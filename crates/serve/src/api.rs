//! Request and answer bodies of the JSON API (documented field by field in
//! `docs/SERVE.md` and `/openapi.json`).

use serde::{Deserialize, Serialize};

/// Format tag of [`GraspResponse`].
pub const GRASPS_FORMAT: &str = "opendexgrasp-serve-grasps-v1";

/// `POST /v1/grasps` body.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GraspRequest {
    /// The object: exactly one of `id`, `mesh`, `points`.
    pub object: ObjectSpec,
    /// The three object views as base64 PNGs at the model's view size (default: rendered
    /// from the mesh, or from the points drawn as small octahedra).
    #[serde(default)]
    pub views: Option<ViewsSpec>,
    /// The task, e.g. "pour water from the mug".
    pub instruction: String,
    /// Number of grasps, 1 to the service's limit (default 64). Default 8.
    #[serde(default = "default_n")]
    pub n: usize,
    /// Seed of the sampler's noise. Default 0; same seed, same grasps.
    #[serde(default)]
    pub seed: u64,
    /// Apply the paper's squeezing refinement (+0.05 rad per joint towards closing).
    /// Default false.
    #[serde(default)]
    pub squeeze: bool,
}

fn default_n() -> usize {
    8
}

/// The object of a request: exactly one field is set.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    /// A built-in pool id (`GET /v1/objects`), e.g. `mug/000`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub id: Option<String>,
    /// An uploaded triangle mesh (metres, object frame).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mesh: Option<MeshUpload>,
    /// A coloured point cloud, `[x, y, z, r, g, b]` per point: metres in the object frame,
    /// colours in [0, 1]. Resampled to the model's point count (farthest-point sampling when
    /// there are more, repeated in order when fewer).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points: Option<Vec<[f64; 6]>>,
}

/// Mesh file formats accepted for upload.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum MeshFormat {
    /// Wavefront OBJ (text).
    Obj,
    /// PLY (ASCII or binary).
    Ply,
}

/// An uploaded mesh file: its content as `text` or as `base64` (one of them).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MeshUpload {
    /// `obj` or `ply`.
    pub format: MeshFormat,
    /// The file's text (OBJ, ASCII PLY).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub text: Option<String>,
    /// The file's bytes, base64 (standard alphabet, padded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base64: Option<String>,
    /// A name for the answer's `object.id`. Default `upload`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
}

/// Three base64 PNG views.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ViewsSpec {
    /// Front view PNG, base64.
    pub front: String,
    /// Side view PNG, base64.
    pub side: String,
    /// Top view PNG, base64.
    pub top: String,
}

/// `POST /v1/grasps` answer.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GraspResponse {
    /// [`GRASPS_FORMAT`].
    pub format: String,
    /// The object as the model saw it.
    pub object: ObjectSummary,
    /// The instruction.
    pub instruction: String,
    /// The seed.
    pub seed: u64,
    /// Whether the squeezing refinement was applied.
    pub squeezed: bool,
    /// Frame of every pose: always `object`.
    pub frame: String,
    /// Seconds in the model (text encoding, sampling, affordance).
    pub model_seconds: f64,
    /// The model's points `[x, y, z]`, object frame, metres.
    pub points: Vec<[f32; 3]>,
    /// Predicted affordance per point, in [0, 1], in `points` order.
    pub affordance: Vec<f32>,
    /// Link names in the order of every grasp's `link_poses` (the links of
    /// `GET /v1/hand/mesh`).
    pub links: Vec<String>,
    /// The grasps.
    pub grasps: Vec<GraspOut>,
}

/// What the model was given.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ObjectSummary {
    /// Pool id, upload name, or `points`.
    pub id: String,
    /// `builtin`, `mesh` or `points`.
    pub source: String,
    /// Points given to the model.
    pub num_points: usize,
    /// Whether the views came with the request (else rendered).
    pub views_given: bool,
}

/// One generated grasp.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GraspOut {
    /// 31-D action `[t 3 (m), rot6d 6, q 22 (rad)]`, object frame.
    pub action: Vec<f64>,
    /// MuJoCo qpos of the Shadow Hand (qpos0 with the 22 joints written).
    pub qpos: Vec<f64>,
    /// `object_from_link` of every link in the answer's `links` order.
    pub link_poses: Vec<Pose>,
    /// Measured properties of the grasp.
    pub metrics: GraspMetricsOut,
}

/// A rigid pose.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Pose {
    /// Translation, metres.
    pub translation_m: [f64; 3],
    /// Rotation as a unit quaternion `[w, x, y, z]`.
    pub rotation_wxyz: [f64; 4],
}

/// Per-grasp metrics computed by the service.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GraspMetricsOut {
    /// Largest depth of the hand's surface vertices inside the object, metres; null when
    /// the object has no closed surface (a point cloud, or an open uploaded mesh).
    pub penetration_depth_m: Option<f64>,
    /// Hand vertices inside the object; null as above.
    pub hand_points_inside: Option<usize>,
    /// Model points within [`CONTACT_THRESHOLD_M`] of a hand vertex.
    pub contact_points: usize,
    /// Mean predicted affordance of those points; null when there is none.
    pub mean_affordance_at_contacts: Option<f64>,
    /// Sum over joints of how far `q` lies outside its limits, radians.
    pub joint_limit_excess_rad: f64,
}

/// Distance under which an object point counts as touched by the hand, metres.
pub const CONTACT_THRESHOLD_M: f64 = 0.005;

/// `GET /v1/objects` entry.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ObjectEntry {
    /// Pool id.
    pub id: String,
    /// Category.
    pub category: String,
    /// `train`, `test` or `unseen_reserve`.
    pub split: String,
    /// Longest distance between two points of the object, metres.
    pub max_diagonal_m: f64,
}

/// A mesh for drawing: flat arrays.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MeshOut {
    /// Name (object id or link name).
    pub name: String,
    /// Vertices `x0 y0 z0 x1 ...`, metres, in the object frame (objects) or link frame
    /// (hand links).
    pub vertices: Vec<f32>,
    /// Triangles `a0 b0 c0 a1 ...` (vertex indices).
    pub faces: Vec<u32>,
    /// One RGB colour (0–255) per face `r0 g0 b0 ...`; empty for hand links.
    pub face_colours: Vec<u8>,
}
