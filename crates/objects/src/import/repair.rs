//! Re-meshing an imperfect mesh (holes, non-manifold edges, flipped faces, scan debris) into a
//! watertight solid through a sampled signed field.
//!
//! 1. Inside/outside per grid point by ray parity along x, y and z (each grid line is one
//!    ray), with a majority vote of the three: a ray through a small hole flips one vote, not
//!    the result. The grid is offset by an irrational fraction of a cell so rays rarely graze
//!    edges.
//! 2. Unsigned distance to the nearest triangle within a band of 2.5 cells (exact
//!    point-triangle distance), signed by step 1, clamped outside the band.
//! 3. Marching tetrahedra ([`crate::mesher`]) → closed, outward-wound surface; components with
//!    under 1% of the largest component's volume (scan debris) are dropped.
//!
//! Each new face records the original face nearest to its centre (nearest triangle of the
//! nearest grid point) so part labels carry over.

use crate::mesher::extract_surface_from_grid;
use odg_core::Mesh;
use odg_core::math::{Point3, Real, Vec3};

/// A re-meshed solid.
#[derive(Clone, Debug)]
pub struct Remeshed {
    /// Closed, outward-wound mesh.
    pub mesh: Mesh,
    /// For each new face, the index of the nearest original face.
    pub source_face: Vec<u32>,
    /// Components dropped as debris.
    pub dropped_components: usize,
}

/// Closest point on triangle `abc` to `p` (Ericson, Real-Time Collision Detection, 5.1.5).
pub fn closest_point_triangle(p: &Point3, a: &Point3, b: &Point3, c: &Point3) -> Point3 {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(&ap);
    let d2 = ac.dot(&ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return *a;
    }
    let bp = p - b;
    let d3 = ab.dot(&bp);
    let d4 = ac.dot(&bp);
    if d3 >= 0.0 && d4 <= d3 {
        return *b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return a + ab * v;
    }
    let cp = p - c;
    let d5 = ab.dot(&cp);
    let d6 = ac.dot(&cp);
    if d6 >= 0.0 && d5 <= d6 {
        return *c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return a + ac * w;
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return b + (c - b) * w;
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    a + ab * v + ac * w
}

/// Re-meshes `mesh` on a grid of `cell_m`. Errors with a reason when no inside is found.
pub fn remesh_watertight(mesh: &Mesh, cell_m: Real) -> Result<Remeshed, String> {
    let (lo, hi) = mesh.aabb().ok_or("the mesh has no vertices")?;
    let h = cell_m;
    // Irrational offset so rays rarely pass exactly through vertices or edges.
    let jitter = 0.371_293 * h;
    let origin = lo - Vec3::repeat(3.0 * h + jitter);
    let n: [usize; 3] = std::array::from_fn(|k| ((hi[k] - lo[k]) / h).ceil() as usize + 8);
    let total = n[0] * n[1] * n[2];
    if total > crate::mesher::MAX_GRID_POINTS {
        return Err(format!(
            "repair grid {}x{}x{} is too large; use a larger cell",
            n[0], n[1], n[2]
        ));
    }
    let idx = |i: usize, j: usize, k: usize| (k * n[1] + j) * n[0] + i;
    let gpos = |i: usize, j: usize, k: usize| {
        Point3::new(
            origin.x + i as Real * h,
            origin.y + j as Real * h,
            origin.z + k as Real * h,
        )
    };
    let band = 2.5 * h;
    let mut dist = vec![Real::INFINITY; total];
    let mut nearest = vec![u32::MAX; total];
    for f in 0..mesh.faces.len() {
        let [a, b, c] = mesh.triangle(f);
        let tlo = a.coords.inf(&b.coords).inf(&c.coords) - Vec3::repeat(band);
        let thi = a.coords.sup(&b.coords).sup(&c.coords) + Vec3::repeat(band);
        let r0: [usize; 3] = std::array::from_fn(|k| {
            (((tlo[k] - origin[k]) / h).floor().max(0.0) as usize).min(n[k] - 1)
        });
        let r1: [usize; 3] = std::array::from_fn(|k| {
            (((thi[k] - origin[k]) / h).ceil().max(0.0) as usize).min(n[k] - 1)
        });
        for k in r0[2]..=r1[2] {
            for j in r0[1]..=r1[1] {
                for i in r0[0]..=r1[0] {
                    let p = gpos(i, j, k);
                    let d = (closest_point_triangle(&p, &a, &b, &c) - p).norm();
                    let g = idx(i, j, k);
                    if d < dist[g] {
                        dist[g] = d;
                        nearest[g] = f as u32;
                    }
                }
            }
        }
    }
    // Ray parity per axis.
    let mut votes = vec![0u8; total];
    for axis in 0..3 {
        let (b_ax, c_ax) = ((axis + 1) % 3, (axis + 2) % 3);
        let mut hits: Vec<Vec<Real>> = vec![Vec::new(); n[b_ax] * n[c_ax]];
        for f in 0..mesh.faces.len() {
            let [a, b, c] = mesh.triangle(f);
            let tri = [a, b, c];
            let bmin = tri.iter().map(|q| q[b_ax]).fold(Real::INFINITY, Real::min);
            let bmax = tri
                .iter()
                .map(|q| q[b_ax])
                .fold(Real::NEG_INFINITY, Real::max);
            let cmin = tri.iter().map(|q| q[c_ax]).fold(Real::INFINITY, Real::min);
            let cmax = tri
                .iter()
                .map(|q| q[c_ax])
                .fold(Real::NEG_INFINITY, Real::max);
            let jb0 = ((bmin - origin[b_ax]) / h).ceil().max(0.0) as usize;
            let jb1 = (((bmax - origin[b_ax]) / h).floor().max(-1.0) + 1.0) as usize;
            let jc0 = ((cmin - origin[c_ax]) / h).ceil().max(0.0) as usize;
            let jc1 = (((cmax - origin[c_ax]) / h).floor().max(-1.0) + 1.0) as usize;
            for jc in jc0..jc1.min(n[c_ax]) {
                for jb in jb0..jb1.min(n[b_ax]) {
                    let (pb, pc) = (origin[b_ax] + jb as Real * h, origin[c_ax] + jc as Real * h);
                    // 2-D barycentric test in the (b, c) projection.
                    let w = |p: &Point3, q: &Point3| {
                        (q[b_ax] - p[b_ax]) * (pc - p[c_ax]) - (q[c_ax] - p[c_ax]) * (pb - p[b_ax])
                    };
                    let (w0, w1, w2) = (w(&a, &b), w(&b, &c), w(&c, &a));
                    if !((w0 > 0.0 && w1 > 0.0 && w2 > 0.0) || (w0 < 0.0 && w1 < 0.0 && w2 < 0.0)) {
                        continue;
                    }
                    let sum = w0 + w1 + w2;
                    // Barycentric weights: w1 belongs to a, w2 to b, w0 to c.
                    let t = (w1 * a[axis] + w2 * b[axis] + w0 * c[axis]) / sum;
                    hits[jc * n[b_ax] + jb].push(t);
                }
            }
        }
        for jc in 0..n[c_ax] {
            for jb in 0..n[b_ax] {
                let line = &mut hits[jc * n[b_ax] + jb];
                if line.is_empty() {
                    continue;
                }
                line.sort_by(|x, y| x.total_cmp(y));
                let mut crossed = 0;
                for s in 0..n[axis] {
                    let x = origin[axis] + s as Real * h;
                    while crossed < line.len() && line[crossed] < x {
                        crossed += 1;
                    }
                    if crossed % 2 == 1 {
                        let mut ijk = [0usize; 3];
                        ijk[axis] = s;
                        ijk[b_ax] = jb;
                        ijk[c_ax] = jc;
                        votes[idx(ijk[0], ijk[1], ijk[2])] += 1;
                    }
                }
            }
        }
    }
    let values: Vec<Real> = (0..total)
        .map(|g| {
            let d = dist[g].min(band);
            if votes[g] >= 2 { -d } else { d }
        })
        .collect();
    if !values.iter().any(|&v| v < 0.0) {
        return Err("no grid point is inside: the mesh encloses no volume (an open sheet or a very thin shell)".into());
    }
    let surface = extract_surface_from_grid(&values, n, origin, h).map_err(|e| e.to_string())?;
    let (surface, dropped) = drop_debris(&surface, 0.01);
    let source_face = surface
        .faces
        .iter()
        .enumerate()
        .map(|(f, _)| {
            let [a, b, c] = surface.triangle(f);
            let centre = (a.coords + b.coords + c.coords) / 3.0;
            let g: [usize; 3] = std::array::from_fn(|k| {
                (((centre[k] - origin[k]) / h).round().max(0.0) as usize).min(n[k] - 1)
            });
            let s = nearest[idx(g[0], g[1], g[2])];
            if s == u32::MAX { 0 } else { s }
        })
        .collect();
    Ok(Remeshed {
        mesh: surface,
        source_face,
        dropped_components: dropped,
    })
}

/// Removes face-connected components whose volume is below `fraction` of the largest one's.
fn drop_debris(mesh: &Mesh, fraction: Real) -> (Mesh, usize) {
    let comps = crate::validate::face_components(mesh);
    let vol: Vec<Real> = comps
        .iter()
        .map(|fs| {
            fs.iter()
                .map(|&f| {
                    let [a, b, c] = mesh.triangle(f);
                    a.coords.dot(&b.coords.cross(&c.coords)) / 6.0
                })
                .sum()
        })
        .collect();
    let largest = vol.iter().cloned().fold(0.0, Real::max);
    let keep: Vec<usize> = (0..comps.len())
        .filter(|&i| vol[i] >= fraction * largest)
        .collect();
    if keep.len() == comps.len() {
        return (mesh.clone(), 0);
    }
    let mut faces: Vec<usize> = keep
        .iter()
        .flat_map(|&i| comps[i].iter().copied())
        .collect();
    faces.sort_unstable();
    let mut remap = vec![u32::MAX; mesh.vertices.len()];
    let mut out = Mesh::default();
    for f in faces {
        let tri = mesh.faces[f].map(|v| {
            if remap[v as usize] == u32::MAX {
                remap[v as usize] = out.vertices.len() as u32;
                out.vertices.push(mesh.vertices[v as usize]);
            }
            remap[v as usize]
        });
        out.faces.push(tri);
    }
    (out, comps.len() - keep.len())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::validate::check_closed_manifold;

    fn cube_with_missing_face() -> Mesh {
        let m = odg_geom::primitives::box_mesh(
            Point3::new(-0.03, -0.02, -0.01),
            Point3::new(0.03, 0.02, 0.01),
        );
        let mut m = m;
        m.faces.remove(0);
        m
    }

    #[test]
    fn closest_point_on_triangle_regions() {
        let (a, b, c) = (
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
        );
        assert!(
            (closest_point_triangle(&Point3::new(0.2, 0.2, 1.0), &a, &b, &c)
                - Point3::new(0.2, 0.2, 0.0))
            .norm()
                < 1e-12
        );
        assert_eq!(
            closest_point_triangle(&Point3::new(-1.0, -1.0, 0.0), &a, &b, &c),
            a
        );
        let e = closest_point_triangle(&Point3::new(1.0, 1.0, 0.0), &a, &b, &c);
        assert!((e - Point3::new(0.5, 0.5, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn box_with_a_hole_becomes_a_closed_solid_of_the_same_size() {
        let open = cube_with_missing_face();
        assert!(
            check_closed_manifold(&open).is_err(),
            "the input really is open"
        );
        let r = remesh_watertight(&open, 0.002).unwrap();
        check_closed_manifold(&r.mesh).unwrap();
        let vol = r.mesh.signed_volume();
        let exact = 0.06 * 0.04 * 0.02;
        assert!(
            (vol - exact).abs() / exact < 0.08,
            "volume {vol} vs {exact}"
        );
        assert_eq!(r.source_face.len(), r.mesh.faces.len());
    }

    #[test]
    fn a_flat_sheet_has_no_inside() {
        let sheet = Mesh {
            vertices: vec![
                [0.0, 0.0, 0.0],
                [0.1, 0.0, 0.0],
                [0.1, 0.1, 0.0],
                [0.0, 0.1, 0.0],
            ],
            faces: vec![[0, 1, 2], [0, 2, 3]],
        };
        assert!(remesh_watertight(&sheet, 0.005).is_err());
    }
}
