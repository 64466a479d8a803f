use super::*;
use crate::offline::tests::knife_facts;
use crate::schema::tests::valid_json;
use crate::test_server::{Reply, ScriptedServer};

fn client(server: &ScriptedServer, attempts: u32, timeout_s: f64) -> VlmClient {
    let mut c = VlmConfig::new(&server.base_url, "test-vlm", Some("sk-test".into()));
    c.max_attempts = attempts;
    c.timeout_s = timeout_s;
    c.backoff_base_s = 0.01;
    c.backoff_max_s = 0.05;
    VlmClient::try_new(c).unwrap()
}

fn facts(key: &str) -> GraspFacts {
    let mut f = knife_facts(
        key,
        &[
            ("robot0:palm", "handle", 9),
            ("robot0:thdistal", "handle", 3),
        ],
    );
    f.contact_text =
        "Grasp on knife: handle: contacted by robot0:palm(45%), robot0:thdistal(15%)".into();
    f
}

#[test]
fn valid_then_malformed_then_500_then_timeout_retries_until_a_valid_answer() {
    let server = ScriptedServer::start(vec![
        Reply::Content(valid_json(true)),
        Reply::Content("{\"functional\": true, \"descriptions\": [".into()),
        Reply::Status(500),
        Reply::Hang(Duration::from_millis(1500)),
        Reply::Content(valid_json(false)),
    ])
    .unwrap();
    let c = client(&server, 5, 0.5);
    let views = vec![vec![137u8, 80, 78, 71]; 6];
    // Grasp 1: the first answer is valid.
    let ok = c.annotate(&facts("knife/000#1"), &views).unwrap();
    assert!(ok.record.annotation.functional);
    assert_eq!(ok.record.attempts, 1);
    assert!(ok.failures.is_empty());
    assert_eq!(ok.record.annotator, "vlm:test-vlm");
    assert_eq!(ok.record.instruction_parts, vec!["handle"; 5]);
    // Grasp 2: malformed, 500, timeout, then valid: three retries, the valid one is kept.
    let ok = c.annotate(&facts("knife/000#2"), &views).unwrap();
    assert_eq!(ok.record.attempts, 4);
    assert!(
        !ok.record.annotation.functional,
        "the fourth (valid) answer, not an earlier one"
    );
    let reasons: Vec<&str> = ok.failures.iter().map(|f| f.reason.as_str()).collect();
    assert!(
        reasons[0].contains("invalid answer") && reasons[0].contains("not JSON"),
        "{reasons:?}"
    );
    assert_eq!(ok.failures[1].http_status, Some(500));
    assert_eq!(
        ok.failures[2].http_status, None,
        "timeout: {:?}",
        ok.failures[2]
    );
    assert_eq!(server.requests(), 5);
    // The request: the paper's prompt, the contact line, six PNG data URLs, the key.
    let body: serde_json::Value = serde_json::from_str(&server.bodies()[0]).unwrap();
    assert_eq!(body["model"], "test-vlm");
    let content = body["messages"][0]["content"].as_array().unwrap();
    assert_eq!(content.len(), 7);
    let text = content[0]["text"].as_str().unwrap();
    assert!(
        text.contains("robotic hand grasping a knife") && text.ends_with("robot0:thdistal(15%)")
    );
    for part in &content[1..] {
        assert!(
            part["image_url"]["url"]
                .as_str()
                .unwrap()
                .starts_with("data:image/png;base64,iVBORw")
        );
    }
}

#[test]
fn wrong_language_or_schema_never_becomes_a_record_and_the_failure_says_why() {
    let french = serde_json::json!({
        "functional": true,
        "descriptions": ["Une prise de force enveloppe la poignée.", "b b b", "c c c", "d d d", "e e e"],
        "instructions": ["a", "b", "c", "d", "e"],
    })
    .to_string();
    let server = ScriptedServer::start(vec![
        Reply::Content(french),
        Reply::Content(
            "{\"functional\": \"maybe\", \"descriptions\": [], \"instructions\": []}".into(),
        ),
        Reply::RawBody("{\"no\": \"choices\"}".into()),
    ])
    .unwrap();
    let c = client(&server, 3, 2.0);
    let e = c.annotate(&facts("knife/000#3"), &[]).unwrap_err();
    assert_eq!(e.failures.len(), 3);
    assert!(
        e.failures[0].reason.contains("not English"),
        "{:?}",
        e.failures[0]
    );
    assert!(
        e.failures[1].reason.contains("wrong schema"),
        "{:?}",
        e.failures[1]
    );
    assert!(
        e.failures[2].reason.contains("choices[0].message.content"),
        "{:?}",
        e.failures[2]
    );
    assert!(e.to_string().contains("knife/000#3"));
}

#[test]
fn client_errors_are_not_retried_and_config_is_checked() {
    let server = ScriptedServer::start(vec![Reply::Status(401)]).unwrap();
    let e = client(&server, 4, 2.0)
        .annotate(&facts("k#4"), &[])
        .unwrap_err();
    assert_eq!(e.failures.len(), 1, "401 cannot be fixed by retrying");
    assert_eq!(server.requests(), 1);
    let mut bad = VlmConfig::new("localhost:8000", "m", None);
    assert!(
        VlmClient::try_new(bad.clone())
            .unwrap_err()
            .to_string()
            .contains("http://")
    );
    bad.base_url = "http://x".into();
    bad.max_attempts = 0;
    assert!(
        VlmClient::try_new(bad)
            .unwrap_err()
            .to_string()
            .contains("max_attempts")
    );
}

#[test]
fn concurrency_limit_bounds_requests_in_flight() {
    let server = ScriptedServer::start(vec![Reply::Content(valid_json(true))]).unwrap();
    let c = client(&server, 2, 5.0);
    let keys: Vec<String> = (0..8).map(|i| format!("knife/000#{i}")).collect();
    let out = crate::run_concurrent(&keys, 2, |_, k| c.annotate(&facts(k), &[]));
    assert!(out.iter().all(|r| r.is_ok()));
    assert!(
        server.peak_in_flight() <= 2,
        "peak {}",
        server.peak_in_flight()
    );
    assert_eq!(server.requests(), 8);
}

#[cfg(feature = "tls")]
fn tls_file(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("testdata/tls")
        .join(name)
}

#[cfg(feature = "tls")]
#[test]
fn https_endpoint_with_a_private_ca_is_annotated_and_an_untrusted_one_is_refused() {
    let server = ScriptedServer::start_tls(
        vec![Reply::Content(valid_json(true))],
        &tls_file("localhost.pem"),
        &tls_file("localhost.key"),
    )
    .unwrap();
    assert!(server.base_url.starts_with("https://localhost:"));
    let views = vec![vec![137u8, 80, 78, 71]; 6];
    // Trusting the test CA: the answer comes back over TLS and passes validation.
    let mut c = VlmConfig::new(&server.base_url, "test-vlm", None);
    c.max_attempts = 1;
    c.timeout_s = 5.0;
    c.ca_cert_pem = Some(tls_file("ca.pem"));
    let ok = VlmClient::try_new(c)
        .unwrap()
        .annotate(&facts("knife/000#1"), &views)
        .unwrap();
    assert!(ok.record.annotation.functional);
    assert_eq!(server.requests(), 1);
    // With the public roots only, the self-made CA is not trusted: the handshake fails and
    // no request body reaches the server.
    let mut c = VlmConfig::new(&server.base_url, "test-vlm", None);
    c.max_attempts = 1;
    c.timeout_s = 5.0;
    let err = VlmClient::try_new(c)
        .unwrap()
        .annotate(&facts("knife/000#2"), &views)
        .unwrap_err();
    let reason = &err.failures[0].reason;
    assert!(
        reason.to_lowercase().contains("certificate") || reason.contains("UnknownIssuer"),
        "{reason}"
    );
    assert_eq!(server.requests(), 1);
}

#[cfg(feature = "tls")]
#[test]
fn a_ca_file_that_is_missing_or_not_pem_is_named() {
    let mut c = VlmConfig::new("https://localhost:1/v1", "m", None);
    c.ca_cert_pem = Some(tls_file("nope.pem"));
    let e = VlmClient::try_new(c.clone()).unwrap_err().to_string();
    assert!(e.contains("nope.pem") && e.contains("ca_cert_pem"), "{e}");
    c.ca_cert_pem = Some(tls_file("README.md"));
    let e = VlmClient::try_new(c).unwrap_err().to_string();
    assert!(e.contains("README.md"), "{e}");
}
