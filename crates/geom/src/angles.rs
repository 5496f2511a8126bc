//! The θ–α mapping: the outward-normal angle θ of the boundary point seen from the centre at
//! polar angle α, and its inverse (paper eq. `theta_alpha_rel`).
//!
//! In the local frame (α' = α − φ, θ' = θ − φ) the boundary point at polar angle α' is
//! `r (cos α', sin α')` and the outward normal is along the gradient `(x'/a², y'/b²)`, so
//!
//! ```text
//! tan θ' = (a²/b²) tan α',     θ' = atan2(a² sin α', b² cos α'),     α' = atan2(b² sin θ', a² cos θ').
//! ```
//!
//! The paper writes the same relation in global terms,
//! `tan θ = (1/tan α_A) (tan α_A − tan α)/(tan α_D − tan α)`, with `tan α_A = C₃/(2C₂)`,
//! `tan α_D = 2C₁/C₃`. Evaluated literally, that expression is `−tan θ` in granlift's convention (docs/conventions.md)
//! (its θ is measured in the mirror image of the frame used here, where the paper's stream
//! moves along `−x`); [`paper_tan_theta`] returns the literal expression and the tests pin the
//! sign.

use crate::Ellipse;
use std::f64::consts::PI;

/// Wraps an angle to `(−π, π]`.
#[inline]
pub fn wrap_pi(x: f64) -> f64 {
    let r = crate::extremal::wrap_tau(x + PI) - PI;
    if r <= -PI {
        r + 2.0 * PI
    } else {
        r
    }
}

/// θ(α): the outward-normal angle at the boundary point of polar angle `alpha`, in `(−π, π]`.
///
/// ```
/// use granlift_geom::{theta_of_alpha, Ellipse, Point};
/// let e = Ellipse::new(2.0, 1.0, Point::origin(), 0.0).unwrap();
/// // On the axes the normal is radial.
/// assert!((theta_of_alpha(&e, 0.0)).abs() < 1e-15);
/// // At α = 45° on a 2:1 ellipse, tan θ = 4.
/// assert!((theta_of_alpha(&e, std::f64::consts::FRAC_PI_4) - 4f64.atan()).abs() < 1e-15);
/// ```
pub fn theta_of_alpha(e: &Ellipse, alpha: f64) -> f64 {
    let al = alpha - e.phi();
    let (s, c) = al.sin_cos();
    wrap_pi((e.a() * e.a() * s).atan2(e.b() * e.b() * c) + e.phi())
}

/// α(θ): the polar angle of the boundary point whose outward normal has angle `theta`, in `(−π, π]`.
pub fn alpha_of_theta(e: &Ellipse, theta: f64) -> f64 {
    let tl = theta - e.phi();
    let (s, c) = tl.sin_cos();
    wrap_pi((e.b() * e.b() * s).atan2(e.a() * e.a() * c) + e.phi())
}

/// The paper's eq. `theta_alpha_rel` evaluated literally:
/// `(1/tan α_A) (tan α_A − tan α)/(tan α_D − tan α)`. It equals `−tan θ(α)` (see the module doc).
/// Undefined (infinite or NaN) where the paper's form divides by zero, e.g. at `φ = 0`.
pub fn paper_tan_theta(e: &Ellipse, alpha: f64) -> f64 {
    let (c1, c2, c3) = e.global_coefficients();
    let tan_a = c3 / (2.0 * c2);
    let tan_d = 2.0 * c1 / c3;
    let t = alpha.tan();
    (tan_a - t) / (tan_a * (tan_d - t))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Point, Vector};

    fn ellipses() -> Vec<Ellipse> {
        let mut v = Vec::new();
        for &k in &[1.0, 0.8, 0.5, 0.2, 0.02] {
            for i in 0..=12 {
                let phi = -PI / 2.0 + i as f64 * PI / 12.0 + 0.01;
                v.push(Ellipse::from_aspect(7.0, k, Point::new(1.0, 2.0), phi).unwrap());
            }
        }
        v
    }

    /// Independent numerics: the normal from a central finite difference of the implicit
    /// function at the boundary point found by bisection along the ray of angle α.
    #[test]
    fn theta_matches_numerical_gradient() {
        for e in ellipses() {
            for j in 0..72 {
                let alpha = -PI + (j as f64 + 0.37) * PI / 36.0;
                let dir = Vector::new(alpha.cos(), alpha.sin());
                let (mut lo, mut hi) = (0.0, 2.0 * e.a());
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if e.contains(e.centre() + dir * mid) {
                        lo = mid
                    } else {
                        hi = mid
                    }
                }
                let p = e.centre() + dir * lo;
                let h = 1e-6 * e.a();
                let gx = e.implicit(p + Vector::new(h, 0.0)) - e.implicit(p - Vector::new(h, 0.0));
                let gy = e.implicit(p + Vector::new(0.0, h)) - e.implicit(p - Vector::new(0.0, h));
                let theta_num = gy.atan2(gx);
                let err = wrap_pi(theta_of_alpha(&e, alpha) - theta_num).abs();
                assert!(err < 1e-7, "{e:?} alpha={alpha} err={err}");
            }
        }
    }

    #[test]
    fn inverse_round_trips() {
        for e in ellipses() {
            for j in 0..100 {
                let alpha = -PI + (j as f64 + 0.5) * PI / 50.0;
                let back = alpha_of_theta(&e, theta_of_alpha(&e, alpha));
                // The mapping's condition number is up to (a/b)².
                let tol = 1e-14 * (e.a() / e.b()).powi(2) + 1e-14;
                assert!(wrap_pi(back - alpha).abs() < tol, "{e:?} {alpha}");
            }
        }
    }

    #[test]
    fn paper_form_is_minus_tan_theta() {
        for e in ellipses() {
            if e.k() == 1.0 {
                continue; // C₃ = 0: the paper's form is 0/0.
            }
            for j in 0..60 {
                let alpha = -PI + (j as f64 + 0.5) * PI / 30.0;
                let want = -theta_of_alpha(&e, alpha).tan();
                let got = paper_tan_theta(&e, alpha);
                if want.abs() < 1e6 {
                    assert!(
                        (got - want).abs() <= 1e-8 * (1.0 + want.abs()),
                        "{e:?} alpha={alpha} got={got} want={want}"
                    );
                }
            }
        }
    }
}
