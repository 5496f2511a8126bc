//! Head-on collisions run with the engine's own integrator and contact code, to measure the
//! restitution the time stepping actually delivers (docs/model.md, `granlift collide`).
//!
//! Two free grains approaching at relative speed `V`, or one grain hitting the fixed
//! ellipse's leftmost point A head-on at speed `V`. The measured restitution is
//! `e = −(relative normal velocity after)/(before)`. At Δt = 0.001 it depends on where within a
//! step the contact starts, so the collision is repeated for [`PHASES`] evenly spaced start
//! offsets; `measured` is their mean, with the spread beside it. Any contact law
//! (`contact.law`), with γ_n in the law's own damping convention (LAMMPS'); the closed forms
//! beside the measurement are the law's, where it has them.

use crate::config::{BoundaryX, Config, ContactLawKind, GRAIN_GRAIN};
use crate::state::grain::RADIUS;
use crate::state::particles::Particles;
use crate::EngineError;
use crate::Simulation;
use serde::{Deserialize, Serialize};

/// Number of contact-start phases sampled.
pub const PHASES: usize = 16;

/// What the grain hits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Target {
    /// Another free grain (`m_eff = m/2`).
    Disk,
    /// The fixed obstacle (`m_eff = m`).
    Obstacle,
}

/// A head-on collision experiment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Collision {
    /// Spring constant κ.
    pub kappa: f64,
    /// Normal damping rate γ_n.
    pub gamma_n: f64,
    /// Clip the normal force at zero.
    pub clip: bool,
    /// Time step.
    pub dt: f64,
    /// Approach speed (relative).
    pub speed: f64,
    /// What is hit.
    pub target: Target,
    /// The contact law (`contact.law`; κ_t its default 2κ/7 for a history law).
    #[serde(default)]
    pub law: ContactLawKind,
}

/// Measured and closed-form restitution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CollisionResult {
    /// Mean measured restitution over the start phases.
    pub measured: f64,
    /// Smallest measured value.
    pub measured_min: f64,
    /// Largest measured value.
    pub measured_max: f64,
    /// Exact damped-oscillator value (follows `clip`); `None` for a law without a closed form.
    pub exact: Option<f64>,
    /// Silbert's approximation; `None` for a law without a closed form.
    pub approx: Option<f64>,
    /// Reduced mass of the contact.
    pub m_eff: f64,
    /// Steps the contact lasted (first phase).
    pub contact_steps: u64,
}

fn base_config(c: &Collision) -> Config {
    let mut cfg = Config::default();
    cfg.system.lx = 60.0;
    cfg.system.ly = 60.0;
    cfg.flow.boundary_x = BoundaryX::Periodic;
    cfg.flow.f = 0.0;
    cfg.contact.kappa = c.kappa;
    cfg.contact.gamma_n = Some(c.gamma_n);
    cfg.contact.clip = c.clip;
    cfg.contact.law = c.law;
    cfg.run.dt = c.dt;
    cfg.obstacle.enabled = c.target == Target::Obstacle;
    cfg.obstacle.a = 5.0;
    cfg.obstacle.k = 0.8;
    cfg.obstacle.phi = 0.0;
    cfg
}

/// Runs the experiment.
pub fn head_on(c: &Collision) -> Result<CollisionResult, EngineError> {
    if !(c.speed.is_finite() && c.speed > 0.0) {
        return Err(EngineError::InvalidConfig {
            field: "speed",
            value: c.speed.to_string(),
            reason: "must be a finite number > 0",
        });
    }
    if !(c.kappa.is_finite() && c.kappa > 0.0) {
        return Err(EngineError::InvalidConfig {
            field: "kappa",
            value: c.kappa.to_string(),
            reason: "must be a finite number > 0",
        });
    }
    let cfg = base_config(c);
    let law = cfg.law()?;
    // Steps per contact: the run ends after the contact, whose length is about t_c.
    let t_c = law.resolution(&GRAIN_GRAIN, c.speed).contact_time;
    if c.dt.is_finite() && c.dt > 0.0 && t_c / c.dt > 1e6 {
        return Err(EngineError::InvalidConfig {
            field: "dt",
            value: c.dt.to_string(),
            reason: "is so small that a contact would take more than 10^6 steps",
        });
    }
    let m_eff = match c.target {
        Target::Disk => 0.5,
        Target::Obstacle => 1.0,
    };
    let closed = law
        .restitution(m_eff)
        .map_err(|source| EngineError::Contact {
            field: "contact.gamma_n",
            source,
        })?;
    let mut values = Vec::with_capacity(PHASES);
    let mut contact_steps = 0;
    for k in 0..PHASES {
        // Start just outside contact, a fraction of one step's travel away.
        let gap = (k as f64 + 0.5) / PHASES as f64 * c.speed * c.dt;
        let (e, steps) = one(&cfg, c, gap)?;
        if k == 0 {
            contact_steps = steps;
        }
        values.push(e);
    }
    // An unresolved collision (the grain jumped through, or deep into, its partner within a
    // step) gives a "restitution" outside [0, 1]: that is no result.
    if let Some(bad) = values.iter().find(|e| !(0.0..=1.0 + 1e-9).contains(*e)) {
        return Err(EngineError::InvalidConfig {
            field: "speed",
            value: c.speed.to_string(),
            reason: if *bad < 0.0 {
                "is too high to resolve: the grains passed through each other within a step (lower the speed or dt, or raise kappa)"
            } else {
                "is too high to resolve: the rebound came out faster than the approach (lower the speed or dt, or raise kappa)"
            },
        });
    }
    let mean = values.iter().sum::<f64>() / values.len() as f64;
    Ok(CollisionResult {
        measured: mean,
        measured_min: values.iter().cloned().fold(f64::MAX, f64::min),
        measured_max: values.iter().cloned().fold(f64::MIN, f64::max),
        exact: closed.map(|r| r.exact),
        approx: closed.map(|r| r.approx),
        m_eff,
        contact_steps,
    })
}

fn one(cfg: &Config, c: &Collision, gap: f64) -> Result<(f64, u64), EngineError> {
    let y = 0.5 * cfg.system.ly;
    let mut p;
    match c.target {
        Target::Disk => {
            p = Particles::zeroed(2);
            p.x[0] = 10.0;
            p.x[1] = 10.0 + 2.0 * RADIUS + gap;
            p.y[0] = y;
            p.y[1] = y;
            p.vx[0] = 0.5 * c.speed;
            p.vx[1] = -0.5 * c.speed;
        }
        Target::Obstacle => {
            p = Particles::zeroed(1);
            // The leftmost point A of the untilted ellipse is at x_E − a.
            p.x[0] = 0.5 * cfg.system.lx - cfg.obstacle.a - RADIUS - gap;
            p.y[0] = y;
            p.vx[0] = c.speed;
        }
    }
    let mut sim = Simulation::with_state(cfg.clone(), p)?;
    let approach = c.speed;
    let mut touched = false;
    let mut steps_in_contact = 0;
    let limit = (100.0 / c.dt) as u64 + 1_000_000;
    for _ in 0..limit {
        sim.step()?;
        // The grains by identity: the storage order may follow the cells (docs/model.md).
        let slot = |id: u32| {
            sim.ids()
                .iter()
                .position(|&k| k == id)
                .unwrap_or(id as usize)
        };
        let (a, b) = (slot(0), slot(1));
        let p = sim.particles();
        let in_contact = p.fx[a] != 0.0;
        if in_contact {
            touched = true;
            steps_in_contact += 1;
        } else if touched {
            let rel = match c.target {
                Target::Disk => p.vx[b] - p.vx[a],
                Target::Obstacle => -p.vx[a],
            };
            return Ok((rel / approach, steps_in_contact));
        }
    }
    Err(EngineError::InvalidConfig {
        field: "speed",
        value: c.speed.to_string(),
        reason: "the collision did not complete",
    })
}
