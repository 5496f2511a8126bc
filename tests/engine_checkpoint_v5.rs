//! The compatibility promise of checkpoints (docs/outputs.md, "Checkpoints"): checkpoints
//! written by format 5, committed under tests/checkpoints/, must keep restoring and
//! continuing to the same bits in every later version that does not change results on
//! purpose (one that does rewrites the pinned values, as below). Each is restored, stepped on 300 steps
//! (across rebuilds, reinsertions and force blocks) and a few sums of the result are compared
//! bit for bit with the pinned values beside it, so a change of the engine's internals that
//! breaks reading them, or that reads them into another run, fails here.
//!
//! The `.ckpt` files are never regenerated: a later format adds its own (`v6_*.ckpt`) beside
//! them, and these keep being read through its migration. `GRANLIFT_WRITE_CHECKPOINTS=1 cargo
//! test --release --test integration committed` writes them and their pinned values (only
//! when this format's files are first made); `GRANLIFT_UPDATE_GOLDEN=1` rewrites the pinned
//! values alone, after an intended change of results (say why in the commit, as for every
//! golden).

use granlift::engine::{BoundaryY, Config, ContactLawKind, Simulation};
use std::collections::BTreeMap;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/checkpoints");

/// The committed cases: the default scheme (ballistic) with the viscous law, and the stepped
/// scheme with the history law, walls and the grains sorted into two slabs; a few hundred
/// grains, saved mid-measurement off a block boundary.
fn case(name: &str) -> Config {
    let mut cfg = Config::default();
    (cfg.system.n, cfg.system.lx, cfg.system.ly) = (450, 30.0, 30.0);
    cfg.system.seed = 55;
    cfg.obstacle.a = 3.0;
    cfg.flow.f = 0.4;
    (cfg.run.thermal_steps, cfg.run.measure_steps, cfg.run.block) = (150, 600, 100);
    match name {
        "v5_hooke_ballistic" => cfg.run.ballistic = true,
        "v5_history_walls_slabs" => {
            cfg.run.ballistic = false;
            cfg.contact.law = ContactLawKind::HookeHistory;
            cfg.flow.boundary_y = BoundaryY::Walls;
            (cfg.run.threads, cfg.run.reorder) = (2, true);
        }
        _ => unreachable!("{name}"),
    }
    cfg
}

const CASES: [&str; 2] = ["v5_hooke_ballistic", "v5_history_walls_slabs"];

/// The checkpoint of a case as first written: thermalised, then 173 measured steps.
fn write(name: &str) -> Vec<u8> {
    let mut sim = Simulation::new(case(name)).unwrap();
    sim.advance(150, &mut |_| {}).unwrap();
    sim.set_measuring(true);
    sim.advance(173, &mut |_| {}).unwrap();
    sim.checkpoint().unwrap()
}

/// What the restored case is after 300 more measured steps, as bits.
fn continued(bytes: &[u8]) -> BTreeMap<String, String> {
    let mut sim = Simulation::from_checkpoint(bytes).expect("a committed checkpoint restores");
    assert_eq!(sim.steps(), 323);
    assert!(sim.is_measuring());
    let held = sim.history_contacts();
    sim.advance(300, &mut |_| {}).unwrap();
    let p = sim.particles();
    let hex = |v: f64| format!("{:016x}", v.to_bits());
    let mut m = BTreeMap::new();
    for (k, a) in [&p.x, &p.y, &p.vx, &p.vy, &p.omega, &p.fx]
        .iter()
        .enumerate()
    {
        let name = ["x", "y", "vx", "vy", "omega", "fx"][k];
        m.insert(format!("sum_{name}"), hex(a.iter().sum()));
    }
    let f = sim.obstacle_force();
    m.insert("obstacle_fx".into(), hex(f[0]));
    m.insert("obstacle_fy".into(), hex(f[1]));
    let meas = sim.measurements();
    m.insert("forces_total_fx".into(), hex(meas.forces.total[0]));
    m.insert("forces_total_fy".into(), hex(meas.forces.total[1]));
    m.insert("force_blocks".into(), meas.forces.blocks.len().to_string());
    m.insert("measured_steps".into(), meas.steps.to_string());
    m.insert("field_samples".into(), meas.fields.samples.to_string());
    m.insert(
        "profile_contacts".into(),
        meas.profiles.count.iter().sum::<u64>().to_string(),
    );
    m.insert("contact_events".into(), meas.events.contacts.to_string());
    let d = &meas.diagnostics;
    let exits = d.upstream_exits + d.downstream_exits + d.lateral_exits;
    m.insert("exits".into(), exits.to_string());
    m.insert(
        "history_contacts".into(),
        sim.history_contacts().to_string(),
    );
    m.insert("history_contacts_at_restore".into(), held.to_string());
    m.insert("rebuilds".into(), sim.neighbor_rebuilds().to_string());
    m.insert("first_id".into(), sim.ids()[0].to_string());
    m
}

#[test]
fn committed_checkpoints_continue_to_pinned_values() {
    let writing = std::env::var_os("GRANLIFT_WRITE_CHECKPOINTS").is_some();
    for name in CASES {
        let file = format!("{DIR}/{name}.ckpt");
        if writing {
            std::fs::create_dir_all(DIR).unwrap();
            std::fs::write(&file, write(name)).unwrap();
        }
        let bytes = std::fs::read(&file).expect("committed checkpoint");
        assert!(bytes.len() < 200_000, "{name}: {} bytes", bytes.len());
        assert_eq!(
            &bytes[8..12],
            &5u32.to_le_bytes(),
            "{name}: a format-5 file"
        );
        let got = continued(&bytes);
        let pinned = format!("{DIR}/{name}.json");
        if writing {
            std::fs::write(&pinned, serde_json::to_string_pretty(&got).unwrap() + "\n").unwrap();
        }
        crate::engine_golden::compare(&pinned, got);
    }
}

/// The committed files are of the configurations above, at the step a checkpoint of them
/// written today is taken, and that checkpoint continues to the same bits as the
/// uninterrupted run. (The committed files themselves were written by the engine of their
/// day: where a later change of results is intended, they continue with today's engine to
/// other bits than today's uninterrupted run, and their pinned values are rewritten with the
/// change. Both changed with the cell order: the ballistic case's sums, and in both the
/// reinsertion in order of identity, which in the slab layout is another order than storage
/// for some of the steps before the files were written.)
#[test]
fn committed_checkpoints_are_the_uninterrupted_runs() {
    for name in CASES {
        let bytes = std::fs::read(format!("{DIR}/{name}.ckpt")).expect("committed checkpoint");
        let restored = Simulation::from_checkpoint(&bytes).unwrap();
        assert_eq!(restored.config(), &case(name), "{name}");
        let today = Simulation::from_checkpoint(&write(name)).unwrap();
        assert_eq!(
            (restored.steps(), restored.is_measuring()),
            (today.steps(), today.is_measuring()),
            "{name}"
        );
        let mut whole = Simulation::new(case(name)).unwrap();
        whole.advance(150, &mut |_| {}).unwrap();
        whole.set_measuring(true);
        whole.advance(473, &mut |_| {}).unwrap();
        let mut sim = today;
        sim.advance(300, &mut |_| {}).unwrap();
        assert_eq!(
            crate::engine_checkpoint::fingerprint(&whole),
            crate::engine_checkpoint::fingerprint(&sim),
            "{name}"
        );
    }
}
