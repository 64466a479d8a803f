//! DexGraspBench's grasp `.npy` files: `np.save(path, dict)` of
//! `{obj_path: str, obj_scale: float, obj_pose: (7,), pregrasp_qpos: (29,), grasp_qpos: (29,),
//! squeeze_qpos: (29,)}` (BODex writes float32 qpos and float64 pose/scale).
//!
//! What is supported, precisely:
//! - the NPY container, versions 1.0, 2.0 and 3.0, with a 0-d array of dtype `|O` (the
//!   pickled dict) — see [`pickle`] for the opcodes and the four callables the unpickler
//!   accepts;
//! - dict values that are `str`, Python/NumPy floats, ints and bools, `None`, lists, and NumPy
//!   arrays of float/int/bool dtypes (any byte order, C order); other keys are kept in
//!   [`GraspNpy::extra`];
//! - writing: NPY 1.0, protocol 3, the six keys (arrays as `<f8`) plus any extra values.

pub mod pickle;

use crate::error::DgbError;
use crate::record::{GraspRecord, try_record};
use pickle::PyValue;
use std::path::{Path, PathBuf};

const MAGIC: &[u8] = b"\x93NUMPY";

/// The content of one DexGraspBench grasp `.npy`, as stored.
#[derive(Clone, Debug, PartialEq)]
pub struct GraspNpy {
    /// `obj_path` as stored (often relative to the DexGraspBench checkout,
    /// e.g. `assets/example_object/<id>`).
    pub obj_path: String,
    /// `obj_scale`.
    pub obj_scale: f64,
    /// `obj_pose`, `[x y z qw qx qy qz]`.
    pub obj_pose: Vec<f64>,
    /// `pregrasp_qpos` (29).
    pub pregrasp_qpos: Vec<f64>,
    /// `grasp_qpos` (29).
    pub grasp_qpos: Vec<f64>,
    /// `squeeze_qpos` (29).
    pub squeeze_qpos: Vec<f64>,
    /// Any other keys (an evaluated file adds `succ_flag`, `delta_pos`, ...), in file order.
    pub extra: Vec<(String, PyValue)>,
}

/// Splits an NPY file into (header dict text, payload).
fn split_npy<'a>(bytes: &'a [u8], path: &Path) -> Result<(String, &'a [u8]), DgbError> {
    let bad = |reason: String| DgbError::Npy {
        path: path.display().to_string(),
        reason,
    };
    if bytes.len() < 10 || &bytes[..6] != MAGIC {
        return Err(bad("missing the \\x93NUMPY magic".into()));
    }
    let (hlen, start) = match bytes[6] {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10),
        2 | 3 if bytes.len() >= 12 => (
            u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes")) as usize,
            12,
        ),
        v => {
            return Err(bad(format!(
                "NPY version {v}.{} is not supported (1.0, 2.0, 3.0)",
                bytes[7]
            )));
        }
    };
    if bytes.len() < start + hlen {
        return Err(bad("the header runs past the end of the file".into()));
    }
    let header = String::from_utf8_lossy(&bytes[start..start + hlen]).into_owned();
    Ok((header, &bytes[start + hlen..]))
}

/// Reads the value of `'key':` in an NPY header dict literal (the raw text up to the next
/// top-level comma).
fn header_field<'a>(header: &'a str, key: &str) -> Option<&'a str> {
    let k = format!("'{key}':");
    let at = header.find(&k)? + k.len();
    let rest = header[at..].trim_start();
    let mut depth = 0i32;
    for (i, c) in rest.char_indices() {
        match c {
            '(' | '[' => depth += 1,
            ')' | ']' => depth -= 1,
            ',' | '}' if depth == 0 => return Some(rest[..i].trim()),
            _ => {}
        }
    }
    None
}

impl GraspNpy {
    /// Reads a DexGraspBench grasp `.npy`. Errors name the file and the part that is wrong.
    pub fn try_read(path: &Path) -> Result<Self, DgbError> {
        let bytes = std::fs::read(path).map_err(|e| DgbError::io(path, e))?;
        Self::try_from_bytes(&bytes, path)
    }

    /// Parses the bytes of a grasp `.npy`; `path` names it in errors.
    pub fn try_from_bytes(bytes: &[u8], path: &Path) -> Result<Self, DgbError> {
        let bad = |reason: String| DgbError::Npy {
            path: path.display().to_string(),
            reason,
        };
        let (header, payload) = split_npy(bytes, path)?;
        let descr = header_field(&header, "descr")
            .ok_or_else(|| bad(format!("header has no 'descr': {header:?}")))?;
        if descr != "'|O'" {
            return Err(bad(format!(
                "dtype {descr} is not a pickled object (expected '|O', a saved dict)"
            )));
        }
        let shape =
            header_field(&header, "shape").ok_or_else(|| bad("header has no 'shape'".into()))?;
        if shape != "()" {
            return Err(bad(format!(
                "shape {shape} is not () (expected one saved dict)"
            )));
        }
        let value = pickle::unpickle(payload).map_err(|reason| DgbError::Pickle {
            path: path.display().to_string(),
            reason,
        })?;
        let PyValue::Dict(items) = value else {
            return Err(bad("the pickled object is not a dict".into()));
        };
        let mut out = GraspNpy {
            obj_path: String::new(),
            obj_scale: f64::NAN,
            obj_pose: Vec::new(),
            pregrasp_qpos: Vec::new(),
            grasp_qpos: Vec::new(),
            squeeze_qpos: Vec::new(),
            extra: Vec::new(),
        };
        let mut seen = [false; 6];
        for (k, v) in items {
            let vector = |v: &PyValue| match v {
                PyValue::Array { shape, data, .. } if shape.len() == 1 => Ok(data.clone()),
                PyValue::List(l) => l
                    .iter()
                    .map(|x| match x {
                        PyValue::Float(f) => Ok(*f),
                        PyValue::Int(i) => Ok(*i as f64),
                        _ => Err(bad(format!("`{k}` holds a non-number"))),
                    })
                    .collect(),
                other => Err(bad(format!("`{k}` is not a 1-D array ({})", kind(other)))),
            };
            match k.as_str() {
                "obj_path" => {
                    let PyValue::Str(s) = &v else {
                        return Err(bad(format!("`obj_path` is not a string ({})", kind(&v))));
                    };
                    out.obj_path = s.clone();
                    seen[0] = true;
                }
                "obj_scale" => {
                    out.obj_scale = match &v {
                        PyValue::Float(f) => *f,
                        PyValue::Int(i) => *i as f64,
                        PyValue::Array { data, .. } if data.len() == 1 => data[0],
                        other => {
                            return Err(bad(format!(
                                "`obj_scale` is not a number ({})",
                                kind(other)
                            )));
                        }
                    };
                    seen[1] = true;
                }
                "obj_pose" => (out.obj_pose, seen[2]) = (vector(&v)?, true),
                "pregrasp_qpos" => (out.pregrasp_qpos, seen[3]) = (vector(&v)?, true),
                "grasp_qpos" => (out.grasp_qpos, seen[4]) = (vector(&v)?, true),
                "squeeze_qpos" => (out.squeeze_qpos, seen[5]) = (vector(&v)?, true),
                _ => out.extra.push((k, v)),
            }
        }
        let names = [
            "obj_path",
            "obj_scale",
            "obj_pose",
            "pregrasp_qpos",
            "grasp_qpos",
            "squeeze_qpos",
        ];
        if let Some(i) = seen.iter().position(|s| !s) {
            return Err(bad(format!("the dict has no `{}`", names[i])));
        }
        Ok(out)
    }

    /// Writes the file (NPY 1.0, pickle protocol 3; arrays as `<f8`), via a temporary file.
    pub fn write(&self, path: &Path) -> Result<(), DgbError> {
        let arr = |v: &[f64]| PyValue::Array {
            shape: vec![v.len()],
            dtype: "f8".into(),
            data: v.to_vec(),
        };
        let mut items = vec![
            ("obj_path".to_string(), PyValue::Str(self.obj_path.clone())),
            ("obj_scale".to_string(), PyValue::Float(self.obj_scale)),
            ("obj_pose".to_string(), arr(&self.obj_pose)),
            ("pregrasp_qpos".to_string(), arr(&self.pregrasp_qpos)),
            ("grasp_qpos".to_string(), arr(&self.grasp_qpos)),
            ("squeeze_qpos".to_string(), arr(&self.squeeze_qpos)),
        ];
        items.extend(self.extra.iter().cloned());
        let payload = pickle::pickle_object_scalar(&PyValue::Dict(items));
        let mut header = "{'descr': '|O', 'fortran_order': False, 'shape': (), }".to_string();
        // Pad so that magic + version + length + header + '\n' is a multiple of 64.
        while (10 + header.len() + 1) % 64 != 0 {
            header.push(' ');
        }
        header.push('\n');
        let mut bytes = Vec::with_capacity(10 + header.len() + payload.len());
        bytes.extend_from_slice(MAGIC);
        bytes.extend_from_slice(&[1, 0]);
        bytes.extend_from_slice(&(header.len() as u16).to_le_bytes());
        bytes.extend_from_slice(header.as_bytes());
        bytes.extend_from_slice(&payload);
        let tmp = path.with_extension("npy.part");
        std::fs::write(&tmp, &bytes).map_err(|e| DgbError::io(&tmp, e))?;
        std::fs::rename(&tmp, path).map_err(|e| DgbError::io(path, e))
    }

    /// Validates into a [`GraspRecord`]. The object folder is `objects_dir/<last component of
    /// obj_path>` when `objects_dir` is given (DexGraspBench stores checkout-relative paths),
    /// else `obj_path` itself.
    pub fn try_to_record(
        &self,
        id: &str,
        objects_dir: Option<&Path>,
    ) -> Result<GraspRecord, DgbError> {
        let stored = PathBuf::from(&self.obj_path);
        let obj_path = match (objects_dir, stored.file_name()) {
            (Some(d), Some(name)) => d.join(name),
            _ => stored,
        };
        try_record(
            id.into(),
            obj_path,
            self.obj_scale,
            &self.obj_pose,
            &self.pregrasp_qpos,
            &self.grasp_qpos,
            &self.squeeze_qpos,
        )
    }

    /// The stored form of a record (`obj_path` as given).
    pub fn from_record(r: &GraspRecord, obj_path: &str) -> Self {
        GraspNpy {
            obj_path: obj_path.into(),
            obj_scale: r.obj_scale,
            obj_pose: r.obj_pose.to_vec(),
            pregrasp_qpos: r.pregrasp_qpos.to_vec(),
            grasp_qpos: r.grasp_qpos.to_vec(),
            squeeze_qpos: r.squeeze_qpos.to_vec(),
            extra: Vec::new(),
        }
    }
}

fn kind(v: &PyValue) -> &'static str {
    match v {
        PyValue::None => "None",
        PyValue::Bool(_) => "a bool",
        PyValue::Int(_) => "an int",
        PyValue::Float(_) => "a float",
        PyValue::Str(_) => "a string",
        PyValue::Bytes(_) => "bytes",
        PyValue::List(_) => "a list",
        PyValue::Dict(_) => "a dict",
        PyValue::Array { .. } => "an array",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fixture_dir() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
    }

    /// `tests/fixtures/numpy_grasp.npy` was written by real NumPy (`scripts/dexgraspbench_npy_fixture.py`)
    /// with float32 qpos, float64 pose and a NumPy float64 scale, like BODex's files.
    #[test]
    fn reads_a_file_written_by_numpy() {
        let p = fixture_dir().join("numpy_grasp.npy");
        let g = GraspNpy::try_read(&p).unwrap();
        assert_eq!(
            g.obj_path,
            "assets/example_object/core_bottle_523cddb320608c09a37f3fc191551700"
        );
        assert_eq!(g.obj_scale, 0.06);
        assert_eq!(g.obj_pose, vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
        assert_eq!(g.pregrasp_qpos.len(), 29);
        // float32 values survive exactly (the generator used k/64, exact in float32).
        for (k, v) in g.grasp_qpos.iter().enumerate() {
            assert_eq!(
                *v,
                if k == 3 {
                    1.0
                } else if (4..7).contains(&k) {
                    0.0
                } else {
                    k as f64 / 64.0
                },
                "entry {k}"
            );
        }
        assert_eq!(g.squeeze_qpos[7], g.grasp_qpos[7] + 0.125);
        assert_eq!(g.extra.len(), 1, "{:?}", g.extra);
        assert_eq!(g.extra[0].0, "note");
        let r = g
            .try_to_record("fixture", Some(Path::new("/objects")))
            .unwrap();
        assert_eq!(
            r.obj_path,
            PathBuf::from("/objects/core_bottle_523cddb320608c09a37f3fc191551700")
        );
    }

    #[test]
    fn write_then_read_round_trips() {
        let p = fixture_dir().join("numpy_grasp.npy");
        let g = GraspNpy::try_read(&p).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("0.npy");
        g.write(&out).unwrap();
        let back = GraspNpy::try_read(&out).unwrap();
        assert_eq!(back, g);
        let bytes = std::fs::read(&out).unwrap();
        let hlen = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        assert_eq!((10 + hlen) % 64, 0, "NPY header alignment");
    }

    #[test]
    fn wrong_files_are_named() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("x.npy");
        std::fs::write(&p, b"hello").unwrap();
        let e = GraspNpy::try_read(&p).unwrap_err().to_string();
        assert!(e.contains("x.npy") && e.contains("magic"), "{e}");
        // A plain float array, not a dict.
        let mut b = MAGIC.to_vec();
        let h = "{'descr': '<f8', 'fortran_order': False, 'shape': (3,), }          \n";
        b.extend_from_slice(&[1, 0]);
        b.extend_from_slice(&(h.len() as u16).to_le_bytes());
        b.extend_from_slice(h.as_bytes());
        b.extend_from_slice(&[0; 24]);
        std::fs::write(&p, &b).unwrap();
        let e = GraspNpy::try_read(&p).unwrap_err().to_string();
        assert!(e.contains("'<f8'") && e.contains("dict"), "{e}");
        // A dict that lacks a key.
        let g = GraspNpy::try_read(&fixture_dir().join("numpy_grasp.npy")).unwrap();
        let payload = pickle::pickle_object_scalar(&PyValue::Dict(vec![(
            "obj_path".into(),
            PyValue::Str(g.obj_path),
        )]));
        let mut b = MAGIC.to_vec();
        let h = "{'descr': '|O', 'fortran_order': False, 'shape': (), }\n";
        b.extend_from_slice(&[1, 0]);
        b.extend_from_slice(&(h.len() as u16).to_le_bytes());
        b.extend_from_slice(h.as_bytes());
        b.extend_from_slice(&payload);
        std::fs::write(&p, &b).unwrap();
        let e = GraspNpy::try_read(&p).unwrap_err().to_string();
        assert!(e.contains("obj_scale"), "{e}");
    }
}
