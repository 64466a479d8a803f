//! Wavefront OBJ: `v` and `f` records (polygons fan-triangulated, `v/vt/vn` and negative
//! indices accepted); everything else is ignored.

pub(super) fn parse(bytes: &[u8]) -> Result<super::RawMesh, String> {
    let text = std::str::from_utf8(bytes).map_err(|_| "OBJ file is not valid UTF-8".to_string())?;
    let mut vertices: Vec<[f64; 3]> = Vec::new();
    let mut faces = Vec::new();
    let mut poly: Vec<u32> = Vec::new();
    for (line_no, line) in text.lines().enumerate() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let mut v = [0.0; 3];
                for c in &mut v {
                    let t = it
                        .next()
                        .ok_or_else(|| format!("line {}: `v` needs 3 numbers", line_no + 1))?;
                    *c = t
                        .parse()
                        .map_err(|_| format!("line {}: \"{t}\" is not a number", line_no + 1))?;
                }
                vertices.push(v);
            }
            Some("f") => {
                poly.clear();
                for t in it {
                    let first = t.split('/').next().unwrap_or("");
                    let i: i64 = first
                        .parse()
                        .map_err(|_| format!("line {}: bad face index \"{t}\"", line_no + 1))?;
                    let n = vertices.len() as i64;
                    let idx = if i > 0 { i - 1 } else { n + i };
                    if i == 0 || idx < 0 || idx >= n {
                        return Err(format!(
                            "line {}: face index {i} is out of range ({n} vertices so far)",
                            line_no + 1
                        ));
                    }
                    poly.push(idx as u32);
                }
                if poly.len() < 3 {
                    return Err(format!(
                        "line {}: a face needs at least 3 vertices",
                        line_no + 1
                    ));
                }
                for k in 1..poly.len() - 1 {
                    faces.push([poly[0], poly[k], poly[k + 1]]);
                }
            }
            _ => {}
        }
    }
    Ok((vertices, faces))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quads_are_fanned_and_slashes_and_negative_indices_accepted() {
        let text =
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1 4//1\nf -4 -3 -2\n";
        let (v, f) = parse(text.as_bytes()).unwrap();
        assert_eq!(v.len(), 4);
        assert_eq!(f, vec![[0, 1, 2], [0, 2, 3], [0, 1, 2]]);
    }

    #[test]
    fn out_of_range_face_is_named() {
        let e = parse(b"v 0 0 0\nf 1 2 3\n").unwrap_err();
        assert!(e.contains("line 2") && e.contains("out of range"), "{e}");
    }
}
