//! Format 5 of the checkpoint payload: the wire types, separate from the engine's structs, and
//! their conversion from and to the state-only parts of a simulation.
//!
//! Everything here is state, and nothing is derived (docs/outputs.md, "Checkpoints"):
//!
//! - `config`: the configuration as JSON text, the run file's keys (a key added later with a
//!   default reads as that default);
//! - `run`: the step counter and the run's phase flags;
//! - `generator`: the PCG-64 generator's 128-bit state and increment;
//! - `grains`: per grain, in storage order, its identity, position, velocity, spin, and the
//!   force and torque of the last evaluation (the next kick reads them); whether the
//!   velocities are the leapfrog's half-step ones `v(n − ½)` (between steps) or full-step
//!   ones; the force on the obstacle at the last evaluation;
//! - `history`: the history law's tangential displacement ξ per contact, named by grain
//!   identities and the fixed body;
//! - `neighbours`: what the neighbour list follows from — the positions at its last rebuild,
//!   the displacement bound since, the grains reinserted since — or nothing when it is stale;
//!   the rebuild count;
//! - `ballistic`: the ballistic scheme's sets (active, watched, evaluated pairs), its horizon
//!   and the ballistic grains' largest speed, while it is engaged (its references are the
//!   positions at the last rebuild); its counters;
//! - `measurements`: every accumulator; the diagnostics as JSON text (a counter added later
//!   reads as zero).
//!
//! Grain references (fresh grains, active and watched grains, evaluated pairs) are storage
//! slots, indices into the `grains` arrays; contacts are named by identities. This file is
//! frozen once a later format exists (the migration steps are in the parent module's
//! `decode`).

use super::{CheckpointError, Phase, Restore, Saved};
use crate::config::Config;
use crate::measure::Diagnostics;
use crate::neighbors::ListReference;
use crate::state::grain::RADIUS;
use crate::state::history::{ContactHistory, OBSTACLE, WALL_HIGH, WALL_LOW};
use crate::EngineError;
use serde::{Deserialize, Serialize};

/// The payload of format 5.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct Checkpoint {
    /// The configuration, JSON text of [`Config`].
    pub(super) config: String,
    pub(super) run: Run,
    pub(super) generator: Generator,
    pub(super) grains: Grains,
    /// Sorted by the grain, then the other.
    pub(super) history: Vec<Contact>,
    pub(super) neighbours: Neighbours,
    pub(super) ballistic: Ballistic,
    pub(super) measurements: Measurements,
}

/// The step counter and the run's phase.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct Run {
    /// Steps taken.
    pub(super) step: u64,
    /// Whether the steps are measured (a checkpoint taken during the measurement).
    pub(super) measuring: bool,
    /// Whether the last run stopped before its end.
    pub(super) stopped_early: bool,
}

/// The generator (PCG XSL RR 128/64, `rand_pcg::Pcg64`): its two 128-bit words.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct Generator {
    pub(super) state: u128,
    /// Odd.
    pub(super) increment: u128,
}

/// The grains, in storage order (slot `k` of every array is one grain).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct Grains {
    /// The identity (index in the initial state) of each slot: a permutation.
    pub(super) ids: Vec<u32>,
    pub(super) x: Vec<f64>,
    pub(super) y: Vec<f64>,
    /// Velocities: `v(n − ½)` when `half_step`, else `v(n)`.
    pub(super) vx: Vec<f64>,
    pub(super) vy: Vec<f64>,
    pub(super) omega: Vec<f64>,
    /// Force and torque of the last evaluation, at the current positions.
    pub(super) fx: Vec<f64>,
    pub(super) fy: Vec<f64>,
    pub(super) torque: Vec<f64>,
    pub(super) half_step: bool,
    /// `[fx, fy, fx_n, fy_n, fx_t, fy_t]` on the obstacle at the last evaluation.
    pub(super) obstacle_force: [f64; 6],
}

/// What a contact is with.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(super) enum Body {
    /// The grain of this identity (higher than the contact's `grain`).
    Grain(u32),
    Obstacle,
    /// The wall at y = 0.
    LowerWall,
    /// The wall at y = L_Y.
    UpperWall,
}

/// One contact of the history law.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(super) struct Contact {
    /// The identity of the (lower) grain.
    pub(super) grain: u32,
    pub(super) other: Body,
    /// The elastic tangential displacement of `grain` relative to `other`.
    pub(super) xi: [f64; 2],
}

/// What the neighbour list follows from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct Neighbours {
    /// Rebuilds so far.
    pub(super) rebuilds: u64,
    /// `None`: the list is stale (the next step rebuilds it from the grains).
    pub(super) reference: Option<Reference>,
}

/// A valid list's origin.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct Reference {
    /// Positions at the last rebuild, in storage order.
    pub(super) x: Vec<f64>,
    pub(super) y: Vec<f64>,
    /// The bound on every grain's displacement since (≤ skin/2).
    pub(super) moved: f64,
    /// Slots of the grains reinserted since, in order of reinsertion.
    pub(super) fresh: Vec<u32>,
}

/// The ballistic scheme (`run.ballistic`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct Ballistic {
    /// Σ over the steps of the active, watched and evaluated counts; the steps; the wakes.
    pub(super) active_sum: u64,
    pub(super) watched_sum: u64,
    pub(super) checked_sum: u64,
    pub(super) counted_steps: u64,
    pub(super) wakes: u64,
    /// `None` when not engaged (every grain stepped until the next rebuild).
    pub(super) engaged: Option<Engaged>,
}

/// The ballistic scheme's sets since the last rebuild.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct Engaged {
    /// Drifts since the rebuild, and the most before the next.
    pub(super) since: u64,
    pub(super) horizon: u64,
    /// The ballistic grains' largest squared speed at the rebuild.
    pub(super) vmax2: f64,
    /// Slots of the active grains: those of the rebuild, then in order of waking.
    pub(super) active: Vec<u32>,
    /// Slots of the watched grains, in order.
    pub(super) watched: Vec<u32>,
    /// How many of `watched` have woken.
    pub(super) watched_woken: u64,
    /// The evaluated pairs (slots), in order.
    pub(super) checked: Vec<(u32, u32)>,
}

/// The accumulators (docs/outputs.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct Measurements {
    /// Measured steps.
    pub(super) steps: u64,
    pub(super) forces: Forces,
    pub(super) fields: Fields,
    pub(super) profiles: Profiles,
    /// Arcs AD and AC.
    pub(super) arcs: [Arc; 2],
    pub(super) events: Events,
    /// JSON text of the diagnostics.
    pub(super) diagnostics: String,
    pub(super) upstream_fraction_sum: f64,
    pub(super) upstream_samples: u64,
}

/// The force blocks (of `run.block` steps).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct Forces {
    /// Sum over the block in progress, and its steps.
    pub(super) acc: [f64; 6],
    pub(super) in_block: u64,
    /// Completed block averages and the step at the end of each.
    pub(super) blocks: Vec<[f64; 6]>,
    pub(super) end_steps: Vec<u64>,
    /// Sum over every step pushed, and their number.
    pub(super) total: [f64; 6],
    pub(super) steps: u64,
}

/// The field bins (their layout follows from the box).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct Fields {
    pub(super) count: Vec<f64>,
    pub(super) sum_vx: Vec<f64>,
    pub(super) sum_vy: Vec<f64>,
    pub(super) samples: u64,
}

/// The α profiles (`run.profile_bins` bins).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct Profiles {
    pub(super) count: Vec<u64>,
    pub(super) sum_vx: Vec<f64>,
    pub(super) sum_vy: Vec<f64>,
    pub(super) sum_fx: Vec<f64>,
    pub(super) sum_fy: Vec<f64>,
    pub(super) sum_fn: Vec<f64>,
    pub(super) sum_ft: Vec<f64>,
}

/// The sums of one arc.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(super) struct Arc {
    pub(super) contacts: u64,
    pub(super) sum_vx: f64,
    pub(super) sum_vy: f64,
    pub(super) sum_fx: f64,
    pub(super) sum_fy: f64,
}

/// The contact events.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct Events {
    pub(super) contacts: u64,
    pub(super) sliding: u64,
    /// The grains (identities, increasing) touching at the last step, and whether each
    /// contact has slid.
    pub(super) ongoing: Vec<(u32, bool)>,
}

fn inconsistent(what: impl Into<String>) -> CheckpointError {
    CheckpointError::Inconsistent(what.into())
}

impl Checkpoint {
    /// The payload's bytes.
    pub(super) fn encode(&self) -> Result<Vec<u8>, CheckpointError> {
        postcard::to_allocvec(self).map_err(|e| CheckpointError::Encode(e.to_string()))
    }

    /// The wire types of a payload.
    pub(super) fn decode(payload: &[u8]) -> Result<Self, CheckpointError> {
        match postcard::take_from_bytes::<Self>(payload) {
            Ok((c, [])) => Ok(c),
            Ok((_, rest)) => Err(CheckpointError::Decode(format!(
                "{} bytes left after the state",
                rest.len()
            ))),
            Err(e) => Err(CheckpointError::Decode(format!("format 5 payload: {e}"))),
        }
    }

    /// The state of the parts `sim`.
    pub(super) fn of(sim: &Saved<'_>) -> Result<Self, CheckpointError> {
        if !sim.ballistic.is_materialised() {
            // Never after a public call (each leaves the grains where they are); a copy keeps
            // `checkpoint` free of side effects all the same.
            let (mut state, mut ballistic) = (sim.state.clone(), sim.ballistic.clone());
            crate::stepping::materialise_all(sim.config, sim.nlist, &mut ballistic, &mut state);
            return Self::of(&Saved {
                state: &state,
                ballistic: &ballistic,
                ..*sim
            });
        }
        let (state, meas) = (sim.state, sim.meas);
        let p = &state.p;
        let config = serde_json::to_string(&sim.config)
            .map_err(|e| CheckpointError::Encode(format!("the configuration: {e}")))?;
        let generator = postcard::to_allocvec(&state.rng)
            .ok()
            .and_then(|b| postcard::from_bytes::<Generator>(&b).ok())
            .ok_or_else(|| CheckpointError::Encode("the generator".into()))?;
        let history = state
            .history
            .entries()
            .iter()
            .map(|&(key, xi)| {
                let (grain, b) = ((key >> 32) as u32, key as u32);
                let other = match b {
                    OBSTACLE => Body::Obstacle,
                    WALL_LOW => Body::LowerWall,
                    WALL_HIGH => Body::UpperWall,
                    j => Body::Grain(j),
                };
                Contact { grain, other, xi }
            })
            .collect();
        let b = sim.ballistic;
        let reference = match sim.nlist.reference() {
            None => None,
            Some(r) => {
                // Under the ballistic scheme its references are the positions at the rebuild.
                let (x, y) = match b.saved() {
                    Some(s) if r.x.len() != p.len() => (s.x0, s.y0),
                    _ => (r.x, r.y),
                };
                if x.len() != p.len() {
                    return Err(CheckpointError::Encode(
                        "the positions at the last rebuild are not kept".into(),
                    ));
                }
                Some(Reference {
                    x: x.to_vec(),
                    y: y.to_vec(),
                    moved: r.moved,
                    fresh: r.fresh.to_vec(),
                })
            }
        };
        let engaged = b.saved().map(|s| Engaged {
            since: s.since,
            horizon: s.horizon,
            vmax2: s.vmax2,
            active: s.active_list.to_vec(),
            watched: s.watch_list.to_vec(),
            watched_woken: s.watch_woken as u64,
            checked: s.checked.to_vec(),
        });
        let (f, fl, pr) = (&meas.forces, &meas.fields, &meas.profiles);
        let arc = |a: &crate::measure::ArcSums| Arc {
            contacts: a.contacts,
            sum_vx: a.sum_vx,
            sum_vy: a.sum_vy,
            sum_fx: a.sum_fx,
            sum_fy: a.sum_fy,
        };
        Ok(Self {
            config,
            run: Run {
                step: state.step,
                measuring: sim.measuring,
                stopped_early: sim.stopped_early,
            },
            generator,
            grains: Grains {
                ids: state.ids.clone(),
                x: p.x.clone(),
                y: p.y.clone(),
                vx: p.vx.clone(),
                vy: p.vy.clone(),
                omega: p.omega.clone(),
                fx: p.fx.clone(),
                fy: p.fy.clone(),
                torque: p.torque.clone(),
                half_step: state.half_step,
                obstacle_force: state.obstacle_force,
            },
            history,
            neighbours: Neighbours {
                rebuilds: sim.nlist.rebuilds,
                reference,
            },
            ballistic: Ballistic {
                active_sum: b.active_sum,
                watched_sum: b.watched_sum,
                checked_sum: b.checked_sum,
                counted_steps: b.counted_steps,
                wakes: b.wakes,
                engaged,
            },
            measurements: Measurements {
                steps: meas.steps,
                forces: Forces {
                    acc: f.acc,
                    in_block: f.in_block,
                    blocks: f.blocks.clone(),
                    end_steps: f.end_steps.clone(),
                    total: f.total,
                    steps: f.steps,
                },
                fields: Fields {
                    count: fl.count.clone(),
                    sum_vx: fl.sum_vx.clone(),
                    sum_vy: fl.sum_vy.clone(),
                    samples: fl.samples,
                },
                profiles: Profiles {
                    count: pr.count.clone(),
                    sum_vx: pr.sum_vx.clone(),
                    sum_vy: pr.sum_vy.clone(),
                    sum_fx: pr.sum_fx.clone(),
                    sum_fy: pr.sum_fy.clone(),
                    sum_fn: pr.sum_fn.clone(),
                    sum_ft: pr.sum_ft.clone(),
                },
                arcs: [arc(&meas.arcs.ad), arc(&meas.arcs.ac)],
                events: Events {
                    contacts: meas.events.contacts,
                    sliding: meas.events.sliding,
                    ongoing: meas.events.ongoing.clone(),
                },
                diagnostics: serde_json::to_string(&meas.diagnostics)
                    .map_err(|e| CheckpointError::Encode(format!("the diagnostics: {e}")))?,
                upstream_fraction_sum: meas.upstream_fraction_sum,
                upstream_samples: meas.upstream_samples,
            },
        })
    }

    /// The configuration this state is of (validated by the caller, as a new run's).
    pub(super) fn config(&self) -> Result<Config, EngineError> {
        Ok(Config::from_json_str(&self.config)
            .map_err(|e| inconsistent(format!("its configuration does not read as one: {e}")))?)
    }

    /// Fills the parts `sim`, built from [`Checkpoint::config`], with this state, checked;
    /// rebuilds the neighbour list and the ballistic scheme's derived parts; the run's phase.
    pub(super) fn restore(self, sim: Restore<'_>) -> Result<Phase, EngineError> {
        let n = sim.config.system.n as usize;
        let g = self.grains;
        let lens = [
            g.ids.len(),
            g.x.len(),
            g.y.len(),
            g.vx.len(),
            g.vy.len(),
            g.omega.len(),
            g.fx.len(),
            g.fy.len(),
            g.torque.len(),
        ];
        if lens.iter().any(|&l| l != n) {
            return Err(inconsistent(format!(
                "grain arrays of lengths {lens:?} (identities first) for system.n = {n}"
            ))
            .into());
        }
        // A non-finite value is state too (a run that blew up, saved to be looked at): it is
        // restored as it was, and stepping on reports it as the saved run would.
        let state = &mut *sim.state;
        let p = &mut state.p;
        (p.x, p.y, p.vx, p.vy, p.omega) = (g.x, g.y, g.vx, g.vy, g.omega);
        (p.fx, p.fy, p.torque) = (g.fx, g.fy, g.torque);
        state.ids = g.ids;
        state.half_step = g.half_step;
        state.obstacle_force = g.obstacle_force;
        state.step = self.run.step;
        if self.generator.increment % 2 == 0 {
            return Err(inconsistent("the generator's increment is even").into());
        }
        state.rng = postcard::to_allocvec(&self.generator)
            .ok()
            .and_then(|b| postcard::from_bytes(&b).ok())
            .ok_or_else(|| inconsistent("the generator does not read back"))?;
        let entries = self.history.iter().map(|c| {
            let b = match c.other {
                Body::Grain(j) => j,
                Body::Obstacle => OBSTACLE,
                Body::LowerWall => WALL_LOW,
                Body::UpperWall => WALL_HIGH,
            };
            ((c.grain as u64) << 32 | b as u64, c.xi)
        });
        state.history = ContactHistory::from_entries(entries.collect());
        if state.history.len() > 0 && !sim.scene.law().keeps_history() {
            return Err(inconsistent("contact history for a law that keeps none").into());
        }
        state.check(n).map_err(inconsistent)?;
        let phase = Phase {
            measuring: self.run.measuring,
            stopped_early: self.run.stopped_early,
        };
        restore_measurements(sim.meas, self.measurements)?;

        let nb = self.neighbours;
        match &nb.reference {
            Some(r) => {
                let r = ListReference {
                    x: &r.x,
                    y: &r.y,
                    moved: r.moved,
                    fresh: &r.fresh,
                };
                sim.nlist
                    .restore(r, 2.0 * RADIUS, nb.rebuilds)
                    .map_err(|e| inconsistent(format!("its neighbour list: {e}")))?;
            }
            None => sim.nlist.rebuilds = nb.rebuilds,
        }
        let b = self.ballistic;
        let sb = &mut *sim.ballistic;
        (sb.active_sum, sb.watched_sum, sb.checked_sum) =
            (b.active_sum, b.watched_sum, b.checked_sum);
        (sb.counted_steps, sb.wakes) = (b.counted_steps, b.wakes);
        if let Some(e) = b.engaged {
            let (Some(r), true) = (
                &nb.reference,
                crate::stepping::ballistic_on(sim.config, sim.nlist),
            ) else {
                return Err(inconsistent(
                    "ballistic references without a valid neighbour list or run.ballistic",
                )
                .into());
            };
            let saved = crate::stepping::ballistic::Saved {
                x0: &r.x,
                y0: &r.y,
                since: e.since,
                horizon: e.horizon,
                vmax2: e.vmax2,
                active_list: &e.active,
                watch_list: &e.watched,
                watch_woken: e.watched_woken as usize,
                checked: &e.checked,
            };
            sim.ballistic
                .restore(saved, &sim.nlist.pairs)
                .map_err(|e| inconsistent(format!("its ballistic bookkeeping: {e}")))?;
            // The ballistic grains must be where their references put them.
            let (mut moved, mut b) = (sim.state.clone(), sim.ballistic.clone());
            crate::stepping::materialise_all(sim.config, sim.nlist, &mut b, &mut moved);
            let (a, b) = (&moved.p, &sim.state.p);
            let off = |k: usize| {
                (a.x[k].to_bits(), a.y[k].to_bits()) != (b.x[k].to_bits(), b.y[k].to_bits())
            };
            if let Some(k) = (0..n).find(|&k| off(k)) {
                return Err(inconsistent(format!(
                    "ballistic grain slot {k} is not where its reference and velocity put it"
                ))
                .into());
            }
        }
        Ok(phase)
    }
}

/// Fills the new accumulators `meas` (laid out by the configuration) from `m`.
fn restore_measurements(
    meas: &mut crate::measure::Measurements,
    m: Measurements,
) -> Result<(), CheckpointError> {
    let fits = |what: &str, got: usize, want: usize| {
        (got == want).then_some(()).ok_or_else(|| {
            inconsistent(format!(
                "{what}: {got} values where the configuration makes {want}"
            ))
        })
    };
    let (nf, np) = (meas.fields.count.len(), meas.profiles.bins);
    for (what, v) in [
        ("field counts", &m.fields.count),
        ("field vx sums", &m.fields.sum_vx),
        ("field vy sums", &m.fields.sum_vy),
    ] {
        fits(what, v.len(), nf)?;
    }
    fits("profile counts", m.profiles.count.len(), np)?;
    let pr = &m.profiles;
    for v in [
        &pr.sum_vx, &pr.sum_vy, &pr.sum_fx, &pr.sum_fy, &pr.sum_fn, &pr.sum_ft,
    ] {
        fits("profile sums", v.len(), np)?;
    }
    let f = m.forces;
    fits("force block ends", f.end_steps.len(), f.blocks.len())?;
    if f.in_block >= meas.forces.block {
        return Err(inconsistent(format!(
            "{} steps in the force block in progress, run.block = {}",
            f.in_block, meas.forces.block
        )));
    }
    let ev = &m.events.ongoing;
    if ev.windows(2).any(|w| w[0].0 >= w[1].0) {
        return Err(inconsistent("the ongoing obstacle contacts are not sorted"));
    }
    let fo = &mut meas.forces;
    (fo.acc, fo.in_block, fo.blocks, fo.end_steps) = (f.acc, f.in_block, f.blocks, f.end_steps);
    (fo.total, fo.steps) = (f.total, f.steps);
    let fl = &mut meas.fields;
    (fl.count, fl.sum_vx, fl.sum_vy) = (m.fields.count, m.fields.sum_vx, m.fields.sum_vy);
    fl.samples = m.fields.samples;
    let p = m.profiles;
    let q = &mut meas.profiles;
    (q.count, q.sum_vx, q.sum_vy, q.sum_fx) = (p.count, p.sum_vx, p.sum_vy, p.sum_fx);
    (q.sum_fy, q.sum_fn, q.sum_ft) = (p.sum_fy, p.sum_fn, p.sum_ft);
    let arc = |a: Arc| crate::measure::ArcSums {
        contacts: a.contacts,
        sum_vx: a.sum_vx,
        sum_vy: a.sum_vy,
        sum_fx: a.sum_fx,
        sum_fy: a.sum_fy,
    };
    (meas.arcs.ad, meas.arcs.ac) = (arc(m.arcs[0]), arc(m.arcs[1]));
    meas.events.contacts = m.events.contacts;
    meas.events.sliding = m.events.sliding;
    meas.events.ongoing = m.events.ongoing;
    meas.diagnostics = serde_json::from_str::<Diagnostics>(&m.diagnostics)
        .map_err(|e| inconsistent(format!("its diagnostics do not read: {e}")))?;
    meas.upstream_fraction_sum = m.upstream_fraction_sum;
    meas.upstream_samples = m.upstream_samples;
    meas.steps = m.steps;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Simulation;

    fn sim(ballistic: bool, reorder: bool) -> Simulation {
        let mut cfg = Config::default();
        (cfg.system.n, cfg.system.lx, cfg.system.ly, cfg.obstacle.a) = (200, 30.0, 30.0, 3.0);
        cfg.contact.law = crate::ContactLawKind::HookeHistory;
        cfg.run.ballistic = ballistic;
        (cfg.run.reorder, cfg.run.threads) = (reorder, 1 + reorder as u64);
        let mut s = Simulation::new(cfg).unwrap();
        s.set_measuring(true);
        s.advance(137, &mut |_| {}).unwrap();
        s
    }

    fn wire(s: &Simulation) -> Checkpoint {
        Checkpoint::of(&s.saved()).unwrap()
    }

    /// The simulation the driver assembles from `c`.
    fn restore(c: Checkpoint) -> Result<Simulation, EngineError> {
        Simulation::restored(super::super::Read(c))
    }

    fn refused(c: Checkpoint) -> String {
        match restore(c) {
            Err(EngineError::Checkpoint(CheckpointError::Inconsistent(m))) => m,
            other => panic!("not refused as inconsistent: {other:?}"),
        }
    }

    /// The neighbour list and the ballistic bookkeeping rebuilt on restore are the saved
    /// ones, pair for pair and band for band, in the stepped, ballistic and slab layouts, at a
    /// step off any rebuild with grains reinserted since: so the restored run evaluates the
    /// same pairs in the same order and rebuilds at the same step; under the ballistic scheme
    /// with grains woken since, so that the pair index for waking holds only the pairs of two
    /// grains ballistic at the classification. (Rebuilding them from the current positions,
    /// forgetting the displacement bound, or indexing by the active set after the wakes fails
    /// here.)
    #[test]
    fn the_restored_lists_are_the_saved_ones() {
        for (ballistic, reorder) in [(false, false), (true, false), (false, true)] {
            let mut s = sim(ballistic, reorder);
            // On to a step with grains reinserted (and, ballistic, a grain woken since with a
            // listed partner still ballistic) since the last rebuild.
            let woken = |s: &Simulation| {
                s.ballistic.saved().map_or(!ballistic, |b| {
                    let tail = &b.active_list[b.active_list.len() - b.watch_woken..];
                    s.nlist.pairs.iter().any(|&(i, j)| {
                        let free = |g: u32| !b.active_list.contains(&g);
                        (tail.contains(&i) && free(j)) || (tail.contains(&j) && free(i))
                    })
                })
            };
            for _ in 0..3000 {
                match s.nlist.reference() {
                    Some(l) if l.moved > 0.0 && !l.fresh.is_empty() && woken(&s) => break,
                    _ => s.step().unwrap(),
                }
            }
            let r = restore(wire(&s)).unwrap();
            let (a, b) = (&s.nlist, &r.nlist);
            let what = format!("ballistic {ballistic}, reorder {reorder}");
            let sa = a.reference().unwrap();
            let sb = b.reference().unwrap();
            assert!(
                sa.moved > 0.0 && !sa.fresh.is_empty() && woken(&s),
                "{what}: off a rebuild"
            );
            assert_eq!(a.pairs, b.pairs, "{what}");
            assert_eq!(a.bounds, b.bounds, "{what}");
            for (p, q) in a.slabs.iter().zip(&b.slabs) {
                assert_eq!((&p.own, &p.cross), (&q.own, &q.cross), "{what}");
            }
            assert_eq!(a.fresh, b.fresh, "{what}");
            assert_eq!(
                (&a.near_obstacle, &a.band, &a.edge),
                (&b.near_obstacle, &b.band, &b.edge),
                "{what}"
            );
            assert_eq!((a.rebuilds, a.is_valid()), (b.rebuilds, b.is_valid()));
            assert!(
                (sa.x, sa.y, sa.moved.to_bits(), sa.fresh)
                    == (sb.x, sb.y, sb.moved.to_bits(), sb.fresh),
                "{what}: the reference"
            );
            assert!(s.ballistic.same_as(&r.ballistic), "{what}");
            assert_eq!(s.ballistic.saved().is_some(), ballistic, "{what}");
        }
    }

    /// A state that does not hold together is refused as inconsistent, naming the part.
    #[test]
    fn inconsistent_states_are_refused_naming_the_part() {
        let s = sim(true, false);
        let good = wire(&s);
        assert!(!good.history.is_empty() && good.ballistic.engaged.is_some());
        assert_eq!(wire(&restore(good.clone()).unwrap()), good);

        let mut c = good.clone();
        c.grains.ids[3] = c.grains.ids[4];
        assert!(refused(c).contains("permutation"));
        let mut c = good.clone();
        c.grains.vx.pop();
        assert!(refused(c).contains("lengths"));
        let mut c = good.clone();
        c.generator.increment += 1;
        assert!(refused(c).contains("increment"));
        let mut c = good.clone();
        c.history[0].grain = 1000;
        assert!(refused(c).contains("history"));
        let mut c = good.clone();
        c.neighbours.reference.as_mut().unwrap().fresh = vec![1, 1];
        assert!(refused(c).contains("fresh"));
        let mut c = good.clone();
        c.neighbours.reference.as_mut().unwrap().moved = 1e3;
        assert!(refused(c).contains("displacement"));
        let mut c = good.clone();
        c.neighbours.reference = None;
        assert!(refused(c).contains("ballistic"));
        let mut c = good.clone();
        c.ballistic.engaged.as_mut().unwrap().active.push(100_000);
        assert!(refused(c).contains("active"));
        let mut c = good.clone();
        let e = c.ballistic.engaged.as_mut().unwrap();
        // A ballistic grain moved off its closed-form course.
        let k = (0..200u32).find(|k| !e.active.contains(k)).unwrap();
        c.grains.x[k as usize] += 1e-9;
        assert!(refused(c).contains("reference"), "slot {k}");
        let mut c = good.clone();
        c.measurements.fields.count.pop();
        assert!(refused(c).contains("field"));
        let mut c = good.clone();
        c.measurements.diagnostics = "{\"inside_contacts\": -1}".into();
        assert!(refused(c).contains("diagnostics"));
        let mut c = good;
        c.config = c.config.replace("\"system\":{", "\"system\":{\"nn\":3,");
        assert!(refused(c).contains("configuration"));
    }

    /// Grains sorted into slabs must be in the cell order of their last rebuild (the sorting
    /// leaves them so): two slots swapped are refused.
    #[test]
    fn slab_grains_out_of_cell_order_are_refused() {
        let s = sim(false, true);
        let good = wire(&s);
        assert_eq!(wire(&restore(good.clone()).unwrap()), good);
        let mut c = good;
        let r = c.neighbours.reference.as_mut().unwrap();
        let (i, j) = (0, 199);
        r.x.swap(i, j);
        r.y.swap(i, j);
        assert!(refused(c).contains("cell order"));
    }

    /// A diagnostics text without a counter (one added after it was written) reads it as 0.
    #[test]
    fn a_missing_diagnostic_reads_as_zero() {
        let s = sim(false, false);
        let mut c = wire(&s);
        let mut v: serde_json::Value = serde_json::from_str(&c.measurements.diagnostics).unwrap();
        v.as_object_mut().unwrap().remove("missed_contacts");
        c.measurements.diagnostics = v.to_string();
        let r = restore(c).unwrap();
        assert_eq!(r.meas.diagnostics.missed_contacts, 0);
    }
}
