//! Bit-identical results whatever the thread count: one run of the large system with
//! `run.threads` = 1, 2 and 4 gives the same grain state and obstacle forces to the last bit
//! (parallel work is chunked independently of the thread count and accumulated in a fixed
//! order; rapier's `thread_count_determinism` test is the model). Checked for both layouts:
//! grains in their own order, and sorted by cell into one slab per thread (`run.reorder`).

use granlift::engine::{Config, Simulation};

fn sim(threads: u64, reorder: bool) -> Simulation {
    let mut cfg = Config::paper_system(true);
    cfg.run.threads = threads;
    cfg.run.reorder = reorder;
    let mut sim = Simulation::new(cfg).unwrap();
    stir(&mut sim);
    sim
}

/// Gives the grains scattered velocities (a fixed pseudo-random pattern), so that they
/// collide everywhere from the first steps, across slab boundaries too (the stream's initial
/// state moves them all at (U, 0), and they would collide only near the obstacle for a while).
/// By identity, so that sorted and unsorted runs get the same velocities.
pub(crate) fn stir(sim: &mut Simulation) {
    let ids = sim.ids().to_vec();
    let p = sim.particles_mut();
    for (i, &id) in ids.iter().enumerate() {
        let h = (id as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        let (a, b) = ((h >> 11) % 1000, (h >> 31) % 1000);
        p.vx[i] += 3.0 * (a as f64 / 500.0 - 1.0);
        p.vy[i] += 3.0 * (b as f64 / 500.0 - 1.0);
    }
    sim.refresh_forces();
}

/// The grains' positions, velocities and spins as bits, then their identities (storage order).
pub(crate) fn state_bits(sim: &Simulation) -> Vec<u64> {
    let p = sim.particles();
    p.x.iter()
        .chain(&p.y)
        .chain(&p.vx)
        .chain(&p.vy)
        .chain(&p.omega)
        .map(|v| v.to_bits())
        .chain(sim.ids().iter().map(|&i| i as u64))
        .collect()
}

fn run(threads: u64, reorder: bool) -> (Vec<u64>, Vec<u64>) {
    let mut sim = sim(threads, reorder);
    sim.set_measuring(true);
    sim.advance(600, &mut |_| {}).unwrap();
    assert!(
        sim.neighbor_rebuilds() > 5,
        "the run must cross rebuilds (and re-sorts)"
    );
    let state = state_bits(&sim);
    let mut forces: Vec<u64> = sim.obstacle_force().iter().map(|v| v.to_bits()).collect();
    // The accumulators (force blocks, profiles, arcs, diagnostics), through their exact JSON.
    let meas = serde_json::to_string(sim.measurements()).unwrap();
    assert!(sim.measurements().diagnostics.obstacle_contacts > 0);
    forces.extend(meas.bytes().map(u64::from));
    (state, forces)
}

#[test]
fn same_bits_with_1_2_and_4_threads() {
    let one = run(1, false);
    assert_eq!(one, run(2, false), "2 threads differ from 1");
    assert_eq!(one, run(4, false), "4 threads differ from 1");
}

#[test]
fn same_bits_with_1_2_and_4_threads_sorted_into_slabs() {
    let one = run(1, true);
    assert_eq!(one, run(2, true), "2 threads differ from 1");
    assert_eq!(one, run(4, true), "4 threads differ from 1");
    assert_ne!(one, run(1, false), "sorting must change the storage order");
}

/// Sorting changes only the storage order and the order of the force sums: over a few steps
/// (before rounding differences grow) every grain, found by its identity, is where the
/// unsorted run puts it, and the ids are a permutation.
#[test]
fn sorting_keeps_each_grain_s_identity() {
    let (mut a, mut b) = (sim(1, false), sim(2, true));
    let mut ids = b.ids().to_vec();
    ids.sort_unstable();
    assert!(ids.iter().enumerate().all(|(k, &i)| k == i as usize));
    assert!(b.ids().iter().enumerate().any(|(k, &i)| k != i as usize));
    a.advance(30, &mut |_| {}).unwrap();
    b.advance(30, &mut |_| {}).unwrap();
    let (sa, sb) = (a.full_step_state(), b.full_step_state());
    let worst = (0..sa.len())
        .map(|i| {
            (sa.x[i] - sb.x[i])
                .abs()
                .max((sa.y[i] - sb.y[i]).abs())
                .max((sa.vx[i] - sb.vx[i]).abs())
                .max((sa.vy[i] - sb.vy[i]).abs())
        })
        .fold(0.0f64, f64::max);
    assert!(worst < 1e-9, "largest difference {worst}");
    assert!(b.neighbor_rebuilds() >= 2);
}

/// `cfg` sorted into `threads` slabs, stirred, run `steps` measured steps: the state's bits
/// (identity order) and the accumulators' exact JSON.
fn sorted_run(mut cfg: Config, threads: u64, steps: u64) -> (Vec<u64>, String) {
    cfg.run.reorder = true;
    cfg.run.threads = threads;
    let mut sim = Simulation::new(cfg).unwrap();
    stir(&mut sim);
    sim.set_measuring(true);
    sim.advance(steps, &mut |_| {}).unwrap();
    let s = sim.full_step_state();
    let bits = s.x.iter().chain(&s.y).chain(&s.vx).chain(&s.vy);
    let bits = bits.map(|v| v.to_bits()).collect();
    (bits, serde_json::to_string(sim.measurements()).unwrap())
}

/// Every boundary and the ideal stream, sorted into 1 and 3 slabs (an odd count, so slabs of
/// unequal size): the same bits.
#[test]
fn sorted_slabs_give_the_same_bits_for_every_boundary() {
    use granlift::engine::{BoundaryX, BoundaryY};
    let cases = [
        (BoundaryX::Reinsert, BoundaryY::Walls, true),
        (BoundaryX::Reinsert, BoundaryY::Reinsert, true),
        (BoundaryX::Reinsert, BoundaryY::Reflect, true),
        (BoundaryX::Periodic, BoundaryY::Periodic, true),
        (BoundaryX::Reinsert, BoundaryY::Periodic, false),
    ];
    for (bx, by, grain_grain) in cases {
        let mut cfg = Config::paper_system(false);
        cfg.system.n = 1500;
        cfg.flow.boundary_x = bx;
        cfg.flow.boundary_y = by;
        cfg.flow.grain_grain = grain_grain;
        assert_eq!(
            sorted_run(cfg.clone(), 1, 400),
            sorted_run(cfg, 3, 400),
            "{bx:?} {by:?} grain_grain {grain_grain}"
        );
    }
}

/// A dense stream with a wide spread of reinsertion velocities, so that freshly reinserted
/// grains collide before the next rebuild — also with grains of other slabs (a reinserted grain
/// keeps its index, hence its slab, but lands at a random y): 1 and 3 slabs, the same bits.
#[test]
fn sorted_slabs_give_the_same_bits_with_fresh_grains_in_contact() {
    let mut cfg = Config::default();
    cfg.system.n = 700;
    cfg.system.lx = 40.0;
    cfg.system.ly = 40.0;
    cfg.obstacle.a = 6.0;
    cfg.flow.f = 0.5;
    assert_eq!(sorted_run(cfg.clone(), 1, 3000), sorted_run(cfg, 3, 3000));
}
