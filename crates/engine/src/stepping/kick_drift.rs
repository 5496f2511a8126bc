//! The integrator pass: the full kick of the leapfrog, the drift and the boundaries' act on
//! every grain (`Boundary::drift`: the periodic wrap, the exit count, a mirror) in one pass
//! over the arrays, four grains at a time in explicit SIMD, with the checks the step needs
//! (grains outside the box, the largest speed, non-finite velocities). Generic over the two
//! boundaries ([`crate::scene::boundary`]), so that each pair of them compiles to its own pass.

use crate::scene::boundary::Boundary;
use crate::state::particles::Particles;
use wide::f64x4;

/// `v += hv F`, `ω += hw τ` for every grain: the half kick that converts between the stored
/// half-step velocities and full-step ones (negative factors go back).
pub(crate) fn half_kick(p: &mut Particles, hv: f64, hw: f64) {
    for i in 0..p.len() {
        p.vx[i] += hv * p.fx[i];
        p.vy[i] += hv * p.fy[i];
        p.omega[i] += hw * p.torque[i];
    }
}

/// The per-grain arrays the integrator touches, as slices of one length, so that a range of
/// grains can be split off for another thread ([`Lanes::split`]).
pub(crate) struct Lanes<'a> {
    x: &'a mut [f64],
    y: &'a mut [f64],
    vx: &'a mut [f64],
    vy: &'a mut [f64],
    om: &'a mut [f64],
    fx: &'a mut [f64],
    fy: &'a mut [f64],
    tq: &'a mut [f64],
}

impl<'a> Lanes<'a> {
    pub(crate) fn new(p: &'a mut Particles) -> Self {
        let n = p.x.len();
        Lanes {
            x: &mut p.x[..n],
            y: &mut p.y[..n],
            vx: &mut p.vx[..n],
            vy: &mut p.vy[..n],
            om: &mut p.omega[..n],
            fx: &mut p.fx[..n],
            fy: &mut p.fy[..n],
            tq: &mut p.torque[..n],
        }
    }

    fn len(&self) -> usize {
        self.x.len()
    }

    fn split(self, mid: usize) -> (Self, Self) {
        let (x0, x1) = self.x.split_at_mut(mid);
        let (y0, y1) = self.y.split_at_mut(mid);
        let (vx0, vx1) = self.vx.split_at_mut(mid);
        let (vy0, vy1) = self.vy.split_at_mut(mid);
        let (om0, om1) = self.om.split_at_mut(mid);
        let (fx0, fx1) = self.fx.split_at_mut(mid);
        let (fy0, fy1) = self.fy.split_at_mut(mid);
        let (tq0, tq1) = self.tq.split_at_mut(mid);
        (
            Lanes {
                x: x0,
                y: y0,
                vx: vx0,
                vy: vy0,
                om: om0,
                fx: fx0,
                fy: fy0,
                tq: tq0,
            },
            Lanes {
                x: x1,
                y: y1,
                vx: vx1,
                vy: vy1,
                om: om1,
                fx: fx1,
                fy: fy1,
                tq: tq1,
            },
        )
    }
}

impl crate::neighbors::slabs::Piece for Lanes<'_> {
    fn split(self, _slabs: usize, grains: usize) -> (Self, Self) {
        Lanes::split(self, grains)
    }
}

/// Constants of one kick–drift.
#[derive(Clone, Copy)]
pub(crate) struct DriftParams {
    pub(crate) h: f64,
    pub(crate) hi: f64,
    pub(crate) dt: f64,
    pub(crate) lx: f64,
    pub(crate) ly: f64,
}

/// Grains per task when the integrator runs on several threads.
const LANE_CHUNK: usize = 4096;

/// Applies `f` to `lanes` split into pieces of at most [`LANE_CHUNK`] grains, on the current
/// rayon pool when `parallel`, and combines what it returns: counts are added, the second
/// value maximised. Every grain gets the same arithmetic either way, and neither an integer sum
/// nor a maximum depends on the order, so the result is bit-identical whatever the thread count.
pub(crate) fn for_lanes(
    lanes: Lanes<'_>,
    parallel: bool,
    f: &(impl Fn(Lanes<'_>) -> (usize, f64, usize) + Sync),
) -> (usize, f64, usize) {
    let n = lanes.len();
    if !parallel || n <= LANE_CHUNK {
        return f(lanes);
    }
    let mid = (n / 2).div_ceil(LANE_CHUNK) * LANE_CHUNK;
    let (a, b) = lanes.split(mid.min(n));
    let (ra, rb) = rayon::join(|| for_lanes(a, parallel, f), || for_lanes(b, parallel, f));
    (ra.0 + rb.0, ra.1.max(rb.1), ra.2 + rb.2)
}

/// First half kick, drift and the boundaries `X`, `Y` on one range of grains.
/// Returns the number of grains that left the box through an edge they exit by (to be
/// reinserted), the largest squared drift speed (for the neighbour list's displacement bound)
/// and whether a velocity became non-finite (1) or not (0).
///
/// One pass over the arrays, so that each grain's eight
/// values are loaded and stored once per step, four grains at a time in explicit SIMD
/// (`wide`, portable SSE2 here). The compiler does not vectorise the fused loop by itself, and
/// with the five separate loops it does vectorise the whole step took 107 instructions per
/// particle-step against 99 with this pass (callgrind, docs/performance.md step 11).
/// Each lane gets exactly the scalar arithmetic (no fused multiply–add), so the results are
/// those of a plain loop, whatever the SIMD width. The forces are read here for the last time,
/// so they are zeroed for the next evaluation in the same pass.
#[inline(always)]
pub(crate) fn kick_drift<X: Boundary, Y: Boundary>(
    l: Lanes<'_>,
    c: DriftParams,
) -> (usize, f64, usize) {
    let mut acc = DriftAcc::default();
    let n = l.len();
    let full = n - n % 4;
    let (x, y, vx, vy) = (&mut l.x[..n], &mut l.y[..n], &mut l.vx[..n], &mut l.vy[..n]);
    let (om, fx, fy, tq) = (
        &mut l.om[..n],
        &mut l.fx[..n],
        &mut l.fy[..n],
        &mut l.tq[..n],
    );
    let groups = x[..full]
        .chunks_exact_mut(4)
        .zip(y[..full].chunks_exact_mut(4))
        .zip(vx[..full].chunks_exact_mut(4))
        .zip(vy[..full].chunks_exact_mut(4))
        .zip(om[..full].chunks_exact_mut(4))
        .zip(fx[..full].chunks_exact_mut(4))
        .zip(fy[..full].chunks_exact_mut(4))
        .zip(tq[..full].chunks_exact_mut(4));
    for (((((((x, y), vx), vy), om), fx), fy), tq) in groups {
        let g = kick_drift4::<X, Y>(
            [ld(x), ld(y), ld(vx), ld(vy), ld(om), ld(fx), ld(fy), ld(tq)],
            c,
            &mut acc,
        );
        st(x, g[0]);
        st(y, g[1]);
        st(vx, g[2]);
        st(vy, g[3]);
        st(om, g[4]);
        let zero = f64x4::ZERO;
        st(fx, zero);
        st(fy, zero);
        st(tq, zero);
    }
    // The last n mod 4 grains, padded with grains at rest at the origin (which neither leave
    // nor move).
    if full < n {
        let arrays: [&mut [f64]; 8] = [
            &mut x[full..],
            &mut y[full..],
            &mut vx[full..],
            &mut vy[full..],
            &mut om[full..],
            &mut fx[full..],
            &mut fy[full..],
            &mut tq[full..],
        ];
        let mut g = [f64x4::ZERO; 8];
        for (v, a) in g.iter_mut().zip(arrays.iter()) {
            let mut t = [0.0f64; 4];
            t[..a.len()].copy_from_slice(a);
            *v = f64x4::new(t);
        }
        let new = kick_drift4::<X, Y>(g, c, &mut acc);
        for (k, a) in arrays.into_iter().enumerate() {
            let v = if k < 5 { new[k] } else { f64x4::ZERO };
            let m = a.len();
            a.copy_from_slice(&v.to_array()[..m]);
        }
    }
    let vmax2 = acc.vmax2.to_array().iter().fold(0.0f64, |a, &b| a.max(b));
    let bad = acc.check.reduce_add().is_nan() as usize;
    (acc.out.reduce_add() as usize, vmax2, bad)
}

/// Four consecutive values as one SIMD vector.
#[inline(always)]
fn ld(s: &[f64]) -> f64x4 {
    f64x4::new([s[0], s[1], s[2], s[3]])
}

/// Stores a SIMD vector into four consecutive values.
#[inline(always)]
fn st(s: &mut [f64], v: f64x4) {
    s[..4].copy_from_slice(&v.to_array());
}

/// Per-lane accumulators of [`kick_drift4`].
#[derive(Default)]
struct DriftAcc {
    vmax2: f64x4,
    /// `(vx + vy + ω) · 0` is ±0 when the three are finite and NaN otherwise (or when their
    /// sum overflows, which is as fatal), so this sum is NaN exactly when some grain's
    /// velocity is not finite.
    check: f64x4,
    /// Grains that left the box through an edge they exit by (exact small integers).
    out: f64x4,
}

/// Kick, drift, boundaries and the checks of four grains: takes `x, y, vx, vy, ω, fx, fy, τ`,
/// one SIMD vector each, and returns the new `x, y, vx, vy, ω` (the forces are to be zeroed).
/// By value, so that the eight vectors stay in registers.
#[inline(always)]
fn kick_drift4<X: Boundary, Y: Boundary>(
    [x, y, vx, vy, om, fx, fy, tq]: [f64x4; 8],
    c: DriftParams,
    acc: &mut DriftAcc,
) -> [f64x4; 5] {
    let (h, hi, dt) = (f64x4::splat(c.h), f64x4::splat(c.hi), f64x4::splat(c.dt));
    let zero = f64x4::ZERO;
    let (lx, ly) = (f64x4::splat(c.lx), f64x4::splat(c.ly));
    let u = vx + h * fx;
    let v = vy + h * fy;
    let w = om + hi * tq;
    let xi = x + dt * u;
    let yi = y + dt * v;
    acc.vmax2 = acc.vmax2.fast_max(u * u + v * v);
    acc.check += (u + v + w) * zero;
    let (xn, u) = X::drift4(xi, u, lx, &mut acc.out);
    let (yn, v) = Y::drift4(yi, v, ly, &mut acc.out);
    [xn, yn, u, v, w]
}

/// [`kick_drift`] of the listed grains only (the ballistic scheme's active grains), one at a
/// time: each gets exactly the arithmetic of [`kick_drift4`]'s lanes, so an active grain's
/// trajectory is the stepped scheme's to the bit.
pub(crate) fn kick_drift_listed<X: Boundary, Y: Boundary>(
    p: &mut Particles,
    list: &[u32],
    c: DriftParams,
) -> (usize, f64, usize) {
    let n = p.len();
    let Particles {
        x,
        y,
        vx,
        vy,
        omega,
        fx,
        fy,
        torque,
    } = p;
    let (x, y, vx, vy, om) = (
        &mut x[..n],
        &mut y[..n],
        &mut vx[..n],
        &mut vy[..n],
        &mut omega[..n],
    );
    let (fx, fy, tq) = (&mut fx[..n], &mut fy[..n], &mut torque[..n]);
    let (mut out, mut vmax2, mut check) = (0usize, 0.0f64, 0.0f64);
    for &i in list {
        let i = i as usize;
        if i >= n {
            continue;
        }
        let u = vx[i] + c.h * fx[i];
        let v = vy[i] + c.h * fy[i];
        let w = om[i] + c.hi * tq[i];
        let xi = x[i] + c.dt * u;
        let yi = y[i] + c.dt * v;
        vmax2 = vmax2.max(u * u + v * v);
        check += (u + v + w) * 0.0;
        let (xn, u) = X::drift(xi, u, c.lx, &mut out);
        let (yn, v) = Y::drift(yi, v, c.ly, &mut out);
        x[i] = xn;
        y[i] = yn;
        vx[i] = u;
        vy[i] = v;
        om[i] = w;
        fx[i] = 0.0;
        fy[i] = 0.0;
        tq[i] = 0.0;
    }
    (out, vmax2, check.is_nan() as usize)
}
