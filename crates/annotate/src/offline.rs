//! The offline annotator: a deterministic **stand-in for a VLM**, used where no VLM is
//! reachable. It writes the same JSON from the object's part semantics and the measured
//! contacts, never from the images.
//!
//! Rules:
//! - Contact mass of a part = contacting keypoints summed over the links touching it.
//! - Grasp type from which links touch (any part): `power` = palm + at least two digits
//!   (thumb counts); `precision` = thumb + at least two other fingers, no palm; `pinch` =
//!   thumb + one finger touching with its distal segment; `lateral` = thumb + the index
//!   finger touching only with its middle/proximal segments (its side); `hook` = fingers
//!   without the thumb and without the palm; `support` = palm or thumb alone.
//! - Functional when the category is functional, it has a use part, at least
//!   [`OfflineAnnotator::min_use_share`] (default 0.6) of the contact mass is on use parts,
//!   none is on avoid parts, the type is power/precision/pinch/lateral, and the thumb or palm
//!   touches a use part (opposition on the part that is used).
//! - Descriptions: five of a per-type pool of sentences, each naming the grasp type and the
//!   dominant part (most contact mass) and mentioning only digits that touch; with a second
//!   part touched, one sentence may name it and what touches it.
//! - Instructions: functional → tasks the gripped use part affords, placed in varied
//!   sentence frames; non-functional → transport or repositioning tasks. Target part: the
//!   gripped use part / the dominant part.
//! - Wording: the pools are shuffled by a ChaCha8 stream seeded from the seed and the grasp
//!   key (FNV-1a), so the same grasp and seed give the same text.

use crate::error::AnnotateError;
use crate::facts::{Finger, GraspFacts, PartRoleFact, Segment, link_anatomy};
use crate::record::AnnotationRecord;
use crate::schema::{Annotation, ITEMS_PER_LIST, validate_annotation};
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};

/// The `annotator` value of offline records.
pub const OFFLINE_ANNOTATOR_ID: &str = "offline-v1";

/// Grasp type derived from which links touch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GraspType {
    Power,
    Precision,
    Pinch,
    Lateral,
    Hook,
    Support,
}

impl GraspType {
    /// The lower-case word (`power`).
    pub fn word(self) -> &'static str {
        match self {
            GraspType::Power => "power",
            GraspType::Precision => "precision",
            GraspType::Pinch => "pinch",
            GraspType::Lateral => "lateral",
            GraspType::Hook => "hook",
            GraspType::Support => "support",
        }
    }
}

/// The offline annotator's settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OfflineAnnotator {
    /// Wording seed. Default 0.
    pub seed: u64,
    /// Share of the contact mass that must be on use parts for a functional grasp. Default 0.6.
    pub min_use_share: f64,
}

impl Default for OfflineAnnotator {
    fn default() -> Self {
        OfflineAnnotator {
            seed: 0,
            min_use_share: 0.6,
        }
    }
}

/// What the contacts say, digested.
#[derive(Clone, Debug)]
struct Digest {
    grasp_type: GraspType,
    /// Parts by decreasing contact mass (ties: name order).
    parts_by_mass: Vec<(String, usize)>,
    /// Digits (and palm) touching each part.
    touching: BTreeMap<String, BTreeSet<Finger>>,
    /// All digits touching, and the segments per digit.
    segments: BTreeMap<Finger, BTreeSet<Segment>>,
    functional: bool,
    target_part: String,
}

/// FNV-1a 64 of `s`'s bytes (the same function as `odg_core::digest::fnv1a_bytes`; this
/// crate does not depend on odg-core).
pub(crate) fn fnv1a(s: &str) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for b in s.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    h
}

fn finger_list(fingers: &[Finger]) -> String {
    let words: Vec<&str> = fingers.iter().map(|f| f.word()).collect();
    match words.len() {
        0 => String::new(),
        1 => format!("{} finger", words[0]),
        2 => format!("{} and {} fingers", words[0], words[1]),
        _ => format!(
            "{} and {} fingers",
            words[..words.len() - 1].join(", "),
            words[words.len() - 1]
        ),
    }
}

fn count_word(n: usize) -> &'static str {
    ["no", "one", "two", "three", "four", "five"][n.min(5)]
}

/// `"thumb"`, `"palm"`, `"thumb and index finger"`, `"palm and middle finger"`.
fn who(set: &BTreeSet<Finger>) -> String {
    let mut parts = Vec::new();
    if set.contains(&Finger::Palm) {
        parts.push("palm".to_string());
    }
    if set.contains(&Finger::Thumb) {
        parts.push("thumb".to_string());
    }
    let fingers: Vec<Finger> = set
        .iter()
        .copied()
        .filter(|f| !matches!(f, Finger::Palm | Finger::Thumb))
        .collect();
    if !fingers.is_empty() {
        parts.push(finger_list(&fingers));
    }
    match parts.len() {
        1 => parts.remove(0),
        _ => {
            let last = parts.pop().unwrap_or_default();
            format!("{} and {last}", parts.join(", "))
        }
    }
}

fn capitalise(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_uppercase().collect::<String>() + c.as_str(),
        None => String::new(),
    }
}

impl OfflineAnnotator {
    fn digest(&self, facts: &GraspFacts) -> Result<Digest, AnnotateError> {
        let bad = |reason: String| AnnotateError::BadFacts {
            grasp: facts.grasp_key.clone(),
            reason,
        };
        let mut mass: BTreeMap<String, usize> = BTreeMap::new();
        let mut touching: BTreeMap<String, BTreeSet<Finger>> = BTreeMap::new();
        let mut segments: BTreeMap<Finger, BTreeSet<Segment>> = BTreeMap::new();
        for c in facts.contacts.iter().filter(|c| c.contacting > 0) {
            if !facts.parts.iter().any(|p| p.name == c.part) {
                return Err(bad(format!(
                    "contact on part `{}`, which the object does not have",
                    c.part
                )));
            }
            *mass.entry(c.part.clone()).or_default() += c.contacting;
            if let Some((finger, seg)) = link_anatomy(&c.link) {
                touching.entry(c.part.clone()).or_default().insert(finger);
                segments.entry(finger).or_default().insert(seg);
            }
        }
        let total: usize = mass.values().sum();
        if total == 0 || segments.is_empty() {
            return Err(bad(
                "no hand link touches the object (no contact to describe)".into(),
            ));
        }
        let mut parts_by_mass: Vec<(String, usize)> = mass.into_iter().collect();
        parts_by_mass.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
        let palm = segments.contains_key(&Finger::Palm);
        let thumb = segments.contains_key(&Finger::Thumb);
        let others: Vec<Finger> = segments
            .keys()
            .copied()
            .filter(|f| !matches!(f, Finger::Palm | Finger::Thumb))
            .collect();
        let grasp_type = if palm && others.len() + thumb as usize >= 2 {
            GraspType::Power
        } else if palm || others.is_empty() {
            GraspType::Support
        } else if !thumb {
            GraspType::Hook
        } else if others.len() >= 2 {
            GraspType::Precision
        } else if others[0] == Finger::Index && !segments[&Finger::Index].contains(&Segment::Distal)
        {
            GraspType::Lateral
        } else {
            GraspType::Pinch
        };
        let role = |name: &str| facts.parts.iter().find(|p| p.name == name).map(|p| p.role);
        let on = |r: PartRoleFact| {
            parts_by_mass
                .iter()
                .filter(|(p, _)| role(p) == Some(r))
                .map(|(_, m)| *m)
                .sum::<usize>()
        };
        let use_share = on(PartRoleFact::Use) as f64 / total as f64;
        let gripped_use = parts_by_mass
            .iter()
            .find(|(p, _)| {
                role(p) == Some(PartRoleFact::Use)
                    && touching
                        .get(p)
                        .is_some_and(|t| t.contains(&Finger::Thumb) || t.contains(&Finger::Palm))
            })
            .map(|(p, _)| p.clone());
        let functional = facts.functional_category
            && use_share >= self.min_use_share
            && on(PartRoleFact::Avoid) == 0
            && matches!(
                grasp_type,
                GraspType::Power | GraspType::Precision | GraspType::Pinch | GraspType::Lateral
            )
            && gripped_use.is_some();
        let target_part = if functional {
            gripped_use.clone().unwrap_or_default()
        } else {
            parts_by_mass[0].0.clone()
        };
        Ok(Digest {
            grasp_type,
            parts_by_mass,
            touching,
            segments,
            functional,
            target_part,
        })
    }

    /// The grasp type the contacts give (see the module docs).
    pub fn grasp_type(&self, facts: &GraspFacts) -> Result<GraspType, AnnotateError> {
        Ok(self.digest(facts)?.grasp_type)
    }

    /// Annotates one grasp. Errors: [`AnnotateError::BadFacts`] when nothing touches or a
    /// contact names a part the object lacks.
    pub fn annotate(&self, facts: &GraspFacts) -> Result<AnnotationRecord, AnnotateError> {
        let d = self.digest(facts)?;
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed ^ fnv1a(&facts.grasp_key));
        let object = facts.object_name.as_str();
        let part = d.parts_by_mass[0].0.as_str();
        let t = d.grasp_type.word();
        let on_part = d.touching.get(part).cloned().unwrap_or_default();
        let fingers: Vec<Finger> = d
            .segments
            .keys()
            .copied()
            .filter(|f| !matches!(f, Finger::Palm | Finger::Thumb))
            .collect();
        let fl = finger_list(&fingers);
        let n = count_word(fingers.len());
        let tips = if fingers
            .iter()
            .all(|f| d.segments[f].iter().all(|s| *s == Segment::Distal))
        {
            "fingertips"
        } else {
            "finger pads"
        };
        let all = who(&d.segments.keys().copied().collect());
        let mut pool: Vec<String> = match d.grasp_type {
            GraspType::Power => vec![
                format!(
                    "A power grasp wraps the {fl} around the {part}, pressing it into the palm."
                ),
                format!(
                    "The {part} sits against the palm in a power grip, with {n} fingers curled around it."
                ),
                format!("Whole-hand power grasp on the {part}: the palm and {fl} share the load."),
                format!(
                    "Palm contact backs this power grasp of the {object}'s {part} for a stable hold."
                ),
                format!("In this power grasp the {all} enclose the {part} of the {object}."),
                if d.segments.contains_key(&Finger::Thumb) {
                    format!(
                        "The thumb closes over the {part}, opposing the {fl} in a firm power grasp."
                    )
                } else {
                    format!(
                        "A thumb-free power grasp hooks the {fl} around the {part} against the palm."
                    )
                },
            ],
            GraspType::Precision => vec![
                format!("A precision grasp holds the {part} between the thumb and the {fl}."),
                format!(
                    "The thumb opposes {n} {tips} on the {part} in a precision grip, palm clear."
                ),
                format!("Precision hold on the {part}, with the {fl} pressing against the thumb."),
                format!(
                    "Only the thumb and {fl} touch the {part} in this dexterous precision grasp."
                ),
                format!("The {object} is held at its {part} by a {n}-finger precision grip."),
                format!(
                    "A light precision grasp balances the {part} on the thumb and {tips}, palm off the {object}."
                ),
            ],
            GraspType::Pinch => vec![
                format!("A pinch grasp squeezes the {part} between the thumb and the {fl}."),
                format!("The thumb and {fl} meet on the {part} in a two-digit pinch."),
                format!("Two-digit pinch on the {part}: thumb on one side, {fl} on the other."),
                format!("The {part} is held in a light pinch by the thumb and {fl} alone."),
                format!(
                    "A delicate pinch grip holds the {object}'s {part} with the palm off the object."
                ),
                format!("Thumb and {fl} opposition pinches the {part} with a small contact area."),
            ],
            GraspType::Lateral => vec![
                format!(
                    "A lateral grasp presses the {part} between the thumb and the side of the index finger."
                ),
                format!(
                    "The thumb clamps the {part} against the curled index finger in a lateral grip."
                ),
                format!(
                    "Key-style lateral pinch on the {part}, the thumb pad against the index finger's side."
                ),
                format!(
                    "Lateral hold: the {part} is wedged between the thumb and the bent index finger."
                ),
                format!(
                    "A side-opposition lateral grasp secures the {part} without the index fingertip."
                ),
                format!(
                    "The {object}'s {part} is held in a lateral grip by the thumb and index finger."
                ),
            ],
            GraspType::Hook => vec![
                format!("A hook grasp curls the {fl} around the {part} without the thumb."),
                format!("The {part} hangs on the bent {fl} in a thumbless hook grip."),
                format!("The {fl} wrap over the {part} like a hook, with no thumb contact."),
                format!(
                    "Hook hold on the {part}: {n} curled fingers carry it, the palm and thumb free."
                ),
                format!("The {object} dangles from the {fl} hooked around its {part}."),
                format!("Only the {fl} touch the {part} in this open hook grasp."),
            ],
            GraspType::Support => vec![
                format!(
                    "The {part} rests against the {all} in a support pose with no finger closing."
                ),
                format!("Support contact only: the {all} touches the {part} without wrapping it."),
                format!(
                    "An open-hand support hold: the {all} presses on the {part} while no finger touches it."
                ),
                format!(
                    "The {all} props up the {part} of the {object} in a non-enclosing support."
                ),
                format!("In this support pose the {object}'s {part} lies against the {all}."),
                format!(
                    "A support contact of the {all} on the {part}, the fingers left off the object."
                ),
            ],
        };
        if let Some((part2, _)) = d.parts_by_mass.get(1) {
            let who2 = who(&d.touching.get(part2).cloned().unwrap_or_default());
            let who1 = who(&on_part);
            pool.push(format!("In this {t} grasp the {who1} holds the {part} while the {who2} also touches the {part2}."));
        }
        pool.shuffle(&mut rng);
        let descriptions: Vec<String> = pool.into_iter().take(ITEMS_PER_LIST).collect();

        let target = d.target_part.clone();
        let instructions: Vec<String> = if d.functional {
            let affords: Vec<String> = facts
                .parts
                .iter()
                .find(|p| p.name == target)
                .map(|p| p.affords.clone())
                .unwrap_or_default();
            let mut tasks: Vec<String> = affords
                .iter()
                .filter(|a| !a.starts_with("hold "))
                .cloned()
                .collect();
            if tasks.is_empty() {
                tasks = affords.clone();
            }
            if tasks.is_empty() {
                tasks.push(format!("use the {object}"));
            }
            let frames: [&dyn Fn(&str) -> String; 8] = [
                &|t| format!("Use this grip to {t}."),
                &|t| format!("{} with steady control over the {object}.", capitalise(t)),
                &|t| format!("Keep this hold and {t} in one smooth motion."),
                &|t| format!("This hold lets you {t} comfortably."),
                &|t| format!("Get ready to {t} with the {object}."),
                &|t| {
                    format!(
                        "{}, keeping the {object} stable in the hand.",
                        capitalise(t)
                    )
                },
                &|t| format!("Apply this grasp when you need to {t}."),
                &|t| format!("Time to {t} using the {object} as it is held."),
            ];
            let mut order: Vec<usize> = (0..frames.len()).collect();
            order.shuffle(&mut rng);
            let mut task_order: Vec<usize> = (0..tasks.len()).collect();
            task_order.shuffle(&mut rng);
            (0..ITEMS_PER_LIST)
                .map(|i| frames[order[i]](&tasks[task_order[i % tasks.len()]]))
                .collect()
        } else {
            let mut pool = vec![
                format!("Pick up the {object} and place it on the shelf."),
                format!("Hand the {object} over to another person."),
                format!("Move the {object} to the other side of the table."),
                format!("Lift the {object} and put it into a storage box."),
                format!("Carry the {object} across the room to the counter."),
                format!("Reposition the {object} closer to the edge of the table."),
                format!("Take the {object} off the table and set it on the tray."),
                format!("Pass the {object} to someone standing nearby."),
            ];
            pool.shuffle(&mut rng);
            pool.truncate(ITEMS_PER_LIST);
            pool
        };
        let annotation = validate_annotation(Annotation {
            functional: d.functional,
            descriptions,
            instructions,
        })
        .map_err(|e| AnnotateError::BadFacts {
            grasp: facts.grasp_key.clone(),
            reason: format!(
                "offline wording failed validation ({e}); check the part and object names"
            ),
        })?;
        Ok(AnnotationRecord {
            annotator: OFFLINE_ANNOTATOR_ID.to_string(),
            annotation,
            instruction_parts: vec![target; ITEMS_PER_LIST],
            grasp_type: Some(t.to_string()),
            attempts: 1,
        })
    }
}

/// The part with the most contact mass (for records whose annotator does not name one).
pub fn dominant_part(facts: &GraspFacts) -> Option<String> {
    let mut mass: BTreeMap<&str, usize> = BTreeMap::new();
    for c in &facts.contacts {
        *mass.entry(c.part.as_str()).or_default() += c.contacting;
    }
    mass.into_iter()
        .filter(|(_, m)| *m > 0)
        .max_by(|a, b| a.1.cmp(&b.1).then(b.0.cmp(a.0)))
        .map(|(p, _)| p.to_string())
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::facts::{LinkContactFact, PartFact};

    pub(crate) fn knife_facts(key: &str, contacts: &[(&str, &str, usize)]) -> GraspFacts {
        GraspFacts {
            grasp_key: key.into(),
            object_name: "knife".into(),
            functional_category: true,
            parts: vec![
                PartFact {
                    name: "handle".into(),
                    role: PartRoleFact::Use,
                    affords: vec![
                        "cut vegetables".into(),
                        "slice bread".into(),
                        "hold the knife".into(),
                    ],
                },
                PartFact {
                    name: "blade".into(),
                    role: PartRoleFact::Avoid,
                    affords: vec!["cut".into()],
                },
            ],
            contacts: contacts
                .iter()
                .map(|(l, p, c)| LinkContactFact {
                    link: l.to_string(),
                    part: p.to_string(),
                    contacting: *c,
                    total: 20,
                })
                .collect(),
            contact_text: String::new(),
        }
    }

    /// Digits a sentence says touch ("palm off/clear/free" says the palm does not).
    fn mentioned_digits(s: &str) -> BTreeSet<&'static str> {
        let s = s
            .replace("palm off", "")
            .replace("palm clear", "")
            .replace("palm and thumb free", "");
        ["thumb", "index", "middle", "ring", "little", "palm"]
            .into_iter()
            .filter(|w| s.contains(w))
            .collect()
    }

    #[test]
    fn power_grasp_on_the_handle_is_functional_and_names_handle_tasks() {
        let f = knife_facts(
            "knife/000#1",
            &[
                ("robot0:palm", "handle", 12),
                ("robot0:ffmiddle", "handle", 6),
                ("robot0:mfdistal", "handle", 5),
                ("robot0:rfdistal", "handle", 4),
                ("robot0:thdistal", "handle", 7),
            ],
        );
        let r = OfflineAnnotator::default().annotate(&f).unwrap();
        assert!(r.annotation.functional);
        assert_eq!(r.grasp_type.as_deref(), Some("power"));
        assert_eq!(r.instruction_parts, vec!["handle"; 5]);
        assert_eq!(r.annotator, OFFLINE_ANNOTATOR_ID);
        for d in &r.annotation.descriptions {
            assert!(d.contains("power") && d.contains("handle"), "{d}");
            assert!(
                !d.contains("blade") && !d.contains("little"),
                "mentions what does not touch: {d}"
            );
        }
        for i in &r.annotation.instructions {
            assert!(
                i.contains("cut vegetables")
                    || i.contains("slice bread")
                    || i.contains("Cut vegetables")
                    || i.contains("Slice bread"),
                "{i}"
            );
        }
        let distinct: BTreeSet<&String> = r
            .annotation
            .descriptions
            .iter()
            .chain(&r.annotation.instructions)
            .collect();
        assert_eq!(distinct.len(), 10);
        // Same seed, same text; another seed, other wording.
        assert_eq!(OfflineAnnotator::default().annotate(&f).unwrap(), r);
        let other = OfflineAnnotator {
            seed: 7,
            ..Default::default()
        }
        .annotate(&f)
        .unwrap();
        assert_ne!(other.annotation.descriptions, r.annotation.descriptions);
    }

    #[test]
    fn touching_the_blade_makes_it_a_transport_grasp_and_types_follow_the_links() {
        let f = knife_facts(
            "knife/000#2",
            &[
                ("robot0:thdistal", "blade", 5),
                ("robot0:ffdistal", "blade", 6),
                ("robot0:ffdistal", "handle", 1),
            ],
        );
        let r = OfflineAnnotator::default().annotate(&f).unwrap();
        assert!(!r.annotation.functional, "avoid part touched");
        assert_eq!(r.grasp_type.as_deref(), Some("pinch"));
        assert_eq!(r.instruction_parts[0], "blade");
        for d in &r.annotation.descriptions {
            let m = mentioned_digits(d);
            assert!(m.is_subset(&["thumb", "index"].into()), "{d}: {m:?}");
            assert!(d.contains("pinch") && d.contains("blade"), "{d}");
        }
        for i in &r.annotation.instructions {
            assert!(
                !i.contains("cut") && !i.contains("slice"),
                "transport only: {i}"
            );
        }
        let lateral = knife_facts(
            "k#3",
            &[
                ("robot0:thdistal", "handle", 5),
                ("robot0:ffmiddle", "handle", 6),
            ],
        );
        assert_eq!(
            OfflineAnnotator::default().grasp_type(&lateral).unwrap(),
            GraspType::Lateral
        );
        let precision = knife_facts(
            "k#4",
            &[
                ("robot0:thdistal", "handle", 5),
                ("robot0:ffdistal", "handle", 6),
                ("robot0:mfdistal", "handle", 2),
            ],
        );
        let r = OfflineAnnotator::default().annotate(&precision).unwrap();
        assert_eq!(r.grasp_type.as_deref(), Some("precision"));
        assert!(r.annotation.functional);
        let hook = knife_facts(
            "k#5",
            &[
                ("robot0:ffmiddle", "handle", 5),
                ("robot0:mfmiddle", "handle", 6),
            ],
        );
        let r = OfflineAnnotator::default().annotate(&hook).unwrap();
        assert_eq!(r.grasp_type.as_deref(), Some("hook"));
        assert!(!r.annotation.functional, "no opposition on the use part");
        let mut nonfunctional_category = knife_facts(
            "k#6",
            &[
                ("robot0:palm", "handle", 9),
                ("robot0:thdistal", "handle", 3),
                ("robot0:ffdistal", "handle", 3),
            ],
        );
        nonfunctional_category.functional_category = false;
        assert!(
            !OfflineAnnotator::default()
                .annotate(&nonfunctional_category)
                .unwrap()
                .annotation
                .functional
        );
    }

    #[test]
    fn no_contact_or_an_unknown_part_is_refused() {
        let e = OfflineAnnotator::default()
            .annotate(&knife_facts("k#7", &[]))
            .unwrap_err();
        assert!(
            e.to_string().contains("k#7") && e.to_string().contains("no hand link touches"),
            "{e}"
        );
        let e = OfflineAnnotator::default()
            .annotate(&knife_facts("k#8", &[("robot0:thdistal", "lid", 3)]))
            .unwrap_err();
        assert!(e.to_string().contains("`lid`"), "{e}");
    }
}
