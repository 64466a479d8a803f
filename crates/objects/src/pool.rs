//! The built-in procedural pool: categories × instances, their size classes, category-size
//! pairs with representatives, and splits. Metadata (sizes, classes, splits) comes from the
//! SDFs alone, without meshing, so listing the pool is fast; meshes are extracted on request.
//!
//! Determinism: everything derives from [`PoolConfig::seed`] through ChaCha8 streams keyed by
//! the category name (FNV-1a) and instance index, so adding a category does not change the
//! others.

use crate::asset::{AssetSource, ObjectAsset, fibonacci_directions};
use crate::category::{CategorySpec, Exposure, Functionality, ShapeCtx, builtin_categories};
use crate::error::ObjectsError;
use crate::mesher::{MesherConfig, extract_surface};
use crate::part::PartInfo;
use crate::sdf::{Sdf, nearest_of};
use crate::size_class::{SizeClass, SizeClassConfig, assign_size_classes};
use crate::split::{BenchmarkRole, Split, benchmark_role};
use odg_core::Mesh;
use odg_core::math::{Iso3, Point3, Real, UnitQuat, Vec3};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Settings of the built-in pool.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PoolConfig {
    /// Pool seed. Default 0.
    pub seed: u64,
    /// Instances per category (at least `test_instances_per_category + 1`). Default 12.
    pub instances_per_category: usize,
    /// Held-out evaluation instances per category. Default 3 (the paper's test split).
    pub test_instances_per_category: usize,
    /// The size-class rule.
    pub size_classes: SizeClassConfig,
    /// Marching cell = max diagonal / this, clamped to `[min_cell_m, max_cell_m]` and to 40% of
    /// the category's thinnest feature. Default 80.
    pub cells_per_diagonal: Real,
    /// Smallest marching cell, metres. Default 0.0015.
    pub min_cell_m: Real,
    /// Largest marching cell, metres. Default 0.003.
    pub max_cell_m: Real,
}

impl Default for PoolConfig {
    fn default() -> Self {
        PoolConfig {
            seed: 0,
            instances_per_category: 12,
            test_instances_per_category: 3,
            size_classes: SizeClassConfig::default(),
            cells_per_diagonal: 80.0,
            min_cell_m: 0.0015,
            max_cell_m: 0.003,
        }
    }
}

/// One instance's metadata (no mesh).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct InstanceInfo {
    /// `category/NNN`.
    pub id: String,
    /// Category name.
    pub category: String,
    /// Index within the category.
    pub index: usize,
    /// Seed of this instance's shape stream.
    pub instance_seed: u64,
    /// Size quantile the generator used, in (0, 1).
    pub size_u: Real,
    /// Maximum diagonal (longest distance between two points of the solid), metres.
    pub max_diagonal_m: Real,
    /// Bounding-box extents (x, y, z) in the canonical frame, metres.
    pub extents_m: [Real; 3],
    /// Size class within the category.
    pub size_class: SizeClass,
    /// Split.
    pub split: Split,
    /// Whether this is its category-size pair's representative (demonstration) instance.
    pub representative: bool,
}

/// A category-size pair and its representative instance.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CategorySizePair {
    /// Category name.
    pub category: String,
    /// Size class.
    pub size_class: SizeClass,
    /// Ids of the instances in the pair.
    pub instance_ids: Vec<String>,
    /// The representative: the instance, neither test nor reserve, whose diagonal is closest to
    /// the pair's median diagonal (ties to the lower index).
    pub representative_id: String,
}

/// One category's metadata.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CategoryInfo {
    /// Name.
    pub name: String,
    /// Functional or not.
    pub functionality: Functionality,
    /// Seen or unseen.
    pub exposure: Exposure,
    /// Parts with semantics.
    pub parts: Vec<PartInfo>,
    /// Canonical frame description.
    pub canonical_frame: String,
    /// What the benchmark does with the category (test, train only, real-robot reserve).
    pub benchmark_role: BenchmarkRole,
    /// Standard deviation of the instances' maximum diagonals, metres.
    pub diagonal_std_m: Real,
    /// Number of size classes (1, 2, 3).
    pub size_class_count: u8,
    /// Category-size pairs, smallest class first.
    pub pairs: Vec<CategorySizePair>,
    /// Instances, by index.
    pub instances: Vec<InstanceInfo>,
}

/// The built-in pool.
#[derive(Debug)]
pub struct ObjectPool {
    config: PoolConfig,
    specs: Vec<CategorySpec>,
    infos: Vec<CategoryInfo>,
}

/// A procedural instance's shape: the SDF in the canonical frame and its meshing settings.
#[derive(Clone, Debug)]
pub struct ProceduralShape {
    /// Id.
    pub id: String,
    /// The SDF in the canonical frame (metres, negative inside; see [`crate::sdf`] for where it
    /// is exact).
    pub sdf: Sdf,
    /// Marching cell, metres.
    pub cell_m: Real,
    /// Number of parts of the category.
    pub num_parts: usize,
}

impl ProceduralShape {
    /// Signed distance at `p_in_object` (metres, negative inside).
    pub fn signed_distance(&self, p_in_object: &Point3) -> Real {
        self.sdf.distance(p_in_object)
    }

    /// Extracts the closed, outward-wound mesh and labels each face by the part whose
    /// sub-tree is nearest at the face centroid.
    pub fn mesh_with_parts(&self) -> Result<(Mesh, Vec<u16>), ObjectsError> {
        let bounds = self.sdf.bounds();
        let field = |p: &Point3| self.sdf.distance(p);
        let mesh = extract_surface(
            &field,
            bounds,
            &MesherConfig {
                cell_m: self.cell_m,
                skip_empty_blocks: true,
            },
        )
        .map_err(|source| ObjectsError::Meshing {
            id: self.id.clone(),
            source,
        })?;
        crate::validate::check_closed_manifold(&mesh).map_err(|source| {
            ObjectsError::NotClosed {
                id: self.id.clone(),
                source,
            }
        })?;
        let parts = self.sdf.parts();
        let labels = {
            use rayon::prelude::*;
            (0..mesh.faces.len())
                .into_par_iter()
                .map(|f| {
                    let [a, b, c] = mesh.triangle(f);
                    let centre = Point3::from((a.coords + b.coords + c.coords) / 3.0);
                    nearest_of(&parts, &centre)
                        .unwrap_or(0)
                        .min(self.num_parts.saturating_sub(1) as u16)
                })
                .collect()
        };
        Ok((mesh, labels))
    }
}

fn fnv1a(s: &str) -> u64 {
    odg_core::digest::fnv1a_bytes(s.as_bytes())
}

fn splitmix(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

/// A ChaCha8 stream for `(pool seed, category, purpose, index)`.
fn stream(seed: u64, category: &str, purpose: u64, index: u64) -> (u64, ChaCha8Rng) {
    let s =
        splitmix(splitmix(seed ^ fnv1a(category)) ^ splitmix(purpose.wrapping_mul(0x1000) ^ index));
    (s, ChaCha8Rng::seed_from_u64(s))
}

/// Width of `sdf` along unit `u`.
fn width(sdf: &Sdf, u: &Vec3) -> Real {
    sdf.support(u) + sdf.support(&-u)
}

/// Maximum diagonal of the solid: the maximum width over directions (equal to the largest
/// distance between two points), found over a Fibonacci lattice of 400 directions and refined
/// by a shrinking local search. Relative error far below 1e-4.
pub fn max_diagonal_of_sdf(sdf: &Sdf) -> Real {
    let mut best_u = Vec3::z();
    let mut best = Real::NEG_INFINITY;
    for u in fibonacci_directions(400) {
        let w = width(sdf, &u);
        if w > best {
            best = w;
            best_u = u;
        }
    }
    let mut step = 0.08;
    for _ in 0..14 {
        let mut improved = true;
        while improved {
            improved = false;
            for axis in [Vec3::x_axis(), Vec3::y_axis(), Vec3::z_axis()] {
                for sign in [-1.0, 1.0] {
                    let u = UnitQuat::from_axis_angle(&axis, sign * step) * best_u;
                    let w = width(sdf, &u);
                    if w > best + 1e-12 {
                        best = w;
                        best_u = u;
                        improved = true;
                    }
                }
            }
        }
        step *= 0.5;
    }
    best
}

fn parse_id(id: &str) -> Result<(&str, usize), ObjectsError> {
    let bad = || ObjectsError::BadId { id: id.to_string() };
    let (cat, idx) = id.split_once('/').ok_or_else(bad)?;
    if cat.is_empty() || idx.is_empty() || !idx.bytes().all(|b| b.is_ascii_digit()) {
        return Err(bad());
    }
    Ok((cat, idx.parse().map_err(|_| bad())?))
}

/// Formats an id (`mug/003`).
pub fn format_id(category: &str, index: usize) -> String {
    format!("{category}/{index:03}")
}

impl ObjectPool {
    /// The built-in pool with default settings (every built-in category × 12 instances, seed 0).
    pub fn builtin() -> ObjectPool {
        ObjectPool::try_builtin(PoolConfig::default()).expect("default pool settings are valid")
    }

    /// Builds the pool's metadata (no meshing): sizes, size classes, pairs, splits.
    pub fn try_builtin(config: PoolConfig) -> Result<ObjectPool, ObjectsError> {
        if config.instances_per_category <= config.test_instances_per_category {
            return Err(ObjectsError::BadConfig {
                field: "instances_per_category",
                value: config.instances_per_category.to_string(),
                expected: "more than test_instances_per_category, so training instances remain",
            });
        }
        if !(config.size_classes.class_span_m.is_finite() && config.size_classes.class_span_m > 0.0)
        {
            return Err(ObjectsError::BadConfig {
                field: "size_classes.class_span_m",
                value: config.size_classes.class_span_m.to_string(),
                expected: "a positive number of metres",
            });
        }
        if !(config.min_cell_m > 0.0
            && config.max_cell_m >= config.min_cell_m
            && config.cells_per_diagonal > 0.0)
        {
            return Err(ObjectsError::BadConfig {
                field: "min_cell_m / max_cell_m / cells_per_diagonal",
                value: format!(
                    "{} / {} / {}",
                    config.min_cell_m, config.max_cell_m, config.cells_per_diagonal
                ),
                expected: "0 < min_cell_m <= max_cell_m and cells_per_diagonal > 0",
            });
        }
        let specs = builtin_categories();
        let infos = {
            use rayon::prelude::*;
            specs
                .par_iter()
                .map(|s| category_info(s, &config))
                .collect()
        };
        Ok(ObjectPool {
            config,
            specs,
            infos,
        })
    }

    /// The settings.
    pub fn config(&self) -> &PoolConfig {
        &self.config
    }

    /// Every category, in a fixed order (the order of [`builtin_categories`]).
    pub fn categories(&self) -> &[CategoryInfo] {
        &self.infos
    }

    /// A category by name. Spaces and hyphens count as underscores and case is ignored
    /// (`"Frying pan"` is `frying_pan`); an unknown name is an error naming the closest known
    /// ones.
    pub fn category(&self, name: &str) -> Result<&CategoryInfo, ObjectsError> {
        let wanted = crate::category::normalise_category_name(name);
        self.infos
            .iter()
            .find(|c| c.name == wanted)
            .ok_or_else(|| ObjectsError::UnknownCategory {
                name: name.to_string(),
                context: None,
                known: crate::category::closest_names(
                    &wanted,
                    self.infos.iter().map(|c| c.name.as_str()),
                ),
            })
    }

    /// Every instance id, category by category.
    pub fn ids(&self) -> Vec<String> {
        self.infos
            .iter()
            .flat_map(|c| c.instances.iter().map(|i| i.id.clone()))
            .collect()
    }

    /// Metadata of instance `id` (`category/NNN`).
    pub fn info(&self, id: &str) -> Result<&InstanceInfo, ObjectsError> {
        let (cat, index) = parse_id(id)?;
        let c = self.category(cat)?;
        c.instances.get(index).ok_or(ObjectsError::NoSuchInstance {
            category: cat.to_string(),
            index,
            count: c.instances.len(),
        })
    }

    /// Every category-size pair.
    pub fn pairs(&self) -> Vec<&CategorySizePair> {
        self.infos.iter().flat_map(|c| c.pairs.iter()).collect()
    }

    /// The shape (SDF in the canonical frame) of instance `id`.
    pub fn shape(&self, id: &str) -> Result<ProceduralShape, ObjectsError> {
        let info = self.info(id)?;
        let spec = self
            .specs
            .iter()
            .find(|s| s.name == info.category)
            .expect("pool specs and infos list the same categories");
        let sdf = centred_sdf(spec, info.instance_seed, info.size_u);
        let cell_m = (info.max_diagonal_m / self.config.cells_per_diagonal)
            .min(0.5 * spec.min_feature_m)
            .clamp(self.config.min_cell_m, self.config.max_cell_m);
        Ok(ProceduralShape {
            id: info.id.clone(),
            sdf,
            cell_m,
            num_parts: spec.parts.len(),
        })
    }

    /// The full asset of instance `id`: meshes it (well under a second).
    pub fn asset(&self, id: &str) -> Result<ObjectAsset, ObjectsError> {
        let info = self.info(id)?;
        let cat = self.category(&info.category)?;
        let shape = self.shape(id)?;
        let (mesh, face_parts) = shape.mesh_with_parts()?;
        Ok(ObjectAsset {
            id: info.id.clone(),
            category: cat.name.clone(),
            functionality: cat.functionality,
            exposure: cat.exposure,
            parts: cat.parts.clone(),
            mesh,
            face_parts,
            canonical_frame: cat.canonical_frame.clone(),
            max_diagonal_m: info.max_diagonal_m,
            size_class: Some(info.size_class),
            split: Some(info.split),
            source: AssetSource::Procedural {
                pool_seed: self.config.seed,
                instance_seed: info.instance_seed,
                cell_m: shape.cell_m,
            },
        })
    }
}

fn raw_sdf(spec: &CategorySpec, instance_seed: u64, size_u: Real) -> Sdf {
    let mut rng = ChaCha8Rng::seed_from_u64(instance_seed);
    let mut ctx = ShapeCtx {
        rng: &mut rng,
        size_u,
    };
    (spec.build)(&mut ctx)
}

/// The generator's SDF moved so its tight bounding box is centred at the origin.
fn centred_sdf(spec: &CategorySpec, instance_seed: u64, size_u: Real) -> Sdf {
    let raw = raw_sdf(spec, instance_seed, size_u);
    let (lo, hi) = raw.support_bounds();
    let centre = (lo.coords + hi.coords) * 0.5;
    Sdf::Transformed {
        object_from_local: Iso3::translation(-centre.x, -centre.y, -centre.z),
        body: Box::new(raw),
    }
}

fn category_info(spec: &CategorySpec, config: &PoolConfig) -> CategoryInfo {
    let n = config.instances_per_category;
    // Stratified size quantiles: a seeded permutation of the n strata, jittered inside each.
    let (_, mut size_rng) = stream(config.seed, spec.name, 1, 0);
    let mut strata: Vec<usize> = (0..n).collect();
    strata.shuffle(&mut size_rng);
    let size_u: Vec<Real> = strata
        .iter()
        .map(|&s| (s as Real + size_rng.random_range(0.2..0.8)) / n as Real)
        .collect();
    let mut instances: Vec<InstanceInfo> = (0..n)
        .map(|i| {
            let (seed, _) = stream(config.seed, spec.name, 2, i as u64);
            let sdf = centred_sdf(spec, seed, size_u[i]);
            let (lo, hi) = sdf.support_bounds();
            InstanceInfo {
                id: format_id(spec.name, i),
                category: spec.name.to_string(),
                index: i,
                instance_seed: seed,
                size_u: size_u[i],
                max_diagonal_m: max_diagonal_of_sdf(&sdf),
                extents_m: [hi.x - lo.x, hi.y - lo.y, hi.z - lo.z],
                size_class: SizeClass::All,
                split: Split::Train,
                representative: false,
            }
        })
        .collect();
    let diagonals: Vec<Real> = instances.iter().map(|i| i.max_diagonal_m).collect();
    let assignment = assign_size_classes(&diagonals, &config.size_classes);
    for (inst, class) in instances.iter_mut().zip(&assignment.classes) {
        inst.size_class = *class;
    }
    // Held-out instances (test, then real-robot reserve): a seeded order, skipping any whose
    // removal would leave its size class without a kept instance (so every pair keeps a
    // representative). How many of each the category gets is its benchmark role.
    let role = benchmark_role(spec.name);
    let (test_count, reserve_count) = match role {
        BenchmarkRole::Test { real_robot } => {
            (config.test_instances_per_category, usize::from(real_robot))
        }
        BenchmarkRole::TrainOnly => (0, 0),
        BenchmarkRole::RealRobot => (0, config.test_instances_per_category),
    };
    let (_, mut split_rng) = stream(config.seed, spec.name, 3, 0);
    let mut order: Vec<usize> = (0..n).collect();
    order.shuffle(&mut split_rng);
    let mut held_out: Vec<usize> = Vec::new();
    for &i in &order {
        if held_out.len() == test_count + reserve_count {
            break;
        }
        let class = instances[i].size_class;
        let remaining = instances
            .iter()
            .filter(|o| o.size_class == class && o.index != i && !held_out.contains(&o.index))
            .count();
        if remaining >= 1 {
            held_out.push(i);
        }
    }
    let (tests, reserves) = held_out.split_at(test_count.min(held_out.len()));
    for inst in instances.iter_mut() {
        inst.split = if tests.contains(&inst.index) {
            Split::Test
        } else if reserves.contains(&inst.index) {
            Split::Reserve
        } else if spec.exposure == Exposure::Unseen || role == BenchmarkRole::RealRobot {
            Split::UnseenReserve
        } else {
            Split::Train
        };
    }
    let mut pairs = Vec::new();
    for &class in SizeClass::classes_for(assignment.count) {
        let members: Vec<usize> = instances
            .iter()
            .filter(|i| i.size_class == class)
            .map(|i| i.index)
            .collect();
        let mut ds: Vec<Real> = members.iter().map(|&i| diagonals[i]).collect();
        ds.sort_by(|a, b| a.total_cmp(b));
        let median = if ds.len() % 2 == 1 {
            ds[ds.len() / 2]
        } else {
            0.5 * (ds[ds.len() / 2 - 1] + ds[ds.len() / 2])
        };
        let rep = members
            .iter()
            .copied()
            .filter(|&i| !matches!(instances[i].split, Split::Test | Split::Reserve))
            .min_by(|&a, &b| {
                (diagonals[a] - median)
                    .abs()
                    .total_cmp(&(diagonals[b] - median).abs())
                    .then(a.cmp(&b))
            })
            .expect("the split keeps a non-held-out instance in every size class");
        instances[rep].representative = true;
        pairs.push(CategorySizePair {
            category: spec.name.to_string(),
            size_class: class,
            instance_ids: members.iter().map(|&i| instances[i].id.clone()).collect(),
            representative_id: instances[rep].id.clone(),
        });
    }
    CategoryInfo {
        name: spec.name.to_string(),
        functionality: spec.functionality,
        exposure: spec.exposure,
        parts: spec.parts.iter().map(PartInfo::from).collect(),
        canonical_frame: spec.canonical_frame.to_string(),
        benchmark_role: role,
        diagonal_std_m: assignment.diagonal_std_m,
        size_class_count: assignment.count,
        pairs,
        instances,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_parse_and_format() {
        assert_eq!(format_id("mug", 3), "mug/003");
        assert_eq!(parse_id("mug/003").unwrap(), ("mug", 3));
        assert!(
            parse_id("mug/").is_err() && parse_id("/3").is_err() && parse_id("mug/-1").is_err()
        );
    }

    #[test]
    fn diagonal_of_a_capsule_is_its_length_plus_diameter() {
        let s = Sdf::prim(crate::sdf::Primitive::Capsule {
            a: Point3::new(-0.1, 0.0, 0.0),
            b: Point3::new(0.1, 0.05, 0.0),
            radius_m: 0.01,
        });
        let exact = (0.2f64 * 0.2 + 0.05 * 0.05).sqrt() + 0.02;
        assert!(
            (max_diagonal_of_sdf(&s) - exact).abs() < 1e-6,
            "{} vs {exact}",
            max_diagonal_of_sdf(&s)
        );
    }
}
