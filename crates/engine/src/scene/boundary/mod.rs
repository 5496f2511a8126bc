//! The boundaries of the box as types (docs/model.md, "Boundaries"): what an edge does to a
//! grain that reaches it, whether it pushes on a grain that touches it, whether distances
//! across it use the minimum image.
//!
//! A boundary is a type implementing [`Boundary`], one per axis; the kick–drift pass and the
//! pair loops are generic over the two (`X`, `Y`), so each combination compiles to loops with
//! no test of the boundary inside them, as they are generic over the contact law. What a
//! boundary does to one coordinate `q` of a grain at the end of its drift, in a box
//! `[0, l)`:
//!
//! | type | config value | drift | exit | wall force | minimum image |
//! |---|---|---|---|---|---|
//! | [`Periodic`] | `"periodic"` (x, y) | `q ← q ± l` back into `[0, l)` | no | no | yes |
//! | [`Inlet`] | `boundary_x = "reinsert"` | none | `q < 0` or `q ≥ l` | no | no |
//! | [`Open`] | `boundary_y = "reinsert"` | none | `q < 0` or `q ≥ l` | no | no |
//! | [`Walls`] | `boundary_y = "walls"` | none | no | contact law, flat rigid walls at 0 and l | no |
//! | [`Reflect`] | `boundary_y = "reflect"` | mirrors: `q ← −q` or `2l − q`, `v ← −v` | no | no | no |
//!
//! A grain that exits is reinserted at the inlet and counted (by the step, `crate::stepping`);
//! placement and reinsertion draw its coordinate along an axis in [`Boundary::centres`].
//!
//! The configuration names the boundaries by the enums [`BoundaryX`] and [`BoundaryY`]
//! (defined in `crate::config`, re-exported here), and
//! `for_boundaries!` is the one place where their values meet the types: it runs a body
//! with `X` and `Y` bound to the configuration's types. [`Edges`] gives the same properties as
//! values for the code outside the loops (the neighbour list's periodic images, placement,
//! reinsertion, the ballistic scheme's bands). A new boundary is its type (a module here), its
//! variant in one of the enums (in `crate::config`, beside its row of the key table) and its arm in `for_boundaries!` (docs/architecture.md).

mod reflect;

pub use reflect::Reflect;

pub use crate::config::{BoundaryX, BoundaryY};
use crate::state::grain::RADIUS;
use wide::{f64x4, CmpGe, CmpLt};

/// A boundary of the box along one axis (module docs): its behaviour as associated constants
/// and functions, so that the loops generic over it are compiled for it.
pub trait Boundary: Copy + Send + Sync + 'static {
    /// The configuration's name of it (`flow.boundary_x` or `flow.boundary_y`); the engine
    /// reads it only in its tests' messages.
    #[cfg_attr(not(test), allow(dead_code))]
    const NAME: &'static str;
    /// Periodic: the drift wraps a grain that crosses one edge round to the other, and
    /// separations across it are taken by the minimum image (grains touch across it).
    const PERIODIC: bool;
    /// A grain whose centre crosses it (`q < 0` or `q ≥ l` after the drift) leaves the box;
    /// the engine reinserts it at the inlet and counts the exit.
    const EXITS: bool;
    /// A flat rigid wall at 0 and at l that pushes on a grain touching it by the contact law
    /// (a grain–surface contact, normal into the box; the engine's wall contacts, along y).
    const WALL: bool;

    /// The range `[lo, hi)` of grain centres along this axis at the initial placement and at
    /// a reinsertion, in a box of length `l`.
    fn centres(l: f64) -> (f64, f64);

    /// The boundary's act on coordinate `q` (just drifted, within one box length of
    /// `[0, l)`) of a grain of velocity component `v`: the coordinate and velocity it leaves;
    /// adds 1 to `out` for a grain that left the box ([`Boundary::EXITS`]).
    fn drift(q: f64, v: f64, l: f64, out: &mut usize) -> (f64, f64);

    /// [`Boundary::drift`] of four grains at once, lane by lane with the same arithmetic;
    /// `out` gets 1 in the lanes of grains that left the box.
    fn drift4(q: f64x4, v: f64x4, l: f64x4, out: &mut f64x4) -> (f64x4, f64x4);

    /// The component along this axis of the separation `d = q_i − q_j` of two grains: the
    /// minimum image when periodic, else `d` itself.
    #[inline(always)]
    fn separation(d: f64, l: f64) -> f64 {
        min_image(d, l, Self::PERIODIC)
    }
}

/// Minimum-image component along a periodic length `l` (inputs differ by less than `1.5 l`).
#[inline(always)]
pub(crate) fn min_image(d: f64, l: f64, periodic: bool) -> f64 {
    if periodic {
        if d > 0.5 * l {
            d - l
        } else if d < -0.5 * l {
            d + l
        } else {
            d
        }
    } else {
        d
    }
}

/// Periodic: a grain leaving at one edge re-enters at the other; distances by the minimum image.
#[derive(Debug, Clone, Copy, Default)]
pub struct Periodic;

impl Boundary for Periodic {
    const NAME: &'static str = "periodic";
    const PERIODIC: bool = true;
    const EXITS: bool = false;
    const WALL: bool = false;
    fn centres(l: f64) -> (f64, f64) {
        (0.0, l)
    }
    #[inline(always)]
    fn drift(q: f64, v: f64, l: f64, _out: &mut usize) -> (f64, f64) {
        (wrap1(q, l), v)
    }
    #[inline(always)]
    fn drift4(q: f64x4, v: f64x4, l: f64x4, _out: &mut f64x4) -> (f64x4, f64x4) {
        (wrap4(q, l), v)
    }
}

/// A grain crossing an edge leaves (counted by the engine as an exit of this axis).
#[inline(always)]
fn exit1(q: f64, l: f64, out: &mut usize) {
    // A branch, not a sum of the comparisons: grains leave rarely.
    if q < 0.0 || q >= l {
        *out += 1;
    }
}

/// [`exit1`] of four lanes.
#[inline(always)]
fn exit4(q: f64x4, l: f64x4, out: &mut f64x4) {
    let zero = f64x4::ZERO;
    *out += (q.cmp_lt(zero) | q.cmp_ge(l)).blend(f64x4::ONE, zero);
}

/// The x boundary `"reinsert"`: a grain leaving at x ≥ L_X (downstream) or x < 0 (upstream)
/// is reinserted at the inlet x = d/2; grains are placed within `[d/2, L_X − d/2)`.
#[derive(Debug, Clone, Copy, Default)]
pub struct Inlet;

impl Boundary for Inlet {
    const NAME: &'static str = "reinsert";
    const PERIODIC: bool = false;
    const EXITS: bool = true;
    const WALL: bool = false;
    fn centres(l: f64) -> (f64, f64) {
        (RADIUS, l - RADIUS)
    }
    #[inline(always)]
    fn drift(q: f64, v: f64, l: f64, out: &mut usize) -> (f64, f64) {
        exit1(q, l, out);
        (q, v)
    }
    #[inline(always)]
    fn drift4(q: f64x4, v: f64x4, l: f64x4, out: &mut f64x4) -> (f64x4, f64x4) {
        exit4(q, l, out);
        (q, v)
    }
}

/// The y boundary `"reinsert"` (open): a grain leaving through y = 0 or y = L_Y is reinserted
/// at the inlet (a lateral exit); grains are placed anywhere in `[0, L_Y)`.
#[derive(Debug, Clone, Copy, Default)]
pub struct Open;

impl Boundary for Open {
    const NAME: &'static str = "reinsert";
    const PERIODIC: bool = false;
    const EXITS: bool = true;
    const WALL: bool = false;
    fn centres(l: f64) -> (f64, f64) {
        (0.0, l)
    }
    #[inline(always)]
    fn drift(q: f64, v: f64, l: f64, out: &mut usize) -> (f64, f64) {
        exit1(q, l, out);
        (q, v)
    }
    #[inline(always)]
    fn drift4(q: f64x4, v: f64x4, l: f64x4, out: &mut f64x4) -> (f64x4, f64x4) {
        exit4(q, l, out);
        (q, v)
    }
}

/// The y boundary `"walls"`: flat rigid walls at y = 0 and y = L_Y, touched by the grains'
/// surfaces and pushing by the contact law; grains are placed clear of them, in
/// `[d/2, L_Y − d/2)`. The drift does nothing at them (the force keeps the grains inside).
#[derive(Debug, Clone, Copy, Default)]
pub struct Walls;

impl Boundary for Walls {
    const NAME: &'static str = "walls";
    const PERIODIC: bool = false;
    const EXITS: bool = false;
    const WALL: bool = true;
    fn centres(l: f64) -> (f64, f64) {
        (RADIUS, l - RADIUS)
    }
    #[inline(always)]
    fn drift(q: f64, v: f64, _l: f64, _out: &mut usize) -> (f64, f64) {
        (q, v)
    }
    #[inline(always)]
    fn drift4(q: f64x4, v: f64x4, _l: f64x4, _out: &mut f64x4) -> (f64x4, f64x4) {
        (q, v)
    }
}

/// Wraps coordinates that left `[0, l)` by less than `l` back into it, lane by lane, as
/// selects rather than branches.
#[inline(always)]
pub(crate) fn wrap4(v: f64x4, l: f64x4) -> f64x4 {
    let zero = f64x4::ZERO;
    let w = v + v.cmp_lt(zero).blend(l, zero) - v.cmp_ge(l).blend(l, zero);
    // v + l can round up to l for tiny negative v.
    w.cmp_ge(l).blend(zero, w)
}

/// [`wrap4`] of one value. A coordinate strictly inside `(0, l)`, nearly every one, is
/// returned as it is, which is what the selects give it (`v + 0 − 0 = v` for `v ≠ 0`), after
/// one test instead of the selects.
#[inline(always)]
pub(crate) fn wrap1(v: f64, l: f64) -> f64 {
    if v > 0.0 && v < l {
        return v;
    }
    let w = v + if v < 0.0 { l } else { 0.0 } - if v >= l { l } else { 0.0 };
    if w >= l {
        0.0
    } else {
        w
    }
}

/// Runs `$body` with `$y` the type of the y boundary `$by` (a [`BoundaryY`]).
macro_rules! for_boundary_y {
    ($by:expr, $y:ident => $body:expr) => {
        match $by {
            $crate::scene::boundary::BoundaryY::Periodic => {
                type $y = $crate::scene::boundary::Periodic;
                $body
            }
            $crate::scene::boundary::BoundaryY::Walls => {
                type $y = $crate::scene::boundary::Walls;
                $body
            }
            $crate::scene::boundary::BoundaryY::Reinsert => {
                type $y = $crate::scene::boundary::Open;
                $body
            }
            $crate::scene::boundary::BoundaryY::Reflect => {
                type $y = $crate::scene::boundary::Reflect;
                $body
            }
        }
    };
}
pub(crate) use for_boundary_y;

/// Runs `$body` with `$x`, `$y` the types ([`Boundary`]) of the boundaries of `$flow` (a
/// `FlowConfig`): the one place where the configuration's boundary values meet their types,
/// so that what `$body` calls is compiled for them.
macro_rules! for_boundaries {
    ($flow:expr, $x:ident, $y:ident => $body:expr) => {{
        let flow: &$crate::config::FlowConfig = $flow;
        match flow.boundary_x {
            $crate::scene::boundary::BoundaryX::Reinsert => {
                type $x = $crate::scene::boundary::Inlet;
                $crate::scene::boundary::for_boundary_y!(flow.boundary_y, $y => $body)
            }
            $crate::scene::boundary::BoundaryX::Periodic => {
                type $x = $crate::scene::boundary::Periodic;
                $crate::scene::boundary::for_boundary_y!(flow.boundary_y, $y => $body)
            }
        }
    }};
}
pub(crate) use for_boundaries;

/// What one boundary is, as values ([`Boundary`]'s constants and centre range).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edge {
    /// [`Boundary::PERIODIC`].
    pub periodic: bool,
    /// [`Boundary::EXITS`].
    pub exits: bool,
    /// [`Boundary::WALL`].
    pub wall: bool,
    /// [`Boundary::centres`] for the box's length along the axis.
    pub centres: (f64, f64),
}

impl Edge {
    /// The values of boundary `B` in a box of length `l`.
    pub fn of<B: Boundary>(l: f64) -> Self {
        Self {
            periodic: B::PERIODIC,
            exits: B::EXITS,
            wall: B::WALL,
            centres: B::centres(l),
        }
    }
}

/// The two boundaries of a configuration as values, for the code outside the loops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edges {
    /// Along the flow.
    pub x: Edge,
    /// Across the flow.
    pub y: Edge,
}

impl Edges {
    /// The boundaries of `config` (its `flow.boundary_x`, `flow.boundary_y`) in its box.
    pub fn of(config: &crate::config::Config) -> Self {
        let (lx, ly) = (config.system.lx, config.system.ly);
        for_boundaries!(&config.flow, X, Y => Self {
            x: Edge::of::<X>(lx),
            y: Edge::of::<Y>(ly),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The four-lane drift of every boundary is its one-grain drift in each lane, and the
    /// exits are counted alike.
    #[test]
    fn drift4_is_drift_lane_by_lane() {
        fn check<B: Boundary>() {
            let l = 10.0;
            let qs = [-0.25, 0.0, 3.0, 9.999999, 10.0, 10.5, -1e-17, 19.0];
            for q in qs.chunks(4) {
                let v = [1.0, -2.0, 3.0, -4.0];
                let mut out4 = f64x4::ZERO;
                let (q4, v4) = B::drift4(
                    f64x4::new([q[0], q[1], q[2], q[3]]),
                    f64x4::new(v),
                    f64x4::splat(l),
                    &mut out4,
                );
                let mut out = 0;
                for k in 0..4 {
                    let (a, b) = B::drift(q[k], v[k], l, &mut out);
                    assert_eq!(a.to_bits(), q4.to_array()[k].to_bits(), "{}", B::NAME);
                    assert_eq!(b.to_bits(), v4.to_array()[k].to_bits(), "{}", B::NAME);
                }
                assert_eq!(out as f64, out4.reduce_add(), "{}", B::NAME);
            }
        }
        check::<Periodic>();
        check::<Inlet>();
        check::<Open>();
        check::<Walls>();
        check::<Reflect>();
    }
}
