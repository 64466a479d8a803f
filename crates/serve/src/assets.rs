//! The web viewer: `web/dist` embedded at build time (see `build.rs`) and served at `/`.

use axum::http::{Method, StatusCode, Uri, header};
use axum::response::{IntoResponse, Response};

include!(concat!(env!("OUT_DIR"), "/web_assets.rs"));

/// The embedded file at `path` (relative to `web/dist`, `index.html` for the root).
pub fn asset(path: &str) -> Option<&'static [u8]> {
    let path = path.trim_start_matches('/');
    let path = if path.is_empty() { "index.html" } else { path };
    WEB_ASSETS
        .iter()
        .find(|(p, _)| *p == path)
        .map(|(_, bytes)| *bytes)
}

fn content_type(path: &str) -> &'static str {
    match path.rsplit('.').next().unwrap_or("") {
        "html" => "text/html; charset=utf-8",
        "js" | "mjs" => "text/javascript; charset=utf-8",
        "css" => "text/css; charset=utf-8",
        "json" => "application/json",
        "svg" => "image/svg+xml",
        "png" => "image/png",
        "ico" => "image/x-icon",
        "wasm" => "application/wasm",
        _ => "application/octet-stream",
    }
}

/// GET of a viewer file, or a JSON 404.
pub(crate) async fn static_or_404(method: Method, uri: Uri) -> Response {
    if method == Method::GET || method == Method::HEAD {
        let path = uri.path();
        if let Some(bytes) = asset(path) {
            let name = if path == "/" { "index.html" } else { path };
            return (
                StatusCode::OK,
                [(header::CONTENT_TYPE, content_type(name))],
                bytes,
            )
                .into_response();
        }
    }
    crate::routes::unknown_route(&uri)
}
