//! Checkpoints continue bit for bit (the snapshot round trip of rapier's
//! `snapshot_roundtrip` test): a simulation saved mid-measurement and restored steps on to the
//! same grains, identities, accumulators and summary as the one that was never saved, on one
//! thread and two, with the grains in their own order and sorted into slabs; and damaged,
//! foreign or inconsistent checkpoints are refused with an error, never a panic.

use granlift::engine::{Config, EngineError, Simulation};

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

#[test]
fn a_restored_checkpoint_steps_on_bit_for_bit() {
    for (threads, reorder) in [(1, false), (2, false), (1, true), (2, true)] {
        let mut a = Simulation::new(config(threads, reorder)).unwrap();
        // Saved in the middle of the measurement, off any block or rebuild boundary.
        a.advance(400, &mut |_| {}).unwrap();
        a.set_measuring(true);
        a.advance(333, &mut |_| {}).unwrap();
        let bytes = a.checkpoint().unwrap();
        let mut b = Simulation::from_checkpoint(&bytes).unwrap();
        assert_eq!(
            fingerprint(&a),
            fingerprint(&b),
            "{threads} threads, reorder {reorder}: on restore"
        );
        a.advance(517, &mut |_| {}).unwrap();
        b.advance(517, &mut |_| {}).unwrap();
        assert!(a.neighbor_rebuilds() > 10);
        assert_eq!(
            fingerprint(&a),
            fingerprint(&b),
            "{threads} threads, reorder {reorder}"
        );
        // And a checkpoint of the restored one is the same bytes.
        assert_eq!(a.checkpoint().unwrap(), b.checkpoint().unwrap());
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

#[test]
fn damaged_or_foreign_checkpoints_are_refused() {
    let sim = Simulation::new(config(1, false)).unwrap();
    let bytes = sim.checkpoint().unwrap();
    let refused = |b: &[u8]| {
        matches!(
            Simulation::from_checkpoint(b),
            Err(EngineError::Checkpoint(_)) | Err(EngineError::InvalidConfig { .. })
        )
    };
    assert!(refused(&[]));
    assert!(refused(b"not a checkpoint at all"));
    let mut v = bytes.clone();
    v[8] = 99; // version
    assert!(refused(&v));
    for cut in [12, 100, bytes.len() / 2, bytes.len() - 1] {
        assert!(refused(&bytes[..cut]), "truncated at {cut}");
    }
    // Every single-byte corruption of the body is refused or restores to a valid simulation:
    // never a panic.
    let mut rng: u64 = 7;
    for _ in 0..300 {
        rng = rng
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let i = 12 + (rng >> 33) as usize % (bytes.len() - 12);
        let mut v = bytes.clone();
        v[i] ^= 1 << ((rng >> 20) % 8);
        if let Ok(mut s) = Simulation::from_checkpoint(&v) {
            let _ = s.advance(5, &mut |_| {});
        }
    }
}

/// The parts a checkpoint holds are validated on the way in, as their constructors validate
/// them: an ellipse with b > a or a NaN, a law with κ ≤ 0 or μ < 0 is an error, not a value.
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

/// Deserialising a simulation through serde (here postcard without the checkpoint header;
/// JSON cannot carry the generator's 128-bit state) validates it and rebuilds its thread
/// pool: it steps on to the same bits as the original on two threads, and a state its
/// configuration does not describe is refused.
#[test]
fn a_deserialised_simulation_keeps_its_threads_and_is_validated() {
    let mut a = Simulation::new(config(2, true)).unwrap();
    a.advance(300, &mut |_| {}).unwrap();
    let bytes = postcard::to_allocvec(&a).unwrap();
    let mut b: Simulation = postcard::from_bytes(&bytes).unwrap();
    assert_eq!((a.threads(), b.threads()), (2, 2), "the pool is rebuilt");
    a.advance(300, &mut |_| {}).unwrap();
    b.advance(300, &mut |_| {}).unwrap();
    assert_eq!(fingerprint(&a), fingerprint(&b));
    // The same state with a configuration that describes another obstacle.
    let mut other = Simulation::new(config(2, true)).unwrap();
    other.advance(300, &mut |_| {}).unwrap();
    let mut cfg = config(2, true);
    cfg.obstacle.phi = 0.3;
    let mut tilted = postcard::to_allocvec(&other).unwrap();
    let (old, new) = (
        postcard::to_allocvec(&config(2, true)).unwrap(),
        postcard::to_allocvec(&cfg).unwrap(),
    );
    // The configuration is the first field: swap its bytes.
    assert_eq!(&tilted[..old.len()], &old[..]);
    tilted.splice(..old.len(), new);
    let err = postcard::from_bytes::<Simulation>(&tilted).unwrap_err();
    assert!(matches!(err, postcard::Error::SerdeDeCustom), "{err:?}");
}
