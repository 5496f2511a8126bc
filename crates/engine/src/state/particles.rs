//! Particle storage: one flat `Vec<f64>` per property (structure of arrays).

use serde::{Deserialize, Serialize};

/// All grains' dynamic state. Index `i` is the same grain in every array.
///
/// Inside a running [`crate::Simulation`] the velocity arrays hold the leapfrog's half-step
/// velocities `v(n − ½)` between steps; `Simulation::full_step_state` gives `v(n)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Particles {
    /// x positions.
    pub x: Vec<f64>,
    /// y positions.
    pub y: Vec<f64>,
    /// x velocities.
    pub vx: Vec<f64>,
    /// y velocities.
    pub vy: Vec<f64>,
    /// Angular velocities (counter-clockwise positive).
    pub omega: Vec<f64>,
    /// x forces of the last force evaluation.
    pub fx: Vec<f64>,
    /// y forces of the last force evaluation.
    pub fy: Vec<f64>,
    /// Torques of the last force evaluation.
    pub torque: Vec<f64>,
}

impl Particles {
    /// `n` grains at the origin, at rest.
    pub fn zeroed(n: usize) -> Self {
        Self {
            x: vec![0.0; n],
            y: vec![0.0; n],
            vx: vec![0.0; n],
            vy: vec![0.0; n],
            omega: vec![0.0; n],
            fx: vec![0.0; n],
            fy: vec![0.0; n],
            torque: vec![0.0; n],
        }
    }

    /// Number of grains.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are no grains.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }
}

impl Particles {
    /// The lengths of the eight arrays, `x` first: all equal in a consistent state.
    pub(crate) fn lens(&self) -> [usize; 8] {
        [
            self.x.len(),
            self.y.len(),
            self.vx.len(),
            self.vy.len(),
            self.omega.len(),
            self.fx.len(),
            self.fy.len(),
            self.torque.len(),
        ]
    }
}

/// The grains' positions and velocities, to change in place (their number cannot change):
/// what [`crate::Simulation::particles_mut`] lends out. Forces and torques are the
/// simulation's to recompute ([`crate::Simulation::refresh_forces`]).
#[derive(Debug)]
pub struct ParticlesMut<'a> {
    /// x positions.
    pub x: &'a mut [f64],
    /// y positions.
    pub y: &'a mut [f64],
    /// x velocities.
    pub vx: &'a mut [f64],
    /// y velocities.
    pub vy: &'a mut [f64],
    /// Angular velocities (counter-clockwise positive).
    pub omega: &'a mut [f64],
}

impl ParticlesMut<'_> {
    /// Number of grains.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are no grains.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }
}
