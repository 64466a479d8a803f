//! The gymnasium-robotics Shadow Hand MJCF, cut at the palm for grasp scenes.
//!
//! The upstream files (`robot.xml`, `shared.xml`, `shared_asset.xml`) describe a hand mounted
//! on a forearm with two wrist joints, 20 actuators and tendon couplings between J1 and J0 of
//! each finger. A grasp scene needs the hand *root* (the `robot0:palm` body frame, the root
//! frame of `odg_core::GraspAction`) held at the grasp pose and every finger joint driven
//! independently, so this module keeps:
//! - the `robot0:palm` subtree verbatim (bodies, inertials, finger joints, collision and visual
//!   geoms, sites), without the wrist joint `robot0:WRJ0` (and without the forearm, the wrist
//!   body and `robot0:WRJ1`: the root is fixed, so they cannot move);
//! - the default classes, the explicit finger–finger contact pairs and the mesh / material
//!   assets the subtree uses;
//!
//! and drops the tendons, the sensors and the 20 upstream actuators (the scene adds one
//! position actuator per finger joint instead). `user` attributes are dropped (they only
//! carry the upstream robot's ids).

use crate::error::SimError;
use odg_core::NUM_FINGER_JOINTS;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Name of the hand root body (the action's root frame).
pub const PALM_BODY: &str = "robot0:palm";
/// The wrist joint inside the palm body, removed because the root is held fixed.
const WRIST_JOINT_IN_PALM: &str = "robot0:WRJ0";

/// One finger joint as the MJCF declares it.
#[derive(Clone, Debug, PartialEq)]
pub struct FingerJoint {
    /// MJCF name, e.g. `robot0:FFJ3`.
    pub name: String,
    /// Lower and upper limit, radians.
    pub range_rad: [f64; 2],
}

/// The Shadow Hand pieces a scene is assembled from, as MJCF text fragments.
#[derive(Clone, Debug)]
pub struct ShadowHandMjcf {
    /// The folder the MJCF was read from (`.../assets/hand`).
    pub dir: PathBuf,
    /// The folder the hand meshes live in (absolute; `../stls/hand` from `dir`).
    pub mesh_dir: PathBuf,
    /// `<default>...</default>` from `shared.xml`.
    pub defaults_xml: String,
    /// `<contact>...</contact>` (finger–finger pairs) from `shared.xml`.
    pub contact_xml: String,
    /// Mesh and material assets (no textures) from `shared_asset.xml`, without the `<asset>` tag.
    pub assets_xml: String,
    /// The palm subtree without WRJ0 and without its `pos`/`euler`; the scene writes the
    /// attribute placeholder `{ROOT_POSE}` into the opening tag.
    pub palm_body_xml: String,
    /// The 22 finger joints in MJCF (depth-first) order: FF, MF, RF, LF, TH.
    pub finger_joints: Vec<FingerJoint>,
}

/// Placeholder in [`ShadowHandMjcf::palm_body_xml`] that the scene replaces by the root pose
/// attributes.
pub(crate) const ROOT_POSE_PLACEHOLDER: &str = "{ROOT_POSE}";

impl ShadowHandMjcf {
    /// Reads the hand from the folder `odg_core::paths::shadow_hand_mjcf_dir()` (installed by
    /// `bash scripts/setup`).
    pub fn try_load_default() -> Result<Self, SimError> {
        Self::try_load(&odg_core::paths::shadow_hand_mjcf_dir())
    }

    /// Reads `robot.xml`, `shared.xml` and `shared_asset.xml` from `dir`.
    pub fn try_load(dir: &Path) -> Result<Self, SimError> {
        let read = |name: &str| -> Result<String, SimError> {
            let path = dir.join(name);
            if !path.is_file() {
                return Err(SimError::HandModelMissing { path });
            }
            std::fs::read_to_string(&path).map_err(|e| SimError::HandModel {
                path,
                reason: e.to_string(),
            })
        };
        let robot = read("robot.xml")?;
        let shared = read("shared.xml")?;
        let shared_asset = read("shared_asset.xml")?;
        let bad = |name: &str, reason: String| SimError::HandModel {
            path: dir.join(name),
            reason,
        };

        let robot_doc =
            roxmltree::Document::parse(&robot).map_err(|e| bad("robot.xml", e.to_string()))?;
        let palm = robot_doc
            .descendants()
            .find(|n| n.has_tag_name("body") && n.attribute("name") == Some(PALM_BODY))
            .ok_or_else(|| bad("robot.xml", format!("no body named {PALM_BODY}")))?;
        // The palm inherits the forearm's childclass; make that explicit on the cut root.
        let childclass = palm
            .ancestors()
            .find_map(|a| a.attribute("childclass"))
            .ok_or_else(|| bad("robot.xml", "no childclass above the palm".into()))?
            .to_string();
        let mut palm_body_xml = String::new();
        write_palm(&palm, &childclass, &mut palm_body_xml);

        let mut finger_joints = Vec::new();
        for j in palm.descendants().filter(|n| n.has_tag_name("joint")) {
            let name = j.attribute("name").unwrap_or_default();
            if name == WRIST_JOINT_IN_PALM {
                continue;
            }
            let range = j
                .attribute("range")
                .and_then(parse_pair)
                .ok_or_else(|| bad("robot.xml", format!("joint {name} has no numeric range")))?;
            finger_joints.push(FingerJoint {
                name: name.to_string(),
                range_rad: range,
            });
        }
        if finger_joints.len() != NUM_FINGER_JOINTS {
            return Err(bad(
                "robot.xml",
                format!(
                    "expected {NUM_FINGER_JOINTS} finger joints under {PALM_BODY}, found {}",
                    finger_joints.len()
                ),
            ));
        }

        let shared_doc =
            roxmltree::Document::parse(&shared).map_err(|e| bad("shared.xml", e.to_string()))?;
        let section = |tag: &str| -> Result<String, SimError> {
            let node = shared_doc
                .root_element()
                .children()
                .find(|n| n.has_tag_name(tag))
                .ok_or_else(|| bad("shared.xml", format!("no <{tag}> section")))?;
            let mut s = String::new();
            write_element(&node, &mut s, &|_| true);
            Ok(s)
        };
        let defaults_xml = section("default")?;
        let contact_xml = section("contact")?;

        let asset_doc = roxmltree::Document::parse(&shared_asset)
            .map_err(|e| bad("shared_asset.xml", e.to_string()))?;
        let mut assets_xml = String::new();
        for n in asset_doc
            .root_element()
            .children()
            .filter(|n| n.is_element())
        {
            // Textures (and materials using them) are for rendering only.
            let keep = n.has_tag_name("mesh")
                || (n.has_tag_name("material") && n.attribute("texture").is_none());
            if keep {
                write_element(&n, &mut assets_xml, &|_| true);
            }
        }
        let mesh_dir = dir.join("../stls/hand");
        let mesh_dir = mesh_dir
            .canonicalize()
            .map_err(|_| SimError::HandModelMissing {
                path: mesh_dir.clone(),
            })?;
        Ok(ShadowHandMjcf {
            dir: dir.to_path_buf(),
            mesh_dir,
            defaults_xml,
            contact_xml,
            assets_xml,
            palm_body_xml,
            finger_joints,
        })
    }
}

fn parse_pair(s: &str) -> Option<[f64; 2]> {
    let v: Vec<f64> = s
        .split_whitespace()
        .map(|t| t.parse().ok())
        .collect::<Option<_>>()?;
    (v.len() == 2).then(|| [v[0], v[1]])
}

/// Writes the palm subtree; the root tag gets the childclass and the pose placeholder.
fn write_palm(palm: &roxmltree::Node, childclass: &str, out: &mut String) {
    let _ = write!(
        out,
        "<body name=\"{PALM_BODY}\" childclass=\"{childclass}\" {ROOT_POSE_PLACEHOLDER}>"
    );
    for c in palm.children().filter(|c| c.is_element()) {
        if c.has_tag_name("joint") && c.attribute("name") == Some(WRIST_JOINT_IN_PALM) {
            continue;
        }
        write_element(&c, out, &|_| true);
    }
    out.push_str("</body>");
}

/// Serialises an element and its element children, dropping `user` attributes.
fn write_element(
    node: &roxmltree::Node,
    out: &mut String,
    keep: &dyn Fn(&roxmltree::Node) -> bool,
) {
    if !keep(node) {
        return;
    }
    let tag = node.tag_name().name();
    let _ = write!(out, "<{tag}");
    for a in node.attributes() {
        if a.name() == "user" {
            continue;
        }
        let _ = write!(out, " {}=\"{}\"", a.name(), xml_escape(a.value()));
    }
    let children: Vec<_> = node.children().filter(|c| c.is_element()).collect();
    if children.is_empty() {
        out.push_str("/>");
    } else {
        out.push('>');
        for c in children {
            write_element(&c, out, keep);
        }
        let _ = write!(out, "</{tag}>");
    }
}

pub(crate) fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hand() -> ShadowHandMjcf {
        ShadowHandMjcf::try_load_default()
            .unwrap_or_else(|e| panic!("{e} (run bash scripts/setup)"))
    }

    #[test]
    fn palm_subtree_has_22_finger_joints_in_mjcf_order_and_no_wrist() {
        let h = hand();
        let names: Vec<_> = h
            .finger_joints
            .iter()
            .map(|j| j.name.trim_start_matches("robot0:"))
            .collect();
        assert_eq!(&names[..4], &["FFJ3", "FFJ2", "FFJ1", "FFJ0"]);
        assert_eq!(&names[12..17], &["LFJ4", "LFJ3", "LFJ2", "LFJ1", "LFJ0"]);
        assert_eq!(&names[17..], &["THJ4", "THJ3", "THJ2", "THJ1", "THJ0"]);
        assert!(!h.palm_body_xml.contains("WRJ"), "wrist joints must be cut");
        assert_eq!(h.finger_joints[18].range_rad, [0.0, 1.222]);
    }

    #[test]
    fn missing_folder_names_the_file() {
        let e = ShadowHandMjcf::try_load(Path::new("/nonexistent/hand"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("/nonexistent/hand/robot.xml") && e.contains("scripts/setup"),
            "{e}"
        );
    }
}
