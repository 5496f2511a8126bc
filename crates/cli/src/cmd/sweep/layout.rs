//! The sweep directory (docs/sweeps.md, "The sweep directory") and the state of each task in
//! it.
//!
//! ```text
//! DIR/sweep.json                  the sweep, canonical JSON (what status and merge read)
//! DIR/runs/NAME/                  a finished task: the files of `granlift run`, plus task.json
//! DIR/runs/.NAME.partial/         a task being run: owner.json (host, pid, start) and heartbeat
//! DIR/failed/NAME.json            the error of a task that failed (removed when it succeeds)
//! DIR/slurm/                      scripts and logs of `granlift sweep slurm`
//! ```
//!
//! A task is *done* when `runs/NAME/summary.json` exists: the directory is built under its
//! partial name and renamed when complete, so it exists complete or not at all. A partial
//! directory is *running* while its owner is alive — the heartbeat (rewritten at most every
//! 10 s while the run steps) is younger than [`STALE_AFTER_S`] and, on the owner's own host,
//! its process exists — and *stale* otherwise (stopped, killed, or its machine lost); a later
//! `sweep run` takes a stale task over and resumes it from its checkpoint
//! (`run.checkpoint_every`), or starts it again if it has none.

use crate::files::{publish_dir, write_atomic, write_file_durable};
use anyhow::{bail, Context};
use granlift_sweep::{Sweep, SweepFile, Task};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

/// A partial directory whose heartbeat is older than this is stale (seconds).
pub const STALE_AFTER_S: u64 = 600;
/// Shortest interval between two heartbeats of a running task.
pub const HEARTBEAT_EVERY: Duration = Duration::from_secs(10);

/// Seconds since the Unix epoch.
pub fn now_s() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs())
}

/// This machine's host name.
pub fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .or_else(|_| std::fs::read_to_string("/etc/hostname"))
        .map(|s| s.trim().to_string())
        .ok()
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "unknown".into())
}

/// Who runs a task: `owner.json` of a partial directory.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Owner {
    /// Host name.
    pub host: String,
    /// Process id on that host.
    pub pid: u32,
    /// Start time, Unix seconds.
    pub started: u64,
    /// The shard the process runs (`I/N`), if any.
    pub shard: Option<String>,
}

impl Owner {
    /// This process.
    pub fn me(shard: Option<String>) -> Self {
        Self {
            host: host_name(),
            pid: std::process::id(),
            started: now_s(),
            shard,
        }
    }
}

/// What `task.json` of a finished task says.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TaskRecord {
    /// Task id.
    pub id: usize,
    /// Task name.
    pub name: String,
    /// The grid it was first listed in (null without `[[grid]]`).
    pub grid: Option<String>,
    /// Index of its grid point among all points.
    pub point: usize,
    /// Name of the grid point.
    pub point_name: String,
    /// Ensemble member and its seed.
    pub member: u64,
    /// The run's seed.
    pub seed: u64,
    /// Axis values.
    pub params: serde_json::Map<String, serde_json::Value>,
    /// Where and as part of which shard it ran.
    pub host: String,
    /// `I/N` or null.
    pub shard: Option<String>,
    /// Finish time, Unix seconds.
    pub finished: u64,
}

/// What `failed/NAME.json` says.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Failure {
    /// Task id.
    pub id: usize,
    /// Task name.
    pub name: String,
    /// The error, with its causes.
    pub error: String,
    /// Where it ran.
    pub host: String,
    /// `I/N` or null.
    pub shard: Option<String>,
    /// Unix seconds.
    pub time: u64,
}

/// The state of one task in a sweep directory.
#[derive(Debug, Clone)]
pub enum State {
    /// Finished, with the configuration the task asks for.
    Done,
    /// Finished, but with another configuration (the message says where it differs).
    Conflict(String),
    /// Being run by a live owner; seconds since its heartbeat.
    Running(Owner, u64),
    /// A partial directory whose owner is gone; seconds since its heartbeat.
    Stale(Option<Owner>, u64),
    /// Failed, not run since.
    Failed(Failure),
    /// Never run (or its partial directory was removed).
    Missing,
    /// Finished, but its `summary.json` cannot be read as JSON (the message says why and
    /// what to do): neither rerun nor merged until the user removes or restores it.
    Damaged(String),
}

/// The paths of a sweep directory.
#[derive(Debug, Clone)]
pub struct Layout {
    /// `DIR`.
    pub root: PathBuf,
}

/// The first place where two JSON documents differ, as a dotted path.
pub fn first_difference(
    a: &serde_json::Value,
    b: &serde_json::Value,
    path: &str,
) -> Option<String> {
    first_difference_in(a, b, path, ("here", "in the sweep"))
}

/// The first place where two JSON documents differ, as a dotted path, each value followed by
/// its label (`labels.0` for `a`'s, `labels.1` for `b`'s).
pub fn first_difference_in(
    a: &serde_json::Value,
    b: &serde_json::Value,
    path: &str,
    labels: (&str, &str),
) -> Option<String> {
    use serde_json::Value::Object;
    match (a, b) {
        (Object(x), Object(y)) => {
            for k in x.keys().chain(y.keys()) {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                match (x.get(k), y.get(k)) {
                    (Some(u), Some(v)) => {
                        if let Some(d) = first_difference_in(u, v, &p, labels) {
                            return Some(d);
                        }
                    }
                    _ => return Some(p),
                }
            }
            None
        }
        _ => (a != b).then(|| format!("{path} ({a} {}, {b} {})", labels.0, labels.1)),
    }
}

impl Layout {
    /// The layout under `root`.
    pub fn new(root: &Path) -> Self {
        Self {
            root: root.to_path_buf(),
        }
    }
    /// `DIR/sweep.json`.
    pub fn sweep_file(&self) -> PathBuf {
        self.root.join("sweep.json")
    }
    /// `DIR/runs`.
    pub fn runs(&self) -> PathBuf {
        self.root.join("runs")
    }
    /// A finished task's directory.
    pub fn run_dir(&self, name: &str) -> PathBuf {
        self.runs().join(name)
    }
    /// A running task's directory.
    pub fn partial(&self, name: &str) -> PathBuf {
        self.runs().join(format!(".{name}.partial"))
    }
    /// A failed task's record.
    pub fn failure(&self, name: &str) -> PathBuf {
        self.root.join("failed").join(format!("{name}.json"))
    }

    /// Creates the directory for `sweep` and records it in `sweep.json`. A directory that
    /// already holds another sweep is refused unless `update` (then the new sweep replaces
    /// the record; tasks already run stay valid where their configurations match).
    pub fn prepare(&self, sweep: &Sweep, update: bool) -> anyhow::Result<()> {
        if self.check_record(sweep, update)? {
            self.record(sweep)?;
        }
        Ok(())
    }

    /// Creates the directory for `sweep` and checks that it may record it: whether
    /// `sweep.json` must be (re)written, an error when it holds another sweep and not
    /// `update`. Nothing of an existing record is changed.
    pub fn check_record(&self, sweep: &Sweep, update: bool) -> anyhow::Result<bool> {
        if self.root.exists() && !self.root.is_dir() {
            bail!("{} exists and is not a directory", self.root.display());
        }
        std::fs::create_dir_all(self.runs())
            .with_context(|| format!("cannot create {}", self.runs().display()))?;
        let path = self.sweep_file();
        if path.exists() {
            let held = self.read_sweep_file()?;
            if held == *sweep.file() {
                return Ok(false);
            }
            if !update {
                bail!(
                    "{} holds a different sweep: give another --out, or --update to record this one there (tasks already run are kept where their configurations match)",
                    path.display()
                );
            }
        }
        Ok(true)
    }

    /// Records `sweep` in `sweep.json` (atomically).
    pub fn record(&self, sweep: &Sweep) -> anyhow::Result<()> {
        write_atomic(&self.sweep_file(), sweep.file().to_json().as_bytes())
    }

    /// The sweep file recorded in the directory.
    pub fn read_sweep_file(&self) -> anyhow::Result<SweepFile> {
        let path = self.sweep_file();
        let text = std::fs::read_to_string(&path).with_context(|| {
            format!(
                "cannot read {} (is {} a sweep directory?)",
                path.display(),
                self.root.display()
            )
        })?;
        SweepFile::from_json_str(&text).with_context(|| format!("in {}", path.display()))
    }

    /// The sweep recorded in the directory, validated.
    pub fn read_sweep(&self) -> anyhow::Result<Sweep> {
        Sweep::new(self.read_sweep_file()?)
            .with_context(|| format!("in {}", self.sweep_file().display()))
    }

    /// The summary of a finished task, as a JSON document, if there is one.
    pub fn summary_json(&self, name: &str) -> anyhow::Result<Option<serde_json::Value>> {
        let path = self.run_dir(name).join("summary.json");
        if !path.exists() {
            return Ok(None);
        }
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let v = serde_json::from_str(&text).with_context(|| {
            format!(
                "{} is not JSON (damaged?): remove the directory {} and the next `granlift sweep run` runs the task again",
                path.display(),
                self.run_dir(name).display()
            )
        })?;
        Ok(Some(v))
    }

    /// Whether a finished run's summary holds the configuration of `task`; the difference if
    /// not.
    pub fn config_difference(task: &Task, summary: &serde_json::Value) -> Option<String> {
        // A summary holds the resolved configuration (γ_n filled in).
        let want = serde_json::to_value(task.config.resolved()).unwrap_or_default();
        let got = summary.get("config").cloned().unwrap_or_default();
        first_difference(&got, &want, "config")
    }

    /// The state of `task`.
    pub fn state(&self, task: &Task) -> anyhow::Result<State> {
        let summary = match self.summary_json(&task.name) {
            Ok(s) => s,
            Err(e) => return Ok(State::Damaged(format!("{e:#}"))),
        };
        if let Some(s) = summary {
            if !s.get("config").is_some_and(|c| c.is_object()) {
                return Ok(State::Damaged(format!(
                    "{} has no `config`: not a granlift summary (damaged?): remove the directory {} and the next `granlift sweep run` runs the task again",
                    self.run_dir(&task.name).join("summary.json").display(),
                    self.run_dir(&task.name).display()
                )));
            }
            return Ok(match Self::config_difference(task, &s) {
                None => State::Done,
                Some(d) => State::Conflict(d),
            });
        }
        let partial = self.partial(&task.name);
        if partial.exists() {
            let owner = owner_of(&partial);
            let beat = heartbeat_of(&partial);
            let age = now_s().saturating_sub(beat);
            let alive = owner
                .as_ref()
                .is_some_and(|o| o.host != host_name() || crate::files::granlift_alive(o.pid));
            return Ok(match owner {
                Some(o) if alive && age < STALE_AFTER_S => State::Running(o, age),
                o => State::Stale(o, age),
            });
        }
        let fail = self.failure(&task.name);
        if fail.exists() {
            if let Some(f) = std::fs::read_to_string(&fail)
                .ok()
                .and_then(|t| serde_json::from_str(&t).ok())
            {
                return Ok(State::Failed(f));
            }
        }
        Ok(State::Missing)
    }

    /// Takes `task` for this process: `None` when a live owner holds it already. The claim is
    /// built aside (`.NAME.claim-PID-NANOS/` with `owner.json` and `heartbeat`) and renamed
    /// to `.NAME.partial/` in one step, which fails when another process's claim is there
    /// (never empty): no process ever sees a claim without its owner. A stale partial
    /// directory is first moved away (only one process can), checked to still be the stale
    /// one (else it is put back), and its checkpoint and frames carried into the new claim
    /// (so that the task resumes where it stopped); the rest is removed.
    pub fn claim(&self, task: &Task, owner: &Owner) -> anyhow::Result<Option<Claim>> {
        let partial = self.partial(&task.name);
        let nanos = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos());
        let mut stale = None;
        if partial.exists() {
            match self.state(task)? {
                State::Stale(seen, _) => {
                    let away = self.runs().join(format!(
                        ".{}.stale-{}-{nanos}",
                        task.name,
                        std::process::id()
                    ));
                    // Another process may have taken it over first: then leave it alone.
                    if std::fs::rename(&partial, &away).is_err() {
                        return Ok(None);
                    }
                    if owner_of(&away) != seen {
                        // A live claim came in between the look and the move: put it back.
                        let _ = std::fs::rename(&away, &partial);
                        return Ok(None);
                    }
                    stale = Some(away);
                }
                _ => return Ok(None),
            }
        }
        let fresh = self.runs().join(format!(
            ".{}.claim-{}-{nanos}",
            task.name,
            std::process::id()
        ));
        std::fs::create_dir(&fresh)
            .with_context(|| format!("cannot create {}", fresh.display()))?;
        let built = (|| -> anyhow::Result<()> {
            write_file_durable(
                &fresh.join("owner.json"),
                (serde_json::to_string_pretty(owner)? + "\n").as_bytes(),
            )?;
            write_file_durable(
                &fresh.join("heartbeat"),
                format!("{}\n", now_s()).as_bytes(),
            )?;
            // What the stale owner got done — its checkpoint and frames — carries over.
            if let Some(away) = &stale {
                for f in [
                    crate::rundir::CHECKPOINT,
                    "frames",
                    "frames.xyz",
                    "frames.pvd",
                    "obstacle.vtp",
                ] {
                    if away.join(f).exists() {
                        std::fs::rename(away.join(f), fresh.join(f)).with_context(|| {
                            format!("cannot take over {}", away.join(f).display())
                        })?;
                    }
                }
            }
            crate::files::sync_dir(&fresh)
        })();
        if let Err(e) = built {
            let _ = std::fs::remove_dir_all(&fresh);
            return Err(e);
        }
        // The rename fails when the place is taken (another claim is never empty).
        if std::fs::rename(&fresh, &partial).is_err() {
            let _ = std::fs::remove_dir_all(&fresh);
            if let Some(away) = stale {
                let _ = std::fs::remove_dir_all(away);
            }
            return Ok(None);
        }
        crate::files::sync_dir(&self.runs())?;
        if let Some(away) = stale {
            std::fs::remove_dir_all(&away)
                .with_context(|| format!("cannot remove {}", away.display()))?;
        }
        let claim = Claim {
            dir: partial,
            last_beat: Instant::now(),
        };
        // Another process may have run and published the task since this one looked: its
        // claim was gone, and the task is done.
        if self.run_dir(&task.name).join("summary.json").exists() {
            claim.abandon();
            return Ok(None);
        }
        Ok(Some(claim))
    }

    /// The failure recorded for task `name`, if one reads (whatever the task's state: a task
    /// whose checkpoint was refused keeps its partial directory beside its failure).
    pub fn failure_of(&self, name: &str) -> Option<Failure> {
        std::fs::read_to_string(self.failure(name))
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok())
    }

    /// Records that `task` failed.
    pub fn record_failure(&self, f: &Failure) -> anyhow::Result<()> {
        let path = self.failure(&f.name);
        std::fs::create_dir_all(crate::files::parent_of(&path))
            .with_context(|| format!("cannot create {}", path.display()))?;
        write_atomic(&path, (serde_json::to_string_pretty(f)? + "\n").as_bytes())
    }

    /// Forgets an earlier failure of `name`.
    pub fn clear_failure(&self, name: &str) {
        let _ = std::fs::remove_file(self.failure(name));
    }
}

/// The owner recorded in a partial directory, if it reads.
fn owner_of(partial: &Path) -> Option<Owner> {
    std::fs::read_to_string(partial.join("owner.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
}

/// The heartbeat of a partial directory, Unix seconds (0 if unreadable).
fn heartbeat_of(partial: &Path) -> u64 {
    let path = partial.join("heartbeat");
    std::fs::read_to_string(&path)
        .ok()
        .and_then(|t| t.trim().parse().ok())
        .or_else(|| {
            std::fs::metadata(&path)
                .and_then(|m| m.modified())
                .ok()
                .and_then(|t| t.duration_since(UNIX_EPOCH).ok())
                .map(|d| d.as_secs())
        })
        .unwrap_or(0)
}

/// A task this process runs: its partial directory.
#[derive(Debug)]
pub struct Claim {
    dir: PathBuf,
    last_beat: Instant,
}

impl Claim {
    fn beat(&self) {
        // Best effort: a missed heartbeat only makes the task look older to `status`.
        let _ = std::fs::write(self.dir.join("heartbeat"), format!("{}\n", now_s()));
    }

    /// Rewrites the heartbeat if the last one is older than [`HEARTBEAT_EVERY`].
    pub fn heartbeat(&mut self) {
        if self.last_beat.elapsed() >= HEARTBEAT_EVERY {
            self.beat();
            self.last_beat = Instant::now();
        }
    }

    /// The partial directory, where the run writes its files.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Writes `files` beside the run's own, moves the directory to its final name, and only
    /// then removes the claim's records and the run's checkpoint from it. On failure the
    /// partial directory stays, checkpoint included: once this process is gone, the next
    /// `sweep run` takes the task over and finishes it from there.
    pub fn publish(self, files: &[(String, String)], dir: &Path) -> anyhow::Result<()> {
        for (name, contents) in files {
            write_file_durable(&self.dir.join(name), contents.as_bytes())?;
        }
        publish_dir(&self.dir, dir)?;
        for f in ["owner.json", "heartbeat"] {
            let p = dir.join(f);
            std::fs::remove_file(&p).with_context(|| format!("cannot remove {}", p.display()))?;
        }
        crate::rundir::remove_checkpoint(dir)
    }

    /// Gives the task up (interrupted or failed): its partial directory is removed.
    pub fn abandon(self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}
