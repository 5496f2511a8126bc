//! The convex polygon obstacle (`obstacle.shape = "polygon"`) in the engine: in the ideal stream
//! (grain–grain contacts off, f = 0, open y) its drag and lift equal the dilute-stream momentum
//! balance of a flat-faced body, computed here independently of the engine (as
//! tests/engine_rectangle.rs does for the rectangle): a surface element of length dl and
//! outward normal n with n·x̂ < 0 takes `(1 + e) ρ U² (n·x̂)² (−n) dl`, integrated over the
//! polygon grown by d/2 (its edges, moved out by d/2, and the circular arcs of radius d/2 at
//! its vertices between the normals of the edges that meet there). And a 4-vertex polygon is
//! the rectangle of the same half-sides and tilt: a short stream past either gives the same
//! forces.

use granlift::contact::restitution::{restitution, RestitutionFormula};
use granlift::engine::config::ObstacleShape;
use granlift::engine::{BoundaryY, Config, Simulation};
use granlift::theory::Stream;

/// The momentum-balance force (drag, lift) on the convex polygon of counter-clockwise local
/// vertices `v` tilted by φ, grown by r, per unit `(1 + e) ρ U²`.
fn polygon_force(v: &[[f64; 2]], phi: f64, r: f64) -> (f64, f64) {
    let n = v.len();
    let push = |t: f64, dl: f64, f: &mut (f64, f64)| {
        let (nx, ny) = ((t + phi).cos(), (t + phi).sin());
        if nx < 0.0 {
            let w = nx * nx * dl;
            f.0 -= w * nx;
            f.1 -= w * ny;
        }
    };
    // Edge i from v[i] to v[i+1]: its outward normal angle and length.
    let edge = |i: usize| {
        let (a, b) = (v[i], v[(i + 1) % n]);
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        ((-ex).atan2(ey), ex.hypot(ey))
    };
    let mut f = (0.0, 0.0);
    for i in 0..n {
        let (t, len) = edge(i);
        push(t, len, &mut f);
        // The arc at the vertex after this edge: normals from t to the next edge's.
        let mut t1 = edge((i + 1) % n).0;
        while t1 < t {
            t1 += std::f64::consts::TAU;
        }
        let m = 20_000;
        for j in 0..m {
            let u = t + (t1 - t) * (j as f64 + 0.5) / m as f64;
            push(u, r * (t1 - t) / m as f64, &mut f);
        }
    }
    f
}

/// An irregular pentagon, counter-clockwise, its origin off its centroid.
const PENTAGON: [[f64; 2]; 5] = [
    [-7.0, -1.5],
    [3.0, -3.0],
    [8.0, 0.0],
    [2.0, 2.5],
    [-5.0, 2.0],
];

fn ideal(vertices: &[[f64; 2]], phi: f64) -> (granlift::engine::Summary, f64) {
    let mut cfg = Config::default();
    cfg.system.seed = 11;
    cfg.obstacle.shape = ObstacleShape::Polygon;
    cfg.obstacle.vertices = Some(vertices.to_vec());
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
fn polygon_balance_of_a_rectangle_is_the_rectangle_s() {
    // The integral itself: a rectangle standing across the stream, drag (2a + 4r/3), no lift.
    let (d, l) = polygon_force(
        &[[-8.0, -2.0], [8.0, -2.0], [8.0, 2.0], [-8.0, 2.0]],
        std::f64::consts::FRAC_PI_2,
        0.5,
    );
    assert!(
        (d - (16.0 + 4.0 * 0.5 / 3.0)).abs() < 1e-6 && l.abs() < 1e-9,
        "{d} {l}"
    );
}

#[test]
fn ideal_stream_on_a_polygon_matches_the_momentum_balance() {
    let phi = -0.5;
    let (s, p) = ideal(&PENTAGON, phi);
    let (fd, fl) = polygon_force(&PENTAGON, phi, 0.5);
    let (drag_t, lift_t) = (p * fd, p * fl);
    let (drag, lift) = (s.drag.mean.unwrap(), s.lift.mean.unwrap());
    let (sd, sl) = (s.drag.sem.unwrap(), s.lift.sem.unwrap());
    eprintln!("drag {drag} ± {sd} vs {drag_t}; lift {lift} ± {sl} vs {lift_t}");
    assert!(
        sd < 0.01 * drag_t && sl < 0.015 * drag_t,
        "run too short: {sd} {sl}"
    );
    assert!(
        ((drag - drag_t) / drag_t).abs() < 0.03,
        "drag {drag} ± {sd} vs momentum balance {drag_t}"
    );
    assert!(
        (lift - lift_t).abs() < 3.0 * sl,
        "lift {lift} ± {sl} vs momentum balance {lift_t}"
    );
    assert!(
        lift_t.abs() > 5.0 * sl,
        "the lift {lift_t} must be resolved"
    );
    assert_eq!(s.diagnostics.inside_contacts, 0);
}

/// A short stream (grain–grain contacts on) past the rectangle a = 8, k = 0.25 and past the
/// polygon of its four corners: the same forces, up to the rounding of the closest point.
#[test]
fn four_vertex_polygon_streams_as_the_rectangle() {
    let run = |polygon: bool| {
        let mut cfg = Config::default();
        cfg.obstacle.a = 8.0;
        cfg.obstacle.k = 0.25;
        if polygon {
            cfg.obstacle.shape = ObstacleShape::Polygon;
            cfg.obstacle.vertices = Some(vec![[-8.0, -2.0], [8.0, -2.0], [8.0, 2.0], [-8.0, 2.0]]);
        } else {
            cfg.obstacle.shape = ObstacleShape::Rectangle;
        }
        cfg.run.thermal_steps = 500;
        cfg.run.measure_steps = 1500;
        cfg.run.block = 500;
        let mut sim = Simulation::new(cfg).unwrap();
        let wall = sim.run(&mut |_| {}).unwrap();
        sim.summary(wall).unwrap()
    };
    let (r, p) = (run(false), run(true));
    let (dr, dp) = (r.drag.mean.unwrap(), p.drag.mean.unwrap());
    let (lr, lp) = (r.lift.mean.unwrap(), p.lift.mean.unwrap());
    eprintln!("drag {dr} vs {dp}, lift {lr} vs {lp}");
    assert!(dr > 100.0, "the stream must hit the plate: drag {dr}");
    assert!(
        (dr - dp).abs() < 1e-6 * dr.abs() && (lr - lp).abs() < 1e-6 * dr.abs(),
        "rectangle ({dr}, {lr}) vs polygon ({dp}, {lp})"
    );
    assert_eq!(r.arcs.AD.contacts, p.arcs.AD.contacts);
}

/// A sweep file carries the polygon in its base (TOML arrays), and the vertices can even be an
/// axis (a list of vertex lists); every task's configuration has them and validates.
#[test]
fn a_sweep_carries_the_vertices() {
    let s = granlift::sweep::Sweep::parse(
        r#"
        seeds = 1
        [base]
        obstacle = { shape = "polygon", vertices = [[-6.0, -1.0], [6.0, -2.0], [2.0, 3.0]] }
        run = { thermal_steps = 100, measure_steps = 1000 }
        [axes]
        "obstacle.phi" = [-0.5, 0.0]
        "obstacle.vertices" = [[[-6.0, -1.0], [6.0, -2.0], [2.0, 3.0]], [[-1.0, -1.0], [1.0, -1.0], [0.0, 1.0]]]
        "#,
        false,
    )
    .unwrap();
    let tasks = s.tasks();
    assert_eq!(tasks.len(), 4);
    for t in tasks {
        let o = &t.config.engine.obstacle;
        assert_eq!(o.shape, ObstacleShape::Polygon);
        assert_eq!(o.vertices.as_ref().unwrap().len(), 3);
        t.config.engine.validate().unwrap();
    }
    assert_eq!(
        tasks[1].config.engine.obstacle.vertices.as_ref().unwrap()[2],
        [0.0, 1.0]
    );
}

/// A polygon run's checkpoint (postcard: the vertices always encoded, re-validated on reading)
/// restores and steps on bit for bit.
#[test]
fn a_polygon_checkpoint_restores_bit_for_bit() {
    let mut cfg = Config::default();
    (cfg.system.n, cfg.system.lx, cfg.system.ly) = (300, 40.0, 40.0);
    cfg.obstacle.shape = ObstacleShape::Polygon;
    cfg.obstacle.vertices = Some(PENTAGON.iter().map(|v| [0.5 * v[0], 0.5 * v[1]]).collect());
    let mut a = Simulation::new(cfg).unwrap();
    a.advance(300, &mut |_| {}).unwrap();
    let mut b = Simulation::from_checkpoint(&a.checkpoint().unwrap()).unwrap();
    a.advance(300, &mut |_| {}).unwrap();
    b.advance(300, &mut |_| {}).unwrap();
    assert_eq!(a.particles(), b.particles());
    assert!(a.obstacle_shape().unwrap().as_ellipse().is_none());
}
