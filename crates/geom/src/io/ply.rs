//! Stanford PLY, ascii and binary little-endian. Reads the `vertex` element's `x y z`
//! (any numeric type) and the `face` element's `vertex_indices` / `vertex_index` list
//! (polygons fan-triangulated); every other element and property is skipped.
//! Big-endian files are refused with a clear error.

use super::{finish_mesh, write_atomically};
use crate::error::GeomError;
use odg_core::Mesh;
use std::path::Path;

/// How [`write_ply`] encodes the data.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlyEncoding {
    Ascii,
    BinaryLittleEndian,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }
    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }
    fn read_le(self, b: &[u8]) -> f64 {
        match self {
            Scalar::I8 => b[0] as i8 as f64,
            Scalar::U8 => b[0] as f64,
            Scalar::I16 => i16::from_le_bytes([b[0], b[1]]) as f64,
            Scalar::U16 => u16::from_le_bytes([b[0], b[1]]) as f64,
            Scalar::I32 => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Scalar::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Scalar::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Scalar::F64 => f64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]),
        }
    }
}

#[derive(Debug)]
enum Property {
    Scalar {
        name: String,
        ty: Scalar,
    },
    List {
        name: String,
        count: Scalar,
        item: Scalar,
    },
}

#[derive(Debug)]
struct Element {
    name: String,
    count: usize,
    properties: Vec<Property>,
}

pub(crate) fn read_ply(bytes: &[u8], path: &Path) -> Result<Mesh, GeomError> {
    let parsed = parse_ply(bytes, path, &[])?;
    finish_mesh(&path.display().to_string(), parsed.vertices, parsed.faces)
}

/// The vertices of a PLY file (a point cloud, or a mesh's vertices) with chosen per-vertex
/// properties: `values[k][i]` is property `k` of vertex `i`, as a number.
#[derive(Clone, Debug, PartialEq)]
pub struct PlyVertices {
    /// `x y z` of every vertex, in the file's units.
    pub points: Vec<[f64; 3]>,
    /// One column per requested property, in request order.
    pub values: Vec<Vec<f64>>,
}

/// Reads the `vertex` element of a PLY file with the scalar `properties` asked for (e.g.
/// `["red", "green", "blue", "segmentation"]`); faces, if any, are ignored. A missing property
/// is refused naming the ones the file has; a non-finite coordinate names the vertex.
pub fn read_ply_vertices(path: &Path, properties: &[&str]) -> Result<PlyVertices, GeomError> {
    let bytes = std::fs::read(path).map_err(|source| GeomError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let parsed = parse_ply(&bytes, path, properties)?;
    if let Some((i, v)) = parsed
        .vertices
        .iter()
        .enumerate()
        .find(|(_, v)| v.iter().any(|c| !c.is_finite()))
    {
        return Err(GeomError::Parse {
            path: path.to_path_buf(),
            location: format!("vertex {i}"),
            reason: format!("coordinate {v:?} is not finite"),
        });
    }
    Ok(PlyVertices {
        points: parsed.vertices,
        values: parsed.values,
    })
}

struct ParsedPly {
    vertices: Vec<[f64; 3]>,
    faces: Vec<[i64; 3]>,
    values: Vec<Vec<f64>>,
}

fn parse_ply(bytes: &[u8], path: &Path, wanted: &[&str]) -> Result<ParsedPly, GeomError> {
    let err = |location: String, reason: String| GeomError::Parse {
        path: path.to_path_buf(),
        location,
        reason,
    };
    // The header is ascii lines up to "end_header\n".
    let marker = b"end_header";
    let header_end = bytes
        .windows(marker.len())
        .position(|w| w == marker)
        .ok_or_else(|| {
            err(
                "header".into(),
                "no `end_header` line; not a PLY file".into(),
            )
        })?;
    let mut body_start = header_end + marker.len();
    // Skip the rest of the end_header line (\n or \r\n).
    while body_start < bytes.len() && bytes[body_start] != b'\n' {
        body_start += 1;
    }
    body_start += 1;
    let header = String::from_utf8_lossy(&bytes[..header_end]);
    let mut lines = header.lines();
    if lines.next().map(str::trim) != Some("ply") {
        return Err(err(
            "line 1".into(),
            "the file does not start with `ply`".into(),
        ));
    }
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    for (i, line) in lines.enumerate() {
        let line_no = i + 2;
        let t: Vec<&str> = line.split_whitespace().collect();
        match t.first().copied() {
            Some("format") => {
                encoding = Some(match t.get(1).copied() {
                    Some("ascii") => PlyEncoding::Ascii,
                    Some("binary_little_endian") => PlyEncoding::BinaryLittleEndian,
                    other => {
                        return Err(err(
                            format!("line {line_no}"),
                            format!(
                                "format {other:?} is not supported; expected ascii or binary_little_endian"
                            ),
                        ));
                    }
                })
            }
            Some("element") => {
                let (Some(name), Some(count)) =
                    (t.get(1), t.get(2).and_then(|c| c.parse::<usize>().ok()))
                else {
                    return Err(err(
                        format!("line {line_no}"),
                        format!("bad element line {line:?}"),
                    ));
                };
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    properties: Vec::new(),
                });
            }
            Some("property") => {
                let el = elements.last_mut().ok_or_else(|| {
                    err(
                        format!("line {line_no}"),
                        "property before any element".into(),
                    )
                })?;
                let bad_type = |ty: &str| {
                    err(
                        format!("line {line_no}"),
                        format!("unknown property type {ty:?}"),
                    )
                };
                if t.get(1) == Some(&"list") {
                    let (Some(c), Some(it), Some(name)) = (t.get(2), t.get(3), t.get(4)) else {
                        return Err(err(
                            format!("line {line_no}"),
                            format!("bad list property {line:?}"),
                        ));
                    };
                    el.properties.push(Property::List {
                        name: name.to_string(),
                        count: Scalar::parse(c).ok_or_else(|| bad_type(c))?,
                        item: Scalar::parse(it).ok_or_else(|| bad_type(it))?,
                    });
                } else {
                    let (Some(ty), Some(name)) = (t.get(1), t.get(2)) else {
                        return Err(err(
                            format!("line {line_no}"),
                            format!("bad property {line:?}"),
                        ));
                    };
                    el.properties.push(Property::Scalar {
                        name: name.to_string(),
                        ty: Scalar::parse(ty).ok_or_else(|| bad_type(ty))?,
                    });
                }
            }
            _ => {} // comment, obj_info, blank
        }
    }
    let encoding = encoding.ok_or_else(|| err("header".into(), "no `format` line".into()))?;
    let vertex_el = elements.iter().position(|e| e.name == "vertex");
    let Some(vertex_el) = vertex_el else {
        return Err(err("header".into(), "no `vertex` element".into()));
    };
    let xyz_index: Vec<usize> = ["x", "y", "z"]
        .iter()
        .map(|axis| {
            elements[vertex_el]
                .properties
                .iter()
                .position(|p| matches!(p, Property::Scalar { name, .. } if name == axis))
                .ok_or_else(|| {
                    err(
                        "header".into(),
                        format!("vertex element has no `{axis}` property"),
                    )
                })
        })
        .collect::<Result<_, _>>()?;
    // Vertex property index of each wanted property.
    let wanted_index: Vec<usize> = wanted
        .iter()
        .map(|want| {
            let props = &elements[vertex_el].properties;
            props
                .iter()
                .position(|p| matches!(p, Property::Scalar { name, .. } if name == want))
                .ok_or_else(|| {
                    let names: Vec<&str> = props
                        .iter()
                        .map(|p| match p {
                            Property::Scalar { name, .. } | Property::List { name, .. } => {
                                name.as_str()
                            }
                        })
                        .collect();
                    err(
                        "header".into(),
                        format!(
                            "vertex element has no scalar `{want}` property; it has {}",
                            names.join(", ")
                        ),
                    )
                })
        })
        .collect::<Result<_, _>>()?;
    let mut values: Vec<Vec<f64>> = vec![Vec::new(); wanted.len()];

    let mut vertices: Vec<[f64; 3]> = Vec::new();
    let mut faces: Vec<[i64; 3]> = Vec::new();
    let push_polygon =
        |poly: &[f64], faces: &mut Vec<[i64; 3]>, where_: String| -> Result<(), GeomError> {
            if poly.len() < 3 {
                return Err(err(
                    where_,
                    format!("face has {} corners; expected at least 3", poly.len()),
                ));
            }
            for i in 1..poly.len() - 1 {
                faces.push([poly[0] as i64, poly[i] as i64, poly[i + 1] as i64]);
            }
            Ok(())
        };
    let is_face_list = |p: &Property| matches!(p, Property::List { name, .. } if name == "vertex_indices" || name == "vertex_index");

    match encoding {
        PlyEncoding::Ascii => {
            let body = String::from_utf8_lossy(&bytes[body_start.min(bytes.len())..]);
            let mut tokens = body.split_whitespace();
            let mut next = |what: &str, el: &str, row: usize| -> Result<f64, GeomError> {
                let tok = tokens.next().ok_or_else(|| {
                    err(format!("{el} {row}"), format!("file ends before {what}"))
                })?;
                tok.parse::<f64>().map_err(|_| {
                    err(
                        format!("{el} {row}"),
                        format!("{what} {tok:?} is not a number"),
                    )
                })
            };
            for el in &elements {
                for row in 0..el.count {
                    let mut v = [0.0; 3];
                    for (pi, p) in el.properties.iter().enumerate() {
                        match p {
                            Property::Scalar { .. } => {
                                let x = next("a value", &el.name, row)?;
                                if el.name == "vertex" {
                                    if let Some(k) = xyz_index.iter().position(|&q| q == pi) {
                                        v[k] = x;
                                    }
                                    for (k, _) in
                                        wanted_index.iter().enumerate().filter(|(_, q)| **q == pi)
                                    {
                                        values[k].push(x);
                                    }
                                }
                            }
                            Property::List { .. } => {
                                let n = next("a list length", &el.name, row)?;
                                let mut items = Vec::with_capacity(n as usize);
                                for _ in 0..n as usize {
                                    items.push(next("a list item", &el.name, row)?);
                                }
                                if el.name == "face" && is_face_list(p) {
                                    push_polygon(&items, &mut faces, format!("face {row}"))?;
                                }
                            }
                        }
                    }
                    if el.name == "vertex" {
                        vertices.push(v);
                    }
                }
            }
        }
        PlyEncoding::BinaryLittleEndian => {
            let mut at = body_start;
            let take =
                |at: &mut usize, n: usize, el: &str, row: usize| -> Result<usize, GeomError> {
                    if *at + n > bytes.len() {
                        return Err(err(
                            format!("{el} {row} (byte {at})"),
                            "the file ends before the data the header announces".into(),
                        ));
                    }
                    let start = *at;
                    *at += n;
                    Ok(start)
                };
            for el in &elements {
                for row in 0..el.count {
                    let mut v = [0.0; 3];
                    for (pi, p) in el.properties.iter().enumerate() {
                        match p {
                            Property::Scalar { ty, .. } => {
                                let s = take(&mut at, ty.size(), &el.name, row)?;
                                if el.name == "vertex" {
                                    let x = ty.read_le(&bytes[s..]);
                                    if let Some(k) = xyz_index.iter().position(|&q| q == pi) {
                                        v[k] = x;
                                    }
                                    for (k, _) in
                                        wanted_index.iter().enumerate().filter(|(_, q)| **q == pi)
                                    {
                                        values[k].push(x);
                                    }
                                }
                            }
                            Property::List { count, item, .. } => {
                                let s = take(&mut at, count.size(), &el.name, row)?;
                                let n = count.read_le(&bytes[s..]) as usize;
                                let s = take(&mut at, n * item.size(), &el.name, row)?;
                                if el.name == "face" && is_face_list(p) {
                                    let items: Vec<f64> = (0..n)
                                        .map(|i| item.read_le(&bytes[s + i * item.size()..]))
                                        .collect();
                                    push_polygon(&items, &mut faces, format!("face {row}"))?;
                                }
                            }
                        }
                    }
                    if el.name == "vertex" {
                        vertices.push(v);
                    }
                }
            }
        }
    }
    Ok(ParsedPly {
        vertices,
        faces,
        values,
    })
}

/// Writes `mesh` as PLY (`double` coordinates, `uchar`/`uint` face lists).
pub fn write_ply(path: &Path, mesh: &Mesh, encoding: PlyEncoding) -> Result<(), GeomError> {
    let format = match encoding {
        PlyEncoding::Ascii => "ascii",
        PlyEncoding::BinaryLittleEndian => "binary_little_endian",
    };
    let header = format!(
        "ply\nformat {format} 1.0\ncomment written by opendexgrasp (odg-geom); units: metres\n\
         element vertex {}\nproperty double x\nproperty double y\nproperty double z\n\
         element face {}\nproperty list uchar uint vertex_indices\nend_header\n",
        mesh.vertices.len(),
        mesh.faces.len()
    );
    let mut out = header.into_bytes();
    match encoding {
        PlyEncoding::Ascii => {
            use std::fmt::Write as _;
            let mut s = String::new();
            for v in &mesh.vertices {
                let _ = writeln!(s, "{:?} {:?} {:?}", v[0], v[1], v[2]);
            }
            for f in &mesh.faces {
                let _ = writeln!(s, "3 {} {} {}", f[0], f[1], f[2]);
            }
            out.extend_from_slice(s.as_bytes());
        }
        PlyEncoding::BinaryLittleEndian => {
            for v in &mesh.vertices {
                for c in v {
                    out.extend_from_slice(&c.to_le_bytes());
                }
            }
            for f in &mesh.faces {
                out.push(3);
                for k in f {
                    out.extend_from_slice(&k.to_le_bytes());
                }
            }
        }
    }
    write_atomically(path, &out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives::cube;

    #[test]
    fn ascii_and_binary_round_trip() {
        let dir = tempfile::tempdir().unwrap();
        let m = cube(0.1);
        for enc in [PlyEncoding::Ascii, PlyEncoding::BinaryLittleEndian] {
            let p = dir.path().join(format!("{enc:?}.ply"));
            write_ply(&p, &m, enc).unwrap();
            let back = read_ply(&std::fs::read(&p).unwrap(), &p).unwrap();
            assert_eq!(back, m, "{enc:?}");
        }
    }

    #[test]
    fn a_labelled_cloud_reads_its_colours_and_labels_in_both_encodings() {
        let dir = tempfile::tempdir().unwrap();
        let header = |format: &str| {
            format!(
                "ply\nformat {format} 1.0\ncomment a labelled scan\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nproperty int segmentation\nend_header\n"
            )
        };
        let ascii = dir.path().join("a.ply");
        std::fs::write(
            &ascii,
            header("ascii") + "0 0 0 255 0 0 1\n0.1 0 0 0 255 0 2\n0 0.1 0 0 0 255 2\n",
        )
        .unwrap();
        let binary = dir.path().join("b.ply");
        let mut bytes = header("binary_little_endian").into_bytes();
        for (xyz, rgb, label) in [
            ([0.0f32, 0.0, 0.0], [255u8, 0, 0], 1i32),
            ([0.1, 0.0, 0.0], [0, 255, 0], 2),
            ([0.0, 0.1, 0.0], [0, 0, 255], 2),
        ] {
            for c in xyz {
                bytes.extend(c.to_le_bytes());
            }
            bytes.extend(rgb);
            bytes.extend(label.to_le_bytes());
        }
        std::fs::write(&binary, bytes).unwrap();
        for path in [&ascii, &binary] {
            let v = read_ply_vertices(path, &["segmentation", "red"]).unwrap();
            assert_eq!(v.points.len(), 3);
            assert!((v.points[1][0] - 0.1).abs() < 1e-6);
            assert_eq!(v.values, vec![vec![1.0, 2.0, 2.0], vec![255.0, 0.0, 0.0]]);
            let e = read_ply_vertices(path, &["label"]).unwrap_err().to_string();
            assert!(
                e.contains("no scalar `label` property") && e.contains("segmentation"),
                "{e}"
            );
        }
        let nan = dir.path().join("nan.ply");
        std::fs::write(
            &nan,
            header("ascii") + "0 0 0 1 1 1 1\nnan 0 0 1 1 1 1\n0 0 0 1 1 1 1\n",
        )
        .unwrap();
        let e = read_ply_vertices(&nan, &[]).unwrap_err().to_string();
        assert!(e.contains("vertex 1") && e.contains("not finite"), "{e}");
    }

    #[test]
    fn float_vertices_extra_properties_and_quads() {
        // A binary file as other tools write it: float xyz, an extra `nx` property, an extra
        // element, and a quad with an int count.
        let mut b = b"ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nelement face 1\nproperty list int int vertex_index\nelement edge 1\nproperty int a\nend_header\n".to_vec();
        for v in [
            [0.0f32, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ] {
            for c in v {
                b.extend_from_slice(&c.to_le_bytes());
            }
            b.extend_from_slice(&9.0f32.to_le_bytes());
        }
        for k in [4i32, 0, 1, 2, 3, 7] {
            b.extend_from_slice(&k.to_le_bytes());
        }
        let m = read_ply(&b, Path::new("q.ply")).unwrap();
        assert_eq!(m.faces, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(m.vertices[2], [1.0, 1.0, 0.0]);
    }

    #[test]
    fn bad_files_are_named() {
        let p = Path::new("bad.ply");
        let e = read_ply(b"ply\nformat binary_big_endian 1.0\nend_header\n", p)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("bad.ply") && e.contains("binary_big_endian"),
            "{e}"
        );
        let e = read_ply(b"not a ply", p).unwrap_err().to_string();
        assert!(e.contains("end_header"), "{e}");
        let trunc = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\nend_header\n\0\0\0";
        let e = read_ply(trunc, p).unwrap_err().to_string();
        assert!(e.contains("ends before"), "{e}");
        let nan = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n";
        assert!(matches!(
            read_ply(nan, p).unwrap_err(),
            GeomError::NonFiniteVertex { index: 1, .. }
        ));
        let oob = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n";
        assert!(matches!(
            read_ply(oob, p).unwrap_err(),
            GeomError::IndexOutOfRange { index: 5, .. }
        ));
        let nofaces = b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n";
        assert!(matches!(
            read_ply(nofaces, p).unwrap_err(),
            GeomError::NoFaces { .. }
        ));
    }
}
