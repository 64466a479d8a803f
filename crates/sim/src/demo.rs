//! The built-in test object (a closed triangulated cylinder) and a grasp designed on it by
//! closing the hand in simulation.

use crate::error::SimError;
use crate::simulator::Simulator;
use odg_core::grasp_file::ParsedGrasp;
use odg_core::math::{Iso3, Mat3, Vec3, iso_from_parts};
use odg_core::{GraspAction, Mesh, NUM_FINGER_JOINTS};

/// Radius of the built-in test cylinder, metres (about a soda can's).
pub const DEMO_CYLINDER_RADIUS_M: f64 = 0.03;
/// Height of the built-in test cylinder, metres.
pub const DEMO_CYLINDER_HEIGHT_M: f64 = 0.12;
/// Facets around the built-in test cylinder.
pub const DEMO_CYLINDER_SEGMENTS: u32 = 48;
/// Squeeze beyond the contact angle on every joint that contact stopped, radians.
pub const DEMO_SQUEEZE_RAD: f64 = 0.15;

/// The built-in test cylinder: radius 3 cm, height 12 cm, axis z, centred at the origin.
pub fn demo_cylinder() -> Mesh {
    cylinder_mesh(
        DEMO_CYLINDER_RADIUS_M,
        DEMO_CYLINDER_HEIGHT_M,
        DEMO_CYLINDER_SEGMENTS,
    )
}

/// The hand root pose of the cylinder power grasp (`object_from_hand_root`): the palm's x axis
/// along the cylinder axis (object z), the palm's front (−y, where the fingers curl) facing
/// the axis, the axis 5 mm in front of the palm surface and 7 cm up the palm (level with the
/// finger bases).
pub fn demo_cylinder_root_pose() -> Iso3 {
    let object_from_root_rotation = Mat3::from_columns(&[
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
    ]);
    // The palm collision box's front face is at y = −0.0111 in the palm frame.
    let axis_in_root = Vec3::new(0.01, -(0.0111 + DEMO_CYLINDER_RADIUS_M + 0.005), 0.07);
    iso_from_parts(
        -(object_from_root_rotation * axis_in_root),
        object_from_root_rotation,
    )
}

/// The closing targets of the power grasp: every finger flexion joint (J2, J1, J0; LF J2–J0)
/// at its upper limit, abduction and LFJ4 at 0, and the thumb rotated into opposition
/// (THJ4 1.0, THJ3 1.2, THJ2 0, THJ1 0.3, THJ0 −0.5 rad).
pub fn demo_closing_targets() -> [f64; NUM_FINGER_JOINTS] {
    let mut close = [0.0; NUM_FINGER_JOINTS];
    for base in [0usize, 4, 8] {
        close[base + 1..base + 4].copy_from_slice(&[1.571; 3]);
    }
    close[14..17].copy_from_slice(&[1.571; 3]);
    close[17..22].copy_from_slice(&[1.0, 1.2, 0.0, 0.3, -0.5]);
    close
}

/// Designs the cylinder grasp in simulation with `sim` (built on [`demo_cylinder`]): from the
/// open hand (thumb pre-rotated to THJ4 = 1.0) at [`demo_cylinder_root_pose`], the fingers close
/// towards [`demo_closing_targets`] until each link touches the cylinder
/// ([`Simulator::close_until_contact`]). The grasp is the pose at contact; its squeeze target
/// adds [`DEMO_SQUEEZE_RAD`] towards closing on every joint that contact stopped. No pregrasp:
/// the protocols then start at the grasp.
pub fn design_cylinder_grasp(sim: &Simulator) -> Result<ParsedGrasp, SimError> {
    let close = demo_closing_targets();
    let mut start = [0.0; NUM_FINGER_JOINTS];
    start[17] = close[17];
    let pose = GraspAction::from_pose(&demo_cylinder_root_pose(), start);
    let (closed, stopped) = sim.close_until_contact(&pose, &close, 0.01, 2, 400)?;
    let mut squeeze = closed.settled.joints_rad;
    for k in 0..NUM_FINGER_JOINTS {
        if stopped[k] {
            squeeze[k] += (close[k] - squeeze[k]).clamp(-DEMO_SQUEEZE_RAD, DEMO_SQUEEZE_RAD);
        }
    }
    Ok(ParsedGrasp {
        grasp: closed.settled,
        pregrasp: None,
        squeeze: Some(GraspAction {
            joints_rad: squeeze,
            ..closed.settled
        }),
    })
}

/// A closed, outward-wound triangulated cylinder of radius `radius_m` and height `height_m`,
/// axis along z, centred at the origin, `segments` facets around.
pub fn cylinder_mesh(radius_m: f64, height_m: f64, segments: u32) -> Mesh {
    let n = segments.max(3);
    let h = height_m / 2.0;
    let mut v = Vec::with_capacity(2 * n as usize + 2);
    for z in [-h, h] {
        for i in 0..n {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            v.push([radius_m * a.cos(), radius_m * a.sin(), z]);
        }
    }
    let (bottom, top) = (2 * n, 2 * n + 1);
    v.push([0.0, 0.0, -h]);
    v.push([0.0, 0.0, h]);
    let mut f = Vec::with_capacity(4 * n as usize);
    for i in 0..n {
        let j = (i + 1) % n;
        f.push([i, j, n + j]);
        f.push([i, n + j, n + i]);
        f.push([bottom, j, i]);
        f.push([top, n + i, n + j]);
    }
    Mesh::try_new(v, f).expect("cylinder indices are in range by construction")
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn cylinder_is_closed_and_outward() {
        let m = cylinder_mesh(0.03, 0.12, 64);
        let exact = std::f64::consts::PI * 0.03 * 0.03 * 0.12;
        // The inscribed 64-gon has area n/2 r² sin(2π/n).
        let polygon = 32.0 * 0.03 * 0.03 * (std::f64::consts::TAU / 64.0).sin() * 0.12;
        assert_relative_eq!(m.signed_volume(), polygon, max_relative = 1e-12);
        assert!(m.signed_volume() < exact);
    }
}
