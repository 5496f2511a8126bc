//! The restitution the engine's integrator delivers in head-on collisions (`collide`), against
//! the closed forms: at a small time step it converges to the exact damped-oscillator value;
//! at the paper's Δt = 0.001 it stays within the 1–2 % docs/model.md describes.

use granlift::contact::restitution::{restitution, RestitutionFormula};
use granlift::engine::collide::{head_on, Collision, Target};
use granlift::engine::ContactLawKind;

#[test]
fn engine_restitution_matches_closed_forms() {
    for target in [Target::Disk, Target::Obstacle] {
        let m_eff = if target == Target::Disk { 0.5 } else { 1.0 };
        for gamma_n in [10.0, 100.0] {
            for clip in [false, true] {
                let exact =
                    restitution(5e4, gamma_n, m_eff, RestitutionFormula::Exact, clip).unwrap();
                let c = Collision {
                    kappa: 5e4,
                    gamma_n,
                    clip,
                    dt: 1e-5,
                    speed: 10.0,
                    target,
                    law: ContactLawKind::Hooke,
                };
                let fine = head_on(&c).unwrap();
                assert_eq!(fine.exact, Some(exact));
                assert!(
                    (fine.measured - exact).abs() < 2e-4,
                    "{target:?} γ={gamma_n} clip={clip}: {} vs {exact}",
                    fine.measured
                );
                let coarse = head_on(&Collision { dt: 1e-3, ..c }).unwrap();
                let rel = (coarse.measured - exact).abs() / exact;
                assert!(
                    rel < 0.02,
                    "{target:?} γ={gamma_n} clip={clip}: Δt=1e-3 gives {} vs {exact}",
                    coarse.measured
                );
                assert!(
                    coarse.measured_min <= coarse.measured
                        && coarse.measured <= coarse.measured_max
                );
            }
        }
    }
    // docs/model.md's numbers against the fixed body with γ_n = 100: about 0.486 unclipped, 0.539 clipped.
    let c = Collision {
        kappa: 5e4,
        gamma_n: 100.0,
        clip: true,
        dt: 1e-5,
        speed: 10.0,
        target: Target::Obstacle,
        law: ContactLawKind::Hooke,
    };
    assert!((head_on(&c).unwrap().measured - 0.539).abs() < 1e-3);
}
