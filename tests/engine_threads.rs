//! Bit-identical results whatever the thread count: one run of the large system with
//! `run.threads` = 1, 2 and 4 gives the same grain state and obstacle forces to the last bit
//! (parallel work is chunked independently of the thread count and accumulated in a fixed
//! order; rapier's `thread_count_determinism` test is the model).

use granlift::engine::{Config, Simulation};

fn run(threads: i64) -> (Vec<u64>, Vec<u64>) {
    let mut cfg = Config::paper_system(true);
    cfg.run.threads = threads;
    let mut sim = Simulation::new(cfg).unwrap();
    sim.set_measuring(true);
    sim.advance(600, &mut |_| {}).unwrap();
    let p = sim.particles();
    let state =
        p.x.iter()
            .chain(&p.y)
            .chain(&p.vx)
            .chain(&p.vy)
            .chain(&p.omega)
            .map(|v| v.to_bits())
            .collect();
    let forces = sim.obstacle_force().iter().map(|v| v.to_bits()).collect();
    (state, forces)
}

#[test]
fn same_bits_with_1_2_and_4_threads() {
    let one = run(1);
    assert_eq!(one, run(2), "2 threads differ from 1");
    assert_eq!(one, run(4), "4 threads differ from 1");
}
