//! The VLM annotator over the OpenAI-compatible chat-completions API
//! (`POST {base_url}/chat/completions`), which OpenAI, vLLM, llama.cpp's server and Ollama
//! serve.
//!
//! One request per attempt: a single user message with the prompt text
//! ([`crate::user_message_text`]: the paper's prompt + the contact line) and the six views as
//! `image_url` parts with `data:image/png;base64,...` URLs (palm, back, finger, front, side,
//! top: the prompt's order). The answer's `choices[0].message.content` goes through
//! [`crate::parse_annotation`].
//!
//! Retries: a transport error or timeout, HTTP 408/429/5xx, or an answer that fails
//! validation is retried up to [`VlmConfig::max_attempts`] in all, waiting
//! `min(max_backoff, base · 2^k) · u` before attempt `k + 2`, with `u` uniform in [0.5, 1)
//! (jitter, ChaCha8 seeded from the grasp key so runs are reproducible). Other 4xx answers
//! (a bad key, an unknown model) fail at once: retrying cannot fix them.

use crate::error::AnnotateError;
use crate::facts::GraspFacts;
use crate::offline::dominant_part;
use crate::prompt::user_message_text;
use crate::record::AnnotationRecord;
use crate::schema::{ITEMS_PER_LIST, parse_annotation};
use base64::Engine;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::time::Duration;

/// Environment variable for the base URL (`http://localhost:8000/v1`).
pub const ENV_BASE_URL: &str = "OPENDEXGRASP_VLM_BASE_URL";
/// Environment variable for the model name.
pub const ENV_MODEL: &str = "OPENDEXGRASP_VLM_MODEL";
/// Environment variable for the API key (optional for local servers).
pub const ENV_API_KEY: &str = "OPENDEXGRASP_VLM_API_KEY";

/// VLM client settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VlmConfig {
    /// API base, up to and including the version (`http://127.0.0.1:8000/v1`).
    pub base_url: String,
    /// Model name sent in the request.
    pub model: String,
    /// Bearer key; `None` sends no `Authorization` header.
    #[serde(default)]
    pub api_key: Option<String>,
    /// Per-request timeout (connect + answer), seconds. Default 120.
    #[serde(default = "d_timeout")]
    pub timeout_s: f64,
    /// Attempts per grasp in all (≥ 1). Default 5.
    #[serde(default = "d_attempts")]
    pub max_attempts: u32,
    /// First backoff, seconds. Default 1.
    #[serde(default = "d_base")]
    pub backoff_base_s: f64,
    /// Longest backoff, seconds. Default 30.
    #[serde(default = "d_max")]
    pub backoff_max_s: f64,
    /// Sampling temperature. Default 0.7.
    #[serde(default = "d_temp")]
    pub temperature: f64,
    /// Answer token limit. Default 1024.
    #[serde(default = "d_tokens")]
    pub max_tokens: u32,
    /// PEM file of the certificate authority (or authorities) an `https` endpoint's
    /// certificate is checked against, instead of the public roots (webpki-roots): for a
    /// self-hosted server with a private or self-signed CA. Needs the `tls` feature.
    #[serde(default)]
    pub ca_cert_pem: Option<std::path::PathBuf>,
}

fn d_timeout() -> f64 {
    120.0
}
fn d_attempts() -> u32 {
    5
}
fn d_base() -> f64 {
    1.0
}
fn d_max() -> f64 {
    30.0
}
fn d_temp() -> f64 {
    0.7
}
fn d_tokens() -> u32 {
    1024
}

impl VlmConfig {
    /// Defaults for everything but the endpoint and model.
    pub fn new(base_url: &str, model: &str, api_key: Option<String>) -> Self {
        VlmConfig {
            base_url: base_url.trim_end_matches('/').to_string(),
            model: model.to_string(),
            api_key,
            timeout_s: d_timeout(),
            max_attempts: d_attempts(),
            backoff_base_s: d_base(),
            backoff_max_s: d_max(),
            temperature: d_temp(),
            max_tokens: d_tokens(),
            ca_cert_pem: None,
        }
    }

    /// Checks the settings (and that an `https` URL has TLS compiled in).
    pub fn validate(&self) -> Result<(), AnnotateError> {
        let bad = |field, reason: String| Err(AnnotateError::BadConfig { field, reason });
        if !(self.base_url.starts_with("http://") || self.base_url.starts_with("https://")) {
            return bad(
                "base_url",
                format!(
                    "{:?}: expected an http:// or https:// URL (set --vlm-base-url or {ENV_BASE_URL})",
                    self.base_url
                ),
            );
        }
        if self.base_url.starts_with("https://") && !cfg!(feature = "tls") {
            return bad(
                "base_url",
                format!(
                    "{:?} is https, but this build has no TLS: build odg-annotate with its default `tls` feature or use a local http endpoint",
                    self.base_url
                ),
            );
        }
        if let Some(p) = &self.ca_cert_pem {
            if !cfg!(feature = "tls") {
                return bad(
                    "ca_cert_pem",
                    format!(
                        "{}: a CA certificate needs the `tls` feature, which this build lacks",
                        p.display()
                    ),
                );
            }
            if !p.is_file() {
                return bad(
                    "ca_cert_pem",
                    format!("{}: no such file (expected a PEM certificate)", p.display()),
                );
            }
        }
        if self.model.trim().is_empty() {
            return bad("model", format!("empty: set --vlm-model or {ENV_MODEL}"));
        }
        if self.max_attempts == 0 {
            return bad("max_attempts", "0: expected at least 1".into());
        }
        if !(self.timeout_s.is_finite() && self.timeout_s > 0.0) {
            return bad(
                "timeout_s",
                format!("{}: expected a positive number of seconds", self.timeout_s),
            );
        }
        if !(self.backoff_base_s >= 0.0 && self.backoff_max_s >= self.backoff_base_s) {
            return bad(
                "backoff_base_s",
                format!(
                    "{} (max {}): expected 0 ≤ base ≤ max",
                    self.backoff_base_s, self.backoff_max_s
                ),
            );
        }
        Ok(())
    }

    /// The `annotator` value of records this config writes: `vlm:<model>`.
    pub fn annotator_id(&self) -> String {
        format!("vlm:{}", self.model)
    }
}

/// Why one attempt failed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AttemptFailure {
    /// 1-based attempt number.
    pub attempt: u32,
    /// HTTP status, where one came back.
    pub http_status: Option<u16>,
    /// What went wrong (transport error, timeout, status body, validation error).
    pub reason: String,
    /// Whether it was worth retrying.
    pub retryable: bool,
}

/// A grasp annotated by the VLM.
#[derive(Clone, Debug, PartialEq)]
pub struct VlmSuccess {
    pub record: AnnotationRecord,
    /// Failed attempts before the one that succeeded.
    pub failures: Vec<AttemptFailure>,
}

/// A grasp the VLM could not annotate (nothing to store; it stays un-annotated).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("grasp {grasp}: no valid annotation after {} attempt(s); last: {}", failures.len(), failures.last().map(|f| f.reason.as_str()).unwrap_or("none"))]
pub struct VlmFailure {
    pub grasp: String,
    pub failures: Vec<AttemptFailure>,
}

/// A blocking client (ureq); share it across threads ([`crate::run_concurrent`]).
#[derive(Debug)]
pub struct VlmClient {
    config: VlmConfig,
    agent: ureq::Agent,
}

enum Attempt {
    Ok(String),
    Fail {
        status: Option<u16>,
        reason: String,
        retryable: bool,
    },
}

impl VlmClient {
    /// Validates `config` and builds the HTTP agent.
    pub fn try_new(config: VlmConfig) -> Result<Self, AnnotateError> {
        config.validate()?;
        let timeout = Duration::from_secs_f64(config.timeout_s);
        #[allow(unused_mut)]
        let mut builder = ureq::AgentBuilder::new()
            .timeout_connect(timeout)
            .timeout(timeout);
        #[cfg(feature = "tls")]
        if let Some(pem) = &config.ca_cert_pem {
            builder = builder.tls_config(std::sync::Arc::new(tls::client_config(pem)?));
        }
        Ok(VlmClient {
            config,
            agent: builder.build(),
        })
    }

    /// The settings.
    pub fn config(&self) -> &VlmConfig {
        &self.config
    }

    /// The request body for a grasp and its six PNG views (palm, back, finger, front, side,
    /// top).
    pub fn request_body(&self, facts: &GraspFacts, views_png: &[Vec<u8>]) -> serde_json::Value {
        self.chat_body(
            &user_message_text(&facts.object_name, &facts.contact_text),
            views_png,
        )
    }

    /// One user message: `text`, then each PNG as an `image_url` part with a
    /// `data:image/png;base64,...` URL.
    fn chat_body(&self, text: &str, images_png: &[Vec<u8>]) -> serde_json::Value {
        let mut content = vec![serde_json::json!({"type": "text", "text": text})];
        for png in images_png {
            let b64 = base64::engine::general_purpose::STANDARD.encode(png);
            content.push(serde_json::json!({
                "type": "image_url",
                "image_url": {"url": format!("data:image/png;base64,{b64}")},
            }));
        }
        serde_json::json!({
            "model": self.config.model,
            "messages": [{"role": "user", "content": content}],
            "temperature": self.config.temperature,
            "max_tokens": self.config.max_tokens,
        })
    }

    fn attempt(&self, body: &serde_json::Value) -> Attempt {
        let url = format!("{}/chat/completions", self.config.base_url);
        let mut req = self
            .agent
            .post(&url)
            .set("Content-Type", "application/json");
        if let Some(k) = &self.config.api_key {
            req = req.set("Authorization", &format!("Bearer {k}"));
        }
        match req.send_string(&body.to_string()) {
            Ok(resp) => match resp.into_string() {
                Ok(text) => Attempt::Ok(text),
                Err(e) => Attempt::Fail {
                    status: Some(200),
                    reason: format!("reading the answer: {e}"),
                    retryable: true,
                },
            },
            Err(ureq::Error::Status(code, resp)) => {
                let text: String = resp
                    .into_string()
                    .unwrap_or_default()
                    .chars()
                    .take(200)
                    .collect();
                Attempt::Fail {
                    status: Some(code),
                    reason: format!("HTTP {code} from {url}: {text}"),
                    retryable: code == 408 || code == 429 || code >= 500,
                }
            }
            Err(ureq::Error::Transport(t)) => Attempt::Fail {
                status: None,
                reason: format!("{url}: {t}"),
                retryable: true,
            },
        }
    }

    /// The backoff before attempt `k + 2` (after `k + 1` failures).
    fn backoff(&self, k: u32, rng: &mut ChaCha8Rng) -> Duration {
        let raw = (self.config.backoff_base_s * 2f64.powi(k as i32)).min(self.config.backoff_max_s);
        Duration::from_secs_f64(raw * rng.random_range(0.5..1.0))
    }

    /// Annotates one grasp: up to `max_attempts` requests; only a validated answer becomes a
    /// record. The instructions' target part is the grasp's dominant contact part.
    pub fn annotate(
        &self,
        facts: &GraspFacts,
        views_png: &[Vec<u8>],
    ) -> Result<VlmSuccess, VlmFailure> {
        let body = self.request_body(facts, views_png);
        let (annotation, attempts, failures) =
            self.request_validated(&facts.grasp_key, &body, |c| {
                parse_annotation(c).map_err(|e| e.to_string())
            })?;
        let part = dominant_part(facts).unwrap_or_default();
        Ok(VlmSuccess {
            record: AnnotationRecord {
                annotator: self.config.annotator_id(),
                annotation,
                instruction_parts: vec![part; ITEMS_PER_LIST],
                grasp_type: None,
                attempts,
            },
            failures,
        })
    }

    /// A generic chat request: one user message with `text` and the PNG images (as
    /// `image_url` data parts, in order), under the same retries as [`VlmClient::annotate`];
    /// `validate` turns the answer's content into a value, and an `Err` from it is an invalid
    /// answer (retried). `key` names the request in logs and errors and seeds the backoff
    /// jitter. Returns the value and the failed attempts before it. (Used by the evaluation's
    /// VLM judge.)
    pub fn chat_with_images<T>(
        &self,
        key: &str,
        text: &str,
        images_png: &[Vec<u8>],
        validate: impl Fn(&str) -> Result<T, String>,
    ) -> Result<(T, Vec<AttemptFailure>), VlmFailure> {
        let body = self.chat_body(text, images_png);
        self.request_validated(key, &body, validate)
            .map(|(v, _, failures)| (v, failures))
    }

    /// Up to `max_attempts` requests of `body` until `validate` accepts the answer's content:
    /// the value, the 1-based attempt that gave it, and the failures before it.
    fn request_validated<T>(
        &self,
        key: &str,
        body: &serde_json::Value,
        validate: impl Fn(&str) -> Result<T, String>,
    ) -> Result<(T, u32, Vec<AttemptFailure>), VlmFailure> {
        let mut rng = ChaCha8Rng::seed_from_u64(crate::offline::fnv1a(key));
        let mut failures = Vec::new();
        for attempt in 1..=self.config.max_attempts {
            let failure = match self.attempt(body) {
                Attempt::Ok(text) => match extract_content(&text).and_then(|c| validate(&c)) {
                    Ok(value) => return Ok((value, attempt, failures)),
                    Err(reason) => AttemptFailure {
                        attempt,
                        http_status: Some(200),
                        reason: format!("invalid answer: {reason}"),
                        retryable: true,
                    },
                },
                Attempt::Fail {
                    status,
                    reason,
                    retryable,
                } => AttemptFailure {
                    attempt,
                    http_status: status,
                    reason,
                    retryable,
                },
            };
            log::warn!(
                "grasp {}: attempt {attempt}/{} failed: {}",
                key,
                self.config.max_attempts,
                failure.reason
            );
            let retryable = failure.retryable;
            failures.push(failure);
            if !retryable {
                break;
            }
            if attempt < self.config.max_attempts {
                std::thread::sleep(self.backoff(attempt - 1, &mut rng));
            }
        }
        Err(VlmFailure {
            grasp: key.to_string(),
            failures,
        })
    }
}

/// `choices[0].message.content` of a chat-completions answer.
fn extract_content(text: &str) -> Result<String, String> {
    let v: serde_json::Value =
        serde_json::from_str(text).map_err(|e| format!("the HTTP body is not JSON ({e})"))?;
    v["choices"][0]["message"]["content"]
        .as_str()
        .map(str::to_string)
        .ok_or_else(|| "no choices[0].message.content string in the answer".to_string())
}

#[cfg(test)]
mod tests;

/// TLS with a private certificate authority (rustls, ring provider).
#[cfg(feature = "tls")]
pub mod tls {
    use crate::error::AnnotateError;
    use rustls::pki_types::CertificateDer;
    use rustls::pki_types::pem::PemObject;
    use std::path::Path;
    use std::sync::Arc;

    /// The certificates of a PEM file (at least one), errors naming the file.
    pub fn read_certificates(pem: &Path) -> Result<Vec<CertificateDer<'static>>, AnnotateError> {
        let bad = |reason: String| AnnotateError::BadConfig {
            field: "ca_cert_pem",
            reason: format!("{}: {reason}", pem.display()),
        };
        let certs: Vec<CertificateDer<'static>> = CertificateDer::pem_file_iter(pem)
            .map_err(|e| bad(e.to_string()))?
            .collect::<Result<_, _>>()
            .map_err(|e| bad(format!("not a PEM certificate file: {e}")))?;
        if certs.is_empty() {
            return Err(bad("no CERTIFICATE block in the file".into()));
        }
        Ok(certs)
    }

    /// A client config that trusts exactly the CA certificates in `pem`.
    // ring, as ureq 2's own TLS: rustls 0.23.48 deprecates it for lacking post-quantum key
    // exchange, and its successor (aws-lc-rs) needs cmake and NASM to build.
    #[allow(deprecated)]
    pub fn client_config(pem: &Path) -> Result<rustls::ClientConfig, AnnotateError> {
        let mut roots = rustls::RootCertStore::empty();
        for c in read_certificates(pem)? {
            roots.add(c).map_err(|e| AnnotateError::BadConfig {
                field: "ca_cert_pem",
                reason: format!("{}: not a usable CA certificate: {e}", pem.display()),
            })?;
        }
        Ok(rustls::ClientConfig::builder_with_provider(Arc::new(
            rustls::crypto::ring::default_provider(),
        ))
        .with_safe_default_protocol_versions()
        .expect("ring supports the default protocol versions")
        .with_root_certificates(roots)
        .with_no_client_auth())
    }
}
