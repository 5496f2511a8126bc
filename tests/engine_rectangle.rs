//! The rectangle obstacle (`obstacle.shape = "rectangle"`) in the ideal stream (grain–grain
//! contacts off, f = 0, open y): the drag and lift equal the dilute-stream momentum balance of a
//! flat-faced body, computed here independently of the engine and of the ellipse's theory.
//!
//! Every grain arrives with velocity (U, 0) and rebounds off the surface it hits with normal
//! restitution e; a surface element of length dl and outward normal n with n·x̂ < 0 then takes
//! the force `(1 + e) ρ U² (n·x̂)² (−n) dl`, ρ the mass density upstream. Grain centres hit the
//! rectangle grown by d/2 (its faces, moved out by d/2, and quarter circles of radius d/2 at
//! the corners), so the integral runs over that rounded outline. At φ = π/2 the long side faces
//! the stream: drag = (1 + e) ρ U² (2a + 4r/3), r = d/2, and no lift; tilted, both upstream
//! faces and the corner between them contribute and there is a lift.
//!
//! The stream test uses tilted plates, which send the grains they hit sideways, out of the
//! open y boundary. A plate square to the stream (φ = π/2) sends them straight back to the
//! inlet, where they block the reinsertion of new grains in the band the plate faces: the
//! stream that reaches it is then thinner than the measured ν (0.17 against 0.25 grains per
//! d² in a snapshot) and the drag 30 % below the balance, a property of that set-up, not of
//! the contact (`flat_plate_limit` checks the balance's closed form there instead).

use granlift::contact::restitution::{restitution, RestitutionFormula};
use granlift::engine::config::ObstacleShape;
use granlift::engine::{BoundaryY, Config, Simulation};
use granlift::theory::Stream;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// The momentum-balance force (drag, lift) on the rectangle of half-sides (a, b) tilted by
/// φ, grown by r, per unit `(1 + e) ρ U²`.
fn flat_body_force(a: f64, b: f64, phi: f64, r: f64) -> (f64, f64) {
    let (c, s) = (phi.cos(), phi.sin());
    let rot = |x: f64, y: f64| (c * x - s * y, s * x + c * y);
    // Faces: (outward normal angle in the local frame, length).
    let faces = [
        (0.0, 2.0 * b),
        (FRAC_PI_2, 2.0 * a),
        (PI, 2.0 * b),
        (-FRAC_PI_2, 2.0 * a),
    ];
    let push = |nx: f64, ny: f64, dl: f64, f: &mut (f64, f64)| {
        if nx < 0.0 {
            let w = nx * nx * dl;
            f.0 -= w * nx;
            f.1 -= w * ny;
        }
    };
    let mut f = (0.0, 0.0);
    for &(t, len) in &faces {
        let (nx, ny) = rot(t.cos(), t.sin());
        push(nx, ny, len, &mut f);
        // The corner arc after this face, counter-clockwise: normals from t to t + π/2.
        let m = 20_000;
        for j in 0..m {
            let u = t + FRAC_PI_2 * (j as f64 + 0.5) / m as f64;
            let (nx, ny) = rot(u.cos(), u.sin());
            push(nx, ny, r * FRAC_PI_2 / m as f64, &mut f);
        }
    }
    f
}

fn ideal(phi: f64) -> (granlift::engine::Summary, f64) {
    let mut cfg = Config::default();
    cfg.system.seed = 11;
    cfg.obstacle.shape = ObstacleShape::Rectangle;
    cfg.obstacle.a = 8.0;
    cfg.obstacle.k = 0.25;
    cfg.obstacle.phi = phi;
    cfg.flow.grain_grain = false;
    cfg.flow.f = 0.0;
    cfg.flow.boundary_y = BoundaryY::Reinsert;
    cfg.run.thermal_steps = 10_000;
    cfg.run.measure_steps = 300_000;
    let mut sim = Simulation::new(cfg).unwrap();
    let wall = sim.run(&mut |_| {}).unwrap();
    let s = sim.summary(wall).unwrap();
    let c = &s.config;
    let e = restitution(
        c.contact.kappa,
        c.gamma_n().unwrap(),
        1.0,
        RestitutionFormula::Exact,
        c.contact.clip,
    )
    .unwrap();
    let p = Stream {
        nu: s.upstream_area_fraction.unwrap(),
        u: c.flow.u,
        m: 1.0,
        d: 1.0,
        e,
    }
    .pressure();
    (s, p)
}

#[test]
fn flat_plate_limit() {
    // The closed form at φ = π/2 checks the integral itself.
    let (d, l) = flat_body_force(8.0, 2.0, FRAC_PI_2, 0.5);
    assert!(
        (d - (16.0 + 4.0 * 0.5 / 3.0)).abs() < 1e-6 && l.abs() < 1e-9,
        "{d} {l}"
    );
}

#[test]
fn ideal_stream_on_a_rectangle_matches_the_momentum_balance() {
    for phi in [-FRAC_PI_4, -FRAC_PI_4 - 0.3] {
        let (s, p) = ideal(phi);
        let (fd, fl) = flat_body_force(8.0, 2.0, phi, 0.5);
        let (drag_t, lift_t) = (p * fd, p * fl);
        let (drag, lift) = (s.drag.mean.unwrap(), s.lift.mean.unwrap());
        let (sd, sl) = (s.drag.sem.unwrap(), s.lift.sem.unwrap());
        assert!(
            sd < 0.01 * drag_t && sl < 0.015 * drag_t,
            "run too short: {sd} {sl}"
        );
        assert!(
            ((drag - drag_t) / drag_t).abs() < 0.03,
            "phi={phi}: drag {drag} ± {sd} vs momentum balance {drag_t}"
        );
        eprintln!("phi={phi}: drag {drag} ± {sd} vs {drag_t}; lift {lift} ± {sl} vs {lift_t}");
        assert!(
            (lift - lift_t).abs() < 3.0 * sl,
            "phi={phi}: lift {lift} ± {sl} vs momentum balance {lift_t}"
        );
        assert_eq!(s.diagnostics.inside_contacts, 0);
    }
}

/// One grain shot along +x at the face of a rectangle standing across the stream rebounds
/// with the grain–obstacle restitution, whatever its impact parameter on the face.
#[test]
fn single_impacts_on_a_face_rebound_with_the_restitution() {
    for y0 in [-7.9, -6.0, -2.0, 0.0, 3.5, 7.0, 7.9] {
        let mut cfg = Config::default();
        cfg.obstacle.shape = ObstacleShape::Rectangle;
        cfg.obstacle.a = 8.0;
        cfg.obstacle.k = 0.25;
        cfg.obstacle.phi = FRAC_PI_2;
        let (sim, touched) = crate::engine_single_impact::shoot_one(cfg, y0);
        assert!(touched, "y0={y0}: the grain never touched");
        let q = sim.full_step_state();
        // The grain–obstacle restitution of the default law (engine_single_impact.rs), within the
        // 2 % that the soft contact's discretisation leaves.
        let e = 0.93215;
        assert!(
            ((-q.vx[0] / 10.0 - e) / e).abs() < 0.02 && q.vy[0].abs() < 1e-9,
            "y0={y0}: rebound ({}, {})",
            q.vx[0],
            q.vy[0]
        );
    }
}
