//! Checkpoints: the state of a simulation as versioned bytes and back, so that a run stopped
//! at any moment continues to bit-identical results, and a checkpoint written by one version
//! of granlift is read by the later ones (docs/outputs.md, "Checkpoints").
//!
//! # Layout
//!
//! ```text
//! offset  bytes  content
//! 0       8      the magic `GRANLIFT`
//! 8       4      the format version, u32 little-endian (VERSION, now 5)
//! 12      8      the payload's length in bytes, u64 little-endian
//! 20      4      CRC-32C (Castagnoli) of the payload, u32 little-endian
//! 24      len    the payload: postcard of the version's wire types (v5.rs)
//! ```
//!
//! # State only
//!
//! The payload is the state and nothing derived from it, in types of its own ([`v5`]): the
//! configuration as its JSON text (the run file's keys), plain numbers and arrays. So a change
//! inside the engine — another scene type, another neighbour-list layout, a new contact-law or
//! obstacle type — leaves the format as it is. What is not state is rebuilt on restore: the
//! scene, the thread pool and the scratch from the configuration, the neighbour list (and the
//! ballistic scheme's pairs per grain) from its positions at the last rebuild. The restored
//! run steps on bit for bit (tests/engine_checkpoint.rs, every scheme, law, boundary, shape
//! and layout).
//!
//! # Reading
//!
//! A checkpoint is refused with a [`CheckpointError`] naming what failed — the magic, the
//! version, a truncation, the checksum, a payload that does not decode, or a state that does
//! not hold together (lengths, identities, indices, references) — and its configuration is
//! validated as a new run's ([`crate::EngineError::InvalidConfig`]). It is never run wrong.
//!
//! # Versions and migration
//!
//! A version reads its own format and every later-kept older one, migrated ([`decode`]); a
//! checkpoint written by version 5 is committed under tests/checkpoints/ and must keep
//! continuing to its pinned values. Formats 1–4 were serde of the engine's internal structs
//! and cannot be migrated: they are refused naming their version.

mod v5;

use crate::config::Config;
use crate::measure::Measurements;
use crate::neighbors::VerletList;
use crate::scene::Scene;
use crate::state::State;
use crate::stepping::ballistic::Ballistic;
use crate::EngineError;

/// The format version written.
pub const VERSION: u32 = 5;
/// The oldest format version read (migrated to the current one).
pub const OLDEST_VERSION: u32 = 5;
const MAGIC: &[u8; 8] = b"GRANLIFT";
/// Magic, version, payload length, checksum.
const HEADER: usize = 8 + 4 + 8 + 4;

/// Why a checkpoint was not written or not read back.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CheckpointError {
    /// The bytes do not begin with `GRANLIFT`.
    #[error("checkpoint: not a granlift checkpoint (it does not begin with `GRANLIFT`)")]
    BadMagic,
    /// A format version this granlift does not read.
    #[error(
        "checkpoint format version {found}; this granlift reads versions {OLDEST_VERSION} to {VERSION}{}",
        retired(*.found)
    )]
    UnknownVersion {
        /// The version in the header.
        found: u32,
    },
    /// Fewer bytes than the header says.
    #[error("checkpoint truncated: {found} bytes, its header says {expected}")]
    Truncated {
        /// Bytes the header (or, before it is complete, the header itself) needs.
        expected: u64,
        /// Bytes there.
        found: u64,
    },
    /// The payload's checksum is not the one in the header.
    #[error("checkpoint damaged: the payload's CRC-32C is {computed:#010x}, its header says {stored:#010x}")]
    ChecksumMismatch {
        /// The checksum in the header.
        stored: u32,
        /// The checksum of the payload there.
        computed: u32,
    },
    /// The payload does not decode as its version's wire types (or bytes follow it).
    #[error("checkpoint damaged: {0}")]
    Decode(String),
    /// The payload decodes but its parts do not hold together.
    #[error("checkpoint inconsistent: {0}")]
    Inconsistent(String),
    /// The state could not be encoded.
    #[error("checkpoint: cannot encode: {0}")]
    Encode(String),
}

/// The note of an [`CheckpointError::UnknownVersion`] for the retired formats.
fn retired(found: u32) -> &'static str {
    if found < OLDEST_VERSION {
        " (versions before 5 held the engine's internal structures and cannot be migrated: finish that run with the granlift that wrote it)"
    } else {
        ""
    }
}

/// What a checkpoint is written from: the state-only parts of a simulation (module docs),
/// borrowed from their owner.
pub(crate) struct Saved<'a> {
    /// The configuration.
    pub(crate) config: &'a Config,
    /// Grains, identities, generator, step counter, history.
    pub(crate) state: &'a State,
    /// The neighbour list (what it follows from is kept).
    pub(crate) nlist: &'a VerletList,
    /// The ballistic scheme's bookkeeping.
    pub(crate) ballistic: &'a Ballistic,
    /// The accumulators.
    pub(crate) meas: &'a Measurements,
    /// Whether the steps are measured.
    pub(crate) measuring: bool,
    /// Whether the last run stopped before its end.
    pub(crate) stopped_early: bool,
}

/// The parts of a simulation built from a checkpoint's configuration, which
/// [`Read::restore`] fills with its state; the configuration and the scene read-only.
pub(crate) struct Restore<'a> {
    /// The configuration, as [`Read::config`] gave it.
    pub(crate) config: &'a Config,
    /// The scene built from it.
    pub(crate) scene: &'a Scene,
    /// A new state for `system.n` grains, to be filled.
    pub(crate) state: &'a mut State,
    /// A new neighbour list, to be rebuilt from the saved reference.
    pub(crate) nlist: &'a mut VerletList,
    /// New ballistic bookkeeping, to be restored.
    pub(crate) ballistic: &'a mut Ballistic,
    /// New accumulators laid out by the configuration, to be filled.
    pub(crate) meas: &'a mut Measurements,
}

/// The run's phase as saved: whether the steps are measured and whether the last run
/// stopped before its end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Phase {
    /// Whether the steps are measured.
    pub(crate) measuring: bool,
    /// Whether the last run stopped before its end.
    pub(crate) stopped_early: bool,
}

/// A checkpoint read and checked, brought to the current format, not yet restored: the driver
/// builds a simulation from [`Read::config`] and hands its parts to [`Read::restore`].
pub(crate) struct Read(v5::Checkpoint);

/// The state as a versioned checkpoint (module docs: its layout and what it holds).
pub(crate) fn write(saved: &Saved<'_>) -> Result<Vec<u8>, EngineError> {
    let payload = v5::Checkpoint::of(saved)?.encode()?;
    let mut out = Vec::with_capacity(HEADER + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&crc32c::crc32c(&payload).to_le_bytes());
    out.extend_from_slice(&payload);
    Ok(out)
}

/// The checkpoint in `bytes` (of this version or an older one still read,
/// [`OLDEST_VERSION`]), its header and payload checked and decoded.
pub(crate) fn read(bytes: &[u8]) -> Result<Read, EngineError> {
    let (version, payload) = open(bytes)?;
    Ok(Read(decode(version, payload)?))
}

impl Read {
    /// The saved configuration (validated by the driver as a new run's when it builds from
    /// it).
    pub(crate) fn config(&self) -> Result<Config, EngineError> {
        self.0.config()
    }

    /// Fills `into` (built from [`Read::config`]) with the saved state, checked, and rebuilds
    /// the neighbour list and the ballistic scheme's derived parts; the run's phase.
    pub(crate) fn restore(self, into: Restore<'_>) -> Result<Phase, EngineError> {
        self.0.restore(into)
    }
}

/// The version and the checked payload of a checkpoint.
fn open(bytes: &[u8]) -> Result<(u32, &[u8]), CheckpointError> {
    let len = bytes.len() as u64;
    let truncated = |expected: usize| CheckpointError::Truncated {
        expected: expected as u64,
        found: len,
    };
    let m = bytes.len().min(MAGIC.len());
    if bytes[..m] != MAGIC[..m] {
        return Err(CheckpointError::BadMagic);
    }
    if bytes.len() < 12 {
        return Err(truncated(HEADER));
    }
    let word = |at: usize, n: usize| {
        let mut b = [0u8; 8];
        b[..n].copy_from_slice(&bytes[at..at + n]);
        u64::from_le_bytes(b)
    };
    let version = word(8, 4) as u32;
    if !(OLDEST_VERSION..=VERSION).contains(&version) {
        return Err(CheckpointError::UnknownVersion { found: version });
    }
    if bytes.len() < HEADER {
        return Err(truncated(HEADER));
    }
    let size = word(12, 8);
    let stored = word(20, 4) as u32;
    let body = &bytes[HEADER..];
    if (body.len() as u64) < size {
        return Err(CheckpointError::Truncated {
            expected: HEADER as u64 + size,
            found: len,
        });
    }
    if body.len() as u64 > size {
        return Err(CheckpointError::Decode(format!(
            "{} bytes follow the payload of {size}",
            body.len() as u64 - size
        )));
    }
    let computed = crc32c::crc32c(body);
    if computed != stored {
        return Err(CheckpointError::ChecksumMismatch { stored, computed });
    }
    Ok((version, body))
}

/// The payload of format `version`, brought to the current wire types: the migration hook.
///
/// When the format changes — say a v6 that stores something v5 does not — the change is:
///
/// 1. `v5.rs` is frozen as it is (its types keep decoding the v5 files, the committed
///    tests/checkpoints/v5_*.ckpt among them); the new types go in `v6.rs`, [`VERSION`]
///    becomes 6 and [`write`] writes v6;
/// 2. `v6.rs` gets `fn from_v5(old: v5::Checkpoint) -> Result<v6::Checkpoint,
///    CheckpointError>`, which fills what v5 did not hold (a new accumulator empty, a new
///    per-grain array from what v5 had) or refuses what cannot be carried over with
///    [`CheckpointError::Inconsistent`], and only `v6::Checkpoint` has `restore`;
/// 3. here, the arm `5 =>` becomes `v5::Checkpoint::decode(payload).and_then(v6::from_v5)`
///    and a `6 =>` arm decodes v6 (the return type becomes `v6::Checkpoint`);
/// 4. the test of the committed v5 files keeps running unchanged, and v6 files join them.
///
/// A change that the wire types absorb needs no new version: a configuration key added with
/// a default (the configuration is JSON text read with defaults), a diagnostic counter added
/// (JSON text too, read as zero when absent).
fn decode(version: u32, payload: &[u8]) -> Result<v5::Checkpoint, CheckpointError> {
    match version {
        5 => v5::Checkpoint::decode(payload),
        // A v5 → v6 migration goes here (steps above).
        found => Err(CheckpointError::UnknownVersion { found }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bytes() -> Vec<u8> {
        let mut cfg = crate::Config::default();
        (cfg.system.n, cfg.system.lx, cfg.system.ly, cfg.obstacle.a) = (60, 20.0, 20.0, 2.0);
        crate::Simulation::new(cfg).unwrap().checkpoint().unwrap()
    }

    /// Each damage of the header or the payload is refused with its own error.
    #[test]
    fn each_damage_has_its_error() {
        let b = bytes();
        let err = |b: &[u8]| open(b).unwrap_err();
        assert_eq!(err(b"GRANLIFX"), CheckpointError::BadMagic);
        assert_eq!(err(b"NOPE"), CheckpointError::BadMagic);
        assert!(matches!(err(b"GRAN"), CheckpointError::Truncated { .. }));
        assert!(matches!(err(&b[..20]), CheckpointError::Truncated { .. }));
        assert_eq!(
            err(&b[..b.len() - 1]),
            CheckpointError::Truncated {
                expected: b.len() as u64,
                found: b.len() as u64 - 1
            }
        );
        let mut v = b.clone();
        v.push(0);
        assert!(matches!(err(&v), CheckpointError::Decode(_)));
        for version in [0u32, 3, 4, 6, 99] {
            let mut v = b.clone();
            v[8..12].copy_from_slice(&version.to_le_bytes());
            assert_eq!(err(&v), CheckpointError::UnknownVersion { found: version });
        }
        let mut v = b.clone();
        v[HEADER + 7] ^= 0x10;
        assert!(matches!(err(&v), CheckpointError::ChecksumMismatch { .. }));
        assert!(open(&b).is_ok());
    }

    /// A format-4 checkpoint (`GRANLIFT`, version 4, postcard of the old structs) is refused
    /// naming its version and why it cannot be read.
    #[test]
    fn a_version_4_checkpoint_names_its_version() {
        let mut v = b"GRANLIFT".to_vec();
        v.extend_from_slice(&4u32.to_le_bytes());
        v.extend_from_slice(&[7; 40]);
        let e = EngineError::from(open(&v).unwrap_err()).to_string();
        assert!(
            e.contains("format version 4") && e.contains("reads versions 5 to 5"),
            "{e}"
        );
        assert!(e.contains("cannot be migrated"), "{e}");
    }
}
