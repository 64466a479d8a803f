//! The generic loader on a small hand written for the test, checked against MuJoCo's own
//! compilation of the same file (frames, qpos layout, ranges in radians).

mod common;

use mujoco_rs::prelude::{MjModel, MjtObjBase};
use odg_core::math::{Iso3, UnitQuat, Vec3};
use odg_hand::{GeomShape, HandLoadOptions, HandModel, JointKind};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn world_from(xpos: &[[f64; 3]], xquat: &[[f64; 4]], body: usize) -> Iso3 {
    let [w, x, y, z] = xquat[body];
    Iso3::from_parts(
        Vec3::from(xpos[body]).into(),
        UnitQuat::from_quaternion(nalgebra::Quaternion::new(w, x, y, z)),
    )
}

#[test]
fn toy_hand_features_match_mujoco() {
    let dir = tempfile::tempdir().unwrap();
    let path = common::write_toy_hand(dir.path());
    let options = HandLoadOptions {
        root_body: Some("base".into()),
        drop_joints: vec!["wrist".into()],
    };
    let hand = HandModel::try_load_mjcf(&path, &options).unwrap();
    assert_eq!(hand.joint_names(), ["ja", "jb", "jc", "jd"]);
    let kinds: Vec<JointKind> = hand.joints().iter().map(|j| j.kind).collect();
    assert_eq!(
        kinds,
        [
            JointKind::Hinge,
            JointKind::Slide,
            JointKind::Hinge,
            JointKind::Hinge
        ]
    );
    // Degrees converted; the slide range is in metres; inherited ranges come from the class.
    let lim = hand.joint_limits_rad();
    assert!(
        (lim[0].0 + 45f64.to_radians()).abs() < 1e-12
            && (lim[0].1 - 60f64.to_radians()).abs() < 1e-12
    );
    assert_eq!(lim[1], (-0.01, 0.02));
    assert!((lim[3].1 - 20f64.to_radians()).abs() < 1e-12);
    assert!((hand.joints()[0].reference - 10f64.to_radians()).abs() < 1e-12);
    // Mesh scale applied, OBJ mesh read, fromto capsule of half length 0.015.
    let a = &hand.links()[hand.link_index("a").unwrap()];
    let (lo, hi) = a.surface_mesh.aabb().unwrap();
    assert!(
        ((hi - lo) - Vec3::new(0.01, 0.02, 0.03)).norm() < 1e-7,
        "scaled STL extent {}",
        hi - lo
    );
    let b = &hand.links()[hand.link_index("b").unwrap()];
    assert!(
        matches!(b.geoms[0].shape, GeomShape::Capsule { half_length_m, .. } if (half_length_m - 0.015).abs() < 1e-12)
    );
    let c = &hand.links()[hand.link_index("c").unwrap()];
    assert_eq!(c.geoms.len(), 2);
    assert!(
        c.geoms[0].is_visual_only(),
        "contype/conaffinity from the childclass default"
    );
    assert!(!c.geoms[1].is_visual_only());
    assert_eq!(
        c.surface_mesh.faces.len(),
        4,
        "the surface uses only the visual geom"
    );

    let model = MjModel::from_xml(&path).expect("MuJoCo loads the toy hand");
    let mut data = model.make_data();
    assert_eq!(model.ffi().nq as usize, hand.mujoco_nq());
    for j in hand.joints() {
        let id = model.name_to_id(MjtObjBase::mjOBJ_JOINT, &j.name).unwrap();
        assert_eq!(
            model.jnt_qposadr()[id] as usize,
            j.mujoco_qpos_adr,
            "{}",
            j.name
        );
        let r = model.jnt_range()[id];
        assert!(
            (r[0] - j.range.0).abs() < 1e-12 && (r[1] - j.range.1).abs() < 1e-12,
            "{}",
            j.name
        );
    }
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for _ in 0..200 {
        let q: Vec<f64> = lim
            .iter()
            .map(|&(lo, hi)| rng.random_range(lo..=hi))
            .collect();
        let mut qpos = hand.qpos_from_joints(&q).unwrap();
        // Move the free mount and the dropped wrist too: root-relative frames must not care.
        qpos[0] = rng.random_range(-1.0..1.0);
        qpos[3] = 0.8;
        qpos[4] = 0.6;
        let wrist = model.jnt_qposadr()[model.name_to_id(MjtObjBase::mjOBJ_JOINT, "wrist").unwrap()]
            as usize;
        qpos[wrist] = 0.3;
        data.qpos_mut().copy_from_slice(&qpos);
        data.kinematics();
        let pose = hand.forward_with_root(&Iso3::identity(), &q).unwrap();
        let root = world_from(data.xpos(), data.xquat(), hand.links()[0].mujoco_body_id);
        assert_eq!(hand.joints_from_qpos(&qpos).unwrap(), q);
        for (l, link) in hand.links().iter().enumerate() {
            let theirs =
                root.inverse() * world_from(data.xpos(), data.xquat(), link.mujoco_body_id);
            let ours = pose.object_from_link[l];
            let dp = (theirs.translation.vector - ours.translation.vector).norm();
            assert!(dp < 1e-9, "{}: {dp} m", link.name);
            assert!(
                theirs.rotation.angle_to(&ours.rotation) < 1e-9,
                "{}",
                link.name
            );
        }
    }
    // Geoms placed as MuJoCo places them (at qpos0, the written pose), via geom_xpos.
    let qpos0 = hand.mujoco_qpos0().to_vec();
    data.qpos_mut().copy_from_slice(&qpos0);
    data.kinematics();
    let pose = hand
        .forward_with_root(
            &Iso3::identity(),
            &hand
                .joints()
                .iter()
                .map(|j| j.reference)
                .collect::<Vec<_>>(),
        )
        .unwrap();
    let root = world_from(data.xpos(), data.xquat(), hand.links()[0].mujoco_body_id);
    let b_id = hand.link_index("b").unwrap();
    let gid = (0..model.ffi().ngeom as usize)
        .find(|&g| model.geom_bodyid()[g] as usize == hand.links()[b_id].mujoco_body_id)
        .unwrap();
    let theirs = root.inverse_transform_point(&Vec3::from(data.geom_xpos()[gid]).into());
    let ours = pose.object_from_link[b_id]
        * odg_core::math::Point3::from(b.geoms[0].link_from_geom.translation.vector);
    assert!(
        (theirs - ours).norm() < 1e-9,
        "capsule centre {theirs} vs {ours}"
    );
}

#[test]
fn nested_include_resolves_relative_to_the_including_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("sub")).unwrap();
    std::fs::write(
        dir.path().join("sub/outer.xml"),
        r#"<mujoco><include file="inner.xml"/></mujoco>"#,
    )
    .unwrap();
    std::fs::write(
        dir.path().join("sub/inner.xml"),
        r#"<mujoco><worldbody><body name="palm"><geom size="0.01"/><body name="f" pos="0 0 0.02"><joint name="j" range="0 1"/><geom size="0.005"/></body></body></worldbody></mujoco>"#,
    )
    .unwrap();
    std::fs::write(
        dir.path().join("main.xml"),
        r#"<mujoco><compiler angle="radian"/><include file="sub/outer.xml"/></mujoco>"#,
    )
    .unwrap();
    let hand = HandModel::try_load_mjcf(&dir.path().join("main.xml"), &HandLoadOptions::default())
        .unwrap();
    assert_eq!(hand.joint_names(), ["j"]);
    assert_eq!(
        hand.links()[0].name,
        "palm",
        "the single top-level body is the default root"
    );
    assert_eq!(hand.joint_limits_rad(), [(0.0, 1.0)]);
}
