//! STL, binary and ASCII. Vertices shared by facets are merged by exact coordinates.

use std::collections::HashMap;

pub(super) fn parse(bytes: &[u8]) -> Result<super::RawMesh, String> {
    // An ASCII STL starts with "solid" and has "facet"; a binary one may also start with
    // "solid", so the size rule of the binary layout decides first.
    if bytes.len() >= 84 {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        if 84 + 50 * n == bytes.len() {
            return Ok(parse_binary(bytes, n));
        }
    }
    if bytes.starts_with(b"solid") {
        let text =
            std::str::from_utf8(bytes).map_err(|_| "ASCII STL is not valid UTF-8".to_string())?;
        return parse_ascii(text);
    }
    if bytes.len() < 84 {
        return Err(format!(
            "file of {} bytes is too short for a binary STL header",
            bytes.len()
        ));
    }
    let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
    Err(format!(
        "binary STL header says {n} triangles ({} bytes) but the file has {} bytes",
        84 + 50 * n,
        bytes.len()
    ))
}

#[derive(Default)]
struct Welder {
    index: HashMap<[u64; 3], u32>,
    vertices: Vec<[f64; 3]>,
}

impl Welder {
    fn add(&mut self, v: [f64; 3]) -> u32 {
        // +0.0 and -0.0 are the same point.
        let key = v.map(|c| if c == 0.0 { 0u64 } else { c.to_bits() });
        *self.index.entry(key).or_insert_with(|| {
            self.vertices.push(v);
            (self.vertices.len() - 1) as u32
        })
    }
}

fn parse_binary(bytes: &[u8], n: usize) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut w = Welder::default();
    let mut faces = Vec::with_capacity(n);
    for t in 0..n {
        let base = 84 + 50 * t + 12;
        let mut f = [0u32; 3];
        for (k, slot) in f.iter_mut().enumerate() {
            let mut v = [0.0f64; 3];
            for (c, vc) in v.iter_mut().enumerate() {
                let o = base + 12 * k + 4 * c;
                *vc =
                    f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]) as f64;
            }
            *slot = w.add(v);
        }
        faces.push(f);
    }
    (w.vertices, faces)
}

fn parse_ascii(text: &str) -> Result<super::RawMesh, String> {
    let mut w = Welder::default();
    let mut faces = Vec::new();
    let mut corners: Vec<u32> = Vec::new();
    for (line_no, line) in text.lines().enumerate() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("vertex") => {
                let mut v = [0.0; 3];
                for c in &mut v {
                    let t = it
                        .next()
                        .ok_or_else(|| format!("line {}: vertex needs 3 numbers", line_no + 1))?;
                    *c = t
                        .parse()
                        .map_err(|_| format!("line {}: \"{t}\" is not a number", line_no + 1))?;
                }
                corners.push(w.add(v));
            }
            Some("endfacet") => {
                if corners.len() != 3 {
                    return Err(format!(
                        "line {}: a facet has {} vertices, expected 3",
                        line_no + 1,
                        corners.len()
                    ));
                }
                faces.push([corners[0], corners[1], corners[2]]);
                corners.clear();
            }
            _ => {}
        }
    }
    Ok((w.vertices, faces))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ascii_and_binary_give_the_same_welded_mesh() {
        let ascii = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n\
                     facet normal 0 0 1\nouter loop\nvertex 1 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
        let (va, fa) = parse(ascii.as_bytes()).unwrap();
        assert_eq!(va.len(), 4, "shared corners are welded");
        assert_eq!(fa.len(), 2);
        let mut bin = vec![0u8; 80];
        bin.extend_from_slice(&2u32.to_le_bytes());
        for tri in [
            [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
        ] {
            bin.extend_from_slice(&[0u8; 12]);
            for v in tri {
                for c in v {
                    bin.extend_from_slice(&c.to_le_bytes());
                }
            }
            bin.extend_from_slice(&[0u8; 2]);
        }
        let (vb, fb) = parse(&bin).unwrap();
        assert_eq!((va, fa), (vb, fb));
    }

    #[test]
    fn truncated_binary_is_rejected() {
        let mut bin = vec![0u8; 80];
        bin.extend_from_slice(&5u32.to_le_bytes());
        bin.extend_from_slice(&[0u8; 60]);
        let e = parse(&bin).unwrap_err();
        assert!(e.contains("5 triangles"), "{e}");
    }
}
