//! Wavefront OBJ: `v x y z [...]` and `f a b c ...` (indices `a`, `a/t`, `a//n`, `a/t/n`,
//! negative = relative to the end). Polygons are fan-triangulated. `g <name>` starts a named
//! group; when the file has any `g` line, the groups become part labels (faces before the
//! first `g` go to a part named `"default"`). Everything else (`vt`, `vn`, `o`, `usemtl`,
//! `mtllib`, `s`, `l`, comments) is ignored.

use super::{LoadedMesh, finish_mesh, write_atomically};
use crate::error::GeomError;
use crate::parts::PartLabels;
use odg_core::Mesh;
use std::fmt::Write as _;
use std::path::Path;

/// Parses OBJ text; `path` is only used in error messages.
pub fn read_obj_str(text: &str, path: &Path) -> Result<LoadedMesh, GeomError> {
    read_obj(text, path)
}

pub(crate) fn read_obj(text: &str, path: &Path) -> Result<LoadedMesh, GeomError> {
    let what = path.display().to_string();
    let parse_err = |line: usize, reason: String| GeomError::Parse {
        path: path.to_path_buf(),
        location: format!("line {line}"),
        reason,
    };
    let mut vertices: Vec<[f64; 3]> = Vec::new();
    let mut faces: Vec<[i64; 3]> = Vec::new();
    let mut group_names: Vec<String> = Vec::new();
    let mut face_group: Vec<u16> = Vec::new();
    let mut current_group: Option<u16> = None;
    let mut saw_group = false;
    let mut polygon: Vec<i64> = Vec::with_capacity(8);

    for (line_index, raw) in text.lines().enumerate() {
        let line_no = line_index + 1;
        let line = raw.split('#').next().unwrap_or("").trim();
        let mut tokens = line.split_whitespace();
        match tokens.next() {
            Some("v") => {
                let mut xyz = [0.0; 3];
                for (k, c) in xyz.iter_mut().enumerate() {
                    let tok = tokens.next().ok_or_else(|| {
                        parse_err(line_no, format!("vertex has {k} coordinates; expected 3"))
                    })?;
                    // Rust parses "nan"/"inf"; those are caught by the finiteness check below
                    // so the error names the vertex, not just the line.
                    *c = tok.parse().map_err(|_| {
                        parse_err(
                            line_no,
                            format!("vertex coordinate {tok:?} is not a number"),
                        )
                    })?;
                }
                vertices.push(xyz);
            }
            Some("f") => {
                polygon.clear();
                for tok in tokens {
                    let idx_text = tok.split('/').next().unwrap_or("");
                    let idx: i64 = idx_text.parse().map_err(|_| {
                        parse_err(line_no, format!("face index {tok:?} is not an integer"))
                    })?;
                    let resolved = match idx {
                        0 => {
                            return Err(parse_err(
                                line_no,
                                "face index 0 (OBJ indices start at 1)".into(),
                            ));
                        }
                        i if i > 0 => i - 1,
                        i => vertices.len() as i64 + i,
                    };
                    polygon.push(resolved);
                }
                if polygon.len() < 3 {
                    return Err(parse_err(
                        line_no,
                        format!("face has {} corners; expected at least 3", polygon.len()),
                    ));
                }
                let group = match current_group {
                    Some(g) => g,
                    None => {
                        // Faces before any `g`: a "default" group, used only if groups appear.
                        group_names.push("default".into());
                        let g = (group_names.len() - 1) as u16;
                        current_group = Some(g);
                        g
                    }
                };
                for i in 1..polygon.len() - 1 {
                    faces.push([polygon[0], polygon[i], polygon[i + 1]]);
                    face_group.push(group);
                }
            }
            Some("g") => {
                saw_group = true;
                let name = tokens.collect::<Vec<_>>().join(" ");
                let name = if name.is_empty() {
                    "default".to_string()
                } else {
                    name
                };
                let g = match group_names.iter().position(|n| *n == name) {
                    Some(g) => g,
                    None => {
                        if group_names.len() >= u16::MAX as usize {
                            return Err(parse_err(line_no, "more than 65535 groups".into()));
                        }
                        group_names.push(name);
                        group_names.len() - 1
                    }
                };
                current_group = Some(g as u16);
            }
            _ => {}
        }
    }
    let mesh = finish_mesh(&what, vertices, faces)?;
    let parts = if saw_group {
        // Drop names no face uses (e.g. an implicit "default" never filled), keeping order.
        let mut used = vec![false; group_names.len()];
        for &g in &face_group {
            used[g as usize] = true;
        }
        let mut new_index = vec![0u16; group_names.len()];
        let mut names = Vec::new();
        for (i, name) in group_names.into_iter().enumerate() {
            if used[i] {
                new_index[i] = names.len() as u16;
                names.push(name);
            }
        }
        let face_part = face_group.iter().map(|&g| new_index[g as usize]).collect();
        Some(PartLabels { names, face_part })
    } else {
        None
    };
    Ok(LoadedMesh { mesh, parts })
}

/// Writes `mesh` as OBJ text (17 significant digits, so a round trip is exact). With `parts`,
/// a `g <name>` line is written wherever the part changes between consecutive faces, so reading
/// the file back gives the same labels and the same face order.
pub fn write_obj(path: &Path, mesh: &Mesh, parts: Option<&PartLabels>) -> Result<(), GeomError> {
    if let Some(p) = parts {
        PartLabels::try_new(p.names.clone(), p.face_part.clone(), mesh.faces.len())?;
    }
    let mut s = String::with_capacity(mesh.vertices.len() * 60 + mesh.faces.len() * 30);
    s.push_str("# written by opendexgrasp (odg-geom); units: metres\n");
    for v in &mesh.vertices {
        let _ = writeln!(s, "v {:?} {:?} {:?}", v[0], v[1], v[2]);
    }
    let mut current: Option<u16> = None;
    for (i, f) in mesh.faces.iter().enumerate() {
        if let Some(p) = parts {
            let part = p.face_part[i];
            if current != Some(part) {
                let _ = writeln!(s, "g {}", p.names[part as usize]);
                current = Some(part);
            }
        }
        let _ = writeln!(s, "f {} {} {}", f[0] + 1, f[1] + 1, f[2] + 1);
    }
    write_atomically(path, s.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<LoadedMesh, GeomError> {
        read_obj(text, Path::new("test.obj"))
    }

    #[test]
    fn quads_slashes_and_negative_indices() {
        let m = parse("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nf 1/1/1 2//1 3/1 -1\n").unwrap();
        assert_eq!(m.mesh.faces, vec![[0, 1, 2], [0, 2, 3]]);
        assert!(m.parts.is_none());
    }

    #[test]
    fn bad_inputs_name_file_and_line_or_vertex() {
        let e = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n").unwrap_err();
        assert!(
            matches!(
                e,
                GeomError::IndexOutOfRange {
                    face: 0,
                    index: 6,
                    num_vertices: 3,
                    ..
                }
            ),
            "{e}"
        );
        assert!(e.to_string().contains("test.obj"));
        let e = parse("v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n").unwrap_err();
        assert!(
            matches!(e, GeomError::NonFiniteVertex { index: 1, .. }),
            "{e}"
        );
        let e = parse("v 0 0 0\nv 1 0 0\n").unwrap_err();
        assert!(matches!(e, GeomError::NoFaces { .. }), "{e}");
        let e = parse("v 0 0 zero\n").unwrap_err().to_string();
        assert!(
            e.contains("test.obj: line 1") && e.contains("\"zero\""),
            "{e}"
        );
        let e = parse("v 0 0 0\nf 1 0 1\n").unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("index 0"), "{e}");
    }

    #[test]
    fn groups_become_parts_and_survive_a_round_trip() {
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\ng handle\nf 1 2 3\ng blade\nf 1 2 4\ng handle\nf 1 3 4\n";
        let m = parse(text).unwrap();
        let parts = m.parts.clone().unwrap();
        assert_eq!(parts.names, vec!["handle", "blade"]);
        assert_eq!(parts.face_part, vec![0, 1, 0]);
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("g.obj");
        write_obj(&p, &m.mesh, Some(&parts)).unwrap();
        let back = read_obj(&std::fs::read_to_string(&p).unwrap(), &p).unwrap();
        assert_eq!(back.parts.unwrap(), parts);
        assert_eq!(back.mesh, m.mesh);
    }
}
