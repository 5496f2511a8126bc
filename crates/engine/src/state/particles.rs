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

    /// These grains, stored in the order `ids` names (`ids[k]` the identity of grain `k`, as
    /// [`crate::Simulation::ids`] gives them), in identity order: grain `i` of the result is
    /// the one of identity `i`. A copy as it is when `ids` is the identity; `None` when `ids`
    /// is not a permutation of the grains.
    pub fn in_identity_order(&self, ids: &[u32]) -> Option<Particles> {
        let n = self.len();
        if ids.len() != n || self.lens().iter().any(|&l| l != n) {
            return None;
        }
        let mut out = self.clone();
        let mut seen = vec![false; n];
        for (k, &id) in ids.iter().enumerate() {
            let i = id as usize;
            if i >= n || std::mem::replace(&mut seen[i], true) {
                return None;
            }
            out.x[i] = self.x[k];
            out.y[i] = self.y[k];
            out.vx[i] = self.vx[k];
            out.vy[i] = self.vy[k];
            out.omega[i] = self.omega[k];
            out.fx[i] = self.fx[k];
            out.fy[i] = self.fy[k];
            out.torque[i] = self.torque[k];
        }
        Some(out)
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

#[cfg(test)]
mod tests {
    use super::Particles;

    /// Grain `k` stored with identity `ids[k]` lands at `ids[k]`, every array alike; `ids`
    /// that are not a permutation are refused.
    #[test]
    fn in_identity_order_puts_each_grain_at_its_identity() {
        let mut p = Particles::zeroed(3);
        for k in 0..3 {
            let v = k as f64;
            (p.x[k], p.y[k], p.vx[k], p.vy[k]) = (v, 10.0 + v, 20.0 + v, 30.0 + v);
            (p.omega[k], p.fx[k], p.fy[k], p.torque[k]) = (40.0 + v, 50.0 + v, 60.0 + v, 70.0 + v);
        }
        let q = p.in_identity_order(&[2, 0, 1]).unwrap();
        assert_eq!(q.x, [1.0, 2.0, 0.0]);
        assert_eq!(q.torque, [71.0, 72.0, 70.0]);
        assert_eq!(q.vy, [31.0, 32.0, 30.0]);
        assert_eq!(p.in_identity_order(&[0, 1, 2]).unwrap(), p);
        assert!(p.in_identity_order(&[0, 0, 1]).is_none());
        assert!(p.in_identity_order(&[0, 1, 3]).is_none());
        assert!(p.in_identity_order(&[0, 1]).is_none());
    }
}
