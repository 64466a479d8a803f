//! E_fc: DexGraspNet's force-closure residual `‖nᵀG‖²`, `G = [I; [x]×]` stacked per contact.
//!
//! With unit forces along the object normals `n_i` at contacts `x_i` (object frame, about the
//! object origin) the net wrench is `w = (Σ n_i, Σ x_i × n_i)`, and `E_fc = ‖w‖²`. Its gradient
//! with respect to a contact position (normals held fixed) is `2 n_i × τ`, `τ = Σ x_i × n_i`.

use super::{EvaluatedContact, push};
use crate::kinematics::LinkGradient;
use odg_core::math::{Point3, Vec3};

/// `‖Σ n_i‖² + ‖Σ x_i × n_i‖²` for contact points and their (outward) object normals.
pub fn force_closure_energy(points: &[Point3], normals: &[Vec3]) -> f64 {
    let (f, t) = net_wrench(points.iter().zip(normals).map(|(p, n)| (p, n)));
    f.norm_squared() + t.norm_squared()
}

fn net_wrench<'a>(pairs: impl Iterator<Item = (&'a Point3, &'a Vec3)>) -> (Vec3, Vec3) {
    let mut force = Vec3::zeros();
    let mut torque = Vec3::zeros();
    for (x, n) in pairs {
        force += n;
        torque += x.coords.cross(n);
    }
    (force, torque)
}

pub(crate) fn add(contacts: &[EvaluatedContact], weight: f64, lg: &mut LinkGradient) -> f64 {
    let (force, torque) = net_wrench(
        contacts
            .iter()
            .map(|c| (&c.point_in_object, &c.sample.normal)),
    );
    for c in contacts {
        push(
            lg,
            c.link,
            &c.point_in_link,
            weight,
            2.0 * c.sample.normal.cross(&torque),
        );
    }
    force.norm_squared() + torque.norm_squared()
}
