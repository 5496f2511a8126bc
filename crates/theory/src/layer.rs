//! The layer model: the force on the tilted ellipse when the grains pile up into a dense, slow
//! layer on its upstream face (docs/theory.md, "Layer model").
//!
//! Grain centres move on the curve parallel to the ellipse at distance `r = d/2`. From the
//! stagnation point A (outward normal `−x̂`) a layer flows along each arc, AD and AC. At arc
//! length `s` from A, with outward normal `n̂`, incidence `q = −n_x > 0`, flow tangent `t̂`
//! (pointing away from A, `t_x ≥ 0`) and curvature `κ`, the stream first crosses the compressed
//! region in front of the body (area fraction `ν_l`, density ratio `ε = ν/ν_l`), which lowers
//! its normal momentum flux to `ρU²q²(1 − ε/2)` (modified Newtonian theory behind a strong
//! shock); then a fraction `χ` of the grains strikes the wall and escapes with restitution `e`
//! (the dilute picture: through the incoming stream, or through a layer too thin to hold
//! them) and the rest joins the layer, depositing its normal momentum and
//! keeping its tangential momentum (the Newtonian, fully inelastic limit). The layer's mass
//! flux `ṁ` (which the force does not need) and tangential momentum flux `M` obey
//!
//! ```text
//! dṁ/ds = ρ U q (1 − χ),
//! dM/ds = ρ U² q t_x (1 − χ) − μ p,                        (Coulomb friction on the wall)
//! p     = ρ U² q² (1 − ε/2 + e χ) − λ M κ,                 (Newton–Busemann, fraction λ)
//! χ     = 1 − (1 − χ_s)(1 − χ_h),
//! χ_s   = exp(−c (1 − e_g²) n d (1 + e) q L_rem / t_x),   (escape through the stream)
//! χ_h   = exp(−c_h ṁ*² / (ρ_d M* d)),                      (escape through a thin layer)
//! ```
//!
//! with `n = 4ν/(πd²)` the stream's number density, `L_rem` the arc length left to the end of
//! the front arc, `e_g` the grain–grain restitution, `ṁ* = ∫ρUq ds` and
//! `M* = ∫ρU²q t_x ds` the mass and tangential momentum fluxes the layer would carry if every
//! grain joined it (`ṁ*²/(ρ_d M*)`, `ρ_d = 4m/(πd²)`, its thickness packed solid; `2νR` at a
//! stagnation point of radius of curvature `R`), and `λ`, `c`, `ν_l`, `c_h` the model's
//! constants ([`LayerConstants`]). The wall feels `−p n̂ + μ p t̂` per unit length. Where `p` would turn
//! negative the layer separates and the wall beyond is shielded (`p = 0`). `ν → 0` gives
//! `χ = 1`, `ε = 0`, `M = 0`: the dilute theory of [`crate::dilute`] for the enlarged
//! obstacle (so does `e_g = 1` without the compression and the thin-layer escape,
//! [`LayerConstants::THIN_LAYER`]); `χ = 0`, `ε = 0`,
//! `λ = 1`, `μ = 0` is classical Newton–Busemann theory, whose closed form for the circle the
//! tests check (with `ε` too).
//!
//! Numerics: each arc is integrated from A by the classical fourth-order Runge–Kutta method on
//! fixed steps in `w`, `tan t = √k tan w` (`t` the eccentric anomaly), which places steps at
//! the ends of a slender ellipse; lift-off, landing and the friction
//! law's switches are located inside their step (Illinois regula falsi) and the step split
//! there; the arc length comes in closed form (Carlson's `R_F`, `R_D`), `s`, `ṁ*`, `M*` (functions
//! of the geometry alone) by quadrature at the nodes; nothing is allocated.
//! The tests check the result against the closed forms (circle, flat plate), against an
//! independent march in the normal angle θ and against the march on many more steps.

use crate::dilute::in_range;
use crate::{Obstacle, Stream, TheoryError};
use granlift_geom::{Ellipse, ExtremalPoints, Point};
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};

/// The constants of the layer model (docs/theory.md says how they were chosen and fitted).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LayerConstants {
    /// `λ ∈ [0, 1]`: the fraction of the Newton–Busemann centrifugal term kept (0: Newtonian,
    /// 1: Newton–Busemann).
    pub centrifugal: f64,
    /// `c ≥ 0`: the coefficient of the rebounding grains' escape through the stream; `None`:
    /// none escapes that way (`χ_s = 0`).
    pub escape: Option<f64>,
    /// `ν_l ∈ (0, 1]`: the area fraction of the compressed region the stream crosses before
    /// it reaches the wall or the layer. Its density ratio `ε = ν/ν_l` lowers the incoming
    /// normal momentum flux to `ρU²q²(1 − ε/2)` (modified Newtonian theory behind a strong
    /// shock); `None`: infinite compression (`ε = 0`, the flux `ρU²q²`).
    #[serde(default)]
    pub packing: Option<f64>,
    /// `c_h ≥ 0`: the thin-layer escape coefficient. Where the layer the incoming grains would
    /// form is thin, `h₁ = ṁ*²/(ρ_d M*)` (the thickness at solid packing of the incoming mass
    /// flux `ṁ*` moving at `M*/ṁ*`, `ρ_d = 4m/(πd²)`), a grain rebounds as from the bare wall:
    /// a fraction `exp(−c_h h₁/d)` escapes, besides those the stream lets through; `None`: no
    /// such escape.
    #[serde(default)]
    pub thin: Option<f64>,
}

impl LayerConstants {
    /// The constants of the model (docs/theory.md, "Layer model: fit"): `λ = 0.35`, `c = 4`
    /// and `c_h = 1.5` fitted on the a = 10 series of the quick preset, `ν_l = 0.82` the random
    /// close packing of disks (not fitted).
    pub const FITTED: Self = Self {
        centrifugal: 0.35,
        escape: Some(4.0),
        packing: Some(RANDOM_CLOSE_PACKING),
        thin: Some(1.5),
    };
    /// The first fit, without the shock's compression and the thin-layer escape (`λ = 0.6`,
    /// `c = 4`, `ν_l` infinite, no `c_h`): docs/theory.md compares both.
    pub const THIN_LAYER: Self = Self {
        centrifugal: 0.6,
        escape: Some(4.0),
        packing: None,
        thin: None,
    };
    /// Classical Newton–Busemann thin-shock-layer theory: `λ = 1`, no escape.
    pub const NEWTON_BUSEMANN: Self = Self {
        centrifugal: 1.0,
        escape: None,
        packing: None,
        thin: None,
    };
    /// Newtonian impact theory: `λ = 0`, no escape (pressure `ρU²q²`).
    pub const NEWTONIAN: Self = Self {
        centrifugal: 0.0,
        escape: None,
        packing: None,
        thin: None,
    };
}

/// The area fraction of randomly close-packed equal disks, `ν_l` of [`LayerConstants::FITTED`].
pub const RANDOM_CLOSE_PACKING: f64 = 0.82;

/// What the layer model needs besides the dilute theory's [`Stream`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Layer {
    /// Grain–grain normal restitution `e_g ∈ [0, 1]`.
    pub e_grains: f64,
    /// Coulomb friction coefficient `μ ≥ 0` of the layer sliding on the wall (see
    /// [`wall_friction`] for the contact law's effective value).
    pub mu: f64,
    /// The model's constants.
    pub constants: LayerConstants,
}

impl Layer {
    /// The paper's standard grains (`e_g = 0.952`, friction negligible) with the fitted constants.
    pub const PAPER: Self = Self {
        e_grains: 0.952,
        mu: 0.0,
        constants: LayerConstants::FITTED,
    };

    fn validate(&self, stream: &Stream) -> Result<(), TheoryError> {
        if let Some(nl) = self.constants.packing {
            in_range("packing", nl, nl > 0.0 && nl <= 1.0, "in (0, 1]")?;
            if stream.nu >= nl {
                return Err(TheoryError::AbovePacking {
                    nu: stream.nu,
                    packing: nl,
                });
            }
        }
        in_range(
            "e_grains",
            self.e_grains,
            (0.0..=1.0).contains(&self.e_grains),
            "in [0, 1]",
        )?;
        in_range("mu", self.mu, self.mu >= 0.0, ">= 0")?;
        let lam = self.constants.centrifugal;
        in_range("centrifugal", lam, (0.0..=1.0).contains(&lam), "in [0, 1]")?;
        if let Some(c) = self.constants.escape {
            in_range("escape", c, c >= 0.0, ">= 0")?;
        }
        if let Some(c) = self.constants.thin {
            in_range("thin", c, c >= 0.0, ">= 0")?;
        }
        Ok(())
    }
}

/// The effective Coulomb coefficient of a sliding layer under the contact law
/// `F_t = −min(γ_t m_eff |v_t|, μ |F_n|)`: a contact's normal force is of order `√(κ m) v`, its
/// viscous tangential force `γ_t m v`, so the Coulomb cap is reached when `γ_t √(m/κ) > μ`.
/// Returns `min(μ, γ_t √(m/κ))` (docs/theory.md).
///
/// ```
/// use granlift_theory::wall_friction;
/// assert_eq!(wall_friction(0.1, 5000.0, 50000.0, 1.0), 0.1); // the paper's friction variant
/// assert!(wall_friction(1.0, 0.1, 50000.0, 1.0) < 1e-3); // its standard set: negligible
/// ```
pub fn wall_friction(mu: f64, gamma_t: f64, kappa: f64, m: f64) -> f64 {
    mu.min(gamma_t * (m / kappa).sqrt())
}

/// The layer model's force on the obstacle (signs of docs/conventions.md).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LayerForce {
    /// Lift, `F_y`.
    pub lift: f64,
    /// Drag, `F_x`.
    pub drag: f64,
    /// Contribution of arc AD to the lift.
    pub lift_ad: f64,
    /// Contribution of arc AC to the lift.
    pub lift_ac: f64,
    /// Contribution of arc AD to the drag.
    pub drag_ad: f64,
    /// Contribution of arc AC to the drag.
    pub drag_ac: f64,
    /// Normal angle θ (radians, from +x) where the layer leaves arc AD; `None`: it reaches D.
    pub separation_ad: Option<f64>,
    /// Normal angle θ where the layer leaves arc AC; `None`: it reaches C.
    pub separation_ac: Option<f64>,
    /// Extremal points A, B, C, D of the obstacle (not enlarged) centred at the origin.
    pub points: ExtremalPoints,
}

/// Runge–Kutta steps per arc: 8/k, at least 20. The ends of a slender ellipse hold its
/// curvature, and the march's error, fourth order, grows there as k falls; with this rule it is
/// at most 5.1·10⁻⁷ of the drag at k = 0.8, 6.4·10⁻⁷ at k = 0.5 and 3.4·10⁻⁷ at k = 0.2 at the
/// paper's stream (the `convergence` test measures it: docs/theory.md), below the 10⁻⁶ the
/// physics needs (the model's own error is percents). The tests of the closed forms march on
/// far more steps.
fn steps(k: f64) -> usize {
    (8.0 / k).clamp(20.0, 1e6) as usize
}

/// The layer model's force on the obstacle, centred at the origin: grain centres on the
/// parallel curve at `d/2` (module docs).
///
/// ```
/// use granlift_theory::{dilute_force, layer_force, Layer, Obstacle, Stream};
/// let o = Obstacle { a: 10.0, k: 0.8, phi: -0.785 };
/// let s = Stream::PAPER_FIG2;
/// let layer = layer_force(&o, &s, &Layer::PAPER).unwrap();
/// let dilute = dilute_force(&o, &s, 0.5).unwrap();
/// assert!(layer.lift > 0.0 && layer.lift < 0.6 * dilute.lift);
/// // A vanishing stream density: every grain strikes the bare wall (the dilute theory).
/// let thin = Stream { nu: 1e-9, ..s };
/// let (l, d) = (layer_force(&o, &thin, &Layer::PAPER).unwrap(), dilute_force(&o, &thin, 0.5).unwrap());
/// assert!((l.lift - d.lift).abs() < 1e-6 * d.lift);
/// ```
pub fn layer_force(
    obstacle: &Obstacle,
    stream: &Stream,
    layer: &Layer,
) -> Result<LayerForce, TheoryError> {
    stream.validate()?;
    obstacle.validate()?;
    layer.validate(stream)?;
    let e = Ellipse::from_aspect(obstacle.a, obstacle.k, Point::origin(), obstacle.phi)?;
    Ok(force_on(&e, stream, layer))
}

/// [`layer_force`] for an ellipse already built, placed anywhere (the force does not depend
/// on where its centre is), checked against the same ranges.
pub fn layer_force_on(
    ellipse: &Ellipse,
    stream: &Stream,
    layer: &Layer,
) -> Result<LayerForce, TheoryError> {
    stream.validate()?;
    Obstacle {
        a: ellipse.a(),
        k: ellipse.k(),
        phi: ellipse.phi(),
    }
    .validate()?;
    layer.validate(stream)?;
    let e = Ellipse::new(ellipse.a(), ellipse.b(), Point::origin(), ellipse.phi())?;
    Ok(force_on(&e, stream, layer))
}

/// One arc's result: force `(F_x, F_y)` and the separation angle.
struct Arc {
    fx: f64,
    fy: f64,
    separation: Option<f64>,
}

/// The local geometry at eccentric anomaly `t` on the parallel curve at distance `r`, for the
/// arc running in direction `sigma` (±1) of `t`.
#[derive(Clone, Copy)]
struct Local {
    /// Outward unit normal.
    n: [f64; 2],
    /// Unit tangent in the direction of the layer's flow.
    t: [f64; 2],
    /// `ds'/dt` of the parallel curve.
    g: f64,
    /// Curvature of the parallel curve.
    kappa: f64,
}

/// The [`Local`] geometry at the eccentric anomaly `t` given by `(sin t, cos t)` = `(st, ct)`.
#[allow(clippy::too_many_arguments)]
fn local_sc(a: f64, b: f64, sp: f64, cp: f64, r: f64, st: f64, ct: f64, sigma: f64) -> Local {
    let (lx, ly) = (b * ct, a * st);
    let s = (lx * lx + ly * ly).sqrt();
    let n = [(cp * lx - sp * ly) / s, (sp * lx + cp * ly) / s];
    let (tx, ty) = (-a * st, b * ct);
    let tang = [
        sigma * (cp * tx - sp * ty) / s,
        sigma * (sp * tx + cp * ty) / s,
    ];
    let dtheta = a * b / (s * s);
    let g = s + r * dtheta;
    Local {
        n,
        t: tang,
        g,
        kappa: dtheta / g,
    }
}

/// [`local_sc`] at the march variable `w`, related to the eccentric anomaly by
/// `tan t = β tan w` (`β = √k`): `(cos t, sin t) = (cos w, β sin w)/D`, `D² = cos²w + β² sin²w`,
/// and `dt/dw = β/D²` is `√k` at the ends of the major axis (whose curvature ~1/k the steps
/// then resolve on `√k` of their width) and `1/√k` on the flat faces. `g` becomes `ds'/dw`.
/// Takes `(sin w, cos w)`.
#[allow(clippy::too_many_arguments)]
fn local_w(
    a: f64,
    b: f64,
    sp: f64,
    cp: f64,
    r: f64,
    sc: (f64, f64),
    sigma: f64,
    beta: f64,
) -> Local {
    let (sw, cw) = sc;
    let d2 = cw * cw + beta * beta * sw * sw;
    let inv = 1.0 / d2.sqrt();
    let mut l = local_sc(a, b, sp, cp, r, beta * sw * inv, cw * inv, sigma);
    l.g *= beta / d2;
    l
}

/// The inverse of `tan t = β tan w` on the branch through `w = t` at multiples of π/2:
/// `w = t + atan2((1/β − 1) sin t cos t, cos²t + sin²t/β)`.
fn w_of_t(t: f64, beta: f64) -> f64 {
    let (st, ct) = t.sin_cos();
    t + ((1.0 / beta - 1.0) * st * ct).atan2(ct * ct + st * st / beta)
}

/// The model's constants and stream in the units the integrand uses.
struct Params {
    rho: f64,
    u: f64,
    e: f64,
    mu: f64,
    lambda: f64,
    /// `1 − ε/2`, the fraction of the incoming normal momentum flux that reaches the wall.
    flux: f64,
    /// `c (1 − e_g²) n d (1 + e)`, the escape exponent per unit `q L_rem / t_x`; `None`: no
    /// escape.
    escape: Option<f64>,
    /// `(c_h/(ρ_d d), 2 c_h ν/d)`: the thin-layer escape exponent per unit `ṁ*²/M*`, and
    /// its limit at A times the curvature there (`ṁ*²/M* → 2ρ/κ`); `None`: no such escape.
    thin: Option<(f64, f64)>,
}

/// The escape exponent beyond which `χ = exp(−x)` is taken as 0 (`e^{−40} ≈ 4·10⁻¹⁸`).
const NO_ESCAPE: f64 = 40.0;

/// How a step reaches `[s, ṁ*, M*]` at its midpoint. Near A, `M* ∝ τ²`, and the thin-layer
/// escape's `ṁ*²/M*` magnifies an error of `O(h⁴)` there to one of `O(h²)`, which would make
/// the march third order; a formula one order higher keeps it fourth.
#[derive(Clone, Copy)]
enum ToMid {
    /// The integral of the quadratic through the start, midpoint and end,
    /// `h(5r₀ + 8r_mid − r₁)/24` (error `O(h⁴)`): inside the search for an event.
    Quadratic,
    /// The integral of the cubic through the previous node (`τ − h`, its rates given) and
    /// the three, `h(−r₋₁ + 46r₀ + 56r_mid − 5r₁)/192` (error `O(h⁵)`): the uniform steps.
    Cubic([f64; 3]),
    /// Simpson's rule on the first half with the geometry at its middle (`τ + h/4`),
    /// `h(r₀ + 4r_q + r_mid)/12` (error `O(h⁵)`): the first step, the graded ones and the
    /// pieces of a split step.
    Quarter(Local),
}

/// Everything the integrand needs at one point of the arc that does not depend on the
/// layer's momentum: the geometry and, from the arc length there, the escaping fraction.
struct Node {
    /// The geometry.
    geo: Local,
    /// `ρU²q²(1 − ε/2 + eχ)`, the pressure before the centrifugal term.
    incoming: f64,
    /// `ρU²q t_x(1 − χ)`, the tangential momentum deposited per unit length.
    source: f64,
    /// `d[s, ṁ*, M*]/dτ` here: the arc length and the incoming mass and tangential momentum
    /// fluxes, all deposited (functions of the geometry alone).
    rates: [f64; 3],
    /// `[s, ṁ*, M*]` here, from A.
    acc: [f64; 3],
}

impl Params {
    /// The escaping fraction `χ = 1 − (1 − χ_s)(1 − χ_h)`: through the stream (`χ_s`,
    /// [`Params::chi_stream`]) or through a thin layer (`χ_h`, [`Params::chi_thin`]).
    fn chi(&self, q: f64, tx: f64, kappa: f64, acc: &[f64; 3], l_tot: f64) -> f64 {
        let s = self.chi_stream(q, (l_tot - acc[0]).max(0.0), tx);
        let h = self.chi_thin(kappa, acc);
        1.0 - (1.0 - s) * (1.0 - h)
    }

    /// `χ_h = exp(−c_h ṁ*²/(ρ_d M* d))`, at A its limit `exp(−2c_h ν/(κ d))`.
    fn chi_thin(&self, kappa: f64, acc: &[f64; 3]) -> f64 {
        match self.thin {
            None => 0.0,
            Some((per, at_a)) => {
                let x = if acc[2] > 0.0 {
                    per * acc[1] * acc[1] / acc[2]
                } else {
                    at_a / kappa
                };
                if x > NO_ESCAPE {
                    0.0
                } else {
                    (-x).exp()
                }
            }
        }
    }

    /// The fraction `χ_s` of the rebounds that escape through the stream.
    fn chi_stream(&self, q: f64, l_rem: f64, tx: f64) -> f64 {
        match self.escape {
            None => 0.0,
            Some(x) => {
                let x = x * q * l_rem;
                if x == 0.0 {
                    1.0
                } else if tx <= 0.0 || x > NO_ESCAPE * tx {
                    0.0
                } else {
                    (-x / tx).exp()
                }
            }
        }
    }

    /// `d[s, ṁ*, M*]/dτ` at `geo`.
    fn rates(&self, geo: &Local) -> [f64; 3] {
        let q = (-geo.n[0]).max(0.0);
        let tx = geo.t[0].max(0.0);
        let pu = self.rho * self.u;
        [geo.g, pu * q * geo.g, pu * self.u * q * tx * geo.g]
    }

    /// The [`Node`] at `geo`, where `[s, ṁ*, M*]` is `acc`, with `rates` those of `geo`,
    /// on an arc of length `l_tot`.
    fn node(&self, geo: Local, rates: [f64; 3], acc: [f64; 3], l_tot: f64) -> Node {
        let q = (-geo.n[0]).max(0.0);
        let tx = geo.t[0].max(0.0);
        let chi = self.chi(q, tx, geo.kappa, &acc, l_tot);
        let pu2 = self.rho * self.u * self.u;
        Node {
            incoming: pu2 * q * q * (self.flux + self.e * chi),
            source: pu2 * q * tx * (1.0 - chi),
            geo,
            rates,
            acc,
        }
    }

    /// The nodes at the midpoint and the end of a step of size `h` from `from`, with the
    /// geometry there: `[s, ṁ*, M*]` by Simpson's `h(r₀ + 4r_mid + r₁)/6` to the end (what
    /// RK4 gives for a derivative of τ alone) and, to the midpoint, as `to_mid` says.
    fn step_nodes(
        &self,
        from: &Node,
        mid: Local,
        end: Local,
        h: f64,
        l_tot: f64,
        to_mid: ToMid,
    ) -> (Node, Node) {
        let (r0, rm, r1) = (from.rates, self.rates(&mid), self.rates(&end));
        let mut am = from.acc;
        let mut ae = from.acc;
        let rq = match to_mid {
            ToMid::Quarter(q) => Some(self.rates(&q)),
            _ => None,
        };
        for i in 0..3 {
            am[i] += match (to_mid, rq) {
                (ToMid::Cubic(rp), _) => {
                    h / 192.0 * (-rp[i] + 46.0 * r0[i] + 56.0 * rm[i] - 5.0 * r1[i])
                }
                (_, Some(rq)) => h / 12.0 * (r0[i] + 4.0 * rq[i] + rm[i]),
                _ => h / 24.0 * (5.0 * r0[i] + 8.0 * rm[i] - r1[i]),
            };
            ae[i] += h / 6.0 * (r0[i] + 4.0 * rm[i] + r1[i]);
        }
        (self.node(mid, rm, am, l_tot), self.node(end, r1, ae, l_tot))
    }

    /// The pressure (before its floor at 0: negative where the layer is off the wall) and the
    /// derivative `d[M, F_x, F_y]/dτ` of the state at `node` with the layer's momentum `m`.
    fn deriv(&self, node: &Node, m: f64) -> (f64, [f64; 3]) {
        let geo = &node.geo;
        let p_raw = node.incoming - self.lambda * m * geo.kappa;
        let p = p_raw.max(0.0);
        let tau = friction(self.mu * p, node.source, m);
        let g = geo.g;
        (
            p_raw,
            [
                (node.source - tau) * g,
                (-p * geo.n[0] + tau * geo.t[0]) * g,
                (-p * geo.n[1] + tau * geo.t[1]) * g,
            ],
        )
    }

    /// The tangential momentum the wall takes up beyond what Coulomb friction holds,
    /// `source − μp`, at `node`: a layer at rest starts sliding where it turns positive.
    fn slip(&self, node: &Node, m: f64) -> f64 {
        let p_raw = node.incoming - self.lambda * m * node.geo.kappa;
        node.source - self.mu * p_raw.max(0.0)
    }
}

/// The wall's friction on the layer: Coulomb `μp` while the layer slides (`M > 0`); while it
/// is at rest (`M ≤ 0`, near A where the incoming tangential momentum is small) static
/// friction holds it, as much as the incoming tangential momentum `source` needs, at most `μp`.
pub(crate) fn friction(mu_p: f64, source: f64, m: f64) -> f64 {
    if m > 0.0 {
        mu_p
    } else {
        mu_p.min(source.max(0.0))
    }
}

/// One classical RK4 step (before [`stopped`]) of size `h` of the state `y = [M, F_x, F_y]`,
/// whose derivative at the step's start is `k1`, with the step's midpoint and end already
/// evaluated (the two middle stages share the midpoint's).
fn rk4(prm: &Params, y: &[f64; 3], k1: &[f64; 3], mid: &Node, end: &Node, h: f64) -> [f64; 3] {
    let k2 = prm.deriv(mid, y[0] + 0.5 * h * k1[0]).1;
    let k3 = prm.deriv(mid, y[0] + 0.5 * h * k2[0]).1;
    let k4 = prm.deriv(end, y[0] + h * k3[0]).1;
    let mut o = *y;
    for i in 0..3 {
        o[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    o
}

/// The layer cannot flow backwards: friction stops it at `M = 0`.
fn stopped(mut y: [f64; 3]) -> [f64; 3] {
    y[0] = y[0].max(0.0);
    y
}

/// Steps that grow geometrically from `10⁻¹²` of the arc to the uniform step, before it,
/// where the escape's boundary layer at A is narrower than [`RESOLVED`] uniform steps.
const GRADED: usize = 24;

/// The width of the escape's boundary layer at A, in uniform steps, above which the march
/// takes no graded steps.
const RESOLVED: f64 = 8.0;

/// The arc from `t_a` to `t_end` (either side), on `n_steps` uniform steps after the graded
/// ones. Allocates nothing: the nodes are computed as the march reaches them.
fn arc(
    e: &Ellipse,
    r: f64,
    prm: &Params,
    t_a: f64,
    t_end: f64,
    (n_steps, graded): (usize, usize),
) -> Arc {
    let (a, b) = (e.a(), e.b());
    let (sp, cp) = e.phi().sin_cos();
    let sigma = if t_end >= t_a { 1.0 } else { -1.0 };
    let c = (b / a).sqrt();
    let (w_a, w_end) = (w_of_t(t_a, c), w_of_t(t_end, c));
    let len = (w_end - w_a).abs();
    let geo_sc = |sc: (f64, f64)| local_w(a, b, sp, cp, r, sc, sigma, c);
    let geo = |tau: f64| geo_sc((w_a + sigma * tau).sin_cos());
    // The parallel curve's arc element is ds + r dθ, and the normal turns by π/2 from A to
    // the arc's end: the ellipse's arc length in closed form plus r π/2.
    let l_tot = ellipse_arc_length(a, b, t_a, t_end) + r * FRAC_PI_2;
    // The march starts a hair past A, where t_x > 0, on steps that grow geometrically to the
    // uniform step h: at A itself χ jumps (from 0 to its value an instant later, 1 as ν → 0)
    // across a boundary layer whose width falls with ν, and the graded steps resolve it.
    // Near A, t_x ≈ κ_A g_A τ, so χ ≈ exp(−τ*/τ) with τ* = x L/(κ_A g_A) (x the escape
    // exponent per unit q L/t_x): where τ* spans many uniform steps (the paper's streams) χ
    // is flat on the first ones and a single step from the start replaces the graded ones.
    let tau0 = 1e-12 * len;
    let h = len / n_steps as f64;
    let start = geo(tau0);
    let graded = match prm.escape {
        Some(x) if x > 0.0 && x * l_tot < RESOLVED * h * start.kappa * start.g => graded.max(1),
        _ => 1,
    };
    let grow = (h / tau0).powf(1.0 / graded as f64);
    let node_tau = |i: usize| {
        if i < graded {
            tau0 * grow.powi(i as i32)
        } else {
            (i + 1 - graded) as f64 * h
        }
    };
    // The state [M, F_x, F_y] and the arc length s (a quadrature of the geometry alone).
    let mut y = [0.0; 3];
    let mut separation = None;
    let mut tau = node_tau(0);
    let mut here = prm.node(start, prm.rates(&start), [0.0; 3], l_tot);
    let (mut p0, mut k1) = prm.deriv(&here, y[0]);
    // The rates at the node a whole uniform step back, for the midpoint's cubic.
    let mut prev: Option<[f64; 3]> = None;
    // On the uniform steps (sin w, cos w) at the midpoints and ends come from the last end's by
    // a rotation through h/2 (renormalised at each end), not from sin_cos.
    let (sr, cr) = (0.5 * sigma * h).sin_cos();
    let rotate = |(s, c): (f64, f64)| (s * cr + c * sr, c * cr - s * sr);
    let mut at_end = (0.0, 1.0);
    for i in 1..graded + n_steps {
        let next_tau = node_tau(i);
        let h = next_tau - tau;
        let (mid, end) = if i > graded {
            let m = rotate(at_end);
            let (s, c) = rotate(m);
            let fix = 1.5 - 0.5 * (s * s + c * c);
            at_end = (s * fix, c * fix);
            (geo_sc(m), geo_sc(at_end))
        } else {
            if i == graded {
                at_end = (w_a + sigma * next_tau).sin_cos();
            }
            (geo(tau + 0.5 * h), geo(next_tau))
        };
        let to_mid = match prev {
            Some(rp) if i > graded => ToMid::Cubic(rp),
            _ => ToMid::Quarter(geo(tau + 0.25 * h)),
        };
        let (mid, end) = prm.step_nodes(&here, mid, end, h, l_tot, to_mid);
        let raw = rk4(prm, &y, &k1, &mid, &end, h);
        let next = stopped(raw);
        let (p1, k_next) = prm.deriv(&end, next[0]);
        // Three events break the integrand's smoothness inside a step: the layer lifts off (or
        // lands again), where max(p, 0) has a kink; a sliding layer comes to rest, where the
        // friction law switches from Coulomb to static; a layer at rest starts sliding, where
        // static friction min(μp, source) has a kink. The first is located and the step taken
        // in two there, so that the march sees only smooth pieces.
        let flips = (p0 >= 0.0) != (p1 >= 0.0);
        let stops = y[0] > 0.0 && raw[0] < 0.0;
        let slip0 = if y[0] == 0.0 && next[0] > 0.0 {
            prm.slip(&here, y[0])
        } else {
            0.0
        };
        let starts = slip0 < 0.0 && prm.slip(&end, next[0]) > 0.0;
        if !flips && !stops && !starts {
            // A whole uniform step back from the next node: this step was uniform (the last
            // graded one ends at h, a uniform step only if it is the first from ~0).
            prev = (i > graded || graded == 1).then_some(here.rates);
            (y, p0, k1, tau, here) = (next, p1, k_next, next_tau, end);
            continue;
        }
        // The step of size x from the step's start: the state and the node there.
        let sub = |x: f64| {
            let (m, at) = prm.step_nodes(
                &here,
                geo(tau + 0.5 * x),
                geo(tau + x),
                x,
                l_tot,
                ToMid::Quadratic,
            );
            (rk4(prm, &y, &k1, &m, &at, x), at)
        };
        let x_p = if flips {
            crossing(
                |x| {
                    let (at, node) = sub(x);
                    prm.deriv(&node, stopped(at)[0]).0
                },
                p0,
                p1,
                h,
            )
        } else {
            h
        };
        let x_m = if stops {
            crossing(|x| sub(x).0[0], y[0], raw[0], h)
        } else {
            h
        };
        let x_s = if starts {
            let slip1 = prm.slip(&end, next[0]);
            crossing(
                |x| {
                    let (at, node) = sub(x);
                    prm.slip(&node, stopped(at)[0])
                },
                slip0,
                slip1,
                h,
            )
        } else {
            h
        };
        let lo = x_p.min(x_m).min(x_s);
        let (m_lo, at_node) = prm.step_nodes(
            &here,
            geo(tau + 0.5 * lo),
            geo(tau + lo),
            lo,
            l_tot,
            ToMid::Quarter(geo(tau + 0.25 * lo)),
        );
        let mut at = stopped(rk4(prm, &y, &k1, &m_lo, &at_node, lo));
        if x_m == lo {
            at[0] = 0.0;
        } else if x_p == lo && p0 >= 0.0 && separation.is_none() {
            separation = Some(at_node.geo.n[1].atan2(at_node.geo.n[0]));
        }
        let k_at = prm.deriv(&at_node, at[0]).1;
        let rest = h - lo;
        let (mid_rest, end_rest) = prm.step_nodes(
            &at_node,
            geo(tau + lo + 0.5 * rest),
            end.geo,
            rest,
            l_tot,
            ToMid::Quarter(geo(tau + lo + 0.25 * rest)),
        );
        y = stopped(rk4(prm, &at, &k_at, &mid_rest, &end_rest, rest));
        (p0, k1) = prm.deriv(&end_rest, y[0]);
        // The next step's cubic needs the rates a whole step back: not a node of a split step.
        prev = None;
        (tau, here) = (next_tau, end_rest);
    }
    Arc {
        fx: y[1],
        fy: y[2],
        separation,
    }
}

/// The last `x ∈ [0, h)` where `p(x)` still has the sign of `p(0) = p0`, with `p(h) = p1` of
/// the other sign, to 10⁻⁷ of `h` (the kink of the pressure that far off moves the force by ~10⁻¹⁴ of it): the Illinois variant of regula falsi, which keeps the
/// bracket and converges super-linearly (a dozen evaluations where bisection takes sixty).
fn crossing(p: impl Fn(f64) -> f64, p0: f64, p1: f64, h: f64) -> f64 {
    let same = |v: f64| (v >= 0.0) == (p0 >= 0.0);
    let (mut lo, mut hi, mut flo, mut fhi) = (0.0, h, p0, p1);
    // Which end moved last: the other end's value is halved when the same end moves twice.
    let mut side = 0i8;
    for _ in 0..100 {
        if hi - lo <= 1e-7 * h {
            break;
        }
        let mut x = (lo * fhi - hi * flo) / (fhi - flo);
        if !(x > lo && x < hi) {
            x = 0.5 * (lo + hi);
        }
        let fx = p(x);
        if same(fx) {
            (lo, flo) = (x, fx);
            if side == -1 {
                fhi *= 0.5;
            }
            side = -1;
        } else {
            (hi, fhi) = (x, fx);
            if side == 1 {
                flo *= 0.5;
            }
            side = 1;
        }
    }
    lo
}

/// Arc length of the ellipse `(a cos t, b sin t)` between `t1` and `t2`: with `u = t − π/2`,
/// `|dr/dt| = a √(1 − m sin²u)`, `m = 1 − b²/a²`, so it is `a |E(u₂|m) − E(u₁|m)|` with the
/// incomplete elliptic integral of the second kind, by Carlson's symmetric forms.
fn ellipse_arc_length(a: f64, b: f64, t1: f64, t2: f64) -> f64 {
    let k2 = (b / a) * (b / a);
    let m = 1.0 - k2;
    let complete = carlson_rf(0.0, k2, 1.0) - m / 3.0 * carlson_rd(0.0, k2, 1.0);
    // E(φ|m) for any φ: E(φ + jπ) = E(φ) + 2jE(m), and on [−π/2, π/2]
    // E = s R_F(c², 1 − m s², 1) − (m/3) s³ R_D(c², 1 − m s², 1).
    let e_inc = |phi: f64| {
        let j = (phi / PI).round();
        let (s, c) = (phi - j * PI).sin_cos();
        let y = 1.0 - m * s * s;
        let (cc, s3) = (c * c, s * s * s);
        2.0 * j * complete + s * carlson_rf(cc, y, 1.0) - m / 3.0 * s3 * carlson_rd(cc, y, 1.0)
    };
    a * (e_inc(t2 - FRAC_PI_2) - e_inc(t1 - FRAC_PI_2)).abs()
}

/// Carlson's `R_F(x, y, z)` by the duplication theorem (Numerical Recipes' `rf`, to ~10⁻¹⁶).
fn carlson_rf(mut x: f64, mut y: f64, mut z: f64) -> f64 {
    loop {
        let (sx, sy, sz) = (x.sqrt(), y.sqrt(), z.sqrt());
        let l = sx * (sy + sz) + sy * sz;
        (x, y, z) = (0.25 * (x + l), 0.25 * (y + l), 0.25 * (z + l));
        let ave = (x + y + z) / 3.0;
        let (dx, dy, dz) = ((ave - x) / ave, (ave - y) / ave, (ave - z) / ave);
        if dx.abs().max(dy.abs()).max(dz.abs()) < 0.0025 {
            let e2 = dx * dy - dz * dz;
            let e3 = dx * dy * dz;
            return (1.0 + (e2 / 24.0 - 0.1 - 3.0 / 44.0 * e3) * e2 + e3 / 14.0) / ave.sqrt();
        }
    }
}

/// Carlson's `R_D(x, y, z)` by the duplication theorem (Numerical Recipes' `rd`, to ~10⁻¹⁶).
fn carlson_rd(mut x: f64, mut y: f64, mut z: f64) -> f64 {
    let (c1, c2, c3, c4) = (3.0 / 14.0, 1.0 / 6.0, 9.0 / 22.0, 3.0 / 26.0);
    let (c5, c6) = (0.25 * c3, 1.5 * c4);
    let (mut sum, mut fac) = (0.0, 1.0);
    loop {
        let (sx, sy, sz) = (x.sqrt(), y.sqrt(), z.sqrt());
        let l = sx * (sy + sz) + sy * sz;
        sum += fac / (sz * (z + l));
        fac *= 0.25;
        (x, y, z) = (0.25 * (x + l), 0.25 * (y + l), 0.25 * (z + l));
        let ave = 0.2 * (x + y + 3.0 * z);
        let (dx, dy, dz) = ((ave - x) / ave, (ave - y) / ave, (ave - z) / ave);
        if dx.abs().max(dy.abs()).max(dz.abs()) < 0.0015 {
            let ea = dx * dy;
            let eb = dz * dz;
            let ec = ea - eb;
            let ed = ea - 6.0 * eb;
            let ee = ed + ec + ec;
            let poly = 1.0
                + ed * (-c1 + c5 * ed - c6 * dz * ee)
                + dz * (c2 * ee + dz * (-c3 * ec + dz * c4 * ea));
            return 3.0 * sum + fac * poly / (ave * ave.sqrt());
        }
    }
}

/// The force of [`layer_force`] for a validated ellipse centred at the origin.
fn force_on(e: &Ellipse, stream: &Stream, layer: &Layer) -> LayerForce {
    force_with_steps(e, stream, layer, (steps(e.b() / e.a()), GRADED))
}

/// [`force_on`] on `n_steps` uniform steps per arc.
fn force_with_steps(
    e: &Ellipse,
    stream: &Stream,
    layer: &Layer,
    n_steps: (usize, usize),
) -> LayerForce {
    let nd = 4.0 * stream.nu / (PI * stream.d);
    let c = &layer.constants;
    let prm = Params {
        rho: stream.density(),
        u: stream.u,
        e: stream.e,
        mu: layer.mu,
        lambda: c.centrifugal,
        flux: c.packing.map_or(1.0, |nl| 1.0 - 0.5 * stream.nu / nl),
        escape: c
            .escape
            .map(|c| c * (1.0 - layer.e_grains * layer.e_grains) * nd * (1.0 + stream.e)),
        thin: c.thin.map(|ch| {
            let rho_d = stream.m * 4.0 / (PI * stream.d * stream.d);
            (ch / (rho_d * stream.d), 2.0 * ch * stream.nu / stream.d)
        }),
    };
    let r = 0.5 * stream.d;
    let (t_a, _, t_c, t_d) = e.extremal_t();
    let ad = arc(e, r, &prm, t_a, t_d, n_steps);
    let ac = arc(e, r, &prm, t_a, t_c, n_steps);
    LayerForce {
        lift: ad.fy + ac.fy,
        drag: ad.fx + ac.fx,
        lift_ad: ad.fy,
        lift_ac: ac.fy,
        drag_ad: ad.fx,
        drag_ac: ac.fx,
        separation_ad: ad.separation,
        separation_ac: ac.separation,
        points: e.extremal_points(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{dilute_force, paper_phis};

    const S: Stream = Stream::PAPER_FIG2;
    const L: Layer = Layer::PAPER;
    /// Steps far finer than the default: the march's own error below 10⁻¹¹ of the drag.
    const FINE: (usize, usize) = (2048, 48);

    fn o(a: f64, k: f64, phi: f64) -> Obstacle {
        Obstacle { a, k, phi }
    }

    /// Where no grain meets the layer (a vanishing stream density, or perfectly elastic grains
    /// that never settle), the model is the dilute theory of the enlarged obstacle.
    #[test]
    fn no_layer_is_the_dilute_theory() {
        for k in [0.8, 0.5, 0.2] {
            for phi in paper_phis() {
                let ob = o(10.0, k, phi);
                let thin = Stream { nu: 1e-14, ..S };
                let d = dilute_force(&ob, &thin, 0.5).unwrap();
                let e = Ellipse::from_aspect(10.0, k, Point::origin(), phi).unwrap();
                let l = force_with_steps(&e, &thin, &L, FINE);
                assert!((l.lift - d.lift).abs() < 1e-7 * d.drag, "{k} {phi}");
                assert!((l.drag - d.drag).abs() < 1e-7 * d.drag, "{k} {phi}");
                // Without the shock's compression (ν_l infinite): with it the stream still
                // loses a fraction ε/2 of its normal momentum flux, layer or not.
                let elastic = Layer {
                    e_grains: 1.0,
                    constants: LayerConstants::THIN_LAYER,
                    ..L
                };
                let d = dilute_force(&ob, &S, 0.5).unwrap();
                let l = force_with_steps(&e, &S, &elastic, FINE);
                assert!((l.lift - d.lift).abs() < 1e-10 * d.drag, "{k} {phi}");
                assert!((l.drag - d.drag).abs() < 1e-10 * d.drag, "{k} {phi}");
                assert_eq!((l.separation_ad, l.separation_ac), (None, None));
            }
        }
    }

    /// The denser the stream, the more grains meet the layer instead of the bare wall: the
    /// ratio to the dilute force falls with ν, from 1 at ν → 0.
    #[test]
    fn the_ratio_to_the_dilute_theory_falls_with_density() {
        for k in [0.8, 0.5, 0.2] {
            let ob = o(10.0, k, -PI / 4.0);
            let mut last = (1.0 + 1e-9, 1.0 + 1e-9);
            for nu in [1e-14, 0.01, 0.05, 0.1, 0.2, 0.4] {
                let s = Stream { nu, ..S };
                let d = dilute_force(&ob, &s, 0.5).unwrap();
                let e = Ellipse::from_aspect(10.0, k, Point::origin(), -PI / 4.0).unwrap();
                let l = force_with_steps(&e, &s, &L, FINE);
                let r = (l.lift / d.lift, l.drag / d.drag);
                assert!(
                    r.0 < last.0 && r.1 < last.1,
                    "k={k} ν={nu}: {r:?} after {last:?}"
                );
                if nu < 1e-10 {
                    assert!(
                        (r.0 - 1.0).abs() < 1e-9 && (r.1 - 1.0).abs() < 1e-9,
                        "{r:?}"
                    );
                }
                last = r;
            }
        }
    }

    #[test]
    fn symmetric_orientations_have_zero_lift_and_mirror_is_odd() {
        for k in [1.0, 0.8, 0.5, 0.2] {
            for phi in paper_phis() {
                let f = layer_force(&o(10.0, k, phi), &S, &L).unwrap();
                let m = layer_force(&o(10.0, k, -phi), &S, &L).unwrap();
                assert!((f.lift + m.lift).abs() < 1e-11 * f.drag, "{k} {phi}");
                assert!((f.drag - m.drag).abs() < 1e-11 * f.drag, "{k} {phi}");
                let symmetric = k == 1.0 || phi == 0.0 || phi == -PI / 2.0;
                if symmetric {
                    assert!(f.lift.abs() < 1e-11 * f.drag, "{k} {phi}: {}", f.lift);
                } else {
                    assert!(f.lift > 0.0, "{k} {phi}");
                }
            }
        }
    }

    /// The circle of radius R' = R + d/2 in Newton–Busemann theory with a fraction λ of the
    /// centrifugal term and the incoming flux lowered to a fraction f = 1 − ε/2:
    /// p = ρU²(f cos²ψ − (λ/2) sin²ψ) at angle ψ from A (the layer's momentum
    /// M = ρU²R' sin²ψ/2 is not lowered), separating at sin²ψ_s = 2f/(2f + λ), so
    /// drag = 2ρU²R'(f sin ψ_s − (f/3 + λ/6) sin³ψ_s); for λ = 0 the Newtonian (4/3)fρU²R'.
    #[test]
    fn circle_closed_form() {
        for (lambda, packing) in [
            (0.0, None),
            (0.3, None),
            (0.6, None),
            (1.0, None),
            (0.0, Some(0.5)),
            (0.3, Some(RANDOM_CLOSE_PACKING)),
            (1.0, Some(0.3)),
        ] {
            let layer = Layer {
                constants: LayerConstants {
                    centrifugal: lambda,
                    escape: None,
                    packing,
                    thin: None,
                },
                ..L
            };
            let f_in = packing.map_or(1.0, |nl| 1.0 - 0.5 * S.nu / nl);
            for r in [5.0, 10.0] {
                let e = Ellipse::from_aspect(r, 1.0, Point::origin(), 0.3).unwrap();
                let f = force_with_steps(&e, &S, &layer, FINE);
                let rp = r + 0.5;
                let p = S.density() * S.u * S.u;
                let s2: f64 = 2.0 * f_in / (2.0 * f_in + lambda);
                let sn = s2.sqrt();
                let want = 2.0 * p * rp * (f_in * sn - (f_in / 3.0 + lambda / 6.0) * sn * s2);
                assert!(
                    (f.drag - want).abs() < 1e-10 * want,
                    "λ={lambda} R={r}: {} vs {want}",
                    f.drag
                );
                assert!(f.lift.abs() < 1e-10 * want);
                let psi = sn.asin();
                if lambda > 0.0 {
                    let (ad, ac) = (f.separation_ad.unwrap(), f.separation_ac.unwrap());
                    assert!((ad - (PI - psi)).abs() < 1e-9, "{ad} vs {}", PI - psi);
                    assert!((ac + (PI - psi)).abs() < 1e-9, "{ac}");
                } else {
                    assert_eq!((f.separation_ad, f.separation_ac), (None, None));
                }
            }
        }
    }

    /// The thin-layer escape on the circle of radius R' = R + d/2 (no stream escape, no
    /// compression, λ = 0): the incoming fluxes are ṁ* = ρU R' sin ψ and
    /// M* = ρU² R' sin²ψ / 2, so ṁ*²/(ρ_d M*) = 2νR' all along the front: χ = exp(−2c_h νR'/d)
    /// everywhere, p = ρU²q²(1 + eχ), drag = (4/3)(1 + eχ)ρU²R'. A blunter circle rebounds
    /// less.
    #[test]
    fn thin_layer_escape_on_the_circle() {
        let mut last = f64::INFINITY;
        for r in [0.5, 2.0, 10.0] {
            for ch in [0.5, 2.0] {
                let layer = Layer {
                    constants: LayerConstants {
                        centrifugal: 0.0,
                        escape: None,
                        packing: None,
                        thin: Some(ch),
                    },
                    ..L
                };
                let e = Ellipse::from_aspect(r, 1.0, Point::origin(), 0.3).unwrap();
                let f = force_with_steps(&e, &S, &layer, FINE);
                let rp = r + 0.5;
                let chi = (-2.0 * ch * S.nu * rp / S.d).exp();
                let want = 4.0 / 3.0 * (1.0 + S.e * chi) * S.density() * S.u * S.u * rp;
                assert!(
                    (f.drag - want).abs() < 1e-10 * want,
                    "R={r} c_h={ch}: {} vs {want}",
                    f.drag
                );
                if ch == 2.0 {
                    assert!(f.drag / rp < last, "R={r}");
                    last = f.drag / rp;
                }
            }
        }
    }

    /// A flat plate of length 2a at tilt φ < 0, grains small against it: the layer slides
    /// along the straight upstream face (no curvature, so no centrifugal term), and Newtonian
    /// theory gives F = 2a ρU² sin²φ (|sin φ|, cos φ) within the rounded ends and the grain
    /// radius, (k a + d/2) ρU² (measured: 13 times within that). Newton–Busemann also turns
    /// the layer's momentum around the plate's ends, a force the plate formula has not: it is
    /// held within 5 % of the plate's force (measured: up to 3.9 %, at the shallowest tilt).
    #[test]
    fn flat_plate_limit() {
        let (a, k) = (10.0, 1e-3);
        // Grains small against the plate, so that the rounding of its ends by d/2 is small.
        let s = Stream { d: 1e-3, ..S };
        let p = s.density() * s.u * s.u;
        for constants in [LayerConstants::NEWTONIAN, LayerConstants::NEWTON_BUSEMANN] {
            let layer = Layer { constants, ..L };
            for phi in paper_phis() {
                let f = layer_force(&o(a, k, phi), &s, &layer).unwrap();
                let plate = 2.0 * a * p * phi.sin().powi(2);
                let (lift, drag) = (plate * phi.cos(), plate * phi.sin().abs());
                let ends = (k * a + 0.5 * s.d) * p;
                let tol = if constants == LayerConstants::NEWTONIAN {
                    ends
                } else {
                    ends + 0.05 * plate
                };
                assert!((f.lift - lift).abs() < tol, "{phi}: {} vs {lift}", f.lift);
                assert!((f.drag - drag).abs() < tol, "{phi}: {} vs {drag}", f.drag);
            }
        }
    }

    /// The same model marched independently: in the normal angle θ (radius of curvature
    /// `a²b²/(a² cos²θ' + b² sin²θ')^{3/2} + d/2`) by the midpoint method with many small
    /// steps, the pressure's kink where the layer lifts off left inside a step. Returns
    /// `(lift, drag)`.
    fn by_theta(ob: &Obstacle, s: &Stream, layer: &Layer) -> (f64, f64) {
        let (a, b) = (ob.a, ob.k * ob.a);
        let r = 0.5 * s.d;
        let rc = |th: f64| {
            let (sl, cl) = (th - ob.phi).sin_cos();
            let den = a * a * cl * cl + b * b * sl * sl;
            a * a * b * b / (den * den.sqrt()) + r
        };
        let rho = s.density();
        let nd = 4.0 * s.nu / (PI * s.d);
        let c = layer.constants;
        let (mut lift, mut drag) = (0.0, 0.0);
        let n = 200_000;
        for sigma in [-1.0, 1.0] {
            let h = 0.5 * PI / n as f64;
            let th = |i: f64| PI + sigma * i * h;
            let l_tot: f64 = (0..n).map(|i| rc(th(i as f64 + 0.5)) * h).sum();
            // state: mdot, M, s, fx, fy, and the incoming mass and momentum fluxes mdot*, M*
            let rho_d = 4.0 * s.m / (PI * s.d * s.d);
            let rhs = |u: f64, y: &[f64; 7]| -> (f64, [f64; 7]) {
                let t = th(u);
                let (sn, cs) = t.sin_cos();
                let q = (-cs).max(0.0);
                let tang = [-sigma * sn, sigma * cs];
                let tx = tang[0].max(0.0);
                let g = rc(t);
                let chi_h = match c.thin {
                    None => 0.0,
                    // At A (no flux yet) mdot*²/M* → 2ρ/κ, the radius of curvature g here.
                    Some(ch) if y[6] <= 0.0 => (-2.0 * ch * s.nu * g / s.d).exp(),
                    Some(ch) => (-ch * y[5] * y[5] / (rho_d * y[6] * s.d)).exp(),
                };
                let chi_s = match c.escape {
                    None => 0.0,
                    Some(cc) => {
                        let x = cc * (1.0 - layer.e_grains.powi(2)) * nd * (1.0 + s.e) * q;
                        let x = x * (l_tot - y[2]).max(0.0);
                        if x == 0.0 {
                            1.0
                        } else if tx <= 0.0 {
                            0.0
                        } else {
                            (-x / tx).exp()
                        }
                    }
                };
                let chi = 1.0 - (1.0 - chi_s) * (1.0 - chi_h);
                let f_in = c.packing.map_or(1.0, |nl| 1.0 - 0.5 * s.nu / nl);
                let p = (rho * s.u * s.u * q * q * (f_in + s.e * chi) - c.centrifugal * y[1] / g)
                    .max(0.0);
                let source = rho * s.u * s.u * q * tx * (1.0 - chi);
                let tau = friction(layer.mu * p.max(0.0), source, y[1]);
                (
                    p,
                    [
                        rho * s.u * q * (1.0 - chi) * g,
                        (source - tau) * g,
                        g,
                        (-p * cs + tau * tang[0]) * g,
                        (-p * sn + tau * tang[1]) * g,
                        rho * s.u * q * g,
                        rho * s.u * s.u * q * tx * g,
                    ],
                )
            };
            // The incoming fluxes mdot*, M* depend on θ alone: Simpson's rule to the midpoint
            // and the end of each step (near A M* ∝ (θ − π)², and the midpoint method's
            // O(h²) there would be an O(1) error of mdot*²/M*).
            let rates = |u: f64| {
                let r = rhs(u, &[0.0; 7]).1;
                [r[5], r[6]]
            };
            let mut y = [0.0; 7];
            for i in 0..n {
                // The first midpoint skips A itself (where χ jumps), as the main march does.
                let u = i as f64;
                let (_, k1) = rhs(u, &y);
                let (r0, rq, rm, r1) = (rates(u), rates(u + 0.25), rates(u + 0.5), rates(u + 1.0));
                let mut ym = y;
                for j in 0..5 {
                    ym[j] += 0.5 * h * k1[j];
                }
                for j in 0..2 {
                    ym[5 + j] += h / 12.0 * (r0[j] + 4.0 * rq[j] + rm[j]);
                }
                let (_, k2) = rhs(u + 0.5, &ym);
                let mut next = y;
                for j in 0..5 {
                    next[j] += h * k2[j];
                }
                for j in 0..2 {
                    next[5 + j] += h / 6.0 * (r0[j] + 4.0 * rm[j] + r1[j]);
                }
                next[1] = next[1].max(0.0);
                y = next;
            }
            drag += y[3];
            lift += y[4];
        }
        (lift, drag)
    }

    #[test]
    fn an_independent_march_agrees() {
        for (k, mu) in [(0.8, 0.0), (0.5, 0.1), (0.2, 0.0), (0.2, 0.3)] {
            for phi in [-1.2, -PI / 4.0, -0.3] {
                let ob = o(10.0, k, phi);
                let layer = Layer { mu, ..L };
                let f = layer_force(&ob, &S, &layer).unwrap();
                let (l, d) = by_theta(&ob, &S, &layer);
                assert!(
                    (f.lift - l).abs() < 1e-6 * f.drag,
                    "{k} {mu} {phi}: {} vs {l}",
                    f.lift
                );
                assert!(
                    (f.drag - d).abs() < 1e-6 * f.drag,
                    "{k} {mu} {phi}: {} vs {d}",
                    f.drag
                );
            }
        }
    }

    /// The march is fourth order also with friction: the layer's start from rest, where static
    /// friction min(μp, source) has a kink, its coming to rest and its lift-off are split out
    /// of the steps. Without the split the march is first order with friction (docs/theory.md,
    /// "Numerics").
    #[test]
    fn the_march_converges_with_friction() {
        for (k, phi) in [(0.8, 0.0), (0.8, -PI / 4.0), (0.5, -0.3), (0.2, -1.1)] {
            let e = Ellipse::from_aspect(10.0, k, Point::origin(), phi).unwrap();
            let layer = Layer { mu: 0.1, ..L };
            let f = force_with_steps(&e, &S, &layer, (320, 32));
            let fine = force_with_steps(&e, &S, &layer, (8192, 48));
            assert!((f.lift - fine.lift).abs() < 1e-9 * fine.drag, "{k} {phi}");
            assert!((f.drag - fine.drag).abs() < 1e-9 * fine.drag, "{k} {phi}");
        }
    }

    /// The default march (`steps`, [`GRADED`]) against far finer steps over the paper's
    /// obstacles, grains and streams: within 10⁻⁶ of the drag, the accuracy the physics needs.
    #[test]
    fn the_default_march_is_within_1e_6() {
        for (a, k) in [
            (5.0, 0.8),
            (10.0, 1.0),
            (10.0, 0.8),
            (40.0, 0.8),
            (10.0, 0.5),
            (10.0, 0.2),
        ] {
            for (eg, mu) in [(0.952, 0.0), (0.605, 0.0), (0.952, 0.1)] {
                for phi in paper_phis() {
                    let e = Ellipse::from_aspect(a, k, Point::origin(), phi).unwrap();
                    let layer = Layer {
                        e_grains: eg,
                        mu,
                        ..L
                    };
                    let s = Stream {
                        e: eg,
                        nu: 0.17,
                        ..S
                    };
                    let f = force_on(&e, &s, &layer);
                    let fine = force_with_steps(&e, &s, &layer, FINE);
                    assert!(
                        (f.lift - fine.lift).abs() < 1e-6 * fine.drag,
                        "{a} {k} {eg} {mu} {phi}"
                    );
                    assert!(
                        (f.drag - fine.drag).abs() < 1e-6 * fine.drag,
                        "{a} {k} {eg} {mu} {phi}"
                    );
                }
            }
        }
    }

    /// Coulomb friction on the sliding layer lowers the lift.
    #[test]
    fn friction_lowers_the_lift() {
        for phi in [-1.2, -PI / 4.0, -0.3] {
            let ob = o(10.0, 0.8, phi);
            let f0 = layer_force(&ob, &S, &L).unwrap();
            let f1 = layer_force(&ob, &S, &Layer { mu: 0.1, ..L }).unwrap();
            assert!(f1.lift < f0.lift, "{phi}");
        }
    }

    #[test]
    fn arcs_split_the_total() {
        let f = layer_force(&o(10.0, 0.5, -0.6), &S, &L).unwrap();
        assert_eq!(f.lift, f.lift_ad + f.lift_ac);
        assert_eq!(f.drag, f.drag_ad + f.drag_ac);
        assert!(f.lift_ad < 0.0 && f.lift_ac > 0.0);
    }

    #[test]
    fn rejects_bad_input() {
        let ob = o(10.0, 0.8, -0.5);
        let bad = |layer: Layer| layer_force(&ob, &S, &layer).is_err();
        assert!(bad(Layer { e_grains: 1.5, ..L }));
        assert!(bad(Layer { mu: -0.1, ..L }));
        assert!(bad(Layer { mu: f64::NAN, ..L }));
        let c = LayerConstants::FITTED;
        assert!(bad(Layer {
            constants: LayerConstants {
                centrifugal: 1.5,
                ..c
            },
            ..L
        }));
        assert!(bad(Layer {
            constants: LayerConstants {
                escape: Some(-1.0),
                ..c
            },
            ..L
        }));
        assert!(bad(Layer {
            constants: LayerConstants {
                thin: Some(-1.0),
                ..c
            },
            ..L
        }));
        for packing in [0.0, 0.1, 1.5, f64::NAN] {
            assert!(bad(Layer {
                constants: LayerConstants {
                    packing: Some(packing),
                    ..c
                },
                ..L
            }));
        }
        assert!(layer_force(&ob, &Stream { nu: 1.0, ..S }, &L).is_err());
        assert!(layer_force(&o(10.0, 0.0, 0.0), &S, &L).is_err());
        // At or above the packing fraction in use, named in the message.
        let dense = Layer {
            constants: LayerConstants {
                packing: Some(0.5),
                ..c
            },
            ..L
        };
        let err = layer_force(&ob, &Stream { nu: 0.6, ..S }, &dense).unwrap_err();
        assert_eq!(
            err,
            TheoryError::AbovePacking {
                nu: 0.6,
                packing: 0.5
            }
        );
        assert!(err.to_string().contains("packing fraction 0.5"), "{err}");
        assert!(layer_force(&ob, &Stream { nu: 0.49, ..S }, &dense).is_ok());
        // A stream whose momentum flux would overflow the forces.
        for s in [Stream { u: 1e160, ..S }, Stream { d: 1e-160, ..S }] {
            let err = layer_force(&ob, &s, &L).unwrap_err();
            assert!(matches!(err, TheoryError::Flux { .. }), "{err}");
        }
    }

    /// Step count against accuracy (`cargo test -p granlift-theory --release -- --ignored
    /// --nocapture convergence`): the largest change in lift and drag, relative to the drag,
    /// from n steps to 16384, over a = 5 … 40, k = 0.8 … 0.2, both e, with friction.
    #[test]
    #[ignore]
    fn convergence() {
        // CONV_N (uniform step counts, comma-separated) and CONV_GRADED override the defaults.
        let env = |k: &str| std::env::var(k).ok();
        let graded_try: usize = env("CONV_GRADED").map_or(GRADED, |v| v.parse().unwrap());
        let ns: Vec<usize> = env("CONV_N").map_or(vec![16, 24, 32, 48, 64], |v| {
            v.split(',').map(|x| x.parse().unwrap()).collect()
        });
        for n in ns {
            for kk in [1.0, 0.8, 0.5, 0.2] {
                let mut worst: f64 = 0.0;
                for (a, k) in [
                    (5.0, 0.8),
                    (10.0, 0.8),
                    (40.0, 0.8),
                    (10.0, 0.5),
                    (10.0, 0.2),
                    (10.0, 1.0),
                ] {
                    if k != kk {
                        continue;
                    }
                    for (eg, ew, mu, nu) in [
                        (0.952, 0.952, 0.0, S.nu),
                        (0.608, 0.608, 0.0, S.nu),
                        (0.952, 0.952, 0.1, S.nu),
                        (0.952, 0.952, 0.0, 0.01),
                        (0.952, 0.952, 0.0, 1e-4),
                    ] {
                        for phi in paper_phis() {
                            let e = Ellipse::from_aspect(a, k, Point::origin(), phi).unwrap();
                            let s = Stream { e: ew, nu, ..S };
                            let l = Layer {
                                e_grains: eg,
                                mu,
                                ..L
                            };
                            let f = force_with_steps(&e, &s, &l, (n, graded_try));
                            let g = force_with_steps(&e, &s, &l, (16384, 48));
                            let w = ((f.lift - g.lift).abs() / g.drag)
                                .max((f.drag - g.drag).abs() / g.drag);
                            if std::env::var("CONV_DETAIL").is_ok() && w > 1e-7 {
                                println!("  {n} a={a} k={k} eg={eg} mu={mu} nu={nu} phi={phi:.3}: {w:.2e}");
                            }
                            worst = worst.max(w);
                        }
                    }
                }
                println!("n = {n} k = {kk}: {worst:.3e}");
            }
        }
    }

    /// The closed-form arc length against the quadrature of |dr/dt|, over arcs that wrap.
    #[test]
    fn arc_length_closed_form() {
        for (a, b) in [(10.0, 8.0), (10.0, 2.0), (10.0, 0.01), (3.0, 3.0)] {
            for (t1, t2) in [(0.0, 1.0), (-2.0, 0.3), (1.0, 7.5), (5.0, -4.0), (2.0, 2.0)] {
                let (want, _) = crate::quadrature::integrate(
                    |t: f64| {
                        let (s, c) = t.sin_cos();
                        [(a * a * s * s + b * b * c * c).sqrt()]
                    },
                    f64::min(t1, t2),
                    f64::max(t1, t2),
                    1e-14,
                    1e-300,
                    10_000,
                );
                let got = ellipse_arc_length(a, b, t1, t2);
                assert!(
                    (got - want[0]).abs() <= 1e-13 * a * (1.0 + want[0] / a),
                    "{a} {b} {t1} {t2}: {got} vs {}",
                    want[0]
                );
            }
        }
    }
}
