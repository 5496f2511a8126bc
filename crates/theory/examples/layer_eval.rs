//! Evaluates the layer model `n` times at a = 10, φ = −π/4 and the paper's stream, for
//! instruction counts (docs/performance.md): `layer_eval N K`.

use granlift_theory::{layer_force, Layer, Obstacle, Stream};

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(1);
    let k: f64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(0.8);
    let o = Obstacle {
        a: 10.0,
        k,
        phi: -std::f64::consts::FRAC_PI_4,
    };
    let mut sum = 0.0;
    for i in 0..n {
        let s = Stream {
            nu: Stream::PAPER_FIG2.nu * (1.0 + 1e-9 * i as f64),
            ..Stream::PAPER_FIG2
        };
        match layer_force(&o, &s, &Layer::PAPER) {
            Ok(f) => sum += f.lift,
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(1);
            }
        }
    }
    println!("{sum}");
}
