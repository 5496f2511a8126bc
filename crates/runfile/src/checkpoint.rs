//! A run's checkpoint, `checkpoint.bin` of a run directory (docs/outputs.md, "Checkpoints"):
//! the engine's checkpoint, how far the frames had got, the wall time spent so far and the
//! run's output switches (which the engine does not know), the latter as JSON text of
//! `[output]`, so that a switch added later reads as its default. The postcard payload sits in
//! an envelope — magic `GLRUNCK\n`, envelope version, payload length and CRC-32C
//! (Castagnoli) of the payload, all little-endian — so that any damage to the file (the
//! frames' position and the output switches included, which the engine's own checksum does
//! not cover) is found before anything is decoded. Written and read by the `granlift` binary
//! (`granlift run --resume`) and by the Python package (`Simulation.save` / `restore`);
//! nothing here touches files.

use serde::{Deserialize, Serialize};

/// The first bytes of a run's `checkpoint.bin`.
pub const RUN_MAGIC: [u8; 8] = *b"GLRUNCK\n";
/// The layout of the envelope; a later version must still read this one.
pub const RUN_VERSION: u32 = 1;
/// Magic, version, payload length, CRC-32C of the payload.
const RUN_HEADER: usize = 8 + 4 + 8 + 4;

/// What `checkpoint.bin` holds inside its envelope.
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

/// Why the bytes of a `checkpoint.bin` cannot be trusted or written; each message says what
/// was found (the caller names the file).
#[derive(Debug, thiserror::Error)]
pub enum RunCheckpointError {
    /// Not a run checkpoint (or one written before run checkpoints carried a checksum).
    #[error("not a granlift run checkpoint: wrong magic (one written before checkpoints carried a checksum is not read)")]
    Magic,
    /// An envelope of another version.
    #[error("envelope version {found}, this granlift reads {RUN_VERSION}")]
    Version {
        /// The version in the file.
        found: u32,
    },
    /// The payload is not as long as the header says.
    #[error("length {recorded} recorded, {present} bytes present: truncated or extended")]
    Length {
        /// The length in the header.
        recorded: u64,
        /// The bytes after the header.
        present: u64,
    },
    /// The payload's checksum differs from the recorded one.
    #[error("checksum mismatch: CRC-32C {computed:08x}, {recorded:08x} recorded")]
    Checksum {
        /// The checksum of the bytes read.
        computed: u32,
        /// The checksum in the header.
        recorded: u32,
    },
    /// The payload passed its checksum but does not decode (a bug, or a file written by a
    /// version with another payload under the same envelope version).
    #[error("the payload does not decode: {0}")]
    Decode(postcard::Error),
    /// The checkpoint could not be encoded.
    #[error("cannot encode the checkpoint: {0}")]
    Encode(postcard::Error),
}

impl RunCheckpoint {
    /// The bytes of `checkpoint.bin`: the payload in its envelope.
    pub fn encode(&self) -> Result<Vec<u8>, RunCheckpointError> {
        let payload = postcard::to_allocvec(self).map_err(RunCheckpointError::Encode)?;
        let mut out = Vec::with_capacity(RUN_HEADER + payload.len());
        out.extend_from_slice(&RUN_MAGIC);
        out.extend_from_slice(&RUN_VERSION.to_le_bytes());
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        out.extend_from_slice(&crc32c::crc32c(&payload).to_le_bytes());
        out.extend_from_slice(&payload);
        Ok(out)
    }

    /// Reads the bytes of `checkpoint.bin`, checking the envelope (magic, version, length,
    /// checksum) before anything is decoded.
    pub fn decode(bytes: &[u8]) -> Result<Self, RunCheckpointError> {
        if bytes.len() < RUN_HEADER || bytes[..8] != RUN_MAGIC {
            return Err(RunCheckpointError::Magic);
        }
        let word = |at: usize| {
            u32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]])
        };
        let found = word(8);
        if found != RUN_VERSION {
            return Err(RunCheckpointError::Version { found });
        }
        let mut len = [0u8; 8];
        len.copy_from_slice(&bytes[12..20]);
        let recorded = u64::from_le_bytes(len);
        let payload = &bytes[RUN_HEADER..];
        if recorded != payload.len() as u64 {
            return Err(RunCheckpointError::Length {
                recorded,
                present: payload.len() as u64,
            });
        }
        let (recorded, computed) = (word(20), crc32c::crc32c(payload));
        if recorded != computed {
            return Err(RunCheckpointError::Checksum { computed, recorded });
        }
        postcard::from_bytes(payload).map_err(RunCheckpointError::Decode)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> RunCheckpoint {
        RunCheckpoint {
            engine: vec![1, 2, 3],
            frames: Some((vec![(0.5, "frames/1.vtp".into())], 42)),
            wall_seconds: 1.25,
            output: "{}".into(),
        }
    }

    /// The bytes round-trip through the envelope.
    #[test]
    fn round_trip() {
        let ck = sample();
        assert_eq!(RunCheckpoint::decode(&ck.encode().unwrap()).unwrap(), ck);
    }

    /// Every single flipped bit, in the header or the payload, and every truncation are
    /// refused with the error of what they damaged.
    #[test]
    fn every_damage_is_refused() {
        let bytes = sample().encode().unwrap();
        for at in 0..bytes.len() {
            for bit in 0..8 {
                let mut b = bytes.clone();
                b[at] ^= 1 << bit;
                let e = RunCheckpoint::decode(&b).unwrap_err();
                let want = match at {
                    0..=7 => matches!(e, RunCheckpointError::Magic),
                    8..=11 => matches!(e, RunCheckpointError::Version { .. }),
                    12..=19 => matches!(e, RunCheckpointError::Length { .. }),
                    _ => matches!(e, RunCheckpointError::Checksum { .. }),
                };
                assert!(want, "byte {at} bit {bit}: {e}");
            }
        }
        for len in 0..bytes.len() {
            assert!(
                RunCheckpoint::decode(&bytes[..len]).is_err(),
                "truncated to {len}"
            );
        }
    }
}
