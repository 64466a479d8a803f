//! What synthesis needs from a hand: forward kinematics with point Jacobians, and the point
//! sets the energies act on.
//!
//! [`Kinematics`] is the small trait the energies call; the `odg-hand` adapter implements it
//! for the Shadow Hand, and tests implement it for a tiny serial hand. [`HandGeometry`] holds
//! the hand's point sets, each expressed in the frame of its link.

use crate::error::SynthError;
use nalgebra::SMatrix;
use odg_core::math::{Iso3, Point3, Vec3};
use odg_core::{ACTION_DIM, GraspAction, NUM_FINGER_JOINTS};

/// ∂x/∂a for one point: rows are the object-frame coordinates (metres), columns the 31 action
/// numbers `[t 3, r6d 6, q 22]`.
pub type PointJacobian = SMatrix<f64, 3, ACTION_DIM>;

/// Forward kinematics of a hand whose root pose and joints are a [`GraspAction`].
pub trait Kinematics: Sync {
    /// Whatever the forward pass caches (link poses, joint axes).
    type Pose: Send;
    /// Number of links; link indices are `0..num_links()`.
    fn num_links(&self) -> usize;
    /// Runs forward kinematics for `action` (object frame).
    fn forward(&self, action: &GraspAction) -> Result<Self::Pose, SynthError>;
    /// `object_from_link` of link `link` at `pose`.
    fn object_from_link(&self, pose: &Self::Pose, link: usize) -> Iso3;
    /// ∂(object_from_link · point_in_link)/∂action, analytic.
    fn point_jacobian(
        &self,
        pose: &Self::Pose,
        link: usize,
        point_in_link: &Point3,
    ) -> PointJacobian;
}

/// A point fixed on a link, with an outward unit normal (both in the link frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkPoint {
    pub link: usize,
    pub point_in_link: Point3,
    /// Outward surface normal at the point (palmar side for contact candidates).
    pub normal_in_link: Vec3,
}

/// A collision sphere fixed on a link (centre in the link frame, radius in metres).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkSphere {
    pub link: usize,
    pub center_in_link: Point3,
    pub radius_m: f64,
}

/// The palm in the hand root frame: where it is and which way it faces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PalmFrame {
    /// Centre of the palm's inner surface, root frame, metres.
    pub center_in_root: Point3,
    /// Unit normal out of the palm (towards a grasped object), root frame.
    pub normal_in_root: Vec3,
    /// Unit direction from the wrist towards the fingertips, root frame (orthogonal to the normal).
    pub finger_direction_in_root: Vec3,
}

/// The hand's point sets and limits, as the energies use them.
#[derive(Clone, Debug)]
pub struct HandGeometry {
    /// Link names, indexed like the kinematics' links.
    pub link_names: Vec<String>,
    /// Candidate contact points on the palmar side (E_dis and E_fc pick from these).
    pub contact_candidates: Vec<LinkPoint>,
    /// Points on the hand's surface (used for the penetration-depth metric).
    pub surface_points: Vec<LinkPoint>,
    /// Collision spheres approximating the link volumes.
    pub spheres: Vec<LinkSphere>,
    /// Index pairs into `spheres` that may not overlap (different, non-adjacent links).
    pub self_collision_pairs: Vec<(usize, usize)>,
    /// `self_collision_pairs` grouped for culling (build with
    /// [`crate::energy::self_penetration::SelfCollisionIndex::new`]).
    pub self_collision_index: crate::energy::self_penetration::SelfCollisionIndex,
    /// Finger joint limits `[lower, upper]`, radians, MJCF order.
    pub joint_limits_rad: [[f64; 2]; NUM_FINGER_JOINTS],
    /// The palm, for initialisation and pregrasp back-off.
    pub palm: PalmFrame,
    /// Contact candidates grouped by fingertip (indices into `contact_candidates`, one group
    /// per leaf link that has candidates): the nearest-per-finger contact mode picks one of
    /// each group.
    pub fingertip_groups: Vec<Vec<usize>>,
}

impl HandGeometry {
    /// Checks the invariants the energies rely on.
    pub fn try_validate(&self) -> Result<(), SynthError> {
        let n = self.link_names.len();
        if self.contact_candidates.is_empty() {
            return Err(SynthError::BadHand("no contact candidates".into()));
        }
        if self.spheres.is_empty() {
            return Err(SynthError::BadHand("no collision spheres".into()));
        }
        for p in self.contact_candidates.iter().chain(&self.surface_points) {
            if p.link >= n {
                return Err(SynthError::BadHand(format!(
                    "a point names link {} of {n}",
                    p.link
                )));
            }
        }
        for s in &self.spheres {
            if s.link >= n || !(s.radius_m > 0.0) {
                return Err(SynthError::BadHand(format!(
                    "sphere on link {} radius {} m",
                    s.link, s.radius_m
                )));
            }
        }
        for &(a, b) in &self.self_collision_pairs {
            if a >= self.spheres.len() || b >= self.spheres.len() {
                return Err(SynthError::BadHand(format!(
                    "self-collision pair ({a}, {b}) out of range"
                )));
            }
        }
        if self.self_collision_index
            != crate::energy::self_penetration::SelfCollisionIndex::new(
                &self.spheres,
                &self.self_collision_pairs,
                n,
            )
        {
            return Err(SynthError::BadHand(
                "self_collision_index was not built from these spheres and pairs".into(),
            ));
        }
        if self
            .fingertip_groups
            .iter()
            .flatten()
            .any(|&i| i >= self.contact_candidates.len())
        {
            return Err(SynthError::BadHand(
                "a fingertip group indexes past the contact candidates".into(),
            ));
        }
        for (j, [lo, hi]) in self.joint_limits_rad.iter().enumerate() {
            if !(lo <= hi) {
                return Err(SynthError::BadHand(format!(
                    "joint {j} limits [{lo}, {hi}] are not ordered"
                )));
            }
        }
        Ok(())
    }

    /// Groups candidate indices by leaf link (a link that is no link's parent).
    pub fn leaf_link_groups(
        candidates: &[LinkPoint],
        parent_of_link: &[Option<usize>],
    ) -> Vec<Vec<usize>> {
        let is_parent: Vec<bool> = (0..parent_of_link.len())
            .map(|l| parent_of_link.iter().any(|p| *p == Some(l)))
            .collect();
        (0..parent_of_link.len())
            .filter(|&l| !is_parent[l])
            .map(|l| {
                (0..candidates.len())
                    .filter(|&i| candidates[i].link == l)
                    .collect::<Vec<_>>()
            })
            .filter(|g| !g.is_empty())
            .collect()
    }

    /// Sphere pairs on different links that are not parent and child, given each link's parent.
    pub fn non_adjacent_sphere_pairs(
        spheres: &[LinkSphere],
        parent_of_link: &[Option<usize>],
    ) -> Vec<(usize, usize)> {
        let adjacent = |a: usize, b: usize| {
            a == b
                || parent_of_link.get(a) == Some(&Some(b))
                || parent_of_link.get(b) == Some(&Some(a))
        };
        let mut pairs = Vec::new();
        for i in 0..spheres.len() {
            for j in i + 1..spheres.len() {
                if !adjacent(spheres[i].link, spheres[j].link) {
                    pairs.push((i, j));
                }
            }
        }
        pairs
    }
}

/// Accumulates `Σ gᵢᵀ J(pᵢ)` over points on each link with 4 Jacobian evaluations per link.
///
/// Why: a link point's position is affine in its link-frame coordinates, so its Jacobian is
/// `J(p) = J(0) + Σ_k p_k (J(e_k) − J(0))`; summing the gradients per link first makes the cost
/// of a gradient independent of how many points touch the link.
#[derive(Clone, Debug)]
pub struct LinkGradient {
    /// Per link: `Σ gᵢ` (object frame).
    sum_g: Vec<Vec3>,
    /// Per link and link-frame axis k: `Σ p_{i,k} gᵢ`.
    sum_pg: Vec<[Vec3; 3]>,
    touched: Vec<bool>,
}

impl LinkGradient {
    /// An empty accumulator for `num_links` links.
    pub fn new(num_links: usize) -> Self {
        LinkGradient {
            sum_g: vec![Vec3::zeros(); num_links],
            sum_pg: vec![[Vec3::zeros(); 3]; num_links],
            touched: vec![false; num_links],
        }
    }

    /// Adds `∂E/∂x = g` (object frame) for the point `point_in_link` on `link`.
    pub fn add(&mut self, link: usize, point_in_link: &Point3, g: &Vec3) {
        self.sum_g[link] += g;
        for k in 0..3 {
            self.sum_pg[link][k] += g * point_in_link[k];
        }
        self.touched[link] = true;
    }

    /// `∂E/∂action`, adding into `grad`.
    pub fn add_to_action_gradient<K: Kinematics>(
        &self,
        kin: &K,
        pose: &K::Pose,
        grad: &mut [f64; ACTION_DIM],
    ) {
        for link in 0..self.sum_g.len() {
            if !self.touched[link] {
                continue;
            }
            let j0 = kin.point_jacobian(pose, link, &Point3::origin());
            let mut acc = j0.transpose() * self.sum_g[link];
            for k in 0..3 {
                let mut e = Point3::origin();
                e[k] = 1.0;
                let jk = kin.point_jacobian(pose, link, &e) - j0;
                acc += jk.transpose() * self.sum_pg[link][k];
            }
            for (g, a) in grad.iter_mut().zip(acc.iter()) {
                *g += a;
            }
        }
    }
}
