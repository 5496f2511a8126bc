//! Mean and standard error of a correlated series of block averages.
//!
//! The force is recorded as averages over blocks of `run.block` steps. Consecutive blocks are
//! still correlated (the shock in front of the obstacle breathes slowly), so the naive
//! `s/√n` underestimates the error. The Flyvbjerg–Petersen blocking transform (J. Chem. Phys.
//! 91, 461, 1989) averages neighbouring pairs repeatedly; the naive error grows with the level
//! until the blocks are independent and then plateaus. We report the largest naive error over
//! the levels that still hold at least [`MIN_BLOCKS`] blocks, a conservative plateau estimate.

use serde::{Deserialize, Serialize};

/// Fewest blocks a blocking level may have to be used for the error estimate.
pub const MIN_BLOCKS: usize = 8;

/// Mean with its standard error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// The mean: of the block averages ([`estimate`]), or the time average over every
    /// measured step ([`estimate_with_mean`]); `None` without data.
    pub mean: Option<f64>,
    /// Standard error corrected for block correlation; `None` with fewer than 2 blocks.
    pub sem: Option<f64>,
    /// Naive standard error `s/√n` of the block averages; `None` with fewer than 2 blocks.
    pub sem_naive: Option<f64>,
    /// Number of blocks.
    pub n_blocks: usize,
}

fn naive(v: &[f64]) -> Option<f64> {
    let n = v.len();
    if n < 2 {
        return None;
    }
    let m = v.iter().sum::<f64>() / n as f64;
    let var = v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1) as f64;
    Some((var / n as f64).sqrt())
}

/// The estimate from a series of block averages.
///
/// ```
/// use granlift_engine::measure::stats::estimate;
/// let e = estimate(&[1.0, 3.0, 1.0, 3.0]);
/// assert_eq!(e.mean, Some(2.0));
/// assert_eq!(e.n_blocks, 4);
/// assert_eq!(estimate(&[]).mean, None);
/// ```
pub fn estimate(values: &[f64]) -> Estimate {
    let n = values.len();
    let mean = (n > 0).then(|| values.iter().sum::<f64>() / n as f64);
    estimate_with_mean(values, mean)
}

/// The errors from a series of block averages, beside a mean given separately (the time
/// average over all measured steps, which also counts a last, incomplete block).
pub fn estimate_with_mean(values: &[f64], mean: Option<f64>) -> Estimate {
    let n = values.len();
    let sem_naive = naive(values);
    let mut best = sem_naive;
    let mut level: Vec<f64> = values.to_vec();
    while level.len() >= 2 * MIN_BLOCKS {
        level = level.chunks_exact(2).map(|c| 0.5 * (c[0] + c[1])).collect();
        if let Some(s) = naive(&level) {
            best = Some(best.map_or(s, |b: f64| b.max(s)));
        }
    }
    Estimate {
        mean,
        sem: best,
        sem_naive,
        n_blocks: n,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Independent data: the corrected error stays near the naive one, and both near σ/√n.
    /// Strongly correlated data (an AR(1) series with ρ = 0.9): the corrected error is several
    /// times the naive one, as √((1+ρ)/(1−ρ)) ≈ 4.4 predicts.
    #[test]
    fn blocking_corrects_for_correlation() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
        let white: Vec<f64> = (0..4096).map(|_| rng.random::<f64>() - 0.5).collect();
        let e = estimate(&white);
        let ideal = (1.0f64 / 12.0).sqrt() / 64.0;
        assert!((e.sem_naive.unwrap() / ideal - 1.0).abs() < 0.1);
        assert!(e.sem.unwrap() / e.sem_naive.unwrap() < 1.6);
        let mut ar = vec![0.0; 4096];
        for i in 1..ar.len() {
            ar[i] = 0.9 * ar[i - 1] + (rng.random::<f64>() - 0.5);
        }
        let e = estimate(&ar);
        let ratio = e.sem.unwrap() / e.sem_naive.unwrap();
        assert!(ratio > 3.0 && ratio < 6.5, "{ratio}");
        assert_eq!(estimate(&[1.0]).sem, None);
    }
}
