//! Helpers of the odg-serve integration tests: a tiny random-weight checkpoint (3 training
//! steps on synthetic examples: real code, meaningless grasps) and a server on a free
//! loopback port.
#![allow(dead_code)]

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use odg_model::config::OdgModelConfig;
use odg_train::batch::TrainingExample;
use odg_train::config::{StageConfig, TrainConfig};
use odg_train::trainer::{TrainData, TrainOptions, train};

/// Trains a 3-step tiny checkpoint; returns the temporary folder (kept alive by the caller)
/// and the checkpoint folder in it.
pub fn train_tiny_checkpoint() -> (tempfile::TempDir, PathBuf) {
    let minilm = odg_core::paths::minilm_dir();
    assert!(
        minilm.join("model.safetensors").exists(),
        "{} missing: run bash scripts/setup",
        minilm.display()
    );
    let mc = OdgModelConfig::tiny_for_tests();
    let view_len = 3 * 3 * 16 * 16;
    let ex = |i: usize| TrainingExample {
        object_id: format!("o{i}"),
        points: Arc::new(
            (0..mc.num_points * 6)
                .map(|k| ((k * 7 + i) % 13) as f32 / 200.0)
                .collect(),
        ),
        views: Arc::new(vec![0.5; view_len]),
        instruction: "pick up the mug by its handle".into(),
        action: (0..31).map(|k| ((k + i) % 5) as f64 * 0.1).collect(),
        affordance: None,
    };
    let mut tc = TrainConfig::small();
    tc.batch_size = 2;
    tc.coverage = StageConfig {
        steps: 3,
        warmup_steps: 1,
        min_lr_ratio: 0.01,
    };
    tc.alignment = StageConfig {
        steps: 0,
        warmup_steps: 0,
        min_lr_ratio: 0.01,
    };
    let tmp = tempfile::tempdir().expect("tempdir");
    let out = train(
        &mc,
        &tc,
        &TrainData {
            coverage: (0..4).map(ex).collect(),
            alignment: vec![],
        },
        &TrainOptions {
            out_dir: tmp.path().to_path_buf(),
            resume: false,
            stop_after: None,
            progress: false,
            minilm_dir: minilm,
        },
    )
    .expect("tiny training run");
    (tmp, out.checkpoint_dir)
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
