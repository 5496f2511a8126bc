//! The step's buffers: what a step reuses from one step to the next without it being state
//! (the thread pool, and buffers whose contents do not outlive a step or are rebuilt from
//! the state). A checkpoint does not keep them; a restored simulation builds them anew.

use super::forces::ObstacleHit;
use crate::config::Config;
use crate::measure::observe::{ObstacleContact, PairContact, WallContact};
use crate::state::history::Entry;
use crate::state::particles::Particles;
use crate::EngineError;

/// The step's buffers and thread pool (module docs).
#[derive(Debug, Clone, Default)]
pub(crate) struct Scratch {
    /// Worker pool when `run.threads > 1`.
    pub(crate) pool: Option<std::sync::Arc<rayon::ThreadPool>>,
    /// Per-slab buffers of obstacle contacts when the grains are sorted into slabs.
    pub(crate) obstacle_hits: Vec<Vec<ObstacleHit>>,
    /// Whether the last drift produced a non-finite velocity (grains).
    pub(crate) nonfinite: usize,
    /// Full-step velocities when sampling fields.
    pub(crate) vfull: (Vec<f64>, Vec<f64>),
    /// The grains near the inlet that a reinsertion checks against.
    pub(crate) inlet: Vec<u32>,
    /// The arrays being filled while sorting the grains, swapped in afterwards.
    pub(crate) sort_scratch: (Particles, Vec<u32>),
    /// The grains outside the box this step.
    pub(crate) exits: Vec<u32>,
    /// Whether an observer of obstacle contacts is attached: the step then records its
    /// obstacle contacts in `contact_log`.
    pub(crate) observing: bool,
    /// This step's obstacle contacts, while observing.
    pub(crate) contact_log: Vec<ObstacleContact>,
    /// Whether an attached observer wants grain–grain contacts: the pair loops then log
    /// theirs in `pair_log` (storage indices until the end of the evaluation).
    pub(crate) observing_pairs: bool,
    /// Whether an attached observer wants grain–wall contacts (logged in `wall_log`).
    pub(crate) observing_walls: bool,
    /// This step's grain–grain contacts, while observing them.
    pub(crate) pair_log: Vec<PairContact>,
    /// The grain–grain contacts of each slab, while observing them.
    pub(crate) slab_pair_log: Vec<Vec<PairContact>>,
    /// This step's grain–wall contacts, while observing them.
    pub(crate) wall_log: Vec<WallContact>,
    /// This step's history entries, becoming `state.history` at the end of the step.
    pub(crate) history_writes: Vec<Entry>,
    /// The history entries of each slab when the grains are sorted into slabs.
    pub(crate) slab_history: Vec<Vec<Entry>>,
    /// The grains of the near-obstacle list that can touch the obstacle before the next
    /// rebuild (a subset in the same order, `forces::obstacle`), the neighbour-list
    /// rebuild they were found after, and each one's distance from the obstacle then.
    pub(crate) obstacle_touch: (Option<u64>, Vec<u32>, Vec<f64>),
}

impl Scratch {
    /// The pool of `run.threads` and buffers for `system.n` grains.
    pub(crate) fn new(config: &Config) -> Result<Self, EngineError> {
        let n = config.system.n as usize;
        let threads = config.run.threads as usize;
        let pool = if threads > 1 {
            Some(std::sync::Arc::new(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .map_err(|_| EngineError::InvalidConfig {
                        field: "run.threads",
                        value: threads.to_string(),
                        reason: "could not start that many worker threads",
                    })?,
            ))
        } else {
            None
        };
        Ok(Self {
            pool,
            vfull: (vec![0.0; n], vec![0.0; n]),
            inlet: Vec::with_capacity(n),
            ..Default::default()
        })
    }

    /// The threads of the pool (1 without one).
    pub(crate) fn threads(&self) -> usize {
        self.pool.as_ref().map_or(1, |p| p.current_num_threads())
    }
}
