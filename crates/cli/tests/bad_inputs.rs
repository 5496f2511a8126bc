//! The bad-input corpus (`tests/bad_inputs/cases.toml`): every case exits with its status,
//! says what it must (the message names the input at fault), leaves nothing half-written where
//! it says so, and finishes within 30 s (a case that would simulate first, then fail, does not).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const CASES: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../tests/bad_inputs/cases.toml"
);

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Case {
    name: String,
    args: Vec<String>,
    config: Option<String>,
    config_name: Option<String>,
    exit: i32,
    message: String,
    absent: Option<String>,
}

#[derive(serde::Deserialize)]
struct Corpus {
    case: Vec<Case>,
}

fn fill(s: &str, tmp: &Path, config: &Path, file: &Path) -> String {
    s.replace("{tmp}", &tmp.to_string_lossy())
        .replace("{config}", &config.to_string_lossy())
        .replace("{file}", &file.to_string_lossy())
        .replace("{long}", &"n".repeat(300))
}

#[test]
fn every_bad_input_is_refused_with_its_status_and_message() {
    let corpus: Corpus = toml::from_str(&std::fs::read_to_string(CASES).unwrap()).unwrap();
    assert!(
        corpus.case.len() >= 60,
        "the corpus has {} cases",
        corpus.case.len()
    );
    let root = std::env::temp_dir().join(format!("granlift-bad-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let mut failures = Vec::new();
    for (k, c) in corpus.case.iter().enumerate() {
        let tmp = root.join(format!("case{k}"));
        std::fs::create_dir_all(&tmp).unwrap();
        let file = root.join(format!("file{k}"));
        std::fs::write(&file, "granlift test file\n").unwrap();
        let config: PathBuf = root.join(format!(
            "config{k}-{}",
            c.config_name.as_deref().unwrap_or("config.toml")
        ));
        if let Some(text) = &c.config {
            std::fs::write(&config, text).unwrap();
        }
        // A non-empty {tmp} for the cases that need an existing, non-empty directory.
        std::fs::write(tmp.join("keep"), "").unwrap();
        let args: Vec<String> = c
            .args
            .iter()
            .map(|a| fill(a, &tmp, &config, &file))
            .collect();
        let start = Instant::now();
        let mut child = Command::new(env!("CARGO_BIN_EXE_granlift"))
            .args(&args)
            .current_dir(&tmp)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let status = loop {
            if let Some(s) = child.try_wait().unwrap() {
                break Some(s);
            }
            if start.elapsed() > Duration::from_secs(30) {
                let _ = child.kill();
                let _ = child.wait();
                break None;
            }
            std::thread::sleep(Duration::from_millis(5));
        };
        let err = {
            use std::io::Read;
            let mut s = String::new();
            let _ = child.stderr.take().unwrap().read_to_string(&mut s);
            s
        };
        match status {
            None => failures.push(format!("{}: still running after 30 s", c.name)),
            Some(s) if s.code() != Some(c.exit) => failures.push(format!(
                "{}: exit {:?}, expected {}: {err}",
                c.name,
                s.code(),
                c.exit
            )),
            Some(_) if !err.contains(&c.message) => {
                failures.push(format!("{}: message lacks `{}`: {err}", c.name, c.message))
            }
            Some(_) => {}
        }
        if let Some(a) = &c.absent {
            let p = PathBuf::from(fill(a, &tmp, &config, &file));
            if p.exists() {
                failures.push(format!("{}: {} was left behind", c.name, p.display()));
            }
        }
        // No partial directory anywhere in the case's directory.
        for e in std::fs::read_dir(&tmp).unwrap() {
            let n = e.unwrap().file_name().to_string_lossy().into_owned();
            if n.contains(".partial") || n.ends_with(".tmp") {
                failures.push(format!("{}: left {n} behind", c.name));
            }
        }
    }
    let _ = std::fs::remove_dir_all(&root);
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        corpus.case.len(),
        failures.join("\n")
    );
}
