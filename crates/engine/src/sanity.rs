//! Physical sanity of a run, before it starts and after it ends (docs/model.md, "Sanity
//! checks").
//!
//! A configuration can pass every range check of [`crate::Config::validate`] and still not
//! describe the paper's physics: a stream so fast that grains jump through each other in one
//! step, a spring so soft that they pass through the obstacle. These checks catch what the
//! time step and the contact law cannot resolve, each as a [`Finding`] with the likely cause:
//! a warning past a soft limit, an error past a hard one. The thresholds, with the paper's
//! values for scale (κ = 50000, U = 10, Δt = 0.001, f = 0.1):
//!
//! | code | quantity | warning above | error above | paper |
//! |---|---|---|---|---|
//! | `drift_per_step` | fastest grain's travel per step, U(1 + f)Δt, over d | 0.05 | 0.2 | 0.011 |
//! | `impact_overlap` | overlap of a head-on impact at U on the obstacle, U√(m/κ) for the linear laws (each law gives its own; a curvature-dependent one at the obstacle's most curved point), over d | 0.1 | 0.3 | 0.045 |
//! | `contact_steps` | steps per grain–grain contact, π/√(2κ/m)/Δt (below) | 8 | — | 9.9 |
//! | `step_resolution` | a grain's travel per step at U, U·Δt, over the rounding step of the box's largest coordinate, ε·max(L_X, L_Y) (error *below*) | — | 10³ | 4.5·10¹¹ |
//! | `obstacle_resolution` | the obstacle's smallest length (b = k·a, a polygon's shortest edge) over d, and over its largest length (error *below*) | — | 10⁻⁶ | 8, 0.8 |
//! | `inflow_spread` | f, the reinsertion's vertical spread over U | 0.5 | 1 | 0.1 |
//! | `grain_overlap` | largest grain–grain overlap seen, over d | 0.1 | 0.3 | ≈ 0.03 |
//! | `obstacle_overlap` | largest grain–obstacle overlap seen, over d | 0.1 | 0.3 | ≈ 0.05 |
//! | `wall_overlap` | largest grain–wall overlap seen (`flow.boundary_y = "walls"`), over d | 0.1 | 0.3 | — |
//! | `insertion_overlap` | largest overlap a reinsertion created, over d | 0.1 | 0.3 | 0 |
//! | `inside_obstacle` | contact-steps with a grain centre inside the ellipse, over all | 0 | 10⁻³ | 0 |
//! | `failed_insertions` | reinsertions without a free place, over all | 0 | 0.01 | 0 |
//! | `upstream_exits` | grains leaving upstream, over those leaving downstream (with grain–grain contacts on; in the ideal stream they leave upstream by design) | 0 | 0.01 | 0 |
//!
//! The quantities that depend on the contact law (impact overlap, steps per contact, the
//! tangential spring's swing) are the law's own ([`granlift_contact::Model::resolution`], at
//! the stream speed U); the formulas above are those of the linear laws.
//!
//! A run with an error finding is not *valid* (`summary.json`: `"valid": false`).

use crate::config::{Config, GRAIN_GRAIN};
use crate::measure::Diagnostics;
use serde::{Deserialize, Serialize};

/// How serious a finding is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Severity {
    /// Past the soft limit: the run goes on, the user is told.
    Warning,
    /// Past the hard limit: the physics is not resolved; the run is flagged invalid.
    Error,
}

/// One check that did not pass.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Finding {
    /// Which check (the table of the module doc).
    pub code: String,
    /// Warning or error.
    pub severity: Severity,
    /// The quantity measured or estimated.
    pub value: f64,
    /// The limit it passed.
    pub limit: f64,
    /// What it means and the likely cause.
    pub message: String,
}

/// A number for messages: three decimals, or the exponent form when very large or small.
fn num(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-3..1e6).contains(&v.abs()) {
        format!("{v:.3e}")
    } else {
        format!("{v:.3}")
    }
}

fn check(
    out: &mut Vec<Finding>,
    code: &str,
    value: f64,
    (warn, error): (f64, f64),
    message: impl Fn(Severity) -> String,
) {
    let (severity, limit) = if value > error {
        (Severity::Error, error)
    } else if value > warn {
        (Severity::Warning, warn)
    } else {
        return;
    };
    out.push(Finding {
        code: code.into(),
        severity,
        value,
        limit,
        message: message(severity),
    });
}

/// The checks that need only the configuration (validated).
pub fn before(cfg: &Config) -> Vec<Finding> {
    let mut out = Vec::new();
    let (u, f, dt) = (cfg.flow.u, cfg.flow.f, cfg.run.dt);
    let drift = u * (1.0 + f) * dt;
    check(&mut out, "drift_per_step", drift, (0.05, 0.2), |_| {
        format!("the fastest grain moves {} d per step (U(1 + f)Δt): contacts start too deep and grains can pass through each other; lower run.dt or flow.u", num(drift))
    });
    // The configuration is validated, so its law builds; the law's checks need it.
    let Ok(law) = cfg.law() else {
        return out;
    };
    let texts = law.texts();
    let (grain, obstacle) = (
        law.resolution(&GRAIN_GRAIN, u),
        law.resolution(&cfg.grain_obstacle_pair(), u),
    );
    if cfg.obstacle.enabled || cfg.flow.grain_grain {
        let depth = obstacle.max_overlap;
        check(&mut out, "impact_overlap", depth, (0.1, 0.3), |_| {
            format!("an impact at U = {} on the obstacle overlaps it by about {} d ({}): the spring is too soft for the stream; raise contact.kappa or lower flow.u", num(u), num(depth), texts.impact_overlap)
        });
    }
    // Fewer steps per contact is worse: checked the other way round.
    let steps = grain.contact_time / dt;
    if steps < 8.0 {
        out.push(Finding {
            code: "contact_steps".into(),
            severity: Severity::Warning,
            value: steps,
            limit: 8.0,
            message: format!("a grain–grain contact lasts only {steps:.1} steps: the collision and its restitution are coarsely resolved; lower run.dt"),
        });
    }
    if let (Some(kt), Some(omega_t)) = (cfg.contact.kappa_t(), grain.tangential_frequency) {
        // A sticking grain–grain contact oscillates tangentially at ω_t = √(κ_t/m_t), with the
        // tangential mass 1/m_t = 2(1/m + R²/I) = 6/m; the leapfrog is unstable for ω_t Δt > 2.
        let omega_dt = omega_t * dt;
        let steps = std::f64::consts::PI / omega_dt;
        let severity = if omega_dt >= 2.0 {
            Some(Severity::Error)
        } else if steps < 8.0 {
            Some(Severity::Warning)
        } else {
            None
        };
        if let Some(severity) = severity {
            out.push(Finding {
                code: "tangential_steps".into(),
                severity,
                value: steps,
                limit: 8.0,
                message: format!("a sticking contact's tangential spring (contact.kappa_t = {}) swings in {steps:.1} steps ({}): lower contact.kappa_t or run.dt", num(kt), texts.tangential_steps),
            });
        }
    }
    // A time step too small to move a grain: the stream's travel per step, in units of the
    // spacing of f64 numbers at the box's largest coordinate (x + U Δt rounds back to x below
    // one). Checked the other way round.
    let extent = cfg.system.lx.max(cfg.system.ly);
    let ulps = u * dt / (extent * f64::EPSILON);
    if ulps < MIN_STEP_ULPS {
        out.push(Finding {
            code: "step_resolution".into(),
            severity: Severity::Error,
            value: ulps,
            limit: MIN_STEP_ULPS,
            message: format!("a grain at U moves {} d per step (U·Δt), only {} times the rounding step of its coordinates in a box of {} d: it barely moves, or not at all; raise run.dt (or flow.u)", num(u * dt), num(ulps), num(extent)),
        });
    }
    if cfg.obstacle.enabled {
        obstacle_resolution(cfg, &mut out);
    }
    check(&mut out, "inflow_spread", f, (0.5, 1.0), |_| {
        format!("reinserted grains get vertical speeds up to {}·U, comparable to the stream: the inflow is no longer a stream along +x; lower flow.f", num(f))
    });
    out
}

/// Least travel per step of a grain at the stream speed, in rounding steps of the box's largest
/// coordinate (`step_resolution`): below it rounding is a thousandth of every move or more.
pub const MIN_STEP_ULPS: f64 = 1e3;
/// Least size of the obstacle (its smallest length over d) and least aspect (its smallest
/// length over its largest) that the geometry resolves (`obstacle_resolution`): below them the
/// closest-point computation works on lengths near f64's rounding of the others (b² next to
/// a², b²/a for the curvature), and the obstacle vanishes or the state turns non-finite.
pub const MIN_OBSTACLE_SIZE: f64 = 1e-6;

/// `obstacle_resolution`: an obstacle so small, or so thin for its length, that the geometry
/// cannot resolve it, naming the keys that set its size.
fn obstacle_resolution(cfg: &Config, out: &mut Vec<Finding>) {
    use crate::config::ObstacleShape;
    let o = &cfg.obstacle;
    let (small, large, keys) = match (o.shape, &o.vertices) {
        (ObstacleShape::Polygon, Some(v)) if v.len() >= 2 => {
            let edge = |i: usize| {
                let (p, q) = (v[i], v[(i + 1) % v.len()]);
                (p[0] - q[0]).hypot(p[1] - q[1])
            };
            let shortest = (0..v.len()).map(edge).fold(f64::INFINITY, f64::min);
            let widest = v
                .iter()
                .flat_map(|p| v.iter().map(move |q| (p[0] - q[0]).hypot(p[1] - q[1])))
                .fold(0.0, f64::max);
            (shortest, widest, "obstacle.vertices")
        }
        _ => (
            o.a * o.k.min(1.0),
            o.a * o.k.max(1.0),
            "obstacle.a and obstacle.k",
        ),
    };
    let aspect = small / large;
    if !(small >= MIN_OBSTACLE_SIZE && aspect >= MIN_OBSTACLE_SIZE) {
        let (value, what) = if small < MIN_OBSTACLE_SIZE {
            (small, format!("its smallest length is {} d", num(small)))
        } else {
            (
                aspect,
                format!("its smallest length is {} of its largest", num(aspect)),
            )
        };
        out.push(Finding {
            code: "obstacle_resolution".into(),
            severity: Severity::Error,
            value,
            limit: MIN_OBSTACLE_SIZE,
            message: format!("the obstacle is too small or too thin for the geometry to resolve ({what}, limit {}): grains would miss it or the state turn non-finite; raise {keys}", num(MIN_OBSTACLE_SIZE)),
        });
    }
}

/// The checks of a finished (or stopped) run of `cfg`, from its diagnostics.
pub fn after(cfg: &Config, d: &Diagnostics) -> Vec<Finding> {
    let mut out = Vec::new();
    check(
        &mut out,
        "grain_overlap",
        d.max_overlap_grain,
        (0.1, 0.3),
        |_| {
            format!("two grains overlapped by {:.3} d: contacts are not resolved (time step too large for the speeds, or κ too small)", d.max_overlap_grain)
        },
    );
    check(
        &mut out,
        "obstacle_overlap",
        d.max_overlap_obstacle,
        (0.1, 0.3),
        |_| {
            format!("a grain overlapped the obstacle by {:.3} d: the impact is not resolved (U·Δt or U√(m/κ) too large)", d.max_overlap_obstacle)
        },
    );
    check(
        &mut out,
        "wall_overlap",
        d.max_overlap_wall,
        (0.1, 0.3),
        |_| {
            format!("a grain overlapped a wall by {:.3} d: the impact is not resolved (U·Δt or U√(m/κ) too large)", d.max_overlap_wall)
        },
    );
    check(
        &mut out,
        "insertion_overlap",
        d.max_insertion_overlap,
        (0.1, 0.3),
        |_| {
            format!("a reinsertion placed a grain {:.3} d into another: the inlet is too crowded (system.n, flow.f or run.insert_tries)", d.max_insertion_overlap)
        },
    );
    check(
        &mut out,
        "missed_contacts",
        d.missed_contacts as f64,
        (0.0, 0.0),
        |_| {
            format!("the ballistic scheme found {} pairs of grains it believed apart overlapping: a contact was missed; rerun with run.ballistic = false and report it with the configuration", d.missed_contacts)
        },
    );
    let contacts = d.obstacle_contacts.max(1) as f64;
    check(
        &mut out,
        "inside_obstacle",
        d.inside_contacts as f64 / contacts,
        (0.0, 1e-3),
        |_| {
            format!("{} contact-steps had a grain centre inside the obstacle: grains pass through it (U·Δt or U√(m/κ) too large)", d.inside_contacts)
        },
    );
    let exits = (d.downstream_exits + d.lateral_exits + d.upstream_exits).max(1) as f64;
    check(
        &mut out,
        "failed_insertions",
        d.failed_insertions as f64 / exits,
        (0.0, 0.01),
        |_| {
            format!("{} reinsertions found no free place at the inlet and overlap a grain: lower system.n or raise run.insert_tries", d.failed_insertions)
        },
    );
    // Without grain–grain contacts (the ideal stream) the grains that the obstacle sends back
    // leave upstream by design: there is no shock to reach the inlet.
    if cfg.flow.grain_grain {
        let down = d.downstream_exits.max(1) as f64;
        check(
            &mut out,
            "upstream_exits",
            d.upstream_exits as f64 / down,
            (0.0, 0.01),
            |_| {
                format!("{} grains left upstream: the shock in front of the obstacle reached the inlet; enlarge system.lx or shrink the obstacle", d.upstream_exits)
            },
        );
    }
    out
}

/// Whether no finding is an error.
pub fn valid(findings: &[Finding]) -> bool {
    findings.iter().all(|f| f.severity != Severity::Error)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Under a curvature-dependent law the impact overlap is estimated at the obstacle's most
    /// curved point: a slender ellipse (ρ = b²/a = 0.4 at a = 10, k = 0.2) overlaps deeper than
    /// a rectangle of the same a and k (flat: R_eff = r), by (R_flat/R_curved)^{1/5}; a linear
    /// law's estimate does not depend on the shape.
    #[test]
    fn the_impact_overlap_follows_the_obstacles_curvature() {
        let overlap = |law, shape| {
            let mut c = Config::default();
            (c.contact.law, c.obstacle.shape, c.obstacle.k) = (law, shape, 0.2);
            c.flow.u = 200.0; // deep enough to be reported
            let f = before(&c);
            f.iter()
                .find(|f| f.code == "impact_overlap")
                .map(|f| f.value)
        };
        use crate::config::ObstacleShape::{Ellipse, Rectangle};
        use crate::ContactLawKind::{HertzHistory, Hooke};
        let (curved, flat) = (
            overlap(HertzHistory, Ellipse).unwrap(),
            overlap(HertzHistory, Rectangle).unwrap(),
        );
        let (r, rho): (f64, f64) = (0.5, 0.4);
        let want = (r / (r * rho / (r + rho))).powf(0.2);
        assert!(
            (curved / flat / want - 1.0).abs() < 1e-12,
            "{curved} {flat} {want}"
        );
        assert_eq!(overlap(Hooke, Ellipse), overlap(Hooke, Rectangle));
    }

    /// The paper's run passes every check; the failures of the bad-input report each trip
    /// theirs.
    #[test]
    fn the_paper_passes_and_unresolved_runs_do_not() {
        assert_eq!(before(&Config::default()), vec![]);
        assert_eq!(after(&Config::default(), &Diagnostics::default()), vec![]);
        let code = |cfg: &Config| -> Vec<(String, Severity)> {
            before(cfg)
                .into_iter()
                .map(|f| (f.code, f.severity))
                .collect()
        };
        let mut c = Config::default();
        c.flow.u = 300.0;
        assert!(code(&c).contains(&("drift_per_step".into(), Severity::Error)));
        assert!(code(&c).contains(&("impact_overlap".into(), Severity::Error)));
        let mut c = Config::default();
        c.contact.kappa = 1e-9;
        c.run.dt = 1e-3;
        assert!(code(&c).contains(&("impact_overlap".into(), Severity::Error)));
        let mut c = Config::default();
        c.flow.f = 5.0;
        assert!(code(&c).contains(&("inflow_spread".into(), Severity::Error)));
        let mut c = Config::default();
        c.run.dt = 0.0022;
        assert_eq!(code(&c), [("contact_steps".into(), Severity::Warning)]);
        let mut c = Config::default();
        c.contact.law = crate::ContactLawKind::HookeHistory;
        assert_eq!(code(&c), []);
        c.contact.kappa_t = Some(1e6);
        assert_eq!(code(&c), [("tangential_steps".into(), Severity::Error)]);
        c.contact.kappa_t = Some(1e5);
        assert_eq!(code(&c), [("tangential_steps".into(), Severity::Warning)]);
        let d = Diagnostics {
            max_overlap_grain: 0.5,
            upstream_exits: 3,
            downstream_exits: 100,
            ..Default::default()
        };
        let f = after(&Config::default(), &d);
        assert!(!valid(&f));
        assert_eq!(f.len(), 2);
        // The ideal stream sends grains back upstream by design.
        let mut ideal = Config::default();
        ideal.flow.grain_grain = false;
        assert_eq!(after(&ideal, &d).len(), 1);
    }
}
