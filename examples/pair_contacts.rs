//! A custom observer of grain–grain contacts: the mean coordination number of the stream and
//! the histogram of the pair normal forces.
//!
//! An observer asks for the kinds of contact it wants ([`Observer::contacts`]); the engine
//! then records every grain–grain contact of every step, once, named by the grains'
//! identities (`i < j`), with its normal (from `j` to `i`), overlap, normal and tangential
//! forces and the total force on `i` ([`granlift::engine::PairContact`]). Each contact
//! touches two grains, so the coordination number (contacts per grain) is twice the number
//! of pair contacts over the number of grains. The total force of a contact is its normal
//! part along the normal plus its tangential part across it, so `|f|² = F_n² + F_t²`, which
//! this example checks on every record.
//!
//! `cargo run --release --example pair_contacts` (seconds).

use granlift::engine::{Config, ContactKinds, Observer, PairContact, Simulation};

/// Counts the measured steps' pair contacts and bins their normal forces.
struct PairForces {
    /// Bins of the normal force, `width` wide from 0; the last also takes the larger ones.
    bins: Vec<u64>,
    width: f64,
    /// Pair contacts over the measured steps.
    contacts: u64,
    /// Contacts whose normal force is negative (the dashpot pulling while a contact opens).
    pulling: u64,
    measured_steps: u64,
    /// The contacts of this step, counted at its end when it is measured.
    now: Vec<f64>,
    /// The worst mismatch of |f|² against F_n² + F_t², relative.
    worst: f64,
}

impl Observer for PairForces {
    fn contacts(&self) -> ContactKinds {
        ContactKinds::PAIRS
    }
    fn on_pair_contact(&mut self, c: &PairContact) {
        assert!(c.i < c.j && c.overlap > 0.0);
        let f2 = c.fx * c.fx + c.fy * c.fy;
        let parts = c.normal_force.powi(2) + c.tangential_force.powi(2);
        self.worst = self
            .worst
            .max((f2 - parts).abs() / parts.max(f64::MIN_POSITIVE));
        self.now.push(c.normal_force);
    }
    fn on_step(&mut self, sim: &Simulation) {
        let now = std::mem::take(&mut self.now);
        if !sim.is_measuring() {
            return;
        }
        self.measured_steps += 1;
        for f in now {
            self.contacts += 1;
            if f < 0.0 {
                self.pulling += 1;
            } else {
                let b = ((f / self.width) as usize).min(self.bins.len() - 1);
                self.bins[b] += 1;
            }
        }
    }
}

fn main() -> Result<(), granlift::engine::EngineError> {
    let cfg = Config::small();
    let n = cfg.system.n as f64;
    let mut sim = Simulation::new(cfg)?;
    let mut obs = PairForces {
        bins: vec![0; 10],
        width: 250.0,
        contacts: 0,
        pulling: 0,
        measured_steps: 0,
        now: Vec::new(),
        worst: 0.0,
    };
    let summary = sim.run_observing(&mut obs)?;
    let z = 2.0 * obs.contacts as f64 / (obs.measured_steps as f64 * n);
    println!(
        "{} measured steps, {} pair contact-steps: mean coordination number {z:.4}",
        obs.measured_steps, obs.contacts
    );
    println!("normal force histogram (width {}):", obs.width);
    for (k, c) in obs.bins.iter().enumerate() {
        println!(
            "  [{:>5}, {:>5}): {c}",
            k as f64 * obs.width,
            (k + 1) as f64 * obs.width
        );
    }
    println!("  negative (dashpot pulling): {}", obs.pulling);
    println!("worst |f|² vs F_n² + F_t² mismatch: {:.1e}", obs.worst);
    assert_eq!(obs.measured_steps, summary.measured_steps);
    assert_eq!(obs.bins.iter().sum::<u64>() + obs.pulling, obs.contacts);
    assert!(obs.contacts > 1000, "too few contacts to say anything");
    // A stream of disks is far from jammed: fewer than the isostatic 3 contacts per grain.
    assert!(z > 0.0 && z < 3.0, "coordination number {z}");
    assert!(
        obs.worst < 1e-9,
        "the force is its normal and tangential parts"
    );
    Ok(())
}
