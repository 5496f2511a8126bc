//! The dilute-stream force on the tilted ellipse by quadrature.
//!
//! Parametrisation: local eccentric anomaly `t`, boundary point `R(φ)(a cos t, b sin t)`. Then
//! `n̂ ds = N(t) dt` with `N(t) = R(φ)(b cos t, a sin t)` and `s(t) = |N(t)| = ds/dt`, so
//!
//! ```text
//! F = −(1 + e) ρ U² ∫_{t_D}^{t_C} (N_x/s)² N dt.
//! ```
//!
//! The integrand is analytic on `[t_D, t_C]` (the front arc; `N_x = 0` at both ends), so the
//! quadrature converges exponentially. Splitting at `t_A` gives the AD and AC contributions.
//!
//! **Enlarged obstacle** (the paper's "finite grain size" remark): a disk of diameter `d`
//! touches the ellipse when its centre reaches the curve parallel to the ellipse at distance
//! `r = d/2`. That curve has the same normals, and its arc element is
//! `ds' = ds + r dθ = (s + r ab/s²) dt`, so its force is the integral above with the weight
//! `1 + r ab/s³`. Since the extra term is `r ∫ n_x² n̂ dθ` over `θ ∈ [π/2, 3π/2]`, enlarging adds
//! exactly the drag of a circle of radius `d/2`, `(4/3)(1+e)ρU²(d/2)`, and leaves the lift
//! unchanged; the tests check the quadrature reproduces both facts.

use crate::quadrature::integrate;
use crate::TheoryError;
use granlift_geom::{Ellipse, ExtremalPoints, Point};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The obstacle: major semi-axis `a`, aspect ratio `k = b/a`, tilt `phi` (radians).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Obstacle {
    /// Major semi-axis, in `(0, 10⁶]`.
    pub a: f64,
    /// Aspect ratio `b/a ∈ (0, 1]`.
    pub k: f64,
    /// Tilt of the major axis from `+x` (radians), `|φ| ≤ 1000`.
    pub phi: f64,
}

/// The largest semi-axis the quadrature is evaluated for (its integrand has `a³` terms).
pub const MAX_A: f64 = 1e6;
/// The paper's grid of tilts, φ = −π/2 + jπ/20 for j = 0, …, 10 (its Fig. 2 and its study).
pub fn paper_phis() -> Vec<f64> {
    (0..=10).map(|i| -PI / 2.0 + i as f64 * PI / 20.0).collect()
}

/// The largest |φ|: beyond it the argument of sin and cos has lost the digits of φ mod 2π
/// (an error of |φ|·10⁻¹⁶ rad); the force is π-periodic in φ, so reduce it first.
pub const MAX_PHI: f64 = 1000.0;

/// `Ok` when `value` is finite and `ok`; else the typed error naming the input and its range.
pub(crate) fn in_range(
    name: &'static str,
    value: f64,
    ok: bool,
    expected: &'static str,
) -> Result<(), TheoryError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(TheoryError::OutOfRange {
            name,
            value,
            expected,
        })
    }
}

impl Obstacle {
    pub(crate) fn validate(&self) -> Result<(), TheoryError> {
        in_range("a", self.a, self.a > 0.0 && self.a <= MAX_A, "in (0, 1e6]")?;
        in_range("k", self.k, self.k > 0.0 && self.k <= 1.0, "in (0, 1]")?;
        in_range(
            "phi",
            self.phi,
            self.phi.abs() <= MAX_PHI,
            "in [-1000, 1000] (the force is pi-periodic in phi: reduce it)",
        )
    }
}

/// The incoming stream and its collisions with the obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Stream {
    /// Area fraction ν of the incoming stream.
    pub nu: f64,
    /// Stream speed `U` (along `+x`).
    pub u: f64,
    /// Grain mass.
    pub m: f64,
    /// Grain diameter.
    pub d: f64,
    /// Grain–obstacle normal restitution.
    pub e: f64,
}

impl Stream {
    /// The paper's Fig. 2 stream: ν = 0.196, U = 10, m = d = 1, e = 0.952.
    pub const PAPER_FIG2: Self = Self {
        nu: 0.196,
        u: 10.0,
        m: 1.0,
        d: 1.0,
        e: 0.952,
    };

    /// Mass density `ρ = 4 m ν/(π d²)`.
    pub fn density(&self) -> f64 {
        4.0 * self.m * self.nu / (PI * self.d * self.d)
    }

    /// The force scale `(1 + e) ρ U²`.
    pub fn pressure(&self) -> f64 {
        (1.0 + self.e) * self.density() * self.u * self.u
    }

    pub(crate) fn validate(&self) -> Result<(), TheoryError> {
        // No stream of disks is denser than their hexagonal packing, π/(2√3) ≈ 0.9069.
        in_range(
            "nu",
            self.nu,
            (0.0..PI / (2.0 * 3f64.sqrt())).contains(&self.nu),
            "an area fraction in [0, π/(2√3) ≈ 0.9069), the densest packing of disks",
        )?;
        in_range("u", self.u, self.u > 0.0, "> 0: the stream moves along +x")?;
        in_range("m", self.m, self.m > 0.0, "> 0")?;
        in_range("d", self.d, self.d > 0.0, "> 0")?;
        in_range("e", self.e, (0.0..=1.0).contains(&self.e), "in [0, 1]")?;
        // The forces are of order ρU² a with a ≤ 1e6, and their quadratures multiply that by
        // factors of order one: a flux beyond 1e290 would overflow them (to an infinite or
        // NaN force) rather than give a number.
        const MAX_FLUX: f64 = 1e290;
        let flux = 4.0 * self.nu * self.m * self.u * self.u / (PI * self.d * self.d);
        if flux.is_finite() && flux <= MAX_FLUX {
            Ok(())
        } else {
            Err(TheoryError::Flux {
                flux,
                max: MAX_FLUX,
            })
        }
    }
}

/// The dilute-stream force on the obstacle (the signs of docs/conventions.md: lift along `+y`, drag along `+x`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DiluteForce {
    /// Lift, `F_y`.
    pub lift: f64,
    /// Drag, `F_x`.
    pub drag: f64,
    /// Contribution of arc AD to the lift (negative: pushes down).
    pub lift_ad: f64,
    /// Contribution of arc AC to the lift (positive: pushes up).
    pub lift_ac: f64,
    /// Contribution of arc AD to the drag.
    pub drag_ad: f64,
    /// Contribution of arc AC to the drag.
    pub drag_ac: f64,
    /// Extremal points A, B, C, D of the obstacle centred at the origin.
    pub points: ExtremalPoints,
}

/// Relative tolerance of the quadrature (the results are accurate to ~1e-12 relative).
const REL_TOL: f64 = 1e-13;

/// The force `F = −(1+e)ρU² ∫ n_x² n̂ ds` on the front of the obstacle, centred at the origin.
/// `offset` is the distance of the parallel curve that grain centres hit: 0 for the paper's
/// point-grain theory, `d/2` for the enlarged obstacle.
///
/// ```
/// use granlift_theory::{dilute_force, Obstacle, Stream};
/// let s = Stream::PAPER_FIG2;
/// let circle = dilute_force(&Obstacle { a: 10.0, k: 1.0, phi: 0.3 }, &s, 0.0).unwrap();
/// let want = 4.0 / 3.0 * s.pressure() * 10.0;
/// assert!((circle.drag - want).abs() < 1e-10 * want);
/// assert!(circle.lift.abs() < 1e-10 * want);
/// ```
pub fn dilute_force(
    obstacle: &Obstacle,
    stream: &Stream,
    offset: f64,
) -> Result<DiluteForce, TheoryError> {
    stream.validate()?;
    obstacle.validate()?;
    if !(offset.is_finite() && offset >= 0.0) {
        return Err(TheoryError::OutOfRange {
            name: "offset",
            value: offset,
            expected: ">= 0",
        });
    }
    let e = Ellipse::from_aspect(obstacle.a, obstacle.k, Point::origin(), obstacle.phi)?;
    Ok(force_on(&e, stream, offset))
}

/// [`dilute_force`] for an ellipse already built (placed anywhere: the force does not depend
/// on where its centre is; [`DiluteForce::points`] are those of the same ellipse centred at the
/// origin). The stream and the offset are validated as by [`dilute_force`]; the ellipse is
/// checked against the same ranges (`a ≤ 10⁶`, `|φ| ≤ 1000`). An ellipse built by
/// `Ellipse::from_aspect(a, k, centre, φ)` gives the bits of `dilute_force` for
/// `Obstacle { a, k, phi: φ }`.
///
/// ```
/// use granlift_geom::{Ellipse, Point};
/// use granlift_theory::{dilute_force, dilute_force_on, Obstacle, Stream};
/// let s = Stream::PAPER_FIG2;
/// let e = Ellipse::from_aspect(10.0, 0.5, Point::new(50.0, 50.0), -0.7).unwrap();
/// let here = dilute_force_on(&e, &s, 0.0).unwrap();
/// let there = dilute_force(&Obstacle { a: 10.0, k: 0.5, phi: -0.7 }, &s, 0.0).unwrap();
/// assert_eq!(here, there);
/// ```
pub fn dilute_force_on(
    ellipse: &Ellipse,
    stream: &Stream,
    offset: f64,
) -> Result<DiluteForce, TheoryError> {
    stream.validate()?;
    Obstacle {
        a: ellipse.a(),
        k: ellipse.k(),
        phi: ellipse.phi(),
    }
    .validate()?;
    if !(offset.is_finite() && offset >= 0.0) {
        return Err(TheoryError::OutOfRange {
            name: "offset",
            value: offset,
            expected: ">= 0",
        });
    }
    let e = Ellipse::new(ellipse.a(), ellipse.b(), Point::origin(), ellipse.phi())?;
    Ok(force_on(&e, stream, offset))
}

/// The quadrature of [`dilute_force`] for a validated ellipse centred at the origin.
fn force_on(e: &Ellipse, stream: &Stream, offset: f64) -> DiluteForce {
    let (a, b) = (e.a(), e.b());
    let (sp, cp) = e.phi().sin_cos();
    let integrand = |t: f64| {
        let (st, ct) = t.sin_cos();
        let (lx, ly) = (b * ct, a * st);
        let nx = cp * lx - sp * ly;
        let ny = sp * lx + cp * ly;
        let s2 = lx * lx + ly * ly;
        let w = (nx * nx / s2) * (1.0 + offset * a * b / (s2 * s2.sqrt()));
        [w * nx, w * ny]
    };
    let (t_a, _, t_c, t_d) = e.extremal_t();
    let scale = stream.pressure();
    let part = |lo: f64, hi: f64| {
        let (v, _) = integrate(integrand, lo, hi, REL_TOL, 1e-300, 100_000);
        [-scale * v[0], -scale * v[1]]
    };
    let ad = part(t_d, t_a);
    let ac = part(t_a, t_c);
    DiluteForce {
        lift: ad[1] + ac[1],
        drag: ad[0] + ac[0],
        lift_ad: ad[1],
        lift_ac: ac[1],
        drag_ad: ad[0],
        drag_ac: ac[0],
        points: e.extremal_points(),
    }
}

/// The same force integrated over the normal angle θ ∈ [π/2, 3π/2] with the radius of curvature
/// `ds/dθ = a²b²/(a² cos²θ' + b² sin²θ')^{3/2} + offset`, θ' = θ − φ: an independent
/// parametrisation, used by the tests as a cross-check. Returns `(lift, drag)`.
pub fn dilute_force_by_theta(
    obstacle: &Obstacle,
    stream: &Stream,
    offset: f64,
) -> Result<(f64, f64), TheoryError> {
    stream.validate()?;
    obstacle.validate()?;
    let e = Ellipse::from_aspect(obstacle.a, obstacle.k, Point::origin(), obstacle.phi)?;
    let (a2, b2) = (e.a() * e.a(), e.b() * e.b());
    let f = |th: f64| {
        let (s, c) = th.sin_cos();
        let (sl, cl) = (th - obstacle.phi).sin_cos();
        let rc = a2 * b2 / (a2 * cl * cl + b2 * sl * sl).powf(1.5) + offset;
        [c * c * c * rc, c * c * s * rc]
    };
    let (v, _) = integrate(f, 0.5 * PI, 1.5 * PI, REL_TOL, 1e-300, 100_000);
    let p = stream.pressure();
    Ok((-p * v[1], -p * v[0]))
}

#[cfg(test)]
mod tests {
    use super::*;

    const S: Stream = Stream::PAPER_FIG2;

    fn grid() -> impl Iterator<Item = f64> {
        paper_phis().into_iter()
    }

    #[test]
    fn circle_closed_form_and_zero_lift() {
        for r in [0.5, 5.0, 10.0, 40.0] {
            for phi in grid() {
                let f = dilute_force(&Obstacle { a: r, k: 1.0, phi }, &S, 0.0).unwrap();
                let want = 4.0 / 3.0 * S.pressure() * r;
                assert!((f.drag - want).abs() < 1e-11 * want, "{r} {phi}");
                assert!(f.lift.abs() < 1e-11 * want);
            }
        }
    }

    #[test]
    fn symmetric_orientations_have_zero_lift_and_mirror_is_odd() {
        for k in [0.8, 0.5, 0.2, 0.02] {
            let o = |phi| Obstacle { a: 10.0, k, phi };
            let scale = S.pressure() * 10.0;
            for phi in [0.0, -PI / 2.0, PI / 2.0] {
                assert!(dilute_force(&o(phi), &S, 0.0).unwrap().lift.abs() < 1e-11 * scale);
            }
            for phi in grid() {
                let l1 = dilute_force(&o(phi), &S, 0.0).unwrap().lift;
                let l2 = dilute_force(&o(-phi), &S, 0.0).unwrap().lift;
                assert!((l1 + l2).abs() < 1e-11 * scale, "{k} {phi}");
                // docs/conventions.md: with these conventions the lift is positive on (−π/2, 0).
                if phi > -PI / 2.0 + 1e-9 && phi < -1e-9 {
                    assert!(l1 > 0.0, "k={k} phi={phi} lift={l1}");
                }
            }
        }
    }

    /// A flat plate of length 2a at tilt φ: F = 2a (1+e)ρU² sin²φ (|sin φ|, cos φ) for φ ≤ 0.
    #[test]
    fn flat_plate_limit() {
        for k in [1e-4, 1e-6] {
            for phi in grid() {
                let f = dilute_force(&Obstacle { a: 10.0, k, phi }, &S, 0.0).unwrap();
                let p = 2.0 * 10.0 * S.pressure() * phi.sin().powi(2);
                let (lift, drag) = (p * phi.cos(), p * phi.sin().abs());
                // The rounded ends of the ellipse add O(k a) to the plate's force.
                let tol = 4.0 * k * 10.0 * S.pressure();
                assert!(
                    (f.lift - lift).abs() < tol,
                    "k={k} phi={phi}: {} vs {lift}",
                    f.lift
                );
                assert!(
                    (f.drag - drag).abs() < tol,
                    "k={k} phi={phi}: {} vs {drag}",
                    f.drag
                );
            }
        }
    }

    #[test]
    fn two_parametrisations_agree() {
        for k in [1.0, 0.8, 0.5, 0.2, 0.05] {
            for phi in grid().chain([0.3, 1.2, 2.9]) {
                for offset in [0.0, 0.5] {
                    let o = Obstacle { a: 10.0, k, phi };
                    let f = dilute_force(&o, &S, offset).unwrap();
                    let (l, d) = dilute_force_by_theta(&o, &S, offset).unwrap();
                    let scale = f.drag.abs();
                    assert!(
                        (f.lift - l).abs() < 1e-10 * scale,
                        "{k} {phi}: {} vs {l}",
                        f.lift
                    );
                    assert!(
                        (f.drag - d).abs() < 1e-10 * scale,
                        "{k} {phi}: {} vs {d}",
                        f.drag
                    );
                }
            }
        }
    }

    #[test]
    fn enlarging_adds_a_circles_drag_and_no_lift() {
        for k in [1.0, 0.8, 0.2] {
            for phi in grid() {
                let o = Obstacle { a: 10.0, k, phi };
                let f0 = dilute_force(&o, &S, 0.0).unwrap();
                let f1 = dilute_force(&o, &S, 0.5).unwrap();
                let extra = 4.0 / 3.0 * S.pressure() * 0.5;
                assert!((f1.drag - f0.drag - extra).abs() < 1e-10 * f1.drag);
                assert!((f1.lift - f0.lift).abs() < 1e-10 * f1.drag);
            }
        }
    }

    #[test]
    fn arcs_split_the_total_and_have_the_paper_signs() {
        for phi in grid() {
            let f = dilute_force(
                &Obstacle {
                    a: 10.0,
                    k: 0.5,
                    phi,
                },
                &S,
                0.0,
            )
            .unwrap();
            assert!((f.lift_ad + f.lift_ac - f.lift).abs() < 1e-12 * f.drag);
            assert!(f.lift_ad <= 0.0 && f.lift_ac >= 0.0, "{phi}");
        }
    }

    #[test]
    fn rejects_bad_input() {
        let o = Obstacle {
            a: 10.0,
            k: 0.8,
            phi: 0.0,
        };
        assert!(dilute_force(&o, &Stream { e: 1.5, ..S }, 0.0).is_err());
        assert!(dilute_force(&Obstacle { k: 1.5, ..o }, &S, 0.0).is_err());
        assert!(dilute_force(&o, &S, -1.0).is_err());
        assert!(dilute_force(&o, &Stream { nu: f64::NAN, ..S }, 0.0).is_err());
        // A momentum flux that would overflow the forces is refused; the largest accepted
        // gives finite ones.
        for s in [
            Stream { u: 1e160, ..S },
            Stream { d: 1e-160, ..S },
            Stream { m: f64::MAX, ..S },
        ] {
            let err = dilute_force(&o, &s, 0.5).unwrap_err();
            assert!(matches!(err, crate::TheoryError::Flux { .. }), "{err}");
        }
        let edge = Stream {
            u: (1e290 * PI / (4.0 * S.nu)).sqrt() * 0.999,
            ..S
        };
        let f = dilute_force(&Obstacle { a: 1e6, ..o }, &edge, 0.5).unwrap();
        assert!(f.lift.is_finite() && f.drag.is_finite());
    }
}
