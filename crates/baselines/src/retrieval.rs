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
use odg_core::math::{Iso3, Point3, Real};
use odg_eval::run::GraspSource;
use odg_eval::samples::Sample;
use odg_infer::instruction::{InstructedParts, contact_tier};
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
    /// Bounding-box extents in the canonical frame, largest first (m).
    extents_m: [Real; 3],
    /// The 512-point cloud, meshed on first use (about a second per object).
    cloud: std::sync::OnceLock<Vec<Point3>>,
    grasps: Vec<ParsedGrasp>,
    /// Per grasp: contact share per part of the training object (summed over links).
    contacts: Vec<Vec<(String, f64)>>,
}

/// Which of a training object's grasps come first: from the training object's category, the
/// instruction's parts on it (`None`: no preference). Grasps whose synthesised contacts are
/// on the target and off the avoid parts ([`odg_infer::instruction::contact_tier`]) come
/// first, then the rest, each tier in the seed's order.
pub type PartPreference<'a> = &'a dyn Fn(&str) -> Option<InstructedParts>;

/// Contact share per part, summed over the links of one shard row.
fn contacts_by_part(parts: &[String], shares: &[f64]) -> Vec<(String, f64)> {
    let mut by: BTreeMap<&str, f64> = BTreeMap::new();
    for (p, s) in parts.iter().zip(shares) {
        *by.entry(p.as_str()).or_default() += s;
    }
    by.into_iter().map(|(p, s)| (p.to_string(), s)).collect()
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
        type Grasps = (String, Vec<ParsedGrasp>, Vec<Vec<(String, f64)>>);
        let mut by_object: BTreeMap<String, Grasps> = BTreeMap::new();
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
                let entry = by_object
                    .entry(r.object_id.clone())
                    .or_insert_with(|| (r.category.clone(), Vec::new(), Vec::new()));
                entry.1.push(parsed);
                entry
                    .2
                    .push(contacts_by_part(&r.contact_parts, &r.contact_shares));
            }
        }
        if by_object.is_empty() {
            return Err(BaselineError::msg(format!(
                "{}: no grasps of training objects (expected the folder of `opendexgrasp synth`, e.g. data/opendex-scale)",
                dir.display()
            )));
        }
        let training: Vec<TrainingObject> = by_object
            .into_iter()
            .map(|(id, (category, grasps, contacts))| {
                let info = pool
                    .info(&id)
                    .map_err(|e| BaselineError::msg(format!("object {id}: {e}")))?;
                Ok(TrainingObject {
                    max_diagonal_m: info.max_diagonal_m,
                    extents_m: sorted_descending(info.extents_m),
                    cloud: std::sync::OnceLock::new(),
                    id,
                    category,
                    grasps,
                    contacts,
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

    /// Training object `i`'s cloud (meshed once).
    fn cloud_of(&self, i: usize) -> Result<&[Point3]> {
        let t = &self.training[i];
        if let Some(c) = t.cloud.get() {
            return Ok(c);
        }
        let c = cloud(&self.pool, &t.id)?;
        Ok(t.cloud.get_or_init(|| c))
    }

    /// Of `candidates`, the [`ALIGNED_CANDIDATES`] whose sorted extents are nearest to
    /// `extents_m` (sum of absolute log ratios); all of them when there are no more.
    fn nearest_by_extents(&self, candidates: &[usize], extents_m: &[Real; 3]) -> Vec<usize> {
        if candidates.len() <= ALIGNED_CANDIDATES {
            return candidates.to_vec();
        }
        let mut by: Vec<(usize, Real)> = candidates
            .iter()
            .map(|&i| {
                (
                    i,
                    log_ratio_distance(extents_m, &self.training[i].extents_m),
                )
            })
            .collect();
        by.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        by.into_iter()
            .take(ALIGNED_CANDIDATES)
            .map(|(i, _)| i)
            .collect()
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
        // Many candidates (an unseen category: every training object) are first narrowed by
        // size and proportions, so that only a few need meshing.
        let candidates = self.nearest_by_extents(&candidates, &sorted_descending(info.extents_m));
        let target = cloud(&self.pool, object_id)?;
        use rayon::prelude::*;
        let mut scored: Vec<(usize, Real)> = candidates
            .par_iter()
            .map(|&i| {
                let t = &self.training[i];
                let d = chamfer_m(&target, self.cloud_of(i)?)
                    / (0.5 * (info.max_diagonal_m + t.max_diagonal_m));
                Ok((i, d))
            })
            .collect::<Result<_>>()?;
        scored.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        scored.truncate(NEAREST_OBJECTS);
        self.nearest.insert(object_id.to_string(), scored.clone());
        Ok(scored)
    }
}

/// A grasp copied from a training object, in the frame of the object it is retrieved for.
#[derive(Clone, Debug, PartialEq)]
pub struct Retrieved {
    /// Grasp, pregrasp and squeeze.
    pub grasp: ParsedGrasp,
    /// The training object it was synthesised on.
    pub object_id: String,
    /// That object's distance to the target (Chamfer over the mean maximum diagonal).
    pub distance: Real,
}

/// How many training objects, nearest by size and proportions (sorted extents), are compared
/// by Chamfer distance (aligned first, for a cloud) before the [`NEAREST_OBJECTS`] best are kept.
pub const ALIGNED_CANDIDATES: usize = 12;

/// Points of a cloud used for alignment (every fourth of the 512: ICP's cost is quadratic).
const ALIGN_POINTS: usize = 128;

fn sorted_descending(mut v: [Real; 3]) -> [Real; 3] {
    v.sort_by(|a, b| b.total_cmp(a));
    v
}

fn log_ratio_distance(a: &[Real; 3], b: &[Real; 3]) -> Real {
    (0..3)
        .map(|k| (a[k].max(1e-4) / b[k].max(1e-4)).ln().abs())
        .sum()
}

impl RetrievalSource {
    /// Round-robin over `nearest` (training indices, distance, and the transform from the
    /// training object's frame to the target's), `n` grasps, seed-driven order within each.
    /// With `prefer`, each object's grasps are ordered by their contact tier first.
    fn round_robin(
        &self,
        nearest: &[(usize, Real, Iso3)],
        target_diagonal_m: Real,
        n: usize,
        seed: u64,
        prefer: Option<PartPreference<'_>>,
    ) -> std::result::Result<Vec<Retrieved>, String> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut queues: Vec<(usize, Real, Iso3, Vec<usize>)> = nearest
            .iter()
            .map(|&(i, d, t)| {
                let object = &self.training[i];
                let mut order: Vec<usize> = (0..object.grasps.len()).collect();
                order.shuffle(&mut rng);
                if let Some(parts) = prefer.and_then(|f| f(&object.category)) {
                    // Stable: the seed's order within each tier.
                    order.sort_by_key(|&g| {
                        contact_tier(
                            object.contacts[g].iter().map(|(p, s)| (p.as_str(), *s)),
                            &parts,
                        )
                    });
                }
                (i, d, t, order)
            })
            .collect();
        let total: usize = queues.iter().map(|q| q.3.len()).sum();
        if total == 0 {
            return Err("no training grasps near the object".into());
        }
        let mut out = Vec::with_capacity(n);
        // Round-robin over the nearest objects; an object's grasps repeat once all are used.
        let mut round = 0usize;
        while out.len() < n {
            for (i, distance, frame, order) in queues.iter_mut() {
                if out.len() >= n || order.is_empty() {
                    continue;
                }
                let t = &self.training[*i];
                let g = t.grasps[order[round % order.len()]];
                let scale = if self.scale_to_size {
                    target_diagonal_m / t.max_diagonal_m
                } else {
                    1.0
                };
                out.push(Retrieved {
                    grasp: move_grasp(&scale_grasp(&g, scale), frame)?,
                    object_id: t.id.clone(),
                    distance: *distance,
                });
            }
            round += 1;
        }
        Ok(out)
    }

    /// `n` grasps for a pool object (canonical frame: copied unchanged).
    pub fn retrieve_for_pool_object(
        &mut self,
        object_id: &str,
        n: usize,
        seed: u64,
        prefer: Option<PartPreference<'_>>,
    ) -> std::result::Result<Vec<Retrieved>, String> {
        let nearest: Vec<(usize, Real, Iso3)> = self
            .nearest_indices(object_id)
            .map_err(|e| e.to_string())?
            .into_iter()
            .map(|(i, d)| (i, d, Iso3::identity()))
            .collect();
        let diagonal = self
            .pool
            .info(object_id)
            .map_err(|e| e.to_string())?
            .max_diagonal_m;
        self.round_robin(&nearest, diagonal, n, seed, prefer)
    }

    /// `n` grasps for an object given as a cloud in any frame (a user's mesh, metres): the
    /// [`ALIGNED_CANDIDATES`] training objects nearest by extents along the cloud's principal
    /// axes (of `category` when
    /// given and it has training objects with grasps, else of every category) are aligned onto
    /// the cloud (`odg_geom::align`, rigid), the [`NEAREST_OBJECTS`] best by aligned Chamfer over
    /// the mean maximum diagonal are kept, and their grasps are moved into the cloud's frame.
    pub fn retrieve_for_cloud(
        &self,
        cloud: &[Point3],
        category: Option<&str>,
        n: usize,
        seed: u64,
        prefer: Option<PartPreference<'_>>,
    ) -> std::result::Result<Vec<Retrieved>, String> {
        if cloud.is_empty() {
            return Err("an empty cloud".into());
        }
        let in_category: Vec<usize> = category
            .map(|c| {
                (0..self.training.len())
                    .filter(|&i| self.training[i].category == c)
                    .collect()
            })
            .unwrap_or_default();
        let candidates: Vec<usize> = if in_category.is_empty() {
            (0..self.training.len()).collect()
        } else {
            in_category
        };
        let thin = |c: &[Point3]| -> Vec<Point3> {
            let step = (c.len() / ALIGN_POINTS).max(1);
            c.iter().step_by(step).copied().collect()
        };
        let target = thin(cloud);
        let target_diagonal = max_diagonal(cloud);
        let candidates =
            self.nearest_by_extents(&candidates, &odg_geom::align::principal_extents_m(cloud));
        let config = odg_geom::align::AlignConfig::default();
        let mut aligned: Vec<(usize, Real, Iso3)> = Vec::new();
        for &i in &candidates {
            let t = &self.training[i];
            let source = thin(self.cloud_of(i).map_err(|e| e.to_string())?);
            if let Some(a) = odg_geom::align::align_rigid(&source, &target, &config) {
                let d = a.chamfer_m / (0.5 * (target_diagonal + t.max_diagonal_m));
                aligned.push((i, d, a.target_from_source));
            }
        }
        aligned.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        aligned.truncate(NEAREST_OBJECTS);
        self.round_robin(&aligned, target_diagonal, n, seed, prefer)
    }
}

/// The 512-point farthest-point cloud of a mesh (seed 0), as the training objects' clouds are
/// sampled: the input of [`RetrievalSource::retrieve_for_cloud`] for a user's mesh.
pub fn mesh_cloud(mesh: &odg_core::Mesh) -> std::result::Result<Vec<Point3>, String> {
    let samples =
        odg_geom::sample::sample_surface(mesh, SPREAD_POINTS * 8, 0).map_err(|e| e.to_string())?;
    Ok(
        odg_geom::sample::farthest_point_sampling(&samples.points, SPREAD_POINTS, 0)
            .into_iter()
            .map(|i| samples.points[i].into())
            .collect(),
    )
}

/// The largest distance between two points of the cloud's bounding box (m).
fn max_diagonal(cloud: &[Point3]) -> Real {
    let mut lo = Point3::new(Real::INFINITY, Real::INFINITY, Real::INFINITY);
    let mut hi = -lo;
    for p in cloud {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    (hi - lo).norm()
}

fn move_grasp(
    g: &ParsedGrasp,
    target_from_source: &Iso3,
) -> std::result::Result<ParsedGrasp, String> {
    if *target_from_source == Iso3::identity() {
        return Ok(*g);
    }
    let m = |a: &GraspAction| odg_infer::to_frame(a, target_from_source).map_err(|e| e.to_string());
    Ok(ParsedGrasp {
        grasp: m(&g.grasp)?,
        pregrasp: g.pregrasp.as_ref().map(m).transpose()?,
        squeeze: g.squeeze.as_ref().map(m).transpose()?,
    })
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
        Ok(self
            .retrieve_for_pool_object(&sample.object_id, n, seed, None)
            .map_err(|e| format!("{}: {e}", sample.object_id))?
            .into_iter()
            .map(|r| r.grasp)
            .collect())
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

#[cfg(test)]
mod tests {
    use super::*;
    use odg_eval::run::GraspSource as _;
    use odg_synth::shard::{GraspRecord, GraspSource, ObjectSummary, write_object};

    /// Three grasps on `id`, their x translation marking the object (`mark`) and the grasp.
    fn write_grasps(dir: &Path, pool: &ObjectPool, id: &str, mark: f64) {
        write_grasps_touching(dir, pool, id, mark, &[&[], &[], &[]]);
    }

    /// As [`write_grasps`], grasp `i` touching the parts `contacts[i]` (part, share).
    fn write_grasps_touching(
        dir: &Path,
        pool: &ObjectPool,
        id: &str,
        mark: f64,
        contacts: &[&[(&str, f64)]; 3],
    ) {
        let info = pool.info(id).unwrap();
        let records: Vec<GraspRecord> = (0..3)
            .map(|i| {
                let mut a = [0.0; odg_core::ACTION_DIM];
                a[0] = mark + 0.001 * i as f64;
                a[1] = 0.1;
                a[3] = 1.0; // 6D rotation: identity
                a[7] = 1.0;
                GraspRecord {
                    object_id: id.into(),
                    category: info.category.clone(),
                    grasp_index: i,
                    seed: 0,
                    grasp: a,
                    pregrasp: a,
                    squeeze: a,
                    energy_total: 0.0,
                    energy_force_closure: 0.0,
                    energy_distance_m: 0.0,
                    energy_penetration_object_m: 0.0,
                    energy_penetration_hand_m: 0.0,
                    energy_self_penetration_m: 0.0,
                    energy_joint_limits_rad: 0.0,
                    penetration_depth_m: 0.0,
                    contact_links: contacts[i as usize]
                        .iter()
                        .map(|_| "rh_ffdistal".to_string())
                        .collect(),
                    contact_parts: contacts[i as usize]
                        .iter()
                        .map(|(p, _)| p.to_string())
                        .collect(),
                    contact_shares: contacts[i as usize].iter().map(|(_, s)| *s).collect(),
                    sim_paper_success: true,
                    sim_paper_displacement_m: 0.0,
                    sim_six_success: true,
                    sim_six_directions_passed: 6,
                    source: Some(GraspSource::Scale),
                }
            })
            .collect();
        let summary = ObjectSummary {
            object_id: id.into(),
            category: info.category.clone(),
            seed: 0,
            candidates: 3,
            passed_energy: 3,
            passed_depth: 3,
            passed_sim: 3,
            kept: 3,
            yield_fraction: 1.0,
            six_direction_success_rate: Some(1.0),
            mean_penetration_depth_m: Some(0.0),
            seconds: 0.0,
            no_grasp_reason: None,
            stage_seconds: Default::default(),
            failures: Default::default(),
        };
        write_object(dir, &records, &summary, || {}).unwrap();
    }

    fn ids_of(pool: &ObjectPool, category: &str, split: odg_objects::split::Split) -> Vec<String> {
        pool.category(category)
            .unwrap()
            .instances
            .iter()
            .filter(|i| i.split == split)
            .map(|i| i.id.clone())
            .collect()
    }

    #[test]
    fn a_part_preference_puts_the_grasps_on_the_instructed_part_first() {
        use odg_objects::split::Split;
        let pool = ObjectPool::builtin();
        let dir = tempfile::tempdir().unwrap();
        let train = ids_of(&pool, "mug", Split::Train);
        let test = ids_of(&pool, "mug", Split::Test);
        // Grasp 0 on the body, grasp 1 on the handle, grasp 2 half and half.
        write_grasps_touching(
            dir.path(),
            &pool,
            &train[0],
            0.0,
            &[
                &[("body", 0.9)],
                &[("handle", 0.6), ("handle", 0.3)],
                &[("handle", 0.5), ("body", 0.5)],
            ],
        );
        std::fs::write(dir.path().join("run.json"), "{}").unwrap();
        odg_synth::manifest::seal(dir.path()).unwrap();
        let mut source = RetrievalSource::try_new(dir.path(), false).unwrap();
        let index = |r: &Retrieved| (r.grasp.grasp.translation_m[0] * 1000.0).round() as usize;
        let handle = |category: &str| {
            (category == "mug").then(|| InstructedParts {
                category: "mug".into(),
                target: vec!["handle".into()],
                avoid: vec![],
                scores: vec![],
            })
        };
        for seed in 0..4 {
            let got = source
                .retrieve_for_pool_object(&test[0], 3, seed, Some(&handle))
                .unwrap();
            assert_eq!(index(&got[0]), 1, "seed {seed}: the handle grasp first");
            let mut rest: Vec<usize> = got[1..].iter().map(index).collect();
            rest.sort();
            assert_eq!(rest, vec![0, 2]);
        }
        // Without a preference, the seed alone orders them: some seed puts another first.
        assert!((0..8).any(|seed| {
            index(
                &source
                    .retrieve_for_pool_object(&test[0], 1, seed, None)
                    .unwrap()[0],
            ) != 1
        }));
    }

    #[test]
    fn retrieval_copies_the_nearest_training_objects_grasps_round_robin() {
        use odg_objects::split::Split;
        let pool = ObjectPool::builtin();
        let dir = tempfile::tempdir().unwrap();
        let train = ids_of(&pool, "mug", Split::Train);
        let test = ids_of(&pool, "mug", Split::Test);
        // Three training mugs with grasps, a test mug with grasps (never retrieved), and a
        // training can (another category: not a candidate for a mug).
        for (k, id) in train.iter().take(3).enumerate() {
            write_grasps(dir.path(), &pool, id, k as f64);
        }
        write_grasps(dir.path(), &pool, &test[1], 10.0);
        write_grasps(
            dir.path(),
            &pool,
            &ids_of(&pool, "can", Split::Train)[0],
            20.0,
        );
        std::fs::write(dir.path().join("run.json"), "{}").unwrap();
        odg_synth::manifest::seal(dir.path()).unwrap();

        let mut source = RetrievalSource::try_new(dir.path(), false).unwrap();
        assert_eq!(source.num_training_objects(), 4, "3 mugs and the can");
        let nearest = source.nearest_objects(&test[0]).unwrap();
        assert_eq!(nearest.len(), 3, "{nearest:?}");
        assert!(
            nearest.iter().all(|(id, _)| train[..3].contains(id)),
            "{nearest:?}"
        );
        assert!(nearest.windows(2).all(|w| w[0].1 <= w[1].1), "{nearest:?}");
        let mark = |id: &str| train.iter().position(|t| t == id).unwrap() as f64;

        let sample = Sample {
            key: format!("{}|pour water from the mug", test[0]),
            object_id: test[0].clone(),
            category: "mug".into(),
            group: odg_eval::samples::Group {
                functional: true,
                seen: true,
            },
            instruction: "pour water from the mug".into(),
            target: odg_eval::samples::Target::Any,
            avoid_parts: vec![],
        };
        let grasps = source.generate(&sample, 7, 3).unwrap();
        assert_eq!(grasps.len(), 7);
        // Round-robin: grasp k comes from the (k mod 3)-th nearest object.
        for (k, g) in grasps.iter().enumerate() {
            let from = &nearest[k % 3].0;
            assert_eq!(g.grasp.translation_m[0].floor(), mark(from), "grasp {k}");
        }
        // Deterministic for a seed; the size-scaled variant scales the translation.
        assert_eq!(source.generate(&sample, 7, 3).unwrap(), grasps);
        let mut scaled = RetrievalSource::try_new(dir.path(), true).unwrap();
        let g = scaled.generate(&sample, 1, 3).unwrap()[0];
        let ratio = pool.info(&test[0]).unwrap().max_diagonal_m
            / pool.info(&nearest[0].0).unwrap().max_diagonal_m;
        let raw = grasps[0].grasp.translation_m[1];
        assert!((g.grasp.translation_m[1] - raw * ratio).abs() < 1e-12);

        // A changed shard is refused, naming it.
        let shard = odg_synth::shard::object_paths(dir.path(), &train[0]).0;
        let mut bytes = std::fs::read(&shard).unwrap();
        bytes.push(0);
        std::fs::write(&shard, bytes).unwrap();
        let e = RetrievalSource::try_new(dir.path(), false)
            .unwrap_err()
            .to_string();
        assert!(e.contains("does not match"), "{e}");
    }

    #[test]
    fn a_training_object_in_a_random_pose_retrieves_its_own_grasps_moved_into_that_pose() {
        use odg_core::math::{UnitQuat, Vec3};
        use odg_objects::split::Split;
        let pool = ObjectPool::builtin();
        let dir = tempfile::tempdir().unwrap();
        let train = ids_of(&pool, "mug", Split::Train);
        for (k, id) in train.iter().take(3).enumerate() {
            write_grasps(dir.path(), &pool, id, k as f64 * 0.01);
        }
        std::fs::write(dir.path().join("run.json"), "{}").unwrap();
        odg_synth::manifest::seal(dir.path()).unwrap();
        let source = RetrievalSource::try_new(dir.path(), false).unwrap();
        let user_from_pool = Iso3::from_parts(
            Vec3::new(0.3, -0.1, 0.8).into(),
            UnitQuat::from_euler_angles(2.1, -0.6, 1.3),
        );
        let moved: Vec<Point3> = cloud(&pool, &train[1])
            .unwrap()
            .iter()
            .map(|p| user_from_pool * p)
            .collect();
        // No category given: every training object is a candidate.
        let got = source.retrieve_for_cloud(&moved, None, 3, 0, None).unwrap();
        assert_eq!(got.len(), 3);
        assert_eq!(got[0].object_id, train[1], "its own grasps come first");
        assert!(got[0].distance < 1e-3, "distance {}", got[0].distance);
        // The grasp's root lands where the original's does, moved by the pose.
        let own = &source
            .training
            .iter()
            .find(|t| t.id == train[1])
            .unwrap()
            .grasps;
        let root = got[0].grasp.grasp.try_root_pose().unwrap();
        let best = own
            .iter()
            .map(|g| {
                let expected = user_from_pool * g.grasp.try_root_pose().unwrap();
                (expected.translation.vector - root.translation.vector).norm()
                    + expected.rotation.angle_to(&root.rotation)
            })
            .fold(Real::INFINITY, Real::min);
        assert!(best < 2e-3, "off by {best}");
        // An empty cloud is an error, not a panic.
        assert!(source.retrieve_for_cloud(&[], None, 3, 0, None).is_err());
    }
}
