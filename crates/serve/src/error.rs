//! Errors: [`ServeError`] when starting the service, [`ApiError`] for one request (answered
//! as JSON `{"error": ..., "field": ...}` with a 4xx/5xx status).

use std::net::SocketAddr;
use std::path::PathBuf;

use axum::Json;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use serde::Serialize;

/// Why the service could not start.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    /// The checkpoint folder has no `model.json`. Pass `--model DIR` with a trainer's folder.
    #[error(
        "no checkpoint at {0} (model.json missing): pass --model DIR with a folder written by the trainer"
    )]
    NoCheckpoint(PathBuf),
    /// The checkpoint or MiniLM could not be loaded.
    #[error("loading the checkpoint {path}: {source}")]
    Load {
        /// The folder.
        path: PathBuf,
        /// Why.
        source: odg_infer::InferError,
    },
    /// The Shadow Hand could not be loaded (run `bash scripts/setup`).
    #[error("loading the Shadow Hand (run bash scripts/setup): {0}")]
    Hand(String),
    /// `--dataset` could not be opened.
    #[error("--dataset {path}: {reason}")]
    Dataset {
        /// The folder.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// The address is not a loopback address and remote access was not allowed.
    #[error(
        "refusing to listen on {0}: it is not a loopback address and the service has no authentication; pass --allow-remote to serve it anyway"
    )]
    NotLoopback(SocketAddr),
    /// A limit is zero.
    #[error("{name} is 0; it must be at least 1")]
    ZeroLimit {
        /// The option.
        name: &'static str,
    },
    /// Binding or serving failed.
    #[error("{what} {addr}: {source}")]
    Io {
        /// What was being done.
        what: &'static str,
        /// The address.
        addr: SocketAddr,
        /// The error.
        source: std::io::Error,
    },
}

/// One request's error: HTTP status, message, and the request field it is about (a JSON
/// path such as `object.points[3][0]`, or `None` when it is about the whole request).
#[derive(Debug, Clone, PartialEq)]
pub struct ApiError {
    /// The status.
    pub status: StatusCode,
    /// What went wrong and what was expected.
    pub error: String,
    /// The field.
    pub field: Option<String>,
}

/// The JSON body of every error answer.
#[derive(Debug, Serialize)]
pub struct ErrorBody {
    /// What went wrong and what was expected.
    pub error: String,
    /// The request field (JSON path) it is about, or null.
    pub field: Option<String>,
}

impl ApiError {
    /// An error with a status, message and optional field.
    pub fn new(status: StatusCode, error: impl Into<String>, field: Option<&str>) -> ApiError {
        ApiError {
            status,
            error: error.into(),
            field: field.map(str::to_string),
        }
    }

    /// 400 about `field`.
    pub fn bad(field: &str, error: impl Into<String>) -> ApiError {
        ApiError::new(StatusCode::BAD_REQUEST, error, Some(field))
    }

    /// 413 about `field`.
    pub fn too_large(field: &str, error: impl Into<String>) -> ApiError {
        ApiError::new(StatusCode::PAYLOAD_TOO_LARGE, error, Some(field))
    }

    /// 404 about `field`.
    pub fn not_found(field: &str, error: impl Into<String>) -> ApiError {
        ApiError::new(StatusCode::NOT_FOUND, error, Some(field))
    }

    /// 500: a fault of the service, not of the request.
    pub fn internal(error: impl Into<String>) -> ApiError {
        ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, error, None)
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let mut r = (
            self.status,
            Json(ErrorBody {
                error: self.error,
                field: self.field,
            }),
        )
            .into_response();
        if self.status == StatusCode::TOO_MANY_REQUESTS
            || self.status == StatusCode::SERVICE_UNAVAILABLE
        {
            r.headers_mut().insert(
                axum::http::header::RETRY_AFTER,
                axum::http::HeaderValue::from_static("1"),
            );
        }
        r
    }
}

/// The JSON body of a panic caught by the last-resort layer.
pub(crate) fn panic_response(payload: Box<dyn std::any::Any + Send + 'static>) -> Response {
    let what = payload
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_else(|| "a panic".into());
    log::error!("request handler panicked: {what}");
    ApiError::internal(format!(
        "internal error (a bug in the service, please report it): {what}"
    ))
    .into_response()
}
