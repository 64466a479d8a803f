//! End-to-end tests of the stage on the real Shadow Hand and a built-in object, with
//! fixture grasps (see [`crate::fixtures`]) written as Scale shards.

use crate::annotations::{
    AnnotateOptions, Annotator, annotate_scale, read_annotations, store_path,
};
use crate::dataset::{BuildOptions, Dataset, build_dataset};
use crate::scene::{GraspScene, HandContext, ObjectContext, grasp_key};
use odg_annotate::test_server::{Reply, ScriptedServer};
use odg_annotate::{OfflineAnnotator, VlmClient, VlmConfig, link_anatomy};
use odg_objects::ObjectPool;
use odg_synth::shard::GraspRecord;
use std::path::Path;
use std::sync::OnceLock;

pub(crate) const OBJECT: &str = "mug/000";

pub(crate) fn hand() -> &'static HandContext {
    static H: OnceLock<HandContext> = OnceLock::new();
    H.get_or_init(|| {
        HandContext::try_shadow_default().expect("the Shadow Hand: run bash scripts/setup")
    })
}

pub(crate) fn pool() -> &'static ObjectPool {
    static P: OnceLock<ObjectPool> = OnceLock::new();
    P.get_or_init(ObjectPool::builtin)
}

pub(crate) fn object() -> &'static ObjectContext {
    static O: OnceLock<ObjectContext> = OnceLock::new();
    O.get_or_init(|| ObjectContext::try_new(pool().asset(OBJECT).unwrap()).unwrap())
}

pub(crate) fn write_scale(dir: &Path, records: &[GraspRecord]) {
    crate::fixtures::write_scale_shard(dir, records).unwrap();
}

/// Builds the dataset of `scale` into a fresh folder with views of `px` pixels.
fn build_small(scale: &Path, px: u32) -> (tempfile::TempDir, crate::dataset::BuildReport) {
    let out = tempfile::tempdir().unwrap();
    let report = build_dataset(
        scale,
        out.path(),
        pool(),
        hand(),
        &BuildOptions {
            grasp_view_px: px,
            object_view_px: px,
            ..Default::default()
        },
    )
    .unwrap();
    (out, report)
}

fn records() -> &'static Vec<GraspRecord> {
    static R: OnceLock<Vec<GraspRecord>> = OnceLock::new();
    R.get_or_init(|| crate::fixtures::fixture_records(hand(), object(), 7))
}

#[test]
fn fixture_grasps_touch_the_object_and_views_differ() {
    let rs = records();
    let mut touching = 0;
    for r in rs {
        let s = GraspScene::try_new(
            hand(),
            object(),
            &grasp_key(OBJECT, r.grasp_index, r.seed),
            &r.grasp,
        )
        .unwrap();
        touching += !s.contacts.parts.is_empty() as usize;
    }
    assert!(
        touching >= 4,
        "{touching} of {} fixtures touch the mug",
        rs.len()
    );
    let s = GraspScene::try_new(hand(), object(), "k", &rs[0].grasp).unwrap();
    let cfg = odg_render::RenderConfig::with_size(64);
    let mut views = s.grasp_views(object(), &cfg).unwrap();
    views.extend(object().object_views(&cfg).unwrap());
    for (i, v) in views.iter().enumerate() {
        assert!(
            v.count_not(cfg.background_rgb) > 64 * 64 / 20,
            "view {i} is nearly empty"
        );
        // The hand colour appears in the grasp views only.
        let hand_px = v
            .rgb
            .chunks_exact(3)
            .filter(|p| p[2] as u16 > p[0] as u16 + 30 && p[2] as u16 > p[1] as u16 + 10)
            .count();
        if i < 3 {
            assert!(hand_px > 20, "grasp view {i} shows no hand ({hand_px} px)");
        } else {
            assert_eq!(hand_px, 0, "object view {i} shows the hand");
        }
    }
    for i in 0..views.len() {
        for j in i + 1..views.len() {
            assert!(
                views[i].mean_abs_difference(&views[j]).unwrap() > 1.0,
                "views {i} and {j} are the same"
            );
        }
    }
    let a = s.affordance(object(), &Default::default());
    assert_eq!(a.len(), 2048);
    assert!(a.iter().all(|v| (0.0..=1.0).contains(v)));
    assert!(a.iter().any(|v| *v > 0.7), "some point lies under the hand");
    assert!(
        a.iter().any(|v| *v == 0.0),
        "some point is beyond the cut-off"
    );
}

#[test]
fn offline_annotate_then_build_then_read_with_bad_inputs_skipped() {
    let scale = tempfile::tempdir().unwrap();
    let mut rs = records().clone();
    // A grasp whose renders (and kinematics) cannot work: a NaN in its action.
    let mut broken = rs[0].clone();
    broken.grasp_index = 99;
    broken.grasp[4] = f64::NAN;
    rs.push(broken);
    write_scale(scale.path(), &rs);
    // A foreign Parquet file in the Scale folder.
    crate::table::write_table(
        &scale.path().join("foreign.parquet"),
        "message other { required int32 x; }",
        vec![crate::table::Column::I32(vec![1, 2])],
    )
    .unwrap();
    let opts = AnnotateOptions::new(Annotator::Offline(OfflineAnnotator::default()));
    let rep = annotate_scale(scale.path(), pool(), hand(), &opts).unwrap();
    assert!(
        rep.skipped
            .iter()
            .any(|s| s.what.ends_with("foreign.parquet")
                && s.reason.contains("not an OpenDex-Scale shard")),
        "{:?}",
        rep.skipped
    );
    assert!(
        rep.skipped
            .iter()
            .any(|s| s.what == grasp_key(OBJECT, 99, 7) && s.reason.contains("NaN")),
        "{:?}",
        rep.skipped
    );
    assert!(rep.annotated >= 4, "{rep:?}");
    let (stored, bad) = read_annotations(&store_path(
        scale.path(),
        &scale.path().join("mug__000.parquet"),
    ))
    .unwrap();
    assert!(bad.is_empty());
    assert_eq!(stored.len(), rep.annotated);
    assert!(stored.iter().all(|a| a.grasp_index != 99));
    // Offline annotations agree with the contacts: only touching digits are named.
    let types: Vec<&str> = stored
        .iter()
        .filter_map(|a| a.record.grasp_type.as_deref())
        .collect();
    println!("fixture grasp types: {types:?}");
    for a in &stored {
        let touching: std::collections::BTreeSet<&str> = a
            .contacts
            .iter()
            .filter_map(|c| link_anatomy(&c.link))
            .map(|(f, _)| f.word())
            .collect();
        for d in &a.record.annotation.descriptions {
            assert!(
                d.to_lowercase()
                    .contains(a.record.grasp_type.as_deref().unwrap()),
                "{d}"
            );
            let d = d
                .replace("palm off", "")
                .replace("palm clear", "")
                .replace("palm and thumb free", "");
            for w in ["thumb", "index", "middle", "ring", "little", "palm"] {
                if d.contains(w) {
                    assert!(
                        touching.contains(w),
                        "{d:?} names {w}, contacts {touching:?}"
                    );
                }
            }
        }
        assert!(
            a.contacts
                .iter()
                .any(|c| c.part == a.record.instruction_parts[0])
        );
    }
    // Resumable: a second run annotates nothing new.
    let again = annotate_scale(scale.path(), pool(), hand(), &opts).unwrap();
    assert_eq!(again.annotated, 0);
    assert_eq!(again.already_annotated, rep.annotated);

    let (out, build) = build_small(scale.path(), 32);
    assert_eq!(build.manifest.stats.grasps, rep.annotated);
    // A foreign shard dropped into the dataset is skipped by the reader, never read.
    std::fs::copy(
        scale.path().join("mug__000.parquet"),
        out.path().join("shards/intruder.parquet"),
    )
    .unwrap();
    let ds = Dataset::open(out.path()).unwrap();
    assert!(
        ds.skipped
            .iter()
            .any(|s| s.what.ends_with("intruder.parquet")),
        "{:?}",
        ds.skipped
    );
    assert_eq!(ds.rows.len(), rep.annotated);
    let st = ds.stats();
    assert_eq!(
        (st.categories, st.instances, st.grasps),
        (1, 1, rep.annotated)
    );
    assert_eq!(
        st.functional_poses,
        ds.rows.iter().filter(|r| r.functional).count()
    );
    assert_eq!(ds.objects.len(), 1);
    assert_eq!(ds.objects[0].points.len(), 2048 * 3);
    for r in &ds.rows {
        assert_eq!(r.grasp.len(), 31);
        assert_eq!(r.affordance.len(), 2048);
        assert_eq!(
            (
                r.descriptions.len(),
                r.instructions.len(),
                r.instruction_parts.len()
            ),
            (5, 5, 5)
        );
        assert_eq!(r.annotator, "offline-v1");
        for v in r.object_views.iter().chain(&r.grasp_views) {
            assert!(out.path().join(v).is_file(), "{v}");
        }
    }
    // A stored annotation edited into an invalid one is refused at build time.
    let store = store_path(scale.path(), &scale.path().join("mug__000.parquet"));
    let text = std::fs::read_to_string(&store).unwrap();
    let first = text.lines().next().unwrap();
    let mut v: serde_json::Value = serde_json::from_str(first).unwrap();
    v["record"]["annotation"]["descriptions"][1] =
        v["record"]["annotation"]["descriptions"][0].clone();
    std::fs::write(&store, text.replacen(first, &v.to_string(), 1)).unwrap();
    let (_out2, b2) = build_small(scale.path(), 16);
    assert_eq!(b2.manifest.stats.grasps, rep.annotated - 1);
    assert!(
        b2.manifest
            .skipped
            .iter()
            .any(|s| s.reason.contains("stored annotation is invalid"))
    );
}

#[test]
fn vlm_annotation_fills_the_schema_retries_and_resumes_without_losing_grasps() {
    let scale = tempfile::tempdir().unwrap();
    let rs: Vec<GraspRecord> = records().iter().take(3).cloned().collect();
    write_scale(scale.path(), &rs);
    let valid = serde_json::json!({
        "functional": false,
        "descriptions": [
            "A power grasp wraps the fingers around the mug body against the palm.",
            "The thumb presses on the mug body opposite the curled fingers.",
            "Four fingers curl along the side of the body in a firm hold.",
            "The palm supports the body of the mug from one side.",
            "Fingertips rest on the body while the palm braces it.",
        ],
        "instructions": [
            "Move the mug to the other side of the table.",
            "Hand the mug to a person standing nearby.",
            "Place the mug on the top shelf of the cupboard.",
            "Carry the mug over to the dishwasher.",
            "Put the mug into a storage box for moving.",
        ]
    })
    .to_string();
    // First run: grasp 0 gets malformed JSON, then HTTP 500, then a valid answer; the next
    // two get only a wrong-language answer and run out of attempts (nothing stored).
    let french = valid.replace(
        "Move the mug to the other side of the table.",
        "Déplacez la tasse de l'autre côté de la table.",
    );
    let server = ScriptedServer::start(vec![
        Reply::Content("{not json".into()),
        Reply::Status(500),
        Reply::Content(valid.clone()),
        Reply::Content(french),
    ])
    .unwrap();
    let mut cfg = VlmConfig::new(&server.base_url, "scripted", None);
    cfg.max_attempts = 3;
    cfg.backoff_base_s = 0.01;
    cfg.backoff_max_s = 0.02;
    cfg.timeout_s = 5.0;
    let mut opts = AnnotateOptions::new(Annotator::Vlm(VlmClient::try_new(cfg.clone()).unwrap()));
    opts.concurrency = 1;
    opts.vlm_view_px = 32;
    let rep = annotate_scale(scale.path(), pool(), hand(), &opts).unwrap();
    assert_eq!(rep.annotated, 1, "{rep:?}");
    assert_eq!(server.requests(), 3 + 3 + 3);
    assert_eq!(
        rep.skipped
            .iter()
            .filter(|s| s.reason.contains("not English"))
            .count(),
        2,
        "{:?}",
        rep.skipped
    );
    let body: serde_json::Value = serde_json::from_str(&server.bodies()[0]).unwrap();
    assert_eq!(
        body["messages"][0]["content"].as_array().unwrap().len(),
        7,
        "prompt + six views"
    );
    // Second run against a now-valid server: only the two missing grasps are requested.
    server.push([Reply::Content(valid.clone())]);
    let server2 = ScriptedServer::start(vec![Reply::Content(valid)]).unwrap();
    cfg.base_url = server2.base_url.clone();
    opts.annotator = Annotator::Vlm(VlmClient::try_new(cfg).unwrap());
    let rep2 = annotate_scale(scale.path(), pool(), hand(), &opts).unwrap();
    assert_eq!((rep2.annotated, rep2.already_annotated), (2, 1));
    assert_eq!(server2.requests(), 2);
    let (stored, _) = read_annotations(&store_path(
        scale.path(),
        &scale.path().join("mug__000.parquet"),
    ))
    .unwrap();
    assert_eq!(stored.len(), 3, "every grasp annotated exactly once");
    assert!(stored.iter().all(
        |s| s.record.annotator == "vlm:scripted" && s.record.annotation.instructions.len() == 5
    ));
    assert!(stored.iter().all(|s| {
        !s.record
            .annotation
            .instructions
            .iter()
            .any(|i| i.contains("Déplacez"))
    }));
}

/// A shard written again with another grasp under a key that has an annotation (a transfer
/// pair redone with changed demonstrations): that grasp is annotated again, the others are
/// kept, and the dataset build uses the line that describes the grasp in the shard.
#[test]
fn a_grasp_replaced_under_its_key_is_annotated_again_and_built_from_its_new_line() {
    let scale = tempfile::tempdir().unwrap();
    let mut rs = records().clone();
    write_scale(scale.path(), &rs);
    let opts = AnnotateOptions::new(Annotator::Offline(OfflineAnnotator::default()));
    let first = annotate_scale(scale.path(), pool(), hand(), &opts).unwrap();
    let store = store_path(scale.path(), &scale.path().join("mug__000.parquet"));
    let (stored, _) = read_annotations(&store).unwrap();
    assert!(stored.len() >= 2, "{first:?}");
    assert!(stored.iter().all(|a| a.grasp_digest.is_some()));
    // The first annotated grasp takes the pose of one with other contacts (same key, another
    // grasp).
    let other = stored
        .iter()
        .find(|s| s.contact_text != stored[0].contact_text)
        .expect("two fixture grasps with different contacts");
    let (a, b) = (stored[0].grasp_index, other.grasp_index);
    let pos = |i: u32| rs.iter().position(|r| r.grasp_index == i).unwrap();
    let (ia, ib) = (pos(a), pos(b));
    rs[ia].grasp = rs[ib].grasp;
    write_scale(scale.path(), &rs);

    let again = annotate_scale(scale.path(), pool(), hand(), &opts).unwrap();
    assert_eq!(
        (
            again.annotated,
            again.stale_replaced,
            again.already_annotated
        ),
        (1, 1, first.annotated - 1),
        "{again:?}"
    );
    let (stored, _) = read_annotations(&store).unwrap();
    let new_line = stored.last().unwrap();
    let of_b = stored.iter().find(|s| s.grasp_index == b).unwrap();
    assert_eq!(new_line.grasp_index, a);
    assert_eq!(
        (&new_line.grasp_digest, &new_line.contact_text),
        (&of_b.grasp_digest, &of_b.contact_text),
        "the new line describes the moved grasp"
    );
    assert_ne!(new_line.contact_text, stored[0].contact_text);

    let (out, build) = build_small(scale.path(), 16);
    assert_eq!(build.manifest.stats.grasps, first.annotated);
    let ds = Dataset::open(out.path()).unwrap();
    let row = ds.rows.iter().find(|r| r.grasp_index == a).unwrap();
    assert_eq!(row.contact_text, new_line.contact_text);

    // Lines without a digest (written before digests existed) are trusted for their key.
    let text = std::fs::read_to_string(&store).unwrap();
    let legacy: String = text
        .lines()
        .map(|l| {
            let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
            v.as_object_mut().unwrap().remove("grasp_digest");
            format!("{v}\n")
        })
        .collect();
    std::fs::write(&store, legacy).unwrap();
    let legacy_run = annotate_scale(scale.path(), pool(), hand(), &opts).unwrap();
    assert_eq!(legacy_run.annotated, 0, "{legacy_run:?}");
}
