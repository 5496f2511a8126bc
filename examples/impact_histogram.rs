//! A custom observer: the histogram of the normal impact speeds of grains on the obstacle.
//!
//! A contact begins at the first step a grain touches the obstacle; its impact speed is the
//! grain's velocity along the inward normal then. The observer keeps, itself, the set of
//! grains touching at the last step (the engine passes every contact of every step,
//! [`granlift::engine::Observer`]), so a downstream crate adds this measurement without
//! touching the engine. In the dilute theory every grain arrives at the stream speed U, so
//! the normal speeds of a dilute stream lie between 0 and U (spread by the thermal speed fU);
//! the shock in front of the obstacle slows most grains well below it.
//!
//! `cargo run --release --example impact_histogram` (seconds).

use granlift::engine::{Config, Observer, ObstacleContact, Simulation};
use granlift::geom::Obstacle as _;
use std::collections::BTreeSet;

struct ImpactSpeeds {
    bins: Vec<u64>,
    width: f64,
    /// The grains touching the obstacle at the last measured step.
    touching: BTreeSet<u32>,
    /// This step's contacts: grain and its speed along the inward normal.
    now: Vec<(u32, f64)>,
}

impl Observer for ImpactSpeeds {
    fn on_obstacle_contact(&mut self, c: &ObstacleContact) {
        self.now.push((c.grain, -(c.vx * c.nx + c.vy * c.ny)));
    }
    fn on_step(&mut self, sim: &Simulation) {
        let now = std::mem::take(&mut self.now);
        if !sim.is_measuring() {
            // Contacts count from the first measured step on, as the engine's own events.
            self.touching.clear();
            return;
        }
        for &(grain, speed) in &now {
            if !self.touching.contains(&grain) {
                let b = ((speed.max(0.0) / self.width) as usize).min(self.bins.len() - 1);
                self.bins[b] += 1;
            }
        }
        self.touching = now.iter().map(|c| c.0).collect();
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut cfg = Config::default();
    cfg.system.n = 800;
    cfg.system.lx = 60.0;
    cfg.system.ly = 60.0;
    cfg.obstacle.a = 6.0;
    cfg.run.thermal_steps = 3_000;
    cfg.run.measure_steps = 10_000;
    let u = cfg.flow.u;
    let mut sim = Simulation::new(cfg)?;
    let c = sim
        .obstacle_shape()
        .map(|e| e.centre())
        .ok_or("no obstacle")?;
    let mut h = ImpactSpeeds {
        bins: vec![0; 12],
        width: 1.2 * u / 12.0,
        touching: BTreeSet::new(),
        now: Vec::new(),
    };
    sim.run_observed(&mut |_| {}, &|| false, &mut [], &mut [&mut h])?;
    let total: u64 = h.bins.iter().sum();
    println!(
        "normal impact speeds on the obstacle at ({:.1}, {:.1}), U = {u}:",
        c.x, c.y
    );
    for (k, &n) in h.bins.iter().enumerate() {
        let bar = "#".repeat((60 * n / total.max(1)) as usize);
        println!(
            "{:5.2}–{:5.2} {n:6} {bar}",
            k as f64 * h.width,
            (k + 1) as f64 * h.width
        );
    }
    let events = sim.measurements().events.contacts;
    println!("{total} impacts; the engine counted {events} contacts");
    if total != events {
        return Err(format!("the observer saw {total} contacts begin, the engine {events}").into());
    }
    Ok(())
}
