//! Tests of the baseline on the real Shadow Hand against an exact sphere.

use super::energy::evaluate;
use super::init::initial_configuration;
use super::*;
use odg_core::math::{Point3, Vec3};
use odg_hand::HandModel;
use odg_synth::{SphereSolid, SynthHand};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::sync::OnceLock;

fn hand() -> &'static (SynthHand<HandModel>, Vec<Anchor>) {
    static H: OnceLock<(SynthHand<HandModel>, Vec<Anchor>)> = OnceLock::new();
    H.get_or_init(|| {
        let m = HandModel::try_shadow_default()
            .expect("the Shadow Hand in .deps (run bash scripts/setup)");
        let h = odg_synth::adapters::hand::synth_hand(m).expect("synthesis view of the hand");
        let a = fingertip_anchors(&h.geometry);
        (h, a)
    })
}

const SPHERE: SphereSolid = SphereSolid {
    center: Point3::new(0.0, 0.0, 0.0),
    radius_m: 0.04,
};

/// Fibonacci points on the sphere; affordance `max(0, z/r)` (the top cap is high).
fn sphere_object(config: &AffOptConfig) -> AffordanceObject<'static> {
    let n = 600;
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let points: Vec<Point3> = (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let phi = golden * i as f64;
            Point3::from(Vec3::new(r * phi.cos(), r * phi.sin(), z) * SPHERE.radius_m)
        })
        .collect();
    let aff = points
        .iter()
        .map(|p| (p.z / SPHERE.radius_m).max(0.0))
        .collect();
    AffordanceObject::try_new("sphere", &SPHERE, points, aff, config).expect("valid object")
}

fn check_gradient(weights: AffOptWeights, standoff_m: f64, what: &str) {
    let (h, anchors) = hand();
    let config = AffOptConfig {
        init_standoff_m: standoff_m,
        init_joint_noise_fraction: 0.15,
        weights,
        ..AffOptConfig::default()
    };
    let object = sphere_object(&config);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (param, mut x) = initial_configuration(&h.geometry, &object, &config, 1, &mut rng);
    // Off the exact initial rotation (ω = 0) so the rotation chain rule is exercised.
    x[3] = 0.05;
    x[4] = -0.03;
    x[5] = 0.02;
    let f = |x: &[f64; CONFIG_DIM]| {
        evaluate(
            h,
            anchors,
            &object,
            &weights,
            config.alignment_gamma,
            &param,
            x,
        )
        .expect("evaluates")
    };
    let (t, g) = f(&x);
    assert!(
        t.total > 1e-6,
        "{what}: the term must be active here: {t:?}"
    );
    let eps = 1e-7;
    for k in 0..CONFIG_DIM {
        let (mut xp, mut xm) = (x, x);
        xp[k] += eps;
        xm[k] -= eps;
        let fd = (f(&xp).0.total - f(&xm).0.total) / (2.0 * eps);
        let tol = 1e-4 * (1.0 + g[k].abs().max(fd.abs()));
        assert!(
            (fd - g[k]).abs() < tol,
            "{what}: coordinate {k}: finite difference {fd}, analytic {}",
            g[k]
        );
    }
}

fn only(f: impl Fn(&mut AffOptWeights)) -> AffOptWeights {
    let mut w = AffOptWeights {
        penetration: 0.0,
        attraction: 0.0,
        coverage: 0.0,
        joint_limits: 0.0,
        self_penetration: 0.0,
    };
    f(&mut w);
    w
}

#[test]
fn penetration_gradient_matches_finite_differences() {
    // Palm 2 cm inside the sphere's top: hand points are inside.
    check_gradient(only(|w| w.penetration = 1.0), -0.02, "penetration");
}

#[test]
fn attraction_and_coverage_gradients_match_finite_differences() {
    check_gradient(only(|w| w.attraction = 1.0), 0.03, "attraction");
    check_gradient(only(|w| w.coverage = 1.0), 0.03, "coverage");
}

#[test]
fn joint_limit_and_self_penetration_gradients_match_finite_differences() {
    let (h, anchors) = hand();
    let config = AffOptConfig::default();
    let object = sphere_object(&config);
    let param = Parametrization {
        reference_rotation: odg_core::math::Mat3::identity(),
    };
    // Every joint 0.1 rad past its upper limit: both terms active (closed, crossing fingers).
    let mut x = [0.0; CONFIG_DIM];
    x[0] = 0.3;
    for j in 0..odg_core::NUM_FINGER_JOINTS {
        x[6 + j] = h.geometry.joint_limits_rad[j][1] + 0.1 + 0.01 * j as f64;
    }
    for (weights, what) in [
        (only(|w| w.joint_limits = 1.0), "joint limits"),
        (only(|w| w.self_penetration = 1.0), "self-penetration"),
    ] {
        let f = |x: &[f64; CONFIG_DIM]| {
            evaluate(h, anchors, &object, &weights, 1.0, &param, x).expect("evaluates")
        };
        let (t, g) = f(&x);
        assert!(t.total > 1e-6, "{what} must be active: {t:?}");
        for k in 0..CONFIG_DIM {
            let (mut xp, mut xm) = (x, x);
            xp[k] += 1e-7;
            xm[k] -= 1e-7;
            let fd = (f(&xp).0.total - f(&xm).0.total) / 2e-7;
            assert!(
                (fd - g[k]).abs() < 1e-4 * (1.0 + g[k].abs()),
                "{what}: coordinate {k}: fd {fd} analytic {}",
                g[k]
            );
        }
    }
}

#[test]
fn initial_palm_faces_the_centre_from_beyond_the_top_affordance_point() {
    let (h, _) = hand();
    let config = AffOptConfig::default();
    let object = sphere_object(&config);
    let top = object.ranked_high()[0];
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let (param, x) = initial_configuration(&h.geometry, &object, &config, 0, &mut rng);
    let r = param.rotation(&x);
    let t = Vec3::new(x[0], x[1], x[2]);
    let palm = r * h.geometry.palm.center_in_root.coords + t;
    let normal = r * h.geometry.palm.normal_in_root;
    let to_centre = (object.centre.coords - palm).normalize();
    assert!(
        normal.dot(&to_centre) > 0.999,
        "palm normal {normal:?} vs {to_centre:?}"
    );
    let d = (object.points[top] - object.centre).normalize();
    let expected = object.points[top].coords + d * config.init_standoff_m;
    assert!(
        (palm - expected).norm() < 1e-9,
        "palm at {palm:?}, expected {expected:?}"
    );
    assert!(
        object.points[top].z > 0.039,
        "the top point is on the high cap"
    );
}

#[test]
fn optimisation_lowers_the_energy_stays_in_limits_and_is_deterministic_per_seed() {
    let (h, anchors) = hand();
    let config = AffOptConfig {
        max_steps: 120,
        ..AffOptConfig::default()
    };
    let object = sphere_object(&config);
    let a = optimize_grasps(h, anchors, &object, &config, 3, 11).expect("optimises");
    let b = optimize_grasps(h, anchors, &object, &config, 3, 11).expect("optimises");
    assert_eq!(a, b, "same seed, same grasps");
    let c = optimize_grasps(h, anchors, &object, &config, 3, 12).expect("optimises");
    assert_ne!(a[1].action, c[1].action, "another seed, other grasps");
    for g in &a {
        assert!(g.steps <= 120);
        assert!(
            g.terms.total < 0.5 * g.initial_terms.total,
            "energy {:?} -> {:?}",
            g.initial_terms,
            g.terms
        );
        assert!(g.terms.attraction_m < g.initial_terms.attraction_m);
        for (j, q) in g.action.joints_rad.iter().enumerate() {
            let [lo, hi] = h.geometry.joint_limits_rad[j];
            assert!(
                *q > lo - 0.02 && *q < hi + 0.02,
                "joint {j} = {q} outside [{lo}, {hi}]"
            );
        }
    }
}

#[test]
fn bad_affordance_and_config_are_refused_by_name() {
    let config = AffOptConfig::default();
    let pts = vec![Point3::new(0.04, 0.0, 0.0), Point3::new(0.0, 0.04, 0.0)];
    let e = AffordanceObject::try_new("ball", &SPHERE, pts.clone(), vec![0.5], &config)
        .expect_err("length mismatch");
    assert!(
        e.to_string().contains("ball") && e.to_string().contains("1 values for 2 points"),
        "{e}"
    );
    let e = AffordanceObject::try_new("ball", &SPHERE, pts.clone(), vec![0.5, f64::NAN], &config)
        .expect_err("NaN");
    assert!(e.to_string().contains("value 1"), "{e}");
    let e = AffordanceObject::try_new("ball", &SPHERE, pts, vec![0.5, 1.5], &config)
        .expect_err("out of range");
    assert!(e.to_string().contains("[0, 1]"), "{e}");
    let e = AffordanceObject::try_new("ball", &SPHERE, vec![], vec![], &config).expect_err("empty");
    assert!(e.to_string().contains("no surface points"), "{e}");
    let bad = AffOptConfig {
        plateau_factor: 1.5,
        ..config
    };
    let e = bad.try_validate().expect_err("factor");
    assert!(e.to_string().contains("plateau_factor"), "{e}");
    let bad = AffOptConfig {
        max_steps: 0,
        ..config
    };
    assert!(
        bad.try_validate()
            .expect_err("steps")
            .to_string()
            .contains("max_steps")
    );
}
