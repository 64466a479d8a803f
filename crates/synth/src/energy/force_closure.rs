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

/// Edges of the linearised friction pyramid per contact.
pub const FRICTION_PYRAMID_EDGES: usize = 4;

/// Tikhonov term of the friction-cone QP: more edges than wrench dimensions leave the
/// minimising edge weights non-unique (and E_fc not differentiable in the contact points);
/// `ε‖λ‖²` makes the minimiser unique at a negligible bias (≤ 2.5e-5 for five contacts).
const FRICTION_QP_REGULARISATION: f64 = 1e-6;

/// E_fc with Coulomb friction, in the manner of BODex's friction-cone wrench energy: the
/// force at contact `i` may lean off its normal inside the pyramid `n_i + μ(±u_i, ±v_i)`
/// (`u_i`, `v_i` tangent), with normal magnitudes as in [`force_closure_energy`]
/// (`Σ a_i = n`, each edge at least `w_min / 4`, so each `a_i ≥ w_min`). Returns
/// `min ‖Σ_i (f_i, x_i × f_i)‖² + ε‖λ‖²` over the edge weights `λ` and the minimising force
/// `f_i` per contact.
///
/// Solved exactly by a primal active-set method (the QP has at most 24 variables); for
/// `μ = 0` its minimum is the frictionless one (tested). On a sphere, contacts inside a cap
/// of angular radius α balance when α + atan μ ≥ 90°, instead of needing opposite normals:
/// the hand no longer has to span the object's diameter.
pub fn friction_force_closure_energy(
    points: &[Point3],
    normals: &[Vec3],
    w_min: f64,
    mu: f64,
) -> (f64, Vec<Vec3>) {
    let n = points.len();
    if n == 0 {
        return (0.0, Vec::new());
    }
    let k = FRICTION_PYRAMID_EDGES;
    let m = n * k;
    let mut dirs = Vec::with_capacity(m);
    for nn in normals {
        let u = crate::init::any_orthogonal(nn);
        let v = nn.cross(&u);
        for t in [u, -u, v, -v] {
            dirs.push(nn + t * mu);
        }
    }
    let g: Vec<[f64; 6]> = dirs
        .iter()
        .enumerate()
        .map(|(e, d)| {
            let t = points[e / k].coords.cross(d);
            [d.x, d.y, d.z, t.x, t.y, t.z]
        })
        .collect();
    let hessian = DMatrix::from_fn(m, m, |i, j| {
        (0..6).map(|c| g[i][c] * g[j][c]).sum::<f64>()
            + if i == j {
                FRICTION_QP_REGULARISATION
            } else {
                0.0
            }
    });
    let w_min = w_min.clamp(0.0, 1.0);
    let base = w_min / k as f64;
    let budget = n as f64 * (1.0 - w_min);
    let nu = simplex_qp(&hessian, base, budget);
    let lam = nu.add_scalar(base);
    let energy = lam.dot(&(&hessian * &lam));
    let forces = (0..n)
        .map(|i| (0..k).map(|j| dirs[i * k + j] * lam[i * k + j]).sum())
        .collect();
    (energy.max(0.0), forces)
}

/// `argmin (ν + b)ᵀ H (ν + b)` over `{ν ≥ 0, Σ ν = total}` (`H` positive definite), by a
/// primal active-set method from the uniform point.
fn simplex_qp(h: &DMatrix<f64>, b: f64, total: f64) -> DVector<f64> {
    let m = h.nrows();
    if total <= 0.0 {
        return DVector::zeros(m);
    }
    let hb = h * DVector::from_element(m, b);
    let mut nu = DVector::from_element(m, total / m as f64);
    let mut free = vec![true; m];
    for _ in 0..(8 * m) {
        let idx: Vec<usize> = (0..m).filter(|&i| free[i]).collect();
        let f = idx.len();
        // KKT of the equality-constrained problem on the free set:
        // 2 H_FF ν_F + 2 (H b)_F + η 1 = 0, 1ᵀ ν_F = total.
        let mut kkt = DMatrix::zeros(f + 1, f + 1);
        let mut rhs = DVector::zeros(f + 1);
        for (a, &i) in idx.iter().enumerate() {
            for (c, &j) in idx.iter().enumerate() {
                kkt[(a, c)] = 2.0 * h[(i, j)];
            }
            kkt[(a, f)] = 1.0;
            kkt[(f, a)] = 1.0;
            rhs[a] = -2.0 * hb[i];
        }
        rhs[f] = total;
        let Some(sol) = kkt.lu().solve(&rhs) else {
            break;
        };
        let blocked = (0..f).any(|a| sol[a] < 0.0);
        if !blocked {
            for (a, &i) in idx.iter().enumerate() {
                nu[i] = sol[a];
            }
            // Optimal when no variable at its bound would lower the Lagrangian.
            let eta = sol[f];
            let grad = 2.0 * (h * &nu + &hb);
            let worst = (0..m)
                .filter(|&i| !free[i])
                .map(|i| (i, grad[i] + eta))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            match worst {
                Some((i, r)) if r < -1e-14 => free[i] = true,
                _ => break,
            }
        } else {
            // Step towards the solution until the first free variable reaches 0.
            let mut alpha = 1.0f64;
            let mut hit = None;
            for (a, &i) in idx.iter().enumerate() {
                if sol[a] < nu[i] {
                    let s = nu[i] / (nu[i] - sol[a]);
                    if s < alpha {
                        alpha = s;
                        hit = Some(i);
                    }
                }
            }
            for (a, &i) in idx.iter().enumerate() {
                nu[i] += alpha * (sol[a] - nu[i]);
            }
            if let Some(i) = hit {
                nu[i] = 0.0;
                free[i] = false;
            }
            for &i in &idx {
                if nu[i] <= 1e-15 * total {
                    nu[i] = 0.0;
                    free[i] = false;
                }
            }
        }
    }
    nu
}

pub(crate) fn add(
    contacts: &[EvaluatedContact],
    w_min: f64,
    friction: f64,
    weight: f64,
    lg: &mut LinkGradient,
) -> f64 {
    let points: Vec<Point3> = contacts.iter().map(|c| c.point_in_object).collect();
    let normals: Vec<Vec3> = contacts.iter().map(|c| c.sample.normal).collect();
    // Each contact force as a direction and a magnitude: the normal and its weight without
    // friction (the frictionless arithmetic exactly as before friction existed), the force
    // itself and 1 with friction.
    let (e, forces): (f64, Vec<(Vec3, f64)>) = if friction > 0.0 {
        let (e, f) = friction_force_closure_energy(&points, &normals, w_min, friction);
        (e, f.into_iter().map(|f| (f, 1.0)).collect())
    } else {
        let (e, w) = force_closure_energy(&points, &normals, w_min);
        (e, normals.iter().copied().zip(w).collect())
    };
    // ∂E/∂x_i = 2 f_i × τ with τ = Σ x_j × f_j (forces held at their minimiser).
    let mut torque = Vec3::zeros();
    for (x, (direction, magnitude)) in points.iter().zip(&forces) {
        torque += x.coords.cross(direction) * *magnitude;
    }
    for (c, (direction, magnitude)) in contacts.iter().zip(&forces) {
        push(
            lg,
            c.link,
            &c.point_in_link,
            weight,
            2.0 * magnitude * direction.cross(&torque),
        );
    }
    e
}
