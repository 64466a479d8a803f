//! The byte-level BPE tokenizer of Qwen2 / Qwen2.5 / Qwen3 / Qwen3-VL, read from a Hugging
//! Face `tokenizer.json`.
//!
//! Follows the file's pipeline, as Hugging Face `tokenizers` runs it:
//! 1. added tokens (`<|im_start|>`, `<|image_pad|>`, …) are cut out of the raw text first,
//!    longest match first, and map to their ids directly;
//! 2. the rest is NFC-normalised (`normalizer.type = "NFC"`, or no normaliser);
//! 3. split by Qwen2's pre-tokenizer pattern
//!    `(?i:'s|'t|'re|'ve|'m|'ll|'d)|[^\r\n\p{L}\p{N}]?\p{L}+|\p{N}| ?[^\s\p{L}\p{N}]+[\r\n]*|\s*[\r\n]+|\s+(?!\S)|\s+`
//!    (a hand-written scanner, [`pre_tokenize`], takes the alternatives in the regex's
//!    leftmost-first order; `\p{L}` is [`char::is_alphabetic`], `\p{N}` [`char::is_numeric`],
//!    `\s` [`char::is_whitespace`]: std has no general-category table, and `is_alphabetic`
//!    also admits a few combining vowel signs that `\p{L}` does not);
//! 4. each piece's UTF-8 bytes become GPT-2's printable byte characters (`ByteLevel`), and
//!    BPE merges the adjacent pair of lowest merge rank until none applies; a symbol missing
//!    from the vocabulary is dropped, as `tokenizers` does without an unk token.
//!
//! No BOS/EOS is added (Qwen's post-processor is `ByteLevel`, which adds nothing). The parity
//! test runs the committed fixture tokenizer (`tests/fixtures/qwen3_vl_tiny_odg`, made by
//! `scripts/qwen3_tokenizer_fixture.py`) against the ids of Hugging Face `tokenizers`.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use serde_json::Value;
use unicode_normalization::UnicodeNormalization;

use crate::error::{ModelError, Result};

/// Qwen2's pre-tokenizer regex, as its `tokenizer.json` spells it.
pub const QWEN2_PRETOKENIZER_PATTERN: &str = r"(?i:'s|'t|'re|'ve|'m|'ll|'d)|[^\r\n\p{L}\p{N}]?\p{L}+|\p{N}| ?[^\s\p{L}\p{N}]+[\r\n]*|\s*[\r\n]+|\s+(?!\S)|\s+";

/// A byte-level BPE tokenizer with Qwen2's pre-tokenizer.
#[derive(Debug, Clone)]
pub struct BpeTokenizer {
    vocab: HashMap<String, u32>,
    /// Merge rank of each pair (lower merges first).
    merges: HashMap<(String, String), usize>,
    /// Added tokens, longest content first (the order they are tried in).
    added: Vec<(String, u32)>,
    byte_chars: [char; 256],
    nfc: bool,
}

impl BpeTokenizer {
    /// Reads a Hugging Face `tokenizer.json`. Errors name the file and the missing or
    /// unsupported field (another model type, pre-tokenizer, normaliser, byte fallback).
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| ModelError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let json: Value = serde_json::from_str(&text).map_err(|source| ModelError::Json {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_json(&json, path)
    }

    /// Builds it from a parsed `tokenizer.json` (`path` names it in errors).
    pub fn from_json(json: &Value, path: &Path) -> Result<Self> {
        let bad = |reason: String| ModelError::Tokenizer {
            path: PathBuf::from(path),
            reason,
        };
        let model = &json["model"];
        if model["type"] != "BPE" {
            return Err(bad(format!(
                "model.type is {}, expected \"BPE\" (a Qwen2/Qwen3 tokenizer.json)",
                model["type"]
            )));
        }
        for (field, ok) in [
            (
                "byte_fallback",
                !model["byte_fallback"].as_bool().unwrap_or(false),
            ),
            (
                "continuing_subword_prefix",
                model["continuing_subword_prefix"].is_null(),
            ),
            ("end_of_word_suffix", model["end_of_word_suffix"].is_null()),
            ("dropout", model["dropout"].is_null()),
        ] {
            if !ok {
                return Err(bad(format!(
                    "model.{field} = {}: not supported (Qwen's byte-level BPE leaves it unset)",
                    model[field]
                )));
            }
        }
        let nfc = match &json["normalizer"] {
            Value::Null => false,
            n if n["type"] == "NFC" => true,
            other => {
                return Err(bad(format!(
                    "normalizer {other}: only \"NFC\" or none is supported"
                )));
            }
        };
        check_pre_tokenizer(&json["pre_tokenizer"]).map_err(bad)?;

        let vocab_json = model["vocab"]
            .as_object()
            .ok_or_else(|| bad("model.vocab must be an object of token → id".into()))?;
        let mut vocab = HashMap::with_capacity(vocab_json.len());
        for (token, id) in vocab_json {
            let id = id
                .as_u64()
                .ok_or_else(|| bad(format!("model.vocab[{token:?}] is not an integer id")))?;
            vocab.insert(token.clone(), id as u32);
        }
        let merges_json = model["merges"]
            .as_array()
            .ok_or_else(|| bad("model.merges must be a list".into()))?;
        let mut merges = HashMap::with_capacity(merges_json.len());
        for (rank, m) in merges_json.iter().enumerate() {
            // Two spellings: "a b" (older files, Qwen's own) and ["a", "b"] (tokenizers >= 0.20).
            let pair = match m {
                Value::String(s) => s
                    .split_once(' ')
                    .map(|(a, b)| (a.to_string(), b.to_string())),
                Value::Array(a) if a.len() == 2 => a[0]
                    .as_str()
                    .zip(a[1].as_str())
                    .map(|(a, b)| (a.to_string(), b.to_string())),
                _ => None,
            }
            .ok_or_else(|| {
                bad(format!(
                    "model.merges[{rank}] = {m}: expected \"left right\" or [left, right]"
                ))
            })?;
            merges.entry(pair).or_insert(rank);
        }
        let mut added = Vec::new();
        if let Some(tokens) = json["added_tokens"].as_array() {
            for (i, t) in tokens.iter().enumerate() {
                let content = t["content"].as_str();
                let id = t["id"].as_u64();
                let (Some(content), Some(id)) = (content, id) else {
                    return Err(bad(format!(
                        "added_tokens[{i}] needs a string content and an integer id"
                    )));
                };
                if t["lstrip"].as_bool().unwrap_or(false) || t["rstrip"].as_bool().unwrap_or(false)
                {
                    return Err(bad(format!(
                        "added_tokens[{i}] ({content:?}): lstrip/rstrip are not supported"
                    )));
                }
                if !content.is_empty() {
                    added.push((content.to_string(), id as u32));
                }
            }
        }
        added.sort_by(|a, b| b.0.len().cmp(&a.0.len()).then(a.1.cmp(&b.1)));
        Ok(Self {
            vocab,
            merges,
            added,
            byte_chars: byte_level_chars(),
            nfc,
        })
    }

    /// Id of a token (a vocabulary entry or an added token), if it has one.
    pub fn token_id(&self, token: &str) -> Option<u32> {
        self.added
            .iter()
            .find(|(t, _)| t == token)
            .map(|(_, id)| *id)
            .or_else(|| self.vocab.get(token).copied())
    }

    /// Largest id plus one (added tokens included).
    pub fn vocab_size(&self) -> usize {
        let model = self.vocab.values().max().map_or(0, |m| *m as usize + 1);
        let added = self.added.iter().map(|(_, id)| *id as usize + 1).max();
        model.max(added.unwrap_or(0))
    }

    /// Ids of `text` (added tokens recognised anywhere in it; nothing prepended or appended).
    pub fn encode(&self, text: &str) -> Vec<u32> {
        let mut ids = Vec::new();
        let mut plain_start = 0;
        let mut i = 0;
        while i < text.len() {
            let rest = &text[i..];
            if let Some((content, id)) = self.added.iter().find(|(t, _)| rest.starts_with(t)) {
                self.encode_plain(&text[plain_start..i], &mut ids);
                ids.push(*id);
                i += content.len();
                plain_start = i;
            } else {
                i += rest.chars().next().map_or(1, char::len_utf8);
            }
        }
        self.encode_plain(&text[plain_start..], &mut ids);
        ids
    }

    /// Ids of `text` as ordinary text: added-token strings in it are not recognised (they are
    /// tokenized byte by byte like any text).
    pub fn encode_ordinary(&self, text: &str) -> Vec<u32> {
        let mut ids = Vec::new();
        self.encode_plain(text, &mut ids);
        ids
    }

    fn encode_plain(&self, text: &str, ids: &mut Vec<u32>) {
        if text.is_empty() {
            return;
        }
        let normalized: String = if self.nfc {
            text.nfc().collect()
        } else {
            text.to_string()
        };
        for piece in pre_tokenize(&normalized) {
            let symbols: Vec<String> = piece
                .bytes()
                .map(|b| self.byte_chars[b as usize].to_string())
                .collect();
            for s in self.merge(symbols) {
                if let Some(&id) = self.vocab.get(&s) {
                    ids.push(id);
                }
            }
        }
    }

    /// Applies merges by rank: the lowest-ranked adjacent pair first, leftmost on ties.
    fn merge(&self, mut symbols: Vec<String>) -> Vec<String> {
        loop {
            let mut best: Option<(usize, usize)> = None;
            for i in 0..symbols.len().saturating_sub(1) {
                if let Some(&rank) = self
                    .merges
                    .get(&(symbols[i].clone(), symbols[i + 1].clone()))
                    && best.is_none_or(|(r, _)| rank < r)
                {
                    best = Some((rank, i));
                }
            }
            let Some((_, i)) = best else {
                return symbols;
            };
            let right = symbols.remove(i + 1);
            symbols[i].push_str(&right);
        }
    }
}

/// Checks that the pre-tokenizer is Qwen2's: `Sequence[Split(pattern, Isolated), ByteLevel
/// (use_regex = false, add_prefix_space = false)]`, or a lone `ByteLevel` with its GPT-2 regex
/// off (then the pattern is still Qwen2's: anything else is refused).
fn check_pre_tokenizer(pre: &Value) -> std::result::Result<(), String> {
    let steps: Vec<&Value> = match pre["type"].as_str() {
        Some("Sequence") => pre["pretokenizers"]
            .as_array()
            .map(|a| a.iter().collect())
            .unwrap_or_default(),
        _ => vec![pre],
    };
    let [split, byte_level] = steps.as_slice() else {
        return Err(format!(
            "pre_tokenizer {pre}: expected Qwen2's Sequence [Split, ByteLevel]"
        ));
    };
    let pattern = split["pattern"]["Regex"].as_str();
    if split["type"] != "Split"
        || pattern != Some(QWEN2_PRETOKENIZER_PATTERN)
        || split["behavior"] != "Isolated"
        || split["invert"].as_bool().unwrap_or(false)
    {
        return Err(format!(
            "pre_tokenizer.pretokenizers[0] {split}: expected Split with Qwen2's pattern {QWEN2_PRETOKENIZER_PATTERN:?}, behavior \"Isolated\", invert false"
        ));
    }
    if byte_level["type"] != "ByteLevel"
        || byte_level["use_regex"].as_bool().unwrap_or(true)
        || byte_level["add_prefix_space"].as_bool().unwrap_or(false)
    {
        return Err(format!(
            "pre_tokenizer.pretokenizers[1] {byte_level}: expected ByteLevel with use_regex false and add_prefix_space false"
        ));
    }
    Ok(())
}

/// GPT-2's `bytes_to_unicode`: printable Latin-1 bytes map to themselves, the other 68 bytes
/// to U+0100 onwards in byte order.
fn byte_level_chars() -> [char; 256] {
    let mut table = ['\0'; 256];
    let mut next = 256u32;
    for b in 0..=255u8 {
        let printable = matches!(b, b'!'..=b'~' | 0xA1..=0xAC | 0xAE..=0xFF);
        table[b as usize] = if printable {
            char::from(b)
        } else {
            let c = char::from_u32(next).expect("U+0100..U+0143 are chars");
            next += 1;
            c
        };
    }
    table
}

fn is_letter(c: char) -> bool {
    c.is_alphabetic()
}
fn is_number(c: char) -> bool {
    c.is_numeric()
}
fn is_newline(c: char) -> bool {
    c == '\r' || c == '\n'
}

/// Splits `text` as Qwen2's pre-tokenizer regex does (see the module docs): at each position
/// the first alternative that matches, each as greedy as the regex (with its backtracking).
pub fn pre_tokenize(text: &str) -> Vec<&str> {
    let chars: Vec<(usize, char)> = text.char_indices().collect();
    let n = chars.len();
    let at = |i: usize| chars.get(i).map(|c| c.1);
    let byte = |i: usize| chars.get(i).map_or(text.len(), |c| c.0);
    let mut pieces = Vec::new();
    let mut i = 0;
    while i < n {
        let end = match_at(&chars, i, &at);
        debug_assert!(end > i, "the pattern matches every character");
        pieces.push(&text[byte(i)..byte(end)]);
        i = end;
    }
    pieces
}

/// End (char index) of the match starting at `i`.
fn match_at(chars: &[(usize, char)], i: usize, at: &dyn Fn(usize) -> Option<char>) -> usize {
    let n = chars.len();
    let c = chars[i].1;
    let run = |mut j: usize, pred: &dyn Fn(char) -> bool| {
        while at(j).is_some_and(pred) {
            j += 1;
        }
        j
    };
    // (?i:'s|'t|'re|'ve|'m|'ll|'d)
    if c == '\'' {
        let lower = |k: usize| at(i + k).map(|c| c.to_ascii_lowercase());
        for suffix in ["s", "t", "re", "ve", "m", "ll", "d"] {
            if suffix
                .chars()
                .enumerate()
                .all(|(k, s)| lower(k + 1) == Some(s))
            {
                return i + 1 + suffix.len();
            }
        }
    }
    // [^\r\n\p{L}\p{N}]?\p{L}+
    if !is_newline(c) && !is_letter(c) && !is_number(c) && at(i + 1).is_some_and(is_letter) {
        return run(i + 1, &is_letter);
    }
    if is_letter(c) {
        return run(i, &is_letter);
    }
    // \p{N}
    if is_number(c) {
        return i + 1;
    }
    // ' ?[^\s\p{L}\p{N}]+[\r\n]*'
    let symbol = |c: char| !c.is_whitespace() && !is_letter(c) && !is_number(c);
    let start = if c == ' ' && at(i + 1).is_some_and(symbol) {
        i + 1
    } else {
        i
    };
    if at(start).is_some_and(symbol) {
        let j = run(start, &symbol);
        return run(j, &is_newline);
    }
    // Whitespace from here on: the run is chars[i..ws_end].
    let ws_end = run(i, &char::is_whitespace);
    // \s*[\r\n]+ : up to and including the run's last newline.
    if let Some(last_newline) = (i..ws_end).rev().find(|&k| is_newline(chars[k].1)) {
        return last_newline + 1;
    }
    // \s+(?!\S) : the whole run at the end of the text, else all but its last character.
    if ws_end == n {
        return ws_end;
    }
    if ws_end - i >= 2 {
        return ws_end - 1;
    }
    // \s+
    ws_end
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fixture_dir() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/qwen3_vl_tiny_odg")
    }

    #[test]
    fn matches_hf_tokenizers_on_the_fixture() {
        let dir = fixture_dir();
        let tokenizer = BpeTokenizer::from_file(&dir.join("tokenizer.json")).unwrap();
        let golden: Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join("tokenizer_golden.json")).unwrap(),
        )
        .unwrap();
        let texts = golden["texts"].as_array().unwrap();
        assert!(texts.len() >= 10);
        for case in texts {
            let text = case["text"].as_str().unwrap();
            let expected: Vec<u32> = serde_json::from_value(case["ids"].clone()).unwrap();
            assert_eq!(tokenizer.encode(text), expected, "text {text:?}");
        }
        let prompt = &golden["prompt"];
        let expected: Vec<u32> = serde_json::from_value(prompt["ids"].clone()).unwrap();
        assert_eq!(tokenizer.encode(prompt["text"].as_str().unwrap()), expected);
        for (token, id) in golden["special_tokens"].as_object().unwrap() {
            assert_eq!(tokenizer.token_id(token), id.as_u64().map(|i| i as u32));
        }
        assert_eq!(tokenizer.vocab_size(), 488);
    }

    #[test]
    fn pre_tokenizer_follows_the_qwen2_pattern() {
        assert_eq!(
            pre_tokenize("Hello world's  end\n\n  x 123!!\n"),
            vec![
                "Hello", " world", "'s", " ", " end", "\n\n", " ", " x", " ", "1", "2", "3", "!!\n"
            ]
        );
        assert_eq!(pre_tokenize("a   "), vec!["a", "   "]);
        assert_eq!(pre_tokenize("I'M"), vec!["I", "'M"]);
        assert_eq!(pre_tokenize("$x"), vec!["$x"]);
        assert_eq!(pre_tokenize(" \t\nb"), vec![" \t\n", "b"]);
        assert!(pre_tokenize("").is_empty());
    }

    #[test]
    fn byte_table_is_a_bijection_onto_gpt2_chars() {
        let table = byte_level_chars();
        let unique: std::collections::HashSet<char> = table.iter().copied().collect();
        assert_eq!(unique.len(), 256);
        assert_eq!(table[b' ' as usize], 'Ġ');
        assert_eq!(table[b'\n' as usize], 'Ċ');
        assert_eq!(table[b'a' as usize], 'a');
    }

    #[test]
    fn refuses_another_tokenizer_naming_the_field() {
        let minilm = odg_core::paths::minilm_dir().join("tokenizer.json");
        let err = BpeTokenizer::from_file(&minilm).unwrap_err().to_string();
        assert!(
            err.contains("model.type") && err.contains("WordPiece"),
            "{err}"
        );
        let mut json: Value = serde_json::from_str(
            &std::fs::read_to_string(fixture_dir().join("tokenizer.json")).unwrap(),
        )
        .unwrap();
        json["pre_tokenizer"]["pretokenizers"][0]["pattern"]["Regex"] = "\\w+".into();
        let err = BpeTokenizer::from_json(&json, Path::new("t.json"))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("t.json") && err.contains("pretokenizers[0]"),
            "{err}"
        );
    }
}
