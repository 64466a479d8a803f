//! The built-in categories: per category its split, parts with semantics, canonical frame, and
//! a seeded shape generator that composes an [`Sdf`] from primitives.
//!
//! Frames (all categories): right-handed, metres, z up, the object's tight bounding box centred
//! at the origin after generation (see [`crate::pool`]). Each category's `canonical_frame`
//! says where its x axis points (e.g. "handle towards +x").

use crate::part::PartDef;
use crate::sdf::Sdf;
use odg_core::math::Real;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Whether a category needs a task-oriented grasp (holding a knife by its handle to cut) or
/// only a stable one (pick and place), as the paper's test split defines it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Functionality {
    /// Task-oriented grasping is required.
    Functional,
    /// Any stable grasp is acceptable.
    NonFunctional,
}

/// Whether a category's instances may enter training data.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Exposure {
    /// Trained on, except its 3 held-out test instances.
    Seen,
    /// Never in any training set; evaluated only.
    Unseen,
}

/// The per-instance inputs of a shape generator.
pub struct ShapeCtx<'a> {
    /// Seeded generator for shape variety (ChaCha8, one stream per instance).
    pub rng: &'a mut ChaCha8Rng,
    /// The instance's size quantile in `(0, 1)`: instances of a category are stratified over
    /// it, so their sizes cover the category's range evenly.
    pub size_u: Real,
}

impl ShapeCtx<'_> {
    /// The size-driven value between `lo` and `hi` (linear in [`ShapeCtx::size_u`]).
    pub fn size(&self, lo: Real, hi: Real) -> Real {
        lo + (hi - lo) * self.size_u
    }
    /// A uniform draw in `[lo, hi)` for shape variety independent of size.
    pub fn vary(&mut self, lo: Real, hi: Real) -> Real {
        if hi > lo {
            self.rng.random_range(lo..hi)
        } else {
            lo
        }
    }
    /// A fair coin.
    pub fn coin(&mut self) -> bool {
        self.rng.random_bool(0.5)
    }
}

/// A built-in category.
#[derive(Clone, Copy)]
pub struct CategorySpec {
    /// Name as used in ids (`frying_pan/003`): lower case, underscores.
    pub name: &'static str,
    /// Functional or non-functional (the paper's test split).
    pub functionality: Functionality,
    /// Seen or unseen (unseen categories never enter training).
    pub exposure: Exposure,
    /// Parts, indexed by the part ids the generator writes.
    pub parts: &'static [PartDef],
    /// How the category's canonical frame is laid out (z up; what +x means).
    pub canonical_frame: &'static str,
    /// The number of size classes the generator's size range is designed to give (1, 2 or 3);
    /// the size-class rule computes the real number from the diagonals, and a test checks
    /// that they agree.
    pub designed_size_classes: u8,
    /// Thinnest feature, metres (a blade's thickness); the mesher's cell is at most half of it.
    pub min_feature_m: Real,
    /// The shape generator.
    pub build: fn(&mut ShapeCtx<'_>) -> Sdf,
}

impl std::fmt::Debug for CategorySpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CategorySpec")
            .field("name", &self.name)
            .finish_non_exhaustive()
    }
}

/// The split shared by every category of one table (the tables are grouped by it).
pub(super) struct Group {
    pub functionality: Functionality,
    pub exposure: Exposure,
}

impl Group {
    /// A category of this group.
    pub(super) const fn spec(
        &self,
        name: &'static str,
        parts: &'static [PartDef],
        canonical_frame: &'static str,
        designed_size_classes: u8,
        min_feature_m: Real,
        build: fn(&mut ShapeCtx<'_>) -> Sdf,
    ) -> CategorySpec {
        CategorySpec {
            name,
            functionality: self.functionality,
            exposure: self.exposure,
            parts,
            canonical_frame,
            designed_size_classes,
            min_feature_m,
            build,
        }
    }
}

/// Shorthand used by the category tables: a `PartDef` literal (promotable to `'static`).
macro_rules! part {
    ($name:expr, $role:expr, $affords:expr, $colour:expr) => {
        $crate::part::PartDef {
            name: $name,
            role: $role,
            affords: $affords,
            colour_rgb: $colour,
        }
    };
}

mod everyday;
mod food;
mod functional;
mod household;
mod nonfunctional;
mod real_robot;
pub mod shapes;
mod toys;

/// Every built-in category in a fixed order: the functional ones (the original table, then the
/// everyday ones added for the paper's full test set), the non-functional ones (the original
/// table, then food, household objects and toys), then the real-robot reserve. Instances do not
/// depend on the order (their streams are keyed by category name).
pub fn builtin_categories() -> Vec<CategorySpec> {
    let mut v = functional::categories();
    v.extend(everyday::categories());
    v.extend(nonfunctional::categories());
    v.extend(food::categories());
    v.extend(household::categories());
    v.extend(toys::categories());
    v.extend(real_robot::categories());
    v
}

/// Looks a built-in category up by name (normalised as [`normalise_category_name`]).
pub fn find_category(name: &str) -> Option<CategorySpec> {
    let wanted = normalise_category_name(name);
    builtin_categories().into_iter().find(|c| c.name == wanted)
}

/// A category name as the pool spells it: trimmed, lower case, runs of spaces and hyphens as
/// one underscore (`"Frying pan"`, `"frying-pan"` → `frying_pan`).
pub fn normalise_category_name(name: &str) -> String {
    let mut out = String::with_capacity(name.len());
    for ch in name.trim().chars() {
        if ch == ' ' || ch == '-' || ch == '_' {
            if !out.ends_with('_') {
                out.push('_');
            }
        } else {
            out.extend(ch.to_lowercase());
        }
    }
    out
}

/// The known names closest to `name` by edit distance (at most five, nearest first, then
/// alphabetical), joined for an error message: "did you mean mug, cup? (87 categories: see
/// `objects list`)". A known name that contains `name` or is contained in it counts as nearest.
pub fn closest_names<'a>(name: &str, known: impl Iterator<Item = &'a str>) -> String {
    let known: Vec<&str> = known.collect();
    let mut scored: Vec<(usize, &str)> = known
        .iter()
        .map(|k| {
            let d = if k.contains(name) || (name.len() >= 3 && name.contains(k)) {
                0
            } else {
                edit_distance(name, k)
            };
            (d, *k)
        })
        .collect();
    scored.sort();
    let limit = (name.chars().count() / 2).max(2);
    let near: Vec<&str> = scored
        .iter()
        .filter(|(d, _)| *d <= limit)
        .take(5)
        .map(|(_, k)| *k)
        .collect();
    let tail = format!(
        "{} categories: see `opendexgrasp objects list`",
        known.len()
    );
    if near.is_empty() {
        format!("none close ({tail})")
    } else {
        format!("did you mean {}? ({tail})", near.join(", "))
    }
}

/// Levenshtein distance over characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_with_spaces_hyphens_and_capitals_normalise_to_the_pool_spelling() {
        assert_eq!(normalise_category_name(" Frying pan "), "frying_pan");
        assert_eq!(normalise_category_name("frying-pan"), "frying_pan");
        assert_eq!(normalise_category_name("toy  -  car"), "toy_car");
        assert!(find_category("Table tennis bat").is_some());
    }

    #[test]
    fn an_unknown_name_suggests_the_closest_known_ones() {
        let known = ["mug", "cup", "kettle", "knife", "frying_pan"];
        let msg = closest_names("mugg", known.iter().copied());
        assert!(msg.starts_with("did you mean mug"), "{msg}");
        assert!(!msg.contains("frying_pan"), "{msg}");
        let msg = closest_names("pan", known.iter().copied());
        assert!(msg.contains("frying_pan"), "{msg}");
        let msg = closest_names("zzzzzzzzzz", known.iter().copied());
        assert!(msg.starts_with("none close"), "{msg}");
    }
}
