//! Bad input to the loader: each case is an error that names the file and the problem.

mod common;

use odg_hand::{HandError, HandLoadOptions, HandModel};
use std::path::Path;

fn load(path: &Path) -> Result<HandModel, HandError> {
    HandModel::try_load_mjcf(path, &HandLoadOptions::default())
}

fn hand_with_mesh(dir: &Path, mesh_file: &str, mesh_body: &[u8]) -> std::path::PathBuf {
    std::fs::write(dir.join(mesh_file), mesh_body).unwrap();
    let main = dir.join("hand.xml");
    std::fs::write(
        &main,
        format!(
            r#"<mujoco><asset><mesh name="m" file="{mesh_file}"/></asset>
<worldbody><body name="palm"><geom type="mesh" mesh="m"/></body></worldbody></mujoco>"#
        ),
    )
    .unwrap();
    main
}

#[test]
fn missing_mjcf_names_the_file() {
    let e = load(Path::new("/nonexistent/hand.xml")).unwrap_err();
    assert!(matches!(e, HandError::MjcfRead { .. }), "{e}");
    assert!(e.to_string().contains("/nonexistent/hand.xml"), "{e}");
}

#[test]
fn malformed_xml_names_the_file_and_position() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("broken.xml");
    std::fs::write(
        &p,
        "<mujoco><worldbody><body name='a'></worldbody></mujoco>",
    )
    .unwrap();
    let e = load(&p).unwrap_err();
    assert!(matches!(e, HandError::MjcfSyntax { .. }), "{e}");
    let s = e.to_string();
    assert!(s.contains("broken.xml") && s.contains("1:"), "{s}");
}

#[test]
fn wrong_root_element_is_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("robot.urdf");
    std::fs::write(&p, "<robot name='x'/>").unwrap();
    let e = load(&p).unwrap_err();
    assert!(
        e.to_string().contains("<mujoco>") && e.to_string().contains("robot.urdf"),
        "{e}"
    );
}

#[test]
fn missing_include_names_both_files() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("main.xml");
    std::fs::write(&p, "<mujoco>\n<include file='gone.xml'/></mujoco>").unwrap();
    let e = load(&p).unwrap_err();
    let s = format!("{e} {:?}", std::error::Error::source(&e));
    assert!(
        s.contains("gone.xml") && s.contains("main.xml line 2"),
        "{s}"
    );
}

#[test]
fn include_cycle_is_an_error_not_a_stack_overflow() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("a.xml"),
        "<mujoco><include file='b.xml'/></mujoco>",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("b.xml"),
        "<mujoco><include file='a.xml'/></mujoco>",
    )
    .unwrap();
    let e = load(&dir.path().join("a.xml")).unwrap_err();
    assert!(matches!(e, HandError::IncludeCycle { .. }), "{e}");
}

#[test]
fn bad_numbers_and_unknown_classes_name_the_element_and_attribute() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("hand.xml");
    std::fs::write(&p, "<mujoco><worldbody>\n<body name='palm' pos='0 zero 0'><geom size='0.01'/></body></worldbody></mujoco>").unwrap();
    let s = load(&p).unwrap_err().to_string();
    assert!(
        s.contains("hand.xml")
            && s.contains("body name=\"palm\"")
            && s.contains("line 2")
            && s.contains("`pos`")
            && s.contains("zero"),
        "{s}"
    );

    std::fs::write(&p, "<mujoco><worldbody><body name='palm'><geom size='0.01'/><body name='f'><joint class='nope'/><geom size='0.01'/></body></body></worldbody></mujoco>").unwrap();
    let s = load(&p).unwrap_err().to_string();
    assert!(s.contains("nope") && s.contains("<joint>"), "{s}");

    std::fs::write(&p, "<mujoco><worldbody><body name='palm'><geom size='0.01'/><body name='f'><joint range='0'/><geom size='0.01'/></body></body></worldbody></mujoco>").unwrap();
    let s = load(&p).unwrap_err().to_string();
    assert!(
        s.contains("`range`") && s.contains("expected 2 numbers"),
        "{s}"
    );

    std::fs::write(&p, "<mujoco><worldbody><body name='palm'><geom type='box' size='0.01'/></body></worldbody></mujoco>").unwrap();
    let s = load(&p).unwrap_err().to_string();
    assert!(s.contains("box geom needs three half extents"), "{s}");
}

#[test]
fn unknown_mesh_asset_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("hand.xml");
    std::fs::write(&p, "<mujoco><worldbody><body name='palm'><geom type='mesh' mesh='ghost'/></body></worldbody></mujoco>").unwrap();
    let e = load(&p).unwrap_err();
    assert!(
        matches!(&e, HandError::UnknownMesh { mesh, .. } if mesh == "ghost"),
        "{e}"
    );
}

#[test]
fn missing_mesh_file_names_the_mesh_path() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("hand.xml");
    std::fs::write(&p, "<mujoco><compiler meshdir='meshes'/><asset><mesh file='palm.stl'/></asset><worldbody><body name='palm'><geom type='mesh' mesh='palm'/></body></worldbody></mujoco>").unwrap();
    let e = load(&p).unwrap_err();
    assert!(matches!(e, HandError::MeshRead { .. }), "{e}");
    assert!(e.to_string().contains("meshes/palm.stl"), "{e}");
}

#[test]
fn mesh_with_nan_vertex_is_rejected_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = hand_with_mesh(
        dir.path(),
        "bad.obj",
        b"v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n",
    );
    let e = load(&p).unwrap_err();
    assert!(matches!(e, HandError::MeshInvalid { .. }), "{e}");
    let s = e.to_string();
    assert!(s.contains("bad.obj") && s.contains("not finite"), "{s}");
}

#[test]
fn mesh_without_faces_is_rejected_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = hand_with_mesh(dir.path(), "empty.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\n");
    let s = load(&p).unwrap_err().to_string();
    assert!(s.contains("empty.obj") && s.contains("no faces"), "{s}");
    let mut stl = vec![0u8; 80];
    stl.extend_from_slice(&0u32.to_le_bytes());
    let p = hand_with_mesh(dir.path(), "empty.stl", &stl);
    let s = load(&p).unwrap_err().to_string();
    assert!(s.contains("empty.stl") && s.contains("no faces"), "{s}");
}

#[test]
fn unsupported_mesh_format_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let p = hand_with_mesh(dir.path(), "palm.dae", b"<COLLADA/>");
    let s = load(&p).unwrap_err().to_string();
    assert!(
        s.contains("palm.dae") && s.contains("unsupported mesh format"),
        "{s}"
    );
}

#[test]
fn root_and_dropped_joint_names_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let path = common::write_toy_hand(dir.path());
    let e = HandModel::try_load_mjcf(
        &path,
        &HandLoadOptions {
            root_body: Some("palm".into()),
            drop_joints: vec![],
        },
    )
    .unwrap_err();
    let s = e.to_string();
    assert!(
        matches!(e, HandError::RootBodyNotFound { .. })
            && s.contains("mount")
            && s.contains("base"),
        "{s}"
    );
    let e = HandModel::try_load_mjcf(
        &path,
        &HandLoadOptions {
            root_body: Some("base".into()),
            drop_joints: vec!["WRJ9".into()],
        },
    )
    .unwrap_err();
    assert!(
        matches!(&e, HandError::UnknownDroppedJoint { name, .. } if name == "WRJ9"),
        "{e}"
    );
    // The free joint of the mount is in the subtree of `mount`: it cannot be part of q.
    let e = HandModel::try_load_mjcf(
        &path,
        &HandLoadOptions {
            root_body: Some("mount".into()),
            drop_joints: vec![],
        },
    )
    .unwrap_err();
    assert!(matches!(e, HandError::UnsupportedJoint { .. }), "{e}");
}

#[test]
fn missing_shadow_install_says_run_setup() {
    let dir = tempfile::tempdir().unwrap();
    let e = HandModel::try_shadow_from_dir(dir.path()).unwrap_err();
    assert!(matches!(e, HandError::MissingDeps { .. }));
    assert!(e.to_string().contains("bash scripts/setup"), "{e}");
}
