//! `contact.law = "hertz_history"`: LAMMPS `pair gran/hertz/history` (and `fix wall/gran
//! hertz/history`), with LAMMPS' conventions and defaults, as an evaluator ([`crate::Model`]).
//!
//! The springs and dashpots of [`crate::HookeHistory`], each scaled by
//! `polyhertz = √(δ R_eff)` (`R_eff = r_i r_j/(r_i + r_j)`, [`ContactGeometry::r_eff`]):
//!
//! ```text
//! F_n = √(δ R_eff) (κ δ − γ_n m_eff v_n)            (clipped at 0 if contact.clip)
//! ξ  ← ξ + v_t Δt, then ξ ← ξ − (ξ·n̂) n̂            (when updating, as hooke_history)
//! F_t = −√(δ R_eff) (κ_t ξ + γ_t m_eff v_t)
//! if |F_t| > μ|F_n|:  ξ ← (μ|F_n|/|F_t|)(ξ + γ_t m_eff v_t/κ_t) − γ_t m_eff v_t/κ_t,
//!                     F_t ← F_t μ|F_n|/|F_t|   (a contact with ξ = 0 then gets no F_t)
//! ```
//!
//! κ has units of force/length^{3/2} (the elastic force is `κ √R_eff δ^{3/2}`: the 3D Hertz
//! scaling, which LAMMPS applies to 2D disks too), κ_t the same (default 2κ/7, LAMMPS'
//! `Kt = NULL`). The elastic energy is `(2/5) κ √R_eff δ^{5/2}` plus the tangential spring's
//! `½ κ_t √(δ R_eff) |ξ|²`. `R_eff` is `r/2` between two grains, `r` against a flat wall
//! (LAMMPS `fix wall/gran`) and `r ρ/(r + ρ)` against the obstacle, ρ its local radius of
//! curvature at the contact point (a circle of radius `a` is then LAMMPS' frozen grain of
//! radius `a`); the faces and corners of the rectangle and of the polygon count as flat (`R_eff = r`).
//!
//! The damping makes the restitution depend on the impact speed (as `v^{1/5}`): there is no
//! closed form ([`Model::restitution`] is `None`; `granlift collide --law hertz_history`
//! measures it), and no critical damping. The undamped head-on contact at speed `v` has the
//! largest overlap `δ_max = (5 m_eff v²/(4 κ √R_eff))^{2/5}` and lasts
//! `t_c = C (m_eff/(κ √R_eff))^{2/5} v^{−1/5}`,
//! `C = 2 (5/4)^{2/5} (2/5) B(2/5, 1/2) ≈ 3.2181`.

use crate::kernel::{assemble, BodyVelocity, ContactForce, ContactGeometry};
use crate::model::{Model, Pair, Resolution, Restitution, Texts};
use crate::{check_finite, ContactError, ContactLaw, NormalLaw, TangentialLaw, Vector};

/// `C` of the contact time `t_c = C (m/k)^{2/5} v^{−1/5}` of `m δ̈ = −k δ^{3/2}`:
/// `2 (5/4)^{2/5} ∫₀¹ (1 − x^{5/2})^{−1/2} dx`.
pub const CONTACT_TIME_CONSTANT: f64 = 3.218_065_459_719_043_5;

/// `contact.law = "hertz_history"` (module docs).
///
/// ```
/// use granlift_contact::{ContactGeometry, HertzHistory, Model, NormalLaw, BodyVelocity, Vector};
/// let law = HertzHistory::new(NormalLaw::new(5e4, 0.0, false).unwrap(), 0.0, 1.0, 1e4).unwrap();
/// let g = ContactGeometry::disk_disk(Vector::new(0.99, 0.0), 0.5, 0.5, 0.5, f64::INFINITY).unwrap();
/// let (f, _) = law.force(&g, &BodyVelocity::FIXED, &BodyVelocity::FIXED, Vector::zeros(), 1e-3, true);
/// // κ √R_eff δ^{3/2} with R_eff = 1/4, δ = 0.01
/// assert!((f.normal - 5e4 * 0.5 * 1e-3).abs() < 1e-9);
/// assert!(law.restitution(0.5).unwrap().is_none());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HertzHistory(ContactLaw);

impl HertzHistory {
    /// The law from its normal part (κ in force/length^{3/2}, γ_n, clipping), the tangential
    /// dashpot γ_t ≥ 0, μ ≥ 0 and the tangential spring κ_t > 0.
    pub fn new(
        normal: NormalLaw,
        gamma_t: f64,
        mu: f64,
        kappa_t: f64,
    ) -> Result<Self, ContactError> {
        Self::from_params(ContactLaw {
            normal,
            tangential: TangentialLaw::with_spring(gamma_t, mu, kappa_t)?,
        })
    }

    /// The law of a material of shear modulus `G > 0` and Poisson ratio `ν ∈ (−1, 1)`, with
    /// LAMMPS' `Kn = 4G/(3(1 − ν))` and `Kt = 4G/(2 − ν)` (its `pair gran` docs), the rest as
    /// [`HertzHistory::new`]. [`HertzHistory::material`] is the inverse.
    ///
    /// ```
    /// use granlift_contact::HertzHistory;
    /// let law = HertzHistory::from_material(3e4, 0.3, 10.0, 0.1, 1.0, false).unwrap();
    /// let (g, nu) = law.material().unwrap();
    /// assert!((g - 3e4).abs() < 1e-8 && (nu - 0.3).abs() < 1e-12);
    /// ```
    pub fn from_material(
        shear_modulus: f64,
        poisson: f64,
        gamma_n: f64,
        gamma_t: f64,
        mu: f64,
        clip: bool,
    ) -> Result<Self, ContactError> {
        crate::check_positive("shear_modulus", shear_modulus)?;
        check_finite("poisson", poisson)?;
        if !(poisson > -1.0 && poisson < 1.0) {
            return Err(ContactError::NotPositive {
                name: "1 - |poisson|",
                value: 1.0 - poisson.abs(),
            });
        }
        let kn = 4.0 * shear_modulus / (3.0 * (1.0 - poisson));
        let kt = 4.0 * shear_modulus / (2.0 - poisson);
        Self::new(NormalLaw::new(kn, gamma_n, clip)?, gamma_t, mu, kt)
    }

    /// The shear modulus `G` and Poisson ratio `ν` of [`HertzHistory::from_material`] that
    /// give this law's κ and κ_t: `ν = (3 − 2q)/(3 − q)`, `q = κ_t/κ`, `G = 3κ(1 − ν)/4`;
    /// `None` when no material gives them (`ν ∈ (−1, 1)` needs `0 < q < 2`).
    pub fn material(&self) -> Option<(f64, f64)> {
        let kn = self.0.normal.kappa();
        let q = self.kappa_t() / kn;
        if !(q > 0.0 && q < 2.0) {
            return None;
        }
        let nu = (3.0 - 2.0 * q) / (3.0 - q);
        Some((0.75 * kn * (1.0 - nu), nu))
    }

    fn kappa_t(&self) -> f64 {
        self.0.tangential.kappa_t().unwrap_or(0.0)
    }

    /// `κ √R_eff`, the stiffness of the elastic force `κ √R_eff δ^{3/2}`.
    fn stiffness(&self, r_eff: f64) -> f64 {
        self.0.normal.kappa() * r_eff.sqrt()
    }
}

impl Model for HertzHistory {
    const NAME: &'static str = "hertz_history";
    const KEEPS_HISTORY: bool = true;
    const USES_CURVATURE: bool = true;
    const DAMPING: &'static str = "−γ_n m_eff √(δ R_eff) v_n";
    const TEXTS: Texts = Texts {
        dt_reason: "is above a quarter of the shortest head-on contact time at the stream speed U, 3.218 (m_eff/(kappa sqrt(R_eff)))^(2/5) U^(-1/5) of hertz_history (grain-grain and grain-obstacle); contacts would be unresolved",
        critical_reason: "has no critical value under hertz_history",
        impact_overlap: "(5mU²/(4κ√r))^(2/5)",
        tangential_steps: "π/(ω_t Δt), ω_t = √(6κ_t√(δ R_eff)/m) at the largest overlap δ of an impact at U; unstable below π/2",
    };

    fn from_params(params: ContactLaw) -> Result<Self, ContactError> {
        match params.tangential.kappa_t() {
            Some(_) => Ok(Self(params)),
            None => Err(ContactError::Missing {
                name: "kappa_t",
                law: Self::NAME,
            }),
        }
    }

    fn params(&self) -> &ContactLaw {
        &self.0
    }

    #[inline(always)]
    fn force(
        &self,
        geom: &ContactGeometry,
        vel_i: &BodyVelocity,
        vel_j: &BodyVelocity,
        shear: Vector,
        dt: f64,
        update: bool,
    ) -> (ContactForce, Vector) {
        let (normal, tangential) = (&self.0.normal, &self.0.tangential);
        let kappa_t = self.kappa_t();
        let polyhertz = (geom.overlap * geom.r_eff).sqrt();
        let n = geom.normal;
        let v_rel = vel_i.at(geom.arm_i) - vel_j.at(geom.arm_j);
        let v_n = v_rel.dot(&n);
        let v_t = v_rel - n * v_n;
        let mut f_n =
            polyhertz * (normal.kappa() * geom.overlap - normal.gamma_n() * geom.m_eff * v_n);
        if normal.clip() && f_n < 0.0 {
            f_n = 0.0;
        }
        let mut xi = shear;
        if update {
            xi += v_t * dt;
        }
        let magnitude = xi.norm();
        if update {
            xi -= n * xi.dot(&n);
        }
        let damp = tangential.gamma_t() * geom.m_eff;
        let mut f_t = -(xi * kappa_t + v_t * damp) * polyhertz;
        let f_s = f_t.norm();
        let cap = tangential.mu() * f_n.abs();
        let sliding = f_s > cap;
        if sliding {
            if magnitude != 0.0 {
                let s = cap / f_s;
                let lag = v_t * (damp / kappa_t);
                xi = (xi + lag) * s - lag;
                f_t *= s;
            } else {
                f_t = Vector::zeros();
            }
        }
        (assemble(geom, f_n, f_t, sliding), xi)
    }

    fn energy(&self, geom: &ContactGeometry, shear: Vector) -> f64 {
        let d = geom.overlap;
        let polyhertz = (d * geom.r_eff).sqrt();
        0.4 * self.0.normal.kappa() * polyhertz * d * d
            + 0.5 * self.kappa_t() * polyhertz * shear.norm_squared()
    }

    fn restitution(&self, _m_eff: f64) -> Result<Option<Restitution>, ContactError> {
        Ok(None)
    }

    fn gamma_n_for(
        _e: f64,
        _kappa: f64,
        _m_eff: f64,
        _clip: bool,
    ) -> Result<Option<f64>, ContactError> {
        Ok(None)
    }

    fn resolution(&self, pair: &Pair, speed: f64) -> Resolution {
        let k = self.stiffness(pair.r_eff);
        let max_overlap = (1.25 * pair.m_eff * speed * speed / k).powf(0.4);
        let stiff_t = self.kappa_t() * (max_overlap * pair.r_eff).sqrt();
        Resolution {
            contact_time: CONTACT_TIME_CONSTANT * (pair.m_eff / k).powf(0.4) * speed.powf(-0.2),
            max_overlap,
            critical_gamma_n: None,
            tangential_frequency: Some((pair.inv_m_t * stiff_t).sqrt()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law(gamma_n: f64, gamma_t: f64, mu: f64) -> HertzHistory {
        HertzHistory::new(
            NormalLaw::new(5e4, gamma_n, false).unwrap(),
            gamma_t,
            mu,
            5e4 * 2.0 / 7.0,
        )
        .unwrap()
    }

    /// The constant of the contact time is the integral it stands for (midpoint rule in
    /// `x = 1 − s²`, which removes the end singularity).
    #[test]
    fn contact_time_constant_is_its_integral() {
        let m = 200_000;
        let integral: f64 = (0..m)
            .map(|k| {
                let s = (k as f64 + 0.5) / m as f64;
                let x: f64 = 1.0 - s * s;
                2.0 * s / (1.0 - x.powf(2.5)).sqrt() / m as f64
            })
            .sum();
        let c = 2.0 * 1.25f64.powf(0.4) * integral;
        assert!((c - CONTACT_TIME_CONSTANT).abs() < 1e-6, "{c}");
    }

    /// The elastic normal force is the derivative of the energy in the overlap, for the
    /// grain–grain and grain–wall radii, and the tangential spring's energy is ½ κ_t √(δR) |ξ|².
    #[test]
    fn force_is_the_energy_gradient() {
        let l = law(0.0, 0.0, 1.0);
        for (r_eff, d) in [(0.25, 0.01), (0.5, 0.03), (0.3, 0.002)] {
            let at = |d: f64| {
                ContactGeometry::disk_surface(
                    0.5 - d,
                    Vector::new(1.0, 0.0),
                    Vector::zeros(),
                    0.5,
                    1.0,
                    1.0,
                )
                .unwrap()
                .with_curvature(
                    0.5,
                    if r_eff == 0.5 {
                        f64::INFINITY
                    } else {
                        0.5 * r_eff / (0.5 - r_eff)
                    },
                )
            };
            assert!((at(d).r_eff - r_eff).abs() < 1e-15);
            let h = 1e-7 * d;
            let fd = (l.energy(&at(d + h), Vector::zeros())
                - l.energy(&at(d - h), Vector::zeros()))
                / (2.0 * h);
            let still = BodyVelocity::FIXED;
            let (f, _) = l.force(&at(d), &still, &still, Vector::zeros(), 0.0, false);
            assert!(
                (fd - f.normal).abs() < 1e-6 * f.normal,
                "{fd} vs {}",
                f.normal
            );
            let xi = Vector::new(0.0, 1e-3);
            let e_t = l.energy(&at(d), xi) - l.energy(&at(d), Vector::zeros());
            let want = 0.5 * 5e4 * 2.0 / 7.0 * (d * r_eff).sqrt() * 1e-6;
            assert!(
                (e_t - want).abs() < 1e-12 * want.max(1.0),
                "{e_t} vs {want}"
            );
        }
    }

    /// Springs and dashpots are those of hooke_history times √(δ R_eff), and the Coulomb cap
    /// rescales the displacement to the capped force, as LAMMPS does.
    #[test]
    fn is_hooke_history_scaled_by_polyhertz() {
        let g = ContactGeometry::disk_disk(Vector::new(0.6, 0.78), 0.5, 0.5, 0.5, f64::INFINITY)
            .unwrap();
        let p = (g.overlap * 0.25f64).sqrt();
        let v = BodyVelocity {
            v: Vector::new(-0.4, 0.3),
            omega: 0.5,
        };
        let xi0 = Vector::new(1e-4, -2e-4);
        let hertz = law(10.0, 0.1, 100.0);
        let (f, xi) = hertz.force(&g, &v, &BodyVelocity::FIXED, xi0, 1e-3, true);
        let hooke = crate::HookeHistory::from_params(*hertz.params()).unwrap();
        let (h, hxi) = hooke.force(&g, &v, &BodyVelocity::FIXED, xi0, 1e-3, true);
        assert!(!f.sliding && !h.sliding);
        assert!((f.normal - p * h.normal).abs() < 1e-9 * h.normal.abs());
        assert!((f.tangential - h.tangential * p).norm() < 1e-9 * h.tangential.norm());
        assert_eq!(xi, hxi);
        // Sliding: capped at μ|F_n|, and the new displacement gives exactly the capped force.
        let slide = law(10.0, 0.1, 0.05);
        let fast = BodyVelocity {
            v: Vector::new(-4.0, 3.0),
            omega: 5.0,
        };
        let (f, xi) = slide.force(&g, &fast, &BodyVelocity::FIXED, xi0 * 100.0, 1e-3, true);
        assert!(f.sliding);
        assert!((f.tangential.norm() - 0.05 * f.normal.abs()).abs() < 1e-9 * f.normal.abs());
        let v_rel = fast.at(g.arm_i);
        let v_t = v_rel - g.normal * v_rel.dot(&g.normal);
        let again = -(xi * (5e4 * 2.0 / 7.0) + v_t * (0.1 * 0.5)) * p;
        assert!((again - f.tangential).norm() < 1e-9 * f.tangential.norm());
    }

    /// The resolution's overlap and contact time are those of the undamped head-on contact,
    /// integrated with a fine velocity Verlet.
    #[test]
    fn resolution_is_the_head_on_contact() {
        let l = law(0.0, 0.0, 1.0);
        let pair = Pair {
            m_eff: 0.5,
            r_eff: 0.25,
            inv_m_t: 6.0,
        };
        let v0 = 10.0;
        let r = l.resolution(&pair, v0);
        let k = 5e4 * 0.5;
        let (mut d, mut v, dt) = (0.0f64, v0, 1e-7);
        let (mut t, mut max) = (0.0, 0.0f64);
        let acc = |d: f64| -k * d.max(0.0).powf(1.5) / 0.5;
        let mut a = acc(d);
        loop {
            v += 0.5 * dt * a;
            d += dt * v;
            a = acc(d);
            v += 0.5 * dt * a;
            t += dt;
            max = max.max(d);
            if d <= 0.0 {
                break;
            }
        }
        assert!(
            (max - r.max_overlap).abs() < 1e-6 * max,
            "{max} vs {}",
            r.max_overlap
        );
        assert!(
            (t - r.contact_time).abs() < 1e-5 * t,
            "{t} vs {}",
            r.contact_time
        );
        assert!(r.critical_gamma_n.is_none() && r.tangential_frequency.is_some());
    }

    /// Without a tangential spring the law is refused; the material constructor round-trips.
    #[test]
    fn parameters_and_round_trips() {
        assert!(HertzHistory::from_params(ContactLaw::paper(10.0).unwrap()).is_err());
        for (g, nu) in [(1e4, 0.0), (3e4, 0.3), (7.7e5, -0.5), (1.0, 0.49)] {
            let law = HertzHistory::from_material(g, nu, 10.0, 0.1, 1.0, false).unwrap();
            let (g2, nu2) = law.material().unwrap();
            assert!(
                (g2 - g).abs() < 1e-12 * g && (nu2 - nu).abs() < 1e-12,
                "{g} {nu}: {g2} {nu2}"
            );
        }
        assert!(HertzHistory::from_material(1e4, 1.0, 10.0, 0.1, 1.0, false).is_err());
        // κ_t ≥ 2κ is no material (ν ≤ −1): no answer rather than a meaningless one.
        let normal = crate::NormalLaw::new(5e4, 10.0, false).unwrap();
        let stiff = HertzHistory::new(normal, 0.1, 1.0, 1e5).unwrap();
        assert_eq!(stiff.material(), None);
    }
}
