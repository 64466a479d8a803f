//! [`HandModel`]: the kinematic tree, joints and link geometry of one hand, built from MJCF.

use crate::error::HandError;
use crate::mesh_io::{checked_mesh, read_mesh_file};
use crate::mjcf::attrs::{Attrs, invalid, parse_floats, z_to};
use crate::mjcf::{self, JointKind, WorldModel};
use crate::primitives;
use odg_core::Mesh;
use odg_core::math::{Iso3, Point3, Vec3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// How to cut a hand out of an MJCF model.
#[derive(Clone, Debug, Default, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct HandLoadOptions {
    /// The body whose frame is the hand root (the action's `object_from_hand_root`). The hand
    /// is this body and everything below it. `None`: the single top-level body of
    /// `<worldbody>` (an error if there are several).
    pub root_body: Option<String>,
    /// Joints held at their `ref` value and left out of `q` (the Shadow Hand's wrist,
    /// `robot0:WRJ1` and `robot0:WRJ0`). Every name must exist in the model.
    pub drop_joints: Vec<String>,
}

/// A primitive or mesh shape as the MJCF wrote it (sizes in metres, MuJoCo conventions).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GeomShape {
    /// `size = radius`.
    Sphere { radius_m: f64 },
    /// Along the geom's z axis.
    Capsule { radius_m: f64, half_length_m: f64 },
    /// Along the geom's z axis.
    Cylinder { radius_m: f64, half_length_m: f64 },
    /// Half extents along the geom's axes.
    Box { half_extents_m: [f64; 3] },
    /// Semi-axes.
    Ellipsoid { radii_m: [f64; 3] },
    /// A mesh asset, by name, and the file it came from.
    Mesh {
        asset: String,
        file: Option<PathBuf>,
    },
}

/// One geom of a link, with its triangle mesh already placed in the link frame.
#[derive(Clone, Debug)]
pub struct LinkGeom {
    /// The geom's `name`, if it has one.
    pub name: Option<String>,
    /// Shape and sizes.
    pub shape: GeomShape,
    /// The geom frame in the link (body) frame.
    pub link_from_geom: Iso3,
    /// The geom's surface in the link frame, metres (primitives are tessellated).
    pub mesh_in_link: Mesh,
    /// MuJoCo `contype`.
    pub contype: i32,
    /// MuJoCo `conaffinity`.
    pub conaffinity: i32,
    /// MuJoCo `group`.
    pub group: i32,
}

impl LinkGeom {
    /// A geom that takes part in no contact (`contype = conaffinity = 0`): a visual geom.
    pub fn is_visual_only(&self) -> bool {
        self.contype == 0 && self.conaffinity == 0
    }
}

/// One rigid link (an MJCF body of the hand subtree).
#[derive(Clone, Debug)]
pub struct Link {
    /// The MJCF body name.
    pub name: String,
    /// Parent link index (`None` for the root, index 0).
    pub parent: Option<usize>,
    /// The body's id in MuJoCo's compiled model of the same MJCF file.
    pub mujoco_body_id: usize,
    /// `parent_from_link` with this body's joints at their reference values (for the root:
    /// identity).
    pub parent_from_link: Iso3,
    /// Indices (into [`HandModel::joint_names`]) of the joints of this body, in file order.
    pub joints: Vec<usize>,
    /// All geoms of the body.
    pub geoms: Vec<LinkGeom>,
    /// The link's surface used for points and posing: its visual-only geoms merged, or all
    /// its geoms when it has no visual-only geom (see docs/HAND.md). Link frame, metres.
    pub surface_mesh: Mesh,
}

/// One joint of `q`.
#[derive(Clone, Debug, serde::Serialize)]
pub struct HandJoint {
    /// The MJCF joint name.
    pub name: String,
    /// Hinge (radians) or slide (metres).
    pub kind: JointKind,
    /// The link this joint moves.
    pub link: usize,
    /// Unit axis in the link frame.
    pub axis_in_link: [f64; 3],
    /// Anchor in the link frame, metres.
    pub anchor_in_link_m: [f64; 3],
    /// `(lower, upper)` limits in radians (metres for slides). Unlimited hinges get
    /// `(−π, π)`, unlimited slides `(−1 m, 1 m)`; see `limited`.
    pub range: (f64, f64),
    /// Whether the MJCF limits this joint.
    pub limited: bool,
    /// MJCF `ref`: the value at which the link sits in its written frame.
    pub reference: f64,
    /// Address of this joint in MuJoCo's `qpos` for the same MJCF file.
    pub mujoco_qpos_adr: usize,
}

/// A hand: kinematic tree, joints of `q` in MJCF order, link geometry, and the map to
/// MuJoCo's `qpos`.
///
/// Built by [`HandModel::try_load_mjcf`] (any MJCF hand), [`HandModel::try_shadow_default`]
/// (the gymnasium-robotics Shadow Hand, the project's hand) or
/// [`HandModel::try_load_menagerie_shadow`].
#[derive(Clone, Debug)]
pub struct HandModel {
    pub(crate) source: PathBuf,
    pub(crate) links: Vec<Link>,
    pub(crate) joints: Vec<HandJoint>,
    pub(crate) joint_names: Vec<String>,
    pub(crate) joint_limits: Vec<(f64, f64)>,
    /// For each link, the joints that move it (its own and its ancestors'), ascending.
    pub(crate) link_driving_joints: Vec<Vec<usize>>,
    pub(crate) mujoco_nq: usize,
    pub(crate) mujoco_qpos0: Vec<f64>,
    pub(crate) mujoco_body_names: Vec<String>,
    pub(crate) world_from_root_at_qpos0: Iso3,
}

impl HandModel {
    /// Loads a hand from an MJCF file (includes, default classes, compiler settings, meshes).
    ///
    /// Errors name the file and the element or mesh at fault: see [`HandError`].
    pub fn try_load_mjcf(path: &Path, options: &HandLoadOptions) -> Result<HandModel, HandError> {
        let world = mjcf::read_world(path)?;
        build(&world, options)
    }

    /// This hand with each link's surface (points, contact candidates, spheres) taken from
    /// the geoms MuJoCo collides (`contype` or `conaffinity` non-zero) instead of its visual
    /// meshes; links without collision geoms keep theirs. The Shadow Hand's capsules differ
    /// from its visual meshes by ~1.5 mm (docs/SYNTH.md), which is enough to drop a grasp
    /// optimised on one and simulated on the other.
    pub fn with_collision_surfaces(mut self) -> HandModel {
        for link in &mut self.links {
            let collision: Vec<&LinkGeom> =
                link.geoms.iter().filter(|g| !g.is_visual_only()).collect();
            if !collision.is_empty() {
                link.surface_mesh = merge(collision.into_iter().map(|g| &g.mesh_in_link));
            }
        }
        self
    }

    /// The MJCF file this hand was loaded from.
    pub fn source_path(&self) -> &Path {
        &self.source
    }

    /// Joint names of `q`, in MJCF order.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// `(lower, upper)` per joint of `q`, radians (metres for slide joints).
    pub fn joint_limits_rad(&self) -> &[(f64, f64)] {
        &self.joint_limits
    }

    /// The joints of `q` with their axes, limits and qpos addresses.
    pub fn joints(&self) -> &[HandJoint] {
        &self.joints
    }

    /// Links; index 0 is the root, parents come before children.
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// Number of joints in `q`.
    pub fn num_joints(&self) -> usize {
        self.joints.len()
    }

    /// The index of the link named `name`.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// The joints (indices into `q`) that move link `link`: its own and its ancestors'.
    pub fn driving_joints(&self, link: usize) -> &[usize] {
        &self.link_driving_joints[link]
    }

    /// The root body's world frame in the MJCF with every joint at its reference value.
    pub fn world_from_root_at_qpos0(&self) -> Iso3 {
        self.world_from_root_at_qpos0
    }

    /// Joint values at the middle of their limits.
    pub fn mid_joints(&self) -> Vec<f64> {
        self.joint_limits
            .iter()
            .map(|(lo, hi)| 0.5 * (lo + hi))
            .collect()
    }
}

fn build(world: &WorldModel, options: &HandLoadOptions) -> Result<HandModel, HandError> {
    let path = &world.path;
    let root = match &options.root_body {
        Some(name) => world
            .bodies
            .iter()
            .position(|b| &b.name == name)
            .ok_or_else(|| HandError::RootBodyNotFound {
                path: path.clone(),
                name: name.clone(),
                available: body_list(world),
            })?,
        None => {
            let top: Vec<usize> = (1..world.bodies.len())
                .filter(|&i| world.bodies[i].parent == Some(0))
                .collect();
            match top.as_slice() {
                [one] => *one,
                _ => {
                    return Err(HandError::RootBodyNotFound {
                        path: path.clone(),
                        name: "(none given)".into(),
                        available: format!(
                            "{} top-level bodies, name one: {}",
                            top.len(),
                            body_list(world)
                        ),
                    });
                }
            }
        }
    };
    for name in &options.drop_joints {
        if !world.joints.iter().any(|j| &j.name == name) {
            return Err(HandError::UnknownDroppedJoint {
                path: path.clone(),
                name: name.clone(),
            });
        }
    }

    // MuJoCo's qpos layout over the whole model.
    let mut qpos_adr = Vec::with_capacity(world.joints.len());
    let mut mujoco_qpos0 = Vec::new();
    for body in &world.bodies {
        for &j in &body.joints {
            let jd = &world.joints[j];
            qpos_adr.push((j, mujoco_qpos0.len()));
            match jd.kind {
                JointKind::Hinge | JointKind::Slide => mujoco_qpos0.push(jd.reference),
                JointKind::Ball => mujoco_qpos0.extend_from_slice(&[1.0, 0.0, 0.0, 0.0]),
                JointKind::Free => {
                    let f = &body.parent_from_body;
                    let q = f.rotation;
                    mujoco_qpos0.extend_from_slice(&[
                        f.translation.x,
                        f.translation.y,
                        f.translation.z,
                        q.w,
                        q.i,
                        q.j,
                        q.k,
                    ]);
                }
            }
        }
    }
    let adr_of: HashMap<usize, usize> = qpos_adr.into_iter().collect();

    let mut world_from = vec![Iso3::identity(); world.bodies.len()];
    for (i, b) in world.bodies.iter().enumerate().skip(1) {
        world_from[i] = world_from[b.parent.unwrap_or(0)] * b.parent_from_body;
    }

    let bodies = world.subtree(root);
    let link_of: HashMap<usize, usize> = bodies.iter().enumerate().map(|(l, &b)| (b, l)).collect();
    let mut links = Vec::with_capacity(bodies.len());
    let mut joints: Vec<HandJoint> = Vec::new();
    let mut mesh_cache: HashMap<(PathBuf, [u64; 3]), Mesh> = HashMap::new();
    for (l, &b) in bodies.iter().enumerate() {
        let body = &world.bodies[b];
        let mut own = Vec::new();
        for &j in &body.joints {
            let jd = &world.joints[j];
            if options.drop_joints.contains(&jd.name) {
                continue;
            }
            if !matches!(jd.kind, JointKind::Hinge | JointKind::Slide) {
                return Err(HandError::UnsupportedJoint {
                    path: path.clone(),
                    name: jd.name.clone(),
                    kind: format!("{:?}", jd.kind).to_lowercase(),
                });
            }
            let default_range = if jd.kind == JointKind::Hinge {
                (-std::f64::consts::PI, std::f64::consts::PI)
            } else {
                (-1.0, 1.0)
            };
            own.push(joints.len());
            joints.push(HandJoint {
                name: jd.name.clone(),
                kind: jd.kind,
                link: l,
                axis_in_link: jd.axis.into(),
                anchor_in_link_m: jd.pos.into(),
                range: if jd.limited {
                    jd.range.unwrap_or(default_range)
                } else {
                    default_range
                },
                limited: jd.limited,
                reference: jd.reference,
                mujoco_qpos_adr: adr_of[&j],
            });
        }
        let mut geoms = Vec::new();
        for g in &body.geoms {
            if let Some(geom) = resolve_geom(world, g, &mut mesh_cache)? {
                geoms.push(geom);
            }
        }
        let visual: Vec<&LinkGeom> = geoms.iter().filter(|g| g.is_visual_only()).collect();
        let chosen: Vec<&LinkGeom> = if visual.is_empty() {
            geoms.iter().collect()
        } else {
            visual
        };
        let surface_mesh = merge(chosen.iter().map(|g| &g.mesh_in_link));
        links.push(Link {
            name: body.name.clone(),
            parent: if l == 0 {
                None
            } else {
                body.parent.map(|p| link_of[&p])
            },
            mujoco_body_id: b,
            parent_from_link: if l == 0 {
                Iso3::identity()
            } else {
                body.parent_from_body
            },
            joints: own,
            geoms,
            surface_mesh,
        });
    }
    let mut link_driving_joints: Vec<Vec<usize>> = Vec::with_capacity(links.len());
    for l in 0..links.len() {
        let mut js = match links[l].parent {
            Some(p) => link_driving_joints[p].clone(),
            None => Vec::new(),
        };
        js.extend_from_slice(&links[l].joints);
        js.sort_unstable();
        link_driving_joints.push(js);
    }
    Ok(HandModel {
        source: path.clone(),
        joint_names: joints.iter().map(|j| j.name.clone()).collect(),
        joint_limits: joints.iter().map(|j| j.range).collect(),
        links,
        joints,
        link_driving_joints,
        mujoco_nq: mujoco_qpos0.len(),
        mujoco_qpos0,
        mujoco_body_names: world.bodies.iter().map(|b| b.name.clone()).collect(),
        world_from_root_at_qpos0: world_from[root],
    })
}

fn body_list(world: &WorldModel) -> String {
    let names: Vec<&str> = world
        .bodies
        .iter()
        .skip(1)
        .map(|b| b.name.as_str())
        .collect();
    names.join(", ")
}

/// Concatenates meshes (an empty mesh for none).
pub(crate) fn merge<'a>(meshes: impl Iterator<Item = &'a Mesh>) -> Mesh {
    let mut out = Mesh::default();
    for m in meshes {
        let base = out.vertices.len() as u32;
        out.vertices.extend_from_slice(&m.vertices);
        out.faces.extend(
            m.faces
                .iter()
                .map(|f| [f[0] + base, f[1] + base, f[2] + base]),
        );
    }
    out
}

fn resolve_geom(
    world: &WorldModel,
    g: &mjcf::GeomElem,
    cache: &mut HashMap<(PathBuf, [u64; 3]), Mesh>,
) -> Result<Option<LinkGeom>, HandError> {
    let el = &g.el;
    let a = Attrs {
        el,
        defaults: world.defaults.get(&g.class, "geom"),
    };
    let kind = a.get("type").unwrap_or("sphere");
    let size = match a.get("size") {
        Some(v) => parse_floats(el, "size", v)?,
        None => Vec::new(),
    };
    let fromto = match a.get("fromto") {
        Some(v) => Some(crate::mjcf::attrs::parse_n::<6>(el, "fromto", v)?),
        None => None,
    };
    let need = |n: usize, what: &str| -> Result<(), HandError> {
        if size.len() < n {
            return Err(invalid(
                el,
                "size",
                format!("a {kind} geom needs {what}, got {} numbers", size.len()),
            ));
        }
        Ok(())
    };
    let mut frame = a.frame(&world.compiler)?;
    let mut half_from_fromto = None;
    if let (Some(ft), true) = (
        fromto,
        matches!(kind, "capsule" | "cylinder" | "box" | "ellipsoid"),
    ) {
        let p0 = Vec3::new(ft[0], ft[1], ft[2]);
        let p1 = Vec3::new(ft[3], ft[4], ft[5]);
        let d = p1 - p0;
        if d.norm() < 1e-12 {
            return Err(invalid(el, "fromto", "the two end points coincide".into()));
        }
        frame = Iso3::from_parts(((p0 + p1) * 0.5).into(), z_to(&d.normalize()));
        half_from_fromto = Some(0.5 * d.norm());
    }
    let shape = match kind {
        "sphere" => {
            need(1, "a radius")?;
            GeomShape::Sphere { radius_m: size[0] }
        }
        "capsule" | "cylinder" => {
            let half = match half_from_fromto {
                Some(h) => {
                    need(1, "a radius")?;
                    h
                }
                None => {
                    need(2, "a radius and a half length")?;
                    size[1]
                }
            };
            if kind == "capsule" {
                GeomShape::Capsule {
                    radius_m: size[0],
                    half_length_m: half,
                }
            } else {
                GeomShape::Cylinder {
                    radius_m: size[0],
                    half_length_m: half,
                }
            }
        }
        "box" => {
            need(3, "three half extents")?;
            GeomShape::Box {
                half_extents_m: [size[0], size[1], size[2]],
            }
        }
        "ellipsoid" => {
            need(3, "three radii")?;
            GeomShape::Ellipsoid {
                radii_m: [size[0], size[1], size[2]],
            }
        }
        "mesh" => {
            let Some(name) = a.get("mesh") else {
                return Err(invalid(
                    el,
                    "mesh",
                    "a mesh geom needs a `mesh` attribute".into(),
                ));
            };
            let asset = world
                .meshes
                .get(name)
                .ok_or_else(|| HandError::UnknownMesh {
                    path: el.file.as_path().to_path_buf(),
                    geom: el.describe(),
                    mesh: name.to_string(),
                })?;
            GeomShape::Mesh {
                asset: name.to_string(),
                file: asset.file.as_ref().map(|f| world.mesh_path(f)),
            }
        }
        "plane" | "hfield" | "sdf" => {
            return Err(invalid(
                el,
                "type",
                format!("a {kind} geom cannot be part of a hand link"),
            ));
        }
        other => {
            return Err(invalid(
                el,
                "type",
                format!("unknown geom type \"{other}\""),
            ));
        }
    };
    for (i, s) in size.iter().enumerate() {
        if *s < 0.0 && !matches!(shape, GeomShape::Mesh { .. }) {
            return Err(invalid(
                el,
                "size",
                format!("size entry {i} is negative ({s})"),
            ));
        }
    }
    let geom_mesh = match &shape {
        GeomShape::Sphere { radius_m } => primitives::sphere_mesh(*radius_m),
        GeomShape::Capsule {
            radius_m,
            half_length_m,
        } => primitives::capsule_mesh(*radius_m, *half_length_m),
        GeomShape::Cylinder {
            radius_m,
            half_length_m,
        } => primitives::cylinder_mesh(*radius_m, *half_length_m),
        GeomShape::Box { half_extents_m } => primitives::box_mesh(*half_extents_m),
        GeomShape::Ellipsoid { radii_m } => primitives::ellipsoid_mesh(*radii_m),
        GeomShape::Mesh { asset, .. } => load_asset(world, asset, cache)?,
    };
    let frame = g.body_from_frame * frame;
    let mesh_in_link = geom_mesh.map_vertices(|p| frame * p);
    Ok(Some(LinkGeom {
        name: el.attr("name").map(str::to_string),
        shape,
        link_from_geom: frame,
        mesh_in_link,
        contype: a.i32("contype")?.unwrap_or(1),
        conaffinity: a.i32("conaffinity")?.unwrap_or(1),
        group: a.i32("group")?.unwrap_or(0),
    }))
}

fn load_asset(
    world: &WorldModel,
    name: &str,
    cache: &mut HashMap<(PathBuf, [u64; 3]), Mesh>,
) -> Result<Mesh, HandError> {
    let asset = &world.meshes[name];
    let s = asset.scale;
    let scale = |m: Mesh| m.map_vertices(|p| Point3::new(p.x * s.x, p.y * s.y, p.z * s.z));
    match &asset.file {
        Some(file) => {
            let full = world.mesh_path(file);
            let key = (full.clone(), [s.x.to_bits(), s.y.to_bits(), s.z.to_bits()]);
            if let Some(m) = cache.get(&key) {
                return Ok(m.clone());
            }
            let m = scale(read_mesh_file(&full)?);
            cache.insert(key, m.clone());
            Ok(m)
        }
        None => {
            let el = &asset.element;
            let (v, f) = WorldModel::inline_mesh(asset)?.unwrap_or_default();
            if v.len() % 3 != 0 || f.len() % 3 != 0 {
                return Err(invalid(
                    el,
                    "vertex",
                    "inline vertex and face lists need multiples of 3 numbers".into(),
                ));
            }
            let vertices: Vec<[f64; 3]> = v.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
            let faces: Vec<[u32; 3]> = f
                .chunks(3)
                .map(|c| [c[0] as u32, c[1] as u32, c[2] as u32])
                .collect();
            let m =
                checked_mesh(vertices, faces).map_err(|message| invalid(el, "face", message))?;
            Ok(scale(m))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shadow_default_has_22_finger_joints_in_mjcf_order() {
        let hand =
            HandModel::try_shadow_default().expect("Shadow Hand MJCF: run bash scripts/setup");
        let names: Vec<&str> = hand
            .joint_names()
            .iter()
            .map(|s| s.trim_start_matches("robot0:"))
            .collect();
        assert_eq!(
            names,
            [
                "FFJ3", "FFJ2", "FFJ1", "FFJ0", "MFJ3", "MFJ2", "MFJ1", "MFJ0", "RFJ3", "RFJ2",
                "RFJ1", "RFJ0", "LFJ4", "LFJ3", "LFJ2", "LFJ1", "LFJ0", "THJ4", "THJ3", "THJ2",
                "THJ1", "THJ0"
            ]
        );
        // Limits as written in robot.xml (radians).
        assert_eq!(hand.joint_limits_rad()[0], (-0.349, 0.349));
        assert_eq!(hand.joint_limits_rad()[12], (0.0, 0.785));
        assert_eq!(hand.joint_limits_rad()[21], (-1.571, 0.0));
        assert_eq!(hand.links()[0].name, "robot0:palm");
        assert_eq!(hand.links().len(), 23, "palm + 22 bodies below it");
        assert!(hand.joints().iter().all(|j| j.limited));
        // Every link with a mesh geom has a non-empty surface.
        for l in hand.links() {
            assert!(
                !l.surface_mesh.faces.is_empty(),
                "link {} has no surface",
                l.name
            );
        }
    }

    #[test]
    fn collision_surfaces_put_each_fingertip_surface_on_its_capsule() {
        let visual =
            HandModel::try_shadow_default().expect("Shadow Hand MJCF: run bash scripts/setup");
        let collision = visual.clone().with_collision_surfaces();
        let mut capsule_links = 0;
        for (v, c) in visual.links().iter().zip(collision.links()) {
            let capsules: Vec<&LinkGeom> = c
                .geoms
                .iter()
                .filter(|g| !g.is_visual_only())
                .filter(|g| matches!(g.shape, GeomShape::Capsule { .. }))
                .collect();
            if capsules.len() != 1 || c.geoms.iter().filter(|g| !g.is_visual_only()).count() != 1 {
                continue;
            }
            capsule_links += 1;
            let GeomShape::Capsule {
                radius_m,
                half_length_m,
            } = capsules[0].shape
            else {
                unreachable!()
            };
            // Every vertex lies on the capsule: radius from its axis segment.
            let geom_from_link = capsules[0].link_from_geom.inverse();
            for p in &c.surface_mesh.vertices {
                let q = geom_from_link * Point3::from(*p);
                let z = q.z.clamp(-half_length_m, half_length_m);
                let r = (q - Point3::new(0.0, 0.0, z)).norm();
                assert!(
                    (r - radius_m).abs() < 1e-9,
                    "{}: vertex {r} m from the axis, capsule radius {radius_m} m",
                    c.name
                );
            }
            assert_ne!(
                v.surface_mesh.vertices.len(),
                c.surface_mesh.vertices.len(),
                "{}: the visual mesh was kept",
                c.name
            );
        }
        assert!(capsule_links >= 5, "{capsule_links} links with one capsule");
    }
}
