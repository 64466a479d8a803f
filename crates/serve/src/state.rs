//! The shared state of a running service: the model, the hand, the caches, the admission
//! control, and the grasp computation itself ([`AppState::grasps_blocking`]).

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::time::Instant;

use odg_core::math::{Iso3, Point3};
use odg_hand::HandModel;
use odg_infer::{Generator, InferError};

use crate::api::{
    CONTACT_THRESHOLD_M, GRASPS_FORMAT, GraspMetricsOut, GraspOut, GraspRequest, GraspResponse,
    ObjectEntry, ObjectSummary, Pose,
};
use crate::config::ServeConfig;
use crate::error::{ApiError, ServeError};
use crate::prepare::{self, ObjectCache, PrepareLimits, Prepared};

/// Most hand vertices used for the contact metric (evenly strided; the hand's meshes have
/// more, and the metric needs only a dense sample).
const CONTACT_HAND_VERTICES: usize = 4096;

/// Everything a request handler reads.
#[derive(Debug)]
pub struct AppState {
    /// The configuration it was started with.
    pub config: ServeConfig,
    /// The model.
    pub generator: Generator,
    /// The Shadow Hand.
    pub hand: HandModel,
    /// Indices of the links that have a surface mesh (the answer's `links` order).
    pub hand_links: Vec<usize>,
    /// The built-in pool's ids, categories and sizes.
    pub pool: Vec<ObjectEntry>,
    /// Prepared built-in objects.
    pub objects: ObjectCache,
    /// The optional dataset for the browser tab.
    pub dataset: Option<odg_data::Dataset>,
    /// Admission control.
    pub admission: Admission,
    /// When the service started.
    pub started: Instant,
    /// Grasp requests answered 200.
    pub served: AtomicU64,
    /// Grasp requests answered 429.
    pub rejected: AtomicU64,
}

impl AppState {
    /// Loads the checkpoint, the hand, the pool's metadata and the dataset.
    pub fn load(config: ServeConfig) -> Result<AppState, ServeError> {
        for (name, v) in [
            ("max_concurrency", config.max_concurrency),
            ("max_body_bytes", config.max_body_bytes),
            ("max_mesh_bytes", config.max_mesh_bytes),
            ("max_points", config.max_points),
            ("max_grasps", config.max_grasps),
        ] {
            if v == 0 {
                return Err(ServeError::ZeroLimit { name });
            }
        }
        if !config.model_dir.join("model.json").exists() {
            return Err(ServeError::NoCheckpoint(config.model_dir.clone()));
        }
        let generator = Generator::load(&config.model_dir).map_err(|source| ServeError::Load {
            path: config.model_dir.clone(),
            source,
        })?;
        let hand = HandModel::try_shadow_default().map_err(|e| ServeError::Hand(e.to_string()))?;
        let hand_links = hand
            .links()
            .iter()
            .enumerate()
            .filter(|(_, l)| !l.surface_mesh.faces.is_empty())
            .map(|(i, _)| i)
            .collect();
        let pool = odg_objects::ObjectPool::builtin()
            .categories()
            .iter()
            .flat_map(|c| c.instances.iter())
            .map(|i| ObjectEntry {
                id: i.id.clone(),
                category: i.category.clone(),
                split: serde_json::to_value(i.split)
                    .ok()
                    .and_then(|v| v.as_str().map(str::to_string))
                    .unwrap_or_else(|| format!("{:?}", i.split)),
                max_diagonal_m: i.max_diagonal_m,
            })
            .collect();
        let dataset = match &config.dataset_dir {
            Some(dir) => Some(
                odg_data::Dataset::open(dir).map_err(|e| ServeError::Dataset {
                    path: dir.clone(),
                    reason: e.to_string(),
                })?,
            ),
            None => None,
        };
        Ok(AppState {
            admission: Admission::new(config.max_concurrency, config.queue),
            config,
            generator,
            hand,
            hand_links,
            pool,
            objects: ObjectCache::default(),
            dataset,
            started: Instant::now(),
            served: AtomicU64::new(0),
            rejected: AtomicU64::new(0),
        })
    }

    /// The limits preparation works under.
    pub fn prepare_limits(&self) -> PrepareLimits {
        PrepareLimits {
            num_points: self.generator.num_points(),
            view_size_px: self.generator.view_size_px(),
            max_mesh_bytes: self.config.max_mesh_bytes,
            max_points: self.config.max_points,
        }
    }

    /// The link names in the answer's `links` order.
    pub fn link_names(&self) -> Vec<String> {
        self.hand_links
            .iter()
            .map(|&i| self.hand.links()[i].name.clone())
            .collect()
    }

    /// Every link pose of `action` in the answer's `links` order.
    pub fn link_poses(&self, action: &odg_core::GraspAction) -> Result<Vec<Pose>, ApiError> {
        let pose = self
            .hand
            .forward(action)
            .map_err(|e| ApiError::internal(format!("posing the hand: {e}")))?;
        Ok(self
            .hand_links
            .iter()
            .map(|&i| pose_of(pose.link_pose(i)))
            .collect())
    }

    /// Answers a grasp request (blocking: call it on the blocking pool).
    pub fn grasps_blocking(&self, req: &GraspRequest) -> Result<GraspResponse, ApiError> {
        odg_train::batch::check_instruction(&req.instruction)
            .map_err(|r| ApiError::bad("instruction", r))?;
        if req.n == 0 || req.n > self.config.max_grasps {
            return Err(ApiError::bad(
                "n",
                format!("{} grasps; expected 1 to {}", req.n, self.config.max_grasps),
            ));
        }
        prepare::check_one_object(&req.object)?;
        let limits = self.prepare_limits();
        let owned;
        let prepared: &Prepared = match (&req.object.id, &req.object.mesh, &req.object.points) {
            (Some(id), _, _) => match &req.views {
                None => {
                    owned = self.objects.get(id, &limits)?;
                    &owned
                }
                Some(v) => {
                    let base = self.objects.get(id, &limits)?;
                    let views = prepare::decode_views(v, limits.view_size_px)?;
                    owned = Arc::new(Prepared {
                        input: base.input.clone(),
                        views,
                        solid: base.solid.clone(),
                        source: "builtin",
                    });
                    &owned
                }
            },
            (None, Some(m), _) => {
                owned = Arc::new(prepare::prepare_mesh(m, &limits, req.views.as_ref())?);
                &owned
            }
            (None, None, Some(p)) => {
                owned = Arc::new(prepare::prepare_points(p, &limits, req.views.as_ref())?);
                &owned
            }
            (None, None, None) => unreachable!("check_one_object passed"),
        };
        let started = Instant::now();
        let generated = self
            .generator
            .generate(
                &prepared.input,
                &prepared.views,
                &req.instruction,
                req.n,
                req.seed,
            )
            .map_err(|e| match e {
                InferError::BadInstruction(r) => ApiError::bad("instruction", r),
                InferError::BadCount(_) => ApiError::bad("n", e.to_string()),
                InferError::NonFinitePoint { .. } => ApiError::bad("object", e.to_string()),
                other => ApiError::internal(format!("generating grasps: {other}")),
            })?;
        let model_seconds = started.elapsed().as_secs_f64();
        let limits_rad = self.hand.joint_limits_rad();
        let mut grasps = Vec::with_capacity(generated.actions.len());
        for action in &generated.actions {
            let action = if req.squeeze {
                odg_infer::squeeze(action, limits_rad)
            } else {
                *action
            };
            let pose = self
                .hand
                .forward(&action)
                .map_err(|e| ApiError::internal(format!("posing the hand: {e}")))?;
            let qpos = self
                .hand
                .qpos_from_joints(&action.joints_rad)
                .map_err(|e| ApiError::internal(format!("qpos: {e}")))?;
            let metrics = self.metrics(prepared, &generated.affordance, &pose, &action);
            grasps.push(GraspOut {
                action: action.to_vec(),
                qpos,
                link_poses: self
                    .hand_links
                    .iter()
                    .map(|&i| pose_of(pose.link_pose(i)))
                    .collect(),
                metrics,
            });
        }
        Ok(GraspResponse {
            format: GRASPS_FORMAT.into(),
            object: ObjectSummary {
                id: prepared.input.id.clone(),
                source: prepared.source.into(),
                num_points: prepared.input.points.len(),
                views_given: req.views.is_some(),
            },
            instruction: req.instruction.clone(),
            seed: req.seed,
            squeezed: req.squeeze,
            frame: "object".into(),
            model_seconds,
            points: prepared
                .input
                .points
                .iter()
                .map(|p| [p[0], p[1], p[2]])
                .collect(),
            affordance: generated.affordance,
            links: self.link_names(),
            grasps,
        })
    }

    fn metrics(
        &self,
        prepared: &Prepared,
        affordance: &[f32],
        pose: &odg_hand::HandPose,
        action: &odg_core::GraspAction,
    ) -> GraspMetricsOut {
        let hand_vertices: Vec<Point3> = self
            .hand
            .posed_link_meshes(pose)
            .into_iter()
            .flat_map(|(_, m)| m.vertices.into_iter())
            .map(|v| Point3::new(v[0], v[1], v[2]))
            .collect();
        let (depth, inside) = match &prepared.solid {
            Some(s) => {
                let d = odg_geom::metrics::penetration_depth(s, &hand_vertices);
                (Some(d.depth_m), Some(d.points_inside))
            }
            None => (None, None),
        };
        let stride = hand_vertices.len().div_ceil(CONTACT_HAND_VERTICES).max(1);
        let sample: Vec<&Point3> = hand_vertices.iter().step_by(stride).collect();
        let t2 = CONTACT_THRESHOLD_M * CONTACT_THRESHOLD_M;
        let mut contacts = 0usize;
        let mut aff_sum = 0.0f64;
        for (p, a) in prepared.input.points.iter().zip(affordance) {
            let q = Point3::new(p[0] as f64, p[1] as f64, p[2] as f64);
            if sample.iter().any(|h| (*h - q).norm_squared() <= t2) {
                contacts += 1;
                aff_sum += *a as f64;
            }
        }
        let joint_limit_excess_rad = action
            .joints_rad
            .iter()
            .zip(self.hand.joint_limits_rad())
            .map(|(q, (lo, hi))| (lo - q).max(0.0) + (q - hi).max(0.0))
            .sum();
        GraspMetricsOut {
            penetration_depth_m: depth,
            hand_points_inside: inside,
            contact_points: contacts,
            mean_affordance_at_contacts: (contacts > 0).then(|| aff_sum / contacts as f64),
            joint_limit_excess_rad,
        }
    }
}

/// An `Iso3` as a [`Pose`].
pub fn pose_of(t: &Iso3) -> Pose {
    let q = t.rotation.quaternion();
    Pose {
        translation_m: [t.translation.x, t.translation.y, t.translation.z],
        rotation_wxyz: [q.w, q.i, q.j, q.k],
    }
}

/// Bounded concurrency and a bounded queue: at most `running` requests in inference (a
/// semaphore) and at most `queue` more waiting; a request beyond both is refused (429).
#[derive(Debug)]
pub struct Admission {
    /// Inference slots.
    pub slots: Arc<tokio::sync::Semaphore>,
    admitted: AtomicUsize,
    limit: usize,
}

/// Holds a place in [`Admission`] until dropped.
#[derive(Debug)]
pub struct Ticket<'a> {
    admission: &'a Admission,
}

impl Drop for Ticket<'_> {
    fn drop(&mut self) {
        self.admission.admitted.fetch_sub(1, Ordering::SeqCst);
    }
}

impl Admission {
    /// `running` slots and `queue` waiting places.
    pub fn new(running: usize, queue: usize) -> Admission {
        Admission {
            slots: Arc::new(tokio::sync::Semaphore::new(running)),
            admitted: AtomicUsize::new(0),
            limit: running + queue,
        }
    }

    /// A place, or `None` when every slot and waiting place is taken.
    pub fn try_admit(&self) -> Option<Ticket<'_>> {
        let before = self.admitted.fetch_add(1, Ordering::SeqCst);
        if before >= self.limit {
            self.admitted.fetch_sub(1, Ordering::SeqCst);
            return None;
        }
        Some(Ticket { admission: self })
    }

    /// Requests admitted now (running or waiting).
    pub fn admitted(&self) -> usize {
        self.admitted.load(Ordering::SeqCst)
    }

    /// Running + waiting places.
    pub fn limit(&self) -> usize {
        self.limit
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn admission_refuses_past_running_plus_queue_and_frees_on_drop() {
        let a = Admission::new(2, 1);
        let t1 = a.try_admit().expect("first");
        let t2 = a.try_admit().expect("second");
        let t3 = a.try_admit().expect("third (queued)");
        assert!(
            a.try_admit().is_none(),
            "a fourth exceeds 2 running + 1 queued"
        );
        assert_eq!(a.admitted(), 3);
        drop(t2);
        let t4 = a.try_admit().expect("a place freed");
        assert!(a.try_admit().is_none());
        drop((t1, t3, t4));
        assert_eq!(a.admitted(), 0);
    }
}
