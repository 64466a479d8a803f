//! The BERT WordPiece tokenizer of all-MiniLM-L6-v2, read from its `tokenizer.json`.
//!
//! Follows the file's pipeline: `BertNormalizer` (clean text, spaces around CJK ideographs,
//! lowercase, strip accents by NFD + dropping combining marks), `BertPreTokenizer` (split on
//! whitespace and punctuation), `WordPiece` (greedy longest match, `##` continuation,
//! `[UNK]` for words over 100 characters or without a match), then `[CLS] … [SEP]`.
//! Punctuation is ASCII punctuation plus the common Unicode quotes, dashes and marks (std has
//! no Unicode category table); the parity test checks the ids against Hugging Face's.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use unicode_normalization::UnicodeNormalization;
use unicode_normalization::char::is_combining_mark;

use crate::error::{ModelError, Result};

/// A WordPiece tokenizer.
#[derive(Debug, Clone)]
pub struct WordPieceTokenizer {
    vocab: HashMap<String, u32>,
    cls_id: u32,
    sep_id: u32,
    unk_id: u32,
    pad_id: u32,
    lowercase: bool,
    max_input_chars_per_word: usize,
}

/// Token ids of a batch padded to its longest member.
#[derive(Debug, Clone, PartialEq)]
pub struct TokenBatch {
    /// Ids `[B][T]`, padded with `[PAD]`.
    pub ids: Vec<Vec<u32>>,
    /// Validity `[B][T]` (1 = token, 0 = padding).
    pub valid: Vec<Vec<u8>>,
}

impl WordPieceTokenizer {
    /// Reads `tokenizer.json`. Errors name the file and the missing or unsupported field.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| ModelError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let json: serde_json::Value =
            serde_json::from_str(&text).map_err(|source| ModelError::Json {
                path: path.to_path_buf(),
                source,
            })?;
        let bad = |reason: &str| ModelError::Tokenizer {
            path: PathBuf::from(path),
            reason: reason.to_string(),
        };
        let model = &json["model"];
        if model["type"] != "WordPiece" {
            return Err(bad("model.type must be \"WordPiece\""));
        }
        let vocab_json = model["vocab"]
            .as_object()
            .ok_or_else(|| bad("model.vocab must be an object of token → id"))?;
        let mut vocab = HashMap::with_capacity(vocab_json.len());
        for (token, id) in vocab_json {
            let id = id
                .as_u64()
                .ok_or_else(|| bad(&format!("model.vocab[{token:?}] is not an integer id")))?;
            vocab.insert(token.clone(), id as u32);
        }
        let id_of = |t: &str| {
            vocab
                .get(t)
                .copied()
                .ok_or_else(|| bad(&format!("vocabulary lacks {t}")))
        };
        let lowercase = json["normalizer"]["lowercase"].as_bool().unwrap_or(true);
        let max_chars = model["max_input_chars_per_word"].as_u64().unwrap_or(100) as usize;
        Ok(Self {
            cls_id: id_of("[CLS]")?,
            sep_id: id_of("[SEP]")?,
            unk_id: id_of("[UNK]")?,
            pad_id: id_of("[PAD]")?,
            vocab,
            lowercase,
            max_input_chars_per_word: max_chars,
        })
    }

    /// Ids of one text: `[CLS] pieces… [SEP]`, cut to at most `max_tokens` (>= 2) ids.
    pub fn encode(&self, text: &str, max_tokens: usize) -> Vec<u32> {
        let max_tokens = max_tokens.max(2);
        let mut ids = vec![self.cls_id];
        'words: for word in pre_tokenize(&self.normalize(text)) {
            for id in self.word_piece(&word) {
                if ids.len() == max_tokens - 1 {
                    break 'words;
                }
                ids.push(id);
            }
        }
        ids.push(self.sep_id);
        ids
    }

    /// Encodes a batch and pads it to its longest member.
    pub fn encode_batch(&self, texts: &[&str], max_tokens: usize) -> TokenBatch {
        let encoded: Vec<Vec<u32>> = texts.iter().map(|t| self.encode(t, max_tokens)).collect();
        let longest = encoded.iter().map(Vec::len).max().unwrap_or(0);
        let mut ids = Vec::with_capacity(texts.len());
        let mut valid = Vec::with_capacity(texts.len());
        for mut e in encoded {
            let mut v = vec![1u8; e.len()];
            v.resize(longest, 0);
            e.resize(longest, self.pad_id);
            ids.push(e);
            valid.push(v);
        }
        TokenBatch { ids, valid }
    }

    fn normalize(&self, text: &str) -> String {
        let mut out = String::with_capacity(text.len());
        for c in text.chars() {
            if c == '\0' || c == '\u{fffd}' || (c.is_control() && !matches!(c, '\t' | '\n' | '\r'))
            {
                continue;
            }
            if c.is_whitespace() {
                out.push(' ');
            } else if is_cjk(c) {
                out.push(' ');
                out.push(c);
                out.push(' ');
            } else {
                out.push(c);
            }
        }
        if self.lowercase {
            out.to_lowercase()
                .nfd()
                .filter(|c| !is_combining_mark(*c))
                .collect()
        } else {
            out
        }
    }

    fn word_piece(&self, word: &str) -> Vec<u32> {
        let chars: Vec<char> = word.chars().collect();
        if chars.len() > self.max_input_chars_per_word {
            return vec![self.unk_id];
        }
        let mut pieces = Vec::new();
        let mut start = 0;
        while start < chars.len() {
            let mut end = chars.len();
            let mut found = None;
            while start < end {
                let mut piece: String = chars[start..end].iter().collect();
                if start > 0 {
                    piece.insert_str(0, "##");
                }
                if let Some(&id) = self.vocab.get(&piece) {
                    found = Some(id);
                    break;
                }
                end -= 1;
            }
            match found {
                Some(id) => pieces.push(id),
                None => return vec![self.unk_id],
            }
            start = end;
        }
        pieces
    }
}

fn pre_tokenize(text: &str) -> Vec<String> {
    let mut words = Vec::new();
    for chunk in text.split_whitespace() {
        let mut current = String::new();
        for c in chunk.chars() {
            if is_punctuation(c) {
                if !current.is_empty() {
                    words.push(std::mem::take(&mut current));
                }
                words.push(c.to_string());
            } else {
                current.push(c);
            }
        }
        if !current.is_empty() {
            words.push(current);
        }
    }
    words
}

fn is_punctuation(c: char) -> bool {
    c.is_ascii_punctuation()
        || matches!(c, '\u{2010}'..='\u{2027}' | '\u{2030}'..='\u{205e}' | '\u{3000}'..='\u{303f}' | '¡' | '¿' | '«' | '»' | '·' | '§' | '¶')
}

fn is_cjk(c: char) -> bool {
    matches!(c as u32,
        0x4E00..=0x9FFF | 0x3400..=0x4DBF | 0x20000..=0x2A6DF | 0x2A700..=0x2B73F
        | 0x2B740..=0x2B81F | 0x2B820..=0x2CEAF | 0xF900..=0xFAFF | 0x2F800..=0x2FA1F)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tokenizer() -> WordPieceTokenizer {
        let path = odg_core::paths::minilm_dir().join("tokenizer.json");
        assert!(
            path.is_file(),
            "{}",
            odg_core::paths::missing_deps_hint("MiniLM tokenizer.json", &path)
        );
        WordPieceTokenizer::from_file(&path).unwrap()
    }

    #[test]
    fn splits_punctuation_lowercases_and_wraps_in_cls_sep() {
        let t = tokenizer();
        let ids = t.encode("Pour tea!", 16);
        assert_eq!(ids.first(), Some(&101));
        assert_eq!(ids.last(), Some(&102));
        assert_eq!(ids.len(), 5, "{ids:?}"); // [CLS] pour tea ! [SEP]
        assert_eq!(t.encode("POUR TEA!", 16), ids);
        assert_eq!(t.encode("Café", 16), t.encode("cafe", 16));
    }

    #[test]
    fn truncates_and_pads_batches() {
        let t = tokenizer();
        let ids = t.encode("one two three four five six", 4);
        assert_eq!(ids.len(), 4);
        assert_eq!(*ids.last().unwrap(), 102);
        let b = t.encode_batch(&["a knife", "hand the knife over safely"], 32);
        assert_eq!(b.ids[0].len(), b.ids[1].len());
        assert_eq!(b.valid[0].iter().filter(|v| **v == 1).count(), 4);
        assert_eq!(*b.ids[0].last().unwrap(), 0);
    }

    #[test]
    fn a_missing_file_names_the_path() {
        let err = WordPieceTokenizer::from_file(Path::new("/nonexistent/tokenizer.json"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("/nonexistent/tokenizer.json"), "{err}");
    }
}
