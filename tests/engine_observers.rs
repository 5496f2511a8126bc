//! Observers see the run as the built-in measurements do, and only read it: an observer's
//! obstacle contacts are every contact of the step, in the order the force on the obstacle is
//! summed (their forces add up to it bit for bit); the contacts that begin are the engine's
//! contact events; the blocks it is told of are the force blocks; and a run with observers
//! attached gives the same bits as one without, on one thread and on two with slabs; and an
//! observer's panic reaches the caller of the run on either (the slab phases' own panics are
//! tested in the engine's `neighbors::slabs`).

use granlift::engine::{BlockEnd, Observer, ObstacleContact, Simulation};
use std::collections::BTreeSet;

use crate::engine_checkpoint::config;

#[derive(Default)]
struct Watch {
    steps: u64,
    measured_steps: u64,
    contact_steps: u64,
    /// This step's contacts so far (reset at each `on_step`).
    fy: f64,
    fx: f64,
    here: BTreeSet<u32>,
    before: BTreeSet<u32>,
    begun: u64,
    blocks: Vec<BlockEnd>,
    /// Steps whose contacts did not sum to the force on the obstacle.
    mismatches: u64,
    last_step: u64,
}

impl Observer for Watch {
    fn on_obstacle_contact(&mut self, c: &ObstacleContact) {
        self.fx += c.fx;
        self.fy += c.fy;
        self.here.insert(c.grain);
        self.last_step = c.step;
        assert!(c.overlap > 0.0 && c.alpha.is_finite());
    }
    fn on_block(&mut self, b: &BlockEnd) {
        self.blocks.push(*b);
    }
    fn on_step(&mut self, sim: &Simulation) {
        self.steps += 1;
        let f = sim.obstacle_forces();
        if (self.fx, self.fy) != (f.fx, f.fy) {
            self.mismatches += 1;
        }
        if !self.here.is_empty() {
            assert_eq!(self.last_step, sim.steps(), "contacts carry their step");
        }
        if sim.is_measuring() {
            self.measured_steps += 1;
            self.contact_steps += self.here.len() as u64;
            self.begun += self.here.difference(&self.before).count() as u64;
        }
        // The engine counts contact events from the first measured step on.
        self.before = std::mem::take(&mut self.here);
        if !sim.is_measuring() {
            self.before.clear();
        }
        (self.fx, self.fy) = (0.0, 0.0);
    }
}

fn observed(threads: u64, reorder: bool) -> (Simulation, Watch) {
    let mut sim = Simulation::new(config(threads, reorder)).unwrap();
    let mut w = Watch::default();
    let (_, stopped) = sim
        .run_observed(&mut |_| {}, &|| false, &mut [], &mut [&mut w])
        .unwrap();
    assert!(!stopped);
    (sim, w)
}

#[test]
fn observers_see_every_obstacle_contact_block_and_step() {
    for (threads, reorder) in [(1, false), (2, true)] {
        let (sim, w) = observed(threads, reorder);
        let m = sim.measurements();
        let cfg = sim.config();
        assert_eq!(w.steps, cfg.run.thermal_steps + cfg.run.measure_steps);
        assert_eq!(w.measured_steps, m.steps);
        assert_eq!(w.mismatches, 0, "contacts must sum to the obstacle force");
        assert!(
            m.diagnostics.obstacle_contacts > 500,
            "too few contacts to test"
        );
        assert_eq!(w.contact_steps, m.diagnostics.obstacle_contacts);
        assert_eq!(w.begun, m.events.contacts, "{threads} thread(s)");
        assert_eq!(w.blocks.len(), m.forces.blocks.len());
        for (k, b) in w.blocks.iter().enumerate() {
            assert_eq!(b.index, k);
            assert_eq!(b.end_step, m.forces.end_steps[k]);
            let want = m.forces.blocks[k];
            assert_eq!(
                [b.mean.fx, b.mean.fy, b.mean.fx_tangential],
                [want[0], want[1], want[4]]
            );
        }
    }
}

#[test]
fn observers_do_not_change_the_run() {
    for (threads, reorder) in [(1, false), (2, true)] {
        let (watched, _) = observed(threads, reorder);
        let mut plain = Simulation::new(config(threads, reorder)).unwrap();
        plain.run(&mut |_| {}).unwrap();
        assert_eq!(
            crate::engine_threads::state_bits(&watched),
            crate::engine_threads::state_bits(&plain)
        );
        assert_eq!(
            serde_json::to_string(watched.measurements()).unwrap(),
            serde_json::to_string(plain.measurements()).unwrap()
        );
    }
}

/// The built-in per-contact measurements are observers of the same records: a user's fresh
/// `Profiles` and `ArcStats`, attached for the measured steps only, end equal to the engine's
/// own, bit for bit, on one thread and on two with slabs.
#[test]
fn built_in_profiles_and_arcs_are_observers_of_the_same_contacts() {
    use granlift::engine::{ArcStats, Profiles};
    for (threads, reorder) in [(1, false), (2, true)] {
        let cfg = config(threads, reorder);
        let (thermal, measured) = (cfg.run.thermal_steps, cfg.run.measure_steps);
        let bins = cfg.run.profile_bins as usize;
        let mut sim = Simulation::new(cfg).unwrap();
        sim.advance(thermal, &mut |_| {}).unwrap();
        sim.set_measuring(true);
        let (mut profiles, mut arcs) = (Profiles::new(bins), ArcStats::default());
        sim.advance_observed(measured, &mut [&mut profiles, &mut arcs])
            .unwrap();
        let m = sim.measurements();
        assert!(m.arcs.ad.contacts > 100 && m.arcs.ac.contacts > 100);
        assert_eq!(m.profiles, profiles, "{threads} thread(s)");
        assert_eq!(m.arcs, arcs, "{threads} thread(s)");
    }
}

/// The engine's contact events are an observer a user can attach on their own: a fresh
/// `ContactEvents` watching the whole run (thermalisation included) counts the contacts and
/// the sliding ones exactly as the engine's, on one thread and on two with slabs.
#[test]
fn a_users_contact_events_equal_the_engines() {
    use granlift::engine::ContactEvents;
    for (threads, reorder) in [(1, false), (2, true)] {
        let mut sim = Simulation::new(config(threads, reorder)).unwrap();
        let mut mine = ContactEvents::default();
        sim.run_observing(&mut mine).unwrap();
        let m = sim.measurements();
        assert!(
            m.events.contacts > 20,
            "too few contacts to test: {}",
            m.events.contacts
        );
        assert_eq!(
            (mine.contacts, mine.sliding),
            (m.events.contacts, m.events.sliding),
            "{threads} thread(s)"
        );
    }
}

/// An observer that panics at the first contact it is told of.
struct Panics;
impl Observer for Panics {
    fn on_obstacle_contact(&mut self, _: &ObstacleContact) {
        panic!("the observer's own panic");
    }
}

/// A panic in an observer reaches the caller of the run, on one thread and on two with slabs
/// (where the step's phases run on a rayon pool whose workers poll between phases), with
/// either scheme. Each run is on a thread of its own, waited for with a generous limit, so a
/// run that hangs instead fails the test rather than the suite.
#[test]
fn an_observers_panic_reaches_the_caller() {
    for (threads, reorder, ballistic) in [(1, false, true), (2, true, false), (2, false, true)] {
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let mut cfg = config(threads, reorder);
            cfg.run.ballistic = ballistic;
            let r = std::panic::catch_unwind(move || {
                let mut sim = Simulation::new(cfg).unwrap();
                let _ = sim.run_observed(&mut |_| {}, &|| false, &mut [], &mut [&mut Panics]);
            });
            let message = r.err().map(|p| match p.downcast::<&str>() {
                Ok(s) => s.to_string(),
                Err(p) => p.downcast::<String>().map(|s| *s).unwrap_or_default(),
            });
            let _ = tx.send(message);
        });
        let got = rx
            .recv_timeout(std::time::Duration::from_secs(120))
            .unwrap_or_else(|_| panic!("threads = {threads}, reorder = {reorder}: the run hung"));
        assert_eq!(
            got.as_deref(),
            Some("the observer's own panic"),
            "threads = {threads}, reorder = {reorder}"
        );
    }
}
