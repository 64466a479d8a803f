//! End-to-end tests of `opendexgrasp objects`.

use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_opendexgrasp"))
}

/// A fresh scratch folder (the CLI crate has no tempfile dev-dependency).
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("odg-objects-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run_ok(args: &[&str]) -> String {
    let out = bin().args(args).output().expect("the binary runs");
    assert!(
        out.status.success(),
        "{args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("utf-8 output")
}

#[test]
fn list_json_has_the_papers_test_categories_with_split_and_size_classes() {
    let v: serde_json::Value =
        serde_json::from_str(&run_ok(&["objects", "list", "--json"])).unwrap();
    let cats = v["categories"].as_array().unwrap();
    assert!(cats.len() >= 86, "{} categories", cats.len());
    assert_eq!(v["num_test_instances"], 243);
    assert_eq!(v["num_reserve_instances"], 20);
    let tested = cats
        .iter()
        .filter(|c| c["benchmark_role"].get("test").is_some())
        .count();
    assert_eq!(tested, 81, "the paper's 81 test categories");
    for c in cats {
        let name = c["name"].as_str().unwrap();
        assert!(
            ["functional", "non_functional"].contains(&c["functionality"].as_str().unwrap()),
            "{name}"
        );
        assert!(
            ["seen", "unseen"].contains(&c["exposure"].as_str().unwrap()),
            "{name}"
        );
        let k = c["size_class_count"].as_u64().unwrap();
        assert!((1..=3).contains(&k), "{name}");
        assert_eq!(c["pairs"].as_array().unwrap().len() as u64, k, "{name}");
        assert!(c["instances"].as_array().unwrap().len() >= 12, "{name}");
    }
    let split_of = |n: &str| {
        let c = cats
            .iter()
            .find(|c| c["name"] == n)
            .unwrap_or_else(|| panic!("{n} missing"));
        format!(
            "{}/{}",
            c["functionality"].as_str().unwrap(),
            c["exposure"].as_str().unwrap()
        )
    };
    for n in [
        "bottle",
        "bowl",
        "brush",
        "can",
        "hammer",
        "knife",
        "mug",
        "scissors",
        "teapot",
        "toothbrush",
        "screwdriver",
        "spatula",
        "frying_pan",
        "kettle",
        "spray_bottle",
        "camera",
        "hair_dryer",
        "wallet",
    ] {
        assert_eq!(split_of(n), "functional/seen", "{n}");
    }
    for n in ["spoon", "cup", "dumbbell", "spanner", "whistle"] {
        assert_eq!(split_of(n), "functional/unseen", "{n}");
    }
    for n in [
        "banana",
        "ball",
        "box",
        "egg",
        "lemon",
        "orange",
        "pear",
        "carrot",
        "donut",
        "book",
        "soap",
        "tissue_box",
        "toy_car",
        "pizza",
        "keyboard",
        "toy_plane",
    ] {
        assert_eq!(split_of(n), "non_functional/seen", "{n}");
    }
    for n in ["chili", "umbrella", "frisbee", "chicken_leg", "toy_animal"] {
        assert_eq!(split_of(n), "non_functional/unseen", "{n}");
    }
    assert_eq!(
        v["num_category_size_pairs"].as_u64().unwrap() as usize,
        cats.iter()
            .map(|c| c["pairs"].as_array().unwrap().len())
            .sum::<usize>()
    );
}

#[test]
fn list_table_and_seed_flag() {
    let table = run_ok(&["objects", "list"]);
    assert!(
        table.contains("knife") && table.contains("functional/seen"),
        "{table}"
    );
    let a = run_ok(&["objects", "list", "--json", "--seed", "3"]);
    let b = run_ok(&["objects", "list", "--json", "--seed", "3"]);
    let c = run_ok(&["objects", "list", "--json"]);
    assert_eq!(a, b, "same seed, same pool");
    assert_ne!(a, c, "another seed, another pool");
}

#[test]
fn show_json_lists_parts_with_roles_dimensions_size_class_and_split() {
    let v: serde_json::Value =
        serde_json::from_str(&run_ok(&["objects", "show", "knife/002", "--json"])).unwrap();
    assert_eq!(v["category"], "knife");
    let parts = v["parts"].as_array().unwrap();
    let role = |n: &str| {
        parts.iter().find(|p| p["name"] == n).unwrap()["role"]
            .as_str()
            .unwrap()
            .to_string()
    };
    assert_eq!(role("handle"), "use");
    assert_eq!(role("blade"), "avoid");
    let length = v["extents_m"][0].as_f64().unwrap();
    assert!(
        (0.2..0.3).contains(&length),
        "a knife is 20-30 cm long, got {length} m"
    );
    assert!(["all", "small", "medium", "large"].contains(&v["size_class"].as_str().unwrap()));
    assert!(["train", "test", "unseen_reserve"].contains(&v["split"].as_str().unwrap()));
    assert_eq!(v["mesh"]["watertight"], true);
    let text = run_ok(&["objects", "show", "knife/002"]);
    assert!(
        text.contains("part blade") && text.contains("avoid"),
        "{text}"
    );
}

#[test]
fn export_writes_meshes_the_geometry_crate_reloads_as_watertight() {
    let dir = scratch("export");
    for (id, file) in [("mug/003", "mug.obj"), ("teapot/001", "teapot.ply")] {
        let out: PathBuf = dir.join(file);
        run_ok(&["objects", "export", id, "--out", out.to_str().unwrap()]);
        let mesh = odg_geom::load_mesh(&out).unwrap();
        let report = odg_geom::validate(&mesh);
        report
            .check_solid(id)
            .unwrap_or_else(|e| panic!("{id} reloaded from {file}: {e}"));
        let side: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join(format!("{file}.parts.json"))).unwrap(),
        )
        .unwrap();
        assert_eq!(
            side["face_parts"].as_array().unwrap().len(),
            mesh.faces.len(),
            "{id}: one label per face"
        );
    }
    // OBJ groups carry the part labels through the geometry crate's reader.
    let loaded = odg_geom::io::load_mesh_with_parts(&dir.join("mug.obj")).unwrap();
    let names = loaded.parts.unwrap().names;
    assert_eq!(names, vec!["body".to_string(), "handle".to_string()]);
}

#[test]
fn bad_ids_and_formats_fail_with_a_clear_message() {
    let out = bin()
        .args(["objects", "show", "teacup/001"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("unknown category \"teacup\""), "{err}");
    let out = bin().args(["objects", "show", "mug/042"]).output().unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("index 42 does not exist"));
    let dir = scratch("bad");
    let out = bin()
        .args([
            "objects",
            "export",
            "mug/001",
            "--out",
            dir.join("m.stl").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("use .obj or .ply"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = bin()
        .args(["objects", "list", "--instances", "2"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("instances_per_category"));
}

#[test]
fn import_the_omni6dpose_fixture() {
    let root =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../objects/tests/fixtures/omni6dpose");
    let dir = scratch("import");
    let v: serde_json::Value = serde_json::from_str(&run_ok(&[
        "objects",
        "import",
        "--omni6dpose",
        root.to_str().unwrap(),
        "--out-dir",
        dir.to_str().unwrap(),
        "--json",
    ]))
    .unwrap();
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 3);
    assert!(rows.iter().any(|r| {
        r["repairs"]
            .as_array()
            .unwrap()
            .iter()
            .any(|l| l.as_str().unwrap().contains("millimetres"))
    }));
    for r in rows {
        let path = dir.join(format!("{}.obj", r["id"].as_str().unwrap()));
        odg_geom::validate(&odg_geom::load_mesh(&path).unwrap())
            .check_solid("imported")
            .unwrap();
    }
}

#[test]
fn import_gives_same_stem_files_distinct_ids_and_never_overwrites_what_it_did_not_write() {
    let dir = scratch("import-safety");
    // Two dataset folders that both call their file mesh.obj.
    for folder in ["alpha", "beta"] {
        std::fs::create_dir_all(dir.join(folder)).unwrap();
        run_ok(&[
            "objects",
            "export",
            if folder == "alpha" {
                "can/000"
            } else {
                "egg/000"
            },
            "--out",
            dir.join(folder).join("mesh.obj").to_str().unwrap(),
        ]);
    }
    let out = dir.join("imported");
    let import = |mesh: &PathBuf, extra: &[&str]| {
        let mut c = bin();
        c.args(["objects", "import", "--mesh"]).arg(mesh);
        c.args(["--out-dir"]).arg(&out).args(extra);
        c.output().expect("runs")
    };
    let (a, b) = (dir.join("alpha/mesh.obj"), dir.join("beta/mesh.obj"));
    assert!(import(&a, &[]).status.success());
    assert!(import(&b, &[]).status.success());
    assert!(out.join("alpha.obj").is_file() && out.join("beta.obj").is_file());
    // Again: refused, naming the file, unless --replace.
    let again = import(&a, &[]);
    let err = String::from_utf8_lossy(&again.stderr);
    assert!(
        !again.status.success() && err.contains("alpha.obj") && err.contains("--replace"),
        "{err}"
    );
    assert!(import(&a, &["--replace"]).status.success());
    // The source itself is never replaced, even with --replace.
    let before = std::fs::read(&a).unwrap();
    let mut c = bin();
    c.args(["objects", "import", "--mesh"]).arg(&a);
    c.args(["--id", "mesh", "--replace", "--out-dir"])
        .arg(dir.join("alpha"));
    let o = c.output().expect("runs");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("never overwritten"),
        "{err}"
    );
    assert_eq!(
        std::fs::read(&a).unwrap(),
        before,
        "the source is untouched"
    );
    // A category given with a space is the pool's name.
    let v: serde_json::Value = serde_json::from_str(&run_ok(&[
        "objects",
        "import",
        "--mesh",
        b.to_str().unwrap(),
        "--category",
        "Frying pan",
        "--json",
    ]))
    .unwrap();
    assert_eq!(v[0]["category"], "frying_pan");
}

fn centroids(mesh: &odg_core::Mesh) -> Vec<[f64; 3]> {
    mesh.faces
        .iter()
        .map(|f| {
            let mut c = [0.0; 3];
            for &v in f {
                for k in 0..3 {
                    c[k] += mesh.vertices[v as usize][k] / 3.0;
                }
            }
            c
        })
        .collect()
}

#[test]
fn import_takes_part_labels_from_a_labelled_cloud_in_millimetres() {
    let dir = scratch("labelled-cloud");
    let obj = dir.join("mug.obj");
    run_ok(&[
        "objects",
        "export",
        "mug/003",
        "--out",
        obj.to_str().unwrap(),
    ]);
    let loaded = odg_geom::io::load_mesh_with_parts(&obj).unwrap();
    let truth = loaded.parts.unwrap();
    let mesh = loaded.mesh;
    // A scan in millimetres: the geometry alone as PLY, and a labelled cloud of the face
    // centroids whose `segmentation` is 10 + the part index.
    let mm = odg_core::Mesh {
        vertices: mesh
            .vertices
            .iter()
            .map(|v| v.map(|c| c * 1000.0))
            .collect(),
        faces: mesh.faces.clone(),
    };
    let scan = dir.join("scan.ply");
    odg_geom::save_mesh(&scan, &mm).unwrap();
    let write_cloud = |path: &PathBuf, offset_mm: f64| {
        let mut text = format!(
            "ply\nformat ascii 1.0\nelement vertex {}\nproperty double x\nproperty double y\nproperty double z\nproperty int segmentation\nend_header\n",
            mesh.faces.len()
        );
        for (c, p) in centroids(&mm).iter().zip(&truth.face_part) {
            text.push_str(&format!(
                "{} {} {} {}\n",
                c[0] + offset_mm,
                c[1],
                c[2],
                10 + p
            ));
        }
        std::fs::write(path, text).unwrap();
    };
    let cloud = dir.join("scan_labels.ply");
    write_cloud(&cloud, 0.0);
    let manifest = dir.join("labels.json");
    std::fs::write(
        &manifest,
        format!(
            r#"{{"property": "segmentation", "parts": [{{"label": 10, "name": "{}"}}, {{"label": 11, "name": "{}"}}]}}"#,
            truth.names[0], truth.names[1]
        ),
    )
    .unwrap();
    let out = dir.join("imported");
    let import = |cloud: &PathBuf| {
        bin()
            .args(["objects", "import", "--mesh"])
            .arg(&scan)
            .args([
                "--units",
                "mm",
                "--category",
                "mug",
                "--keep-frame",
                "--id",
                "scan",
            ])
            .arg("--labels-cloud")
            .arg(cloud)
            .arg("--label-parts")
            .arg(&manifest)
            .arg("--replace")
            .arg("--out-dir")
            .arg(&out)
            .output()
            .expect("runs")
    };
    let o = import(&cloud);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let side: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("scan.obj.parts.json")).unwrap())
            .unwrap();
    let names: Vec<&str> = side["parts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        truth.names.iter().map(String::as_str).collect::<Vec<_>>()
    );
    let handle = side["parts"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["name"] == "handle")
        .unwrap();
    assert_eq!(
        handle["role"], "use",
        "the mug's handle role, from the category"
    );
    // Each imported face (metres, re-meshed or not) carries the label of the original face
    // nearest to it.
    let imported = odg_geom::load_mesh(&out.join("scan.obj")).unwrap();
    let labels: Vec<u16> = side["face_parts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap() as u16)
        .collect();
    // (Nearest by the geometry crate's index, itself checked against brute force.)
    let original = odg_geom::nearest::PointGrid::new(&centroids(&mesh)).unwrap();
    let agree = centroids(&imported)
        .iter()
        .zip(&labels)
        .filter(|(c, l)| truth.face_part[original.nearest(c).0] == **l)
        .count();
    assert!(
        agree as f64 >= 0.95 * labels.len() as f64,
        "{agree} of {} faces agree",
        labels.len()
    );
    // A cloud in another frame (1 m off) is refused, saying why.
    let shifted = dir.join("shifted.ply");
    write_cloud(&shifted, 1000.0);
    let o = import(&shifted);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("frame and units"),
        "{err}"
    );
}

#[test]
fn sheet_writes_a_picture_per_category_and_a_table() {
    let dir = scratch("sheet");
    let md = dir.join("sheet.md");
    let o = bin()
        .args([
            "objects",
            "sheet",
            "--categories",
            "mug, Frying pan",
            "--size",
            "48",
            "--out-dir",
        ])
        .arg(dir.join("pictures"))
        .arg("--markdown")
        .arg(&md)
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for n in ["mug", "frying_pan"] {
        let png = std::fs::read(dir.join("pictures").join(format!("{n}.png"))).unwrap();
        assert!(png.starts_with(b"\x89PNG"), "{n}");
    }
    let table = std::fs::read_to_string(&md).unwrap();
    assert!(table.contains("](pictures/frying_pan.png)"), "{table}");
    let o = bin()
        .args(["objects", "sheet", "--categories", "mugg", "--out-dir"])
        .arg(dir.join("x"))
        .output()
        .expect("runs");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("did you mean mug"),
        "{err}"
    );
}
