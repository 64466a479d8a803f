//! End-to-end tests of `opendexgrasp hand`.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_opendexgrasp"))
}

fn shadow_robot_xml() -> String {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../.deps/gymnasium_robotics/assets/hand/robot.xml");
    std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e}: run bash scripts/setup", path.display()))
}

/// The `range` attribute of joint `name`, read straight from the MJCF text.
fn range_in_mjcf(xml: &str, name: &str) -> (f64, f64) {
    let at = xml
        .find(&format!("<joint name=\"{name}\""))
        .unwrap_or_else(|| panic!("joint {name} not in robot.xml"));
    let tag = &xml[at..at + xml[at..].find('>').unwrap()];
    let r = tag.find("range=\"").unwrap() + 7;
    let v: Vec<f64> = tag[r..r + tag[r..].find('"').unwrap()]
        .split_whitespace()
        .map(|t| t.parse().unwrap())
        .collect();
    (v[0], v[1])
}

#[test]
fn hand_info_json_lists_22_joints_with_the_mjcf_limits() {
    let out = bin().args(["hand", "info", "--json"]).output().unwrap();
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let info: serde_json::Value =
        serde_json::from_slice(&out.stdout).expect("hand info --json prints JSON");
    let joints = info["joints"].as_array().unwrap();
    assert_eq!(joints.len(), 22);
    assert_eq!(info["num_joints"], 22);
    let xml = shadow_robot_xml();
    for j in joints {
        let name = j["name"].as_str().unwrap();
        assert!(!name.contains("WRJ"), "wrist joint {name} must be dropped");
        let (lo, hi) = range_in_mjcf(&xml, name);
        assert_eq!(
            (
                j["lower_rad"].as_f64().unwrap(),
                j["upper_rad"].as_f64().unwrap()
            ),
            (lo, hi),
            "{name}"
        );
    }
    let names: Vec<&str> = joints.iter().map(|j| j["name"].as_str().unwrap()).collect();
    assert_eq!(names[0], "robot0:FFJ3");
    assert_eq!(names[21], "robot0:THJ0");
    assert_eq!(info["root_link"], "robot0:palm");
    let counts = &info["point_counts"];
    assert!(counts["surface_points"].as_u64().unwrap() > 1000);
    assert!(counts["contact_candidates"].as_u64().unwrap() > 50);
    assert!(counts["collision_spheres"].as_u64().unwrap() > 20);
    assert_eq!(info["links"].as_array().unwrap().len(), 23);
}

#[test]
fn hand_info_loads_a_second_mjcf_hand() {
    let Some(shared) = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared")
        .canonicalize()
        .ok()
    else {
        println!("skipped: ../shared is absent");
        return;
    };
    let mjcf = shared.join("peer/dexgraspbench-example/hand/right_hand.xml");
    if !mjcf.is_file() {
        println!("skipped: {} is absent", mjcf.display());
        return;
    }
    let out = bin()
        .args(["hand", "info", "--json", "--mjcf"])
        .arg(&mjcf)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let info: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(info["root_link"], "rh_palm");
    assert_eq!(info["num_joints"], 22);
}

#[test]
fn hand_info_text_and_bench_run() {
    let out = bin().args(["hand", "info"]).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("robot0:THJ0") && text.contains("contact candidates"),
        "{text}"
    );
    let out = bin()
        .args(["hand", "bench", "--poses", "20", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let b: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(b["fk_poses_per_s"].as_f64().unwrap() > 0.0);
    assert_eq!(b["poses"], 20);
}

#[test]
fn hand_info_on_a_missing_mjcf_fails_naming_it() {
    let out = bin()
        .args(["hand", "info", "--mjcf", "/no/such/hand.xml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("/no/such/hand.xml"), "{err}");
    let out = bin()
        .args(["hand", "bench", "--poses", "0"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--poses 0"));
    let out = bin()
        .args(["hand", "info", "--root", "x"])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(2),
        "--root needs --mjcf (a usage error)"
    );
}
