//! MuJoCo scenes for the hand plus one object, generated as MJCF text and compiled.
//!
//! World frame = object frame: the object's body starts at the origin with identity
//! orientation. The hand root (`robot0:palm`) is a mocap body, i.e. held kinematically at the
//! pose the protocol sets (fixed at the grasp pose, or moved pregrasp → grasp); the 22 finger
//! joints each get a position actuator (`drive:<joint>`), in the order of
//! [`crate::hand_mjcf::ShadowHandMjcf::finger_joints`].

use crate::config::{FrictionCone, SimConfig};
use crate::error::SimError;
use crate::hand_mjcf::{PALM_BODY, ROOT_POSE_PLACEHOLDER, ShadowHandMjcf, xml_escape};
use crate::object::ObjectShape;
use mujoco_rs::prelude::{MjModel, MjtObjBase as MjtObj};
use odg_core::NUM_FINGER_JOINTS;
use std::fmt::Write as _;

/// Name of the object body.
pub const OBJECT_BODY: &str = "object";

/// What the object may do in a scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ObjectMotion {
    /// A free body under the given gravity along −z (m/s², 0 for none).
    Free { gravity_mps2: f64 },
    /// Welded to the world (settling: the fingers move, the object does not).
    Fixed,
}

/// A compiled scene and the indices the protocols use.
#[derive(Debug)]
pub struct Scene {
    /// The compiled model.
    pub model: MjModel,
    /// The generated MJCF (for debugging: `opendexgrasp sim eval --dump-scene`).
    pub mjcf: String,
    /// Index of the hand root in `mocap_pos` / `mocap_quat`, if the scene has a hand.
    pub hand_mocap: Option<usize>,
    /// Body id of the object.
    pub object_body: usize,
    /// `qpos` address of the object's free joint (7 numbers: position, quaternion wxyz).
    pub object_qpos_adr: Option<usize>,
    /// `qpos` address of each finger joint, in action order.
    pub finger_qpos_adr: Vec<usize>,
    /// Joint id of each finger joint, in action order.
    pub finger_joint_ids: Vec<usize>,
    /// Finger joint limits `[lo, hi]`, radians, in action order.
    pub finger_range_rad: Vec<[f64; 2]>,
    /// Finger joint names, in action order.
    pub finger_names: Vec<String>,
}

/// Writes the MJCF of a scene. `hand` is `None` for an object-only scene.
pub fn scene_mjcf(
    hand: Option<&ShadowHandMjcf>,
    object: &ObjectShape,
    motion: ObjectMotion,
    config: &SimConfig,
) -> String {
    let p = &config.physics;
    let gravity = match motion {
        ObjectMotion::Free { gravity_mps2 } => gravity_mps2,
        ObjectMotion::Fixed => 0.0,
    };
    let cone = match p.cone {
        FrictionCone::Pyramidal => "pyramidal",
        FrictionCone::Elliptic => "elliptic",
    };
    let mut s = String::new();
    let _ = write!(s, "<mujoco model=\"odg-grasp\">");
    let mesh_dir = hand
        .map(|h| h.mesh_dir.display().to_string())
        .unwrap_or_else(|| ".".into());
    let _ = write!(
        s,
        "<compiler angle=\"radian\" autolimits=\"true\" meshdir=\"{}\"/>",
        xml_escape(&mesh_dir)
    );
    let _ = write!(
        s,
        "<option timestep=\"{}\" integrator=\"{}\" cone=\"{cone}\" impratio=\"{}\" noslip_iterations=\"{}\" iterations=\"{}\" gravity=\"0 0 {}\"/>",
        p.timestep_s,
        p.integrator.mjcf(),
        p.impratio,
        p.noslip_iterations,
        p.solver_iterations,
        -gravity
    );
    // MuJoCo sizes the arena from the model (15 MiB here), too small for a contact-rich step
    // of a deeply penetrating grasp; see `PhysicsConfig::arena_kib`.
    let _ = write!(s, "<size memory=\"{}K\"/>", p.arena_kib);
    if let Some(h) = hand {
        s.push_str(&h.defaults_xml);
    }
    s.push_str("<asset>");
    if let Some(h) = hand {
        s.push_str(&h.assets_xml);
    }
    for (i, piece) in object.pieces.iter().enumerate() {
        let _ = write!(
            s,
            "<mesh name=\"object_piece_{i}\" inertia=\"convex\" vertex=\""
        );
        for v in &piece.points {
            let _ = write!(s, "{} {} {} ", v.x, v.y, v.z);
        }
        s.push_str("\"/>");
    }
    s.push_str("</asset><worldbody>");
    if let Some(h) = hand {
        s.push_str(&h.palm_body_xml.replace(
            ROOT_POSE_PLACEHOLDER,
            "mocap=\"true\" pos=\"0 0 0\" quat=\"1 0 0 0\"",
        ));
    }
    let _ = write!(s, "<body name=\"{OBJECT_BODY}\" pos=\"0 0 0\">");
    if matches!(motion, ObjectMotion::Free { .. }) {
        s.push_str("<freejoint name=\"object:free\"/>");
    }
    let m = &object.mass;
    let i = &m.inertia_about_com_kgm2;
    let _ = write!(
        s,
        "<inertial pos=\"{} {} {}\" mass=\"{}\" fullinertia=\"{} {} {} {} {} {}\"/>",
        m.com_in_object.x,
        m.com_in_object.y,
        m.com_in_object.z,
        m.mass_kg,
        i[(0, 0)],
        i[(1, 1)],
        i[(2, 2)],
        i[(0, 1)],
        i[(0, 2)],
        i[(1, 2)]
    );
    let o = &config.object;
    for k in 0..object.pieces.len() {
        let _ = write!(
            s,
            "<geom name=\"object_piece_{k}\" type=\"mesh\" mesh=\"object_piece_{k}\" contype=\"1\" conaffinity=\"1\" condim=\"{}\" friction=\"{} {} {}\" rgba=\"0.8 0.5 0.3 1\"/>",
            o.condim, o.sliding_friction, o.torsional_friction_m, o.rolling_friction_m
        );
    }
    s.push_str("</body></worldbody>");
    if let Some(h) = hand {
        s.push_str(&h.contact_xml);
        s.push_str("<actuator>");
        let d = &config.drive;
        for j in &h.finger_joints {
            let _ = write!(
                s,
                "<position name=\"drive:{n}\" joint=\"{n}\" kp=\"{}\" ctrlrange=\"{} {}\" forcerange=\"{} {}\"/>",
                d.kp_nm_per_rad,
                j.range_rad[0],
                j.range_rad[1],
                -d.force_limit_nm,
                d.force_limit_nm,
                n = xml_escape(&j.name)
            );
        }
        s.push_str("</actuator>");
    }
    s.push_str("</mujoco>");
    s
}

impl Scene {
    /// Generates and compiles a scene; `scene` names it in errors.
    pub fn try_build(
        scene: &'static str,
        hand: Option<&ShadowHandMjcf>,
        object: &ObjectShape,
        motion: ObjectMotion,
        config: &SimConfig,
    ) -> Result<Self, SimError> {
        let mjcf = scene_mjcf(hand, object, motion, config);
        // Before any thread steps this scene: MuJoCo errors become `SimError::MujocoFatal`.
        crate::fatal::install_handler();
        let model = MjModel::from_xml_string(&mjcf).map_err(|e| {
            let reason = e.to_string();
            if reason.contains("object_piece") {
                SimError::ObjectMesh {
                    reason: format!("MuJoCo rejected the object: {reason}"),
                }
            } else {
                SimError::Compile { scene, reason }
            }
        })?;
        let id = |t: MjtObj, name: &str| model.name_to_id(t, name);
        let object_body =
            id(MjtObj::mjOBJ_BODY, OBJECT_BODY).expect("the scene declares the object body");
        let object_qpos_adr =
            id(MjtObj::mjOBJ_JOINT, "object:free").map(|j| model.jnt_qposadr()[j] as usize);
        let (hand_mocap, finger_joint_ids, finger_range_rad, finger_names) = match hand {
            Some(h) => {
                let palm = id(MjtObj::mjOBJ_BODY, PALM_BODY).expect("the scene declares the palm");
                let mocap = model.body_mocapid()[palm];
                assert!(
                    mocap >= 0,
                    "the palm must be a mocap body (got mocap id {mocap})"
                );
                let mut adr = Vec::with_capacity(NUM_FINGER_JOINTS);
                for j in &h.finger_joints {
                    let jid = id(MjtObj::mjOBJ_JOINT, &j.name).unwrap_or_else(|| {
                        panic!("finger joint {} missing from the compiled scene", j.name)
                    });
                    adr.push(jid);
                }
                assert_eq!(
                    model.ffi().nu as usize,
                    NUM_FINGER_JOINTS,
                    "one drive per finger joint"
                );
                (
                    Some(mocap as usize),
                    adr,
                    h.finger_joints.iter().map(|j| j.range_rad).collect(),
                    h.finger_joints.iter().map(|j| j.name.clone()).collect(),
                )
            }
            None => (None, Vec::new(), Vec::new(), Vec::new()),
        };
        let finger_qpos_adr = finger_joint_ids
            .iter()
            .map(|&j| model.jnt_qposadr()[j] as usize)
            .collect();
        Ok(Scene {
            model,
            mjcf,
            hand_mocap,
            object_body,
            object_qpos_adr,
            finger_qpos_adr,
            finger_joint_ids,
            finger_range_rad,
            finger_names,
        })
    }
}
