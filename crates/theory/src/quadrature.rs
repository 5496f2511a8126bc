//! Adaptive Gauss–Kronrod (7, 15) quadrature of vector-valued integrands.
//!
//! The rule is QUADPACK's `qk15` (Piessens et al., 1983): on each interval the 15-point Kronrod
//! estimate is accepted when it differs from the embedded 7-point Gauss estimate by less than
//! the interval's share of the tolerance; otherwise the interval is halved. The integrands of
//! [`crate::dilute`] are analytic on the interval, so the error falls like `h^{23}` and the
//! tolerance is met after a few subdivisions.
//!
//! Hand-written because the integrands are vector-valued (lift and drag in one pass, with the
//! same subdivision for both) and it is forty lines; the crates that offer Gauss–Kronrod work on
//! scalar closures.

/// Kronrod nodes on `[−1, 1]` (non-negative half, descending; the last is the centre).
const XGK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
/// Kronrod weights matching [`XGK`].
const WGK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];
/// Gauss weights at the odd Kronrod nodes `XGK[1], XGK[3], XGK[5], XGK[7]`.
const WG: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// Kronrod estimate, error estimate (max over components of |K15 − G7|) and the Kronrod
/// estimate of `max_i ∫|f_i|`, the scale against which a relative tolerance is measured (so an
/// integral that cancels to ~0 is not chased to absolute precision).
/// Number of equal pieces the interval is split into before adaptive refinement starts.
const PRESPLIT: usize = 64;

fn rule<const N: usize>(f: &impl Fn(f64) -> [f64; N], lo: f64, hi: f64) -> ([f64; N], f64, f64) {
    let c = 0.5 * (lo + hi);
    let h = 0.5 * (hi - lo);
    let mut k = [0.0; N];
    let mut g = [0.0; N];
    let mut abs = [0.0; N];
    for (j, (&x, &w)) in XGK.iter().zip(WGK.iter()).enumerate() {
        let pts: &[f64] = if x == 0.0 { &[0.0] } else { &[x, -x] };
        for &s in pts {
            let v = f(c + h * s);
            for i in 0..N {
                k[i] += w * v[i];
                abs[i] += w * v[i].abs();
                if j % 2 == 1 {
                    g[i] += WG[j / 2] * v[i];
                }
            }
        }
    }
    let mut err: f64 = 0.0;
    let mut scale: f64 = 0.0;
    for i in 0..N {
        k[i] *= h;
        err = err.max((k[i] - g[i] * h).abs());
        scale = scale.max(abs[i] * h.abs());
    }
    (k, err, scale)
}

/// Integrates `f` over `[lo, hi]` to an absolute error `≤ max(abs_tol, rel_tol · max_i ∫|f_i|)`
/// (estimated), subdividing at most `max_intervals` times. Returns the integral and the
/// estimated error.
pub fn integrate<const N: usize>(
    f: impl Fn(f64) -> [f64; N],
    lo: f64,
    hi: f64,
    rel_tol: f64,
    abs_tol: f64,
    max_intervals: usize,
) -> ([f64; N], f64) {
    // A pre-split into PRESPLIT pieces: a single 15-point rule can miss a narrow feature
    // entirely (the end caps of a slender ellipse have width ~ k) and then looks converged.
    let width = (hi - lo) / PRESPLIT as f64;
    let piece = |i: usize| {
        (
            lo + i as f64 * width,
            if i + 1 == PRESPLIT {
                hi
            } else {
                lo + (i + 1) as f64 * width
            },
        )
    };
    let scale = (0..PRESPLIT)
        .map(|i| {
            let (a, b) = piece(i);
            rule(&f, a, b).2
        })
        .sum::<f64>();
    let tol = abs_tol.max(rel_tol * scale);
    let mut total = [0.0; N];
    let mut total_err = 0.0;
    let mut stack: Vec<(f64, f64)> = (0..PRESPLIT).rev().map(piece).collect();
    let mut used = 0;
    while let Some((a, b)) = stack.pop() {
        let (v, e, _) = rule(&f, a, b);
        let share = tol * (b - a) / (hi - lo);
        used += 1;
        if e <= share || used >= max_intervals {
            for i in 0..N {
                total[i] += v[i];
            }
            total_err += e;
        } else {
            let m = 0.5 * (a + b);
            stack.push((m, b));
            stack.push((a, m));
        }
    }
    (total, total_err)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_sum_to_interval_length() {
        let k: f64 = 2.0 * WGK[..7].iter().sum::<f64>() + WGK[7];
        let g: f64 = 2.0 * WG[..3].iter().sum::<f64>() + WG[3];
        assert!((k - 2.0).abs() < 1e-15 && (g - 2.0).abs() < 1e-15);
    }

    #[test]
    fn exact_for_polynomials_and_accurate_for_analytic() {
        // Kronrod-15 is exact to degree 22, Gauss-7 to degree 13.
        let (v, _, _) = rule(&|x: f64| [x.powi(22), x.powi(13)], -1.0, 1.0);
        assert!((v[0] - 2.0 / 23.0).abs() < 1e-15);
        let (v, _) = integrate(
            |x: f64| [x.sin(), (x * 3.0).exp()],
            0.0,
            std::f64::consts::PI,
            1e-14,
            0.0,
            10_000,
        );
        assert!((v[0] - 2.0).abs() < 1e-14);
        let want = ((3.0 * std::f64::consts::PI).exp() - 1.0) / 3.0;
        assert!((v[1] - want).abs() < 1e-12 * want);
        // A peaked integrand forces subdivision: ∫₀¹ 1/(1e-4 + x²) = atan(100)/1e-2.
        let (v, _) = integrate(
            |x: f64| [1.0 / (1e-4 + x * x)],
            0.0,
            1.0,
            1e-12,
            0.0,
            10_000,
        );
        let want = 100f64.atan() * 100.0;
        assert!((v[0] - want).abs() < 1e-10 * want, "{} {want}", v[0]);
    }
}
