//! The OpenDex-Scale folder kept in the repository (`data/opendex-scale`) is whole: it is
//! sealed, every file matches its manifest's size and digest, and every shard reads back with
//! the row count its summary states.

use std::path::Path;

#[test]
fn the_committed_opendex_scale_folder_matches_its_manifest_and_reads_back() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/opendex-scale");
    let manifest = odg_synth::manifest::verify(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .unwrap_or_else(|| {
            panic!(
                "{} has no manifest.json (run `opendexgrasp synth seal`)",
                dir.display()
            )
        });
    assert!(manifest.objects > 0, "an empty folder");
    let mut kept = 0;
    let mut objects = 0;
    for entry in &manifest.files {
        if !entry.name.ends_with(".summary.json") {
            continue;
        }
        let summary = odg_synth::shard::read_summary(&dir.join(&entry.name)).unwrap();
        let (shard, _) = odg_synth::shard::object_paths(&dir, &summary.object_id);
        let rows = odg_synth::shard::read_parquet(&shard).unwrap();
        assert_eq!(rows.len(), summary.kept, "{}", shard.display());
        assert!(
            rows.iter().all(|r| r.object_id == summary.object_id
                && r.sim_paper_success
                && r.sim_six_success),
            "{}: a row of another object, or one that did not pass both protocols",
            shard.display()
        );
        kept += rows.len();
        objects += 1;
    }
    assert_eq!((objects, kept), (manifest.objects, manifest.kept));
}
