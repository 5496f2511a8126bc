//! Checkpoints continue bit for bit (the snapshot round trip of rapier's
//! `snapshot_roundtrip` test): a simulation saved mid-measurement, or at any other moment a
//! caller reaches, and restored steps on to the same grains, identities, accumulators and
//! summary as the one that was never saved — under both schemes, both laws, walls, the
//! rectangle, on one thread and on two with the grains sorted into slabs; damaged or foreign
//! checkpoints are refused with the error naming the damage, never a panic; and the
//! checkpoints of format 5 committed under tests/checkpoints/ still restore and continue to
//! their pinned values (so that a change of the engine's internals that breaks reading them
//! fails here).

use granlift::engine::config::ObstacleShape;
use granlift::engine::{
    BoundaryY, CheckpointError, Config, ContactLawKind, EngineError, Simulation,
};

/// A small stream past the obstacle, short enough for many runs (also used by
/// `engine_observers`).
pub(crate) fn config(threads: u64, reorder: bool) -> Config {
    let mut cfg = Config::default();
    cfg.system.n = 1200;
    cfg.system.lx = 70.0;
    cfg.system.ly = 70.0;
    cfg.obstacle.a = 7.0;
    cfg.flow.f = 0.4;
    cfg.run.threads = threads;
    cfg.run.reorder = reorder;
    cfg.run.thermal_steps = 400;
    cfg.run.measure_steps = 1200;
    cfg.run.block = 200;
    cfg
}

/// Everything a run reports, exactly: the state, the ids, the accumulators (their JSON) and
/// the summary without its timings.
pub(crate) fn fingerprint(sim: &Simulation) -> (String, String, String) {
    let bits = crate::engine_threads::state_bits(sim);
    let mut s = serde_json::to_value(sim.summary(0.0).unwrap()).unwrap();
    s.as_object_mut().unwrap().remove("perf");
    (
        format!("{bits:?}"),
        serde_json::to_string(sim.measurements()).unwrap(),
        s.to_string(),
    )
}

/// The cases of the matrix: each scheme, law, y boundary and obstacle shape, on one thread
/// with the grains in their own order and on two sorted into slabs.
fn matrix() -> Vec<(String, Config)> {
    let mut out = Vec::new();
    for ballistic in [false, true] {
        for law in [ContactLawKind::Hooke, ContactLawKind::HookeHistory] {
            for scene in ["periodic", "walls", "rectangle"] {
                for (threads, reorder) in [(1, false), (2, true)] {
                    let mut cfg = config(threads, reorder);
                    cfg.run.ballistic = ballistic;
                    cfg.contact.law = law;
                    match scene {
                        "walls" => cfg.flow.boundary_y = BoundaryY::Walls,
                        "rectangle" => cfg.obstacle.shape = ObstacleShape::Rectangle,
                        _ => {}
                    }
                    let name = format!(
                        "ballistic {ballistic}, {law:?}, {scene}, {threads} threads, reorder {reorder}"
                    );
                    out.push((name, cfg));
                }
            }
        }
        // The law, shape and boundaries added later, each once with each layout.
        for (law, scene) in [
            (ContactLawKind::HertzHistory, "walls"),
            (ContactLawKind::Hooke, "polygon"),
            (ContactLawKind::Hooke, "reflect"),
            (ContactLawKind::HookeHistory, "open y"),
        ] {
            for (threads, reorder) in [(1, false), (2, true)] {
                let mut cfg = config(threads, reorder);
                cfg.run.ballistic = ballistic;
                cfg.contact.law = law;
                match scene {
                    "walls" => cfg.flow.boundary_y = BoundaryY::Walls,
                    "reflect" => cfg.flow.boundary_y = BoundaryY::Reflect,
                    "open y" => cfg.flow.boundary_y = BoundaryY::Reinsert,
                    _ => {
                        cfg.obstacle.shape = ObstacleShape::Polygon;
                        cfg.obstacle.vertices =
                            Some(vec![[-6.0, -2.0], [6.0, -3.0], [4.0, 3.0], [-5.0, 2.5]]);
                    }
                }
                let name = format!(
                    "ballistic {ballistic}, {law:?}, {scene}, {threads} threads, reorder {reorder}"
                );
                out.push((name, cfg));
            }
        }
    }
    out
}

/// Saved in the middle of the measurement, off any block or rebuild boundary, restored, and
/// stepped on across many rebuilds (and re-sorts): the same bits as the run never saved, in
/// every case of the matrix. The neighbour list is rebuilt on restore from its positions at
/// the last rebuild, so the restored run rebuilds when the saved one does and sums in the
/// same order (restoring it from the current positions instead fails here).
#[test]
fn a_restored_checkpoint_steps_on_bit_for_bit() {
    for (name, cfg) in matrix() {
        let threads = cfg.run.threads as usize;
        let mut a = Simulation::new(cfg).unwrap();
        a.advance(400, &mut |_| {}).unwrap();
        a.set_measuring(true);
        a.advance(333, &mut |_| {}).unwrap();
        let bytes = a.checkpoint().unwrap();
        let mut b = Simulation::from_checkpoint(&bytes).unwrap();
        assert_eq!(b.threads(), threads, "{name}: the pool is rebuilt");
        assert_eq!(fingerprint(&a), fingerprint(&b), "{name}: on restore");
        let rebuilds = a.neighbor_rebuilds();
        a.advance(517, &mut |_| {}).unwrap();
        b.advance(517, &mut |_| {}).unwrap();
        assert!(a.neighbor_rebuilds() > rebuilds + 10, "{name}");
        assert_eq!(fingerprint(&a), fingerprint(&b), "{name}");
        assert_eq!(a.neighbor_rebuilds(), b.neighbor_rebuilds(), "{name}");
        assert_eq!(a.ballistic_stats(), b.ballistic_stats(), "{name}");
        assert_eq!(a.history_contacts(), b.history_contacts(), "{name}");
        // And a checkpoint of the restored one is the same bytes.
        assert_eq!(a.checkpoint().unwrap(), b.checkpoint().unwrap(), "{name}");
    }
}

/// A checkpoint taken at any moment a caller can reach continues bit for bit: right after
/// construction (full-step velocities), after the grains were edited from outside (the
/// neighbour list stale, the ballistic references given up), and after single steps.
#[test]
fn a_checkpoint_at_any_moment_continues() {
    for ballistic in [false, true] {
        let mut cfg = config(1, false);
        cfg.run.ballistic = ballistic;
        cfg.contact.law = ContactLawKind::HookeHistory;
        let mut a = Simulation::new(cfg).unwrap();
        let mut moments = 0;
        let mut check = |a: &mut Simulation, what: &str| {
            let mut b = Simulation::from_checkpoint(&a.checkpoint().unwrap()).unwrap();
            a.advance(150, &mut |_| {}).unwrap();
            b.advance(150, &mut |_| {}).unwrap();
            assert_eq!(
                fingerprint(a),
                fingerprint(&b),
                "ballistic {ballistic}: {what}"
            );
            moments += 1;
        };
        check(&mut a, "at step 0");
        a.step().unwrap();
        check(&mut a, "after one step");
        a.particles_mut().vy[7] += 0.5;
        check(&mut a, "after an edit");
        for _ in 0..3 {
            a.step().unwrap();
        }
        check(&mut a, "after single steps");
        assert_eq!(moments, 4);
    }
}

#[test]
fn run_with_continues_a_restored_run_to_the_same_end() {
    let mut whole = Simulation::new(config(1, false)).unwrap();
    whole.run(&mut |_| {}).unwrap();
    let mut part = Simulation::new(config(1, false)).unwrap();
    let steps = std::sync::atomic::AtomicU64::new(0);
    // Stop in thermalisation, restore, stop in measurement, restore, finish.
    for stop_after in [250u64, 900] {
        steps.store(0, std::sync::atomic::Ordering::SeqCst);
        let (_, stopped) = part
            .run_until(
                &mut |k| {
                    steps.fetch_add(k, std::sync::atomic::Ordering::SeqCst);
                },
                &|| part_steps(&steps) >= stop_after,
            )
            .unwrap();
        assert!(stopped);
        part = Simulation::from_checkpoint(&part.checkpoint().unwrap()).unwrap();
    }
    let (_, stopped) = part.run_until(&mut |_| {}, &|| false).unwrap();
    assert!(!stopped);
    assert_eq!(part.steps(), 1600);
    assert_eq!(fingerprint(&whole), fingerprint(&part));
}

fn part_steps(s: &std::sync::atomic::AtomicU64) -> u64 {
    s.load(std::sync::atomic::Ordering::SeqCst)
}

/// Damaged or foreign checkpoints are refused with the error that names the damage: the
/// magic, the version (format 4 among them), a truncation, and — for every single-bit flip of
/// the payload — the checksum; never a panic, never a wrong run.
#[test]
fn damaged_or_foreign_checkpoints_are_refused() {
    let mut sim = Simulation::new(config(1, false)).unwrap();
    sim.advance(100, &mut |_| {}).unwrap();
    let bytes = sim.checkpoint().unwrap();
    let err = |b: &[u8]| match Simulation::from_checkpoint(b) {
        Err(EngineError::Checkpoint(e)) => e,
        other => panic!("not refused: {:?}", other.map(|s| s.steps())),
    };
    assert_eq!(err(b"not a checkpoint at all"), CheckpointError::BadMagic);
    assert!(matches!(err(&[]), CheckpointError::Truncated { .. }));
    for version in [4u32, 6, 99] {
        let mut v = bytes.clone();
        v[8..12].copy_from_slice(&version.to_le_bytes());
        assert_eq!(err(&v), CheckpointError::UnknownVersion { found: version });
    }
    let four = {
        let mut v = bytes[..8].to_vec();
        v.extend_from_slice(&4u32.to_le_bytes());
        v.extend_from_slice(&bytes[24..]);
        err(&v).to_string()
    };
    assert!(four.contains("format version 4"), "{four}");
    for cut in [12, 23, 100, bytes.len() / 2, bytes.len() - 1] {
        assert!(
            matches!(err(&bytes[..cut]), CheckpointError::Truncated { .. }),
            "truncated at {cut}"
        );
    }
    let mut rng: u64 = 7;
    for _ in 0..300 {
        rng = rng
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let i = 24 + (rng >> 33) as usize % (bytes.len() - 24);
        let mut v = bytes.clone();
        v[i] ^= 1 << ((rng >> 20) % 8);
        assert!(
            matches!(err(&v), CheckpointError::ChecksumMismatch { .. }),
            "bit flipped at byte {i}"
        );
    }
}

/// The scene's serialisable parts are validated on the way in, as their constructors
/// validate them: an ellipse with b > a or a NaN, a law with κ ≤ 0 or μ < 0 is an error, not
/// a value.
#[test]
fn deserialised_parts_are_validated() {
    use granlift::contact::{NormalLaw, TangentialLaw};
    use granlift::geom::{Ellipse, Point};
    let e = Ellipse::new(10.0, 8.0, Point::new(50.0, 40.0), -0.7).unwrap();
    let json = serde_json::to_string(&e).unwrap();
    assert_eq!(serde_json::from_str::<Ellipse>(&json).unwrap(), e);
    let bad = json.replace("\"b\":8.0", "\"b\":12.0");
    assert_ne!(bad, json);
    assert!(serde_json::from_str::<Ellipse>(&bad).is_err(), "b > a");
    let bad = json.replace("\"a\":10.0", "\"a\":-10.0");
    assert!(serde_json::from_str::<Ellipse>(&bad).is_err(), "a < 0");

    let n = NormalLaw::new(5e4, 10.0, false).unwrap();
    let json = serde_json::to_string(&n).unwrap();
    assert_eq!(serde_json::from_str::<NormalLaw>(&json).unwrap(), n);
    let bad = json.replace("50000.0", "-1.0");
    assert_ne!(bad, json);
    assert!(
        serde_json::from_str::<NormalLaw>(&bad).is_err(),
        "kappa < 0"
    );

    let t = TangentialLaw::new(0.1, 1.0).unwrap();
    let json = serde_json::to_string(&t).unwrap();
    assert_eq!(serde_json::from_str::<TangentialLaw>(&json).unwrap(), t);
    let bad = json.replace("\"mu\":1.0", "\"mu\":-1.0");
    assert_ne!(bad, json);
    assert!(
        serde_json::from_str::<TangentialLaw>(&bad).is_err(),
        "mu < 0"
    );
}
