//! What the binary's integration tests share: the binary under test, a scratch directory per
//! test, an `Output` as text for assertion messages, and the step of a run's checkpoint.
//! Each test file is a crate of its own that includes this module (`mod common;`) and uses
//! what it needs of it.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `granlift` binary of this build.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_granlift"))
}

/// A fresh, empty scratch directory `granlift-KIND-PID-NAME` in the temporary directory:
/// `KIND` names the test file, `NAME` the test, the process id keeps concurrent runs apart.
pub fn scratch(kind: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("granlift-{kind}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A command's exit status and both its streams, for an assertion's message.
pub fn text(o: &Output) -> String {
    format!(
        "exit {:?}\nstdout: {}\nstderr: {}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// `o`, after asserting that the command succeeded (its streams in the message otherwise).
pub fn ok(o: Output) -> Output {
    assert!(o.status.success(), "{}", text(&o));
    o
}

/// The step of the checkpoint in `dir`, if it has one that reads: the engine's part of
/// `checkpoint.bin` (the first field of the payload after the 24-byte envelope header,
/// docs/outputs.md), restored.
pub fn checkpoint_step(dir: &Path) -> Option<u64> {
    let bytes = std::fs::read(dir.join("checkpoint.bin")).ok()?;
    let (engine, _) = postcard::take_from_bytes::<Vec<u8>>(bytes.get(24..)?).ok()?;
    granlift_engine::Simulation::from_checkpoint(&engine)
        .ok()
        .map(|s| s.steps())
}

/// Every file below `dir` as (path relative to `dir`, contents), sorted by path; with
/// `with_dirs`, every directory too, as (path + "/", nothing), so that an empty one counts.
pub fn tree(dir: &Path, with_dirs: bool) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            let rel = p.strip_prefix(dir).unwrap().to_string_lossy().into_owned();
            if p.is_dir() {
                stack.push(p);
                if with_dirs {
                    out.push((rel + "/", Vec::new()));
                }
            } else {
                out.push((rel, std::fs::read(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}
