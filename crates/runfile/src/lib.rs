//! The run file: what a user writes to describe one run, and what `summary.json` records as
//! its `config` (docs/config.md). It is the engine's configuration — `[system]`, `[obstacle]`,
//! `[contact]`, `[flow]`, `[run]`, granlift-engine's [`Config`] — and which files the run
//! writes, `[output]` ([`OutputConfig`]); read from TOML or JSON, with the `section.key=value`
//! overrides of the command line's `--set` ([`apply_override`]).
//!
//! The engine knows nothing of files, formats or command lines: this crate is the layer
//! between it and the programs that write runs to disk (granlift-sweep's task lists and the
//! `granlift` binary). Its keys, beside the engine's:
//!
//! | key | meaning | default |
//! |---|---|---|
//! | `output.forces`, `output.fields`, `output.profiles` | write those files | true |
//! | `output.fields_vti` | also write the fields as VTK image data (`fields.vti`) | true |
//! | `output.snapshot` | write the final configuration (`snapshot.csv`, `snapshot.vtp`, `snapshot.xyz`) | false |
//! | `output.frames_every` | write the grains every this many steps (thermalisation included) as VTK frames (`frames/STEP.vtp`, `frames.pvd`) and extended XYZ (`frames.xyz`); 0: none | 0 |
//!
//! A run file's document tree is the engine's with an `output` table beside the engine's
//! sections; [`RunFile`] serialises to that tree and back exactly (floats bit for bit, with
//! serde_json's `float_roundtrip`). [`RunCheckpoint`] is a run directory's `checkpoint.bin`
//! as bytes.

pub mod checkpoint;

pub use checkpoint::{RunCheckpoint, RunCheckpointError};

use granlift_engine::{Config, EngineError};
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// Errors of reading a run file; each names the key or assignment that is wrong.
#[derive(Debug, thiserror::Error)]
pub enum RunFileError {
    /// The document could not be read (syntax, unknown field, wrong type, a non-finite
    /// number in TOML).
    #[error("invalid config: {0}")]
    Parse(String),
    /// A command-line override is malformed.
    #[error("invalid override `{assignment}`: {reason}")]
    Override {
        /// The assignment as given.
        assignment: String,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// The engine's part is rejected by the engine.
    #[error(transparent)]
    Engine(#[from] EngineError),
}

/// `[output]`: which files a run writes (docs/outputs.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputConfig {
    /// Write `forces.csv`.
    pub forces: bool,
    /// Write `fields.csv`.
    pub fields: bool,
    /// Write `profiles.csv`.
    pub profiles: bool,
    /// Also write the fields as VTK image data, `fields.vti`.
    pub fields_vti: bool,
    /// Write the final configuration (`snapshot.csv`, `.vtp`, `.xyz`).
    pub snapshot: bool,
    /// Write a frame of the grains every this many steps (0: none).
    pub frames_every: u64,
}

impl Default for OutputConfig {
    fn default() -> Self {
        Self {
            forces: true,
            fields: true,
            profiles: true,
            fields_vti: true,
            snapshot: false,
            frames_every: 0,
        }
    }
}

/// One run as a user describes it: the engine's configuration and the output switches.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunFile {
    /// What the engine simulates.
    pub engine: Config,
    /// Which files the run writes.
    pub output: OutputConfig,
}

/// The name of the run file's own section in the document tree.
const OUTPUT: &str = "output";

impl RunFile {
    /// A run file of `engine` with the default output switches.
    pub fn new(engine: Config) -> Self {
        Self {
            engine,
            output: OutputConfig::default(),
        }
    }

    /// Reads a document tree: the engine's sections and `output`, unknown keys rejected by
    /// name.
    ///
    /// ```
    /// use granlift_runfile::RunFile;
    /// let doc = serde_json::json!({"system": {"n": 100}, "output": {"snapshot": true}});
    /// let r = RunFile::from_value(doc.clone()).unwrap();
    /// assert_eq!((r.engine.system.n, r.output.snapshot), (100, true));
    /// assert_eq!(RunFile::from_value(r.to_value()).unwrap(), r);
    /// let e = RunFile::from_value(serde_json::json!({"output": {"snapshots": true}})).unwrap_err();
    /// assert!(e.to_string().contains("output.snapshots"), "{e}");
    /// ```
    pub fn from_value(mut doc: Value) -> Result<Self, RunFileError> {
        let output = match doc.as_object_mut().and_then(|m| m.remove(OUTPUT)) {
            None => OutputConfig::default(),
            Some(v) => serde_path_to_error::deserialize(v).map_err(|e| {
                let path = e.path().to_string();
                let key = if path.is_empty() || path == "." {
                    OUTPUT.to_string()
                } else {
                    format!("{OUTPUT}.{path}")
                };
                RunFileError::Parse(format!("`{key}`: {}", e.inner()))
            })?,
        };
        // An unknown field of the output table names itself in serde's message; name its
        // section too.
        let engine = Config::from_value(doc)?;
        Ok(Self { engine, output })
    }

    /// Reads a JSON document.
    pub fn from_json_str(s: &str) -> Result<Self, RunFileError> {
        let doc: Value = serde_json::from_str(s).map_err(|e| RunFileError::Parse(e.to_string()))?;
        Self::from_value(doc)
    }

    /// Reads a TOML document. TOML has `nan` and `inf`, JSON does not: a non-finite number is
    /// an error naming its key, never a value that reaches a run.
    pub fn from_toml_str(s: &str) -> Result<Self, RunFileError> {
        Self::from_value(toml_document(s)?)
    }

    /// The document tree: the engine's sections and `output`.
    pub fn to_value(&self) -> Value {
        let mut doc = serde_json::to_value(&self.engine).unwrap_or_default();
        if let Some(m) = doc.as_object_mut() {
            m.insert(
                OUTPUT.into(),
                serde_json::to_value(&self.output).unwrap_or_default(),
            );
        }
        doc
    }

    /// Validates the engine's part ([`Config::validate`]); the output switches are valid by
    /// type.
    pub fn validate(&self) -> Result<(), EngineError> {
        self.engine.validate()
    }

    /// The run file with the engine's defaults that depend on other keys filled in
    /// ([`Config::resolved`]), as `summary.json` records it.
    pub fn resolved(&self) -> Self {
        Self {
            engine: self.engine.resolved(),
            output: self.output.clone(),
        }
    }
}

impl Serialize for RunFile {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.to_value().serialize(s)
    }
}

impl<'de> Deserialize<'de> for RunFile {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        RunFile::from_value(Value::deserialize(d)?).map_err(serde::de::Error::custom)
    }
}

/// A TOML document as a document tree, refusing non-finite numbers (with their keys).
pub fn toml_document(s: &str) -> Result<Value, RunFileError> {
    let t: toml::Value = toml::from_str(s).map_err(|e| RunFileError::Parse(e.to_string()))?;
    toml_tree(t)
}

/// A parsed TOML document as a document tree, refusing non-finite numbers (with their keys).
pub fn toml_tree(t: toml::Value) -> Result<Value, RunFileError> {
    let mut bad = Vec::new();
    non_finite(&t, "", &mut bad);
    if !bad.is_empty() {
        return Err(RunFileError::Parse(format!(
            "{}: must be a finite number",
            bad.join(", ")
        )));
    }
    serde_json::to_value(t).map_err(|e| RunFileError::Parse(e.to_string()))
}

/// The dotted keys of the non-finite numbers of a TOML document.
fn non_finite(v: &toml::Value, path: &str, out: &mut Vec<String>) {
    match v {
        toml::Value::Float(f) if !f.is_finite() => out.push(format!("`{path}` = {f}")),
        toml::Value::Table(t) => {
            for (k, v) in t {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                non_finite(v, &p, out);
            }
        }
        toml::Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                non_finite(v, &format!("{path}[{i}]"), out);
            }
        }
        _ => {}
    }
}

/// Applies a `section.key=value` override to a document tree. The value is read as JSON
/// (numbers, `true`/`false`, quoted strings, arrays) and otherwise taken as a bare string.
///
/// ```
/// use granlift_runfile::{apply_override, RunFile};
/// let mut doc = serde_json::json!({});
/// apply_override(&mut doc, "obstacle.phi=-0.5").unwrap();
/// apply_override(&mut doc, "flow.boundary_y=walls").unwrap();
/// let r = RunFile::from_value(doc).unwrap();
/// assert_eq!(r.engine.obstacle.phi, -0.5);
/// assert!(apply_override(&mut serde_json::json!({}), "phi=1").is_err());
/// ```
pub fn apply_override(doc: &mut Value, assignment: &str) -> Result<(), RunFileError> {
    let bad = |reason: &'static str| RunFileError::Override {
        assignment: assignment.to_string(),
        reason,
    };
    let (path, value) = assignment
        .split_once('=')
        .ok_or(bad("expected section.key=value"))?;
    let (section, key) = path
        .trim()
        .split_once('.')
        .ok_or(bad("expected section.key=value"))?;
    if section.is_empty() || key.is_empty() || key.contains('.') {
        return Err(bad("expected section.key=value"));
    }
    let value = value.trim();
    let parsed = serde_json::from_str(value).unwrap_or_else(|_| Value::String(value.to_string()));
    let root = doc
        .as_object_mut()
        .ok_or(bad("the configuration is not a table"))?;
    let sec = root
        .entry(section.to_string())
        .or_insert_with(|| Value::Object(Default::default()));
    sec.as_object_mut()
        .ok_or(bad("that section is not a table"))?
        .insert(key.to_string(), parsed);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The document tree round-trips exactly, floats that came from arithmetic included.
    #[test]
    fn round_trip_is_exact() {
        let mut r = RunFile::default();
        r.engine.obstacle.phi = -std::f64::consts::PI / 7.0 * 3.0;
        r.engine.contact.kappa = 0.1 + 0.2;
        r.output.frames_every = 17;
        let json = serde_json::to_string(&r).unwrap();
        assert_eq!(RunFile::from_json_str(&json).unwrap(), r);
        assert_eq!(serde_json::from_str::<RunFile>(&json).unwrap(), r);
    }

    /// Errors name their key: an unknown output key, a wrong type, a non-finite TOML number,
    /// an engine key.
    #[test]
    fn errors_name_the_key() {
        let msg = |s: &str| RunFile::from_toml_str(s).unwrap_err().to_string();
        assert!(msg("[output]\nsnapshots = true").contains("snapshots"));
        assert!(msg("[output]\nforces = 3").contains("output.forces"));
        assert!(msg("[obstacle]\nphi = nan").contains("obstacle.phi"));
        assert!(msg("[system]\nnn = 3").contains("nn"));
        assert!(msg("output = 3").contains("output"));
    }
}
