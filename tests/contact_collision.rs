//! A head-on collision integrated with velocity Verlet at a small time step reproduces the
//! exact damped-oscillator restitution (to 1e-4), for a free pair and against a fixed wall;
//! friction never reverses the sliding direction within one step.

use granlift::contact::restitution::{restitution, RestitutionFormula};
use granlift::contact::{
    contact_force, BodyVelocity, ContactGeometry, ContactLaw, NormalLaw, TangentialLaw, Vector,
};

/// Two equal disks (m = 1, d = 1) approach head-on at relative speed 2; returns the measured
/// restitution. Velocity Verlet with forces from the half-step velocities.
fn pair_restitution(law: &ContactLaw, dt: f64) -> f64 {
    let (mut x1, mut x2) = (-0.6, 0.6);
    let (mut v1, mut v2) = (1.0, -1.0);
    let force = |x1: f64, x2: f64, v1: f64, v2: f64| {
        ContactGeometry::disk_disk(Vector::new(x1 - x2, 0.0), 0.5, 0.5, 0.5, f64::INFINITY)
            .map(|g| {
                let vi = BodyVelocity {
                    v: Vector::new(v1, 0.0),
                    omega: 0.0,
                };
                let vj = BodyVelocity {
                    v: Vector::new(v2, 0.0),
                    omega: 0.0,
                };
                contact_force(law, &g, &vi, &vj).force.x
            })
            .unwrap_or(0.0)
    };
    let mut f = 0.0;
    let mut touched = false;
    for _ in 0..10_000_000 {
        v1 += 0.5 * dt * f;
        v2 -= 0.5 * dt * f;
        x1 += dt * v1;
        x2 += dt * v2;
        f = force(x1, x2, v1, v2);
        v1 += 0.5 * dt * f;
        v2 -= 0.5 * dt * f;
        touched |= f != 0.0;
        if touched && x2 - x1 > 1.0 {
            return (v2 - v1) / 2.0;
        }
    }
    panic!("collision did not finish");
}

/// One disk against a fixed wall at x = 0 with normal +x.
fn wall_restitution(law: &ContactLaw, dt: f64) -> f64 {
    let (mut x, mut v) = (0.6, -1.0);
    let mut f = 0.0;
    let mut touched = false;
    for _ in 0..10_000_000 {
        v += 0.5 * dt * f;
        x += dt * v;
        f = ContactGeometry::disk_surface(
            x,
            Vector::new(1.0, 0.0),
            Vector::zeros(),
            0.5,
            1.0,
            f64::INFINITY,
        )
        .map(|g| {
            let vi = BodyVelocity {
                v: Vector::new(v, 0.0),
                omega: 0.0,
            };
            contact_force(law, &g, &vi, &BodyVelocity::FIXED).force.x
        })
        .unwrap_or(0.0);
        v += 0.5 * dt * f;
        touched |= f != 0.0;
        if touched && x > 0.5 {
            return v;
        }
    }
    panic!("collision did not finish");
}

#[test]
fn small_step_collision_reproduces_exact_restitution() {
    for &gamma in &[10.0, 100.0] {
        for clip in [false, true] {
            let law = ContactLaw {
                normal: NormalLaw::new(5e4, gamma, clip).unwrap(),
                tangential: TangentialLaw::new(0.1, 1.0).unwrap(),
            };
            let exact_pair = restitution(5e4, gamma, 0.5, RestitutionFormula::Exact, clip).unwrap();
            let exact_wall = restitution(5e4, gamma, 1.0, RestitutionFormula::Exact, clip).unwrap();
            let pair = pair_restitution(&law, 1e-6);
            let wall = wall_restitution(&law, 1e-6);
            assert!(
                (pair - exact_pair).abs() < 1e-4,
                "γ={gamma} clip={clip}: {pair} vs {exact_pair}"
            );
            assert!(
                (wall - exact_wall).abs() < 1e-4,
                "γ={gamma} clip={clip}: {wall} vs {exact_wall}"
            );
        }
    }
}

/// A disk sliding on a fixed surface: with the no-reversal guard, one step of the tangential
/// force never flips the sign of the sliding velocity, even for the stiff γ_t = 5000 set.
#[test]
fn friction_never_reverses_sliding_in_one_step() {
    let dt = 1e-3;
    // Tangential effective mass of a disk (I = m d²/8) on a fixed body: 1/m_t = 1/m + R²/I = 3.
    let m_t = 1.0 / 3.0;
    for &(gamma_t, mu) in &[(0.1, 1.0), (5000.0, 0.1), (5000.0, 10.0)] {
        let law = ContactLaw {
            normal: NormalLaw::new(5e4, 10.0, false).unwrap(),
            tangential: TangentialLaw::new(gamma_t, mu).unwrap(),
        };
        for &vt in &[1e-6, 1e-3, 0.1, 1.0, 10.0] {
            for &omega in &[0.0, 3.0, -3.0] {
                let g = ContactGeometry::disk_surface(
                    0.49,
                    Vector::new(0.0, 1.0),
                    Vector::zeros(),
                    0.5,
                    1.0,
                    m_t / dt,
                )
                .unwrap();
                let vel = BodyVelocity {
                    v: Vector::new(vt, 0.0),
                    omega,
                };
                let slip = |vel: &BodyVelocity| vel.at(g.arm_i).x;
                let before = slip(&vel);
                let f = contact_force(&law, &g, &vel, &BodyVelocity::FIXED);
                let after_vel = BodyVelocity {
                    v: vel.v + f.force * dt,
                    omega: vel.omega + f.torque_i * dt / (1.0 / 8.0),
                };
                let after = slip(&after_vel);
                assert!(
                    after * before >= -1e-12 * before.abs(),
                    "γt={gamma_t} μ={mu} vt={vt} ω={omega}: {before} -> {after}"
                );
            }
        }
    }
}
