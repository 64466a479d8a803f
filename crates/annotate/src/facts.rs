//! What an annotator is told about one grasp.

use serde::{Deserialize, Serialize};

/// A part's role for grasping (mirrors `odg_objects::PartRole`, kept here so the annotator
/// does not depend on the object pool).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PartRoleFact {
    /// Gripped to use the object.
    Use,
    /// Keep the hand off.
    Avoid,
    /// Neither.
    Neutral,
}

/// One part of the object.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PartFact {
    pub name: String,
    pub role: PartRoleFact,
    /// Tasks the part affords, verb phrases ("cut vegetables").
    pub affords: Vec<String>,
}

/// One hand link's measured contact with one object part.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LinkContactFact {
    /// Hand link name (`robot0:ffdistal`).
    pub link: String,
    /// Object part name.
    pub part: String,
    /// Keypoints of the link in contact with the part.
    pub contacting: usize,
    /// All keypoints of the link.
    pub total: usize,
}

/// Everything an annotator receives about one grasp (besides the images).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GraspFacts {
    /// A key naming the grasp in messages and seeding the offline wording (`mug/003#17`).
    pub grasp_key: String,
    /// The name used in the prompt (`{instance_name}`): the category in plain words.
    pub object_name: String,
    /// Whether the category needs task-oriented grasps (functional category).
    pub functional_category: bool,
    /// The object's parts.
    pub parts: Vec<PartFact>,
    /// Measured contacts, links with at least one contacting keypoint.
    pub contacts: Vec<LinkContactFact>,
    /// The contact line in the paper's format.
    pub contact_text: String,
}

/// A finger of the hand (or the palm).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Finger {
    Thumb,
    Index,
    Middle,
    Ring,
    Little,
    Palm,
}

impl Finger {
    /// The plain name (`index`).
    pub fn word(self) -> &'static str {
        match self {
            Finger::Thumb => "thumb",
            Finger::Index => "index",
            Finger::Middle => "middle",
            Finger::Ring => "ring",
            Finger::Little => "little",
            Finger::Palm => "palm",
        }
    }
}

/// The segment of a finger a link is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Segment {
    Distal,
    Middle,
    Proximal,
    /// Knuckle, base, hub, metacarpal, palm.
    Base,
}

/// Finger and segment of a Shadow-Hand-style link name (`robot0:ffdistal`, `rh_thmiddle`,
/// `lfmetacarpal` → palm); `None` for a name that names no finger (wrist, forearm).
pub fn link_anatomy(link: &str) -> Option<(Finger, Segment)> {
    let short = link.rsplit(':').next().unwrap_or(link).to_ascii_lowercase();
    let short = short
        .strip_prefix("rh_")
        .or_else(|| short.strip_prefix("lh_"))
        .unwrap_or(&short)
        .to_string();
    if short.contains("palm") || short.contains("metacarpal") {
        return Some((Finger::Palm, Segment::Base));
    }
    let finger = match short.get(..2)? {
        "th" => Finger::Thumb,
        "ff" => Finger::Index,
        "mf" => Finger::Middle,
        "rf" => Finger::Ring,
        "lf" => Finger::Little,
        _ => return None,
    };
    let segment = if short.ends_with("distal") || short.ends_with("tip") {
        Segment::Distal
    } else if short.ends_with("middle") {
        Segment::Middle
    } else if short.ends_with("proximal") {
        Segment::Proximal
    } else {
        Segment::Base
    };
    Some((finger, segment))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shadow_link_names_map_to_fingers_and_segments() {
        assert_eq!(
            link_anatomy("robot0:ffdistal"),
            Some((Finger::Index, Segment::Distal))
        );
        assert_eq!(
            link_anatomy("robot0:thmiddle"),
            Some((Finger::Thumb, Segment::Middle))
        );
        assert_eq!(
            link_anatomy("rh_lfmetacarpal"),
            Some((Finger::Palm, Segment::Base))
        );
        assert_eq!(
            link_anatomy("robot0:palm"),
            Some((Finger::Palm, Segment::Base))
        );
        assert_eq!(
            link_anatomy("robot0:rfknuckle"),
            Some((Finger::Ring, Segment::Base))
        );
        assert_eq!(
            link_anatomy("robot0:mfproximal"),
            Some((Finger::Middle, Segment::Proximal))
        );
        assert_eq!(link_anatomy("robot0:forearm"), None);
    }
}
