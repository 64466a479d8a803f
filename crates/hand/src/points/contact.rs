//! Contact candidates on the palmar side of the palm and the phalanges, for any MJCF hand.
//!
//! No hand-authored lists: the palmar direction of each link comes from the hand's flexion
//! joints. A hinge is a *flexion joint* when it can bend far to one side
//! (`max(|lower|, |upper|) ≥ min_flexion_rad`; abduction joints are small and symmetric);
//! its flexion sense is towards its larger limit. Flexing joint `j` moves the part of the
//! hand beyond it along `m_j = s_j · ω_j × (c_j − anchor_j)`, where `c_j` is the centroid of
//! the surfaces the joint carries; that motion points to the palmar side. A link takes `m`
//! from its own first flexion joint, else from the nearest flexion joint below it (its
//! distal neighbours), else from the nearest above it; the root (palm) takes the mean of all
//! `m_j`; a link with no flexion joint in its chain uses the palm's. Candidates are dense
//! surface points whose outward normal lies within `max_angle_deg` of that direction,
//! thinned by farthest-point sampling to about `spacing_m` apart. Everything is evaluated
//! with every joint at its reference value (the MJCF's written pose).

use super::HandPoints;
use super::surface::sample_mesh_surface;
use crate::kinematics::HandPose;
use crate::mjcf::JointKind;
use crate::model::HandModel;
use odg_core::math::{Iso3, Point3, Vec3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Settings of contact-candidate generation.
#[derive(Clone, Debug, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactCandidatesConfig {
    /// Target spacing between candidates on a link, metres. Default 0.008.
    pub spacing_m: f64,
    /// Largest angle between a candidate's normal and its link's palmar direction, degrees.
    /// Default 50.
    pub max_angle_deg: f64,
    /// A hinge is a flexion joint when `max(|lower|, |upper|)` reaches this, radians.
    /// Default 1.0 (57°).
    pub min_flexion_rad: f64,
    /// Density of the surface samples candidates are chosen from, per cm². Default 40.
    pub pool_points_per_cm2: f64,
    /// At most this many candidates per link. Default 48.
    pub max_per_link: usize,
    /// Seed of the surface samples. Default 0.
    pub seed: u64,
}

impl Default for ContactCandidatesConfig {
    fn default() -> Self {
        ContactCandidatesConfig {
            spacing_m: 0.008,
            max_angle_deg: 50.0,
            min_flexion_rad: 1.0,
            pool_points_per_cm2: 40.0,
            max_per_link: 48,
            seed: 0,
        }
    }
}

impl HandModel {
    /// The pose with every joint at its reference value and the root at the identity.
    pub fn reference_pose(&self) -> HandPose {
        let q: Vec<f64> = self.joints.iter().map(|j| j.reference).collect();
        self.forward_with_root(&Iso3::identity(), &q)
            .expect("reference joint values are finite and of the right count")
    }

    /// The palmar direction of every link (unit, link frame); `None` for a link where it is
    /// undefined (no flexion joint anywhere in the hand).
    pub fn palmar_directions(&self, min_flexion_rad: f64) -> Vec<Option<Vec3>> {
        let pose = self.reference_pose();
        let n = self.links.len();
        let mut children = vec![Vec::new(); n];
        for (l, link) in self.links.iter().enumerate() {
            if let Some(p) = link.parent {
                children[p].push(l);
            }
        }
        // Area and area-weighted centroid (root frame) of each link's surface.
        let mut area = vec![0.0; n];
        let mut moment = vec![Vec3::zeros(); n];
        for (l, link) in self.links.iter().enumerate() {
            let m = &link.surface_mesh;
            for f in 0..m.faces.len() {
                let [a, b, c] = m.triangle(f);
                let w = 0.5 * (b - a).cross(&(c - a)).norm();
                area[l] += w;
                moment[l] += pose.object_from_link[l]
                    * Point3::from((a.coords + b.coords + c.coords) / 3.0)
                    * w
                    - Point3::origin();
            }
        }
        // Accumulate over subtrees (children come after parents).
        let (mut sub_area, mut sub_moment) = (area.clone(), moment.clone());
        for l in (1..n).rev() {
            if let Some(p) = self.links[l].parent {
                sub_area[p] += sub_area[l];
                let m = sub_moment[l];
                sub_moment[p] += m;
            }
        }
        // Flexion motion of each flexion joint, root frame.
        let mut motion: Vec<Option<Vec3>> = vec![None; self.joints.len()];
        for (j, joint) in self.joints.iter().enumerate() {
            let (lo, hi) = joint.range;
            if joint.kind != JointKind::Hinge
                || lo.abs().max(hi.abs()) < min_flexion_rad
                || sub_area[joint.link] <= 0.0
            {
                continue;
            }
            let sense = if hi.abs() >= lo.abs() { 1.0 } else { -1.0 };
            let centroid = Point3::from(sub_moment[joint.link] / sub_area[joint.link]);
            let m = pose.joint_axis_in_object[j]
                .cross(&(centroid - pose.joint_anchor_in_object[j]))
                * sense;
            if m.norm() > 1e-9 {
                motion[j] = Some(m.normalize());
            }
        }
        let own = |l: usize| self.links[l].joints.iter().find_map(|&j| motion[j]);
        let root_dir = {
            let s: Vec3 = motion.iter().flatten().sum();
            (s.norm() > 1e-9).then(|| s.normalize())
        };
        let mut out = Vec::with_capacity(n);
        for l in 0..n {
            let dir_in_root = if l == 0 {
                root_dir
            } else {
                own(l)
                    .or_else(|| {
                        // Nearest distal flexion joint, breadth first.
                        let mut queue: std::collections::VecDeque<usize> =
                            children[l].iter().copied().collect();
                        while let Some(c) = queue.pop_front() {
                            if let Some(m) = own(c) {
                                return Some(m);
                            }
                            queue.extend(children[c].iter().copied());
                        }
                        None
                    })
                    .or_else(|| {
                        let mut a = self.links[l].parent;
                        while let Some(p) = a {
                            if p == 0 {
                                break;
                            }
                            if let Some(m) = own(p) {
                                return Some(m);
                            }
                            a = self.links[p].parent;
                        }
                        None
                    })
                    .or(root_dir)
            };
            out.push(dir_in_root.map(|d| pose.object_from_link[l].rotation.inverse() * d));
        }
        out
    }

    /// Contact candidates with outward normals on the palmar side of every link (see the
    /// module docs for the rule). Deterministic for a given config.
    pub fn contact_candidates(&self, config: &ContactCandidatesConfig) -> HandPoints {
        let dirs = self.palmar_directions(config.min_flexion_rad);
        let cos_max = config.max_angle_deg.to_radians().cos();
        let mut out = HandPoints::default();
        for (l, link) in self.links.iter().enumerate() {
            let Some(dir) = dirs[l] else { continue };
            let area_cm2 = link.surface_mesh.area() * 1e4;
            let n = (area_cm2 * config.pool_points_per_cm2).round() as usize;
            let mut rng = ChaCha8Rng::seed_from_u64(
                config.seed ^ (l as u64).wrapping_mul(0xD1B5_4A32_D192_ED03),
            );
            let pool: Vec<(Point3, Vec3)> = sample_mesh_surface(&link.surface_mesh, n, &mut rng)
                .into_iter()
                .filter(|(_, nrm)| nrm.dot(&dir) >= cos_max)
                .collect();
            if pool.is_empty() {
                continue;
            }
            // Farthest-point sampling from the most palmar-facing point.
            let start = (0..pool.len())
                .max_by(|&a, &b| pool[a].1.dot(&dir).total_cmp(&pool[b].1.dot(&dir)))
                .unwrap_or(0);
            let mut dist = vec![f64::INFINITY; pool.len()];
            let mut next = start;
            for _ in 0..config.max_per_link {
                let (p, nrm) = pool[next];
                out.push(l, p, nrm);
                for (k, (q, _)) in pool.iter().enumerate() {
                    dist[k] = dist[k].min((q - p).norm());
                }
                let (far, d) =
                    dist.iter().enumerate().fold(
                        (0, -1.0),
                        |acc, (k, &d)| if d > acc.1 { (k, d) } else { acc },
                    );
                if d < config.spacing_m {
                    break;
                }
                next = far;
            }
        }
        out
    }
}
