//! Point sets on the hand, all generated from the link meshes of any MJCF hand:
//! - [`surface`]: dense, area-weighted, seeded surface points per link (with normals);
//! - [`contact`]: contact candidates on the palmar side of the palm and phalanges, the
//!   palmar direction derived from the joint axes and their flexion sense;
//! - [`spheres`]: collision spheres per link for self-penetration, fitted to each link's
//!   surface by principal axes.
//!
//! Points are stored in their link's frame; [`HandPoints::posed`] maps them into the object
//! frame for a [`HandPose`].

pub mod contact;
pub mod spheres;
pub mod surface;

pub use contact::ContactCandidatesConfig;
pub use spheres::{CollisionSphere, CollisionSpheres};
pub use surface::SurfacePointsConfig;

use crate::kinematics::HandPose;
use crate::model::HandModel;
use odg_core::Mesh;
use odg_core::math::{Point3, Vec3};

/// Points fixed on links, each with an outward unit normal, stored link by link.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HandPoints {
    /// Link index of each point.
    pub link: Vec<usize>,
    /// Position in its link's frame, metres.
    pub point_in_link: Vec<Point3>,
    /// Outward unit surface normal in its link's frame.
    pub normal_in_link: Vec<Vec3>,
}

impl HandPoints {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.link.len()
    }

    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.link.is_empty()
    }

    /// Number of points on link `link`.
    pub fn count_on(&self, link: usize) -> usize {
        self.link.iter().filter(|&&l| l == link).count()
    }

    fn push(&mut self, link: usize, p: Point3, n: Vec3) {
        self.link.push(link);
        self.point_in_link.push(p);
        self.normal_in_link.push(n);
    }

    /// Positions in the object frame for `pose`.
    pub fn posed(&self, pose: &HandPose) -> Vec<Point3> {
        self.link
            .iter()
            .zip(&self.point_in_link)
            .map(|(&l, p)| pose.object_from_link[l] * p)
            .collect()
    }

    /// Normals in the object frame for `pose`.
    pub fn posed_normals(&self, pose: &HandPose) -> Vec<Vec3> {
        self.link
            .iter()
            .zip(&self.normal_in_link)
            .map(|(&l, n)| pose.object_from_link[l].rotation * n)
            .collect()
    }
}

impl HandModel {
    /// Each link's surface mesh placed in the object frame, for links that have one.
    pub fn posed_link_meshes(&self, pose: &HandPose) -> Vec<(usize, Mesh)> {
        self.links
            .iter()
            .enumerate()
            .filter(|(_, l)| !l.surface_mesh.faces.is_empty())
            .map(|(i, l)| {
                let t = pose.object_from_link[i];
                (i, l.surface_mesh.map_vertices(|p| t * p))
            })
            .collect()
    }

    /// All link surfaces merged into one mesh in the object frame (not a closed solid:
    /// links overlap at their joints).
    pub fn posed_hand_mesh(&self, pose: &HandPose) -> Mesh {
        let meshes = self.posed_link_meshes(pose);
        crate::model::merge(meshes.iter().map(|(_, m)| m))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use odg_core::math::Iso3;

    fn shadow() -> HandModel {
        HandModel::try_shadow_default().expect("run bash scripts/setup")
    }

    fn menagerie() -> Option<HandModel> {
        let p =
            odg_core::paths::shared_dir()?.join("peer/dexgraspbench-example/hand/right_hand.xml");
        if !p.is_file() {
            println!("skipped the Menagerie half: {} is absent", p.display());
            return None;
        }
        Some(HandModel::try_load_menagerie_shadow(&p).expect("load the Menagerie hand"))
    }

    #[test]
    fn surface_points_are_seeded_dense_and_on_the_link_meshes() {
        let hand = shadow();
        let cfg = SurfacePointsConfig::default();
        let a = hand.surface_points(&cfg);
        assert_eq!(a, hand.surface_points(&cfg), "same seed, same points");
        assert_ne!(
            a,
            hand.surface_points(&SurfacePointsConfig {
                seed: 1,
                ..cfg.clone()
            })
        );
        let total_area_cm2: f64 = hand
            .links()
            .iter()
            .map(|l| l.surface_mesh.area() * 1e4)
            .sum();
        assert!(
            a.len() as f64 >= total_area_cm2 * cfg.points_per_cm2 * 0.99,
            "{} points for {total_area_cm2} cm²",
            a.len()
        );
        for i in 0..a.len() {
            let (lo, hi) = hand.links()[a.link[i]].surface_mesh.aabb().unwrap();
            let p = a.point_in_link[i];
            assert!(
                (0..3).all(|k| p[k] >= lo[k] - 1e-12 && p[k] <= hi[k] + 1e-12),
                "point {p} outside its link's bounds"
            );
            assert!((a.normal_in_link[i].norm() - 1.0).abs() < 1e-9);
        }
        let double = hand.surface_points(&SurfacePointsConfig {
            points_per_cm2: 10.0,
            ..cfg
        });
        assert!(double.len() > a.len() * 19 / 10);
    }

    fn assert_palmar(hand: &HandModel, link: &str, expected: Vec3) {
        let l = hand
            .link_index(link)
            .unwrap_or_else(|| panic!("no link {link}"));
        let d = hand.palmar_directions(ContactCandidatesConfig::default().min_flexion_rad)[l]
            .expect("a palmar direction");
        assert!(
            d.dot(&expected) > 0.95,
            "{link}: palmar direction {d} vs expected {expected}"
        );
    }

    #[test]
    fn palmar_directions_follow_flexion_on_two_different_mjcf_hands() {
        // Shadow Hand palm faces −y of the palm frame; fingers flex towards −y; the thumb's
        // middle and distal phalanges flex about y, towards −x of their frames.
        let hand = shadow();
        assert_palmar(&hand, "robot0:palm", -Vec3::y());
        for f in ["ff", "mf", "rf", "lf"] {
            for part in ["proximal", "middle", "distal"] {
                assert_palmar(&hand, &format!("robot0:{f}{part}"), -Vec3::y());
            }
        }
        assert_palmar(&hand, "robot0:thmiddle", -Vec3::x());
        assert_palmar(&hand, "robot0:thdistal", -Vec3::x());
        if let Some(m) = menagerie() {
            assert_palmar(&m, "rh_palm", -Vec3::y());
            assert_palmar(&m, "rh_ffdistal", -Vec3::y());
            assert_palmar(&m, "rh_lfmiddle", -Vec3::y());
            // rh_thdistal is turned −90° about z relative to rh_thmiddle: −x there is −y here.
            assert_palmar(&m, "rh_thmiddle", -Vec3::x());
            assert_palmar(&m, "rh_thdistal", -Vec3::y());
        }
    }

    #[test]
    fn contact_candidates_face_palmar_and_are_spaced() {
        let hand = shadow();
        let cfg = ContactCandidatesConfig::default();
        let c = hand.contact_candidates(&cfg);
        let dirs = hand.palmar_directions(cfg.min_flexion_rad);
        let cos_max = cfg.max_angle_deg.to_radians().cos();
        for i in 0..c.len() {
            let d = dirs[c.link[i]].unwrap();
            assert!(
                c.normal_in_link[i].dot(&d) >= cos_max - 1e-12,
                "candidate {i} faces away from the palmar side"
            );
        }
        for f in ["ff", "mf", "rf", "lf", "th"] {
            for part in ["proximal", "middle", "distal"] {
                let l = hand.link_index(&format!("robot0:{f}{part}")).unwrap();
                assert!(
                    c.count_on(l) >= 3,
                    "{f}{part} has {} candidates",
                    c.count_on(l)
                );
            }
        }
        assert!(c.count_on(0) >= 10, "palm has {} candidates", c.count_on(0));
        // Farthest-point sampling keeps candidates of one link apart (all but the last pick).
        let l = hand.link_index("robot0:ffproximal").unwrap();
        let pts: Vec<Point3> = (0..c.len())
            .filter(|&i| c.link[i] == l)
            .map(|i| c.point_in_link[i])
            .collect();
        for a in 0..pts.len() {
            for b in a + 1..pts.len() {
                assert!((pts[a] - pts[b]).norm() > 0.5 * cfg.spacing_m);
            }
        }
        assert_eq!(c, hand.contact_candidates(&cfg), "deterministic");
    }

    #[test]
    fn collision_spheres_are_clear_at_rest_and_catch_crossed_fingers() {
        let hand = shadow();
        let s = hand.collision_spheres();
        for l in 1..hand.links().len() {
            if hand.links()[l].surface_mesh.area() > 1e-4 {
                assert!(
                    s.spheres.iter().any(|x| x.link == l),
                    "link {} has no sphere",
                    hand.links()[l].name
                );
            }
        }
        assert_eq!(
            s.self_penetration_m(&hand.reference_pose()),
            0.0,
            "the rest pose has no self-penetration"
        );
        // Index and middle finger abducted towards each other (one of the two signs crosses them).
        let mut worst = 0.0f64;
        for (ff, mf) in [(-0.349, 0.349), (0.349, -0.349)] {
            let mut q = vec![0.0; hand.num_joints()];
            q[0] = ff;
            q[4] = mf;
            let pose = hand.forward_with_root(&Iso3::identity(), &q).unwrap();
            worst = worst.max(s.self_penetration_m(&pose));
        }
        assert!(worst > 1e-3, "crossed fingers give {worst} m of overlap");
        // Each sphere's centre lies inside its link's bounding box.
        for sp in &s.spheres {
            let (lo, hi) = hand.links()[sp.link].surface_mesh.aabb().unwrap();
            assert!(
                (0..3).all(|k| sp.center_in_link[k] >= lo[k] - 1e-9
                    && sp.center_in_link[k] <= hi[k] + 1e-9)
            );
        }
    }

    #[test]
    fn posed_meshes_move_with_the_links() {
        let hand = shadow();
        let root = Iso3::new(Vec3::new(0.1, 0.2, 0.3), Vec3::new(0.0, 0.0, 1.0));
        let pose = hand.forward_with_root(&root, &hand.mid_joints()).unwrap();
        let meshes = hand.posed_link_meshes(&pose);
        assert_eq!(meshes.len(), hand.links().len());
        for (l, m) in &meshes {
            let local = &hand.links()[*l].surface_mesh;
            let v0 = pose.object_from_link[*l] * local.vertex(0);
            assert!((m.vertex(0) - v0).norm() < 1e-12);
            assert!((m.area() - local.area()).abs() < 1e-9 * local.area().max(1.0));
        }
    }
}
