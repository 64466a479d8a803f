//! [`ServeConfig`]: limits and options of the service, with documented defaults.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::Duration;

/// How the service runs. Every limit has a default suitable for one CPU-bound model.
#[derive(Debug, Clone)]
pub struct ServeConfig {
    /// Checkpoint folder (`model.safetensors` + `model.json`).
    pub model_dir: PathBuf,
    /// Address to bind. Default `127.0.0.1:8080`. A non-loopback address is refused unless
    /// [`ServeConfig::allow_remote`].
    pub addr: SocketAddr,
    /// Serve a non-loopback address. Default `false`.
    pub allow_remote: bool,
    /// Requests running inference at once (each on the blocking pool). Default 2.
    pub max_concurrency: usize,
    /// Requests allowed to wait for a free inference slot; one more is answered 429.
    /// Default 32.
    pub queue: usize,
    /// Largest request body, bytes; a larger one is answered 413. Default 16 MiB.
    pub max_body_bytes: usize,
    /// Largest uploaded mesh after base64 decoding, bytes; larger is 413. Default 8 MiB.
    pub max_mesh_bytes: usize,
    /// Largest uploaded point cloud, points; more is 413. Default 200 000.
    pub max_points: usize,
    /// Time a grasp request may take, waiting included: 503 if it is still waiting for a
    /// slot then, 504 if its inference is still running. Default 60 s.
    pub request_timeout: Duration,
    /// Most grasps per request. Default 64.
    pub max_grasps: usize,
    /// A dataset folder (`opendexgrasp dataset build`) for the viewer's dataset tab.
    pub dataset_dir: Option<PathBuf>,
}

impl ServeConfig {
    /// Defaults (see each field) for `model_dir`.
    pub fn new(model_dir: PathBuf) -> ServeConfig {
        ServeConfig {
            model_dir,
            addr: SocketAddr::from(([127, 0, 0, 1], 8080)),
            allow_remote: false,
            max_concurrency: 2,
            queue: 32,
            max_body_bytes: 16 << 20,
            max_mesh_bytes: 8 << 20,
            max_points: 200_000,
            request_timeout: Duration::from_secs(60),
            max_grasps: 64,
            dataset_dir: None,
        }
    }
}
