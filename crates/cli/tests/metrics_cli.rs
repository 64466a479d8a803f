//! End-to-end tests of `opendexgrasp metrics` (and `metrics bench`).
//! The YCB tests read `../shared/assets/ycb` and skip with a message when it is absent; the
//! hand comes from `.deps` (run `bash scripts/setup`).

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_opendexgrasp"))
}

fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn ycb_dir() -> Option<PathBuf> {
    let d = repo_root().join("../shared/assets/ycb");
    if d.is_dir() {
        Some(d)
    } else {
        println!(
            "skipped: {} is absent (the shared assets are not beside the checkout)",
            d.display()
        );
        None
    }
}

fn require_setup() {
    let mjcf = repo_root().join(".deps/gymnasium_robotics/assets/hand/reach.xml");
    assert!(
        mjcf.is_file(),
        "the Shadow Hand MJCF is missing at {}: run bash scripts/setup",
        mjcf.display()
    );
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("odg-metrics-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A grasp entry: root at `t` with identity rotation, fingers straight.
fn action(t: [f64; 3]) -> String {
    let mut v = vec![t[0], t[1], t[2], 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    v.extend(std::iter::repeat_n(0.0, 22));
    format!("{{\"action\": {}}}", serde_json::to_string(&v).unwrap())
}

fn run_ok(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "failed: {}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn run_err(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    assert!(
        !out.status.success(),
        "expected failure, got: {}",
        String::from_utf8_lossy(&out.stdout)
    );
    String::from_utf8(out.stderr).unwrap()
}

#[test]
fn metrics_runs_on_every_ycb_object() {
    let Some(ycb) = ycb_dir() else { return };
    require_setup();
    let dir = scratch("ycb");
    let mut objects: Vec<PathBuf> = std::fs::read_dir(&ycb)
        .unwrap()
        .filter_map(|e| Some(e.ok()?.path().join("textured_simple_reoriented.obj")))
        .filter(|p| p.is_file())
        .collect();
    objects.sort();
    assert_eq!(
        objects.len(),
        10,
        "expected the ten YCB objects in {}",
        ycb.display()
    );
    for obj in &objects {
        let name = obj
            .parent()
            .unwrap()
            .file_name()
            .unwrap()
            .to_str()
            .unwrap()
            .to_string();
        let mesh = odg_geom::load_mesh(obj).unwrap();
        let (lo, hi) = mesh.aabb().unwrap();
        let c = (lo.coords + hi.coords) / 2.0;
        // Grasp 0: the palm frame at the box centre (the hand must cut into the object);
        // grasp 1: a metre away (nothing may be reported).
        let grasps = format!(
            "{{\"grasps\": [{}, {}]}}",
            action([c.x, c.y, c.z]),
            action([c.x + 1.0, c.y, c.z])
        );
        let gpath = dir.join(format!("{name}.json"));
        std::fs::write(&gpath, grasps).unwrap();
        let out = run_ok(
            bin()
                .args(["metrics", "--json", "--object"])
                .arg(obj)
                .arg("--grasp")
                .arg(&gpath),
        );
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_eq!(v["object"]["name"], name);
        let g0 = &v["grasps"][0];
        let g1 = &v["grasps"][1];
        assert!(
            g0["penetration_depth_cm"].as_f64().unwrap() > 0.1,
            "{name}: {g0}"
        );
        assert!(
            g0["intersection_volume_cm3"].as_f64().unwrap() > 0.1,
            "{name}: {g0}"
        );
        assert!(
            g0["contact_text"]
                .as_str()
                .unwrap()
                .starts_with(&format!("Grasp on {name}: object: contacted by ")),
            "{g0}"
        );
        assert_eq!(g1["penetration_depth_cm"].as_f64().unwrap(), 0.0, "{name}");
        assert_eq!(
            g1["intersection_volume_cm3"].as_f64().unwrap(),
            0.0,
            "{name}"
        );
        assert_eq!(g1["contact_text"], format!("Grasp on {name}: no contact"));
        // The overlap can never exceed the object's own (voxelised) volume.
        let vol = v["object"]["voxel_volume_cm3"].as_f64().unwrap();
        assert!(g0["intersection_volume_cm3"].as_f64().unwrap() <= vol + 1e-9);
    }
    // Text output of one object.
    let gpath = dir.join("Banana.json");
    let text = run_ok(
        bin()
            .args(["metrics", "--object"])
            .arg(&objects[0])
            .arg("--grasp")
            .arg(&gpath),
    );
    assert!(
        text.contains("grasp 0: penetration depth")
            && text.contains(" cm³")
            && text.contains("Grasp on "),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bench_reports_per_grasp_costs() {
    let Some(ycb) = ycb_dir() else { return };
    require_setup();
    let obj = ycb.join("Banana/textured_simple_reoriented.obj");
    let out = run_ok(
        bin()
            .args(["metrics", "bench", "--grasps", "3", "--json", "--object"])
            .arg(&obj),
    );
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for key in [
        "depth_ms_per_grasp",
        "volume_ms_per_grasp",
        "contacts_ms_per_grasp",
        "object_prepare_ms",
    ] {
        assert!(v[key].as_f64().unwrap() > 0.0, "{key}: {v}");
    }
    assert_eq!(v["grasps"], 3);
    // Palms placed 1 cm inside the surface: the bench grasps do interpenetrate.
    assert!(v["mean_volume_cm3"].as_f64().unwrap() > 0.0, "{v}");
}

#[test]
fn bad_inputs_name_the_file_and_the_problem() {
    let dir = scratch("bad");
    let good_grasp = dir.join("good.json");
    std::fs::write(&good_grasp, action([0.0, 0.0, 0.0])).unwrap();

    // A grasp of the wrong length.
    let short = dir.join("short.json");
    std::fs::write(&short, "{\"action\": [0, 0, 0, 1, 0, 0, 0, 1, 0]}").unwrap();
    let cube = dir.join("cube.obj");
    odg_geom::save_mesh(&cube, &odg_geom::primitives::cube(0.05)).unwrap();
    let e = run_err(
        bin()
            .args(["metrics", "--object"])
            .arg(&cube)
            .arg("--grasp")
            .arg(&short),
    );
    assert!(
        e.contains("short.json") && e.contains("expected 31 numbers, got 9"),
        "{e}"
    );

    // Malformed JSON (NaN is not JSON either).
    let nan = dir.join("nan.json");
    std::fs::write(&nan, "{\"action\": [NaN]}").unwrap();
    let e = run_err(
        bin()
            .args(["metrics", "--object"])
            .arg(&cube)
            .arg("--grasp")
            .arg(&nan),
    );
    assert!(
        e.contains("nan.json") && e.contains("not valid JSON"),
        "{e}"
    );

    // A mesh with a hole where a solid is needed.
    let mut holed = odg_geom::primitives::cube(0.05);
    holed.faces.pop();
    let holed_path = dir.join("holed.obj");
    odg_geom::save_mesh(&holed_path, &holed).unwrap();
    let e = run_err(
        bin()
            .args(["metrics", "--object"])
            .arg(&holed_path)
            .arg("--grasp")
            .arg(&good_grasp),
    );
    assert!(
        e.contains("holed.obj")
            && e.contains("not a closed solid")
            && e.contains("3 boundary edge"),
        "{e}"
    );

    // Unknown format, NaN vertex, no faces.
    let e = run_err(
        bin()
            .args(["metrics", "--object", "thing.xyz", "--grasp"])
            .arg(&good_grasp),
    );
    assert!(
        e.contains("thing.xyz") && e.contains("unknown mesh format"),
        "{e}"
    );
    let nan_obj = dir.join("nanvert.obj");
    std::fs::write(&nan_obj, "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let e = run_err(
        bin()
            .args(["metrics", "--object"])
            .arg(&nan_obj)
            .arg("--grasp")
            .arg(&good_grasp),
    );
    assert!(
        e.contains("nanvert.obj") && e.contains("vertex 1 is not finite"),
        "{e}"
    );
    let empty_obj = dir.join("empty.obj");
    std::fs::write(&empty_obj, "v 0 0 0\n").unwrap();
    let e = run_err(
        bin()
            .args(["metrics", "--object"])
            .arg(&empty_obj)
            .arg("--grasp")
            .arg(&good_grasp),
    );
    assert!(e.contains("empty.obj") && e.contains("no faces"), "{e}");

    // Missing flags and bad numbers.
    let e = run_err(bin().args(["metrics", "--grasp"]).arg(&good_grasp));
    assert!(e.contains("--object MESH|ID is required"), "{e}");
    let e = run_err(bin().args(["metrics", "--object"]).arg(&cube));
    assert!(e.contains("--grasp GRASP.json is required"), "{e}");
    let e = run_err(
        bin()
            .args(["metrics", "--voxel-mm", "0", "--object"])
            .arg(&cube)
            .arg("--grasp")
            .arg(&good_grasp),
    );
    assert!(e.contains("--voxel-mm 0"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn weld_repair_makes_a_jittered_soup_usable() {
    require_setup();
    let dir = scratch("weld");
    // The cube as a soup whose copies of each corner differ by 1e-9 m.
    let c = odg_geom::primitives::cube(0.05);
    let mut text = String::new();
    for (fi, f) in c.faces.iter().enumerate() {
        for &i in f {
            let v = c.vertices[i as usize];
            text.push_str(&format!(
                "v {} {} {}\n",
                v[0] + 1e-9 * (fi % 3) as f64,
                v[1],
                v[2]
            ));
        }
        text.push_str(&format!("f {} {} {}\n", 3 * fi + 1, 3 * fi + 2, 3 * fi + 3));
    }
    let soup = dir.join("soup.obj");
    std::fs::write(&soup, text).unwrap();
    let g = dir.join("g.json");
    std::fs::write(&g, action([1.0, 0.0, 0.0])).unwrap();
    let e = run_err(
        bin()
            .args(["metrics", "--object"])
            .arg(&soup)
            .arg("--grasp")
            .arg(&g),
    );
    assert!(
        e.contains("not a closed solid") && e.contains("--weld-mm"),
        "{e}"
    );
    let out = run_ok(
        bin()
            .args(["metrics", "--json", "--weld-mm", "0.001", "--object"])
            .arg(&soup)
            .arg("--grasp")
            .arg(&g),
    );
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(
        (v["object"]["volume_cm3"].as_f64().unwrap() - 125.0).abs() < 1e-4,
        "{v}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
