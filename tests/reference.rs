//! Independent references the tests compare the engine against, written out here rather than
//! taken from the engine so that a bug there cannot hide in both.

/// O(N²) reference: every pair `(i < j)` closer than `range` under the minimum image
/// convention in the periodic directions, with `r_i − r_j`.
pub fn brute_force_pairs(
    x: &[f64],
    y: &[f64],
    lx: f64,
    ly: f64,
    range: f64,
    periodic_x: bool,
    periodic_y: bool,
) -> Vec<(usize, usize, f64, f64)> {
    let mut out = Vec::new();
    for i in 0..x.len() {
        for j in i + 1..x.len() {
            let mut dx = x[i] - x[j];
            let mut dy = y[i] - y[j];
            if periodic_x {
                dx -= lx * (dx / lx).round();
            }
            if periodic_y {
                dy -= ly * (dy / ly).round();
            }
            if dx * dx + dy * dy < range * range {
                out.push((i, j, dx, dy));
            }
        }
    }
    out
}
