use super::*;
use crate::surface::BoxSolid;
use crate::test_hand::TestHand;
use odg_core::Rot6d;
use odg_core::math::Mat3;

fn box_object(solid: &BoxSolid) -> SynthObject<'_> {
    let h = solid.half_extents_m;
    let mut pts = Vec::new();
    for i in 0..=20 {
        for j in 0..=20 {
            let (u, v) = (i as f64 / 20.0 * 2.0 - 1.0, j as f64 / 20.0 * 2.0 - 1.0);
            for s in [-1.0, 1.0] {
                pts.push(Point3::new(u * h.x, v * h.y, s * h.z));
                pts.push(Point3::new(u * h.x, s * h.y, v * h.z));
                pts.push(Point3::new(s * h.x, u * h.y, v * h.z));
            }
        }
    }
    SynthObject {
        id: "box".into(),
        surface: solid,
        surface_points: PointGrid::new(pts, 0.01),
        bounds: crate::surface::SurfaceQuery::bounds(solid),
    }
}

/// The hand above the box's +z face, palm facing down (−z), fingers slightly curled.
fn action_over_box(height_m: f64, q: f64) -> GraspAction {
    let r = Mat3::from_columns(&[
        Vec3::new(1.0, 0.02, 0.0).normalize(),
        Vec3::new(0.0, -1.0, 0.03).normalize(),
        Vec3::zeros(),
    ]);
    let mut rot6d = Rot6d::from_matrix(&r);
    rot6d.0[1] = 0.05;
    rot6d.0[5] = -0.04;
    let mut joints = [0.0; 22];
    for (j, v) in joints.iter_mut().enumerate() {
        *v = q + 0.013 * j as f64;
    }
    GraspAction {
        translation_m: [-0.06, 0.003, height_m],
        rot6d,
        joints_rad: joints,
    }
}

fn finite_difference(f: impl Fn(&GraspAction) -> f64, a: &GraspAction) -> [f64; 31] {
    let h = 1e-6;
    let v = a.to_vec();
    let mut out = [0.0; 31];
    for k in 0..31 {
        let mut p = v.clone();
        p[k] += h;
        let mut m = v.clone();
        m[k] -= h;
        let ap = GraspAction::try_from_slice(&p, "fd+").unwrap();
        let am = GraspAction::try_from_slice(&m, "fd-").unwrap();
        out[k] = (f(&ap) - f(&am)) / (2.0 * h);
    }
    out
}

fn only(term: &str) -> EnergyWeights {
    let mut w = EnergyWeights {
        force_closure: 0.0,
        distance: 0.0,
        penetration_object: 0.0,
        penetration_hand: 0.0,
        self_penetration: 0.0,
        joint_limits: 0.0,
        force_floor: 0.2,
    };
    match term {
        "fc" => w.force_closure = 1.0,
        "dis" => w.distance = 1.0,
        "pen_obj" => w.penetration_object = 1.0,
        "pen_hand" => w.penetration_hand = 1.0,
        "spen" => w.self_penetration = 1.0,
        "joints" => w.joint_limits = 1.0,
        _ => unreachable!(),
    }
    w
}

/// Checks ∂E/∂a of one term against central differences and returns the term's value.
fn check_term(term: &str, action: &GraspAction, contacts: &[usize], target: f64) -> f64 {
    let hand = SynthHand {
        kinematics: TestHand::new(),
        geometry: TestHand::new().geometry(),
    };
    hand.geometry.try_validate().unwrap();
    let solid = BoxSolid {
        half_extents_m: Vec3::new(0.06, 0.05, 0.04),
    };
    let object = box_object(&solid);
    let w = only(term);
    let ev = evaluate(&hand, &object, &w, action, contacts, target).unwrap();
    let fd = finite_difference(
        |a| {
            evaluate(&hand, &object, &w, a, contacts, target)
                .unwrap()
                .terms
                .total
        },
        action,
    );
    let scale = fd.iter().fold(1e-3_f64, |m, v| m.max(v.abs()));
    for k in 0..31 {
        assert!(
            (ev.gradient[k] - fd[k]).abs() <= 1e-5 * scale + 1e-7,
            "{term}: ∂E/∂a[{k}] analytic {} vs finite difference {}",
            ev.gradient[k],
            fd[k]
        );
    }
    ev.terms.total
}

#[test]
fn distance_gradient_matches_finite_differences() {
    let e = check_term("dis", &action_over_box(0.07, 0.3), &[0, 3, 9, 15], 0.0);
    assert!(e > 0.01, "E_dis = {e}");
    let e = check_term("dis", &action_over_box(0.05, 0.5), &[1, 4, 12], 0.01);
    assert!(e > 0.0, "E_dis = {e}");
}

#[test]
fn force_closure_gradient_matches_finite_differences() {
    let e = check_term("fc", &action_over_box(0.07, 0.3), &[0, 3, 9, 15], 0.0);
    assert!(e > 0.1, "E_fc = {e}");
    let e = check_term("fc", &action_over_box(0.05, 0.6), &[1, 6, 12, 15, 18], 0.0);
    assert!(e > 0.01, "E_fc = {e}");
}

#[test]
fn penetration_gradients_match_finite_differences() {
    // Palm spheres sink 1 cm into the box's top face: both directions are active.
    let a = action_over_box(0.035, 0.2);
    let e = check_term("pen_obj", &a, &[0], 0.0);
    assert!(e > 0.01, "E_pen_obj = {e}");
    let e = check_term("pen_hand", &a, &[0], 0.0);
    assert!(e > 0.005, "E_pen_hand = {e}");
}

#[test]
fn self_penetration_gradient_matches_finite_differences() {
    // Neighbouring fingers 2.5 cm apart with 1.4 cm spheres overlap.
    let e = check_term("spen", &action_over_box(0.3, 0.4), &[0], 0.0);
    assert!(e > 0.001, "E_spen = {e}");
}

#[test]
fn joint_limit_gradient_matches_finite_differences() {
    let mut a = action_over_box(0.3, 0.4);
    a.joints_rad[0] = -0.2; // below [0, 1.2]
    a.joints_rad[5] = 1.9; // above [−0.3, 1.5]
    let e = check_term("joints", &a, &[0], 0.0);
    assert!((e - (0.2 + 0.4)).abs() < 1e-12, "E_joints = {e}");
}

#[test]
fn weighted_total_gradient_matches_finite_differences() {
    let hand = SynthHand {
        kinematics: TestHand::new(),
        geometry: TestHand::new().geometry(),
    };
    let solid = BoxSolid {
        half_extents_m: Vec3::new(0.06, 0.05, 0.04),
    };
    let object = box_object(&solid);
    let w = EnergyWeights::default();
    let a = action_over_box(0.045, 0.3);
    let contacts = [0, 3, 9, 15];
    let ev = evaluate(&hand, &object, &w, &a, &contacts, 0.0).unwrap();
    let t = ev.terms;
    let sum = t.force_closure
        + 100.0 * (t.distance_m + t.penetration_object_m + t.penetration_hand_m)
        + 10.0 * t.self_penetration_m
        + t.joint_limits_rad;
    assert!(
        (t.total - sum).abs() < 1e-9 * sum.abs().max(1.0),
        "total {} vs weighted sum {sum}",
        t.total
    );
    let fd = finite_difference(
        |a| {
            evaluate(&hand, &object, &w, a, &contacts, 0.0)
                .unwrap()
                .terms
                .total
        },
        &a,
    );
    for k in 0..31 {
        assert!(
            (ev.gradient[k] - fd[k]).abs() <= 1e-5 * fd[k].abs().max(1.0),
            "∂E/∂a[{k}] {} vs {}",
            ev.gradient[k],
            fd[k]
        );
    }
}

#[test]
fn force_closure_is_zero_for_opposed_contacts() {
    let p = [Point3::new(0.03, 0.0, 0.0), Point3::new(-0.03, 0.0, 0.0)];
    let n = [Vec3::x(), -Vec3::x()];
    assert!(force_closure_energy(&p, &n, 0.2).0 < 1e-20);
    let n_bad = [Vec3::x(), Vec3::x()];
    assert!((force_closure_energy(&p, &n_bad, 0.2).0 - 4.0).abs() < 1e-9);
    // Four fingers against one thumb: unit forces leave a net force of 3, free magnitudes
    // balance it (thumb 2.5, fingers 0.625 each), and w_min = 1 is DexGraspNet's unit case.
    let p4: Vec<Point3> = vec![Point3::new(0.03, 0.0, 0.0); 4]
        .into_iter()
        .chain([Point3::new(-0.03, 0.0, 0.0)])
        .collect();
    let n4: Vec<Vec3> = vec![Vec3::x(); 4].into_iter().chain([-Vec3::x()]).collect();
    let (e, w) = force_closure_energy(&p4, &n4, 0.2);
    assert!(e < 1e-12, "E_fc = {e}, w = {w:?}");
    assert!(
        (w[4] - 2.5).abs() < 1e-9 && w.iter().all(|&x| x >= 0.2 - 1e-12),
        "{w:?}"
    );
    assert!((force_closure_energy(&p4, &n4, 1.0).0 - 9.0).abs() < 1e-9);
}
