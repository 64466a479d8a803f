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
        task_points: Vec::new(),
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
        force_closure_friction: 0.0,
        task_contact: 0.0,
        task_radius_m: 0.01,
    };
    match term {
        "fc" => w.force_closure = 1.0,
        "fc_friction" => {
            w.force_closure = 1.0;
            w.force_closure_friction = 0.5;
        }
        "dis" => w.distance = 1.0,
        "pen_obj" => w.penetration_object = 1.0,
        "pen_hand" => w.penetration_hand = 1.0,
        "spen" => w.self_penetration = 1.0,
        "joints" => w.joint_limits = 1.0,
        "task" => w.task_contact = 1.0,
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
    let mut object = box_object(&solid);
    // The task region: a patch at one end of the box's top face.
    object.task_points = (0..5)
        .flat_map(|i| {
            (0..5)
                .map(move |j| Point3::new(0.04 + 0.004 * i as f64, -0.01 + 0.005 * j as f64, 0.04))
        })
        .collect();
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
    let tolerance = 1e-5;
    for k in 0..31 {
        assert!(
            (ev.gradient[k] - fd[k]).abs() <= tolerance * scale + 1e-7,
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
fn task_contact_gradient_matches_finite_differences_and_is_zero_on_the_region() {
    let e = check_term("task", &action_over_box(0.07, 0.3), &[0, 3, 9, 15], 0.0);
    assert!(e > 0.01, "E_task = {e}");
    // Without task points the term is 0 whatever the weight.
    let hand = SynthHand {
        kinematics: TestHand::new(),
        geometry: TestHand::new().geometry(),
    };
    let solid = BoxSolid {
        half_extents_m: Vec3::new(0.06, 0.05, 0.04),
    };
    let object = box_object(&solid);
    let ev = evaluate(
        &hand,
        &object,
        &only("task"),
        &action_over_box(0.07, 0.3),
        &[0, 3],
        0.0,
    )
    .unwrap();
    assert_eq!(ev.terms.task_contact_m, 0.0);
}

#[test]
fn force_closure_gradient_matches_finite_differences() {
    let e = check_term("fc", &action_over_box(0.07, 0.3), &[0, 3, 9, 15], 0.0);
    assert!(e > 0.1, "E_fc = {e}");
    let e = check_term("fc", &action_over_box(0.05, 0.6), &[1, 6, 12, 15, 18], 0.0);
    assert!(e > 0.01, "E_fc = {e}");
}

#[test]
fn friction_force_closure_gradient_matches_finite_differences() {
    let e = check_term(
        "fc_friction",
        &action_over_box(0.07, 0.3),
        &[0, 3, 9, 15],
        0.0,
    );
    assert!(e > 0.01, "E_fc = {e}");
    // Five contacts that friction balances: the check is at a minimum (E ≈ 0, gradient ≈ 0).
    let e = check_term(
        "fc_friction",
        &action_over_box(0.05, 0.6),
        &[1, 6, 12, 15, 18],
        0.0,
    );
    assert!(e < 1e-4, "E_fc = {e}");
    let e = check_term(
        "fc_friction",
        &action_over_box(0.06, 0.45),
        &[1, 4, 12],
        0.0,
    );
    assert!(e > 0.01, "E_fc = {e}");
}

#[test]
fn frictionless_limit_of_the_friction_energy_is_the_normal_force_energy() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    for _ in 0..50 {
        let n = rng.random_range(2..=5);
        let mut random_vec = |half: f64| {
            Vec3::new(
                rng.random_range(-half..half),
                rng.random_range(-half..half),
                rng.random_range(-half..half),
            )
        };
        let p: Vec<Point3> = (0..n).map(|_| Point3::from(random_vec(0.05))).collect();
        let normals: Vec<Vec3> = (0..n).map(|_| random_vec(1.0).normalize()).collect();
        let exact = force_closure_energy(&p, &normals, 0.2).0;
        let (with_edges, forces) = friction_force_closure_energy(&p, &normals, 0.2, 0.0);
        // Equal up to the regulariser (ε‖λ‖² ≤ 1e-6 · n²).
        assert!(
            (with_edges - exact).abs() <= 1e-6 * (n * n) as f64 + 1e-9,
            "{n} contacts: pyramid edges {with_edges} vs exact {exact}"
        );
        // Forces along the normals, each at least the floor, summing to n.
        let total: f64 = forces.iter().zip(&normals).map(|(f, nn)| f.dot(nn)).sum();
        assert!((total - n as f64).abs() < 1e-9, "Σ a_i = {total}");
        for (f, nn) in forces.iter().zip(&normals) {
            assert!(f.dot(nn) >= 0.2 - 1e-9 && (f - nn * f.dot(nn)).norm() < 1e-9);
        }
    }
}

#[test]
fn friction_balances_a_cap_grasp_on_a_sphere_that_normal_forces_cannot() {
    // Five contacts on a 6.7 cm sphere, 65° from the pole facing the palm: the normals all
    // lean towards the palm, so normal forces leave a net push (5 cos 65° along the pole).
    // A force inside the pyramid of μ = 0.3 still leans towards the palm (65° + atan 0.3 <
    // 90°); the pyramid of μ = 1 reaches past the equator in every orientation (its faces
    // at least atan(1/√2) = 35° off the normal), so the five balance.
    let r = 0.067;
    let polar = 65f64.to_radians();
    let (p, n): (Vec<Point3>, Vec<Vec3>) = (0..5)
        .map(|i| {
            let az = i as f64 * std::f64::consts::TAU / 5.0;
            let d = Vec3::new(polar.sin() * az.cos(), polar.sin() * az.sin(), polar.cos());
            (Point3::from(d * r), d)
        })
        .unzip();
    let normal_only = force_closure_energy(&p, &n, 0.2).0;
    // Σ f_z ≥ Σ a_i (cos 65° − μ sin 65°) = 0.755 for μ = 0.3, so E ≥ 0.57.
    let mu_low = friction_force_closure_energy(&p, &n, 0.2, 0.3).0;
    let mu_high = friction_force_closure_energy(&p, &n, 0.2, 1.0).0;
    assert!(
        (normal_only - (5.0 * polar.cos()).powi(2)).abs() < 1e-9,
        "normal forces: {normal_only}"
    );
    assert!(mu_low > 0.57 && mu_low < normal_only, "μ = 0.3: {mu_low}");
    assert!(mu_high < 1e-4, "μ = 1: {mu_high}");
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
