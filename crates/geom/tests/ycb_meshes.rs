//! Checks on the real scanned YCB meshes in `../shared/assets/ycb` (skipped with a message
//! when the shared folder is absent).

use odg_core::math::Point3;
use odg_geom::{load_mesh, try_solid, validate, voxelise};
use std::path::{Path, PathBuf};

fn ycb_objects() -> Option<Vec<(String, PathBuf)>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/assets/ycb");
    if !dir.is_dir() {
        println!("skipped: {} is absent", dir.display());
        return None;
    }
    let mut v: Vec<(String, PathBuf)> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| {
            let p = e.ok()?.path();
            let obj = p.join("textured_simple_reoriented.obj");
            obj.is_file()
                .then(|| (p.file_name().unwrap().to_string_lossy().into_owned(), obj))
        })
        .collect();
    v.sort();
    Some(v)
}

#[test]
fn ycb_meshes_are_closed_outward_solids_in_metres() {
    let Some(objects) = ycb_objects() else { return };
    assert_eq!(objects.len(), 10);
    for (name, path) in &objects {
        let mesh = load_mesh(path).unwrap();
        let r = validate(&mesh);
        assert!(
            r.is_watertight() && r.is_consistently_wound() && r.is_outward(),
            "{name}: {r:?}"
        );
        // Metres: household objects between 2 cm and 30 cm across, 10 to 3000 cm³.
        let (lo, hi) = mesh.aabb().unwrap();
        let extent = (hi - lo).max();
        assert!(extent > 0.02 && extent < 0.3, "{name}: extent {extent} m");
        let vol_cm3 = r.signed_volume_m3 * 1e6;
        assert!(vol_cm3 > 10.0 && vol_cm3 < 3000.0, "{name}: {vol_cm3} cm³");
        try_solid(&mesh, name).unwrap();
    }
}

/// Generalised winding number (sum of signed solid angles / 4π): an exact, independent
/// inside test (Jacobson et al. 2013), slow (all faces per point).
fn generalised_winding_number(m: &odg_core::Mesh, p: &Point3) -> f64 {
    let mut s = 0.0;
    for f in 0..m.faces.len() {
        let [a, b, c] = m.triangle(f);
        let (a, b, c) = (a - p, b - p, c - p);
        let (la, lb, lc) = (a.norm(), b.norm(), c.norm());
        let num = a.dot(&b.cross(&c));
        let den = la * lb * lc + a.dot(&b) * lc + b.dot(&c) * la + c.dot(&a) * lb;
        s += 2.0 * num.atan2(den);
    }
    s / (4.0 * std::f64::consts::PI)
}

/// The inside test (column winding number) against the generalised winding number, on random
/// points in each object's box and on points 0.2–2 mm off the surface on both sides; and the
/// voxel grid against the inside test on every lattice centre at 4 mm.
#[test]
fn inside_test_matches_the_generalised_winding_number_on_ycb() {
    use rand::{Rng, SeedableRng};
    let Some(objects) = ycb_objects() else { return };
    let h = 0.004;
    for (name, path) in &objects {
        let mesh = load_mesh(path).unwrap();
        let solid = try_solid(&mesh, name).unwrap();
        let (lo, hi) = solid.aabb();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut pts: Vec<Point3> = (0..60)
            .map(|_| {
                Point3::from(
                    lo.coords
                        + (hi - lo).component_mul(&odg_core::math::Vec3::new(
                            rng.random(),
                            rng.random(),
                            rng.random(),
                        )),
                )
            })
            .collect();
        let near = odg_geom::sample::sample_surface(&mesh, 60, 5).unwrap();
        for (i, (p, n)) in near.points.iter().zip(&near.normals).enumerate() {
            let off = 2e-4 + 1.8e-3 * (i as f64 / 60.0);
            pts.push(p + n * if i % 2 == 0 { off } else { -off });
        }
        for p in &pts {
            let gwn = generalised_winding_number(&mesh, p);
            assert!(
                (gwn - gwn.round()).abs() < 1e-3,
                "{name}: winding {gwn} at {p:?} is not an integer"
            );
            assert_eq!(
                solid.contains(p),
                gwn > 0.5,
                "{name}: inside test wrong at {p:?} (gwn {gwn})"
            );
        }
        let grid = voxelise(&solid, h).unwrap();
        let w = grid.window();
        let (k0, k1) = (
            (lo.z / h - 0.5).floor() as i64 - 1,
            (hi.z / h - 0.5).ceil() as i64 + 2,
        );
        let mut inside = 0;
        for i in w.i0..w.i1 {
            for j in w.j0..w.j1 {
                for k in k0..k1 {
                    let c = grid.centre(i, j, k);
                    let g = grid.contains_index(i, j, k);
                    inside += g as usize;
                    assert_eq!(
                        g,
                        solid.contains(&c),
                        "{name}: voxel and inside test differ at {c:?}"
                    );
                }
            }
        }
        assert!(inside > 100, "{name}: {inside} inside centres");
        let rel = (grid.volume_m3() / solid.volume_m3() - 1.0).abs();
        assert!(rel < 0.05, "{name}: voxel volume off by {rel}");
    }
}
