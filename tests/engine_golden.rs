//! Golden regression: the mean obstacle force over, and the grain state after, 1000 steps of
//! a seeded small system under the stepped scheme (`run.ballistic = false`), pinned bit for
//! bit, so that any change of results (summation order, a kernel, the integrator) is visible
//! and has to be explained. Regenerate after an intended change with
//! `GRANLIFT_UPDATE_GOLDEN=1 cargo test --test integration golden` and say why in the commit.

use granlift::engine::{Config, Simulation};
use std::collections::BTreeMap;

const FILE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/small_1000.json");

/// The pinned values of the golden case, stepped or under the ballistic scheme
/// (`engine_ballistic` pins the latter).
pub(crate) fn state(ballistic: bool) -> BTreeMap<String, String> {
    let mut cfg = Config::default();
    cfg.run.ballistic = ballistic;
    cfg.system.n = 625;
    cfg.system.lx = 50.0;
    cfg.system.ly = 50.0;
    cfg.system.seed = 2024;
    cfg.obstacle.a = 5.0;
    let mut sim = Simulation::new(cfg).unwrap();
    sim.set_measuring(true);
    sim.advance(1000, &mut |_| {}).unwrap();
    let p = sim.particles();
    // The mean force on the obstacle over the 1000 steps (one block).
    let f = sim.measurements().forces.blocks[0];
    let mut m = BTreeMap::new();
    let hex = |v: f64| format!("{:016x}", v.to_bits());
    for (k, name) in [
        "fx",
        "fy",
        "fx_normal",
        "fy_normal",
        "fx_tangential",
        "fy_tangential",
    ]
    .iter()
    .enumerate()
    {
        m.insert(format!("obstacle_{name}"), hex(f[k]));
    }
    m.insert("sum_fx".into(), hex(p.fx.iter().sum()));
    m.insert("sum_abs_fy".into(), hex(p.fy.iter().map(|v| v.abs()).sum()));
    m.insert(
        "sum_torque_abs".into(),
        hex(p.torque.iter().map(|v| v.abs()).sum()),
    );
    m.insert("sum_x".into(), hex(p.x.iter().sum()));
    m.insert("sum_vy".into(), hex(p.vy.iter().sum()));
    m.insert("x_17".into(), hex(p.x[17]));
    m.insert("omega_17".into(), hex(p.omega[17]));
    m
}

/// Compares `got` with the golden `file`, or writes it there under `GRANLIFT_UPDATE_GOLDEN`.
pub(crate) fn compare(file: &str, got: BTreeMap<String, String>) {
    if std::env::var_os("GRANLIFT_UPDATE_GOLDEN").is_some() {
        std::fs::write(file, serde_json::to_string_pretty(&got).unwrap() + "\n").unwrap();
        return;
    }
    let want: BTreeMap<String, String> =
        serde_json::from_str(&std::fs::read_to_string(file).expect("golden file")).unwrap();
    assert_eq!(
        got, want,
        "results changed; if intended, regenerate (see the module doc of engine_golden) and explain"
    );
}

#[test]
fn golden_forces_after_1000_steps() {
    compare(FILE, state(false));
}
