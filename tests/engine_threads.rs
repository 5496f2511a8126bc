//! Bit-identical results whatever the thread count: one run of the large system with
//! `run.threads` = 1, 2 and 4 gives the same grain state and obstacle forces to the last bit
//! (parallel work is chunked independently of the thread count and accumulated in a fixed
//! order; rapier's `thread_count_determinism` test is the model). Checked for both layouts:
//! grains in their own order, and sorted by cell into one slab per thread (`run.reorder`).

use granlift::engine::{Config, Simulation};

fn sim(threads: i64, reorder: bool) -> Simulation {
    let mut cfg = Config::paper_system(true);
    cfg.run.threads = threads;
    cfg.run.reorder = reorder;
    Simulation::new(cfg).unwrap()
}

fn run(threads: i64, reorder: bool) -> (Vec<u64>, Vec<u64>) {
    let mut sim = sim(threads, reorder);
    sim.set_measuring(true);
    sim.advance(600, &mut |_| {}).unwrap();
    assert!(
        sim.neighbor_rebuilds() > 5,
        "the run must cross rebuilds (and re-sorts)"
    );
    let p = sim.particles();
    let state =
        p.x.iter()
            .chain(&p.y)
            .chain(&p.vx)
            .chain(&p.vy)
            .chain(&p.omega)
            .map(|v| v.to_bits())
            .chain(sim.ids().iter().map(|&i| i as u64))
            .collect();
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
