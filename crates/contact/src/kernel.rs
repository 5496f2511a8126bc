//! The contact force kernel: one contact in, forces and torques on both bodies out.
//!
//! For bodies `i` and `j` touching with overlap `δ > 0` and unit normal `n̂` pointing from `j`
//! to `i` (docs/model.md):
//!
//! ```text
//! v_rel = (v_i + ω_i × r_i) − (v_j + ω_j × r_j)        relative velocity of the surfaces at the contact
//! v_n   = v_rel · n̂,   v_t = v_rel − v_n n̂
//! F_n   = κ δ − γ_n m_eff v_n                         (clipped at 0 if the law says so)
//! F_t   = −min(γ_t m_eff |v_t|, μ |F_n|, m_t |v_t|/Δt) v̂_t
//! F_i   = F_n n̂ + F_t = −F_j,   τ_i = r_i × F_i,   τ_j = r_j × F_j
//! ```
//!
//! `r_i`, `r_j` are the lever arms from each body's centre to the contact point, `m_eff` the
//! reduced mass and `ω × r = ω (−r_y, r_x)` in 2D. The third entry of the `min` is a guard of
//! the explicit integrator, not of the physics: a viscous force larger than `m_t |v_t|/Δt`
//! (`m_t` the effective mass of the contact for tangential impulses) would reverse the sliding
//! direction within one step of length `Δt`. It is inactive whenever `γ_t m_eff Δt < m_t`, as for
//! the paper's γ_t = 0.1; pass `m_t_over_dt = ∞` to switch it off and recover LAMMPS
//! `gran/hooke` exactly. The contact is *sliding* (at the Coulomb limit) when `μ|F_n|` is the
//! smallest of the three.

use crate::{ContactLaw, Vector};

/// The geometry of one contact between body `i` and body `j`.
///
/// Sign conventions: `normal` is the unit vector from `j` towards `i` (the direction of the
/// repulsive force on `i`); `overlap > 0` is the interpenetration depth; `arm_i`, `arm_j` run
/// from each body's centre of mass to the contact point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactGeometry {
    /// Unit normal from `j` to `i`.
    pub normal: Vector,
    /// Overlap δ > 0.
    pub overlap: f64,
    /// Lever arm of body `i` (centre to contact point).
    pub arm_i: Vector,
    /// Lever arm of body `j` (centre to contact point).
    pub arm_j: Vector,
    /// Reduced mass `m_i m_j/(m_i + m_j)` (`m_i` against a fixed body).
    pub m_eff: f64,
    /// Tangential effective mass over the time step, `m_t/Δt`; `f64::INFINITY` disables the
    /// no-reversal guard.
    pub m_t_over_dt: f64,
    /// Effective radius `R_eff = r_i r_j/(r_i + r_j)` of the surfaces at the contact (`r_i`
    /// against a flat surface, `r_i ρ/(r_i + ρ)` against a fixed body of local radius of
    /// curvature ρ); read only by a law whose force depends on it
    /// ([`crate::Model::USES_CURVATURE`]).
    pub r_eff: f64,
}

impl ContactGeometry {
    /// Contact between two disks of radii `r_i`, `r_j` whose centres differ by
    /// `delta = x_i − x_j`; `None` when they do not overlap. The contact point is the middle of
    /// the overlap region.
    ///
    /// ```
    /// use granlift_contact::{ContactGeometry, Vector};
    /// let g = ContactGeometry::disk_disk(Vector::new(0.9, 0.0), 0.5, 0.5, 0.5, f64::INFINITY).unwrap();
    /// assert!((g.overlap - 0.1).abs() < 1e-15);
    /// assert_eq!(g.normal, Vector::new(1.0, 0.0));
    /// assert!(ContactGeometry::disk_disk(Vector::new(1.1, 0.0), 0.5, 0.5, 0.5, 1.0).is_none());
    /// ```
    #[inline]
    pub fn disk_disk(
        delta: Vector,
        r_i: f64,
        r_j: f64,
        m_eff: f64,
        m_t_over_dt: f64,
    ) -> Option<Self> {
        let sum = r_i + r_j;
        let d2 = delta.norm_squared();
        if d2 >= sum * sum || d2 == 0.0 {
            return None;
        }
        let dist = d2.sqrt();
        let normal = delta / dist;
        let overlap = sum - dist;
        Some(Self {
            normal,
            overlap,
            arm_i: -normal * (r_i - 0.5 * overlap),
            arm_j: normal * (r_j - 0.5 * overlap),
            m_eff,
            m_t_over_dt,
            r_eff: r_i * r_j / sum,
        })
    }

    /// Contact between a disk of radius `r` and a fixed surface: `distance` is the signed
    /// distance from the disk centre to the surface (negative if the centre is behind it),
    /// `normal` the surface's outward unit normal at its closest point, and `arm_j` the lever
    /// arm of the surface body from its reference centre to its closest point. `None` when
    /// `distance ≥ r`. A centre behind the surface still gets a finite force along `normal`.
    /// The surface is taken as flat (`r_eff = r`); [`ContactGeometry::with_curvature`] sets
    /// its curvature.
    #[inline]
    pub fn disk_surface(
        distance: f64,
        normal: Vector,
        arm_j: Vector,
        r: f64,
        m: f64,
        m_t_over_dt: f64,
    ) -> Option<Self> {
        if distance >= r {
            return None;
        }
        let overlap = r - distance;
        Some(Self {
            normal,
            overlap,
            arm_i: -normal * (r - 0.5 * overlap),
            arm_j: arm_j + normal * (0.5 * overlap),
            m_eff: m,
            m_t_over_dt,
            r_eff: r,
        })
    }

    /// The contact of a disk of radius `r` with a surface of local radius of curvature `rho`
    /// (convex, `f64::INFINITY` for flat) instead of a flat one: `r_eff = r ρ/(r + ρ)`.
    ///
    /// ```
    /// use granlift_contact::{ContactGeometry, Vector};
    /// let g = ContactGeometry::disk_surface(0.4, Vector::new(1.0, 0.0), Vector::zeros(), 0.5, 1.0, 1.0).unwrap();
    /// assert_eq!(g.r_eff, 0.5);
    /// assert_eq!(g.with_curvature(0.5, f64::INFINITY).r_eff, 0.5);
    /// assert_eq!(g.with_curvature(0.5, 0.5).r_eff, 0.25);
    /// ```
    #[inline]
    pub fn with_curvature(self, r: f64, rho: f64) -> Self {
        let r_eff = if rho.is_finite() {
            r * rho / (r + rho)
        } else {
            r
        };
        Self { r_eff, ..self }
    }
}

/// Velocity of a body: translational `v` and angular `omega` (counter-clockwise positive).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodyVelocity {
    /// Translational velocity.
    pub v: Vector,
    /// Angular velocity.
    pub omega: f64,
}

impl BodyVelocity {
    /// A body at rest (a fixed obstacle or wall).
    pub const FIXED: Self = Self {
        v: Vector::new(0.0, 0.0),
        omega: 0.0,
    };

    /// Velocity of the material point at lever arm `r`: `v + ω × r`.
    #[inline]
    pub fn at(&self, r: Vector) -> Vector {
        Vector::new(self.v.x - self.omega * r.y, self.v.y + self.omega * r.x)
    }
}

/// The result of one contact: forces are on body `i`; body `j` receives `−force`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactForce {
    /// Total force on `i`.
    pub force: Vector,
    /// Signed normal force `F_n` along `normal` (positive: repulsive).
    pub normal: f64,
    /// Tangential (friction) force on `i`.
    pub tangential: Vector,
    /// Torque on `i` about its centre.
    pub torque_i: f64,
    /// Torque on `j` about its centre.
    pub torque_j: f64,
    /// Whether the friction force is at the Coulomb limit `μ|F_n|`.
    pub sliding: bool,
}

#[inline]
pub(crate) fn cross(a: Vector, b: Vector) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Evaluates the contact law on one contact (see the module doc for the formulas).
///
/// ```
/// use granlift_contact::{contact_force, BodyVelocity, ContactGeometry, ContactLaw, Vector};
/// let law = ContactLaw::paper(10.0).unwrap();
/// let g = ContactGeometry::disk_disk(Vector::new(0.99, 0.0), 0.5, 0.5, 0.5, f64::INFINITY).unwrap();
/// let f = contact_force(&law, &g, &BodyVelocity::FIXED, &BodyVelocity::FIXED);
/// assert!((f.force.x - 500.0).abs() < 1e-9); // κ δ = 50000 × 0.01
/// ```
#[inline]
pub fn contact_force(
    law: &ContactLaw,
    geom: &ContactGeometry,
    vel_i: &BodyVelocity,
    vel_j: &BodyVelocity,
) -> ContactForce {
    let (f_n, v_t) = normal_force(law, geom, vel_i, vel_j);
    let speed_t = v_t.norm();
    let (tangential, sliding) = if speed_t > 0.0 {
        let viscous = law.tangential.gamma_t() * geom.m_eff * speed_t;
        let guard = geom.m_t_over_dt * speed_t;
        let coulomb = law.tangential.mu() * f_n.abs();
        let cap = viscous.min(guard);
        let (mag, sliding) = if coulomb < cap {
            (coulomb, true)
        } else {
            (cap, false)
        };
        (v_t * (-mag / speed_t), sliding)
    } else {
        (Vector::zeros(), false)
    };
    assemble(geom, f_n, tangential, sliding)
}

/// The normal force `F_n` (clipped if the law says so) and the sliding velocity `v_t` of a
/// contact: the part every tangential law shares.
#[inline(always)]
pub(crate) fn normal_force(
    law: &ContactLaw,
    geom: &ContactGeometry,
    vel_i: &BodyVelocity,
    vel_j: &BodyVelocity,
) -> (f64, Vector) {
    let n = geom.normal;
    let v_rel = vel_i.at(geom.arm_i) - vel_j.at(geom.arm_j);
    let v_n = v_rel.dot(&n);
    let mut f_n = law.normal.kappa() * geom.overlap - law.normal.gamma_n() * geom.m_eff * v_n;
    if law.normal.clip() && f_n < 0.0 {
        f_n = 0.0;
    }
    (f_n, v_rel - n * v_n)
}

/// The contact's force and torques from its normal force and tangential force.
#[inline(always)]
pub(crate) fn assemble(
    geom: &ContactGeometry,
    f_n: f64,
    tangential: Vector,
    sliding: bool,
) -> ContactForce {
    let force = geom.normal * f_n + tangential;
    ContactForce {
        force,
        normal: f_n,
        tangential,
        torque_i: cross(geom.arm_i, force),
        torque_j: cross(geom.arm_j, -force),
        sliding,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{NormalLaw, TangentialLaw};

    fn law(gamma_t: f64, mu: f64) -> ContactLaw {
        ContactLaw {
            normal: NormalLaw::new(5e4, 10.0, false).unwrap(),
            tangential: TangentialLaw::new(gamma_t, mu).unwrap(),
        }
    }

    /// Action–reaction: the force on j is −F_i, and the total angular momentum about any
    /// point is conserved: τ_i + τ_j + (x_i − x_j) × F_i = 0.
    #[test]
    fn action_reaction_and_angular_momentum() {
        let delta = Vector::new(0.6, 0.7);
        let g = ContactGeometry::disk_disk(delta, 0.5, 0.5, 0.5, f64::INFINITY).unwrap();
        let vi = BodyVelocity {
            v: Vector::new(-1.0, 2.0),
            omega: 3.0,
        };
        let vj = BodyVelocity {
            v: Vector::new(0.5, -0.2),
            omega: -7.0,
        };
        let f = contact_force(&law(5.0, 0.5), &g, &vi, &vj);
        // Torques on each body about its centre plus the orbital torque of the pair force.
        let total = f.torque_i + f.torque_j + cross(delta, f.force);
        assert!(total.abs() < 1e-10 * f.force.norm(), "{total}");
        // The tangential force is perpendicular to the normal.
        assert!(f.tangential.dot(&g.normal).abs() < 1e-12 * f.tangential.norm());
    }

    /// The Coulomb cap holds and the sliding flag reports it.
    #[test]
    fn coulomb_cap() {
        let g = ContactGeometry::disk_disk(Vector::new(0.99, 0.0), 0.5, 0.5, 0.5, f64::INFINITY)
            .unwrap();
        let vi = BodyVelocity {
            v: Vector::new(0.0, 10.0),
            omega: 0.0,
        };
        let f = contact_force(&law(5000.0, 0.1), &g, &vi, &BodyVelocity::FIXED);
        assert!(f.sliding);
        assert!((f.tangential.norm() - 0.1 * f.normal.abs()).abs() < 1e-9);
        assert!(f.tangential.y < 0.0);
        let f = contact_force(&law(0.1, 1.0), &g, &vi, &BodyVelocity::FIXED);
        assert!(!f.sliding);
        assert!((f.tangential.norm() - 0.1 * 0.5 * 10.0).abs() < 1e-12);
    }

    /// Rotation enters the sliding velocity: a disk rolling without slip on a fixed surface
    /// (v = −ω × r_arm) feels no friction.
    #[test]
    fn rolling_without_slip_has_no_friction() {
        let g = ContactGeometry::disk_surface(
            0.5,
            Vector::new(0.0, 1.0),
            Vector::zeros(),
            0.5,
            1.0,
            f64::INFINITY,
        );
        assert!(g.is_none());
        let g = ContactGeometry::disk_surface(
            0.49,
            Vector::new(0.0, 1.0),
            Vector::zeros(),
            0.5,
            1.0,
            f64::INFINITY,
        )
        .unwrap();
        let r = g.arm_i.norm();
        let vi = BodyVelocity {
            v: Vector::new(2.0 * r, 0.0),
            omega: -2.0,
        };
        let f = contact_force(&law(5.0, 1.0), &g, &vi, &BodyVelocity::FIXED);
        assert!(f.tangential.norm() < 1e-12);
    }

    /// A centre behind the surface (a fault) still gets a finite, outward force.
    #[test]
    fn centre_behind_surface_is_pushed_out() {
        let n = Vector::new(0.6, 0.8);
        let g = ContactGeometry::disk_surface(-0.3, n, Vector::zeros(), 0.5, 1.0, 1000.0).unwrap();
        let f = contact_force(
            &law(0.1, 1.0),
            &g,
            &BodyVelocity::default(),
            &BodyVelocity::FIXED,
        );
        assert!(f.force.dot(&n) > 0.0 && f.force.norm().is_finite());
    }
}
