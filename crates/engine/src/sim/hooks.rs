//! Hooks of a run: a callback every K steps ([`Every`], [`crate::Simulation::run_with`]).

use super::Simulation;

/// A hook of [`Simulation::run_with`]: `call` at every step count that is a multiple of
/// `every` (0: never).
pub struct Every<'a> {
    /// The interval in steps.
    pub every: u64,
    /// The callback; `false` stops the run.
    pub call: &'a mut dyn FnMut(&Simulation) -> bool,
}

impl Every<'_> {
    /// Calls the hook if it is due at the current step; whether to go on.
    pub(super) fn at(&mut self, sim: &Simulation) -> bool {
        if self.every > 0 && sim.steps() % self.every == 0 {
            (self.call)(sim)
        } else {
            true
        }
    }
}
