//! Runs DexGraspBench's protocol (real MuJoCo) on a sample of the peer-example grasps and
//! checks the agreement with the verdicts the peer recorded. Skips, with a message, when
//! `../shared/peer/dexgraspbench-example` is absent.

use odg_dexgraspbench::{
    ApproachMode, Evaluator, ObjectAssets, PeerData, ProtocolConfig, RunOptions, compare_with_peer,
    scene::DgbScene,
};
use std::path::PathBuf;

fn peer_dir() -> Option<PathBuf> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/peer/dexgraspbench-example");
    if p.join("grasps.jsonl").is_file() {
        Some(p)
    } else {
        eprintln!(
            "SKIP: {} is absent (the shared peer data is not beside this checkout)",
            p.display()
        );
        None
    }
}

/// 40 grasps spread over the five objects and four scales: at least 38 verdicts must match
/// the peer's (the full 400 agree at 99.5%), both outcomes must occur, and on grasps both call
/// successful the displacement must agree to a millimetre on average.
#[test]
fn sample_of_forty_agrees_with_the_peer() {
    let Some(dir) = peer_dir() else { return };
    let data = PeerData::try_load(&dir).unwrap();
    let idx = data.spread_sample(40);
    let r = compare_with_peer(
        &data,
        &idx,
        &ProtocolConfig::default(),
        RunOptions::default(),
    )
    .unwrap();
    let c = r.confusion;
    eprintln!("{c:?} agreement {:.3} in {:.1} s", r.agreement, r.wall_s);
    assert_eq!(r.grasps, 40);
    assert_eq!(r.per_object.len(), 5, "{:?}", r.per_object.keys());
    assert!(c.both_failure > 0 && c.both_success > 0, "{c:?}");
    assert!(
        c.both_success + c.both_failure >= 38,
        "agreement {:.3}: {c:?}",
        r.agreement
    );
    let dp = r.mean_abs_delta_pos_diff_m.unwrap();
    assert!(dp < 1e-3, "mean |Δ delta_pos| = {dp} m");
}

/// Branching the six directions from one simulated approach gives exactly the numbers of
/// redoing the approach for every direction (MuJoCo is deterministic and DexGraspBench resets
/// to the same state each time), with fewer steps.
#[test]
fn shared_approach_equals_per_direction_approach() {
    let Some(dir) = peer_dir() else { return };
    let data = PeerData::try_load(&dir).unwrap();
    // One success and one early failure (a piano grasp that fails under −x).
    for id in [
        "core_jar_58c9d6575d62fbaf12bc68f36f3bdd45/scale008_pose000/3",
        "sem_Piano_438f64dd9ff80bfddd5efa4c0e7932e/scale006_pose000/10",
    ] {
        let g = data.grasps.iter().find(|g| g.id == id).unwrap();
        let shared = ProtocolConfig::default();
        let per_dir = ProtocolConfig {
            approach: ApproachMode::PerDirection,
            ..Default::default()
        };
        let assets = ObjectAssets::try_load(&g.obj_path, shared.piece_order).unwrap();
        let scene = DgbScene::try_build(&data.hand_xml, &assets, g.obj_scale, &shared).unwrap();
        let a = Evaluator::new(&scene, &shared).evaluate(g);
        let b = Evaluator::new(&scene, &per_dir).evaluate(g);
        assert_eq!(
            (
                a.success,
                a.delta_pos_m,
                a.delta_angle_deg,
                a.failed_direction
            ),
            (
                b.success,
                b.delta_pos_m,
                b.delta_angle_deg,
                b.failed_direction
            ),
            "{id}"
        );
        assert!(a.steps <= b.steps, "{id}: {} vs {}", a.steps, b.steps);
    }
}

/// The qpos ↔ action mapping built from `odg-hand`'s Menagerie loader: `odg-hand`'s forward
/// kinematics of the mapped action put the palm and the distal links where MuJoCo puts them
/// for the qpos in DexGraspBench's scene (within 1e-9 m), and the mapping round-trips.
#[test]
fn qpos_mapping_through_odg_hand_matches_mujoco() {
    use mujoco_rs::prelude::*;
    use odg_dexgraspbench::QposMapping;
    let Some(dir) = peer_dir() else { return };
    let data = PeerData::try_load(&dir).unwrap();
    let hand = odg_hand::HandModel::try_load_menagerie_shadow(&data.hand_xml).unwrap();
    let map = QposMapping::try_from_hand(&hand, "rh_").unwrap();
    let g = &data.grasps[0];
    let cfg = ProtocolConfig::default();
    let assets = ObjectAssets::try_load(&g.obj_path, cfg.piece_order).unwrap();
    let scene = DgbScene::try_build(&data.hand_xml, &assets, g.obj_scale, &cfg).unwrap();
    let model = scene.model();
    let mut d = MjData::new(model);
    d.qpos_mut()[..29].copy_from_slice(&g.grasp_qpos);
    d.qpos_mut()[scene.object_qpos_adr..scene.object_qpos_adr + 7].copy_from_slice(&g.obj_pose);
    d.forward();
    let action = map.qpos_to_action(&g.grasp_qpos, &g.obj_pose);
    let pose = hand.forward(&action).unwrap();
    for link in ["rh_palm", "rh_ffdistal", "rh_thdistal", "rh_lfdistal"] {
        let li = hand.link_index(link).unwrap();
        let bi = model
            .name_to_id(MjtObjBase::mjOBJ_BODY, &format!("child-{link}"))
            .unwrap();
        let ours = pose.object_from_link[li].translation.vector;
        let mj = d.xpos()[bi];
        for k in 0..3 {
            assert!(
                (ours[k] - mj[k]).abs() < 1e-9,
                "{link}[{k}]: odg-hand {} vs MuJoCo {}",
                ours[k],
                mj[k]
            );
        }
    }
    let back = map.try_action_to_qpos(&action, &g.obj_pose).unwrap();
    for k in 0..29 {
        // The quaternion may come back with the other sign convention only if w < 0 (it is not here).
        assert!(
            (back[k]
                - g.grasp_qpos[k]
                    * if g.grasp_qpos[3] < 0.0 && (3..7).contains(&k) {
                        -1.0
                    } else {
                        1.0
                    })
            .abs()
                < 1e-6,
            "entry {k}"
        );
    }
}
