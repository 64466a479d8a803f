//! # odg-serve
//!
//! The HTTP inference service of OpenDexGrasp (axum + tokio) and the embedded web viewer.
//!
//! - `POST /v1/grasps`: an object (built-in id, uploaded OBJ/PLY mesh, or coloured point
//!   cloud), optional views, an instruction, `n` and a seed → grasps (31-D actions, MuJoCo
//!   qpos, every hand link's pose, metrics) and the per-point affordance;
//! - `GET /v1/objects`, `GET /v1/objects/{id}/mesh`, `GET /v1/hand/mesh`,
//!   `GET /v1/dataset[/{index}]`, `GET /healthz`, `GET /openapi.json`;
//! - `/`: the three.js viewer (`web/`, built by `build.rs` and embedded).
//!
//! Limits (all in [`ServeConfig`]): inference on the blocking pool behind a semaphore
//! (`max_concurrency`), a bounded queue (429 past it), a body limit (413), a per-request time
//! limit (503 while waiting, 504 while running), JSON errors `{error, field}`, a catch-panic
//! layer as a last resort, loopback only unless `allow_remote`. See `docs/SERVE.md`.
//!
//! ```no_run
//! # fn main() -> Result<(), odg_serve::ServeError> {
//! let mut config = odg_serve::ServeConfig::new("models/default".into());
//! config.addr = "127.0.0.1:0".parse().unwrap();
//! let handle = odg_serve::Server::bind(config)?.spawn(2)?;
//! println!("serving on {}", handle.url());
//! handle.stop()?;
//! # Ok(()) }
//! ```

pub mod api;
pub mod assets;
pub mod bench;
pub mod config;
pub mod error;
pub mod openapi;
pub mod prepare;
pub mod routes;
pub mod server;
pub mod state;

pub use api::{GraspRequest, GraspResponse, ObjectSpec};
pub use config::ServeConfig;
pub use error::{ApiError, ServeError};
pub use routes::{ROUTES, router};
pub use server::{Server, ServerHandle, check_address};
pub use state::AppState;
