//! Checkpoints: the whole state of a simulation as bytes and back, so that a run killed at any
//! moment continues from its last checkpoint to bit-identical results (docs/outputs.md,
//! "Checkpoints").
//!
//! The state is everything a step reads: the grains (storage order) and their identities, the
//! generator, the step counter, the neighbour list with its pair order, fresh grains and bands
//! (its order fixes the order of the force sums), the ballistic scheme's references and its
//! active and checked sets, the measurement accumulators and the configuration. Scratch
//! buffers and the thread pool are not state: they are rebuilt on restore. Format: the 8 bytes `GRANLIFT`, a little-endian `u32` version ([`VERSION`]), and
//! the state in postcard (serde's compact binary format; f64 stored bit for bit). A restored
//! checkpoint is validated — its configuration as a new run's, its arrays against each other
//! — before it is used.

use crate::{EngineError, Simulation};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

impl Serialize for Simulation {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        Simulation::serialize(self, s)
    }
}

/// Deserialising a simulation (from any serde format) validates it and rebuilds what is not
/// stored, as [`Simulation::from_checkpoint`] does: a deserialised simulation never runs
/// without its thread pool or with a state its configuration does not describe.
impl<'de> Deserialize<'de> for Simulation {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Simulation::deserialize(d)?
            .validated()
            .map_err(serde::de::Error::custom)
    }
}

/// The format version written; a checkpoint of another version is refused.
pub const VERSION: u32 = 5;
const MAGIC: &[u8; 8] = b"GRANLIFT";

fn bad(reason: impl Into<String>) -> EngineError {
    EngineError::Checkpoint(reason.into())
}

impl Simulation {
    /// The whole state as a versioned checkpoint.
    ///
    /// ```
    /// use granlift_engine::{Config, Simulation};
    /// let mut cfg = Config::default();
    /// (cfg.system.n, cfg.system.lx, cfg.system.ly, cfg.obstacle.a) = (100, 30.0, 30.0, 3.0);
    /// let mut a = Simulation::new(cfg).unwrap();
    /// a.advance(50, &mut |_| {}).unwrap();
    /// let mut b = Simulation::from_checkpoint(&a.checkpoint().unwrap()).unwrap();
    /// a.advance(50, &mut |_| {}).unwrap();
    /// b.advance(50, &mut |_| {}).unwrap();
    /// assert_eq!(a.particles(), b.particles());
    /// ```
    pub fn checkpoint(&self) -> Result<Vec<u8>, EngineError> {
        let mut out = Vec::with_capacity(64 + 100 * self.state.p.len());
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&VERSION.to_le_bytes());
        let body = postcard::to_allocvec(self).map_err(|e| bad(format!("cannot encode: {e}")))?;
        out.extend_from_slice(&body);
        Ok(out)
    }

    /// A simulation from a checkpoint of [`Simulation::checkpoint`], validated, with its
    /// scratch buffers and thread pool rebuilt; it steps on exactly as the one saved would.
    pub fn from_checkpoint(bytes: &[u8]) -> Result<Self, EngineError> {
        if bytes.len() < 12 || &bytes[..8] != MAGIC {
            return Err(bad("not a granlift checkpoint"));
        }
        let version = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]);
        if version != VERSION {
            return Err(bad(format!(
                "checkpoint format version {version}; this granlift reads version {VERSION}"
            )));
        }
        // The unvalidated fields (the derive's inherent `deserialize`), then the checks, so that
        // a failed check keeps its own error rather than a decoder's message.
        let mut de = postcard::Deserializer::from_bytes(&bytes[12..]);
        let sim = Simulation::deserialize(&mut de)
            .map_err(|e| bad(format!("damaged or truncated: {e}")))?;
        sim.validated()
    }

    /// `self` as freshly deserialised, checked for consistency, with its thread pool and
    /// scratch buffers rebuilt.
    fn validated(self) -> Result<Self, EngineError> {
        let mut sim = self;
        sim.config.validate()?;
        // What a new simulation of this configuration would build must be what was saved.
        let fresh = Simulation::build(sim.config.clone())?;
        if fresh.scene != sim.scene {
            return Err(bad(
                "its contact law or obstacle does not follow from its configuration",
            ));
        }
        let n = sim.config.system.n as usize;
        sim.state.check(n).map_err(bad)?;
        sim.nlist.check(n).map_err(bad)?;
        sim.ballistic.check(n, sim.nlist.pairs.len()).map_err(bad)?;
        // Rebuilt, not stored.
        sim.scratch = fresh.scratch;
        Ok(sim)
    }
}
