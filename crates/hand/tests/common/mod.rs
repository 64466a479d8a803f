//! Small MJCF hands and mesh files written for the loader tests.

use std::path::Path;

/// A closed tetrahedron as binary STL (outward winding).
pub fn write_tetra_stl(path: &Path) {
    let v = [
        [0.0f32, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    let faces = [[0usize, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
    let mut bin = vec![0u8; 80];
    bin.extend_from_slice(&(faces.len() as u32).to_le_bytes());
    for f in faces {
        bin.extend_from_slice(&[0u8; 12]);
        for k in f {
            for c in v[k] {
                bin.extend_from_slice(&c.to_le_bytes());
            }
        }
        bin.extend_from_slice(&[0u8; 2]);
    }
    std::fs::write(path, bin).unwrap();
}

/// A closed tetrahedron as OBJ.
pub const TETRA_OBJ: &str =
    "v 0 0 0\nv 0.02 0 0\nv 0 0.02 0\nv 0 0 0.02\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

/// Writes a toy hand that uses every MJCF feature the loader claims: include, nested default
/// classes with childclass, degrees, a custom euler sequence, meshdir, mesh scale, STL and
/// OBJ, pos/quat/euler/axisangle/xyaxes/zaxis, a frame, fromto, hinge and slide joints with
/// ref and ranges. Returns the main file.
pub fn write_toy_hand(dir: &Path) -> std::path::PathBuf {
    std::fs::create_dir_all(dir.join("meshes")).unwrap();
    std::fs::create_dir_all(dir.join("parts")).unwrap();
    write_tetra_stl(&dir.join("meshes/tet.stl"));
    std::fs::write(dir.join("meshes/quad.obj"), TETRA_OBJ).unwrap();
    std::fs::write(
        dir.join("parts/defaults.xml"),
        r#"<mujoco>
  <default>
    <default class="finger">
      <joint axis="1 0 0" range="0 80"/>
      <geom contype="0" conaffinity="0"/>
      <default class="slider"><joint type="slide" axis="0 0 1" range="-0.01 0.02"/></default>
      <default class="spread"><joint axis="0 1 0" range="-20 20"/></default>
    </default>
  </default>
</mujoco>"#,
    )
    .unwrap();
    let main = dir.join("toy.xml");
    std::fs::write(
        &main,
        r#"<mujoco model="toy">
  <compiler angle="degree" eulerseq="zyx" meshdir="meshes"/>
  <include file="parts/defaults.xml"/>
  <asset>
    <mesh name="tet" file="tet.stl" scale="0.01 0.02 0.03"/>
    <mesh file="quad.obj"/>
  </asset>
  <worldbody>
    <geom type="plane" size="1 1 0.1"/>
    <body name="mount" pos="0 0 0.5">
      <freejoint name="mount_free"/>
      <geom type="sphere" size="0.01"/>
      <body name="base" pos="0.1 0 0.2" quat="0.9 0.1 0.2 0.3">
        <joint name="wrist" axis="0 1 0" range="-30 30"/>
        <geom type="box" size="0.02 0.03 0.01"/>
        <body name="a" pos="0 0 0.05" axisangle="1 1 0 30" childclass="finger">
          <joint name="ja" range="-45 60" ref="10"/>
          <geom type="mesh" mesh="tet"/>
          <frame pos="0.01 0 0" zaxis="0 1 1">
            <body name="b" xyaxes="0 1 0 -1 0 0">
              <joint name="jb" class="slider" pos="0 0 0.01"/>
              <joint name="jc" axis="0 1 1" pos="0.01 0 0" range="0 90"/>
              <geom type="capsule" fromto="0 0 0 0 0 0.03" size="0.005"/>
              <body name="c" pos="0 0.02 0" euler="10 20 30">
                <joint name="jd" class="spread"/>
                <geom type="mesh" mesh="quad"/>
                <geom type="cylinder" size="0.004 0.01" pos="0 0 0.02" contype="1" conaffinity="1"/>
              </body>
            </body>
          </frame>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>"#,
    )
    .unwrap();
    main
}
