//! Throughput of forward kinematics and point Jacobians (`opendexgrasp hand bench`).

use crate::error::HandError;
use crate::model::HandModel;
use crate::points::ContactCandidatesConfig;
use odg_core::math::Point3;
use odg_core::{GraspAction, NUM_FINGER_JOINTS, Rot6d};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::time::Instant;

/// Measured kinematics throughput, one thread.
#[derive(Clone, Debug, serde::Serialize)]
pub struct KinematicsBench {
    /// The MJCF file of the hand.
    pub mjcf: String,
    /// Random in-limit poses timed.
    pub poses: usize,
    /// Links posed per forward pass.
    pub links: usize,
    /// Point Jacobians per pose in the combined figure (the hand's contact candidates).
    pub jacobian_points_per_pose: usize,
    /// Forward kinematics of every link, reusing one pose buffer (`forward_into`).
    pub fk_poses_per_s: f64,
    /// `forward` plus a 3 × 31 Jacobian of every contact candidate.
    pub fk_and_jacobians_poses_per_s: f64,
    /// One `point_jacobian` call.
    pub ns_per_point_jacobian: f64,
    /// "release" or "debug": only release figures go into docs/BENCHMARKS.md.
    pub build: &'static str,
}

/// Times forward kinematics and point Jacobians over `poses` random actions (seeded: joints
/// uniform within limits, raw 6D rotations, translations within ±0.2 m).
pub fn run_kinematics_bench(
    hand: &HandModel,
    poses: usize,
    seed: u64,
) -> Result<KinematicsBench, HandError> {
    if hand.num_joints() != NUM_FINGER_JOINTS {
        return Err(HandError::JointCountMismatch {
            hand: hand.num_joints(),
            given: NUM_FINGER_JOINTS,
        });
    }
    let poses = poses.max(1);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let actions: Vec<GraspAction> = (0..poses)
        .map(|_| {
            let mut joints = [0.0; NUM_FINGER_JOINTS];
            for (j, &(lo, hi)) in hand.joint_limits_rad().iter().enumerate() {
                joints[j] = rng.random_range(lo..=hi);
            }
            let r: [f64; 6] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
            GraspAction {
                translation_m: std::array::from_fn(|_| rng.random_range(-0.2..0.2)),
                rot6d: Rot6d([r[0] + 1.5, r[1], r[2], r[3], r[4] + 1.5, r[5]]),
                joints_rad: joints,
            }
        })
        .collect();
    let contacts = hand.contact_candidates(&ContactCandidatesConfig::default());

    let start = Instant::now();
    let mut pose = hand.empty_pose();
    for action in &actions {
        let root = action.try_root_pose()?;
        hand.forward_into(&root, &action.joints_rad, &mut pose)?;
        black_box(&pose);
    }
    let fk_s = start.elapsed().as_secs_f64();

    let start = Instant::now();
    for action in &actions {
        let pose = hand.forward(action)?;
        for (l, p) in contacts.link.iter().zip(&contacts.point_in_link) {
            black_box(hand.point_jacobian(&pose, *l, black_box(p)));
        }
    }
    let both_s = start.elapsed().as_secs_f64();

    let pose = hand.forward(&actions[0])?;
    let reps = (poses * contacts.len()).max(1);
    let last_link = hand.links().len() - 1;
    let start = Instant::now();
    for i in 0..reps {
        let l = contacts
            .link
            .get(i % contacts.len().max(1))
            .copied()
            .unwrap_or(last_link);
        black_box(hand.point_jacobian(&pose, l, black_box(&Point3::origin())));
    }
    let jac_s = start.elapsed().as_secs_f64();

    Ok(KinematicsBench {
        mjcf: hand.source_path().display().to_string(),
        poses,
        links: hand.links().len(),
        jacobian_points_per_pose: contacts.len(),
        fk_poses_per_s: poses as f64 / fk_s,
        fk_and_jacobians_poses_per_s: poses as f64 / both_s,
        ns_per_point_jacobian: jac_s * 1e9 / reps as f64,
        build: if cfg!(debug_assertions) {
            "debug"
        } else {
            "release"
        },
    })
}
