//! The HTTP routes: [`router`] wires them with the body limit and the last-resort panic
//! layer; [`ROUTES`] lists them (the OpenAPI document must list the same).

use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::Instant;

use axum::Json;
use axum::Router;
use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{DefaultBodyLimit, Path, State};
use axum::http::{StatusCode, Uri, header};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use serde::Serialize;
use tower_http::catch_panic::CatchPanicLayer;

use crate::api::{GraspRequest, MeshOut};
use crate::error::{ApiError, panic_response};
use crate::state::AppState;

/// Every API route as `(method, path)` in OpenAPI path syntax.
pub const ROUTES: &[(&str, &str)] = &[
    ("get", "/healthz"),
    ("get", "/openapi.json"),
    ("post", "/v1/grasps"),
    ("get", "/v1/objects"),
    ("get", "/v1/objects/{id}/mesh"),
    ("get", "/v1/hand/mesh"),
    ("get", "/v1/dataset"),
    ("get", "/v1/dataset/{index}"),
];

/// The service's router over `state`.
pub fn router(state: Arc<AppState>) -> Router {
    let body_limit = state.config.max_body_bytes;
    Router::new()
        .route("/healthz", get(healthz))
        .route("/openapi.json", get(openapi))
        .route("/v1/grasps", post(grasps))
        .route("/v1/objects", get(objects))
        .route("/v1/objects/{id}/mesh", get(object_mesh))
        .route("/v1/hand/mesh", get(hand_mesh))
        .route("/v1/dataset", get(dataset_list))
        .route("/v1/dataset/{index}", get(dataset_item))
        .fallback(crate::assets::static_or_404)
        .layer(DefaultBodyLimit::max(body_limit))
        .layer(axum::middleware::from_fn_with_state(
            body_limit,
            answer_oversized_after_draining,
        ))
        .layer(CatchPanicLayer::custom(panic_response))
        .with_state(state)
}

#[derive(Serialize)]
struct Health {
    status: &'static str,
    model: String,
    num_points: usize,
    view_size_px: u32,
    max_concurrency: usize,
    queue: usize,
    admitted: usize,
    served: u64,
    rejected: u64,
    uptime_s: f64,
    dataset_rows: Option<usize>,
}

async fn healthz(State(s): State<Arc<AppState>>) -> Json<Health> {
    Json(Health {
        status: "ok",
        model: s.config.model_dir.display().to_string(),
        num_points: s.generator.num_points(),
        view_size_px: s.generator.view_size_px(),
        max_concurrency: s.config.max_concurrency,
        queue: s.config.queue,
        admitted: s.admission.admitted(),
        served: s.served.load(Ordering::Relaxed),
        rejected: s.rejected.load(Ordering::Relaxed),
        uptime_s: s.started.elapsed().as_secs_f64(),
        dataset_rows: s.dataset.as_ref().map(|d| d.rows.len()),
    })
}

async fn openapi() -> Json<serde_json::Value> {
    Json(crate::openapi::document())
}

const BODY_TOO_LARGE: &str = "the request body is larger than this service's limit (--max-body-bytes); upload a smaller mesh or point cloud";

/// A declared body over the limit is read and discarded (up to 4× the limit) before the 413
/// goes out: answering first and closing on unread data resets the connection, and the client
/// then sees a broken pipe instead of the 413 and its reason.
async fn answer_oversized_after_draining(
    State(body_limit): State<usize>,
    request: axum::extract::Request,
    next: axum::middleware::Next,
) -> Response {
    use axum::body::HttpBody;
    let declared = request
        .headers()
        .get(header::CONTENT_LENGTH)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse::<usize>().ok());
    let Some(declared) = declared.filter(|&n| n > body_limit) else {
        return next.run(request).await;
    };
    if declared <= body_limit.saturating_mul(4) {
        // hyper ends the body at its Content-Length, so this reads at most `declared` bytes.
        let mut body = request.into_body();
        while let Some(Ok(_)) =
            std::future::poll_fn(|cx| std::pin::Pin::new(&mut body).poll_frame(cx)).await
        {}
    }
    ApiError::new(StatusCode::PAYLOAD_TOO_LARGE, BODY_TOO_LARGE, None).into_response()
}

/// Reads a JSON body, naming the field of a type error (`object.points[3][0]`).
fn parse_json<T: serde::de::DeserializeOwned>(
    body: Result<Bytes, BytesRejection>,
) -> Result<T, ApiError> {
    let bytes = body.map_err(|r| {
        let status = r.status();
        if status == StatusCode::PAYLOAD_TOO_LARGE {
            ApiError::new(status, BODY_TOO_LARGE, None)
        } else {
            ApiError::new(
                status,
                format!("reading the request body: {}", r.body_text()),
                None,
            )
        }
    })?;
    let mut de = serde_json::Deserializer::from_slice(&bytes);
    let value = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let field = (path != "." && !inner.is_syntax() && !inner.is_eof()).then_some(path);
        let kind = if inner.is_syntax() || inner.is_eof() {
            "malformed JSON"
        } else {
            "invalid request"
        };
        ApiError::new(
            StatusCode::BAD_REQUEST,
            format!("{kind}: {inner}"),
            field.as_deref(),
        )
    })?;
    de.end().map_err(|e| {
        ApiError::new(
            StatusCode::BAD_REQUEST,
            format!("malformed JSON: {e} (one JSON object expected)"),
            None,
        )
    })?;
    Ok(value)
}

async fn grasps(State(s): State<Arc<AppState>>, body: Result<Bytes, BytesRejection>) -> Response {
    match grasps_inner(s, body).await {
        Ok(r) => r,
        Err(e) => e.into_response(),
    }
}

async fn grasps_inner(
    s: Arc<AppState>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, ApiError> {
    let req: GraspRequest = parse_json(body)?;
    let deadline = Instant::now() + s.config.request_timeout;
    let Some(_ticket) = s.admission.try_admit() else {
        s.rejected.fetch_add(1, Ordering::Relaxed);
        return Err(ApiError::new(
            StatusCode::TOO_MANY_REQUESTS,
            format!(
                "busy: {} requests are running or waiting (--max-concurrency {} + --queue {}); retry later",
                s.admission.limit(),
                s.config.max_concurrency,
                s.config.queue
            ),
            None,
        ));
    };
    let permit = tokio::time::timeout_at(
        deadline.into(),
        s.admission.slots.clone().acquire_owned(),
    )
    .await
    .map_err(|_| {
        ApiError::new(
            StatusCode::SERVICE_UNAVAILABLE,
            format!(
                "waited {:.1} s for a free inference slot (the time limit) without getting one; retry later",
                s.config.request_timeout.as_secs_f64()
            ),
            None,
        )
    })?
    .map_err(|_| ApiError::internal("the inference slots were closed"))?;
    let state = s.clone();
    // The permit moves into the blocking task: a slot stays taken until the model is done,
    // even when the answer has already gone out as a timeout.
    let job = tokio::task::spawn_blocking(move || {
        let _permit = permit;
        state.grasps_blocking(&req)
    });
    let answer = tokio::time::timeout_at(deadline.into(), job)
        .await
        .map_err(|_| {
            ApiError::new(
                StatusCode::GATEWAY_TIMEOUT,
                format!(
                    "the grasps took longer than the time limit of {:.1} s; ask for fewer grasps (n)",
                    s.config.request_timeout.as_secs_f64()
                ),
                None,
            )
        })?
        .map_err(|e| {
            ApiError::internal(format!(
                "the inference task failed (a bug in the service, please report it): {e}"
            ))
        })??;
    s.served.fetch_add(1, Ordering::Relaxed);
    Ok(Json(answer).into_response())
}

async fn objects(State(s): State<Arc<AppState>>) -> Response {
    Json(serde_json::json!({ "objects": s.pool })).into_response()
}

async fn object_mesh(State(s): State<Arc<AppState>>, Path(id): Path<String>) -> Response {
    let state = s.clone();
    let limits = s.prepare_limits();
    let id2 = id.clone();
    let result = tokio::task::spawn_blocking(move || state.objects.get(&id2, &limits)).await;
    match result {
        Ok(Ok(p)) => {
            let m = &p.input.mesh;
            Json(MeshOut {
                name: id,
                vertices: m.vertices.iter().flatten().map(|v| *v as f32).collect(),
                faces: m.faces.iter().flatten().copied().collect(),
                face_colours: p.input.face_colours.iter().flatten().copied().collect(),
            })
            .into_response()
        }
        Ok(Err(mut e)) => {
            if e.field.as_deref() == Some("object.id") {
                e.field = Some("id".into());
            }
            e.into_response()
        }
        Err(e) => ApiError::internal(format!("meshing {id:?} failed: {e}")).into_response(),
    }
}

async fn hand_mesh(State(s): State<Arc<AppState>>) -> Response {
    let links: Vec<MeshOut> = s
        .hand_links
        .iter()
        .map(|&i| {
            let l = &s.hand.links()[i];
            MeshOut {
                name: l.name.clone(),
                vertices: l
                    .surface_mesh
                    .vertices
                    .iter()
                    .flatten()
                    .map(|v| *v as f32)
                    .collect(),
                faces: l.surface_mesh.faces.iter().flatten().copied().collect(),
                face_colours: Vec::new(),
            }
        })
        .collect();
    (
        [(header::CACHE_CONTROL, "max-age=3600")],
        Json(serde_json::json!({ "frame": "link", "links": links })),
    )
        .into_response()
}

fn no_dataset() -> ApiError {
    ApiError::not_found(
        "dataset",
        "this service was started without a dataset; start it with --dataset DIR (a folder written by `opendexgrasp dataset build`)",
    )
}

async fn dataset_list(State(s): State<Arc<AppState>>) -> Result<Response, ApiError> {
    let d = s.dataset.as_ref().ok_or_else(no_dataset)?;
    let rows: Vec<serde_json::Value> = d
        .rows
        .iter()
        .enumerate()
        .map(|(i, r)| {
            serde_json::json!({
                "index": i,
                "object_id": r.object_id,
                "category": r.category,
                "split": r.split,
                "grasp_index": r.grasp_index,
                "functional": r.functional,
                "descriptions": r.descriptions,
                "instructions": r.instructions,
                "penetration_depth_m": r.penetration_depth_m,
                "sim_six_success": r.sim_six_success,
            })
        })
        .collect();
    Ok(Json(serde_json::json!({
        "dir": d.dir.display().to_string(),
        "rows": rows,
    }))
    .into_response())
}

async fn dataset_item(
    State(s): State<Arc<AppState>>,
    Path(index): Path<String>,
) -> Result<Response, ApiError> {
    let d = s.dataset.as_ref().ok_or_else(no_dataset)?;
    let i: usize = index.parse().map_err(|_| {
        ApiError::bad(
            "index",
            format!(
                "{index:?} is not a row index; expected 0 to {}",
                d.rows.len().saturating_sub(1)
            ),
        )
    })?;
    let row = d.rows.get(i).ok_or_else(|| {
        ApiError::not_found(
            "index",
            format!(
                "row {i} does not exist; the dataset has {} rows",
                d.rows.len()
            ),
        )
    })?;
    let action = odg_core::GraspAction::try_from_slice(&row.grasp, &format!("dataset row {i}"))
        .map_err(|e| ApiError::internal(format!("dataset row {i}: {e}")))?;
    let link_poses = s.link_poses(&action)?;
    let points: Vec<[f64; 3]> = d
        .objects
        .iter()
        .find(|o| o.object_id == row.object_id)
        .map(|o| {
            o.points
                .chunks_exact(3)
                .map(|c| [c[0], c[1], c[2]])
                .collect()
        })
        .unwrap_or_default();
    Ok(Json(serde_json::json!({
        "index": i,
        "row": row,
        "links": s.link_names(),
        "link_poses": link_poses,
        "points": points,
    }))
    .into_response())
}

/// The 404 answer for an unknown API path.
pub(crate) fn unknown_route(uri: &Uri) -> Response {
    ApiError::new(
        StatusCode::NOT_FOUND,
        format!(
            "no route {}; GET /openapi.json lists the routes",
            uri.path()
        ),
        None,
    )
    .into_response()
}
