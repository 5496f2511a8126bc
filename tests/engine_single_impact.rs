//! One grain shot along +x at the obstacle at impact parameter y₀: the momentum it transfers
//! equals the binary-collision prediction `−(1+e) m (v·n̂) n̂`, with n̂ the obstacle normal where
//! the grain centre first reaches the curve parallel to the ellipse at d/2. Summed over
//! impact parameters this is the dilute-stream theory, so this isolates the collision code.

use granlift::engine::{BoundaryX, Config, Particles, Simulation};
use granlift::geom::{Point, Vector};

/// One grain at (30, 50 + y0) shot along +x at 10 into the obstacle of `cfg` (grain–grain
/// contacts off, periodic x), stepped until its contact ends; the simulation then, and whether
/// it touched at all.
pub(crate) fn shoot_one(mut cfg: Config, y0: f64) -> (Simulation, bool) {
    cfg.flow.grain_grain = false;
    cfg.flow.boundary_x = BoundaryX::Periodic;
    let mut p = Particles::zeroed(1);
    p.x[0] = 30.0;
    p.y[0] = 50.0 + y0;
    p.vx[0] = 10.0;
    let mut sim = Simulation::with_state(cfg, p).unwrap();
    let mut touched = false;
    for _ in 0..20_000 {
        sim.step().unwrap();
        let f = sim.particles().fx[0] != 0.0 || sim.particles().fy[0] != 0.0;
        touched |= f;
        if touched && !f {
            break;
        }
    }
    (sim, touched)
}

fn shoot(phi: f64, y0: f64) -> (Vector, Vector) {
    let mut cfg = Config::default();
    cfg.obstacle.phi = phi;
    let (sim, _) = shoot_one(cfg, y0);
    let e = *sim.obstacle().unwrap();
    let q = sim.particles();
    let dp = Vector::new(q.vx[0] - 10.0, q.vy[0]);
    // Prediction: march to the parallel curve, then bisect.
    let dist = |x: f64| e.closest_point(Point::new(x, 50.0 + y0)).distance - 0.5;
    let (mut lo, mut hi) = (30.0, 30.0);
    while dist(hi) > 0.0 && hi < 70.0 {
        lo = hi;
        hi += 0.01;
    }
    for _ in 0..100 {
        let m = 0.5 * (lo + hi);
        if dist(m) > 0.0 {
            lo = m
        } else {
            hi = m
        }
    }
    let n = e.closest_point(Point::new(hi, 50.0 + y0)).normal;
    let ee = 0.93215;
    let pred = -n * ((1.0 + ee) * 10.0 * n.x);
    (dp, pred)
}

#[test]
fn single_impacts_transfer_the_binary_collision_impulse() {
    // The soft contact lasts ~14 steps while the grain slides along the curved surface, so the
    // impulse is that of a normal averaged over the contact: within 2 % of the hard-disk value
    // (closest at head-on impact, largest deviation near grazing).
    for &phi in &[-std::f64::consts::FRAC_PI_4, 0.0] {
        for &y0 in &[-7.0, -4.0, -1.0, 0.0, 2.0, 5.0, 7.5] {
            let (dp, pred) = shoot(phi, y0);
            assert!(
                (dp - pred).norm() < 0.02 * pred.norm(),
                "phi={phi} y0={y0}: {dp:?} vs {pred:?}"
            );
        }
    }
}
