//! Golden regression across the engine's variants: for each contact law, obstacle shape and
//! boundary the engine already had when this file was written, and under both schemes
//! (`run.ballistic`), the mean obstacle force over, and the grain state after, 600 steps of a
//! seeded small system, pinned bit for bit (the laws, shapes and boundaries added since are
//! pinned as they were first merged) (the same quantities as `engine_golden`). A
//! restructuring of the engine must leave every case unchanged; a change of physics must
//! regenerate them with `GRANLIFT_UPDATE_GOLDEN=1 cargo test --test integration golden` and
//! say why in the commit.

use crate::engine_golden::compare;
use granlift::engine::config::{BoundaryX, BoundaryY, ContactLawKind, ObstacleShape};
use granlift::engine::{Config, Simulation};
use std::collections::BTreeMap;

const FILE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/matrix_600.json");

/// A case: its name and its change from the golden base configuration.
type Case = (&'static str, fn(&mut Config));

/// The cases.
fn cases() -> Vec<Case> {
    vec![
        ("hooke", |_| {}),
        ("hooke_clip", |c| c.contact.clip = true),
        ("hooke_history", |c| {
            c.contact.law = ContactLawKind::HookeHistory
        }),
        ("hooke_history_walls", |c| {
            c.contact.law = ContactLawKind::HookeHistory;
            c.flow.boundary_y = BoundaryY::Walls;
        }),
        ("walls", |c| c.flow.boundary_y = BoundaryY::Walls),
        ("open_y", |c| c.flow.boundary_y = BoundaryY::Reinsert),
        ("periodic_x", |c| c.flow.boundary_x = BoundaryX::Periodic),
        ("rectangle", |c| {
            c.obstacle.shape = ObstacleShape::Rectangle;
            c.obstacle.k = 0.3;
            c.obstacle.phi = -0.6;
        }),
        ("ellipse_k05_phi", |c| {
            c.obstacle.k = 0.5;
            c.obstacle.phi = -std::f64::consts::FRAC_PI_4;
            c.contact.gamma_n = Some(100.0);
        }),
        ("ideal_stream", |c| c.flow.grain_grain = false),
        // Added with the laws, shapes and boundaries that came after the file was first written.
        ("hertz_history", |c| {
            c.contact.law = ContactLawKind::HertzHistory
        }),
        ("hertz_history_walls", |c| {
            c.contact.law = ContactLawKind::HertzHistory;
            c.flow.boundary_y = BoundaryY::Walls;
        }),
        ("polygon", |c| {
            c.obstacle.shape = ObstacleShape::Polygon;
            c.obstacle.vertices = Some(vec![[-4.0, -1.0], [4.0, -2.0], [3.0, 2.0], [-3.5, 1.5]]);
        }),
        ("reflect", |c| c.flow.boundary_y = BoundaryY::Reflect),
        ("no_obstacle", |c| c.obstacle.enabled = false),
    ]
}

fn state(ballistic: bool, change: fn(&mut Config)) -> BTreeMap<String, String> {
    let mut cfg = Config::default();
    cfg.run.ballistic = ballistic;
    cfg.system.n = 625;
    cfg.system.lx = 50.0;
    cfg.system.ly = 50.0;
    cfg.system.seed = 77;
    cfg.obstacle.a = 5.0;
    cfg.run.block = 300;
    change(&mut cfg);
    let mut sim = Simulation::new(cfg).unwrap();
    sim.set_measuring(true);
    sim.advance(600, &mut |_| {}).unwrap();
    let p = sim.particles();
    let blocks = &sim.measurements().forces.blocks;
    assert_eq!(blocks.len(), 2, "two force blocks of 300 steps");
    let mut m = BTreeMap::new();
    let hex = |v: f64| format!("{:016x}", v.to_bits());
    for (b, f) in blocks.iter().enumerate() {
        for (k, v) in f.iter().enumerate() {
            m.insert(format!("obstacle_block{b}_f{k}"), hex(*v));
        }
    }
    m.insert("sum_fx".into(), hex(p.fx.iter().sum()));
    m.insert("sum_abs_fy".into(), hex(p.fy.iter().map(|v| v.abs()).sum()));
    m.insert(
        "sum_torque_abs".into(),
        hex(p.torque.iter().map(|v| v.abs()).sum()),
    );
    m.insert("sum_x".into(), hex(p.x.iter().sum()));
    m.insert("sum_y".into(), hex(p.y.iter().sum()));
    m.insert("sum_vy".into(), hex(p.vy.iter().sum()));
    m.insert("sum_vx".into(), hex(p.vx.iter().sum()));
    m.insert(
        "sum_abs_omega".into(),
        hex(p.omega.iter().map(|v| v.abs()).sum()),
    );
    m
}

#[test]
fn golden_matrix_after_600_steps() {
    let mut all = BTreeMap::new();
    for ballistic in [false, true] {
        for (name, change) in cases() {
            let scheme = if ballistic { "ballistic" } else { "stepped" };
            for (k, v) in state(ballistic, change) {
                all.insert(format!("{name}/{scheme}/{k}"), v);
            }
        }
    }
    compare(FILE, all);
}
