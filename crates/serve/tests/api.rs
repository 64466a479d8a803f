//! The JSON API against the real server on loopback (tiny random-weight checkpoint).

mod common;

use common::{get, post, start};
use serde_json::json;

const INSTRUCTION: &str = "pick up the mug by its handle";

/// A closed unit cube of 6 cm as OBJ text.
fn cube_obj() -> String {
    let h = 0.03;
    let mut s = String::new();
    for x in [-h, h] {
        for y in [-h, h] {
            for z in [-h, h] {
                s.push_str(&format!("v {x} {y} {z}\n"));
            }
        }
    }
    // Vertex k = 4·ix + 2·iy + iz + 1; outward counter-clockwise faces.
    for f in [
        [1, 2, 4],
        [1, 4, 3],
        [5, 7, 8],
        [5, 8, 6],
        [1, 5, 6],
        [1, 6, 2],
        [3, 4, 8],
        [3, 8, 7],
        [1, 3, 7],
        [1, 7, 5],
        [2, 6, 8],
        [2, 8, 4],
    ] {
        s.push_str(&format!("f {} {} {}\n", f[0], f[1], f[2]));
    }
    s
}

#[test]
fn a_builtin_object_gets_n_grasps_with_link_poses_metrics_and_affordance_deterministically() {
    let s = start(|_| {});
    let body = json!({"object": {"id": "mug/000"}, "instruction": INSTRUCTION, "n": 3, "seed": 7})
        .to_string();
    let a = post(&s.url("/v1/grasps"), &body);
    assert_eq!(a.status, 200, "{}", a.body);
    let v = a.json();
    assert_eq!(v["format"], "opendexgrasp-serve-grasps-v1");
    assert_eq!(v["object"]["source"], "builtin");
    let grasps = v["grasps"].as_array().expect("grasps");
    assert_eq!(grasps.len(), 3);
    let links = v["links"].as_array().expect("links").len();
    assert!(
        links >= 16,
        "the Shadow Hand has at least 16 drawn links, got {links}"
    );
    for g in grasps {
        assert_eq!(g["action"].as_array().expect("action").len(), 31);
        assert!(g["qpos"].as_array().expect("qpos").len() >= 22);
        let poses = g["link_poses"].as_array().expect("poses");
        assert_eq!(poses.len(), links);
        for p in poses {
            let q: Vec<f64> = serde_json::from_value(p["rotation_wxyz"].clone()).expect("quat");
            let norm = q.iter().map(|x| x * x).sum::<f64>().sqrt();
            assert!((norm - 1.0).abs() < 1e-6, "unit quaternion, norm {norm}");
        }
        assert!(g["metrics"]["contact_points"].as_u64().is_some());
        assert!(
            g["metrics"]["joint_limit_excess_rad"]
                .as_f64()
                .expect("excess")
                >= 0.0
        );
    }
    let points = v["points"].as_array().expect("points").len();
    let aff: Vec<f64> = serde_json::from_value(v["affordance"].clone()).expect("affordance");
    assert_eq!(points, 64, "the tiny model takes 64 points");
    assert_eq!(aff.len(), points);
    assert!(
        aff.iter().all(|a| (0.0..=1.0).contains(a)),
        "affordance in [0, 1]"
    );
    // Same seed, same grasps; another seed, other grasps.
    let again = post(&s.url("/v1/grasps"), &body).json();
    assert_eq!(again["grasps"][0]["action"], v["grasps"][0]["action"]);
    let other = post(
        &s.url("/v1/grasps"),
        &json!({"object": {"id": "mug/000"}, "instruction": INSTRUCTION, "n": 3, "seed": 8})
            .to_string(),
    )
    .json();
    assert_ne!(other["grasps"][0]["action"], v["grasps"][0]["action"]);
    // The viewer's meshes.
    let m = get(&s.url("/v1/objects/mug%2F000/mesh"));
    assert_eq!(m.status, 200, "{}", m.body);
    let m = m.json();
    let faces = m["faces"].as_array().expect("faces").len();
    assert!(faces > 0 && faces.is_multiple_of(3));
    assert_eq!(m["face_colours"].as_array().expect("colours").len(), faces);
    let hand = get(&s.url("/v1/hand/mesh")).json();
    assert_eq!(hand["links"].as_array().expect("links").len(), links);
    let objects = get(&s.url("/v1/objects")).json();
    assert!(
        objects["objects"]
            .as_array()
            .expect("objects")
            .iter()
            .any(|o| o["id"] == "mug/000")
    );
    let h = get(&s.url("/healthz")).json();
    assert_eq!(h["status"], "ok");
    assert_eq!(h["served"], 3);
}

#[test]
fn malformed_json_and_bad_fields_are_400_naming_the_field() {
    let s = start(|_| {});
    let url = s.url("/v1/grasps");
    let check = |body: &str, status: u16, field: Option<&str>, says: &str| {
        let a = post(&url, body);
        assert_eq!(a.status, status, "{body} -> {}", a.body);
        let v = a.json();
        assert_eq!(v["field"].as_str(), field, "{body} -> {}", a.body);
        let e = v["error"].as_str().expect("error text");
        assert!(e.contains(says), "{body} -> {e:?} should say {says:?}");
    };
    check(
        r#"{"object": {"id": "mug/000"}, "instr"#,
        400,
        None,
        "malformed JSON",
    );
    check("not json at all", 400, None, "malformed JSON");
    check(
        r#"{"object": {"id": "mug/000"}, "instruction": "x", "nn": 2}"#,
        400,
        Some("nn"),
        "unknown field",
    );
    check(
        r#"{"object": {"id": "mug/000"}, "instruction": "pick it up", "n": 0}"#,
        400,
        Some("n"),
        "expected 1 to 64",
    );
    check(
        r#"{"object": {"id": "mug/000"}, "instruction": "pick it up", "n": "two"}"#,
        400,
        Some("n"),
        "invalid type",
    );
    check(
        r#"{"object": {"id": "mug/000"}, "instruction": ""}"#,
        400,
        Some("instruction"),
        "",
    );
    check(
        r#"{"object": {"id": "teapot/999"}, "instruction": "pick it up"}"#,
        404,
        Some("object.id"),
        "GET /v1/objects",
    );
    check(
        r#"{"object": {}, "instruction": "pick it up"}"#,
        400,
        Some("object"),
        "exactly one",
    );
    check(
        r#"{"object": {"mesh": {"format": "obj", "text": "v 0 0 0\n"}}, "instruction": "pick it up"}"#,
        400,
        Some("object.mesh"),
        "no faces",
    );
    check(
        r#"{"object": {"mesh": {"format": "stl", "text": "x"}}, "instruction": "pick it up"}"#,
        400,
        Some("object.mesh.format"),
        "unknown variant",
    );
    let a = get(&s.url("/v1/nothing-here"));
    assert_eq!(a.status, 404);
    assert!(
        a.json()["error"]
            .as_str()
            .expect("error")
            .contains("/openapi.json")
    );
    let a = get(&s.url("/v1/dataset"));
    assert_eq!(a.status, 404);
    assert_eq!(a.json()["field"], "dataset");
    let a = get(&s.url("/v1/objects/teapot%2F999/mesh"));
    assert_eq!(a.status, 404, "{}", a.body);
    assert_eq!(a.json()["field"], "id");
}

#[test]
fn an_oversized_upload_or_body_is_413() {
    let s = start(|c| {
        c.max_body_bytes = 64 << 10;
        c.max_mesh_bytes = 16 << 10;
    });
    let url = s.url("/v1/grasps");
    // A mesh over the mesh limit but inside the body limit: 413 naming the mesh.
    let big_obj = cube_obj().repeat(80);
    assert!(big_obj.len() > 16 << 10 && big_obj.len() < 60 << 10);
    let a = post(
        &url,
        &json!({"object": {"mesh": {"format": "obj", "text": big_obj}}, "instruction": INSTRUCTION})
            .to_string(),
    );
    assert_eq!(a.status, 413, "{}", a.body);
    assert_eq!(a.json()["field"], "object.mesh");
    assert!(a.json()["error"].as_str().expect("error").contains("16384"));
    // A body over the body limit.
    let huge = "x".repeat(100 << 10);
    let a = post(
        &url,
        &json!({"object": {"mesh": {"format": "obj", "text": huge}}, "instruction": INSTRUCTION})
            .to_string(),
    );
    assert_eq!(a.status, 413, "{}", a.body);
    assert!(a.json()["error"].as_str().expect("error").contains("limit"));
    // The service still answers after both.
    assert_eq!(get(&s.url("/healthz")).status, 200);
}

#[test]
fn nan_points_are_400_and_valid_uploads_are_answered() {
    let s = start(|_| {});
    let url = s.url("/v1/grasps");
    let mut points: Vec<serde_json::Value> = (0..40)
        .map(|i| {
            let t = i as f64 * 0.15;
            json!([
                0.03 * t.cos(),
                0.03 * t.sin(),
                0.002 * i as f64,
                0.8,
                0.2,
                0.2
            ])
        })
        .collect();
    // A valid coloured point cloud: 40 points, resampled to the model's 64.
    let a = post(
        &url,
        &json!({"object": {"points": points}, "instruction": INSTRUCTION, "n": 2}).to_string(),
    );
    assert_eq!(a.status, 200, "{}", a.body);
    let v = a.json();
    assert_eq!(v["object"]["source"], "points");
    assert_eq!(v["points"].as_array().expect("points").len(), 64);
    assert!(v["grasps"][0]["metrics"]["penetration_depth_m"].is_null());
    // NaN as JSON sends it (null), and as a bare NaN token.
    points[3] = json!([null, 0.0, 0.0, 0.5, 0.5, 0.5]);
    let a = post(
        &url,
        &json!({"object": {"points": points}, "instruction": INSTRUCTION}).to_string(),
    );
    assert_eq!(a.status, 400, "{}", a.body);
    assert_eq!(a.json()["field"], "object.points[3][0]");
    let a = post(
        &url,
        &format!(
            r#"{{"object": {{"points": [[NaN, 0, 0, 0.5, 0.5, 0.5]]}}, "instruction": "{INSTRUCTION}"}}"#
        ),
    );
    assert_eq!(a.status, 400, "{}", a.body);
    assert!(
        a.json()["error"]
            .as_str()
            .expect("error")
            .contains("malformed JSON")
    );
    // A colour outside [0, 1].
    points[3] = json!([0.0, 0.0, 0.0, 1.5, 0.5, 0.5]);
    let a = post(
        &url,
        &json!({"object": {"points": points}, "instruction": INSTRUCTION}).to_string(),
    );
    assert_eq!(a.status, 400, "{}", a.body);
    assert_eq!(a.json()["field"], "object.points[3][3]");
    // An OBJ with a NaN vertex.
    let nan_obj = cube_obj().replacen("v -0.03 -0.03 -0.03", "v nan -0.03 -0.03", 1);
    assert_ne!(nan_obj, cube_obj());
    let a = post(
        &url,
        &json!({"object": {"mesh": {"format": "obj", "text": nan_obj}}, "instruction": INSTRUCTION})
            .to_string(),
    );
    assert_eq!(a.status, 400, "{}", a.body);
    assert_eq!(a.json()["field"], "object.mesh");
    // The closed cube as base64: answered, with a penetration depth (a closed solid).
    use base64::Engine;
    let b64 = base64::engine::general_purpose::STANDARD.encode(cube_obj());
    let a = post(
        &url,
        &json!({"object": {"mesh": {"format": "obj", "base64": b64, "name": "cube"}}, "instruction": INSTRUCTION, "n": 1})
            .to_string(),
    );
    assert_eq!(a.status, 200, "{}", a.body);
    let v = a.json();
    assert_eq!(v["object"]["id"], "cube");
    assert!(
        v["grasps"][0]["metrics"]["penetration_depth_m"]
            .as_f64()
            .expect("depth")
            >= 0.0
    );
}

#[test]
fn fifty_concurrent_requests_are_all_answered_200_or_429_and_none_is_lost() {
    let s = start(|c| {
        c.max_concurrency = 2;
        c.queue = 6;
    });
    let url = s.url("/v1/grasps");
    let body = json!({"object": {"id": "mug/000"}, "instruction": INSTRUCTION, "n": 2}).to_string();
    // Warm the object cache so every request does the same work.
    assert_eq!(post(&url, &body).status, 200);
    let barrier = std::sync::Barrier::new(50);
    let statuses: Vec<u16> = std::thread::scope(|sc| {
        let hs: Vec<_> = (0..50)
            .map(|_| {
                sc.spawn(|| {
                    barrier.wait();
                    post(&url, &body).status
                })
            })
            .collect();
        hs.into_iter().map(|h| h.join().expect("client")).collect()
    });
    let ok = statuses.iter().filter(|s| **s == 200).count();
    let busy = statuses.iter().filter(|s| **s == 429).count();
    assert_eq!(ok + busy, 50, "every answer is 200 or 429: {statuses:?}");
    assert!(ok >= 8, "at least running + queued requests succeed: {ok}");
    let h = get(&s.url("/healthz")).json();
    assert_eq!(h["served"].as_u64(), Some(ok as u64 + 1));
    assert_eq!(h["rejected"].as_u64(), Some(busy as u64));
    assert_eq!(h["admitted"].as_u64(), Some(0), "no request left behind");
}

#[test]
fn a_request_past_the_time_limit_is_503_or_504() {
    let s = start(|c| c.request_timeout = std::time::Duration::from_millis(1));
    let a = post(
        &s.url("/v1/grasps"),
        &json!({"object": {"id": "mug/000"}, "instruction": INSTRUCTION, "n": 4}).to_string(),
    );
    assert!(
        a.status == 503 || a.status == 504,
        "{} {}",
        a.status,
        a.body
    );
    assert!(
        a.json()["error"]
            .as_str()
            .expect("error")
            .contains("time limit")
    );
}

#[test]
fn openapi_lists_every_route_and_the_viewer_is_served() {
    let s = start(|_| {});
    let doc = get(&s.url("/openapi.json")).json();
    assert!(doc["openapi"].as_str().expect("version").starts_with("3."));
    let paths = doc["paths"].as_object().expect("paths");
    for (method, path) in odg_serve::ROUTES {
        assert!(
            paths.get(*path).and_then(|p| p.get(*method)).is_some(),
            "{method} {path} missing from /openapi.json"
        );
        // Every route exists (GET routes answer something other than the unknown-route 404).
        if *method == "get" {
            let concrete = path.replace("{id}", "mug%2F000").replace("{index}", "0");
            let a = get(&s.url(&concrete));
            assert!(!a.body.contains("no route"), "{concrete}: {}", a.body);
        }
    }
    assert_eq!(
        paths.len(),
        odg_serve::ROUTES.len(),
        "no undocumented extra paths"
    );
    let page = get(&s.url("/"));
    assert_eq!(page.status, 200);
    assert!(page.body.contains("<canvas") || page.body.contains("type=\"module\""));
    let script = page
        .body
        .split("src=\"./")
        .nth(1)
        .and_then(|r| r.split('"').next())
        .expect("the page loads a script");
    let js = get(&s.url(&format!("/{script}")));
    assert_eq!(js.status, 200);
    assert!(
        js.body.contains("__odg"),
        "the bundle exposes the page state"
    );
}
