//! E_fc: the net wrench of contact forces along the object normals, DexGraspNet's `‖nᵀG‖²`
//! (`G = [I; [x]×]` per contact) with per-contact force magnitudes chosen to minimise it.
//!
//! Contact `i` at `x_i` (object frame, about the object origin) with unit outward normal `n_i`
//! has the wrench direction `g_i = (n_i, x_i × n_i)`. DexGraspNet uses unit magnitudes:
//! `E = ‖Σ g_i‖²`. With five fingertips unit magnitudes cannot balance (four fingers against
//! one thumb), so, in the manner of BODex's force floor, magnitudes `w` range over
//! `{w_i ≥ w_min, Σ w_i = n}` (unit magnitudes are one feasible choice) and
//! `E_fc = min_w ‖Σ w_i g_i‖²`, solved exactly by enumerating the active bounds (n ≤ 6).
//! By the envelope theorem its gradient with respect to a contact position (normals held
//! fixed) is `2 w*_i n_i × τ`, `τ = Σ w*_j x_j × n_j`. `w_min = 1` gives DexGraspNet's.

use super::{EvaluatedContact, push};
use crate::kinematics::LinkGradient;
use nalgebra::{DMatrix, DVector};
use odg_core::math::{Point3, Vec3};

/// `min_w ‖Σ w_i (n_i, x_i × n_i)‖²` over `w_i ≥ w_min`, `Σ w_i = n`, and the minimiser.
pub fn force_closure_energy(points: &[Point3], normals: &[Vec3], w_min: f64) -> (f64, Vec<f64>) {
    let n = points.len();
    if n == 0 {
        return (0.0, Vec::new());
    }
    let g: Vec<[f64; 6]> = points
        .iter()
        .zip(normals)
        .map(|(x, nn)| {
            let t = x.coords.cross(nn);
            [nn.x, nn.y, nn.z, t.x, t.y, t.z]
        })
        .collect();
    let gram = DMatrix::from_fn(n, n, |i, j| (0..6).map(|k| g[i][k] * g[j][k]).sum::<f64>());
    let objective = |w: &[f64]| -> f64 {
        let mut s = 0.0;
        for i in 0..n {
            for j in 0..n {
                s += w[i] * gram[(i, j)] * w[j];
            }
        }
        s
    };
    let total = n as f64;
    let w_min = w_min.min(1.0);
    let uniform = vec![1.0; n];
    let mut best = (objective(&uniform), uniform);
    // Each subset of contacts held at the floor; the rest solve the equality-constrained QP.
    for mask in 0u32..(1 << n) {
        let free: Vec<usize> = (0..n).filter(|i| mask & (1 << i) == 0).collect();
        let fixed: Vec<usize> = (0..n).filter(|i| mask & (1 << i) != 0).collect();
        if free.is_empty() {
            continue;
        }
        let m = free.len();
        let budget = total - w_min * fixed.len() as f64;
        if budget < w_min * m as f64 - 1e-12 {
            continue;
        }
        let mut kkt = DMatrix::zeros(m + 1, m + 1);
        let mut rhs = DVector::zeros(m + 1);
        for (a, &i) in free.iter().enumerate() {
            for (b, &j) in free.iter().enumerate() {
                kkt[(a, b)] = 2.0 * gram[(i, j)] + if a == b { 1e-12 } else { 0.0 };
            }
            kkt[(a, m)] = 1.0;
            kkt[(m, a)] = 1.0;
            rhs[a] = -2.0 * fixed.iter().map(|&j| gram[(i, j)] * w_min).sum::<f64>();
        }
        rhs[m] = budget;
        let Some(sol) = kkt.lu().solve(&rhs) else {
            continue;
        };
        if (0..m).any(|a| !(sol[a] >= w_min - 1e-12)) {
            continue;
        }
        let mut w = vec![w_min; n];
        for (a, &i) in free.iter().enumerate() {
            w[i] = sol[a].max(w_min);
        }
        let e = objective(&w);
        if e < best.0 {
            best = (e, w);
        }
    }
    (best.0.max(0.0), best.1)
}

pub(crate) fn add(
    contacts: &[EvaluatedContact],
    w_min: f64,
    weight: f64,
    lg: &mut LinkGradient,
) -> f64 {
    let points: Vec<Point3> = contacts.iter().map(|c| c.point_in_object).collect();
    let normals: Vec<Vec3> = contacts.iter().map(|c| c.sample.normal).collect();
    let (e, w) = force_closure_energy(&points, &normals, w_min);
    let mut torque = Vec3::zeros();
    for ((x, n), wi) in points.iter().zip(&normals).zip(&w) {
        torque += x.coords.cross(n) * *wi;
    }
    for (c, wi) in contacts.iter().zip(&w) {
        push(
            lg,
            c.link,
            &c.point_in_link,
            weight,
            2.0 * wi * c.sample.normal.cross(&torque),
        );
    }
    e
}
