//! Runs: many steps with progress, a stop check, hooks every K steps and observers
//! ([`crate::measure::observe`]); the thermalise-then-measure run of a configuration, resumable
//! from a checkpoint.

use crate::measure::observe::Observer;
use crate::sim::Simulation;
use crate::EngineError;

impl Simulation {
    /// Runs `steps` steps, calling `progress(k)` with the number of steps just taken, every
    /// 1000 steps.
    pub fn advance(
        &mut self,
        steps: u64,
        progress: &mut dyn FnMut(u64),
    ) -> Result<(), EngineError> {
        self.advance_until(steps, progress, &|| false).map(|_| ())
    }

    /// Runs up to `steps` steps, calling `progress(k)` with the number of steps just taken
    /// every 1000 steps and asking `stop()` after every step, so that a stop is honoured
    /// within one step however long a step takes; returns the number of steps taken (fewer
    /// than `steps` when `stop` said so).
    pub fn advance_until(
        &mut self,
        steps: u64,
        progress: &mut dyn FnMut(u64),
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Result<u64, EngineError> {
        self.advance_hooked(steps, progress, stop, &mut [], &mut [])
    }

    /// Runs `steps` steps with `observers` watching each ([`crate::measure::observe`]: its obstacle
    /// contacts, the blocks it closes, the step); measured or not as
    /// [`Simulation::set_measuring`] says.
    ///
    /// ```
    /// use granlift_engine::{Config, Observer, Simulation};
    /// struct Steps(u64);
    /// impl Observer for Steps {
    ///     fn on_step(&mut self, _: &Simulation) {
    ///         self.0 += 1;
    ///     }
    /// }
    /// let mut cfg = Config::default();
    /// (cfg.system.n, cfg.system.lx, cfg.system.ly, cfg.obstacle.a) = (200, 30.0, 30.0, 3.0);
    /// let mut sim = Simulation::new(cfg)?;
    /// let mut count = Steps(0);
    /// sim.advance_observed(50, &mut [&mut count])?;
    /// assert_eq!((count.0, sim.steps()), (50, 50));
    /// # Ok::<(), granlift_engine::EngineError>(())
    /// ```
    pub fn advance_observed(
        &mut self,
        steps: u64,
        observers: &mut [&mut dyn Observer],
    ) -> Result<(), EngineError> {
        self.advance_hooked(steps, &mut |_| {}, &|| false, &mut [], observers)
            .map(|_| ())
    }

    /// [`Simulation::advance_until`], also calling each hook at every step count that is a
    /// multiple of its interval (a hook that returns `false` stops the run too) and the
    /// observers after every step.
    fn advance_hooked(
        &mut self,
        steps: u64,
        progress: &mut dyn FnMut(u64),
        stop: &(dyn Fn() -> bool + Sync),
        hooks: &mut [Every<'_>],
        observers: &mut [&mut dyn Observer],
    ) -> Result<u64, EngineError> {
        use crate::measure::observe::ContactKinds;
        let kinds = crate::measure::observe::wanted(observers);
        self.scratch.observing = kinds.contains(ContactKinds::OBSTACLE);
        self.scratch.observing_pairs = kinds.contains(ContactKinds::PAIRS);
        self.scratch.observing_walls = kinds.contains(ContactKinds::WALLS);
        self.scratch.contact_log.clear();
        self.scratch.pair_log.clear();
        self.scratch.wall_log.clear();
        // The flags are cleared on every way out, errors included.
        let r = self.advance_loop(steps, progress, stop, hooks, observers);
        self.scratch.observing = false;
        self.scratch.observing_pairs = false;
        self.scratch.observing_walls = false;
        r
    }

    /// The loop of [`Simulation::advance_hooked`], in blocks of up to 1000 steps.
    fn advance_loop(
        &mut self,
        steps: u64,
        progress: &mut dyn FnMut(u64),
        stop: &(dyn Fn() -> bool + Sync),
        hooks: &mut [Every<'_>],
        observers: &mut [&mut dyn Observer],
    ) -> Result<u64, EngineError> {
        let pool = self.scratch.pool.clone();
        let mut done = 0;
        while done < steps {
            let mut k = (steps - done).min(1000);
            for h in hooks.iter().filter(|h| h.every > 0) {
                k = k.min(h.every - self.state.step % h.every);
            }
            let taken = match &pool {
                Some(pool) if !self.nlist.bounds.is_empty() => pool.install(|| {
                    crate::neighbors::slabs::keeping_workers_awake(|| {
                        self.steps_here(k, stop, observers)
                    })
                }),
                // Enter the pool once per 1000 steps: the hand-over between threads is not free.
                Some(pool) => pool.install(|| self.steps_here(k, stop, observers)),
                None => self.steps_here(k, stop, observers),
            };
            // The hooks and the caller read the grains where they are (after an error too).
            self.materialise_all();
            let taken = taken?;
            done += taken;
            progress(taken);
            let mut go_on = true;
            for h in hooks.iter_mut() {
                go_on &= h.at(self);
            }
            if !go_on || taken < k || (done < steps && stop()) {
                break;
            }
        }
        Ok(done)
    }

    /// Up to `k` steps, fewer if `stop()` says so after one; the number taken.
    fn steps_here(
        &mut self,
        k: u64,
        stop: &(dyn Fn() -> bool + Sync),
        observers: &mut [&mut dyn Observer],
    ) -> Result<u64, EngineError> {
        for i in 0..k {
            let blocks = self.meas.forces.blocks.len();
            self.step_here()?;
            if !observers.is_empty() {
                self.materialise_all();
                let step = self.state.step;
                let mut log = std::mem::take(&mut self.scratch.contact_log);
                let mut pairs = std::mem::take(&mut self.scratch.pair_log);
                let mut walls = std::mem::take(&mut self.scratch.wall_log);
                log.iter_mut().for_each(|c| c.step = step);
                pairs.iter_mut().for_each(|c| c.step = step);
                walls.iter_mut().for_each(|c| c.step = step);
                let contacts = crate::measure::observe::StepContacts {
                    obstacle: &log,
                    pairs: &pairs,
                    walls: &walls,
                };
                crate::measure::observe::notify(self, observers, &contacts, blocks);
                log.clear();
                pairs.clear();
                walls.clear();
                self.scratch.contact_log = log;
                self.scratch.pair_log = pairs;
                self.scratch.wall_log = walls;
            }
            if i + 1 < k && stop() {
                return Ok(i + 1);
            }
        }
        Ok(k)
    }

    /// The full run of the configuration: `run.thermal_steps` unmeasured, then
    /// `run.measure_steps` measured. Returns the wall time spent stepping, in seconds.
    ///
    /// ```
    /// use granlift_engine::{Config, Simulation};
    /// let mut cfg = Config::default();
    /// (cfg.system.n, cfg.system.lx, cfg.system.ly, cfg.obstacle.a) = (300, 36.0, 30.0, 4.0);
    /// (cfg.run.thermal_steps, cfg.run.measure_steps, cfg.run.block) = (200, 1_000, 250);
    /// let mut sim = Simulation::new(cfg)?;
    /// let wall = sim.run(&mut |_| {})?;
    /// let s = sim.summary(wall)?;
    /// assert_eq!((s.steps, s.measured_steps, s.lift.n_blocks), (1_200, 1_000, 4));
    /// assert!(s.lift.mean.is_some() && s.valid);
    /// # Ok::<(), granlift_engine::EngineError>(())
    /// ```
    pub fn run(&mut self, progress: &mut dyn FnMut(u64)) -> Result<f64, EngineError> {
        self.run_until(progress, &|| false).map(|(wall, _)| wall)
    }

    /// [`Simulation::run`], but `stop()` is asked after every step; returns the wall time and
    /// whether the run was stopped early (its accumulators then hold what was measured so far,
    /// and [`Simulation::summary`] reduces those).
    pub fn run_until(
        &mut self,
        progress: &mut dyn FnMut(u64),
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Result<(f64, bool), EngineError> {
        self.run_with(progress, stop, &mut [])
    }

    /// [`Simulation::run_until`], also calling `frame(self)` before the first step and then at
    /// every step count that is a multiple of `every` (thermalisation included; `every = 0`:
    /// never), e.g. to write the grains for a movie. A frame that returns `false` stops the
    /// run as `stop()` does.
    pub fn run_with_frames(
        &mut self,
        progress: &mut dyn FnMut(u64),
        stop: &(dyn Fn() -> bool + Sync),
        every: u64,
        frame: &mut dyn FnMut(&Simulation) -> bool,
    ) -> Result<(f64, bool), EngineError> {
        self.run_with(progress, stop, &mut [Every { every, call: frame }])
    }

    /// The run of the configuration from where this simulation stands: thermalisation while
    /// fewer than `run.thermal_steps` steps are taken, then measurement up to
    /// `run.measure_steps` measured steps, so that a simulation restored from a checkpoint
    /// ([`Simulation::from_checkpoint`]) finishes the run it was part of. Each hook is called
    /// at every step count that is a multiple of its interval, and before the first step of a
    /// run that starts at step 0; a hook that returns `false` stops the run as `stop()` does.
    /// Returns the wall time spent and whether the run stopped before its end.
    pub fn run_with(
        &mut self,
        progress: &mut dyn FnMut(u64),
        stop: &(dyn Fn() -> bool + Sync),
        hooks: &mut [Every<'_>],
    ) -> Result<(f64, bool), EngineError> {
        self.run_observed(progress, stop, hooks, &mut [])
    }

    /// The run of the configuration ([`Simulation::run`]) with one observer watching every
    /// step, thermalisation included ([`Simulation::is_measuring`] tells which), and its
    /// summary: the simplest way to add a measurement of one's own.
    ///
    /// ```
    /// use granlift_engine::{Config, Observer, ObstacleContact, Simulation};
    /// #[derive(Default)]
    /// struct Hits(u64); // obstacle contact-steps
    /// impl Observer for Hits {
    ///     fn on_obstacle_contact(&mut self, _: &ObstacleContact) {
    ///         self.0 += 1;
    ///     }
    /// }
    /// let mut sim = Simulation::new(Config::small())?;
    /// let mut hits = Hits::default();
    /// let summary = sim.run_observing(&mut hits)?;
    /// assert!(hits.0 > summary.diagnostics.obstacle_contacts); // thermalisation too
    /// # Ok::<(), granlift_engine::EngineError>(())
    /// ```
    pub fn run_observing(
        &mut self,
        observer: &mut dyn Observer,
    ) -> Result<crate::Summary, EngineError> {
        let (wall, _) = self.run_observed(&mut |_| {}, &|| false, &mut [], &mut [observer])?;
        self.summary(wall)
    }

    /// [`Simulation::run_with`] with `observers` watching every step ([`crate::measure::observe`]).
    pub fn run_observed(
        &mut self,
        progress: &mut dyn FnMut(u64),
        stop: &(dyn Fn() -> bool + Sync),
        hooks: &mut [Every<'_>],
        observers: &mut [&mut dyn Observer],
    ) -> Result<(f64, bool), EngineError> {
        let start = std::time::Instant::now();
        let (thermal, measure) = (self.config.run.thermal_steps, self.config.run.measure_steps);
        let thermal_left = thermal.saturating_sub(self.state.step);
        let measure_left = measure.saturating_sub(self.meas.steps);
        let mut stopped = false;
        if self.state.step == 0 {
            for h in hooks.iter_mut() {
                stopped |= !h.at(self);
            }
        }
        if !stopped && thermal_left > 0 {
            self.set_measuring(false);
            stopped =
                self.advance_hooked(thermal_left, progress, stop, hooks, observers)? < thermal_left;
        }
        if !stopped && measure_left > 0 {
            self.set_measuring(true);
            stopped =
                self.advance_hooked(measure_left, progress, stop, hooks, observers)? < measure_left;
        }
        self.set_measuring(false);
        self.stopped_early = stopped;
        Ok((start.elapsed().as_secs_f64(), stopped))
    }
}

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
    fn at(&mut self, sim: &Simulation) -> bool {
        if self.every > 0 && sim.state.step % self.every == 0 {
            (self.call)(sim)
        } else {
            true
        }
    }
}
