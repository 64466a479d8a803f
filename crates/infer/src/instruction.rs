//! The instruction's part: which part of the object a free-form instruction asks the hand to
//! hold, and which parts it must keep off, from the category's part table (names, roles and
//! the tasks each part affords, `odg_objects::part`).
//!
//! **How.** The instruction and, for every part of the category, each task it affords plus
//! "the {part} of the {object}" are embedded with the pretrained MiniLM sentence encoder (the
//! same weights as the model's text input); a part's score is its best cosine similarity, and
//! the best-scoring part that is not an avoid part is the target (an avoid part's tasks say
//! what it does, a blade cuts, not where to hold it). A functional category's instruction names a task, so
//! its target is that part; a non-functional category's ("pick up the banana") has no target
//! part: any contact is aligned. The category's `avoid` parts (a knife's blade, a kettle's
//! spout) are always to be kept off.
//!
//! This is the same knowledge the offline annotator used to label the training grasps
//! (`odg-annotate`): a task phrase of a part names that part. Paraphrases are matched by
//! similarity, not by string.
//!
//! **Used for** ranking checked candidates ([`contact_tier`]): a grasp whose contacts are on
//! the target and off the avoid parts comes before one that merely holds.

use burn::prelude::*;
use odg_model::model::encoder::text::InstructionEncoder;
use odg_objects::{CategoryInfo, Functionality, PartInfo, part::PartRole};
use std::collections::BTreeMap;
use std::sync::Mutex;

use crate::InferError;

/// WordPiece tokens kept per phrase (the task phrases are a few words).
const MAX_TOKENS: usize = 32;

/// Share of the contacts that must be on the target parts for a grasp to be aligned (as
/// `odg_eval::measure::ALIGN_MIN_TARGET_SHARE`, the evaluation's rule).
pub const TARGET_SHARE: f64 = 0.7;

/// What an instruction asks of the object's parts.
#[derive(Clone, Debug, PartialEq, Default, serde::Serialize)]
pub struct InstructedParts {
    /// Category the parts belong to.
    pub category: String,
    /// Parts to hold (empty: any part).
    pub target: Vec<String>,
    /// Parts to keep the hand off.
    pub avoid: Vec<String>,
    /// Every part's similarity to the instruction (cosine, −1..1), best first.
    pub scores: Vec<(String, f32)>,
}

/// How well a grasp's contacts follow [`InstructedParts`], best first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
pub enum ContactTier {
    /// Off every avoid part and, with a target, at least [`TARGET_SHARE`] of the contacts on it.
    Aligned,
    /// Off every avoid part, too little on the target.
    OffTarget,
    /// Touches an avoid part.
    OnAvoid,
    /// Touches nothing (or only unlabelled surface).
    NoContact,
}

/// The tier of a grasp with `contacts` (part name, contact amount: shares or counts) under
/// `parts`. Contacts on parts of another category count as neither target nor avoid.
pub fn contact_tier<'a>(
    contacts: impl IntoIterator<Item = (&'a str, f64)>,
    parts: &InstructedParts,
) -> ContactTier {
    let mut total = 0.0;
    let mut on_target = 0.0;
    let mut on_avoid = 0.0;
    for (part, amount) in contacts {
        if !(amount > 0.0) {
            continue;
        }
        total += amount;
        if parts.target.iter().any(|t| t == part) {
            on_target += amount;
        }
        if parts.avoid.iter().any(|a| a == part) {
            on_avoid += amount;
        }
    }
    if total <= 0.0 {
        ContactTier::NoContact
    } else if on_avoid > 0.0 {
        ContactTier::OnAvoid
    } else if parts.target.is_empty() || on_target >= TARGET_SHARE * total {
        ContactTier::Aligned
    } else {
        ContactTier::OffTarget
    }
}

/// A category's part table, borrowed.
struct PartTable<'a> {
    name: String,
    functionality: Functionality,
    parts: &'a [PartInfo],
}

/// Resolves instructions to parts; part phrases are embedded once per part table.
pub struct PartResolver {
    encoder: InstructionEncoder,
    device: Device,
    /// Per category: (part index, phrase embedding) for every phrase.
    phrases: Mutex<BTreeMap<String, Vec<(usize, Vec<f32>)>>>,
}

impl std::fmt::Debug for PartResolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PartResolver").finish_non_exhaustive()
    }
}

fn dot(a: &[f32], b: &[f32]) -> f32 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl PartResolver {
    /// Loads MiniLM from `odg_core::paths::minilm_dir()` (installed by `scripts/setup`).
    pub fn load() -> Result<PartResolver, InferError> {
        let device = Device::flex();
        let encoder =
            InstructionEncoder::load(&odg_core::paths::minilm_dir(), MAX_TOKENS, &device)?;
        Ok(PartResolver {
            encoder,
            device,
            phrases: Mutex::new(BTreeMap::new()),
        })
    }

    /// The parts `instruction` asks for on an object of `category`.
    pub fn resolve(
        &self,
        instruction: &str,
        category: &CategoryInfo,
    ) -> Result<InstructedParts, InferError> {
        self.resolve_parts(
            instruction,
            &category.name,
            category.functionality,
            &category.parts,
        )
    }

    /// As [`PartResolver::resolve`], for parts given by their table (an imported object's
    /// sidecar, `odg_objects::export::PartsRecord`).
    pub fn resolve_parts(
        &self,
        instruction: &str,
        category_name: &str,
        functionality: Functionality,
        parts: &[PartInfo],
    ) -> Result<InstructedParts, InferError> {
        let category = PartTable {
            name: category_name.to_string(),
            functionality,
            parts,
        };
        let avoid_all: Vec<String> = category
            .parts
            .iter()
            .filter(|p| p.role == PartRole::Avoid)
            .map(|p| p.name.clone())
            .collect();
        if category.parts.is_empty() {
            return Ok(InstructedParts {
                category: category.name.clone(),
                ..Default::default()
            });
        }
        let instruction_embedding = self
            .encoder
            .sentence_embeddings(&[instruction], &self.device)?
            .pop()
            .unwrap_or_default();
        let mut best = vec![f32::NEG_INFINITY; category.parts.len()];
        {
            let mut cache = self
                .phrases
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            let key = format!(
                "{}|{}",
                category.name,
                category
                    .parts
                    .iter()
                    .map(|p| format!("{}:{}", p.name, p.affords.join(";")))
                    .collect::<Vec<_>>()
                    .join("|")
            );
            if !cache.contains_key(&key) {
                let object = category.name.replace('_', " ");
                let mut texts: Vec<(usize, String)> = Vec::new();
                for (i, p) in category.parts.iter().enumerate() {
                    texts.push((
                        i,
                        format!("the {} of the {object}", p.name.replace('_', " ")),
                    ));
                    for task in &p.affords {
                        texts.push((i, task.clone()));
                    }
                }
                let refs: Vec<&str> = texts.iter().map(|(_, t)| t.as_str()).collect();
                let embedded = self.encoder.sentence_embeddings(&refs, &self.device)?;
                cache.insert(
                    key.clone(),
                    texts.into_iter().map(|(i, _)| i).zip(embedded).collect(),
                );
            }
            for (i, e) in cache.get(&key).into_iter().flatten() {
                best[*i] = best[*i].max(dot(&instruction_embedding, e));
            }
        }
        let mut scores: Vec<(usize, f32)> = best.into_iter().enumerate().collect();
        // Best first; a tie goes to the part gripped for use, then to the table's order.
        let rank = |r: PartRole| match r {
            PartRole::Use => 0,
            PartRole::Neutral => 1,
            PartRole::Avoid => 2,
        };
        scores.sort_by(|a, b| {
            b.1.total_cmp(&a.1)
                .then(rank(category.parts[a.0].role).cmp(&rank(category.parts[b.0].role)))
                .then(a.0.cmp(&b.0))
        });
        // An avoid part's tasks say what the part does (a blade cuts), not where to hold it.
        let target: Vec<String> = match category.functionality {
            Functionality::Functional => scores
                .iter()
                .find(|(i, _)| category.parts[*i].role != PartRole::Avoid)
                .map(|(i, _)| category.parts[*i].name.clone())
                .into_iter()
                .collect(),
            Functionality::NonFunctional => Vec::new(),
        };
        Ok(InstructedParts {
            category: category.name.clone(),
            avoid: avoid_all,
            target,
            scores: scores
                .into_iter()
                .map(|(i, s)| (category.parts[i].name.clone(), s))
                .collect(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use odg_objects::ObjectPool;

    fn parts(target: &[&str], avoid: &[&str]) -> InstructedParts {
        InstructedParts {
            category: "knife".into(),
            target: target.iter().map(|s| s.to_string()).collect(),
            avoid: avoid.iter().map(|s| s.to_string()).collect(),
            scores: Vec::new(),
        }
    }

    #[test]
    fn tiers_follow_the_target_share_and_the_avoid_parts() {
        let p = parts(&["handle"], &["blade"]);
        assert_eq!(
            contact_tier([("handle", 0.8), ("bolster", 0.2)], &p),
            ContactTier::Aligned
        );
        assert_eq!(
            contact_tier([("handle", 0.6), ("bolster", 0.4)], &p),
            ContactTier::OffTarget
        );
        assert_eq!(
            contact_tier([("handle", 0.9), ("blade", 0.1)], &p),
            ContactTier::OnAvoid
        );
        assert_eq!(contact_tier([("handle", 0.0)], &p), ContactTier::NoContact);
        let any = parts(&[], &["blade"]);
        assert_eq!(contact_tier([("bolster", 1.0)], &any), ContactTier::Aligned);
        assert!(ContactTier::Aligned < ContactTier::OffTarget);
        assert!(ContactTier::OnAvoid < ContactTier::NoContact);
    }

    #[test]
    fn a_task_phrase_and_its_paraphrase_pick_the_part_that_affords_it() {
        let pool = ObjectPool::builtin();
        let resolver = PartResolver::load().unwrap();
        for c in pool.categories() {
            if c.functionality != Functionality::Functional {
                continue;
            }
            // Every Use part's first task names that part (the evaluation's default instructions).
            for p in c.parts.iter().filter(|p| p.role == PartRole::Use) {
                let Some(task) = p.affords.first() else {
                    continue;
                };
                let r = resolver.resolve(task, c).unwrap();
                let best = r.scores[0].1;
                let of_part = r.scores.iter().find(|(n, _)| n == &p.name).unwrap().1;
                assert!(
                    (best - of_part).abs() < 1e-5,
                    "{}: {task:?} -> {:?}",
                    c.name,
                    r.scores
                );
                assert!(!r.avoid.contains(&r.target[0]));
            }
        }
        let knife = pool.category("knife").unwrap();
        for instruction in [
            "hold it by the handle",
            "cut the bread",
            "use the knife to cut",
        ] {
            let r = resolver.resolve(instruction, knife).unwrap();
            assert_eq!(
                r.target,
                vec!["handle".to_string()],
                "{instruction}: {:?}",
                r.scores
            );
            assert_eq!(r.avoid, vec!["blade".to_string()]);
        }
        let banana = pool.category("banana").unwrap();
        let r = resolver.resolve("pick up the banana", banana).unwrap();
        assert!(r.target.is_empty(), "non-functional: any part");
    }
}
