//! The 28-D hand configuration `x = [t 3, ω 3, q 22]` and its map to the 31-D action.
//!
//! `t` is the root translation (metres, object frame), `q` the 22 joints (radians), and `ω`
//! an axis-angle offset (radians) of the root rotation from a reference `R_ref` (the initial
//! rotation): `R = exp([ω]×) R_ref`. Starting at `ω = 0` keeps the axis-angle far from its
//! singularity at π over a 300-step run. The chain rule from `∂E/∂a` (31-D, rot6d = the first two
//! columns of `R`) to `∂E/∂x` uses `∂R/∂ω_k = [J_l(ω) e_k]× R`, with `J_l` the left Jacobian of
//! SO(3).

use odg_core::math::{Mat3, Vec3};
use odg_core::rotation::Rot6d;
use odg_core::{ACTION_DIM, GraspAction, NUM_FINGER_JOINTS};

/// Dimension of the optimised configuration (3 translation, 3 rotation, 22 joints).
pub const CONFIG_DIM: usize = 6 + NUM_FINGER_JOINTS;

/// `[v]×`, the cross-product matrix.
pub fn skew(v: &Vec3) -> Mat3 {
    Mat3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// `exp([ω]×)` by Rodrigues' formula.
pub fn exp_so3(w: &Vec3) -> Mat3 {
    let th = w.norm();
    let k = skew(w);
    if th < 1e-8 {
        return Mat3::identity() + k + k * k * 0.5;
    }
    Mat3::identity() + k * (th.sin() / th) + k * k * ((1.0 - th.cos()) / (th * th))
}

/// The left Jacobian of SO(3): `exp([ω + δ]×) ≈ exp([J_l(ω) δ]×) exp([ω]×)`.
pub fn left_jacobian(w: &Vec3) -> Mat3 {
    let th = w.norm();
    let k = skew(w);
    if th < 1e-6 {
        return Mat3::identity() + k * 0.5 + k * k * (1.0 / 6.0);
    }
    Mat3::identity()
        + k * ((1.0 - th.cos()) / (th * th))
        + k * k * ((th - th.sin()) / (th * th * th))
}

/// Maps configurations to actions around a reference root rotation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parametrization {
    /// `R_ref`: the root rotation (object frame) at `ω = 0`.
    pub reference_rotation: Mat3,
}

impl Parametrization {
    /// The rotation `exp([ω]×) R_ref` of configuration `x`.
    pub fn rotation(&self, x: &[f64; CONFIG_DIM]) -> Mat3 {
        exp_so3(&Vec3::new(x[3], x[4], x[5])) * self.reference_rotation
    }

    /// The 31-D action of configuration `x`.
    pub fn to_action(&self, x: &[f64; CONFIG_DIM]) -> GraspAction {
        let mut joints_rad = [0.0; NUM_FINGER_JOINTS];
        joints_rad.copy_from_slice(&x[6..]);
        GraspAction {
            translation_m: [x[0], x[1], x[2]],
            rot6d: Rot6d::from_matrix(&self.rotation(x)),
            joints_rad,
        }
    }

    /// `∂E/∂x` from `∂E/∂a` at configuration `x`.
    pub fn chain(
        &self,
        x: &[f64; CONFIG_DIM],
        grad_action: &[f64; ACTION_DIM],
    ) -> [f64; CONFIG_DIM] {
        let mut g = [0.0; CONFIG_DIM];
        g[..3].copy_from_slice(&grad_action[..3]);
        g[6..].copy_from_slice(&grad_action[9..]);
        let w = Vec3::new(x[3], x[4], x[5]);
        let r = self.rotation(x);
        let jl = left_jacobian(&w);
        for k in 0..3 {
            let dr = skew(&jl.column(k).into_owned()) * r;
            let mut s = 0.0;
            for c in 0..2 {
                for row in 0..3 {
                    s += grad_action[3 + 3 * c + row] * dr[(row, c)];
                }
            }
            g[3 + k] = s;
        }
        g
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_of_small_and_large_angles_is_a_rotation_and_left_jacobian_matches_differences() {
        for w in [
            Vec3::new(1e-9, 0.0, 0.0),
            Vec3::new(0.3, -1.2, 0.7),
            Vec3::new(2.9, 0.1, 0.0),
        ] {
            let r = exp_so3(&w);
            assert!((r.transpose() * r - Mat3::identity()).norm() < 1e-12);
            assert!((r.determinant() - 1.0).abs() < 1e-12);
            let jl = left_jacobian(&w);
            for k in 0..3 {
                let mut e = Vec3::zeros();
                e[k] = 1e-6;
                let fd = (exp_so3(&(w + e)) - exp_so3(&(w - e))) / 2e-6;
                let an = skew(&jl.column(k).into_owned()) * r;
                assert!((fd - an).norm() < 1e-7, "w {w:?} k {k}: {fd} vs {an}");
            }
        }
    }

    #[test]
    fn chain_rule_matches_differences_of_a_function_of_the_action() {
        let p = Parametrization {
            reference_rotation: exp_so3(&Vec3::new(0.4, 0.2, -0.9)),
        };
        let mut x = [0.0; CONFIG_DIM];
        for (i, v) in x.iter_mut().enumerate() {
            *v = 0.05 * ((i as f64) * 1.7).sin();
        }
        // f(a) = Σ c_i a_i with fixed coefficients: ∂f/∂a = c.
        let c: [f64; ACTION_DIM] = std::array::from_fn(|i| ((i as f64) * 0.37).cos());
        let f = |x: &[f64; CONFIG_DIM]| -> f64 {
            p.to_action(x)
                .to_vec()
                .iter()
                .zip(&c)
                .map(|(a, b)| a * b)
                .sum()
        };
        let g = p.chain(&x, &c);
        for k in 0..CONFIG_DIM {
            let (mut xp, mut xm) = (x, x);
            xp[k] += 1e-6;
            xm[k] -= 1e-6;
            let fd = (f(&xp) - f(&xm)) / 2e-6;
            assert!(
                (fd - g[k]).abs() < 1e-7,
                "coordinate {k}: fd {fd} analytic {}",
                g[k]
            );
        }
    }
}
