//! # odg-objects
//!
//! The OpenDexVerse object pool: a built-in, deterministic, procedural pool of part-labelled
//! household objects with the structure of Omni6DPose (category-level canonical frames), and
//! importers for real meshes (a folder with a manifest, the Omni6DPose layout, scans such as
//! YCB).
//!
//! Where to start:
//! - [`ObjectPool::builtin`] → [`ObjectPool::categories`] (metadata, fast) and
//!   [`ObjectPool::asset`] (mesh, part labels, colours, point cloud: [`ObjectAsset`]).
//! - [`ObjectPool::shape`] → the instance's signed distance function (exact SDF samples for
//!   DeepSDF training).
//! - [`import`] for real meshes; every imported mesh is made a watertight solid or rejected.
//!
//! Modules: [`sdf`] (primitives and composition), [`mesher`] (marching tetrahedra),
//! [`category`] (the categories and their generators), [`size_class`] (the paper's size rule),
//! [`split`], [`pool`], [`asset`], [`validate`] (topology checks), [`import`].

pub mod asset;
pub mod category;
pub mod error;
pub mod export;
pub mod import;
pub mod mesher;
pub mod part;
pub mod pool;
pub mod sdf;
pub mod size_class;
pub mod split;
pub mod validate;
pub mod variation;

pub use asset::{ObjectAsset, POINT_CLOUD_SIZE, PointCloud};
pub use category::{CategorySpec, Exposure, Functionality, builtin_categories, find_category};
pub use error::ObjectsError;
pub use part::{PartInfo, PartRole};
pub use pool::{
    CategoryInfo, CategorySizePair, InstanceInfo, ObjectPool, PoolConfig, ProceduralShape,
};
pub use size_class::{SizeClass, SizeClassConfig};
pub use split::{BenchmarkRole, Split, benchmark_role};
