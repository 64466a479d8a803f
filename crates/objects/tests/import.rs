//! Importers: the Omni6DPose fixture, manifests (good and bad), and the real YCB scans from
//! `../shared/assets/ycb` (skipped with a message when absent).

use odg_core::Mesh;
use odg_core::math::Point3;
use odg_objects::import::manifest::import_manifest;
use odg_objects::import::omni6dpose::import_omni6dpose;
use odg_objects::import::{ImportConfig, ImportTarget, Units, import_mesh_file};
use odg_objects::validate::check_closed_manifold;
use odg_objects::{Exposure, Functionality, ObjectsError, SizeClassConfig, Split};
use std::path::{Path, PathBuf};

fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

fn repairs(a: &odg_objects::ObjectAsset) -> Vec<String> {
    match &a.source {
        odg_objects::asset::AssetSource::Imported { repairs, .. } => repairs.clone(),
        _ => panic!("{} is not imported", a.id),
    }
}

fn assert_solid(a: &odg_objects::ObjectAsset) {
    check_closed_manifold(&a.mesh).unwrap_or_else(|e| panic!("{}: {e}", a.id));
    odg_geom::validate(&a.mesh).check_solid(&a.id).unwrap();
    assert_eq!(a.face_parts.len(), a.mesh.faces.len());
}

fn write_obj(path: &Path, m: &Mesh, scale: f64) {
    let mut s = String::new();
    for v in &m.vertices {
        s.push_str(&format!(
            "v {} {} {}\n",
            v[0] * scale,
            v[1] * scale,
            v[2] * scale
        ));
    }
    for f in &m.faces {
        s.push_str(&format!("f {} {} {}\n", f[0] + 1, f[1] + 1, f[2] + 1));
    }
    std::fs::write(path, s).unwrap();
}

fn target(id: &str) -> ImportTarget {
    ImportTarget {
        id: id.into(),
        category: "test".into(),
        functionality: Functionality::NonFunctional,
        exposure: Exposure::Seen,
        parts: vec![],
        canonical_frame: String::new(),
        units: Units::Auto,
        expected_bbox_diagonal_m: None,
        up_axis: None,
        split: None,
        keep_frame: false,
    }
}

fn unit_box(lo: [f64; 3], hi: [f64; 3]) -> Mesh {
    odg_geom::primitives::box_mesh(Point3::from(lo), Point3::from(hi))
}

#[test]
fn omni6dpose_fixture_imports_with_units_axes_repair_and_splits() {
    let assets = import_omni6dpose(
        &fixtures().join("omni6dpose"),
        &ImportConfig::default(),
        &SizeClassConfig::default(),
    )
    .unwrap();
    assert_eq!(assets.len(), 3);
    for a in &assets {
        assert_solid(a);
        let (lo, hi) = a.mesh.aabb().unwrap();
        for k in 0..3 {
            assert!((lo[k] + hi[k]).abs() < 1e-6, "{} is centred", a.id);
        }
    }
    let by = |id: &str| assets.iter().find(|a| a.id == id).unwrap();
    // Millimetres detected from the listed dimensions: 60 x 40 x 20 mm.
    let b = by("fixture-box_001");
    let e = b.extents_m();
    assert!(
        (e[0] - 0.06).abs() < 1e-9 && (e[1] - 0.04).abs() < 1e-9 && (e[2] - 0.02).abs() < 1e-9,
        "{e:?}"
    );
    assert!(repairs(b).iter().any(|r| r.contains("millimetres")));
    assert_eq!(b.split, Some(Split::Train));
    // y up turned to z up: the 10 cm axis is now z.
    let m = by("fixture-mug_001");
    assert!((m.extents_m()[2] - 0.1).abs() < 1e-9, "{:?}", m.extents_m());
    assert_eq!(m.split, Some(Split::Test));
    assert_eq!(
        m.functionality,
        Functionality::Functional,
        "mug maps onto the built-in category"
    );
    // The open box was re-meshed into a closed solid of about the same volume.
    let o = by("fixture-bottle_001");
    assert!(
        repairs(o).iter().any(|r| r.contains("re-meshed")),
        "{:?}",
        repairs(o)
    );
    let v = o.mesh.signed_volume();
    let exact = 0.06 * 0.04 * 0.16;
    assert!((v - exact).abs() / exact < 0.05, "volume {v} vs {exact}");
}

#[test]
fn omni6dpose_bad_metadata_is_rejected_with_the_field() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("Meta")).unwrap();
    let write = |s: &str| std::fs::write(dir.path().join("Meta/obj_meta.json"), s).unwrap();
    let inst = |id: &str, class: &str| {
        format!(
            r#""{id}": {{"object_id": "{id}", "name": "n", "obj_path": "x", "class_name": "{class}", "dimensions": [10, 10, 10], "tag": {{}}}}"#
        )
    };
    write(&format!(
        r#"{{"class_list": [{{"name": "mug"}}], "instance_dict": {{{}, {}}}}}"#,
        inst("a", "mug"),
        inst("a", "mug")
    ));
    assert!(matches!(
        odg_objects::import::omni6dpose::read_obj_meta(dir.path()),
        Err(ObjectsError::DuplicateId { .. })
    ));
    write(&format!(
        r#"{{"class_list": [{{"name": "mug"}}], "instance_dict": {{{}}}}}"#,
        inst("a", "teacup")
    ));
    let e = odg_objects::import::omni6dpose::read_obj_meta(dir.path()).unwrap_err();
    assert!(
        matches!(e, ObjectsError::UnknownCategory { .. }) && e.to_string().contains("teacup"),
        "{e}"
    );
    write(r#"{"class_list": [], "instance_dict": {}}"#);
    assert!(matches!(
        odg_objects::import::omni6dpose::read_obj_meta(dir.path()),
        Err(ObjectsError::EmptyManifest { .. })
    ));
    // A listed instance without its mesh names the layout path.
    write(&format!(
        r#"{{"class_list": [{{"name": "mug"}}], "instance_dict": {{{}}}}}"#,
        inst("a", "mug")
    ));
    let e = import_omni6dpose(
        dir.path(),
        &ImportConfig::default(),
        &SizeClassConfig::default(),
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("PAM/object_meshes/a/Aligned.obj"),
        "{e}"
    );
}

#[test]
fn manifest_with_face_and_vertex_labels_and_a_declared_category() {
    let dir = tempfile::tempdir().unwrap();
    let m = unit_box([0.0, 0.0, 0.0], [0.1, 0.05, 0.03]);
    write_obj(&dir.path().join("a.obj"), &m, 1000.0); // millimetres
    write_obj(&dir.path().join("b.obj"), &m, 1.0);
    let face_parts: Vec<u16> = (0..m.faces.len()).map(|f| (f % 2) as u16).collect();
    let vertex_parts: Vec<u16> = (0..m.vertices.len())
        .map(|v| (m.vertices[v][0] > 0.05) as u16)
        .collect();
    let manifest = serde_json::json!({
        "categories": [{"name": "brick", "functionality": "non_functional", "exposure": "unseen", "canonical_frame": "long side along x",
            "parts": [{"name": "left", "role": "use", "affords": ["hold"], "colour_rgb": [1, 2, 3]},
                      {"name": "right", "role": "avoid", "colour_rgb": [4, 5, 6]}]}],
        "objects": [
            {"id": "a", "category": "brick", "mesh": "a.obj", "face_parts": face_parts},
            {"id": "b", "category": "brick", "mesh": "b.obj", "units": "m", "vertex_parts": vertex_parts, "split": "test"},
            {"id": "c", "category": "knife", "mesh": "b.obj"}
        ]
    });
    let path = dir.path().join("manifest.json");
    std::fs::write(&path, manifest.to_string()).unwrap();
    let assets =
        import_manifest(&path, &ImportConfig::default(), &SizeClassConfig::default()).unwrap();
    assert_eq!(assets.len(), 3);
    for a in &assets {
        assert_solid(a);
    }
    assert_eq!(
        assets[0].face_parts, face_parts,
        "face labels kept (the box was already a solid)"
    );
    assert!(
        (assets[0].extents_m()[0] - 0.1).abs() < 1e-9,
        "millimetres detected"
    );
    assert!(
        repairs(&assets[0])
            .iter()
            .any(|r| r.contains("millimetres"))
    );
    assert_eq!(assets[1].split, Some(Split::Test));
    assert_eq!(assets[1].exposure, Exposure::Unseen);
    // Vertex labels: a face takes the majority of its corners; faces at x = 0.1 are all "right".
    for (f, tri) in m.faces.iter().enumerate() {
        if tri.iter().all(|&v| m.vertices[v as usize][0] > 0.05) {
            assert_eq!(assets[1].face_parts[f], 1);
        }
    }
    // A built-in category without labels: one neutral part.
    assert_eq!(assets[2].parts.len(), 1);
    assert_eq!(assets[2].functionality, Functionality::Functional);
    assert!(assets.iter().all(|a| a.size_class.is_some()));
}

fn manifest_error(objects: serde_json::Value, categories: serde_json::Value) -> ObjectsError {
    let dir = tempfile::tempdir().unwrap();
    let m = unit_box([0.0, 0.0, 0.0], [0.1, 0.05, 0.03]);
    write_obj(&dir.path().join("a.obj"), &m, 1.0);
    std::fs::write(
        dir.path().join("garbage.obj"),
        "this is not\0 an obj\nf 1 2 3\n",
    )
    .unwrap();
    let path = dir.path().join("manifest.json");
    std::fs::write(
        &path,
        serde_json::json!({"categories": categories, "objects": objects}).to_string(),
    )
    .unwrap();
    import_manifest(&path, &ImportConfig::default(), &SizeClassConfig::default()).unwrap_err()
}

#[test]
fn bad_manifests_name_the_problem() {
    let none = serde_json::json!([]);
    let e = manifest_error(serde_json::json!([]), none.clone());
    assert!(matches!(e, ObjectsError::EmptyManifest { .. }), "{e}");
    let e = manifest_error(
        serde_json::json!([{"id": "x", "category": "teacup", "mesh": "a.obj"}]),
        none.clone(),
    );
    assert!(
        matches!(e, ObjectsError::UnknownCategory { .. }) && e.to_string().contains("teacup"),
        "{e}"
    );
    let e = manifest_error(
        serde_json::json!([{"id": "x", "category": "mug", "mesh": "a.obj"}, {"id": "x", "category": "mug", "mesh": "a.obj"}]),
        none.clone(),
    );
    assert!(
        matches!(
            e,
            ObjectsError::DuplicateId {
                first: 0,
                second: 1,
                ..
            }
        ),
        "{e}"
    );
    let e = manifest_error(
        serde_json::json!([{"id": "x", "category": "mug", "mesh": "a.obj", "face_parts": [0, 1]}]),
        none.clone(),
    );
    assert!(
        matches!(e, ObjectsError::InconsistentLabels { .. })
            && e.to_string()
                .contains("2 face labels for a mesh with 12 faces"),
        "{e}"
    );
    let e = manifest_error(
        serde_json::json!([{"id": "x", "category": "mug", "mesh": "a.obj", "face_parts": vec![5u16; 12]}]),
        none.clone(),
    );
    assert!(
        e.to_string()
            .contains("has part 5, but the category has 2 parts"),
        "{e}"
    );
    let e = manifest_error(
        serde_json::json!([{"id": "x", "category": "mug", "mesh": "garbage.obj"}]),
        none.clone(),
    );
    assert!(
        matches!(e, ObjectsError::MeshLoad { .. }) && e.to_string().contains("garbage.obj"),
        "{e}"
    );
    let e = manifest_error(
        serde_json::json!([{"id": "x", "category": "mug", "mesh": "missing.obj"}]),
        none.clone(),
    );
    assert!(e.to_string().contains("missing.obj"), "{e}");
    let e = manifest_error(
        serde_json::json!([{"id": "x", "category": "mug", "mesh": "a.obj", "colour": 3}]),
        none.clone(),
    );
    assert!(
        matches!(e, ObjectsError::Manifest { .. }) && e.to_string().contains("colour"),
        "{e}"
    );
    let e = manifest_error(
        serde_json::json!([{"id": "x", "category": "mug", "mesh": "a.obj"}]),
        serde_json::json!([{"name": "mug", "functionality": "functional", "exposure": "seen", "parts": []}]),
    );
    assert!(e.to_string().contains("built-in"), "{e}");
}

#[test]
fn ambiguous_units_and_unrepairable_meshes_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    // A 5-unit box: 5 m and 5 mm are both implausible.
    write_obj(
        &dir.path().join("big.obj"),
        &unit_box([0.0; 3], [3.0, 3.0, 2.0]),
        1.0,
    );
    let e = import_mesh_file(
        &dir.path().join("big.obj"),
        &target("big"),
        None,
        &ImportConfig::default(),
    )
    .unwrap_err();
    assert!(matches!(e, ObjectsError::AmbiguousUnits { .. }), "{e}");
    // Given units win over detection.
    let mut t = target("big");
    t.units = Units::Cm;
    let a = import_mesh_file(
        &dir.path().join("big.obj"),
        &t,
        None,
        &ImportConfig::default(),
    )
    .unwrap();
    assert!((a.extents_m()[0] - 0.03).abs() < 1e-9);
    // A flat sheet encloses nothing.
    let sheet = Mesh {
        vertices: vec![
            [0.0, 0.0, 0.0],
            [0.1, 0.0, 0.0],
            [0.1, 0.1, 0.0],
            [0.0, 0.1, 0.0],
        ],
        faces: vec![[0, 1, 2], [0, 2, 3]],
    };
    write_obj(&dir.path().join("sheet.obj"), &sheet, 1.0);
    let e = import_mesh_file(
        &dir.path().join("sheet.obj"),
        &target("sheet"),
        None,
        &ImportConfig::default(),
    )
    .unwrap_err();
    assert!(
        matches!(e, ObjectsError::Unrepairable { .. }) && e.to_string().contains("sheet.obj"),
        "{e}"
    );
}

#[test]
fn non_manifold_and_inward_meshes_are_repaired() {
    let dir = tempfile::tempdir().unwrap();
    // Two boxes sharing one edge: 4 faces meet on it (non-manifold).
    let a = unit_box([0.0, 0.0, 0.0], [0.04, 0.04, 0.04]);
    let b = unit_box([0.04, 0.04, 0.0], [0.08, 0.08, 0.04]);
    let mut two = a.clone();
    let off = two.vertices.len() as u32;
    two.vertices.extend(b.vertices.iter());
    two.faces.extend(b.faces.iter().map(|f| f.map(|i| i + off)));
    write_obj(&dir.path().join("two.obj"), &two, 1.0);
    let r = import_mesh_file(
        &dir.path().join("two.obj"),
        &target("two"),
        None,
        &ImportConfig::default(),
    )
    .unwrap();
    assert_solid(&r);
    assert!(
        repairs(&r).iter().any(|l| l.contains("welded")),
        "{:?}",
        repairs(&r)
    );
    assert!(
        repairs(&r).iter().any(|l| l.contains("non-manifold")),
        "{:?}",
        repairs(&r)
    );
    let v = r.mesh.signed_volume();
    assert!(
        (v - 2.0 * 0.04f64.powi(3)).abs() / (2.0 * 0.04f64.powi(3)) < 0.1,
        "volume {v}"
    );
    // An inward-wound box is flipped, not re-meshed.
    let inward = odg_geom::validate::flip_faces(&a);
    write_obj(&dir.path().join("inward.obj"), &inward, 1.0);
    let r = import_mesh_file(
        &dir.path().join("inward.obj"),
        &target("inward"),
        None,
        &ImportConfig::default(),
    )
    .unwrap();
    assert_solid(&r);
    assert_eq!(r.mesh.faces.len(), 12);
    assert!(repairs(&r).iter().any(|l| l.contains("flipped")));
}

fn ycb_objects() -> Option<Vec<PathBuf>> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/assets/ycb");
    if !dir.is_dir() {
        eprintln!(
            "SKIPPED: {} is absent (the shared YCB assets are not beside this checkout)",
            dir.display()
        );
        return None;
    }
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.path().join("textured_simple_reoriented.obj"))
        .filter(|p| p.is_file())
        .collect();
    v.sort();
    Some(v)
}

#[test]
fn every_ycb_scan_imports_as_a_centred_watertight_solid() {
    let Some(paths) = ycb_objects() else { return };
    assert_eq!(paths.len(), 10, "{paths:?}");
    for p in &paths {
        let name = p.parent().unwrap().file_name().unwrap().to_str().unwrap();
        let a = import_mesh_file(p, &target(name), None, &ImportConfig::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_solid(&a);
        assert!(
            (0.05..0.40).contains(&a.max_diagonal_m),
            "{name}: diagonal {} m (metres kept)",
            a.max_diagonal_m
        );
        let (lo, hi) = a.mesh.aabb().unwrap();
        assert!(
            (0..3).all(|k| (lo[k] + hi[k]).abs() < 1e-9),
            "{name} centred"
        );
        assert!(
            a.mesh.signed_volume() > 1e-6,
            "{name}: volume {}",
            a.mesh.signed_volume()
        );
    }
}

#[test]
fn damaged_and_millimetre_ycb_scans_are_repaired_and_rescaled() {
    let Some(paths) = ycb_objects() else { return };
    let p = paths
        .iter()
        .find(|p| p.to_string_lossy().contains("MustardBottle"))
        .unwrap();
    let original = import_mesh_file(p, &target("mustard"), None, &ImportConfig::default()).unwrap();
    let v0 = original.mesh.signed_volume();
    // Punch holes: drop every 50th face, and write it in millimetres.
    let mut damaged = original.mesh.clone();
    damaged.faces = damaged
        .faces
        .iter()
        .enumerate()
        .filter(|(i, _)| i % 50 != 7)
        .map(|(_, f)| *f)
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mustard_mm.obj");
    write_obj(&path, &damaged, 1000.0);
    let r = import_mesh_file(&path, &target("mustard_mm"), None, &ImportConfig::default()).unwrap();
    assert_solid(&r);
    let log = repairs(&r);
    assert!(log.iter().any(|l| l.contains("millimetres")), "{log:?}");
    assert!(log.iter().any(|l| l.contains("re-meshed")), "{log:?}");
    let v = r.mesh.signed_volume();
    assert!(
        (v - v0).abs() / v0 < 0.05,
        "repaired volume {v} vs original {v0}"
    );
    assert!(
        (r.max_diagonal_m - original.max_diagonal_m).abs() < 0.01,
        "{} vs {}",
        r.max_diagonal_m,
        original.max_diagonal_m
    );
}

#[test]
fn keep_frame_leaves_the_files_origin_where_it_was_and_only_converts_units() {
    let dir = tempfile::tempdir().unwrap();
    // A 6 × 4 × 2 cm box away from the origin, written in millimetres.
    let lo = [0.30, -0.10, 0.05];
    let hi = [0.36, -0.06, 0.07];
    write_obj(&dir.path().join("off.obj"), &unit_box(lo, hi), 1000.0);
    let mut t = target("off");
    t.units = Units::Mm;
    let centred = import_mesh_file(
        &dir.path().join("off.obj"),
        &t,
        None,
        &ImportConfig::default(),
    )
    .unwrap();
    let (c_lo, c_hi) = centred.mesh.aabb().unwrap();
    assert!(
        (c_lo.coords + c_hi.coords).norm() < 1e-9,
        "recentred by default"
    );
    t.keep_frame = true;
    let kept = import_mesh_file(
        &dir.path().join("off.obj"),
        &t,
        None,
        &ImportConfig::default(),
    )
    .unwrap();
    let (k_lo, k_hi) = kept.mesh.aabb().unwrap();
    for i in 0..3 {
        assert!(
            (k_lo[i] - lo[i]).abs() < 1e-9 && (k_hi[i] - hi[i]).abs() < 1e-9,
            "{k_lo} {k_hi}"
        );
    }
    assert!(
        !repairs(&kept).iter().any(|r| r.contains("recentred")),
        "{:?}",
        repairs(&kept)
    );
}
