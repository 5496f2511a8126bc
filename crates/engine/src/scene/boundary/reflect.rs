//! The y boundary `"reflect"`: specular, frictionless mirrors at y = 0 and y = L_Y acting on
//! the grain centre, LAMMPS' `fix wall/reflect` convention (docs/model.md, "Boundaries").
//!
//! A centre that the drift moved past a mirror by δ is put back inside by δ and its velocity
//! component across the mirror changes sign; the component along it and the spin are
//! untouched, so the kinetic energy (translational and rotational) and the momentum along the
//! mirror are conserved exactly, and no force is recorded:
//!
//! ```text
//! y < 0:    y ← −y,        v_y ← −v_y
//! y > L_Y:  y ← 2L_Y − y,  v_y ← −v_y
//! ```
//!
//! Both are exact in floating point: `−y` flips a sign bit, and `2L_Y − y` is exact for
//! `L_Y ≤ y ≤ 2L_Y` (Sterbenz). Not periodic (no minimum image: no grain–grain contact across
//! a mirror), no exit, no wall contact; grains are placed and reinserted with their centres
//! anywhere in `[0, L_Y)`, since the mirror turns the centre (a grain's disk may reach past
//! the mirror line by up to d/2, as at a hard wall at y = −d/2 touched by the disks). Under
//! the ballistic scheme a grain within `run.skin` of a mirror is stepped (the neighbour list's
//! edge band, as for every boundary that is not periodic), so no closed-form flight crosses
//! a mirror.

use super::Boundary;
use wide::{f64x4, CmpGt, CmpLt};

/// The mirrors of `flow.boundary_y = "reflect"` (module docs).
#[derive(Debug, Clone, Copy, Default)]
pub struct Reflect;

impl Boundary for Reflect {
    const NAME: &'static str = "reflect";
    const PERIODIC: bool = false;
    const EXITS: bool = false;
    const WALL: bool = false;
    fn centres(l: f64) -> (f64, f64) {
        (0.0, l)
    }
    #[inline(always)]
    fn drift(q: f64, v: f64, l: f64, _out: &mut usize) -> (f64, f64) {
        if q < 0.0 {
            (-q, -v)
        } else if q > l {
            ((l + l) - q, -v)
        } else {
            (q, v)
        }
    }
    #[inline(always)]
    fn drift4(q: f64x4, v: f64x4, l: f64x4, _out: &mut f64x4) -> (f64x4, f64x4) {
        let sign = f64x4::splat(-0.0);
        let (low, high) = (q.cmp_lt(f64x4::ZERO), q.cmp_gt(l));
        // Negation as the sign bit flipped, as the scalar `-q` and `-v` do.
        let q = high.blend((l + l) - q, q ^ (low & sign));
        (q, v ^ ((low | high) & sign))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A centre past a mirror by δ comes back inside by δ exactly, its velocity reversed; one
    /// inside is left alone; the four lanes do what one grain does, bit for bit.
    #[test]
    fn a_mirror_puts_the_centre_back_by_its_overshoot_and_reverses_it() {
        let l = 7.3;
        let mut out = 0;
        for (q, v, want) in [
            (-0.013, -2.0, 0.013),
            (l + 0.25, 3.0, l - 0.25),
            (2.0, 1.5, 2.0),
            (0.0, 0.0, 0.0),
            (l, 1.0, l),
        ] {
            let (qn, vn) = Reflect::drift(q, v, l, &mut out);
            let crossed = !(0.0..=l).contains(&q);
            assert!((qn - want).abs() < 1e-15, "{q} -> {qn}");
            assert_eq!(vn, if crossed { -v } else { v });
        }
        assert_eq!(out, 0, "a mirror lets no grain out");
        // Exact: 2l − (l + δ) is l − δ with δ = q − l taken exactly.
        let q = l + 1e-9;
        assert_eq!(Reflect::drift(q, 1.0, l, &mut out).0, l - (q - l));
        let (qs, vs) = ([-1e-300, l + 1e-3, 0.5, -0.0], [0.0, -0.0, 1.0, 2.0]);
        let mut out4 = f64x4::ZERO;
        let (q4, v4) = Reflect::drift4(f64x4::new(qs), f64x4::new(vs), f64x4::splat(l), &mut out4);
        for k in 0..4 {
            let (a, b) = Reflect::drift(qs[k], vs[k], l, &mut out);
            assert_eq!(a.to_bits(), q4.to_array()[k].to_bits());
            assert_eq!(b.to_bits(), v4.to_array()[k].to_bits());
        }
        assert_eq!(out4.reduce_add(), 0.0);
    }
}
