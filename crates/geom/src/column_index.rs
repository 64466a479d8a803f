//! Triangles binned by their xy bounding boxes on a regular grid, for vertical-line
//! (winding number) inside tests of [`crate::solid::Solid`].

use crate::voxel::{column_crossing, projected_area2};
use odg_core::Mesh;
use odg_core::math::Point3;

#[derive(Clone, Debug)]
pub(crate) struct ColumnIndex {
    lo: [f64; 2],
    inv_cell: [f64; 2],
    n: [usize; 2],
    /// Triangle ids per cell `x·n[1] + y`.
    cells: Vec<Vec<u32>>,
}

impl ColumnIndex {
    /// Bins every triangle that is not edge-on in xy. About one cell per two triangles.
    pub(crate) fn new(mesh: &Mesh) -> Self {
        let (lo, hi) = mesh.aabb().expect("a solid has vertices");
        let (ex, ey) = ((hi.x - lo.x).max(1e-12), (hi.y - lo.y).max(1e-12));
        let target = (mesh.faces.len() as f64 / 2.0).max(1.0);
        let nx = ((target * ex / ey).sqrt().ceil() as usize).clamp(1, 1024);
        let ny = ((target / nx as f64).ceil() as usize).clamp(1, 1024);
        let inv_cell = [nx as f64 / ex, ny as f64 / ey];
        let origin = [lo.x, lo.y];
        let cell_of = |v: f64, k: usize, n: usize| -> usize {
            (((v - origin[k]) * inv_cell[k]).floor().max(0.0) as usize).min(n - 1)
        };
        let mut cells = vec![Vec::new(); nx * ny];
        for (t, f) in mesh.faces.iter().enumerate() {
            let [a, b, c] = f.map(|k| mesh.vertices[k as usize]);
            if projected_area2(a, b, c) == 0.0 {
                continue;
            }
            let (x0, x1) = (a[0].min(b[0]).min(c[0]), a[0].max(b[0]).max(c[0]));
            let (y0, y1) = (a[1].min(b[1]).min(c[1]), a[1].max(b[1]).max(c[1]));
            for x in cell_of(x0, 0, nx)..=cell_of(x1, 0, nx) {
                for y in cell_of(y0, 1, ny)..=cell_of(y1, 1, ny) {
                    cells[x * ny + y].push(t as u32);
                }
            }
        }
        ColumnIndex {
            lo: origin,
            inv_cell,
            n: [nx, ny],
            cells,
        }
    }

    /// Winding number of the closed surface around `p`: minus the sum of the crossing
    /// directions of the vertical line strictly above `p` (1 inside an outward closed surface,
    /// 0 outside).
    pub(crate) fn winding_number(&self, mesh: &Mesh, p: &Point3) -> i32 {
        let fx = (p.x - self.lo[0]) * self.inv_cell[0];
        let fy = (p.y - self.lo[1]) * self.inv_cell[1];
        // Triangles are binned by closed bounding boxes (floor of both ends), so the cell
        // found by flooring the point holds every triangle whose box covers the point.
        if !(fx >= 0.0 && fy >= 0.0 && fx <= self.n[0] as f64 && fy <= self.n[1] as f64) {
            return 0;
        }
        let (x, y) = (
            (fx as usize).min(self.n[0] - 1),
            (fy as usize).min(self.n[1] - 1),
        );
        let mut sum = 0i32;
        for &t in &self.cells[x * self.n[1] + y] {
            let [a, b, c] = mesh.faces[t as usize].map(|k| mesh.vertices[k as usize]);
            if let Some((z, delta)) = column_crossing(a, b, c, [p.x, p.y])
                && z > p.z
            {
                sum += delta as i32;
            }
        }
        -sum
    }
}
