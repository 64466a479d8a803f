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

/// The evaluation's shortcuts against the literal protocol on peer grasps chosen where they
/// matter: a success, and failures whose first failing direction depends on the order.
/// - Another direction order (the one that was fastest on the 400) gives the same verdicts,
///   bit-identical Δ for every direction both ran, and on success the literal run's reported Δ
///   (+z's); on failure it reports its own first failing direction.
/// - The settled-object stop (defaults) gives the same verdicts with Δ within 2 mm, in fewer
///   steps on successes.
/// - The per-check poses `hold_trajectories` records (what scripts/dexgraspbench_direction_study.py
///   analyses) end where the protocol's own +z direction ends.
#[test]
fn reordered_and_settled_evaluations_keep_the_literal_verdicts() {
    use odg_dexgraspbench::{Direction, SettledStop, protocol::delta_pose};
    let Some(dir) = peer_dir() else { return };
    let data = PeerData::try_load(&dir).unwrap();
    let literal = ProtocolConfig::default();
    assert_eq!(literal.direction_order, Direction::DEXGRASPBENCH_ORDER);
    let reordered = ProtocolConfig {
        direction_order: [
            Direction::PosY,
            Direction::NegY,
            Direction::NegX,
            Direction::PosX,
            Direction::NegZ,
            Direction::PosZ,
        ],
        ..Default::default()
    };
    let settled = ProtocolConfig {
        settled_stop: Some(SettledStop::default()),
        ..Default::default()
    };
    let mut failures_reported_elsewhere = 0;
    for (id, peer_success) in [
        (
            "core_jar_58c9d6575d62fbaf12bc68f36f3bdd45/scale008_pose000/3",
            true,
        ),
        (
            "core_bottle_523cddb320608c09a37f3fc191551700/scale006_pose000/0",
            true,
        ),
        // Literal order: +x fails first; the other order meets +y first.
        (
            "core_jar_58c9d6575d62fbaf12bc68f36f3bdd45/scale006_pose000/16",
            false,
        ),
        // Literal: −x within 150 steps; the other order holds +y first, then fails −y.
        (
            "sem_Piano_438f64dd9ff80bfddd5efa4c0e7932e/scale010_pose000/5",
            false,
        ),
        (
            "core_can_be67418a10003cc9eae3efbc9dbeea/scale006_pose000/15",
            false,
        ),
    ] {
        let g = data.grasps.iter().find(|g| g.id == id).unwrap();
        let assets = ObjectAssets::try_load(&g.obj_path, literal.piece_order).unwrap();
        let scene = DgbScene::try_build(&data.hand_xml, &assets, g.obj_scale, &literal).unwrap();
        let a = Evaluator::new(&scene, &literal).evaluate(g);
        let b = Evaluator::new(&scene, &reordered).evaluate(g);
        assert_eq!(a.success, peer_success, "{id}: literal verdict");
        assert_eq!(a.success, b.success, "{id}: the order changed the verdict");
        for k in 0..6 {
            if let (Some(x), Some(y)) = (a.direction_deltas[k], b.direction_deltas[k]) {
                assert_eq!(x, y, "{id}: direction {k} differs between the orders");
            }
        }
        if a.success {
            assert_eq!(
                (a.delta_pos_m, a.delta_angle_deg),
                (b.delta_pos_m, b.delta_angle_deg),
                "{id}"
            );
            assert!(b.direction_deltas.iter().all(Option::is_some), "{id}");
        } else {
            let f = b.failed_direction.unwrap();
            let first = reordered
                .direction_order
                .iter()
                .position(|d| d.index() == f)
                .unwrap();
            for d in &reordered.direction_order[..first] {
                assert!(
                    b.direction_deltas[d.index()].is_some(),
                    "{id}: {d:?} skipped"
                );
            }
            assert_eq!(
                [b.delta_pos_m, b.delta_angle_deg],
                b.direction_deltas[f].unwrap()
            );
            failures_reported_elsewhere += (a.failed_direction != b.failed_direction) as usize;
        }
        let c = Evaluator::new(&scene, &settled).evaluate(g);
        assert_eq!(
            a.success, c.success,
            "{id}: the settled stop changed the verdict"
        );
        if a.success {
            assert!(
                (a.delta_pos_m - c.delta_pos_m).abs() < 2e-3,
                "{id}: {} vs {}",
                a.delta_pos_m,
                c.delta_pos_m
            );
            assert!(c.steps < a.steps, "{id}: {} vs {} steps", c.steps, a.steps);
            // The recorded poses: the last +z pose gives the protocol's own reported Δ.
            let tr = Evaluator::new(&scene, &literal)
                .hold_trajectories(g)
                .expect("no MuJoCo error")
                .expect("not rejected for penetration");
            assert_eq!(tr.per_direction.len(), 6);
            assert!(tr.per_direction.iter().all(|p| p.len() == literal.checks));
            let last = &tr.per_direction[5][literal.checks - 1];
            assert_eq!(
                delta_pose(&tr.initial, last),
                (a.delta_pos_m, a.delta_angle_deg),
                "{id}"
            );
        }
    }
    assert_eq!(failures_reported_elsewhere, 3);
}
