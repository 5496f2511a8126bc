//! What sharing work between two cores costs on this machine, measured directly (that is,
//! why parallelising one run inside the step does not pay here). Run with
//! `cargo bench --bench threads`; prints, for the machine it runs on:
//!
//! - `threads::join_overhead/gap=G`: the cost of one `rayon::join` of two 10 µs tasks on a
//!   2-thread pool, beyond the 10 µs, when the joins are separated by G µs of serial work (as
//!   the serial parts of a step separate its parallel regions). Once the gap is long enough
//!   for the idle worker to go to sleep, each join pays a futex wake-up.
//! - `threads::cross_core_read`: reading 1 MiB of f64 that the other core has just written,
//!   against reading it after this core wrote it, in order (the prefetcher streams it) and one
//!   value per cache line in random order (as the force loop reads its partners: each line
//!   pays the full hand-over latency). The difference is what a step pays when the integrator
//!   on one core and the force loop on the other touch the same arrays.
//! - `threads::split_stream/KiB=S`: one read–modify–write pass over S KiB of f64 (as the
//!   drift makes over the grain arrays), on one thread, and split in two halves that stay on
//!   their threads from pass to pass (the slab layout of `run.reorder`, the same join and
//!   polling as the engine), with the speed-up. Nothing is shared but the join itself, so
//!   this is the most a slab phase of that size can gain on the machine.
//!
//! Timings, not assertions: a benchmark, never a test.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Instant;

fn spin(us: f64) {
    let t = Instant::now();
    while t.elapsed().as_secs_f64() * 1e6 < us {
        std::hint::spin_loop();
    }
}

fn join_overhead() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("a 2-thread pool");
    for gap in [0.0, 5.0, 20.0, 50.0] {
        let n = 10_000;
        let t = pool.install(|| {
            let t = Instant::now();
            for _ in 0..n {
                rayon::join(|| spin(10.0), || spin(10.0));
                spin(gap);
            }
            t.elapsed().as_secs_f64()
        });
        let over = t / n as f64 * 1e6 - 10.0 - gap;
        println!("threads::join_overhead/gap={gap}us  {over:6.1} us per join");
    }
}

/// Sums `buf` with four accumulators (so the add chain does not hide the memory traffic).
fn read(buf: &[f64]) -> f64 {
    let mut s = [0.0; 4];
    for c in buf.chunks_exact(4) {
        for k in 0..4 {
            s[k] += c[k];
        }
    }
    s.iter().sum()
}

/// Sums one value of each cache line of `buf`, lines in the order of `lines`.
fn gather(buf: &[f64], lines: &[u32]) -> f64 {
    lines.iter().map(|&l| buf[l as usize * 8]).sum()
}

/// Round `r` of a measurement: even rounds read `buf` in order, odd ones one value per line in
/// the order of `lines`; the time goes to `stream` or `random`. Returns the sum read.
fn timed_read(buf: &[f64], lines: &[u32], r: usize, stream: &mut f64, random: &mut f64) -> f64 {
    let t = Instant::now();
    let (s, into) = if r % 2 == 0 {
        (read(buf), stream)
    } else {
        (gather(buf, lines), random)
    };
    *into += t.elapsed().as_secs_f64();
    s
}

fn cross_core_read() {
    const LEN: usize = 1 << 17; // 1 MiB of f64
    const ROUNDS: usize = 200;
    // Cache lines in a fixed pseudo-random order (a full-period LCG over the 2^14 lines).
    let lines: Vec<u32> = (0..LEN as u32 / 8)
        .scan(1u32, |x, _| {
            *x = x.wrapping_mul(1_664_525).wrapping_add(1_013_904_223) % (LEN as u32 / 8);
            Some(*x)
        })
        .collect();
    // The buffer is handed back and forth by a turn counter; the data itself moves as
    // plain memory, which is what the engine's arrays do.
    let turn = Arc::new(AtomicUsize::new(0));
    let buf = Arc::new(std::sync::Mutex::new(vec![0.0f64; LEN]));
    let writer = {
        let (turn, buf) = (turn.clone(), buf.clone());
        std::thread::spawn(move || {
            for r in 0..2 * ROUNDS {
                while turn.load(Ordering::Acquire) != 2 * r {
                    std::hint::spin_loop();
                }
                buf.lock()
                    .expect("buffer")
                    .iter_mut()
                    .for_each(|v| *v += 1.0);
                turn.store(2 * r + 1, Ordering::Release);
            }
        })
    };
    let (mut remote, mut remote_random, mut sink) = (0.0, 0.0, 0.0);
    for r in 0..2 * ROUNDS {
        while turn.load(Ordering::Acquire) != 2 * r + 1 {
            std::hint::spin_loop();
        }
        let b = buf.lock().expect("buffer");
        sink += timed_read(&b, &lines, r, &mut remote, &mut remote_random);
        drop(b);
        turn.store(2 * r + 2, Ordering::Release);
    }
    writer.join().expect("writer thread");
    let (mut local, mut local_random) = (0.0, 0.0);
    let mut b = buf.lock().expect("buffer");
    for r in 0..2 * ROUNDS {
        b.iter_mut().for_each(|v| *v += 1.0);
        sink += timed_read(&b, &lines, r, &mut local, &mut local_random);
    }
    let us = |t: f64| t / ROUNDS as f64 * 1e6;
    println!(
        "threads::cross_core_read/stream  1 MiB written by the other core: {:6.1} us; by this core: {:6.1} us",
        us(remote),
        us(local)
    );
    println!(
        "threads::cross_core_read/random  16384 lines written by the other core: {:6.1} us ({:5.1} ns a line); by this core: {:6.1} us ({} checksum)",
        us(remote_random),
        us(remote_random) * 1e3 / lines.len() as f64,
        us(local_random),
        (sink > 0.0) as u8
    );
}

/// One read–modify–write pass, the drift's kind of memory traffic.
fn pass(v: &mut [f64]) {
    for x in v.iter_mut() {
        *x = *x * 1.000_000_1 + 0.5;
    }
}

fn poll_until(done: &std::sync::atomic::AtomicBool) {
    while !done.load(Ordering::Acquire) {
        if rayon::yield_now() != Some(rayon::Yield::Executed) {
            std::hint::spin_loop();
        }
    }
}

fn split_stream() {
    use std::sync::atomic::AtomicBool;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("a 2-thread pool");
    for kib in [64usize, 320, 640, 1280, 5120] {
        let n = kib * 1024 / 8;
        let reps = (200_000_000 / n.max(1)).clamp(50, 20_000);
        let mut data = vec![1.0f64; n];
        let t = Instant::now();
        for _ in 0..reps {
            pass(&mut data);
        }
        let one = t.elapsed().as_secs_f64() / reps as f64 * 1e6;
        let two = pool.install(|| {
            let stop = AtomicBool::new(false);
            let mut out = 0.0;
            rayon::scope(|s| {
                // The other worker polls for jobs all along, as in the engine.
                s.spawn(|_| poll_until(&stop));
                let t = Instant::now();
                for _ in 0..reps {
                    let (a, b) = data.split_at_mut(n / 2);
                    let done = AtomicBool::new(false);
                    rayon::join(
                        || {
                            pass(a);
                            poll_until(&done)
                        },
                        || {
                            pass(b);
                            done.store(true, Ordering::Release)
                        },
                    );
                }
                out = t.elapsed().as_secs_f64() / reps as f64 * 1e6;
                stop.store(true, Ordering::Release);
            });
            out
        });
        println!(
            "threads::split_stream/KiB={kib}  1 thread {one:8.2} us, 2 halves {two:8.2} us, speed-up {:.2}",
            one / two
        );
    }
}

fn main() {
    // `cargo test --benches` runs bench binaries with `--bench` absent; stay quick there.
    if !std::env::args().any(|a| a == "--bench") {
        return;
    }
    join_overhead();
    cross_core_read();
    split_stream();
}
