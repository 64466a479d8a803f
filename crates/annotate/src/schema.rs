//! The annotation schema and its strict validation.
//!
//! Post-processing (the paper's): strip list markers and surrounding quotes, normalise
//! whitespace; then validate: exactly [`ITEMS_PER_LIST`] distinct items per list (distinct
//! after lower-casing and dropping punctuation), each one sentence of 3–40 words, English
//! (Latin letters only, allowing at most two accented letters, and at least one English
//! function word per item).

use crate::error::AnnotateError;
use serde::{Deserialize, Serialize};

/// Items in each of `descriptions` and `instructions`.
pub const ITEMS_PER_LIST: usize = 5;

/// A validated annotation.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Annotation {
    /// Whether the grasp enables using the object for its intended purpose.
    pub functional: bool,
    /// Five grasp-focused sentences ("how is which part held").
    pub descriptions: Vec<String>,
    /// Five task-focused sentences ("what can be done with this hold").
    pub instructions: Vec<String>,
}

const ENGLISH_FUNCTION_WORDS: &[&str] = &[
    "the", "a", "an", "and", "or", "of", "to", "with", "on", "in", "into", "onto", "at", "by",
    "for", "from", "its", "it", "this", "that", "is", "are", "while", "around", "over", "under",
    "between", "against", "across", "up", "out", "off", "as", "using", "use", "without", "through",
    "toward", "towards", "then", "so", "you", "your", "one", "two", "all", "both", "each", "other",
    "no", "not", "only",
];

/// Parses a model's answer (JSON, optionally inside a Markdown code fence or surrounded by
/// text) and validates it.
pub fn parse_annotation(answer: &str) -> Result<Annotation, AnnotateError> {
    let start = answer.find('{');
    let end = answer.rfind('}');
    let body = match (start, end) {
        (Some(s), Some(e)) if e > s => &answer[s..=e],
        _ => {
            return Err(AnnotateError::NotJson(format!(
                "no JSON object in {:?}",
                clip(answer)
            )));
        }
    };
    let value: serde_json::Value = serde_json::from_str(body)
        .map_err(|e| AnnotateError::NotJson(format!("{e} in {:?}", clip(body))))?;
    let obj = value
        .as_object()
        .ok_or_else(|| AnnotateError::Schema("the answer is not a JSON object".into()))?;
    for k in obj.keys() {
        if !["functional", "descriptions", "instructions"].contains(&k.as_str()) {
            return Err(AnnotateError::Schema(format!(
                "unexpected field `{k}` (expected functional, descriptions, instructions)"
            )));
        }
    }
    let functional = match obj.get("functional") {
        Some(serde_json::Value::Bool(b)) => *b,
        Some(other) => {
            return Err(AnnotateError::Schema(format!(
                "`functional` is {other}, expected true or false"
            )));
        }
        None => return Err(AnnotateError::Schema("missing field `functional`".into())),
    };
    let list = |field: &'static str| -> Result<Vec<String>, AnnotateError> {
        let v = obj
            .get(field)
            .ok_or_else(|| AnnotateError::Schema(format!("missing field `{field}`")))?;
        let arr = v
            .as_array()
            .ok_or_else(|| AnnotateError::Schema(format!("`{field}` is not a list of strings")))?;
        arr.iter()
            .enumerate()
            .map(|(i, x)| {
                x.as_str().map(str::to_string).ok_or_else(|| {
                    AnnotateError::Schema(format!("`{field}[{i}]` is {x}, expected a string"))
                })
            })
            .collect()
    };
    validate_annotation(Annotation {
        functional,
        descriptions: list("descriptions")?,
        instructions: list("instructions")?,
    })
}

/// Cleans and validates an annotation (see the module docs); returns the cleaned form.
pub fn validate_annotation(a: Annotation) -> Result<Annotation, AnnotateError> {
    Ok(Annotation {
        functional: a.functional,
        descriptions: validate_list("descriptions", &a.descriptions)?,
        instructions: validate_list("instructions", &a.instructions)?,
    })
}

fn clip(s: &str) -> String {
    let c: String = s.chars().take(120).collect();
    if c.len() < s.len() {
        format!("{c}…")
    } else {
        c
    }
}

/// Strips list markers (`-`, `*`, `•`, `1.`, `2)`) and surrounding quotes, collapses
/// whitespace.
pub fn clean_item(s: &str) -> String {
    let mut t = s.split_whitespace().collect::<Vec<_>>().join(" ");
    loop {
        let before = t.clone();
        for m in ["- ", "* ", "• ", "– "] {
            if let Some(r) = t.strip_prefix(m) {
                t = r.trim().to_string();
            }
        }
        let digits = t.chars().take_while(|c| c.is_ascii_digit()).count();
        if digits > 0 && digits < 3 {
            let rest = &t[digits..];
            if let Some(r) = rest.strip_prefix(". ").or_else(|| rest.strip_prefix(") ")) {
                t = r.trim().to_string();
            }
        }
        for (a, b) in [('"', '"'), ('\'', '\''), ('“', '”'), ('‘', '’'), ('`', '`')] {
            if t.len() >= 2 && t.starts_with(a) && t.ends_with(b) {
                t = t[a.len_utf8()..t.len() - b.len_utf8()].trim().to_string();
            }
        }
        if t == before {
            return t;
        }
    }
}

fn normalised_for_distinctness(s: &str) -> String {
    s.chars()
        .filter(|c| c.is_alphanumeric() || c.is_whitespace())
        .collect::<String>()
        .to_lowercase()
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

fn validate_list(field: &'static str, items: &[String]) -> Result<Vec<String>, AnnotateError> {
    if items.len() != ITEMS_PER_LIST {
        return Err(AnnotateError::ItemCount {
            field,
            reason: format!("{} items, expected exactly {ITEMS_PER_LIST}", items.len()),
        });
    }
    let mut out: Vec<String> = Vec::with_capacity(items.len());
    for (index, raw) in items.iter().enumerate() {
        let text = clean_item(raw);
        let bad = |reason: String| AnnotateError::BadItem {
            field,
            index,
            text: text.clone(),
            reason,
        };
        let words = text.split_whitespace().count();
        if words < 3 {
            return Err(bad(format!(
                "{words} words, expected one sentence of at least 3"
            )));
        }
        if words > 40 {
            return Err(bad(format!(
                "{words} words, expected one short sentence (at most 40)"
            )));
        }
        let chars: Vec<char> = text.chars().collect();
        for i in 0..chars.len().saturating_sub(2) {
            if matches!(chars[i], '.' | '!' | '?')
                && chars[i + 1] == ' '
                && chars[i + 2].is_alphabetic()
            {
                return Err(bad("more than one sentence".into()));
            }
        }
        let not_english = |reason: String| AnnotateError::NotEnglish {
            field,
            index,
            text: text.clone(),
            reason,
        };
        let foreign = text
            .chars()
            .filter(|c| c.is_alphabetic() && !c.is_ascii_alphabetic())
            .count();
        let latin_accents = text
            .chars()
            .filter(|c| c.is_alphabetic() && !c.is_ascii() && (*c as u32) < 0x250)
            .count();
        if foreign > latin_accents || foreign > 2 {
            return Err(not_english(format!(
                "{foreign} letters outside the English alphabet"
            )));
        }
        let lower = text.to_lowercase();
        let has_function_word = lower
            .split(|c: char| !c.is_ascii_alphabetic())
            .any(|w| ENGLISH_FUNCTION_WORDS.contains(&w));
        if !has_function_word {
            return Err(not_english(
                "no English function word (the, a, with, of, to, ...)".into(),
            ));
        }
        let key = normalised_for_distinctness(&text);
        if let Some(j) = out
            .iter()
            .position(|o| normalised_for_distinctness(o) == key)
        {
            return Err(AnnotateError::ItemCount {
                field,
                reason: format!(
                    "items {j} and {index} are the same sentence {text:?}; expected {ITEMS_PER_LIST} distinct items"
                ),
            });
        }
        out.push(text);
    }
    Ok(out)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub(crate) fn valid_json(functional: bool) -> String {
        serde_json::json!({
            "functional": functional,
            "descriptions": [
                "A power grasp wraps four fingers around the handle, thumb opposing.",
                "- The palm presses the handle while the fingers curl beneath it.",
                "1. Whole-hand grip on the handle with the thumb across the shaft.",
                "\"The handle sits deep in the palm, all fingers closed around it.\"",
                "Firm cylindrical grasp: fingers and thumb encircle the handle.",
            ],
            "instructions": [
                "Use this grip to slice bread on a cutting board.",
                "Cut vegetables into even pieces for a salad.",
                "Trim the fat off a piece of meat.",
                "Chop herbs finely for the sauce.",
                "Carve the roast at the dinner table.",
            ]
        })
        .to_string()
    }

    #[test]
    fn a_valid_answer_in_a_code_fence_is_cleaned() {
        let a = parse_annotation(&format!("Sure!\n```json\n{}\n```", valid_json(true))).unwrap();
        assert!(a.functional);
        assert_eq!(
            a.descriptions[1],
            "The palm presses the handle while the fingers curl beneath it."
        );
        assert_eq!(
            a.descriptions[2],
            "Whole-hand grip on the handle with the thumb across the shaft."
        );
        assert_eq!(
            a.descriptions[3],
            "The handle sits deep in the palm, all fingers closed around it."
        );
    }

    fn with(edit: impl FnOnce(&mut serde_json::Value)) -> String {
        let mut v: serde_json::Value = serde_json::from_str(&valid_json(false)).unwrap();
        edit(&mut v);
        v.to_string()
    }

    #[test]
    fn wrong_schema_language_count_and_duplicates_are_rejected() {
        assert!(matches!(
            parse_annotation("I cannot help with that."),
            Err(AnnotateError::NotJson(_))
        ));
        assert!(matches!(
            parse_annotation("{\"functional\": tru"),
            Err(AnnotateError::NotJson(_))
        ));
        let e = parse_annotation(&with(|v| v["functional"] = "yes".into())).unwrap_err();
        assert!(e.to_string().contains("`functional`"), "{e}");
        let e = parse_annotation(&with(|v| v["extra"] = 1.into())).unwrap_err();
        assert!(e.to_string().contains("unexpected field `extra`"), "{e}");
        let e = parse_annotation(&with(|v| {
            v.as_object_mut().unwrap().remove("instructions");
        }))
        .unwrap_err();
        assert!(
            e.to_string().contains("missing field `instructions`"),
            "{e}"
        );
        let e = parse_annotation(&with(|v| {
            v["descriptions"].as_array_mut().unwrap().pop();
        }))
        .unwrap_err();
        assert!(e.to_string().contains("4 items, expected exactly 5"), "{e}");
        let e = parse_annotation(&with(|v| {
            v["instructions"][3] = "use this grip to SLICE bread on a cutting board!".into()
        }))
        .unwrap_err();
        assert!(e.to_string().contains("items 0 and 3"), "{e}");
        let e = parse_annotation(&with(|v| {
            v["descriptions"][0] =
                "Une prise de force enveloppe la poignée avec quatre doigts.".into()
        }))
        .unwrap_err();
        assert!(
            matches!(e, AnnotateError::NotEnglish { index: 0, .. }),
            "{e}"
        );
        let e = parse_annotation(&with(|v| {
            v["instructions"][1] = "用这个握法切菜和切面包。".into()
        }))
        .unwrap_err();
        assert!(
            matches!(
                e,
                AnnotateError::NotEnglish { index: 1, .. }
                    | AnnotateError::BadItem { index: 1, .. }
            ),
            "{e}"
        );
        let e = parse_annotation(&with(|v| {
            v["instructions"][2] = "Slice the bread. Then butter it with the knife.".into()
        }))
        .unwrap_err();
        assert!(e.to_string().contains("more than one sentence"), "{e}");
        let e = parse_annotation(&with(|v| v["descriptions"][4] = 7.into())).unwrap_err();
        assert!(e.to_string().contains("`descriptions[4]` is 7"), "{e}");
    }
}
