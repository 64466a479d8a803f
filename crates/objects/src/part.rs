//! Object parts and their semantics: role for grasping, afforded tasks, display colour.

use serde::{Deserialize, Serialize};

/// What a part means for a task-oriented grasp.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PartRole {
    /// The part gripped to use the object (a knife's handle, a mug's handle).
    Use,
    /// A part to keep the hand off (a knife's blade, a kettle's spout, a hot pan surface).
    Avoid,
    /// Neither: may be touched, not the preferred grip for use.
    Neutral,
}

/// A built-in part definition (static tables of the categories).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PartDef {
    /// Part name (`handle`, `blade`).
    pub name: &'static str,
    /// Role for grasping.
    pub role: PartRole,
    /// Tasks the part affords, as short verb phrases ("cut vegetables", "pour water").
    pub affords: &'static [&'static str],
    /// Display colour, sRGB 0–255.
    pub colour_rgb: [u8; 3],
}

/// A part of an object (owned form, as exported and as imported from a manifest).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartInfo {
    /// Part name.
    pub name: String,
    /// Role for grasping.
    pub role: PartRole,
    /// Tasks the part affords (short verb phrases).
    #[serde(default)]
    pub affords: Vec<String>,
    /// Display colour, sRGB 0–255.
    pub colour_rgb: [u8; 3],
}

impl From<&PartDef> for PartInfo {
    fn from(d: &PartDef) -> Self {
        PartInfo {
            name: d.name.to_string(),
            role: d.role,
            affords: d.affords.iter().map(|s| s.to_string()).collect(),
            colour_rgb: d.colour_rgb,
        }
    }
}
