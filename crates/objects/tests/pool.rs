//! The built-in pool: determinism, watertightness and labels of every instance, size classes,
//! splits, point clouds, SDF consistency.

use odg_core::math::Point3;
use odg_objects::asset::max_diagonal_of_points;
use odg_objects::validate::{check_closed_manifold, connected_components};
use odg_objects::{
    BenchmarkRole, Exposure, Functionality, ObjectPool, PoolConfig, SizeClass, Split,
};
use rayon::prelude::*;

#[test]
fn same_seed_gives_identical_meshes_and_another_seed_differs() {
    let a = ObjectPool::builtin().asset("mug/003").unwrap();
    let b = ObjectPool::builtin().asset("mug/003").unwrap();
    assert_eq!(a.mesh, b.mesh, "same seed, same mesh");
    assert_eq!(a.face_parts, b.face_parts);
    let other = ObjectPool::try_builtin(PoolConfig {
        seed: 7,
        ..PoolConfig::default()
    })
    .unwrap()
    .asset("mug/003")
    .unwrap();
    assert_ne!(
        a.mesh.vertices, other.mesh.vertices,
        "a different seed gives a different instance"
    );
}

#[test]
fn metadata_is_deterministic_and_independent_of_thread_count() {
    let a = ObjectPool::builtin();
    let single = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let b = single.install(ObjectPool::builtin);
    assert_eq!(a.categories(), b.categories());
}

/// Every default instance (every category × 12): closed, edge-manifold, outward (positive volume), one
/// connected piece, a label on every face, and faces for every part.
#[test]
fn every_builtin_instance_is_watertight_connected_and_fully_labelled() {
    let pool = ObjectPool::builtin();
    let ids = pool.ids();
    assert!(ids.len() >= 86 * 12, "{} instances", ids.len());
    let failures: Vec<String> = ids
        .par_iter()
        .filter_map(|id| {
            let a = match pool.asset(id) {
                Ok(a) => a,
                Err(e) => return Some(format!("{id}: {e}")),
            };
            if let Err(e) = check_closed_manifold(&a.mesh) {
                return Some(format!("{id}: {e}"));
            }
            let vol = a.mesh.signed_volume();
            if vol <= 0.0 {
                return Some(format!("{id}: signed volume {vol} is not positive"));
            }
            let comps = connected_components(&a.mesh);
            if comps != 1 {
                return Some(format!("{id}: {comps} connected components, expected 1"));
            }
            if a.face_parts.len() != a.mesh.faces.len() {
                return Some(format!(
                    "{id}: {} labels for {} faces",
                    a.face_parts.len(),
                    a.mesh.faces.len()
                ));
            }
            if let Some(p) = a.face_parts.iter().find(|&&p| p as usize >= a.parts.len()) {
                return Some(format!("{id}: label {p} past {} parts", a.parts.len()));
            }
            let per_part = a.faces_per_part();
            if let Some(i) = per_part.iter().position(|&n| n == 0) {
                return Some(format!("{id}: part {:?} has no faces", a.parts[i].name));
            }
            None
        })
        .collect();
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn geometry_crate_sees_the_meshes_as_solids() {
    let pool = ObjectPool::builtin();
    for id in [
        "knife/000",
        "mug/001",
        "scissors/004",
        "frisbee/002",
        "toy_car/007",
    ] {
        let a = pool.asset(id).unwrap();
        let report = odg_geom::validate(&a.mesh);
        report.check_solid(id).unwrap();
        assert_eq!(report.connected_components, 1, "{id}");
    }
}

#[test]
fn the_papers_81_test_categories_exist_with_their_split() {
    use odg_objects::split::paper;
    let pool = ObjectPool::builtin();
    let expect = |names: &[&str], f: Functionality, e: Exposure| {
        for n in names {
            let c = pool.category(n).unwrap_or_else(|e| panic!("{n}: {e}"));
            assert_eq!((c.functionality, c.exposure), (f, e), "{n}");
            assert!(
                matches!(c.benchmark_role, BenchmarkRole::Test { .. }),
                "{n}: {:?}",
                c.benchmark_role
            );
        }
    };
    use Exposure::*;
    use Functionality::*;
    expect(&paper::FUNCTIONAL_SEEN, Functional, Seen);
    expect(&paper::FUNCTIONAL_UNSEEN, Functional, Unseen);
    expect(&paper::NON_FUNCTIONAL_SEEN, NonFunctional, Seen);
    expect(&paper::NON_FUNCTIONAL_UNSEEN, NonFunctional, Unseen);
    for n in paper::REAL_ROBOT_CATEGORIES {
        let c = pool.category(n).unwrap_or_else(|e| panic!("{n}: {e}"));
        assert_eq!(
            c.exposure, Unseen,
            "{n}: real-robot objects are never trained on"
        );
        assert_eq!(c.benchmark_role, BenchmarkRole::RealRobot, "{n}");
    }
    // The paper's pool has 105 categories of which 81 are tested; ours keeps the rest as
    // training variety.
    assert!(pool.categories().len() >= 86, "{}", pool.categories().len());
    assert!(pool.categories().iter().all(|c| c.instances.len() >= 12));
    let names: std::collections::BTreeSet<&str> =
        pool.categories().iter().map(|c| c.name.as_str()).collect();
    assert_eq!(
        names.len(),
        pool.categories().len(),
        "category names are unique"
    );
}

/// The test split is the paper's: 25 / 5 / 46 / 5 categories, 3 instances each (243); the
/// real-robot objects are in the reserve split; no held-out instance is trainable.
#[test]
fn splits_are_the_papers_and_keep_held_out_instances_out_of_training() {
    let pool = ObjectPool::builtin();
    let mut test_categories = std::collections::BTreeMap::new();
    let (mut test_instances, mut reserve_instances) = (0, 0);
    for c in pool.categories() {
        let count = |s: Split| c.instances.iter().filter(|i| i.split == s).count();
        let (tests, reserves, train) = (
            count(Split::Test),
            count(Split::Reserve),
            c.instances
                .iter()
                .filter(|i| i.split.is_trainable())
                .count(),
        );
        test_instances += tests;
        reserve_instances += reserves;
        match c.benchmark_role {
            BenchmarkRole::Test { real_robot } => {
                assert_eq!(tests, 3, "{}: {tests} test instances", c.name);
                assert_eq!(reserves, usize::from(real_robot), "{}", c.name);
                *test_categories
                    .entry((
                        c.functionality == Functionality::Functional,
                        c.exposure == Exposure::Seen,
                    ))
                    .or_insert(0) += 1;
            }
            BenchmarkRole::TrainOnly => {
                assert_eq!((tests, reserves), (0, 0), "{}", c.name);
                assert_eq!(
                    c.exposure,
                    Exposure::Seen,
                    "{}: train-only must be seen",
                    c.name
                );
            }
            BenchmarkRole::RealRobot => assert_eq!((tests, reserves), (0, 3), "{}", c.name),
        }
        match c.exposure {
            Exposure::Unseen => assert_eq!(train, 0, "{}: unseen categories never train", c.name),
            Exposure::Seen => assert_eq!(train, c.instances.len() - tests - reserves, "{}", c.name),
        }
        for i in &c.instances {
            if matches!(i.split, Split::Test | Split::Reserve | Split::UnseenReserve) {
                assert!(!i.split.is_trainable(), "{}", i.id);
            }
            // Unseen categories keep pairs (for wider evaluation): their representative is an
            // unseen-reserve instance, never a test or reserve one.
            if matches!(i.split, Split::Test | Split::Reserve) {
                assert!(
                    !i.representative,
                    "{}: a held-out instance is no representative",
                    i.id
                );
            }
        }
    }
    let at = |f: bool, e: Exposure| {
        test_categories
            .get(&(f, e == Exposure::Seen))
            .copied()
            .unwrap_or(0)
    };
    assert_eq!(
        [
            at(true, Exposure::Seen),
            at(true, Exposure::Unseen),
            at(false, Exposure::Seen),
            at(false, Exposure::Unseen)
        ],
        [25, 5, 46, 5]
    );
    assert_eq!(test_instances, 243);
    assert_eq!(reserve_instances, 5 * 3 + 5);
}

#[test]
fn every_instance_has_a_hand_sized_extent() {
    // From a 2 cm candy to a 40 cm frying pan: the hand must be able to hold it somewhere.
    let pool = ObjectPool::builtin();
    for c in pool.categories() {
        for i in &c.instances {
            let smallest = i.extents_m.iter().copied().fold(f64::INFINITY, f64::min);
            assert!(
                (0.03..=0.50).contains(&i.max_diagonal_m) && smallest >= 0.005,
                "{}: diagonal {:.3} m, extents {:?}",
                i.id,
                i.max_diagonal_m,
                i.extents_m
            );
        }
    }
}

#[test]
fn size_classes_match_the_designed_ranges_and_pairs_have_representatives() {
    let pool = ObjectPool::builtin();
    let cfg = pool.config().size_classes;
    let mut pairs = 0;
    for c in pool.categories() {
        let spec = odg_objects::find_category(&c.name).unwrap();
        assert_eq!(
            c.size_class_count, spec.designed_size_classes,
            "{}: σ = {:.4} m",
            c.name, c.diagonal_std_m
        );
        // The count follows the documented thresholds.
        let expected = if c.diagonal_std_m <= cfg.one_class_max_std_m() {
            1
        } else if c.diagonal_std_m <= cfg.two_class_max_std_m() {
            2
        } else {
            3
        };
        assert_eq!(c.size_class_count, expected, "{}", c.name);
        assert_eq!(c.pairs.len(), c.size_class_count as usize);
        for p in &c.pairs {
            pairs += 1;
            let rep = pool.info(&p.representative_id).unwrap();
            assert!(
                rep.representative && rep.split != Split::Test,
                "{}: representative {} must not be a test instance",
                c.name,
                rep.id
            );
            assert_eq!(rep.size_class, p.size_class);
            assert!(p.instance_ids.contains(&rep.id));
        }
        // Larger classes hold larger diagonals.
        let max_of = |k: SizeClass| {
            c.instances
                .iter()
                .filter(|i| i.size_class == k)
                .map(|i| i.max_diagonal_m)
                .fold(0.0, f64::max)
        };
        let min_of = |k: SizeClass| {
            c.instances
                .iter()
                .filter(|i| i.size_class == k)
                .map(|i| i.max_diagonal_m)
                .fold(9.0, f64::min)
        };
        if c.size_class_count >= 2 {
            assert!(
                max_of(SizeClass::Small) <= min_of(SizeClass::Large),
                "{}",
                c.name
            );
        }
    }
    assert_eq!(pairs, pool.pairs().len());
    assert!(pool.categories().iter().any(|c| c.size_class_count == 3));
    assert!(pool.categories().iter().any(|c| c.size_class_count == 2));
}

#[test]
fn analytic_diagonal_matches_the_mesh_and_objects_are_centred() {
    let pool = ObjectPool::builtin();
    for id in [
        "bottle/002",
        "knife/005",
        "teapot/001",
        "banana/004",
        "toy_animal/003",
    ] {
        let info = pool.info(id).unwrap().clone();
        let a = pool.asset(id).unwrap();
        let pts: Vec<Point3> = a.mesh.vertices.iter().map(|v| Point3::from(*v)).collect();
        let d_mesh = max_diagonal_of_points(&pts);
        let cell = match a.source {
            odg_objects::asset::AssetSource::Procedural { cell_m, .. } => cell_m,
            _ => unreachable!(),
        };
        assert!(
            (d_mesh - info.max_diagonal_m).abs() < 0.01 * info.max_diagonal_m + 2.0 * cell,
            "{id}: mesh {d_mesh} vs analytic {}",
            info.max_diagonal_m
        );
        let (lo, hi) = a.mesh.aabb().unwrap();
        for k in 0..3 {
            assert!(
                (lo[k] + hi[k]).abs() < 2.0 * cell,
                "{id}: axis {k} not centred: {} .. {}",
                lo[k],
                hi[k]
            );
            assert!(
                (hi[k] - lo[k] - info.extents_m[k]).abs() < 2.0 * cell,
                "{id}: extent {k}"
            );
        }
    }
}

#[test]
fn realistic_sizes_in_metres() {
    let pool = ObjectPool::builtin();
    let range = |name: &str, axis: usize, lo: f64, hi: f64| {
        for i in &pool.category(name).unwrap().instances {
            let e = i.extents_m[axis];
            assert!(
                (lo..=hi).contains(&e),
                "{}: extent {axis} = {e} m outside {lo}..{hi}",
                i.id
            );
        }
    };
    range("mug", 2, 0.07, 0.12);
    range("kettle", 2, 0.15, 0.25);
    range("knife", 0, 0.20, 0.30);
    range("ball", 0, 0.04, 0.16);
    range("egg", 2, 0.05, 0.07);
}

#[test]
fn sdf_is_zero_on_the_mesh_and_negative_inside() {
    let pool = ObjectPool::builtin();
    let shape = pool.shape("cup/004").unwrap();
    let a = pool.asset("cup/004").unwrap();
    for v in a.mesh.vertices.iter().step_by(97) {
        let d = shape.signed_distance(&Point3::from(*v));
        assert!(
            d.abs() < shape.cell_m,
            "vertex {v:?} is {d} m from the zero set"
        );
    }
    // The cup's wall is 3 mm: a point in the wall is inside, the cavity and far away outside.
    let (lo, hi) = a.mesh.aabb().unwrap();
    let mid_z = 0.5 * (lo.z + hi.z);
    assert!(
        shape.signed_distance(&Point3::new(0.0, 0.0, mid_z)) > 0.0,
        "the cavity is empty"
    );
    assert!(shape.signed_distance(&Point3::new(0.0, 0.0, hi.z + 0.05)) > 0.04);
}

#[test]
fn point_cloud_has_2048_labelled_coloured_points_on_the_surface() {
    let pool = ObjectPool::builtin();
    let a = pool.asset("knife/002").unwrap();
    let shape = pool.shape("knife/002").unwrap();
    let pc = a.default_point_cloud();
    assert_eq!(pc.points.len(), 2048);
    assert_eq!(pc.normals.len(), 2048);
    assert_eq!(pc.part_ids.len(), 2048);
    assert_eq!(pc.colours_rgb.len(), 2048);
    for i in 0..2048 {
        let n = odg_core::math::Vec3::from(pc.normals[i]).norm();
        assert!((n - 1.0).abs() < 1e-9, "normal {i} has length {n}");
        assert_eq!(
            pc.colours_rgb[i],
            a.parts[pc.part_ids[i] as usize].colour_rgb
        );
        let d = shape.signed_distance(&Point3::from(pc.points[i]));
        assert!(d.abs() < shape.cell_m, "point {i} is {d} m off the surface");
    }
    // Both parts are sampled, and the blade (avoid) and handle (use) are distinct parts.
    assert!(pc.part_ids.contains(&0) && pc.part_ids.contains(&1));
    assert_eq!(pc, a.default_point_cloud(), "same seed, same cloud");
    // Farthest point sampling spreads points: no two closer than 1 mm.
    let p0 = Point3::from(pc.points[0]);
    let nearest = pc.points[1..]
        .iter()
        .map(|q| (Point3::from(*q) - p0).norm())
        .fold(f64::INFINITY, f64::min);
    assert!(
        nearest > 1e-3,
        "nearest neighbour of point 0 at {nearest} m"
    );
}

#[test]
fn part_labels_follow_the_geometry() {
    // A knife's blade is towards +x, the handle towards -x (the documented frame).
    let a = ObjectPool::builtin().asset("knife/001").unwrap();
    let mean_x = |part: u16| {
        let xs: Vec<f64> = (0..a.mesh.faces.len())
            .filter(|&f| a.face_parts[f] == part)
            .map(|f| a.mesh.triangle(f)[0].x)
            .collect();
        xs.iter().sum::<f64>() / xs.len() as f64
    };
    let handle = a.parts.iter().position(|p| p.name == "handle").unwrap() as u16;
    let blade = a.parts.iter().position(|p| p.name == "blade").unwrap() as u16;
    assert!(
        mean_x(handle) < -0.03 && mean_x(blade) > 0.02,
        "handle at {}, blade at {}",
        mean_x(handle),
        mean_x(blade)
    );
    assert_eq!(a.parts[blade as usize].role, odg_objects::PartRole::Avoid);
    assert_eq!(a.parts[handle as usize].role, odg_objects::PartRole::Use);
}

#[test]
fn bad_ids_and_settings_are_errors() {
    let pool = ObjectPool::builtin();
    assert!(matches!(
        pool.info("mug"),
        Err(odg_objects::ObjectsError::BadId { .. })
    ));
    assert!(matches!(
        pool.info("mug/x1"),
        Err(odg_objects::ObjectsError::BadId { .. })
    ));
    let e = pool.info("teacup/001").unwrap_err();
    assert!(
        matches!(e, odg_objects::ObjectsError::UnknownCategory { .. })
            && e.to_string().contains("did you mean")
            && e.to_string().contains("teapot"),
        "{e}"
    );
    assert_eq!(pool.info("Frying pan/001").unwrap().id, "frying_pan/001");
    assert!(matches!(
        pool.info("mug/012"),
        Err(odg_objects::ObjectsError::NoSuchInstance { .. })
    ));
    let e = ObjectPool::try_builtin(PoolConfig {
        instances_per_category: 3,
        ..PoolConfig::default()
    })
    .unwrap_err();
    assert!(e.to_string().contains("instances_per_category"), "{e}");
}

#[test]
fn more_instances_on_request() {
    let pool = ObjectPool::try_builtin(PoolConfig {
        instances_per_category: 20,
        ..PoolConfig::default()
    })
    .unwrap();
    assert_eq!(pool.category("hammer").unwrap().instances.len(), 20);
    assert!(pool.asset("hammer/019").is_ok());
}
