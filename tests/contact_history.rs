//! The history contact laws (`contact.law = "hooke_history"` and `"hertz_history"`) against
//! LAMMPS' `pair gran/hooke/history` and `pair gran/hertz/history`, and their per-contact
//! state following the contact through the engine's bookkeeping.
//!
//! `LAMMPS` below holds what LAMMPS (29 Sep 2021, Debian's `lammps`) gives for a glancing
//! collision of two free grains (benches/lammps/history.sh regenerates it;
//! examples/glancing.rs is granlift's side). Two checks, because the codes place the contact
//! point differently: LAMMPS takes each grain's lever arm as its full radius, granlift as the
//! distance to the middle of the overlap, `r − δ/2` (docs/model.md). So
//! - the contact kernels, integrated with LAMMPS' lever arms and its velocity Verlet, give
//!   LAMMPS' numbers to rounding (1e-12), for the three laws;
//! - the engine, with its own lever arms, differs from LAMMPS by no more than the lever arms'
//!   relative difference `δ_max/d` times the speeds involved, `δ_max` the largest overlap of
//!   the collision (`v_n/√(2κ)` for the linear laws, `(5 m_eff v_n²/(4κ√R_eff))^{2/5}` for
//!   Hertz: the law's own [`Model::resolution`]).

use granlift::contact::{
    BodyVelocity, ContactGeometry, ContactLaw, Law, Model, NormalLaw, Pair, TangentialLaw, Vector,
};
use granlift::engine::{BoundaryX, Config, ContactLawKind, Particles, Simulation};

/// `(law, speed, impact parameter, initial spin of grain 0, [vx0, vy0, ω0, vx1, vy1, ω1])`
/// after `4/speed` time units, from LAMMPS (κ = 50000, κ_t = 2κ/7, γ_n = 10, γ_t = 0.1,
/// μ = 1, Δt = 0.001, grains of diameter 1 and mass 1, disk inertia).
/// Printed by LAMMPS with `%.17e`, all digits kept.
#[rustfmt::skip]
#[allow(clippy::excessive_precision)]
const LAMMPS: [(&str, f64, f64, f64, [f64; 6]); 12] = [
    ("hooke", 1.0, 0.6, 0.0, [3.7661889384697378e-01, -4.6999027717258646e-01, 1.2002387254602322e-03, 6.2338110615302633e-01, 4.6999027717258646e-01, 1.2002387254602322e-03]),
    ("hooke", 10.0, 0.3, 0.0, [1.2107784415758209e+00, -2.9075281337217906e+00, 6.1048492757541789e-03, 8.7892215584241740e+00, 2.9075281337217906e+00, 6.1048492757541789e-03]),
    ("hooke", 1.0, 0.8, -5.0, [6.5017917360983657e-01, -4.6743145996316182e-01, -4.9934070521143568e+00, 3.4982082639016360e-01, 4.6743145996316182e-01, 6.5929478856437147e-03]),
    ("hooke", 3.0, 0.5, 20.0, [8.3104718481748696e-01, -1.2782747625520714e+00, 1.9983038068150883e+01, 2.1689528151825122e+00, 1.2782747625520714e+00, -1.6961931849115455e-02]),
    ("hooke_history", 1.0, 0.6, 0.0, [2.5703564855770067e-01, -3.1212131250280117e-01, 7.9182769354500626e-01, 7.4296435144229922e-01, 3.1212131250280117e-01, 7.9182769354500626e-01]),
    ("hooke_history", 10.0, 0.3, 0.0, [8.6916532892475873e-01, -1.9144122092576570e+00, 4.1064835819395000e+00, 9.1308346710752435e+00, 1.9144122092576570e+00, 4.1064835819395000e+00]),
    ("hooke_history", 1.0, 0.8, -5.0, [1.8102484146004627e-01, -1.1903329418220562e-01, -2.6592488494274660e+00, 8.1897515853995351e-01, 1.1903329418220562e-01, 2.3407511505725336e+00]),
    ("hooke_history", 3.0, 0.5, 20.0, [2.1376442563435685e+00, -3.3902832704938666e+00, 1.0108236475098725e+01, 8.6235574365643120e-01, 3.3902832704938666e+00, -9.8917635249012790e+00]),
    ("hertz_history", 1.0, 0.6, 0.0, [2.5479959276112885e-01, -3.2757705129562315e-01, 7.7709609928856183e-01, 7.4520040723887138e-01, 3.2757705129562315e-01, 7.7709609928856183e-01]),
    ("hertz_history", 10.0, 0.3, 0.0, [8.2981464528014104e-01, -2.1755675172712183e+00, 4.1549286415506055e+00, 9.1701853547198553e+00, 2.1755675172712183e+00, 4.1549286415506055e+00]),
    ("hertz_history", 1.0, 0.8, -5.0, [1.7724840485753268e-01, -1.2823628100374510e-01, -2.6447845969207200e+00, 8.2275159514246743e-01, 1.2823628100374510e-01, 2.3552154030792791e+00]),
    ("hertz_history", 3.0, 0.5, 20.0, [2.2377043400700103e+00, -3.3409413504642345e+00, 1.0375419640404697e+01, 7.6229565992999115e-01, 3.3409413504642345e+00, -9.6245803595952992e+00]),
];

fn kind(law: &str) -> ContactLawKind {
    ContactLawKind::from_name(law).unwrap()
}

/// The law of the table: κ = 50000, γ_n = 10, γ_t = 0.1, μ = 1, κ_t = 2κ/7 for a history law.
fn table_law(law: &str) -> Law {
    let kappa = 50_000.0;
    let tangential = if kind(law).keeps_history() {
        TangentialLaw::with_spring(0.1, 1.0, 2.0 * kappa / 7.0)
    } else {
        TangentialLaw::new(0.1, 1.0)
    };
    let params = ContactLaw {
        normal: NormalLaw::new(kappa, 10.0, false).unwrap(),
        tangential: tangential.unwrap(),
    };
    Law::new(kind(law), params).unwrap()
}

fn steps(speed: f64) -> u64 {
    (4.0 / speed / 0.001f64).ceil() as u64
}

/// The collision through the engine; `edit` changes the configuration first.
fn engine(law: &str, speed: f64, b: f64, spin: f64, edit: impl Fn(&mut Config)) -> [f64; 6] {
    engine_as(law, speed, b, spin, edit, false)
}

/// [`engine`], with the grains' identities swapped when `swap` (the result in the same order).
fn engine_as(
    law: &str,
    speed: f64,
    b: f64,
    spin: f64,
    edit: impl Fn(&mut Config),
    swap: bool,
) -> [f64; 6] {
    let mut cfg = Config::default();
    (cfg.system.lx, cfg.system.ly) = (20.0, 20.0);
    cfg.flow.boundary_x = BoundaryX::Periodic;
    cfg.obstacle.enabled = false;
    cfg.contact.law = kind(law);
    edit(&mut cfg);
    let (s, t) = if swap { (1, 0) } else { (0, 1) };
    let mut state = Particles::zeroed(2);
    (state.x[s], state.y[s], state.vx[s], state.omega[s]) = (5.0, 10.0, speed, spin);
    (state.x[t], state.y[t]) = (8.0, 10.0 + b);
    let mut sim = Simulation::with_state(cfg, state).unwrap();
    let mut held = 0;
    for _ in 0..steps(speed) {
        sim.step().unwrap();
        held = held.max(sim.history_contacts());
    }
    // The history law holds the contact while it lasts and forgets it after.
    let expect = usize::from(kind(law).keeps_history());
    assert_eq!((held, sim.history_contacts()), (expect, 0), "{law}");
    let p = sim.full_step_state();
    [p.vx[s], p.vy[s], p.omega[s], p.vx[t], p.vy[t], p.omega[t]]
}

/// The collision with the contact kernels alone, LAMMPS' lever arms (the full radius) and its
/// velocity Verlet (`fix nve/sphere disc`: half kick, drift, forces, half kick).
fn lammps_like(law: &str, speed: f64, b: f64, spin: f64) -> [f64; 6] {
    let (dt, r, m, inertia) = (0.001, 0.5, 1.0, 0.125);
    let law = table_law(law);
    let mut x = [Vector::new(5.0, 10.0), Vector::new(8.0, 10.0 + b)];
    let mut v = [Vector::new(speed, 0.0), Vector::zeros()];
    let mut w = [spin, 0.0];
    let (mut f, mut t) = ([Vector::zeros(); 2], [0.0; 2]);
    let mut xi = Vector::zeros();
    for _ in 0..steps(speed) {
        for k in 0..2 {
            v[k] += f[k] * (0.5 * dt / m);
            w[k] += t[k] * (0.5 * dt / inertia);
            x[k] += v[k] * dt;
        }
        let delta = x[0] - x[1];
        let dist = delta.norm();
        (f, t) = ([Vector::zeros(); 2], [0.0; 2]);
        if dist < 2.0 * r {
            let n = delta / dist;
            let g = ContactGeometry {
                normal: n,
                overlap: 2.0 * r - dist,
                arm_i: -n * r,
                arm_j: n * r,
                m_eff: 0.5 * m,
                m_t_over_dt: f64::INFINITY,
                r_eff: 0.5 * r,
            };
            let body = |k: usize| BodyVelocity {
                v: v[k],
                omega: w[k],
            };
            let (c, next) = granlift::contact::for_law!(law, l => l.force(&g, &body(0), &body(1), xi, dt, true));
            (f, t, xi) = ([c.force, -c.force], [c.torque_i, c.torque_j], next);
        } else {
            xi = Vector::zeros();
        }
        for k in 0..2 {
            v[k] += f[k] * (0.5 * dt / m);
            w[k] += t[k] * (0.5 * dt / inertia);
        }
    }
    [v[0].x, v[0].y, w[0], v[1].x, v[1].y, w[1]]
}

#[test]
fn kernels_with_lammps_lever_arms_reproduce_lammps() {
    for (law, speed, b, spin, want) in LAMMPS {
        let got = lammps_like(law, speed, b, spin);
        for (g, l) in got.iter().zip(want) {
            assert!(
                (g - l).abs() <= 1e-12 * (1.0 + l.abs()),
                "{law} V={speed} b={b} ω={spin}: {got:?} vs LAMMPS {want:?}"
            );
        }
    }
}

#[test]
fn engine_agrees_with_lammps_within_the_lever_arm_difference() {
    for (law, speed, b, spin, want) in LAMMPS {
        let got = engine(law, speed, b, spin, |_| {});
        let v_n = speed * (1.0 - b * b).sqrt();
        let pair = Pair {
            m_eff: 0.5,
            r_eff: 0.25,
            inv_m_t: 6.0,
        };
        let delta_max = table_law(law).resolution(&pair, v_n).max_overlap;
        let bound = delta_max * (speed + 0.5 * spin.abs());
        let worst = got
            .iter()
            .zip(want)
            .map(|(g, l)| (g - l).abs())
            .fold(0.0, f64::max);
        assert!(
            worst <= bound,
            "{law} V={speed} b={b} ω={spin}: differs by {worst:e} > {bound:e}: {got:?} vs {want:?}"
        );
    }
    // The bound is tight enough to tell the laws apart: the viscous law misses the history
    // law's LAMMPS numbers by ten times more.
    let (_, speed, b, spin, want) = LAMMPS[4];
    let viscous = engine("hooke", speed, b, spin, |_| {});
    let bound = speed * (1.0 - b * b).sqrt() / (2.0 * 50_000.0f64).sqrt() * speed;
    assert!((viscous[0] - want[0]).abs() > 10.0 * bound);
}

/// The contact's state is named by the grains' identities, so it survives what moves a
/// contact around in the engine's bookkeeping: a neighbour-list rebuild at every step (a tiny
/// skin), the identities the other way round (the displacement is stored for the lower one),
/// the grains sorted by cell and into slabs on two threads.
#[test]
fn history_follows_the_contact_through_rebuilds_and_slabs() {
    let (speed, b, spin) = (1.0, 0.6, 0.0);
    // The stepped scheme throughout: under the ballistic one the skin changes how long the
    // grains fly in closed form, which changes the rounding (≈ 1e-11 here), not the history.
    let stepped = |c: &mut Config| c.run.ballistic = false;
    let plain = engine_as("hooke_history", speed, b, spin, stepped, false);
    let tiny_skin = |c: &mut Config| (c.run.skin, c.run.ballistic) = (0.001, false);
    type Edit<'a> = &'a dyn Fn(&mut Config);
    let variants: [(&str, Edit, bool); 4] = [
        ("rebuilt every step", &tiny_skin, false),
        ("identities swapped, rebuilt every step", &tiny_skin, true),
        ("sorted by cell", &|c| c.run.reorder = true, false),
        (
            "two threads, slabs",
            &|c| (c.run.reorder, c.run.threads) = (true, 2),
            true,
        ),
    ];
    for (what, edit, swap) in variants {
        let got = engine_as("hooke_history", speed, b, spin, edit, swap);
        for (g, p) in got.iter().zip(plain) {
            assert!((g - p).abs() <= 1e-12, "{what}: {got:?} vs {plain:?}");
        }
    }
}

/// In a stream, with contacts everywhere: the history law gives the same bits on one thread
/// and two, with the grains in their own order (the parallel chunked pair loop) and sorted
/// into slabs (each slab writing its own grains' contacts), and a checkpoint taken while
/// contacts are held continues bit for bit.
#[test]
fn stream_with_history_is_thread_count_independent_and_checkpoints() {
    for reorder in [false, true] {
        let run = |threads: u64| {
            let mut cfg = Config::paper_system(true);
            cfg.contact.law = ContactLawKind::HookeHistory;
            (cfg.run.threads, cfg.run.reorder) = (threads, reorder);
            let mut sim = Simulation::new(cfg).unwrap();
            crate::engine_threads::stir(&mut sim);
            sim.set_measuring(true);
            sim.advance(300, &mut |_| {}).unwrap();
            let held = (sim.history_contacts(), sim.neighbor_rebuilds());
            assert!(held.0 > 50 && held.1 > 3, "{held:?}");
            sim
        };
        let (one, two) = (run(1), run(2));
        let bits = crate::engine_threads::state_bits;
        assert_eq!(
            bits(&one),
            bits(&two),
            "reorder {reorder}: 2 threads differ"
        );
        // The accumulators too (the summaries differ: they name the thread count).
        let meas = |s: &Simulation| serde_json::to_string(s.measurements()).unwrap();
        assert_eq!(meas(&one), meas(&two), "reorder {reorder}");
    }
    for (threads, reorder) in [(1, false), (2, true)] {
        let mut cfg = crate::engine_checkpoint::config(threads, reorder);
        cfg.contact.law = ContactLawKind::HookeHistory;
        let mut a = Simulation::new(cfg).unwrap();
        a.advance(400, &mut |_| {}).unwrap();
        a.set_measuring(true);
        a.advance(333, &mut |_| {}).unwrap();
        assert!(a.history_contacts() > 0, "saved while contacts are held");
        let mut b = Simulation::from_checkpoint(&a.checkpoint().unwrap()).unwrap();
        a.advance(517, &mut |_| {}).unwrap();
        b.advance(517, &mut |_| {}).unwrap();
        assert_eq!(
            crate::engine_checkpoint::fingerprint(&a),
            crate::engine_checkpoint::fingerprint(&b),
            "{threads} threads, reorder {reorder}"
        );
    }
}
