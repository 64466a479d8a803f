//! Every body frame of our forward kinematics against MuJoCo's own `mj_kinematics` on the
//! same MJCF file, over 1,000 random in-limit configurations.
//!
//! Frames are compared relative to the hand root (the root pose is the action's business,
//! not the MJCF's): `root_from_link` ours vs `(world_from_root)⁻¹ · world_from_body` MuJoCo's.

use mujoco_rs::prelude::{MjModel, MjtObjBase};
use odg_core::math::{Iso3, UnitQuat, Vec3};
use odg_hand::HandModel;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};

const CONFIGURATIONS: usize = 1000;
const POSITION_TOLERANCE_M: f64 = 1e-6;
const ANGLE_TOLERANCE_RAD: f64 = 1e-6;

fn mujoco_world_from(data_xpos: &[[f64; 3]], data_xquat: &[[f64; 4]], body: usize) -> Iso3 {
    let [w, x, y, z] = data_xquat[body];
    Iso3::from_parts(
        Vec3::from(data_xpos[body]).into(),
        UnitQuat::from_quaternion(nalgebra::Quaternion::new(w, x, y, z)),
    )
}

fn compare(hand: &HandModel, mjcf: &Path, seed: u64) {
    let model = MjModel::from_xml(mjcf)
        .unwrap_or_else(|e| panic!("MuJoCo cannot load {}: {e}", mjcf.display()));
    let mut data = model.make_data();
    assert_eq!(
        model.ffi().nq as usize,
        hand.mujoco_nq(),
        "our nq vs MuJoCo's"
    );
    assert_eq!(
        model.ffi().nbody as usize,
        hand.mujoco_body_names().len(),
        "body count"
    );
    for (id, name) in hand.mujoco_body_names().iter().enumerate().skip(1) {
        assert_eq!(
            model.id_to_name(MjtObjBase::mjOBJ_BODY, id),
            Some(name.as_str()),
            "body {id} name"
        );
    }
    for j in hand.joints() {
        let jid = model
            .name_to_id(MjtObjBase::mjOBJ_JOINT, &j.name)
            .expect("joint in MuJoCo");
        assert_eq!(
            model.jnt_qposadr()[jid] as usize,
            j.mujoco_qpos_adr,
            "qpos address of {}",
            j.name
        );
        let r = model.jnt_range()[jid];
        assert!(
            (r[0] - j.range.0).abs() < 1e-12 && (r[1] - j.range.1).abs() < 1e-12,
            "range of {}: {r:?} vs {:?}",
            j.name,
            j.range
        );
    }
    let root_body = hand.links()[0].mujoco_body_id;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut worst_pos = 0.0f64;
    let mut worst_angle = 0.0f64;
    for _ in 0..CONFIGURATIONS {
        let q: Vec<f64> = hand
            .joint_limits_rad()
            .iter()
            .map(|&(lo, hi)| rng.random_range(lo..=hi))
            .collect();
        let qpos = hand.qpos_from_joints(&q).unwrap();
        data.qpos_mut().copy_from_slice(&qpos);
        data.kinematics();
        let pose = hand.forward_with_root(&Iso3::identity(), &q).unwrap();
        let world_from_root = mujoco_world_from(data.xpos(), data.xquat(), root_body);
        for (l, link) in hand.links().iter().enumerate() {
            let theirs = world_from_root.inverse()
                * mujoco_world_from(data.xpos(), data.xquat(), link.mujoco_body_id);
            let ours = pose.object_from_link[l];
            let dp = (theirs.translation.vector - ours.translation.vector).norm();
            let da = theirs.rotation.angle_to(&ours.rotation);
            worst_pos = worst_pos.max(dp);
            worst_angle = worst_angle.max(da);
            assert!(
                dp < POSITION_TOLERANCE_M,
                "link {} position differs by {dp} m at q = {q:?}",
                link.name
            );
            assert!(
                da < ANGLE_TOLERANCE_RAD,
                "link {} orientation differs by {da} rad at q = {q:?}",
                link.name
            );
        }
    }
    println!(
        "{}: {CONFIGURATIONS} configurations, worst position error {worst_pos:.3e} m, worst angle {worst_angle:.3e} rad",
        mjcf.display()
    );
}

#[test]
fn shadow_default_matches_mujoco_kinematics() {
    let hand =
        HandModel::try_shadow_default().expect("Shadow Hand MJCF missing: run bash scripts/setup");
    compare(&hand, &odg_hand::shadow_default_mjcf_path(), 7);
}

fn menagerie_path() -> Option<PathBuf> {
    let p = odg_core::paths::shared_dir()?.join("peer/dexgraspbench-example/hand/right_hand.xml");
    p.is_file().then_some(p)
}

#[test]
fn menagerie_shadow_matches_mujoco_kinematics() {
    let Some(path) = menagerie_path() else {
        println!("skipped: ../shared/peer/dexgraspbench-example/hand/right_hand.xml is absent");
        return;
    };
    let hand = HandModel::try_load_menagerie_shadow(&path).expect("load the Menagerie hand");
    assert_eq!(hand.num_joints(), 22);
    compare(&hand, &path, 11);
}
