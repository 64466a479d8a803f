//! The MuJoCo scene DexGraspBench simulates: its Shadow Hand on a free root driven by a mocap
//! weld, and a free object made of the convex pieces, built through MuJoCo's model editing
//! (`MjSpec`) the way its `MjHO` builds it:
//!
//! - options: timestep 4 ms, implicit-fast integrator, gravity off, elliptic cones,
//!   impratio 10, 2 no-slip iterations;
//! - hand: the MJCF attached (prefix `child-`) through a frame at the origin; its
//!   `<worldbody>` becomes the body `child-world` with a free joint, welded to a mocap body
//!   (weld solimp `0.9 0.95 0.001 0.5 2`, default solref, identity relative pose); every hand
//!   geom gets solimp `0.5 0.99 0.0001` and solref `0.005 1` (the Menagerie values);
//! - object: body `object` with a free joint; for each `urdf/meshes/*.obj` a mesh scaled by
//!   `obj_scale`, a visual geom (density 0, no contacts) and a collision geom whose density makes
//!   the object's nominal mass `obj_mass_kg` (from `info/simplified.json`: the unit-scale volume
//!   is `mass / (density · scale³)`);
//! - every geom: friction `[0.6, 0.02]` (rolling left at MuJoCo's default) and condim 4.

use crate::config::{PieceOrder, ProtocolConfig};
use crate::error::DgbError;
use crate::qpos::QPOS_DIM;
use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_editing::MjsBody;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Prefix DexGraspBench gives the attached hand's elements.
pub const HAND_PREFIX: &str = "child-";
/// Name of the hand's root body after attachment.
pub const HAND_ROOT_BODY: &str = "child-world";
/// Name of the object body.
pub const OBJECT_BODY: &str = "object";

/// The convex pieces and nominal-mass information of one DexGraspBench object folder.
#[derive(Clone, Debug)]
pub struct ObjectAssets {
    /// The object folder.
    pub dir: PathBuf,
    /// `urdf/meshes/*.obj`, sorted by name.
    pub piece_paths: Vec<PathBuf>,
    /// Volume of the unit-normalised mesh, `mass / (density · scale³)` of `info/simplified.json`.
    pub unit_volume: f64,
}

impl ObjectAssets {
    /// Reads an object folder (`urdf/meshes/*.obj`, `info/simplified.json`); `order` is the
    /// order of the pieces (see [`PieceOrder`]).
    pub fn try_load(dir: &Path, order: PieceOrder) -> Result<Self, DgbError> {
        let bad = |reason: String| DgbError::Object {
            path: dir.display().to_string(),
            reason,
        };
        let meshes = dir.join("urdf/meshes");
        let mut piece_paths: Vec<PathBuf> = std::fs::read_dir(&meshes)
            .map_err(|e| bad(format!("cannot list {}: {e}", meshes.display())))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "obj"))
            .collect();
        if order == PieceOrder::Sorted {
            piece_paths.sort();
        }
        if piece_paths.is_empty() {
            return Err(bad(format!("no .obj pieces in {}", meshes.display())));
        }
        let info_path = dir.join("info/simplified.json");
        let text = std::fs::read_to_string(&info_path)
            .map_err(|e| bad(format!("cannot read {}: {e}", info_path.display())))?;
        let info: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| bad(format!("{} is not JSON: {e}", info_path.display())))?;
        let num = |k: &str| {
            info.get(k)
                .and_then(|v| v.as_f64())
                .filter(|v| v.is_finite() && *v > 0.0)
                .ok_or_else(|| {
                    bad(format!(
                        "{}: `{k}` must be a positive number",
                        info_path.display()
                    ))
                })
        };
        // powf, not powi: the same libm pow as Python's `**`, so the density matches DexGraspBench to the bit.
        let unit_volume = num("mass")? / (num("density")? * num("scale")?.powf(3.0));
        Ok(ObjectAssets {
            dir: dir.to_path_buf(),
            piece_paths,
            unit_volume,
        })
    }

    /// Density (kg/m³) that gives the object `mass_kg` at `obj_scale`.
    pub fn density_for(&self, mass_kg: f64, obj_scale: f64) -> f64 {
        mass_kg / (self.unit_volume * obj_scale.powf(3.0))
    }
}

/// A compiled scene plus the indices the protocol needs. Cheap to share (`Arc`) across threads;
/// each evaluation makes its own `MjData`.
#[derive(Debug)]
pub struct DgbScene {
    pub(crate) model: Arc<MjModel>,
    /// Body id of the object.
    pub object_body: usize,
    /// qpos address of the object's free joint (7 numbers).
    pub object_qpos_adr: usize,
    /// Body id of the mocap body (hand bodies have ids below it).
    pub mocap_body: usize,
    /// `ctrl = ctrl_from_joints · qpos[7..29]` (nu × 22, row-major), the actuator moment rows
    /// over the finger dofs, as DexGraspBench's `_qpos2ctrl`.
    pub ctrl_from_joints: Vec<[f64; QPOS_DIM - 7]>,
    /// Mass MuJoCo computed for the object body, kg (the pieces' volume times the density).
    pub object_mass_kg: f64,
    /// The density given to the collision pieces, kg/m³.
    pub object_density: f64,
}

fn mj_err(what: &str, e: impl std::fmt::Display) -> DgbError {
    DgbError::MuJoCo {
        what: what.into(),
        reason: e.to_string(),
    }
}

fn find_body_mut<'a>(body: &'a mut MjsBody, name: &str) -> Option<&'a mut MjsBody> {
    body.child_mut(name)
}

impl DgbScene {
    /// Builds and compiles the scene for `hand_xml` and one object at `obj_scale`.
    pub fn try_build(
        hand_xml: &Path,
        object: &ObjectAssets,
        obj_scale: f64,
        cfg: &ProtocolConfig,
    ) -> Result<Self, DgbError> {
        let what = format!("{} at scale {obj_scale}", object.dir.display());
        let hand_err = |reason: String| DgbError::Hand {
            path: hand_xml.display().to_string(),
            reason,
        };
        let mut hand = MjSpec::from_xml(hand_xml)
            .map_err(|e| hand_err(format!("MuJoCo could not parse it: {e}")))?;
        // Absolute mesh paths, so the attached copy finds them whatever the parent's meshdir.
        let hand_dir = hand_xml.parent().unwrap_or(Path::new("."));
        let meshdir = hand_dir.join(hand.compiler().meshdir());
        for m in hand.mesh_iter_mut() {
            let f = PathBuf::from(m.file());
            if f.is_relative() {
                let abs = meshdir.join(&f);
                m.set_file(&abs.to_string_lossy());
            }
        }
        hand.compiler_mut().set_meshdir("");
        for g in hand.geom_iter_mut() {
            g.solimp_mut()[..3].copy_from_slice(&cfg.hand_solimp);
            g.solref_mut()[..2].copy_from_slice(&cfg.hand_solref);
        }

        let mut spec = MjSpec::new();
        {
            let o = spec.option_mut();
            o.timestep = cfg.timestep_s;
            o.integrator = MjtIntegrator::mjINT_IMPLICITFAST as i32;
            o.disableflags = MjtDisableBit::mjDSBL_GRAVITY as i32;
            // DexGraspBench sets cone and impratio after attaching; setting them before gives
            // the same model and spares MuJoCo's attach-conflict warning about the child's values.
            o.cone = MjtCone::mjCONE_ELLIPTIC as i32;
            o.noslip_iterations = cfg.noslip_iterations;
            o.impratio = cfg.impratio;
        }
        spec.world_body_mut()
            .add_frame()
            .attach_by_deep_copy(hand.world_body_mut(), HAND_PREFIX, "")
            .map_err(|e| mj_err(&what, format!("attaching the hand: {e}")))?;
        {
            let root = find_body_mut(spec.world_body_mut(), HAND_ROOT_BODY)
                .ok_or_else(|| hand_err(format!("after attaching, no body {HAND_ROOT_BODY:?}")))?;
            root.add_free_joint().with_name("hand_freejoint");
        }
        spec.world_body_mut()
            .add_body()
            .with_name("mocap_body")
            .set_mocap(true);
        {
            let eq = spec.add_equality();
            eq.set_type(MjtEq::mjEQ_WELD);
            eq.set_objtype(MjtObjBase::mjOBJ_BODY);
            eq.set_name1("mocap_body");
            eq.set_name2(HAND_ROOT_BODY);
            *eq.solimp_mut() = cfg.weld_solimp;
            let mut data = [0.0; 11];
            // anchor 0, relpose all zero (MuJoCo then takes the pose at qpos0), torquescale 1.
            data[10] = 1.0;
            eq.data_mut()[..11].copy_from_slice(&data);
        }

        let density = object.density_for(cfg.obj_mass_kg, obj_scale);
        for p in &object.piece_paths {
            let stem = p
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let m = spec.add_mesh();
            m.with_name(&stem);
            m.set_file(&p.to_string_lossy());
            *m.scale_mut() = [obj_scale; 3];
        }
        {
            let body = spec.world_body_mut().add_body().with_name(OBJECT_BODY);
            body.add_free_joint().with_name("obj_freejoint");
            for p in &object.piece_paths {
                let stem = p
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default();
                let id = stem.trim_start_matches("convex_piece_").to_string();
                let v = body.add_geom();
                v.with_name(&format!("object_visual_{id}"));
                v.set_type(MjtGeomBase::mjGEOM_MESH);
                v.set_meshname(&stem);
                v.set_density(0.0);
                v.set_contype(0);
                v.set_conaffinity(0);
                let c = body.add_geom();
                c.with_name(&format!("object_collision_{id}"));
                c.set_type(MjtGeomBase::mjGEOM_MESH);
                c.set_meshname(&stem);
                c.set_density(density);
            }
        }
        for g in spec.geom_iter_mut() {
            g.friction_mut()[..2].copy_from_slice(&cfg.friction);
            g.set_condim(cfg.condim);
        }
        spec.add_key();
        let model = spec.compile().map_err(|e| mj_err(&what, e))?;
        Self::try_from_model(model, hand_xml, density)
    }

    fn try_from_model(model: MjModel, hand_xml: &Path, density: f64) -> Result<Self, DgbError> {
        let hand_err = |reason: String| DgbError::Hand {
            path: hand_xml.display().to_string(),
            reason,
        };
        let object_body = model
            .name_to_id(MjtObjBase::mjOBJ_BODY, OBJECT_BODY)
            .expect("the scene builder adds the object body");
        let mocap_body = model
            .name_to_id(MjtObjBase::mjOBJ_BODY, "mocap_body")
            .expect("the scene builder adds the mocap body");
        let nq = model.ffi().nq as usize;
        let nv = model.ffi().nv as usize;
        let nu = model.ffi().nu as usize;
        if nq != QPOS_DIM + 7 || nv != QPOS_DIM - 1 + 6 {
            return Err(hand_err(format!(
                "the scene has nq = {nq}, nv = {nv}; expected {} and {} (a free root, 22 hinge finger joints, a free object)",
                QPOS_DIM + 7,
                QPOS_DIM - 1 + 6
            )));
        }
        let obj_jnt = model.body_jntadr()[object_body] as usize;
        let object_qpos_adr = model.jnt_qposadr()[obj_jnt] as usize;
        let object_mass_kg = model.body_mass()[object_body];
        let model = Arc::new(model);
        // Actuator moments at qpos0, densified over the finger dofs (6..28).
        let mut data = MjData::new(model.clone());
        data.forward();
        let nout = model.ffi().nout as usize;
        if nout != nu {
            return Err(hand_err(format!(
                "{nout} actuator outputs for {nu} controls; expected one each"
            )));
        }
        let mut ctrl_from_joints = vec![[0.0; QPOS_DIM - 7]; nu];
        let (rownnz, rowadr, colind, moment) = (
            data.moment_rownnz(),
            data.moment_rowadr(),
            data.moment_colind(),
            data.actuator_moment(),
        );
        for r in 0..nu {
            for k in 0..rownnz[r] as usize {
                let idx = rowadr[r] as usize + k;
                let col = colind[idx] as usize;
                if (6..6 + QPOS_DIM - 7).contains(&col) {
                    ctrl_from_joints[r][col - 6] = moment[idx];
                }
            }
        }
        drop(data);
        Ok(DgbScene {
            model,
            object_body,
            object_qpos_adr,
            mocap_body,
            ctrl_from_joints,
            object_mass_kg,
            object_density: density,
        })
    }

    /// The compiled model.
    pub fn model(&self) -> &MjModel {
        &self.model
    }

    /// The actuator targets of a hand qpos (`ctrl_from_joints · qpos[7..]`).
    pub fn ctrl_of(&self, qpos: &[f64; QPOS_DIM]) -> Vec<f64> {
        self.ctrl_from_joints
            .iter()
            .map(|row| row.iter().zip(&qpos[7..]).map(|(a, b)| a * b).sum())
            .collect()
    }
}
