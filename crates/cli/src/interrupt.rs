//! Signals that stop a run: SIGINT (Ctrl-C), SIGTERM (a batch scheduler's time limit, `kill`),
//! SIGHUP (a closed terminal) and SIGUSR1 (SLURM's `--signal=USR1@SECONDS` warning before the
//! time limit). The first such signal asks the work to stop after the current step, so that it
//! can write a checkpoint and its results; the exit status is then the conventional 128 + the
//! signal's number (130, 143, 129, 138). A second SIGINT exits at once with 130.

use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM, SIGUSR1};
use std::sync::atomic::{AtomicI32, Ordering};
use std::sync::Arc;

/// The signal that asked to stop, if any.
#[derive(Clone, Debug)]
pub struct Stop(Arc<AtomicI32>);

impl Stop {
    /// Whether a stop was asked for.
    pub fn requested(&self) -> bool {
        self.0.load(Ordering::SeqCst) != 0
    }

    /// The signal received, if any.
    pub fn signal(&self) -> Option<i32> {
        Some(self.0.load(Ordering::SeqCst)).filter(|&s| s != 0)
    }

    /// The exit status for the signal received (128 + its number), if any.
    pub fn exit_code(&self) -> Option<u8> {
        self.signal().map(|s| (128 + s) as u8)
    }

    /// The signal's name, for messages.
    pub fn name(&self) -> &'static str {
        match self.signal() {
            Some(SIGINT) => "SIGINT",
            Some(SIGTERM) => "SIGTERM",
            Some(SIGHUP) => "SIGHUP",
            Some(SIGUSR1) => "SIGUSR1",
            _ => "a signal",
        }
    }
}

/// Installs the handlers (once per process) and returns the flag they set.
pub fn stop_signals() -> Stop {
    static STOP: std::sync::OnceLock<Stop> = std::sync::OnceLock::new();
    STOP.get_or_init(|| {
        let flag = Arc::new(AtomicI32::new(0));
        let stop = Stop(flag.clone());
        if let Ok(mut signals) =
            signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP, SIGUSR1])
        {
            std::thread::spawn(move || {
                for sig in signals.forever() {
                    let before = flag.swap(sig, Ordering::SeqCst);
                    if before != 0 && sig == SIGINT {
                        std::process::exit(130);
                    }
                    if before != 0 {
                        // Keep the first signal's exit status.
                        flag.store(before, Ordering::SeqCst);
                    }
                }
            });
        }
        stop
    })
    .clone()
}
