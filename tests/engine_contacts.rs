//! Every contact is observable: the grain–grain, grain–wall and grain–obstacle records of a
//! step are complete (with Newton's third law for the pairs, they add up to each grain's
//! force, under both schemes and on two threads with slabs), the pair records come in an
//! order and with bits independent of the thread count, observing them changes nothing, and
//! an observer is told only of the kinds it asks for.

use granlift::engine::{
    BoundaryY, ContactKinds, Observer, ObstacleContact, PairContact, Simulation, WallContact,
};

use crate::engine_checkpoint::config;

/// A short run with walls and the obstacle, its grains stirred so that they collide
/// everywhere (with the walls too) from the first steps.
fn walls(threads: u64, reorder: bool, ballistic: bool) -> Simulation {
    walls_for(threads, reorder, ballistic, 400)
}

/// [`walls`] with `measured` measured steps.
fn walls_for(threads: u64, reorder: bool, ballistic: bool, measured: u64) -> Simulation {
    let mut cfg = config(threads, reorder);
    cfg.flow.boundary_y = BoundaryY::Walls;
    cfg.run.ballistic = ballistic;
    (cfg.run.thermal_steps, cfg.run.measure_steps) = (200, measured);
    let mut sim = Simulation::new(cfg).unwrap();
    crate::engine_threads::stir(&mut sim);
    sim
}

/// Checks at every step that each grain's force is the sum of its contacts' forces.
#[derive(Default)]
struct Balance {
    /// Per identity: the sum of the contact forces and of their magnitudes.
    sum: Vec<[f64; 3]>,
    touched: Vec<bool>,
    pairs: u64,
    walls: u64,
    obstacle: u64,
    /// Grains checked with a nonzero force.
    checked: u64,
    /// The first mismatch found (not a panic in `on_step`: a panicking observer on the
    /// pool's threads would not end the test).
    mismatch: Option<String>,
    steps: u64,
}

impl Balance {
    fn add(&mut self, id: u32, fx: f64, fy: f64) {
        let k = id as usize;
        if self.sum.len() <= k {
            self.sum.resize(k + 1, [0.0; 3]);
            self.touched.resize(k + 1, false);
        }
        let s = &mut self.sum[k];
        s[0] += fx;
        s[1] += fy;
        s[2] += fx.abs() + fy.abs();
        self.touched[k] = true;
    }
}

impl Observer for Balance {
    fn contacts(&self) -> ContactKinds {
        ContactKinds::ALL
    }
    fn on_pair_contact(&mut self, c: &PairContact) {
        assert!(c.i < c.j && c.overlap > 0.0);
        assert!((c.nx.hypot(c.ny) - 1.0).abs() < 1e-12);
        self.pairs += 1;
        self.add(c.i, c.fx, c.fy);
        self.add(c.j, -c.fx, -c.fy);
    }
    fn on_wall_contact(&mut self, c: &WallContact) {
        assert!(c.overlap > 0.0);
        self.walls += 1;
        self.add(c.grain, c.fx, c.fy);
    }
    fn on_obstacle_contact(&mut self, c: &ObstacleContact) {
        self.obstacle += 1;
        // The record holds the force on the obstacle: the grain gets the opposite.
        self.add(c.grain, -c.fx, -c.fy);
    }
    fn on_step(&mut self, sim: &Simulation) {
        self.steps += 1;
        let p = sim.particles();
        for (k, &id) in sim.ids().iter().enumerate() {
            let id = id as usize;
            let (fx, fy) = (p.fx[k], p.fy[k]);
            let [sx, sy, scale] = self.sum.get(id).copied().unwrap_or_default();
            let tol = 1e-12 * scale;
            if ((fx - sx).abs() > tol || (fy - sy).abs() > tol) && self.mismatch.is_none() {
                self.mismatch = Some(format!(
                    "step {}: grain {id} has ({fx}, {fy}), its contacts ({sx}, {sy})",
                    sim.steps()
                ));
            }
            self.checked += ((fx, fy) != (0.0, 0.0)) as u64;
        }
        self.sum.iter_mut().for_each(|s| *s = [0.0; 3]);
        self.touched.iter_mut().for_each(|t| *t = false);
    }
}

#[test]
fn each_grains_force_is_the_sum_of_its_observed_contacts() {
    for ballistic in [false, true] {
        for (threads, reorder) in [(1, false), (2, true)] {
            // Long enough for reinserted grains to touch others before the next rebuild
            // (the fresh grains' pairs).
            let mut sim = walls_for(threads, reorder, ballistic, 3800);
            let mut b = Balance::default();
            sim.run_observing(&mut b).unwrap();
            let what = format!("ballistic {ballistic}, {threads} thread(s)");
            assert_eq!(b.mismatch, None, "{what}");
            assert_eq!(b.steps, 4000, "{what}");
            assert!(b.pairs > 5_000, "{what}: {} pair contacts", b.pairs);
            assert!(b.walls > 100, "{what}: {} wall contacts", b.walls);
            assert!(b.obstacle > 100, "{what}: {} obstacle contacts", b.obstacle);
            assert!(b.checked > 10_000, "{what}: {} grains checked", b.checked);
            if ballistic && !reorder {
                // The scheme ran, with grains left ballistic: its checked pairs were observed.
                let s = sim.ballistic_stats();
                assert!(s.steps > 0 && s.active_fraction < 0.9, "{what}: {s:?}");
            }
        }
    }
}

/// Every pair record of a run, its fields as bits.
#[derive(Default)]
struct Pairs(Vec<(u64, u32, u32, [u64; 7], bool)>);

impl Observer for Pairs {
    fn contacts(&self) -> ContactKinds {
        ContactKinds::PAIRS
    }
    fn on_pair_contact(&mut self, c: &PairContact) {
        let f = [
            c.nx,
            c.ny,
            c.overlap,
            c.normal_force,
            c.tangential_force,
            c.fx,
            c.fy,
        ];
        self.0
            .push((c.step, c.i, c.j, f.map(f64::to_bits), c.sliding));
    }
}

fn pairs_of(threads: u64, reorder: bool, ballistic: bool) -> (Simulation, Pairs) {
    let mut sim = walls(threads, reorder, ballistic);
    let mut p = Pairs::default();
    sim.run_observing(&mut p).unwrap();
    (sim, p)
}

#[test]
fn pair_records_do_not_depend_on_the_thread_count() {
    // Sorting the grains into slabs changes the order of the force sums, hence the bits: the
    // records are compared within each layout.
    for (ballistic, reorder) in [(false, false), (true, false), (false, true)] {
        let (_, one) = pairs_of(1, reorder, ballistic);
        assert!(one.0.len() > 5_000);
        // Sorted by step, then by identities.
        assert!(one
            .0
            .windows(2)
            .all(|w| (w[0].0, w[0].1, w[0].2) < (w[1].0, w[1].1, w[1].2)));
        let (_, two) = pairs_of(2, reorder, ballistic);
        assert!(one.0 == two.0, "ballistic {ballistic}, reorder {reorder}");
    }
}

#[test]
fn observing_pairs_changes_nothing() {
    for ballistic in [false, true] {
        for (threads, reorder) in [(1, false), (2, true)] {
            let (watched, _) = pairs_of(threads, reorder, ballistic);
            let mut plain = walls(threads, reorder, ballistic);
            plain.run(&mut |_| {}).unwrap();
            assert_eq!(
                crate::engine_checkpoint::fingerprint(&watched),
                crate::engine_checkpoint::fingerprint(&plain),
                "ballistic {ballistic}, {threads} thread(s)"
            );
        }
    }
}

/// Counts every call it gets, whatever it asked for.
struct Calls {
    kinds: ContactKinds,
    pairs: u64,
    walls: u64,
    obstacle: u64,
}

impl Calls {
    fn asking(kinds: ContactKinds) -> Self {
        Self {
            kinds,
            pairs: 0,
            walls: 0,
            obstacle: 0,
        }
    }
}

impl Observer for Calls {
    fn contacts(&self) -> ContactKinds {
        self.kinds
    }
    fn on_pair_contact(&mut self, _: &PairContact) {
        self.pairs += 1;
    }
    fn on_wall_contact(&mut self, _: &WallContact) {
        self.walls += 1;
    }
    fn on_obstacle_contact(&mut self, _: &ObstacleContact) {
        self.obstacle += 1;
    }
}

/// An observer is told only of the kinds it asks for, even beside one that asks for all;
/// the default is the obstacle's contacts only.
#[test]
fn observers_get_only_the_kinds_they_ask_for() {
    struct Plain(u64, u64);
    impl Observer for Plain {
        fn on_pair_contact(&mut self, _: &PairContact) {
            self.0 += 1;
        }
        fn on_obstacle_contact(&mut self, _: &ObstacleContact) {
            self.1 += 1;
        }
    }
    for (threads, reorder) in [(1, false), (2, true)] {
        let mut sim = walls(threads, reorder, false);
        let mut all = Calls::asking(ContactKinds::ALL);
        let mut none = Calls::asking(ContactKinds::NONE);
        let mut walls_only = Calls::asking(ContactKinds::WALLS);
        let mut default = Plain(0, 0);
        sim.advance_observed(
            300,
            &mut [&mut all, &mut none, &mut walls_only, &mut default],
        )
        .unwrap();
        assert!(all.pairs > 2_000 && all.walls > 50 && all.obstacle > 50);
        assert_eq!((none.pairs, none.walls, none.obstacle), (0, 0, 0));
        assert_eq!((walls_only.pairs, walls_only.obstacle), (0, 0));
        assert_eq!(walls_only.walls, all.walls);
        assert_eq!((default.0, default.1), (0, all.obstacle));
        // Alone, an observer that does not ask for pairs gets none either.
        let mut default = Plain(0, 0);
        sim.advance_observed(300, &mut [&mut default]).unwrap();
        assert!(default.1 > 10 && default.0 == 0);
    }
}
