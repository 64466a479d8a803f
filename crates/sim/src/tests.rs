//! Behaviour tests of the protocols on the built-in cylinder (issue 4, item 7).

use crate::demo::{demo_cylinder, design_cylinder_grasp};
use crate::result::{BatchSummary, Protocol};
use crate::rollout::Rollout;
use crate::scene::{ObjectMotion, Scene};
use crate::{SimConfig, Simulator};
use odg_core::grasp_file::ParsedGrasp;
use odg_core::math::Vec3;
use odg_core::{GraspAction, NUM_FINGER_JOINTS};
use std::sync::OnceLock;

fn sim() -> &'static Simulator {
    static SIM: OnceLock<Simulator> = OnceLock::new();
    SIM.get_or_init(|| {
        Simulator::try_new(&demo_cylinder(), &SimConfig::default())
            .unwrap_or_else(|e| panic!("{e} (run bash scripts/setup)"))
    })
}

fn demo_grasp() -> &'static ParsedGrasp {
    static G: OnceLock<ParsedGrasp> = OnceLock::new();
    G.get_or_init(|| design_cylinder_grasp(sim()).expect("closing onto the cylinder"))
}

fn with_joints(g: &ParsedGrasp, joints: [f64; NUM_FINGER_JOINTS]) -> ParsedGrasp {
    ParsedGrasp {
        grasp: GraspAction {
            joints_rad: joints,
            ..g.grasp
        },
        pregrasp: None,
        squeeze: None,
    }
}

fn shifted(a: &GraspAction, by: Vec3) -> GraspAction {
    let mut a = *a;
    for k in 0..3 {
        a.translation_m[k] += by[k];
    }
    a
}

#[test]
fn closed_cylinder_grasp_holds_under_both_protocols() {
    let g = demo_grasp();
    let e = sim().evaluate(0, g, Protocol::Both);
    assert!(e.error.is_none(), "{e:?}");
    let paper = e.paper.as_ref().unwrap();
    assert!(
        paper.success && paper.displacement_m < 0.02,
        "paper: {paper:?}"
    );
    let six = e.six_dir.as_ref().unwrap();
    assert!(six.success, "six-direction: {six:?}");
    assert_eq!(six.directions.len(), 6);
    assert!(
        six.displacement_m < 0.05 && six.rotation_deg < 15.0,
        "{six:?}"
    );
    assert!(e.initial_penetration_m.unwrap() < 0.01);
}

#[test]
fn open_hand_fails_both_protocols() {
    let open = with_joints(demo_grasp(), [0.0; NUM_FINGER_JOINTS]);
    let e = sim().evaluate(0, &open, Protocol::Both);
    let paper = e.paper.as_ref().unwrap();
    assert!(!paper.success && paper.displacement_m > 0.2, "{paper:?}");
    assert!(!e.six_dir_success(), "{:?}", e.six_dir);
}

#[test]
fn hand_moved_10_cm_away_fails_both_protocols() {
    let g = demo_grasp();
    // 10 cm along the palm normal, away from the cylinder (object −x here; see the root pose).
    let away = Vec3::new(-0.10, 0.0, 0.0);
    let moved = ParsedGrasp {
        grasp: shifted(&g.grasp, away),
        pregrasp: None,
        squeeze: g.squeeze.map(|s| shifted(&s, away)),
    };
    let e = sim().evaluate(0, &moved, Protocol::Both);
    assert!(!e.paper_success(), "{:?}", e.paper);
    assert!(!e.six_dir_success(), "{:?}", e.six_dir);
    assert_eq!(e.initial_penetration_m, Some(0.0));
}

#[test]
fn object_without_a_hand_falls_more_than_20_cm_in_2_s() {
    let config = SimConfig::default();
    let shape = sim().object().clone();
    let scene = Scene::try_build(
        "drop",
        None,
        &shape,
        ObjectMotion::Free { gravity_mps2: 9.81 },
        &config,
    )
    .unwrap();
    let mut r = Rollout::new(&scene);
    r.data.forward();
    let start = r.object_state();
    r.step_n(500, "drop").unwrap();
    let drop = start.com_in_world.z - r.object_state().com_in_world.z;
    // Free fall: g t² / 2 = 19.62 m after 2 s.
    assert!(drop > 0.2, "drop {drop}");
    assert!(
        (drop - 0.5 * 9.81 * 4.0).abs() < 0.1,
        "free fall of {drop} m"
    );
}

#[test]
fn two_runs_and_batch_versus_single_give_identical_results() {
    let g = *demo_grasp();
    let open = with_joints(&g, [0.0; NUM_FINGER_JOINTS]);
    let grasps = vec![g, open, g];
    let a = sim().evaluate_batch(&grasps, Protocol::Paper);
    let b = sim().evaluate_batch(&grasps, Protocol::Paper);
    assert_eq!(a, b);
    // Index 0 and 2 are the same grasp evaluated by possibly different workers.
    assert_eq!(a[0].paper, a[2].paper);
    let single = sim().evaluate(1, &open, Protocol::Paper);
    assert_eq!(a[1], single);
    let s = BatchSummary::from_results(&a, Protocol::Paper);
    assert!(
        (s.paper_success_rate.unwrap() - 2.0 / 3.0).abs() < 1e-12,
        "{s:?}"
    );
    assert!(s.paper_mean_displacement_cm.unwrap() < 2.0);
    assert_eq!(s.six_dir_success_rate, None);
}

#[test]
fn nan_is_an_error_for_that_grasp_and_the_batch_goes_on() {
    let g = *demo_grasp();
    let mut bad = g;
    bad.grasp.joints_rad[5] = f64::NAN;
    let mut degenerate = g;
    degenerate.grasp.rot6d.0 = [0.0; 6];
    let out = sim().evaluate_batch(&[bad, degenerate, g], Protocol::Paper);
    let e0 = out[0].error.as_deref().unwrap();
    assert!(
        e0.contains("grasp") && e0.contains("entry 14") && e0.contains("NaN"),
        "{e0}"
    );
    assert!(
        out[1].error.as_deref().unwrap().contains("degenerate"),
        "{:?}",
        out[1].error
    );
    assert!(!out[0].paper_success() && !out[1].paper_success());
    assert!(out[2].paper_success() && out[2].error.is_none());
}

#[test]
fn joints_outside_limits_are_clamped_with_a_warning() {
    let g = demo_grasp();
    let mut joints = g.grasp.joints_rad;
    joints[1] = 2.5; // FFJ2, limit 1.571
    let e = sim().evaluate(0, &with_joints(g, joints), Protocol::Paper);
    assert!(e.error.is_none());
    assert_eq!(e.warnings.len(), 1, "{:?}", e.warnings);
    assert!(
        e.warnings[0].contains("robot0:FFJ2") && e.warnings[0].contains("clamped to 1.571"),
        "{:?}",
        e.warnings
    );
}

#[test]
fn settling_pushes_penetrating_fingers_out_and_keeps_the_root() {
    let g = demo_grasp();
    // Close every stopped flexion joint 0.3 rad further: the fingers start inside the cylinder.
    let mut joints = g.grasp.joints_rad;
    for k in [1, 2, 3, 5, 6, 7, 9, 10, 11, 14, 15, 16] {
        joints[k] = (joints[k] + 0.3).min(1.571);
    }
    let pose = GraspAction {
        joints_rad: joints,
        ..g.grasp
    };
    let out = sim().settle(&pose).unwrap();
    assert!(out.initial_penetration_m > 0.005, "{out:?}");
    // The drives keep pushing towards the penetrating targets, so some penetration remains
    // (drive torque balances the soft contact); it must shrink clearly.
    assert!(
        out.penetration_m < 0.8 * out.initial_penetration_m,
        "{out:?}"
    );
    assert_eq!(out.settled.translation_m, pose.translation_m);
    assert_eq!(out.settled.rot6d, pose.rot6d);
    let batch = sim().settle_batch(&[pose, g.grasp]);
    assert_eq!(batch[0].as_ref().unwrap(), &out);
}

#[test]
fn non_convex_object_is_decomposed_and_simulates() {
    let l = crate::decompose::tests::l_shape();
    let s = Simulator::try_new(&l, &SimConfig::default()).unwrap();
    assert!(!s.object().is_single_convex_piece && s.object().pieces.len() > 3);
    // Far from the hand it falls freely.
    let mut g = *demo_grasp();
    g.grasp.translation_m = [1.0, 1.0, 1.0];
    g.squeeze = None;
    let e = s.evaluate(0, &g, Protocol::Paper);
    assert!(!e.paper_success() && e.paper.unwrap().displacement_m > 15.0);
}

#[test]
fn unusable_meshes_are_clear_errors() {
    let flat = odg_core::Mesh::try_new(
        vec![
            [0.0, 0.0, 0.0],
            [0.1, 0.0, 0.0],
            [0.0, 0.1, 0.0],
            [0.1, 0.1, 0.0],
        ],
        vec![[0, 1, 2], [1, 3, 2], [0, 2, 1], [1, 2, 3]],
    )
    .unwrap();
    let e = Simulator::try_new(&flat, &SimConfig::default()).unwrap_err();
    assert!(matches!(e, crate::SimError::ObjectMesh { .. }), "{e}");
}

#[test]
fn scene_drives_every_finger_joint_and_has_no_wrist_tendons_or_floor() {
    let scene = sim().paper_scene();
    let m = scene.model.ffi();
    assert_eq!(m.nu, 22, "one position drive per finger joint");
    assert_eq!(m.ntendon, 0, "the tendon couplings are removed");
    // 22 hinges + the object's free joint.
    assert_eq!(m.njnt, 23);
    assert_eq!(m.nmocap, 1, "the palm is held by mocap");
    assert!(!scene.mjcf.contains("WRJ") && !scene.mjcf.contains("plane"));
    for (k, &j) in scene.finger_joint_ids.iter().enumerate() {
        // Each drive acts on its own joint (transmission id) in action order.
        assert_eq!(scene.model.actuator_trnid()[k][0] as usize, j);
    }
    assert_eq!(scene.model.opt().timestep, 0.004);
    assert_eq!(scene.model.opt().gravity, [0.0, 0.0, -9.81]);
    assert_eq!(sim().six_dir_scene().model.opt().gravity, [0.0, 0.0, 0.0]);
    assert!((scene.model.body_mass()[scene.object_body] - 0.1).abs() < 1e-12);
}

#[test]
fn thread_count_does_not_change_results() {
    let g = *demo_grasp();
    let open = with_joints(&g, [0.0; NUM_FINGER_JOINTS]);
    let grasps = vec![open, g, open, g];
    let one =
        crate::run_on_threads(Some(1), || sim().evaluate_batch(&grasps, Protocol::Paper)).unwrap();
    let two =
        crate::run_on_threads(Some(2), || sim().evaluate_batch(&grasps, Protocol::Paper)).unwrap();
    assert_eq!(one, two);
}

#[test]
fn early_exit_options_keep_every_verdict_and_cut_failed_rollouts_short() {
    let mut config = SimConfig::default();
    config.paper.stop_when_dropped = true;
    config.six_dir.stop_at_first_failure = true;
    let early = Simulator::try_new(&demo_cylinder(), &config).unwrap();
    let open = with_joints(demo_grasp(), [0.0; NUM_FINGER_JOINTS]);
    for g in [demo_grasp(), &open] {
        let full = sim().evaluate(0, g, Protocol::Both);
        let cut = early.evaluate(0, g, Protocol::Both);
        assert_eq!(full.paper_success(), cut.paper_success());
        assert_eq!(full.six_dir_success(), cut.six_dir_success());
    }
    // The held grasp runs everything; the open hand stops at the drop and the first failure.
    let held = early.evaluate(0, demo_grasp(), Protocol::Both);
    assert_eq!(held.six_dir.as_ref().unwrap().directions.len(), 6);
    let dropped = early.evaluate(0, &open, Protocol::Both);
    let paper = dropped.paper.as_ref().unwrap();
    // Stopped at the 0.2 m threshold, well short of the 2 s fall (> 0.9 m with the hand).
    assert!(
        paper.displacement_m >= 0.2 && paper.displacement_m < 0.5,
        "{paper:?}"
    );
    let six = dropped.six_dir.as_ref().unwrap();
    assert!(!six.success && six.directions.len() < 6, "{six:?}");
}

#[test]
fn a_mujoco_fatal_error_fails_the_grasp_and_the_batch_goes_on() {
    // 64 KiB of arena cannot hold the hand's contacts: MuJoCo raises its fatal stack overflow.
    let mut config = SimConfig::default();
    config.physics.arena_kib = 64;
    let tiny = Simulator::try_new(&demo_cylinder(), &config).expect("the scene compiles");
    let g = demo_grasp();
    let batch = tiny.evaluate_batch(&[g.clone(), g.clone()], Protocol::Both);
    for e in &batch {
        let error = e.error.as_deref().unwrap_or_default();
        assert!(
            error.contains("MuJoCo fatal error") && error.contains("increase <size memory"),
            "each grasp is a failure carrying MuJoCo's message: {e:?}"
        );
        assert!(!e.paper_success() && !e.six_dir_success(), "{e:?}");
    }
    // The process and its threads go on: the default arena simulates the same grasp.
    let e = sim().evaluate(0, g, Protocol::Both);
    assert!(e.error.is_none() && e.paper_success(), "{e:?}");
}
