//! The OpenAPI 3 document served at `/openapi.json`, written by hand next to the routes
//! (`routes::ROUTES`; a test checks that both list the same paths).

use serde_json::{Value, json};

fn error_response(description: &str) -> Value {
    json!({
        "description": description,
        "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Error"}}}
    })
}

fn json_ok(description: &str, schema: Value) -> Value {
    json!({"description": description, "content": {"application/json": {"schema": schema}}})
}

/// The document.
pub fn document() -> Value {
    json!({
        "openapi": "3.0.3",
        "info": {
            "title": "opendexgrasp serve",
            "version": env!("CARGO_PKG_VERSION"),
            "description": "Task-oriented dexterous grasps from an OpenDexGrasp checkpoint: object + instruction -> Shadow Hand grasps and a per-point affordance map. See docs/SERVE.md."
        },
        "paths": {
            "/healthz": {"get": {
                "summary": "Liveness and load: model, limits, requests admitted, served, refused.",
                "responses": {"200": json_ok("The service is up.", json!({"type": "object"}))}
            }},
            "/openapi.json": {"get": {
                "summary": "This document.",
                "responses": {"200": json_ok("OpenAPI 3 document.", json!({"type": "object"}))}
            }},
            "/v1/grasps": {"post": {
                "summary": "Generate grasps for an object and an instruction.",
                "requestBody": {"required": true, "content": {"application/json": {"schema": {"$ref": "#/components/schemas/GraspRequest"}}}},
                "responses": {
                    "200": json_ok("The grasps and the affordance.", json!({"$ref": "#/components/schemas/GraspResponse"})),
                    "400": error_response("Malformed JSON or an invalid field (named in `field`)."),
                    "404": error_response("Unknown built-in object id (field object.id)."),
                    "413": error_response("Request body, mesh upload or point cloud over the limit."),
                    "429": error_response("Every inference slot and queue place is taken; retry (Retry-After)."),
                    "503": error_response("Waited the whole time limit for an inference slot."),
                    "504": error_response("Inference ran past the time limit."),
                    "500": error_response("A fault of the service.")
                }
            }},
            "/v1/objects": {"get": {
                "summary": "The built-in object pool.",
                "responses": {"200": json_ok("Ids, categories, splits, sizes.", json!({
                    "type": "object",
                    "properties": {"objects": {"type": "array", "items": {"$ref": "#/components/schemas/ObjectEntry"}}}
                }))}
            }},
            "/v1/objects/{id}/mesh": {"get": {
                "summary": "A built-in object's mesh with part colours (object frame, metres). The id's slash is sent as %2F.",
                "parameters": [{"name": "id", "in": "path", "required": true, "schema": {"type": "string"}, "example": "mug%2F000"}],
                "responses": {
                    "200": json_ok("The mesh.", json!({"$ref": "#/components/schemas/Mesh"})),
                    "404": error_response("Unknown id.")
                }
            }},
            "/v1/hand/mesh": {"get": {
                "summary": "The Shadow Hand's link meshes in their link frames (fetch once; pose them with a grasp's link_poses).",
                "responses": {"200": json_ok("Links in the order of every answer's `links`.", json!({
                    "type": "object",
                    "properties": {"frame": {"type": "string"}, "links": {"type": "array", "items": {"$ref": "#/components/schemas/Mesh"}}}
                }))}
            }},
            "/v1/dataset": {"get": {
                "summary": "Rows of the dataset given with --dataset: grasps with descriptions and instructions.",
                "responses": {
                    "200": json_ok("Row summaries.", json!({"type": "object"})),
                    "404": error_response("No dataset was given at start.")
                }
            }},
            "/v1/dataset/{index}": {"get": {
                "summary": "One dataset row with its hand link poses and object points.",
                "parameters": [{"name": "index", "in": "path", "required": true, "schema": {"type": "integer", "minimum": 0}}],
                "responses": {
                    "200": json_ok("The row.", json!({"type": "object"})),
                    "400": error_response("Not an integer."),
                    "404": error_response("No dataset, or no such row.")
                }
            }}
        },
        "components": {"schemas": {
            "Error": {"type": "object", "required": ["error", "field"], "properties": {
                "error": {"type": "string", "description": "What went wrong and what was expected."},
                "field": {"type": "string", "nullable": true, "description": "JSON path of the field it is about, e.g. object.points[3][0]."}
            }},
            "GraspRequest": {"type": "object", "required": ["object", "instruction"], "additionalProperties": false, "properties": {
                "object": {"$ref": "#/components/schemas/ObjectSpec"},
                "views": {"type": "object", "description": "Base64 PNGs at the model's view size; default rendered.", "required": ["front", "side", "top"], "properties": {
                    "front": {"type": "string"}, "side": {"type": "string"}, "top": {"type": "string"}
                }},
                "instruction": {"type": "string", "example": "pour water from the mug"},
                "n": {"type": "integer", "minimum": 1, "default": 8},
                "seed": {"type": "integer", "minimum": 0, "default": 0},
                "squeeze": {"type": "boolean", "default": false}
            }},
            "ObjectSpec": {"type": "object", "description": "Exactly one of id, mesh, points.", "additionalProperties": false, "properties": {
                "id": {"type": "string", "example": "mug/000"},
                "mesh": {"type": "object", "required": ["format"], "properties": {
                    "format": {"type": "string", "enum": ["obj", "ply"]},
                    "text": {"type": "string"},
                    "base64": {"type": "string"},
                    "name": {"type": "string"}
                }},
                "points": {"type": "array", "items": {"type": "array", "minItems": 6, "maxItems": 6, "items": {"type": "number"}},
                    "description": "[x, y, z, r, g, b]: metres (object frame), colours in [0, 1]."}
            }},
            "GraspResponse": {"type": "object", "properties": {
                "format": {"type": "string"},
                "object": {"type": "object"},
                "instruction": {"type": "string"},
                "seed": {"type": "integer"},
                "squeezed": {"type": "boolean"},
                "frame": {"type": "string"},
                "model_seconds": {"type": "number"},
                "points": {"type": "array", "items": {"type": "array", "items": {"type": "number"}}},
                "affordance": {"type": "array", "items": {"type": "number"}},
                "links": {"type": "array", "items": {"type": "string"}},
                "grasps": {"type": "array", "items": {"$ref": "#/components/schemas/Grasp"}}
            }},
            "Grasp": {"type": "object", "properties": {
                "action": {"type": "array", "items": {"type": "number"}, "description": "31-D [t 3 (m), rot6d 6, q 22 (rad)], object frame."},
                "qpos": {"type": "array", "items": {"type": "number"}},
                "link_poses": {"type": "array", "items": {"$ref": "#/components/schemas/Pose"}},
                "metrics": {"type": "object", "properties": {
                    "penetration_depth_m": {"type": "number", "nullable": true},
                    "hand_points_inside": {"type": "integer", "nullable": true},
                    "contact_points": {"type": "integer"},
                    "mean_affordance_at_contacts": {"type": "number", "nullable": true},
                    "joint_limit_excess_rad": {"type": "number"}
                }}
            }},
            "Pose": {"type": "object", "properties": {
                "translation_m": {"type": "array", "items": {"type": "number"}},
                "rotation_wxyz": {"type": "array", "items": {"type": "number"}}
            }},
            "ObjectEntry": {"type": "object", "properties": {
                "id": {"type": "string"}, "category": {"type": "string"}, "split": {"type": "string"}, "max_diagonal_m": {"type": "number"}
            }},
            "Mesh": {"type": "object", "properties": {
                "name": {"type": "string"},
                "vertices": {"type": "array", "items": {"type": "number"}},
                "faces": {"type": "array", "items": {"type": "integer"}},
                "face_colours": {"type": "array", "items": {"type": "integer"}}
            }}
        }}
    })
}
