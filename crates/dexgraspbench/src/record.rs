//! DexGraspBench grasp records: the peer-example JSONL (one grasp a line, with the peer's
//! verdict) and the in-memory form shared with the `.npy` dict layout (see [`crate::npy`]).
//!
//! A record's three hand configurations are 29-number qpos vectors (see [`crate::qpos`]):
//! root position (m) and `wxyz` quaternion of the hand's root frame, then 22 finger joints
//! (rad). DexGraspBench puts them straight into MuJoCo's world frame, in which the object sits
//! at `obj_pose` (`xyz wxyz`, identity in the example data).

use crate::error::DgbError;
use crate::qpos::QPOS_DIM;
use serde::{Deserialize, Serialize};
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};

/// The peer's verdict on one grasp, as the example JSONL stores it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PeerVerdict {
    /// The object stayed within 5 cm and 15° under all six forces.
    pub success: bool,
    /// Object displacement at the end of the last simulated direction, metres (100 when the
    /// initial-penetration check rejected the grasp).
    pub delta_pos_m: f64,
    /// Object rotation at the end of the last simulated direction, degrees (100 likewise).
    pub delta_angle_deg: f64,
    /// Deepest hand–object penetration at the grasp pose, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hand_object_penetration_m: Option<f64>,
    /// Deepest hand self-penetration at the grasp pose, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub self_penetration_m: Option<f64>,
    /// Hand bodies within 2 mm of the object at the grasp pose.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact_num: Option<u32>,
    /// Mean over fingers of the closest finger–object distance (clamped at 0), metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact_dist_m: Option<f64>,
}

/// One line of the peer-example `grasps.jsonl`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JsonlRecord {
    /// `<object>/<scale_pose>/<index>`, the path of the grasp's `.npy` below `graspdata/`.
    pub id: String,
    /// Object folder name below `objects/`.
    pub object: String,
    /// Factor from the unit-normalised object frame to metres.
    pub obj_scale: f64,
    /// Object pose in the world, `[x, y, z, qw, qx, qy, qz]`.
    pub obj_pose_xyz_wxyz: Vec<f64>,
    /// 29-number qpos before closing.
    pub pregrasp_qpos: Vec<f64>,
    /// 29-number qpos at the grasp.
    pub grasp_qpos: Vec<f64>,
    /// 29-number qpos of the squeeze target.
    pub squeeze_qpos: Vec<f64>,
    /// The peer's verdict, when the record came from its evaluation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dexgraspbench: Option<PeerVerdict>,
}

/// A validated grasp record (the content of one DexGraspBench grasp `.npy`).
#[derive(Clone, Debug, PartialEq)]
pub struct GraspRecord {
    /// A name for messages and reports (the JSONL `id`, or the `.npy` path).
    pub id: String,
    /// The object folder (`obj_path` of the `.npy`): holds `urdf/meshes/convex_piece_*.obj`
    /// and `info/simplified.json`.
    pub obj_path: PathBuf,
    /// Factor from the unit-normalised object frame to metres (> 0).
    pub obj_scale: f64,
    /// Object pose in the world, `[x, y, z, qw, qx, qy, qz]`.
    pub obj_pose: [f64; 7],
    /// Hand qpos before closing.
    pub pregrasp_qpos: [f64; QPOS_DIM],
    /// Hand qpos at the grasp.
    pub grasp_qpos: [f64; QPOS_DIM],
    /// Hand qpos of the squeeze target.
    pub squeeze_qpos: [f64; QPOS_DIM],
}

impl GraspRecord {
    /// The object folder's name (the last path component), used to group results.
    pub fn object_name(&self) -> String {
        self.obj_path
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| self.obj_path.display().to_string())
    }
}

/// Checks a numeric vector's length and finiteness and returns it as an array.
pub(crate) fn try_fixed<const N: usize>(
    values: &[f64],
    what: &str,
    field: &str,
) -> Result<[f64; N], DgbError> {
    let bad = |reason: String| DgbError::BadField {
        what: what.into(),
        field: field.into(),
        reason,
    };
    if values.len() != N {
        return Err(bad(format!("expected {N} numbers, got {}", values.len())));
    }
    if let Some((i, v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(bad(format!("entry {i} is not finite ({v})")));
    }
    let mut out = [0.0; N];
    out.copy_from_slice(values);
    Ok(out)
}

/// Rejects a (near) zero quaternion at `values[offset..offset + 4]`.
pub(crate) fn check_quat(
    values: &[f64],
    offset: usize,
    what: &str,
    field: &str,
) -> Result<(), DgbError> {
    let n = values[offset..offset + 4]
        .iter()
        .map(|v| v * v)
        .sum::<f64>()
        .sqrt();
    if n < 1e-9 {
        return Err(DgbError::BadField {
            what: what.into(),
            field: field.into(),
            reason: format!("the quaternion at entries {offset}..{} is zero", offset + 4),
        });
    }
    Ok(())
}

/// Validates the raw fields of a record (shared by the JSONL and `.npy` readers).
pub(crate) fn try_record(
    id: String,
    obj_path: PathBuf,
    obj_scale: f64,
    obj_pose: &[f64],
    pregrasp: &[f64],
    grasp: &[f64],
    squeeze: &[f64],
) -> Result<GraspRecord, DgbError> {
    if !(obj_scale.is_finite() && obj_scale > 0.0) {
        return Err(DgbError::BadField {
            what: id,
            field: "obj_scale".into(),
            reason: format!("{obj_scale} is not a positive number"),
        });
    }
    let obj_pose: [f64; 7] = try_fixed(obj_pose, &id, "obj_pose")?;
    check_quat(&obj_pose, 3, &id, "obj_pose")?;
    let mut qs = [[0.0; QPOS_DIM]; 3];
    for (k, (field, v)) in [
        ("pregrasp_qpos", pregrasp),
        ("grasp_qpos", grasp),
        ("squeeze_qpos", squeeze),
    ]
    .into_iter()
    .enumerate()
    {
        qs[k] = try_fixed(v, &id, field)?;
        check_quat(&qs[k], 3, &id, field)?;
    }
    Ok(GraspRecord {
        id,
        obj_path,
        obj_scale,
        obj_pose,
        pregrasp_qpos: qs[0],
        grasp_qpos: qs[1],
        squeeze_qpos: qs[2],
    })
}

impl JsonlRecord {
    /// Validates the record; `objects_dir` is the folder holding `<object>/`.
    pub fn try_to_record(&self, objects_dir: &Path) -> Result<GraspRecord, DgbError> {
        try_record(
            self.id.clone(),
            objects_dir.join(&self.object),
            self.obj_scale,
            &self.obj_pose_xyz_wxyz,
            &self.pregrasp_qpos,
            &self.grasp_qpos,
            &self.squeeze_qpos,
        )
    }

    /// The JSONL form of a record (object = the last component of `obj_path`).
    pub fn from_record(record: &GraspRecord, verdict: Option<PeerVerdict>) -> Self {
        JsonlRecord {
            id: record.id.clone(),
            object: record.object_name(),
            obj_scale: record.obj_scale,
            obj_pose_xyz_wxyz: record.obj_pose.to_vec(),
            pregrasp_qpos: record.pregrasp_qpos.to_vec(),
            grasp_qpos: record.grasp_qpos.to_vec(),
            squeeze_qpos: record.squeeze_qpos.to_vec(),
            dexgraspbench: verdict,
        }
    }
}

/// Reads every non-empty line of a JSONL file. Errors name the file and line.
pub fn read_jsonl(path: &Path) -> Result<Vec<JsonlRecord>, DgbError> {
    let file = std::fs::File::open(path).map_err(|e| DgbError::io(path, e))?;
    let mut out = Vec::new();
    for (i, line) in std::io::BufReader::new(file).lines().enumerate() {
        let line = line.map_err(|e| DgbError::io(path, e))?;
        if line.trim().is_empty() {
            continue;
        }
        let rec: JsonlRecord = serde_json::from_str(&line).map_err(|e| DgbError::JsonLine {
            path: path.display().to_string(),
            line: i + 1,
            reason: e.to_string(),
        })?;
        out.push(rec);
    }
    if out.is_empty() {
        return Err(DgbError::JsonLine {
            path: path.display().to_string(),
            line: 0,
            reason: "no records in the file".into(),
        });
    }
    Ok(out)
}

/// Writes records one a line (via a temporary file, then rename).
pub fn write_jsonl(path: &Path, records: &[JsonlRecord]) -> Result<(), DgbError> {
    let tmp = path.with_extension("jsonl.part");
    {
        let file = std::fs::File::create(&tmp).map_err(|e| DgbError::io(&tmp, e))?;
        let mut w = std::io::BufWriter::new(file);
        for r in records {
            let s = serde_json::to_string(r).expect("a JsonlRecord always serialises");
            writeln!(w, "{s}").map_err(|e| DgbError::io(&tmp, e))?;
        }
        w.flush().map_err(|e| DgbError::io(&tmp, e))?;
    }
    std::fs::rename(&tmp, path).map_err(|e| DgbError::io(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn qpos() -> Vec<f64> {
        let mut q = vec![0.1; QPOS_DIM];
        q[3..7].copy_from_slice(&[1.0, 0.0, 0.0, 0.0]);
        q
    }

    fn rec() -> JsonlRecord {
        JsonlRecord {
            id: "obj/scale006_pose000/0".into(),
            object: "obj".into(),
            obj_scale: 0.06,
            obj_pose_xyz_wxyz: vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
            pregrasp_qpos: qpos(),
            grasp_qpos: qpos(),
            squeeze_qpos: qpos(),
            dexgraspbench: Some(PeerVerdict {
                success: true,
                delta_pos_m: 0.003,
                delta_angle_deg: 7.0,
                hand_object_penetration_m: None,
                self_penetration_m: Some(0.001),
                contact_num: Some(7),
                contact_dist_m: None,
            }),
        }
    }

    #[test]
    fn jsonl_round_trip_keeps_every_field() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("g.jsonl");
        let r = rec();
        write_jsonl(&p, &[r.clone(), r.clone()]).unwrap();
        let back = read_jsonl(&p).unwrap();
        assert_eq!(back, vec![r.clone(), r]);
    }

    #[test]
    fn bad_lines_name_file_line_and_field() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("g.jsonl");
        let good = serde_json::to_string(&rec()).unwrap();
        std::fs::write(&p, format!("{good}\n{{\"id\": 1}}\n")).unwrap();
        let e = read_jsonl(&p).unwrap_err().to_string();
        assert!(e.contains("g.jsonl") && e.contains("line 2"), "{e}");

        let mut r = rec();
        r.grasp_qpos.pop();
        let e = r
            .try_to_record(Path::new("objects"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("grasp_qpos") && e.contains("expected 29") && e.contains("got 28"),
            "{e}"
        );
        let mut r = rec();
        r.pregrasp_qpos[3..7].copy_from_slice(&[0.0; 4]);
        let e = r
            .try_to_record(Path::new("objects"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("pregrasp_qpos") && e.contains("zero"), "{e}");
        let mut r = rec();
        r.obj_scale = -1.0;
        assert!(
            r.try_to_record(Path::new("o"))
                .unwrap_err()
                .to_string()
                .contains("obj_scale")
        );
        let mut r = rec();
        r.squeeze_qpos[10] = f64::NAN;
        let e = r.try_to_record(Path::new("o")).unwrap_err().to_string();
        assert!(e.contains("squeeze_qpos") && e.contains("entry 10"), "{e}");
    }

    #[test]
    fn empty_file_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("e.jsonl");
        std::fs::write(&p, "\n\n").unwrap();
        assert!(
            read_jsonl(&p)
                .unwrap_err()
                .to_string()
                .contains("no records")
        );
    }
}
