//! The retrieval baseline (`eval --method retrieval`): no learning, no optimisation — for each
//! test object, the synthesised grasps of the training objects nearest to it by shape, copied
//! unchanged (object frame to object frame). It is the floor a learned generator must clear:
//! the pool's instances of a category are alike enough that a memorised training set already
//! holds many objects.
//!
//! **Distance.** The symmetric Chamfer distance (odg-objects' [`chamfer_m`]) between 512-point
//! farthest-point clouds of the two objects in their canonical frames, over the pair's mean
//! maximum diagonal. Candidates: the training objects of the test object's own category (seen
//! categories), or of every category when its category has no training object with grasps
//! (the unseen ones). **Grasps.** The nearest objects' grasps in order of distance, cycling
//! through them so that the first `k` grasps come from the `k` nearest objects; within an
//! object, the grasps in a seed-driven order. With `scale_to_size`, each grasp's translation
//! is scaled by the ratio of the two objects' maximum diagonals (the size-scaled variant).

use odg_core::GraspAction;
use odg_core::grasp_file::ParsedGrasp;
use odg_core::math::{Point3, Real};
use odg_eval::run::GraspSource;
use odg_eval::samples::Sample;
use odg_objects::ObjectPool;
use odg_objects::variation::{SPREAD_POINTS, chamfer_m};
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::error::{BaselineError, Result};

/// How many nearest training objects the grasps are drawn from.
pub const NEAREST_OBJECTS: usize = 5;

/// One training object's grasps and cloud.
struct TrainingObject {
    id: String,
    category: String,
    max_diagonal_m: Real,
    cloud: Vec<Point3>,
    grasps: Vec<ParsedGrasp>,
}

/// The retrieval baseline over a synthesis folder's training objects.
pub struct RetrievalSource {
    dir: PathBuf,
    pool: ObjectPool,
    scale_to_size: bool,
    training: Vec<TrainingObject>,
    /// Per test object: indices into `training`, nearest first, with their relative distance.
    nearest: BTreeMap<String, Vec<(usize, Real)>>,
}

impl std::fmt::Debug for RetrievalSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RetrievalSource")
            .field("dir", &self.dir)
            .field("training_objects", &self.training.len())
            .finish_non_exhaustive()
    }
}

fn cloud(pool: &ObjectPool, id: &str) -> Result<Vec<Point3>> {
    let asset = pool
        .asset(id)
        .map_err(|e| BaselineError::msg(format!("object {id}: {e}")))?;
    Ok(asset
        .point_cloud(SPREAD_POINTS, 0)
        .points
        .into_iter()
        .map(Point3::from)
        .collect())
}

impl RetrievalSource {
    /// Reads every shard of `dir` (an `opendexgrasp synth` folder; verified against its
    /// manifest when sealed) and keeps the grasps of the pool's training objects.
    pub fn try_new(dir: &Path, scale_to_size: bool) -> Result<RetrievalSource> {
        let pool = ObjectPool::builtin();
        odg_synth::manifest::verify(dir).map_err(|e| BaselineError::msg(e.to_string()))?;
        let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
            .map_err(|e| BaselineError::msg(format!("{}: {e}", dir.display())))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "parquet"))
            .collect();
        paths.sort();
        let mut by_object: BTreeMap<String, (String, Vec<ParsedGrasp>)> = BTreeMap::new();
        for path in &paths {
            let rows = odg_synth::shard::read_parquet(path)
                .map_err(|e| BaselineError::msg(e.to_string()))?;
            for r in rows {
                let Ok(info) = pool.info(&r.object_id) else {
                    continue;
                };
                if !info.split.is_trainable() {
                    continue;
                }
                let action = |v: &[f64]| {
                    GraspAction::try_from_slice(v, "shard grasp")
                        .map_err(|e| BaselineError::msg(format!("{}: {e}", path.display())))
                };
                let parsed = ParsedGrasp {
                    grasp: action(&r.grasp)?,
                    pregrasp: Some(action(&r.pregrasp)?),
                    squeeze: Some(action(&r.squeeze)?),
                };
                by_object
                    .entry(r.object_id.clone())
                    .or_insert_with(|| (r.category.clone(), Vec::new()))
                    .1
                    .push(parsed);
            }
        }
        if by_object.is_empty() {
            return Err(BaselineError::msg(format!(
                "{}: no grasps of training objects (expected the folder of `opendexgrasp synth`, e.g. data/opendex-scale)",
                dir.display()
            )));
        }
        use rayon::prelude::*;
        let training: Vec<TrainingObject> = by_object
            .into_par_iter()
            .map(|(id, (category, grasps))| {
                let info = pool
                    .info(&id)
                    .map_err(|e| BaselineError::msg(format!("object {id}: {e}")))?;
                Ok(TrainingObject {
                    max_diagonal_m: info.max_diagonal_m,
                    cloud: cloud(&pool, &id)?,
                    id,
                    category,
                    grasps,
                })
            })
            .collect::<Result<_>>()?;
        Ok(RetrievalSource {
            dir: dir.to_path_buf(),
            pool,
            scale_to_size,
            training,
            nearest: BTreeMap::new(),
        })
    }

    /// Training objects with grasps.
    pub fn num_training_objects(&self) -> usize {
        self.training.len()
    }

    /// The nearest training objects of `object_id` (ids and relative Chamfer distance),
    /// nearest first.
    pub fn nearest_objects(&mut self, object_id: &str) -> Result<Vec<(String, Real)>> {
        Ok(self
            .nearest_indices(object_id)?
            .iter()
            .map(|&(i, d)| (self.training[i].id.clone(), d))
            .collect())
    }

    fn nearest_indices(&mut self, object_id: &str) -> Result<Vec<(usize, Real)>> {
        if let Some(n) = self.nearest.get(object_id) {
            return Ok(n.clone());
        }
        let info = self
            .pool
            .info(object_id)
            .map_err(|e| BaselineError::msg(format!("object {object_id}: {e}")))?
            .clone();
        let same: Vec<usize> = (0..self.training.len())
            .filter(|&i| self.training[i].category == info.category)
            .collect();
        let candidates: Vec<usize> = if same.is_empty() {
            (0..self.training.len()).collect()
        } else {
            same
        };
        let target = cloud(&self.pool, object_id)?;
        use rayon::prelude::*;
        let mut scored: Vec<(usize, Real)> = candidates
            .par_iter()
            .map(|&i| {
                let t = &self.training[i];
                let d =
                    chamfer_m(&target, &t.cloud) / (0.5 * (info.max_diagonal_m + t.max_diagonal_m));
                (i, d)
            })
            .collect();
        scored.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        scored.truncate(NEAREST_OBJECTS);
        self.nearest.insert(object_id.to_string(), scored.clone());
        Ok(scored)
    }
}

impl GraspSource for RetrievalSource {
    fn name(&self) -> String {
        format!(
            "retrieval{} {}",
            if self.scale_to_size {
                " (size-scaled)"
            } else {
                ""
            },
            self.dir.display()
        )
    }

    fn generate(
        &mut self,
        sample: &Sample,
        n: usize,
        seed: u64,
    ) -> std::result::Result<Vec<ParsedGrasp>, String> {
        let nearest = self
            .nearest_indices(&sample.object_id)
            .map_err(|e| e.to_string())?;
        let target_diagonal = self
            .pool
            .info(&sample.object_id)
            .map_err(|e| e.to_string())?
            .max_diagonal_m;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut queues: Vec<(usize, Vec<usize>)> = nearest
            .iter()
            .map(|&(i, _)| {
                let mut order: Vec<usize> = (0..self.training[i].grasps.len()).collect();
                order.shuffle(&mut rng);
                (i, order)
            })
            .collect();
        let total: usize = queues.iter().map(|q| q.1.len()).sum();
        if total == 0 {
            return Err(format!("no training grasps near {}", sample.object_id));
        }
        let mut out = Vec::with_capacity(n);
        // Round-robin over the nearest objects; an object's grasps repeat once all are used.
        let mut round = 0usize;
        while out.len() < n {
            for (i, order) in queues.iter_mut() {
                if out.len() >= n || order.is_empty() {
                    continue;
                }
                let t = &self.training[*i];
                let g = t.grasps[order[round % order.len()]];
                let scale = if self.scale_to_size {
                    target_diagonal / t.max_diagonal_m
                } else {
                    1.0
                };
                out.push(scale_grasp(&g, scale));
            }
            round += 1;
        }
        Ok(out)
    }
}

fn scale_grasp(g: &ParsedGrasp, scale: Real) -> ParsedGrasp {
    if scale == 1.0 {
        return *g;
    }
    let s = |a: &GraspAction| {
        let mut a = *a;
        for t in a.translation_m.iter_mut() {
            *t *= scale;
        }
        a
    };
    ParsedGrasp {
        grasp: s(&g.grasp),
        pregrasp: g.pregrasp.as_ref().map(s),
        squeeze: g.squeeze.as_ref().map(s),
    }
}
