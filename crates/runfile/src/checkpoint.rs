//! A run's checkpoint, `checkpoint.bin` of a run directory (docs/outputs.md, "Checkpoints"):
//! the engine's checkpoint (first, so that a checkpoint of another format says so by the
//! engine's error), how far the frames had got, the wall time spent so far and the run's
//! output switches (which the engine does not know), the latter as JSON text of `[output]`,
//! so that a switch added later reads as its default. Encoded with postcard. Written and read
//! by the `granlift` binary (`granlift run --resume`) and by the Python package
//! (`Simulation.save` / `restore`); nothing here touches files.

use serde::{Deserialize, Serialize};

/// What `checkpoint.bin` holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunCheckpoint {
    /// The engine's checkpoint (`Simulation::checkpoint`).
    pub engine: Vec<u8>,
    /// The frames written so far (`(time, file name)` of each and the length of
    /// `frames.xyz`), if the run writes frames.
    pub frames: Option<(Vec<(f64, String)>, u64)>,
    /// Wall time spent on the run so far, in seconds.
    pub wall_seconds: f64,
    /// The output switches, as the JSON text of `[output]`.
    pub output: String,
}

impl RunCheckpoint {
    /// The bytes of `checkpoint.bin`.
    pub fn encode(&self) -> Result<Vec<u8>, postcard::Error> {
        postcard::to_allocvec(self)
    }

    /// Reads the bytes of `checkpoint.bin`.
    pub fn decode(bytes: &[u8]) -> Result<Self, postcard::Error> {
        postcard::from_bytes(bytes)
    }

    /// The engine's part of the bytes of `checkpoint.bin`, read before the rest so that a
    /// damaged or foreign file is refused with the engine's error naming what failed.
    pub fn engine_part(bytes: &[u8]) -> Result<Vec<u8>, postcard::Error> {
        postcard::take_from_bytes::<Vec<u8>>(bytes).map(|(engine, _)| engine)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bytes round-trip, and the engine's part is the first field.
    #[test]
    fn round_trip() {
        let ck = RunCheckpoint {
            engine: vec![1, 2, 3],
            frames: Some((vec![(0.5, "frames/1.vtp".into())], 42)),
            wall_seconds: 1.25,
            output: "{}".into(),
        };
        let bytes = ck.encode().unwrap();
        assert_eq!(RunCheckpoint::decode(&bytes).unwrap(), ck);
        assert_eq!(RunCheckpoint::engine_part(&bytes).unwrap(), vec![1, 2, 3]);
    }
}
