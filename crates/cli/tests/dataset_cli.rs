//! End-to-end test of `opendexgrasp dataset build` and `dataset stats`, and of reading the
//! dataset with pyarrow when it is installed.

use odg_data::fixtures::{fixture_records, write_scale_shard};
use odg_data::{Dataset, HandContext, ObjectContext};
use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_opendexgrasp"))
}

fn temp(name: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("odg-dataset-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&p);
    std::fs::create_dir_all(&p).unwrap();
    p
}

#[test]
fn annotate_build_stats_and_read_from_rust_and_python() {
    let hand = HandContext::try_shadow_default().expect("the Shadow Hand: run bash scripts/setup");
    let object =
        ObjectContext::try_new(odg_objects::ObjectPool::builtin().asset("mug/000").unwrap())
            .unwrap();
    let scale = temp("scale");
    write_scale_shard(&scale, &fixture_records(&hand, &object, 5)).unwrap();
    let out = bin()
        .args(["annotate", "--in"])
        .arg(&scale)
        .args(["--annotator", "offline"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let ds = temp("ds");
    let out = bin()
        .args(["dataset", "build", "--scale"])
        .arg(&scale)
        .arg("--out")
        .arg(&ds)
        .args(["--grasp-view-px", "48", "--object-view-px", "48"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stats = bin().args(["dataset", "stats"]).arg(&ds).output().unwrap();
    let text = String::from_utf8_lossy(&stats.stdout);
    for col in [
        "categories",
        "instances",
        "grasps",
        "functional poses",
        "functional ratio",
    ] {
        assert!(text.contains(col), "{text}");
    }
    let json = bin()
        .args(["dataset", "stats", "--json"])
        .arg(&ds)
        .output()
        .unwrap();
    let st: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    let rust = Dataset::open(&ds).unwrap();
    assert_eq!(st["grasps"].as_u64().unwrap() as usize, rust.rows.len());
    assert_eq!(
        (st["categories"].as_u64(), st["instances"].as_u64()),
        (Some(1), Some(1))
    );
    assert!(rust.rows.len() >= 4);

    // A foreign shard in the dataset folder: skipped with a reason, its rows never counted.
    std::fs::copy(
        scale.join("mug__000.parquet"),
        ds.join("shards/foreign.parquet"),
    )
    .unwrap();
    let again = bin()
        .args(["dataset", "stats", "--json"])
        .arg(&ds)
        .output()
        .unwrap();
    assert!(
        String::from_utf8_lossy(&again.stderr).contains("foreign.parquet"),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    let st2: serde_json::Value = serde_json::from_slice(&again.stdout).unwrap();
    assert_eq!(st2["grasps"], st["grasps"]);
    std::fs::remove_file(ds.join("shards/foreign.parquet")).unwrap();

    let has_pyarrow = Command::new("python3")
        .args(["-c", "import pyarrow"])
        .status()
        .map(|s| s.success())
        .unwrap_or(false);
    if !has_pyarrow {
        println!(
            "SKIP: pyarrow is not importable by python3; the dataset was read with the Rust reader only"
        );
    } else {
        let script = r#"
import sys, json, pyarrow.parquet as pq
d = sys.argv[1]
m = json.load(open(d + '/manifest.json'))
n = 0
for s in m['shards']:
    t = pq.read_table(d + '/' + s['path'])
    for row in t.to_pylist():
        assert len(row['grasp']) == 31 and len(row['affordance']) == 2048
        assert len(row['descriptions']) == 5 and len(row['instructions']) == 5
        assert len(row['grasp_views']) == 3 and len(row['object_views']) == 3
        n += 1
o = pq.read_table(d + '/objects.parquet').to_pylist()
assert len(o[0]['points']) == 2048 * 3
print(n)
"#;
        let py = Command::new("python3")
            .args(["-c", script])
            .arg(&ds)
            .output()
            .unwrap();
        assert!(
            py.status.success(),
            "pyarrow failed: {}",
            String::from_utf8_lossy(&py.stderr)
        );
        assert_eq!(
            String::from_utf8_lossy(&py.stdout).trim(),
            rust.rows.len().to_string()
        );
    }
    std::fs::remove_dir_all(&scale).ok();
    std::fs::remove_dir_all(&ds).ok();
}
