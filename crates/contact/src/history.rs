//! The history contact law, LAMMPS `pair gran/hooke/history`: a tangential spring on the
//! contact's elastic tangential displacement `ξ`, which the caller keeps from step to step for
//! as long as the contact lasts (docs/model.md, "Tangential history").
//!
//! With the normal part, `v_rel`, `v_n` and `v_t` as in [`crate::kernel`], one evaluation at a
//! step of length `Δt` does, in LAMMPS' order (`pair_gran_hooke_history.cpp`):
//!
//! ```text
//! ξ ← ξ + v_t Δt                       (when updating: not in a setup evaluation)
//! ξ ← ξ − (ξ·n̂) n̂                      (kept in the tangent plane of the current normal)
//! F_t = −(κ_t ξ + γ_t m_eff v_t)
//! if |F_t| > μ|F_n|:                   (sliding: the spring slips to the Coulomb limit)
//!     ξ ← (μ|F_n|/|F_t|)(ξ + γ_t m_eff v_t/κ_t) − γ_t m_eff v_t/κ_t,  F_t ← F_t μ|F_n|/|F_t|
//! ```
//!
//! The rescaled `ξ` is the displacement whose spring and dashpot give exactly the capped force.
//! A contact that has just formed starts from `ξ = 0`; one that has ended is forgotten. As in
//! LAMMPS, a contact with `ξ = 0` whose dashpot alone exceeds the cap gets no tangential force.
//! The no-reversal guard of the viscous law (`m_t_over_dt`) is not applied: LAMMPS has none
//! for this law, and the spring, not the dashpot, carries the force of a sticking contact.

use crate::kernel::{assemble, normal_force, BodyVelocity, ContactForce, ContactGeometry};
use crate::{ContactLaw, Vector};

/// Evaluates the history law on one contact: the force (on body `i`, as
/// [`crate::contact_force`]) and the contact's elastic displacement after this step, given the
/// one before (`shear`, of `i` relative to `j`; zero for a new contact). With `update` false
/// (a force evaluation that is not a time step, such as the first one of a run) the
/// displacement is not advanced by `v_t Δt`, as LAMMPS' setup pass. A law without a tangential
/// spring falls back to [`crate::contact_force`] and returns `shear` unchanged.
///
/// ```
/// use granlift_contact::{contact_force_history, BodyVelocity, ContactGeometry, ContactLaw};
/// use granlift_contact::{NormalLaw, TangentialLaw, Vector};
/// let law = ContactLaw {
///     normal: NormalLaw::new(5e4, 0.0, false).unwrap(),
///     tangential: TangentialLaw::with_spring(0.0, 1.0, 1e4).unwrap(),
/// };
/// let g = ContactGeometry::disk_disk(Vector::new(0.99, 0.0), 0.5, 0.5, 0.5, f64::INFINITY).unwrap();
/// let slide = BodyVelocity { v: Vector::new(0.0, 2.0), omega: 0.0 };
/// let (f, xi) = contact_force_history(&law, &g, &slide, &BodyVelocity::FIXED, Vector::zeros(), 1e-3, true);
/// assert!((xi.y - 2e-3).abs() < 1e-15);           // ξ = v_t Δt after one step
/// assert!((f.tangential.y + 1e4 * 2e-3).abs() < 1e-9); // F_t = −κ_t ξ
/// ```
#[inline]
pub fn contact_force_history(
    law: &ContactLaw,
    geom: &ContactGeometry,
    vel_i: &BodyVelocity,
    vel_j: &BodyVelocity,
    shear: Vector,
    dt: f64,
    update: bool,
) -> (ContactForce, Vector) {
    let Some(kappa_t) = law.tangential.kappa_t() else {
        return (crate::contact_force(law, geom, vel_i, vel_j), shear);
    };
    let n = geom.normal;
    let (f_n, v_t) = normal_force(law, geom, vel_i, vel_j);
    let mut xi = shear;
    if update {
        xi += v_t * dt;
    }
    let magnitude = xi.norm();
    if update {
        xi -= n * xi.dot(&n);
    }
    let damp = law.tangential.gamma_t() * geom.m_eff;
    let mut tangential = -(xi * kappa_t + v_t * damp);
    let f_s = tangential.norm();
    let cap = law.tangential.mu() * f_n.abs();
    let sliding = f_s > cap;
    if sliding {
        if magnitude != 0.0 {
            let s = cap / f_s;
            let lag = v_t * (damp / kappa_t);
            xi = (xi + lag) * s - lag;
            tangential *= s;
        } else {
            tangential = Vector::zeros();
        }
    }
    (assemble(geom, f_n, tangential, sliding), xi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::cross;
    use crate::{NormalLaw, TangentialLaw};

    fn law(gamma_t: f64, mu: f64, kappa_t: f64) -> ContactLaw {
        ContactLaw {
            normal: NormalLaw::new(5e4, 10.0, false).unwrap(),
            tangential: TangentialLaw::with_spring(gamma_t, mu, kappa_t).unwrap(),
        }
    }

    fn geom(dx: f64, dy: f64) -> ContactGeometry {
        ContactGeometry::disk_disk(Vector::new(dx, dy), 0.5, 0.5, 0.5, f64::INFINITY).unwrap()
    }

    /// A sticking contact sliding at a constant tangential velocity: the displacement grows
    /// by v_t Δt per step and the force is −κ_t ξ − γ_t m_eff v_t, in closed form.
    #[test]
    fn sticking_contact_is_a_spring_and_dashpot() {
        let (kt, gt, dt) = (1e4, 3.0, 1e-3);
        let l = law(gt, 100.0, kt);
        let g = geom(0.0, 0.99);
        let v = BodyVelocity {
            v: Vector::new(0.5, 0.0),
            omega: 0.0,
        };
        let mut xi = Vector::zeros();
        for step in 1..=20 {
            let (f, next) = contact_force_history(&l, &g, &v, &BodyVelocity::FIXED, xi, dt, true);
            xi = next;
            let want = 0.5 * dt * step as f64;
            assert!((xi.x - want).abs() < 1e-15 && xi.y == 0.0, "{xi:?}");
            let ft = -(kt * want + gt * 0.5 * 0.5);
            assert!((f.tangential.x - ft).abs() < 1e-9 && !f.sliding);
        }
        // A setup evaluation reads the displacement without advancing it.
        let (_, same) = contact_force_history(&l, &g, &v, &BodyVelocity::FIXED, xi, dt, false);
        assert_eq!(same, xi);
    }

    /// At the Coulomb limit the force is μ|F_n| and the rescaled displacement is the one whose
    /// spring and dashpot give exactly that force; the displacement stays tangent.
    #[test]
    fn sliding_contact_is_capped_and_its_spring_slips() {
        let (kt, gt, mu) = (1e4, 3.0, 0.2);
        let l = law(gt, mu, kt);
        let g = geom(0.6, 0.78);
        let v = BodyVelocity {
            v: Vector::new(-4.0, 3.0),
            omega: 5.0,
        };
        let big = Vector::new(0.3, -0.1);
        let (f, xi) = contact_force_history(&l, &g, &v, &BodyVelocity::FIXED, big, 1e-3, true);
        assert!(f.sliding);
        assert!((f.tangential.norm() - mu * f.normal.abs()).abs() < 1e-9 * f.normal.abs());
        assert!(xi.dot(&g.normal).abs() < 1e-15);
        let v_rel = v.at(g.arm_i);
        let v_t = v_rel - g.normal * v_rel.dot(&g.normal);
        let again = -(xi * kt + v_t * (gt * g.m_eff));
        assert!((again - f.tangential).norm() < 1e-9 * f.tangential.norm());
        // Action–reaction and angular momentum, as for the viscous law.
        let total = f.torque_i + f.torque_j + cross(Vector::new(0.6, 0.78), f.force);
        assert!(total.abs() < 1e-10 * f.force.norm());
    }

    /// The displacement is projected onto the current tangent plane when updated: a contact
    /// whose normal turned keeps only the tangential part of its old displacement.
    #[test]
    fn displacement_follows_the_normal() {
        let l = law(0.0, 100.0, 1e4);
        let g = geom(0.99, 0.0);
        let xi0 = Vector::new(0.01, 0.02);
        let still = BodyVelocity::FIXED;
        let (_, xi) = contact_force_history(&l, &g, &still, &still, xi0, 1e-3, true);
        assert_eq!(xi, Vector::new(0.0, 0.02));
    }

    /// Without a spring the history kernel is the viscous one and leaves the state alone.
    #[test]
    fn no_spring_is_the_viscous_law() {
        let l = ContactLaw::paper(10.0).unwrap();
        let g = geom(0.6, 0.78);
        let v = BodyVelocity {
            v: Vector::new(-4.0, 3.0),
            omega: 5.0,
        };
        let xi0 = Vector::new(0.3, -0.1);
        let (f, xi) = contact_force_history(&l, &g, &v, &BodyVelocity::FIXED, xi0, 1e-3, true);
        assert_eq!(f, crate::contact_force(&l, &g, &v, &BodyVelocity::FIXED));
        assert_eq!(xi, xi0);
    }
}
