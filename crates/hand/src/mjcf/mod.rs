//! Reading MJCF into a plain body tree: `<include>`, `<compiler>`, `<default>` classes
//! (nested, with `childclass` inheritance), `<asset><mesh>`, and `<worldbody>` bodies
//! (`<frame>` too) with their joints and geoms.
//!
//! Bodies are numbered as MuJoCo numbers them (0 = world, then depth-first in file order),
//! and joints in MuJoCo's order, so body ids and qpos addresses can be compared with
//! MuJoCo's compiled model directly.

pub(crate) mod attrs;
pub(crate) mod xml_tree;

use crate::error::HandError;
use attrs::{Attrs, Compiler, invalid, parse_floats, parse_n};
use odg_core::math::{Iso3, Vec3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use xml_tree::Element;

/// Kinds of MuJoCo joints.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum JointKind {
    /// Rotation about an axis (1 qpos number, radians).
    Hinge,
    /// Translation along an axis (1 qpos number, metres).
    Slide,
    /// Spherical joint (4 qpos numbers, a quaternion).
    Ball,
    /// Free joint (7 qpos numbers).
    Free,
}

impl JointKind {
    /// Number of qpos entries MuJoCo gives this joint.
    pub fn qpos_len(self) -> usize {
        match self {
            JointKind::Hinge | JointKind::Slide => 1,
            JointKind::Ball => 4,
            JointKind::Free => 7,
        }
    }
}

/// One joint as written in the MJCF, resolved with its defaults.
#[derive(Clone, Debug)]
pub(crate) struct JointDef {
    pub name: String,
    pub kind: JointKind,
    /// Unit axis in the body frame.
    pub axis: Vec3,
    /// Anchor in the body frame, metres.
    pub pos: Vec3,
    /// `range`, radians for hinges, metres for slides.
    pub range: Option<(f64, f64)>,
    pub limited: bool,
    /// `ref`: the qpos value at which the body is in its written frame.
    pub reference: f64,
}

/// A geom element kept for later resolution (only the hand's geoms are resolved).
#[derive(Clone, Debug)]
pub(crate) struct GeomElem {
    pub el: Element,
    pub class: String,
    /// Transform of an enclosing `<frame>` (identity if none): `body_from_frame`.
    pub body_from_frame: Iso3,
}

/// One body.
#[derive(Clone, Debug)]
pub(crate) struct BodyDef {
    pub name: String,
    /// Parent body index (`None` for the world body 0).
    pub parent: Option<usize>,
    pub parent_from_body: Iso3,
    /// Indices into [`WorldModel::joints`], in file order.
    pub joints: Vec<usize>,
    pub geoms: Vec<GeomElem>,
}

/// Inline `vertex` and `face` numbers of a `<mesh>`.
pub(crate) type InlineMesh = (Vec<f64>, Vec<f64>);

/// A `<mesh>` asset.
#[derive(Clone, Debug)]
pub(crate) struct MeshAsset {
    pub file: Option<PathBuf>,
    pub scale: Vec3,
    pub element: Element,
}

/// The whole MJCF, reduced to what kinematics and geometry need.
#[derive(Debug)]
pub(crate) struct WorldModel {
    pub path: PathBuf,
    pub compiler: Compiler,
    pub defaults: Defaults,
    pub bodies: Vec<BodyDef>,
    pub joints: Vec<JointDef>,
    pub meshes: HashMap<String, MeshAsset>,
}

/// Default classes, each holding the resolved (parent-merged) attributes per element tag.
#[derive(Debug, Default)]
pub(crate) struct Defaults {
    classes: HashMap<String, HashMap<String, Vec<(String, String)>>>,
}

impl Defaults {
    /// Resolved default attributes of `tag` in `class` (empty if the class sets none).
    pub fn get(&self, class: &str, tag: &str) -> &[(String, String)] {
        self.classes
            .get(class)
            .and_then(|c| c.get(tag))
            .map(Vec::as_slice)
            .unwrap_or(&[])
    }

    fn has(&self, class: &str) -> bool {
        self.classes.contains_key(class)
    }

    fn parse(&mut self, el: &Element, parent: Option<&str>) -> Result<(), HandError> {
        let name = match (el.attr("class"), parent) {
            (Some(c), _) => c.to_string(),
            (None, None) => "main".to_string(),
            (None, Some(_)) => {
                return Err(invalid(
                    el,
                    "class",
                    "a nested <default> needs a `class` attribute".into(),
                ));
            }
        };
        let mut tags: HashMap<String, Vec<(String, String)>> = match parent {
            Some(p) => self.classes.get(p).cloned().unwrap_or_default(),
            None => self.classes.get(&name).cloned().unwrap_or_default(),
        };
        for child in &el.children {
            if child.tag == "default" {
                continue;
            }
            let entry = tags.entry(child.tag.clone()).or_default();
            for (k, v) in &child.attrs {
                // An orientation written in a child class replaces any inherited one.
                if let Some(slot) = entry.iter_mut().find(|(kk, _)| kk == k) {
                    slot.1 = v.clone();
                } else {
                    entry.push((k.clone(), v.clone()));
                }
            }
        }
        self.classes.insert(name.clone(), tags);
        for child in el.children_named("default") {
            self.parse(child, Some(&name))?;
        }
        Ok(())
    }
}

/// Reads and resolves an MJCF file.
pub(crate) fn read_world(path: &Path) -> Result<WorldModel, HandError> {
    let root = xml_tree::read_tree(path)?;
    let mut compiler = Compiler::default();
    for c in root.children_named("compiler") {
        compiler.apply(c)?;
    }
    let mut defaults = Defaults::default();
    defaults.classes.insert("main".into(), HashMap::new());
    for d in root.children_named("default") {
        defaults.parse(d, None)?;
    }
    let mut world = WorldModel {
        path: path.to_path_buf(),
        compiler,
        defaults,
        bodies: vec![BodyDef {
            name: "world".into(),
            parent: None,
            parent_from_body: Iso3::identity(),
            joints: Vec::new(),
            geoms: Vec::new(),
        }],
        joints: Vec::new(),
        meshes: HashMap::new(),
    };
    for asset in root.children_named("asset") {
        for mesh in asset.children_named("mesh") {
            world.add_mesh_asset(mesh)?;
        }
    }
    for wb in root.children_named("worldbody") {
        world.add_children(wb, 0, Iso3::identity(), "main")?;
    }
    Ok(world)
}

impl WorldModel {
    fn class_of<'a>(&self, el: &'a Element, inherited: &'a str) -> Result<&'a str, HandError> {
        let class = el.attr("class").unwrap_or(inherited);
        if !self.defaults.has(class) {
            return Err(invalid(
                el,
                "class",
                format!("no <default class=\"{class}\"> is defined"),
            ));
        }
        Ok(class)
    }

    fn add_mesh_asset(&mut self, el: &Element) -> Result<(), HandError> {
        let class = self.class_of(el, "main")?.to_string();
        let a = Attrs {
            el,
            defaults: self.defaults.get(&class, "mesh"),
        };
        let file = a.get("file").map(PathBuf::from);
        let name = match (el.attr("name"), &file) {
            (Some(n), _) => n.to_string(),
            (None, Some(f)) => f
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default(),
            (None, None) => {
                return Err(invalid(
                    el,
                    "name",
                    "a <mesh> needs a `name` or a `file`".into(),
                ));
            }
        };
        let scale = a.vec3("scale")?.unwrap_or_else(|| Vec3::new(1.0, 1.0, 1.0));
        if file.is_none() && (el.attr("vertex").is_none() || el.attr("face").is_none()) {
            return Err(invalid(
                el,
                "file",
                "a <mesh> needs a `file`, or inline `vertex` and `face`".into(),
            ));
        }
        self.meshes.insert(
            name,
            MeshAsset {
                file,
                scale,
                element: el.clone(),
            },
        );
        Ok(())
    }

    /// The full path of a mesh file: absolute as written, else under `meshdir` (relative to
    /// the main model file's folder).
    pub fn mesh_path(&self, file: &Path) -> PathBuf {
        if file.is_absolute() {
            return file.to_path_buf();
        }
        let base = self.path.parent().unwrap_or(Path::new(""));
        match &self.compiler.mesh_dir {
            Some(d) => base.join(d).join(file),
            None => base.join(file),
        }
    }

    /// Adds the bodies, joints and geoms below `el` (a `<worldbody>`, `<body>` or `<frame>`) to
    /// body `body`; `body_from_frame` is the transform of enclosing `<frame>`s.
    fn add_children(
        &mut self,
        el: &Element,
        body: usize,
        body_from_frame: Iso3,
        childclass: &str,
    ) -> Result<(), HandError> {
        for child in &el.children {
            match child.tag.as_str() {
                "body" => {
                    let inner_class = child.attr("childclass").unwrap_or(childclass).to_string();
                    if !self.defaults.has(&inner_class) {
                        return Err(invalid(
                            child,
                            "childclass",
                            format!("no <default class=\"{inner_class}\"> is defined"),
                        ));
                    }
                    let a = Attrs {
                        el: child,
                        defaults: &[],
                    };
                    let parent_from_body = body_from_frame * a.frame(&self.compiler)?;
                    let name = child
                        .attr("name")
                        .map(str::to_string)
                        .unwrap_or_else(|| format!("body{}", self.bodies.len()));
                    let id = self.bodies.len();
                    self.bodies.push(BodyDef {
                        name,
                        parent: Some(body),
                        parent_from_body,
                        joints: Vec::new(),
                        geoms: Vec::new(),
                    });
                    self.add_children(child, id, Iso3::identity(), &inner_class)?;
                }
                "frame" => {
                    let class = child.attr("childclass").unwrap_or(childclass).to_string();
                    if !self.defaults.has(&class) {
                        return Err(invalid(
                            child,
                            "childclass",
                            format!("no <default class=\"{class}\"> is defined"),
                        ));
                    }
                    let a = Attrs {
                        el: child,
                        defaults: &[],
                    };
                    let f = body_from_frame * a.frame(&self.compiler)?;
                    self.add_children(child, body, f, &class)?;
                }
                "joint" | "freejoint" => {
                    if body == 0 {
                        return Err(invalid(
                            child,
                            "",
                            "a joint cannot be attached to the world body".into(),
                        ));
                    }
                    let j = self.parse_joint(child, &body_from_frame, childclass)?;
                    self.bodies[body].joints.push(self.joints.len());
                    self.joints.push(j);
                }
                "geom" => {
                    let class = self.class_of(child, childclass)?.to_string();
                    self.bodies[body].geoms.push(GeomElem {
                        el: child.clone(),
                        class,
                        body_from_frame,
                    });
                }
                "replicate" | "attach" | "composite" | "flexcomp" => {
                    return Err(HandError::MjcfInvalid {
                        path: child.file.as_path().to_path_buf(),
                        what: child.describe(),
                        message: format!(
                            "<{}> is not supported by this loader; expand it into plain bodies",
                            child.tag
                        ),
                    });
                }
                // inertial, site, camera, light, plugin: no effect on kinematics or link geometry.
                _ => {}
            }
        }
        Ok(())
    }

    fn parse_joint(
        &self,
        el: &Element,
        body_from_frame: &Iso3,
        childclass: &str,
    ) -> Result<JointDef, HandError> {
        let name = el
            .attr("name")
            .map(str::to_string)
            .unwrap_or_else(|| format!("joint{}", self.joints.len()));
        if el.tag == "freejoint" {
            return Ok(JointDef {
                name,
                kind: JointKind::Free,
                axis: Vec3::z(),
                pos: Vec3::zeros(),
                range: None,
                limited: false,
                reference: 0.0,
            });
        }
        let class = self.class_of(el, childclass)?;
        let a = Attrs {
            el,
            defaults: self.defaults.get(class, "joint"),
        };
        let kind = match a.get("type").unwrap_or("hinge") {
            "hinge" => JointKind::Hinge,
            "slide" => JointKind::Slide,
            "ball" => JointKind::Ball,
            "free" => JointKind::Free,
            other => {
                return Err(invalid(
                    el,
                    "type",
                    format!("expected hinge, slide, ball or free, got \"{other}\""),
                ));
            }
        };
        let axis_raw = a.vec3("axis")?.unwrap_or_else(Vec3::z);
        if axis_raw.norm() < 1e-12 {
            return Err(invalid(el, "axis", "the joint axis is zero".into()));
        }
        let axis = body_from_frame.rotation * axis_raw.normalize();
        let pos =
            body_from_frame * nalgebra::Point3::from(a.vec3("pos")?.unwrap_or_else(Vec3::zeros));
        let angular = kind == JointKind::Hinge;
        let to_si = |v: f64| {
            if angular {
                self.compiler.angle_rad(v)
            } else {
                v
            }
        };
        let range = match a.get("range") {
            Some(v) => {
                let [lo, hi] = parse_n::<2>(el, "range", v)?;
                Some((to_si(lo), to_si(hi)))
            }
            None => None,
        };
        let limited = match a.get("limited") {
            Some("true") => true,
            Some("false") => false,
            Some("auto") | None => self.compiler.auto_limits && range.is_some(),
            Some(other) => {
                return Err(invalid(
                    el,
                    "limited",
                    format!("expected true, false or auto, got \"{other}\""),
                ));
            }
        };
        if let Some((lo, hi)) = range
            && limited
            && lo > hi
        {
            return Err(invalid(
                el,
                "range",
                format!("lower limit {lo} is above upper limit {hi}"),
            ));
        }
        let reference = to_si(a.f64("ref")?.unwrap_or(0.0));
        Ok(JointDef {
            name,
            kind,
            axis,
            pos: pos.coords,
            range,
            limited,
            reference,
        })
    }

    /// Bodies in the subtree of `root` (itself first), in MuJoCo order.
    pub fn subtree(&self, root: usize) -> Vec<usize> {
        let mut inside = vec![false; self.bodies.len()];
        let mut out = Vec::new();
        for (i, b) in self.bodies.iter().enumerate() {
            if i == root || b.parent.is_some_and(|p| inside[p]) {
                inside[i] = true;
                out.push(i);
            }
        }
        out
    }

    /// Inline `vertex` numbers of a mesh asset, if any.
    pub fn inline_mesh(asset: &MeshAsset) -> Result<Option<InlineMesh>, HandError> {
        let el = &asset.element;
        match (el.attr("vertex"), el.attr("face")) {
            (Some(v), Some(f)) => Ok(Some((
                parse_floats(el, "vertex", v)?,
                parse_floats(el, "face", f)?,
            ))),
            _ => Ok(None),
        }
    }
}
