//! Test samples: (test instance, instruction, target) triples.
//!
//! Default instructions come from the category tables of `odg-objects`: a functional category
//! gets one instruction per `use` part (that part's first afforded task, target = the part); a
//! non-functional category gets "pick up the <category>" with no target part (any contact is
//! aligned as long as it avoids `avoid` parts). External instructions come from a JSONL file.

use std::path::Path;

use odg_objects::category::{Exposure, Functionality};
use odg_objects::part::PartRole;
use odg_objects::pool::ObjectPool;
use odg_objects::split::Split;
use serde::{Deserialize, Serialize};

use crate::error::{EvalError, Result};

/// Which test categories to evaluate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SplitSel {
    FuncSeen,
    FuncUnseen,
    NonfuncSeen,
    NonfuncUnseen,
    /// Every test instance of the four splits.
    All,
    /// The real-robot reserve instances ([`Split::Reserve`]) instead of the test instances:
    /// reported in the groups of their categories.
    Reserve,
}

impl SplitSel {
    /// Parses `func-seen`, `func-unseen`, `nonfunc-seen`, `nonfunc-unseen`, `all`, `reserve`.
    pub fn try_parse(s: &str) -> Result<Self> {
        Ok(match s {
            "func-seen" => SplitSel::FuncSeen,
            "func-unseen" => SplitSel::FuncUnseen,
            "nonfunc-seen" => SplitSel::NonfuncSeen,
            "nonfunc-unseen" => SplitSel::NonfuncUnseen,
            "all" => SplitSel::All,
            "reserve" => SplitSel::Reserve,
            _ => return Err(EvalError::UnknownSplit(s.into())),
        })
    }

    /// Whether a category of this group is selected.
    pub fn contains(self, group: Group) -> bool {
        match self {
            SplitSel::All | SplitSel::Reserve => true,
            SplitSel::FuncSeen => {
                group
                    == Group {
                        functional: true,
                        seen: true,
                    }
            }
            SplitSel::FuncUnseen => {
                group
                    == Group {
                        functional: true,
                        seen: false,
                    }
            }
            SplitSel::NonfuncSeen => {
                group
                    == Group {
                        functional: false,
                        seen: true,
                    }
            }
            SplitSel::NonfuncUnseen => {
                group
                    == Group {
                        functional: false,
                        seen: false,
                    }
            }
        }
    }
}

/// A column group of the paper's main table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Group {
    /// Functional category (task-oriented grasp required).
    pub functional: bool,
    /// Seen in training (its non-test instances).
    pub seen: bool,
}

impl Group {
    /// `func-seen`, `nonfunc-unseen`, ...
    pub fn name(self) -> &'static str {
        match (self.functional, self.seen) {
            (true, true) => "func-seen",
            (true, false) => "func-unseen",
            (false, true) => "nonfunc-seen",
            (false, false) => "nonfunc-unseen",
        }
    }
    /// The four groups in table order.
    pub const ALL: [Group; 4] = [
        Group {
            functional: true,
            seen: true,
        },
        Group {
            functional: true,
            seen: false,
        },
        Group {
            functional: false,
            seen: true,
        },
        Group {
            functional: false,
            seen: false,
        },
    ];
}

/// Which contacts count as aligned for a sample.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Target {
    /// These parts (by name) are the target: at least 70% of contacts on them.
    Parts(Vec<String>),
    /// No target part (non-functional): aligned when the grasp touches the object and no
    /// `avoid` part.
    Any,
}

/// One test sample.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Unique key `<object id>|<instruction>` (resume matches on it).
    pub key: String,
    pub category: String,
    pub object_id: String,
    pub instruction: String,
    pub target: Target,
    /// Parts the hand must not touch (the category's `avoid` parts).
    pub avoid_parts: Vec<String>,
    pub group: Group,
}

/// One line of an instructions file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct InstructionLine {
    category: String,
    instruction: String,
    #[serde(default)]
    target_part: Option<String>,
    #[serde(default)]
    target_role: Option<String>,
}

/// An instruction for every test instance of `category`.
#[derive(Clone, Debug, PartialEq)]
pub struct CategoryInstruction {
    pub category: String,
    pub instruction: String,
    pub target: Target,
}

fn group_of(f: Functionality, e: Exposure) -> Group {
    Group {
        functional: f == Functionality::Functional,
        seen: e == Exposure::Seen,
    }
}

/// The default instructions of every category of `pool` (see the module docs).
pub fn default_instructions(pool: &ObjectPool) -> Vec<CategoryInstruction> {
    let mut out = Vec::new();
    for c in pool.categories() {
        if c.functionality == Functionality::Functional {
            for p in c.parts.iter().filter(|p| p.role == PartRole::Use) {
                if let Some(task) = p.affords.first() {
                    out.push(CategoryInstruction {
                        category: c.name.clone(),
                        instruction: task.clone(),
                        target: Target::Parts(vec![p.name.clone()]),
                    });
                }
            }
        } else {
            out.push(CategoryInstruction {
                category: c.name.clone(),
                instruction: format!("pick up the {}", c.name.replace('_', " ")),
                target: Target::Any,
            });
        }
    }
    out
}

/// Reads an instructions JSONL file: one object a line, `{"category", "instruction",
/// "target_part"}` or `{"category", "instruction", "target_role": "use"}`; blank lines are
/// skipped. Every error names the line.
pub fn read_instructions(path: &Path, pool: &ObjectPool) -> Result<Vec<CategoryInstruction>> {
    let text = std::fs::read_to_string(path).map_err(|source| EvalError::Io {
        path: path.into(),
        source,
    })?;
    let bad = |line: usize, reason: String| EvalError::BadInstructionLine {
        path: path.into(),
        line,
        reason,
    };
    let mut out = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        if raw.trim().is_empty() {
            continue;
        }
        let l: InstructionLine = serde_json::from_str(raw).map_err(|e| bad(line, e.to_string()))?;
        let cat = pool
            .category(&l.category)
            .map_err(|e| bad(line, format!("category {:?}: {e}", l.category)))?;
        if l.instruction.trim().is_empty() {
            return Err(bad(line, "\"instruction\" is empty".into()));
        }
        let target = match (&l.target_part, &l.target_role) {
            (Some(_), Some(_)) => {
                return Err(bad(
                    line,
                    "give either \"target_part\" or \"target_role\", not both".into(),
                ));
            }
            (None, None) => {
                return Err(bad(
                    line,
                    "missing \"target_part\" (a part name) or \"target_role\": \"use\"".into(),
                ));
            }
            (Some(p), None) => {
                if !cat.parts.iter().any(|q| &q.name == p) {
                    let names: Vec<&str> = cat.parts.iter().map(|q| q.name.as_str()).collect();
                    return Err(bad(
                        line,
                        format!(
                            "target_part {p:?} is not a part of {}: expected one of {names:?}",
                            cat.name
                        ),
                    ));
                }
                Target::Parts(vec![p.clone()])
            }
            (None, Some(r)) if r == "use" => {
                let uses: Vec<String> = cat
                    .parts
                    .iter()
                    .filter(|q| q.role == PartRole::Use)
                    .map(|q| q.name.clone())
                    .collect();
                if uses.is_empty() {
                    Target::Any
                } else {
                    Target::Parts(uses)
                }
            }
            (None, Some(r)) => {
                return Err(bad(line, format!("target_role {r:?}: expected \"use\"")));
            }
        };
        out.push(CategoryInstruction {
            category: cat.name.clone(),
            instruction: l.instruction.clone(),
            target,
        });
    }
    if out.is_empty() {
        return Err(bad(0, "no instructions in the file".into()));
    }
    Ok(out)
}

/// The samples: every test instance (with [`SplitSel::Reserve`]: every reserve instance) of
/// every selected category × that category's instructions, in pool order (categories, then instances, then instructions).
pub fn build_samples(
    pool: &ObjectPool,
    split: SplitSel,
    instructions: &[CategoryInstruction],
) -> Vec<Sample> {
    let mut out = Vec::new();
    for c in pool.categories() {
        let group = group_of(c.functionality, c.exposure);
        if !split.contains(group) {
            continue;
        }
        let avoid_parts: Vec<String> = c
            .parts
            .iter()
            .filter(|p| p.role == PartRole::Avoid)
            .map(|p| p.name.clone())
            .collect();
        let wanted = if split == SplitSel::Reserve {
            Split::Reserve
        } else {
            Split::Test
        };
        for inst in c.instances.iter().filter(|i| i.split == wanted) {
            for ins in instructions.iter().filter(|i| i.category == c.name) {
                out.push(Sample {
                    key: format!("{}|{}", inst.id, ins.instruction),
                    category: c.name.clone(),
                    object_id: inst.id.clone(),
                    instruction: ins.instruction.clone(),
                    target: ins.target.clone(),
                    avoid_parts: avoid_parts.clone(),
                    group,
                });
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_test_category_has_three_instances_and_a_default_instruction() {
        let pool = ObjectPool::builtin();
        let ins = default_instructions(&pool);
        let samples = build_samples(&pool, SplitSel::All, &ins);
        for c in pool.categories() {
            let n_inst: std::collections::BTreeSet<&str> = samples
                .iter()
                .filter(|s| s.category == c.name)
                .map(|s| s.object_id.as_str())
                .collect();
            let expected = match c.benchmark_role {
                odg_objects::BenchmarkRole::Test { .. } => 3,
                _ => 0,
            };
            assert_eq!(
                n_inst.len(),
                expected,
                "category {} should contribute {expected} test instances",
                c.name
            );
        }
        let func_seen = build_samples(&pool, SplitSel::FuncSeen, &ins);
        assert!(!func_seen.is_empty());
        assert!(func_seen.iter().all(|s| s.group.functional && s.group.seen));
        let knife = func_seen
            .iter()
            .find(|s| s.category == "knife")
            .expect("knife is func-seen");
        assert_eq!(knife.target, Target::Parts(vec!["handle".into()]));
        assert_eq!(knife.avoid_parts, vec!["blade".to_string()]);
    }

    #[test]
    fn instruction_lines_are_checked_and_errors_name_the_line() {
        let pool = ObjectPool::builtin();
        let dir = tempfile::tempdir().expect("tempdir");
        let p = dir.path().join("i.jsonl");
        std::fs::write(&p, "{\"category\":\"knife\",\"instruction\":\"slice an apple\",\"target_role\":\"use\"}\n\n{\"category\":\"mug\",\"instruction\":\"sip tea\",\"target_part\":\"handle\"}\n").expect("write");
        let ins = read_instructions(&p, &pool).expect("valid file");
        assert_eq!(ins.len(), 2);
        assert_eq!(ins[0].target, Target::Parts(vec!["handle".into()]));
        for (text, needle) in [
            (
                "{\"category\":\"knife\",\"instruction\":\"x\",\"target_part\":\"wheel\"}",
                "target_part \"wheel\"",
            ),
            (
                "{\"category\":\"nosuch\",\"instruction\":\"x\",\"target_role\":\"use\"}",
                "nosuch",
            ),
            ("{\"category\":\"knife\",\"instruction\":\"x\"}", "missing"),
            (
                "{\"category\":\"knife\",\"instruction\":\"x\",\"target_role\":\"avoid\"}",
                "expected \"use\"",
            ),
            (
                "{\"category\":\"knife\",\"instruction\":\"x\",\"target_role\":\"use\",\"extra\":1}",
                "unknown field",
            ),
        ] {
            std::fs::write(&p, format!("\n{text}\n")).expect("write");
            let e = read_instructions(&p, &pool).expect_err(text).to_string();
            assert!(e.contains("line 2") && e.contains(needle), "{e}");
        }
    }
}
