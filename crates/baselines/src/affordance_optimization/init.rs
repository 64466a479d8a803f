//! Initialisation: along the centre→top-affordance direction, palm towards the centre.
//!
//! For grasp `i` a point `p` is chosen (grasp 0: the highest-affordance point; others: drawn
//! ∝ affordance from the `init_top_k` highest). With the object centre `c` and
//! `d = (p − c)/‖p − c‖`, the palm centre goes to `p + init_standoff_m · d`, its normal to
//! `−d` (facing the centre), its finger direction a seeded random roll about `d`. Joints start
//! at 0 clamped into the limits plus seeded noise.

use odg_core::NUM_FINGER_JOINTS;
use odg_core::math::{Point3, Vec3};
use odg_synth::init::root_rotation_for_palm;
use odg_synth::kinematics::HandGeometry;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use super::AffOptConfig;
use super::object::AffordanceObject;
use super::parametrization::{CONFIG_DIM, Parametrization};

fn any_orthogonal(v: &Vec3) -> Vec3 {
    let a = if v.x.abs() < 0.9 {
        Vec3::x()
    } else {
        Vec3::y()
    };
    v.cross(&a).normalize()
}

/// The initial configuration (ω = 0) and its parametrisation for grasp `index`.
pub fn initial_configuration(
    geom: &HandGeometry,
    object: &AffordanceObject<'_>,
    config: &AffOptConfig,
    index: usize,
    rng: &mut impl Rng,
) -> (Parametrization, [f64; CONFIG_DIM]) {
    let ranked = object.ranked_high();
    let p_index = if index == 0 || ranked.len() <= 1 {
        ranked[0]
    } else {
        let top = &ranked[..ranked.len().min(config.init_top_k)];
        let total: f64 = top.iter().map(|&i| object.affordance[i] + 1e-9).sum();
        let mut u = rng.random::<f64>() * total;
        let mut pick = top[top.len() - 1];
        for &i in top {
            u -= object.affordance[i] + 1e-9;
            if u <= 0.0 {
                pick = i;
                break;
            }
        }
        pick
    };
    let p: Point3 = object.points[p_index];
    // A point at the centre gives no direction: fall back to its surface normal.
    let d = (p - object.centre)
        .try_normalize(1e-9)
        .unwrap_or(object.normals[p_index]);
    let palm_centre = p + d * config.init_standoff_m;
    let palm_normal = -d;
    let u = any_orthogonal(&palm_normal);
    let w = palm_normal.cross(&u);
    let roll = rng.random::<f64>() * std::f64::consts::TAU;
    let finger = u * roll.cos() + w * roll.sin();
    let r = root_rotation_for_palm(geom, &palm_normal, &finger);
    let t = palm_centre.coords - r * geom.palm.center_in_root.coords;
    let mut x = [0.0; CONFIG_DIM];
    x[..3].copy_from_slice(t.as_slice());
    for j in 0..NUM_FINGER_JOINTS {
        let [lo, hi] = geom.joint_limits_rad[j];
        let z: f64 = StandardNormal.sample(rng);
        x[6 + j] =
            (0.0f64.clamp(lo, hi) + z * config.init_joint_noise_fraction * (hi - lo)).clamp(lo, hi);
    }
    (
        Parametrization {
            reference_rotation: r,
        },
        x,
    )
}
