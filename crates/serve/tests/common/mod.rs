//! Helpers of the odg-serve integration tests: a tiny random-weight checkpoint (3 training
//! steps on synthetic examples: real code, meaningless grasps) and a server on a free
//! loopback port.
#![allow(dead_code)]

use std::path::PathBuf;
use std::time::Duration;

/// Trains a 3-step tiny checkpoint ([`odg_train::fixture::train_tiny_checkpoint`]); returns
/// the temporary folder (kept alive by the caller) and the checkpoint folder in it.
pub fn train_tiny_checkpoint() -> (tempfile::TempDir, PathBuf) {
    let minilm = odg_core::paths::minilm_dir();
    assert!(
        minilm.join("model.safetensors").exists(),
        "{} missing: run bash scripts/setup",
        minilm.display()
    );
    let tmp = tempfile::tempdir().expect("tempdir");
    let ckpt = odg_train::fixture::train_tiny_checkpoint(
        tmp.path(),
        "pick up the mug by its handle",
        &minilm,
    )
    .expect("tiny training run");
    (tmp, ckpt)
}

/// A running test server and what keeps it alive.
pub struct TestServer {
    pub handle: odg_serve::ServerHandle,
    pub _ckpt: tempfile::TempDir,
}

impl TestServer {
    pub fn url(&self, path: &str) -> String {
        format!("{}{path}", self.handle.url())
    }
}

/// A server on 127.0.0.1:0 with a tiny checkpoint; `edit` changes the config first.
pub fn start(edit: impl FnOnce(&mut odg_serve::ServeConfig)) -> TestServer {
    let (tmp, ckpt) = train_tiny_checkpoint();
    let mut config = odg_serve::ServeConfig::new(ckpt);
    config.addr = "127.0.0.1:0".parse().expect("addr");
    edit(&mut config);
    let handle = odg_serve::Server::bind(config)
        .expect("server starts")
        .spawn(2)
        .expect("server thread");
    TestServer { handle, _ckpt: tmp }
}

/// An HTTP answer: status and body text.
pub struct Answer {
    pub status: u16,
    pub body: String,
}

impl Answer {
    pub fn json(&self) -> serde_json::Value {
        serde_json::from_str(&self.body)
            .unwrap_or_else(|e| panic!("answer {} is not JSON ({e}): {}", self.status, self.body))
    }
}

fn agent() -> ureq::Agent {
    ureq::AgentBuilder::new()
        .timeout(Duration::from_secs(120))
        .build()
}

fn answer(r: Result<ureq::Response, ureq::Error>) -> Answer {
    match r {
        Ok(r) => Answer {
            status: r.status(),
            body: r.into_string().expect("body"),
        },
        Err(ureq::Error::Status(status, r)) => Answer {
            status,
            body: r.into_string().expect("body"),
        },
        Err(e) => panic!("transport error: {e}"),
    }
}

pub fn post(url: &str, body: &str) -> Answer {
    answer(
        agent()
            .post(url)
            .set("content-type", "application/json")
            .send_string(body),
    )
}

pub fn get(url: &str) -> Answer {
    answer(agent().get(url).call())
}
