//! The typed run configuration (docs/model.md, docs/reproduction.md), its defaults and its validation.
//!
//! Sections and keys (TOML or JSON; every key optional, unknown keys rejected by name):
//!
//! | key | meaning | default |
//! |---|---|---|
//! | `system.n` | number of grains N | 2500 |
//! | `system.lx`, `system.ly` | box size L_X, L_Y (d) | 100, 100 |
//! | `system.seed` | seed of the portable generator (PCG64) | 1 |
//! | `obstacle.enabled` | whether the obstacle is present | true |
//! | `obstacle.shape` | `"ellipse"` (the paper's), `"rectangle"`: a tilted rectangle with half-sides a and b = k·a, the flat-plate limit, or `"polygon"`: the convex polygon of `obstacle.vertices`. For the rectangle and the polygon summary.json has no dilute-stream theory (`theory: null`, with `theory_note` saying why), plots draw no A/B/C/D, and the arcs AD/AC are its upstream faces split by the sign of the normal's y component | `"ellipse"` |
//! | `obstacle.a` | major semi-axis a (d); the rectangle's long half-side; ignored by the polygon | 10 |
//! | `obstacle.k` | aspect ratio k = b/a ∈ (0, 1]; ignored by the polygon | 0.8 |
//! | `obstacle.phi` | tilt φ (rad) of the major axis from +x; the polygon's frame's x axis | −π/4 |
//! | `obstacle.vertices` | the polygon's vertices `[[x, y], …]` (d) in its own frame, whose origin is placed at the box centre (the obstacle's centre: the origin of α and of its circumscribed circle; need not be the centroid) and tilted by φ; at least 3, finite, strictly convex (no collinear or reflex vertex), either orientation; only with `obstacle.shape = "polygon"`, which needs it | — |
//! | `contact.kappa` | normal spring constant κ (its units depend on `contact.law`: see "Contact laws") | 50000 |
//! | `contact.gamma_n` | normal damping rate γ_n (damping γ_n m_eff v_n for the linear laws; each law's convention under "Contact laws") | 10 |
//! | `contact.e` | grain–grain restitution instead of γ_n (exact formula, m_eff = m/2; only for a law with a closed-form restitution) | — |
//! | `contact.gamma_t` | tangential damping rate γ_t | 0.1 |
//! | `contact.mu` | Coulomb coefficient μ | 1 |
//! | `contact.clip` | clip the normal force at zero | false |
//! | `contact.tangential_guard` | cap friction so it cannot reverse sliding within a step (the `hooke` law only) | true |
//! | `contact.law` | the contact law, by the name it has under "Contact laws" (docs/model.md) | `"hooke"` |
//! | `contact.kappa_t` | tangential spring constant κ_t of a history law (only with one) | 2κ/7 |
//! | `flow.u` | stream speed U | 10 |
//! | `flow.f` | reinsertion u_y uniform in [−fU, fU] | 0.1 |
//! | `flow.boundary_x` | `"reinsert"` or `"periodic"` | `"reinsert"` |
//! | `flow.boundary_y` | the boundary across the flow, one of the values listed under "Boundaries" below the table | `"periodic"` |
//! | `flow.grain_grain` | grain–grain contacts on (false: ideal stream) | true |
//! | `run.dt` | time step Δt | 0.001 |
//! | `run.thermal_steps` | steps before measuring | 20000 |
//! | `run.measure_steps` | measured steps | 50000 |
//! | `run.block` | steps per force block average | 1000 |
//! | `run.field_every` | sample fields and upstream density every this many steps | 10 |
//! | `run.profile_bins` | number of α bins of the angular profiles | 72 |
//! | `run.insert_tries` | random tries to find a free inlet position | 100 |
//! | `run.skin` | Verlet-list skin (d); speed only | 0.5 |
//! | `run.threads` | worker threads inside one run; bit-identical results for any value; pays only with `run.reorder = true` (1.2–1.5× with 2 threads on the 2-core machine for N = 10⁴; slower than 1 without it; docs/performance.md) | 1 |
//! | `run.reorder` | sort grains by cell at each neighbour-list rebuild into one slab per thread (owner computes); changes results in the last bits (sum order), identically for any `run.threads`; same speed as false on one thread | false |
//! | `run.ballistic` | the ballistic scheme: grains that cannot touch anything before the next neighbour-list rebuild are not stepped but advanced in closed form where read; same physics up to rounding, `diagnostics.missed_contacts` checks it; keeps the grains in cell order (sorted at every rebuild; `Simulation::ids` names them); off with `run.reorder = true` (docs/model.md, "Ballistic stepping") | true |
//! | `run.checkpoint_every` | write `checkpoint.bin` (the state, outputs.md "Checkpoints") every this many steps, and when stopped, so that `granlift run --resume` continues bit-identically; 0: only when stopped. The default is a checkpoint every ≈ 30 s of the paper's small system (N = 2500) and ≈ 2 min of the large one (N = 10⁴) on one core; each costs ≈ 45 ms for N = 10⁴ (measured with format 4, 3 MB written and fsynced; format 5 holds ≈ 85 bytes per grain and 24 per field bin, less), < 0.1 % of the run | 1000000 |
//!
//! Which files a run writes (`[output]`), the file formats and the command line's overrides
//! are not the engine's: granlift-runfile holds them beside this configuration. The
//! document form here is serde's (JSON through [`Config::from_json_str`] and
//! [`Config::from_value`], exact with serde_json's `float_roundtrip`).
//!
//! The paper's full study uses `thermal_steps = 100000`, `measure_steps = 1000000`; the
//! defaults are shorter so that a default run takes well under a minute.

use crate::EngineError;
use granlift_geom::{Ellipse, Obstacle as _, Point, Polygon, Rectangle, Shape};
use serde::{Deserialize, Serialize};

/// Boundary along the flow (`flow.boundary_x`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BoundaryX {
    /// Grains leaving at either edge are reinserted at the inlet (the boundary type `Inlet`).
    Reinsert,
    /// Periodic in x (the boundary type `Periodic`).
    Periodic,
}

/// Boundary across the flow (`flow.boundary_y`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BoundaryY {
    /// Periodic in y (the boundary type `Periodic`).
    Periodic,
    /// Flat rigid walls at y = 0 and y = L_Y (same contact law; the boundary type `Walls`).
    Walls,
    /// Open: a grain leaving through y = 0 or y = L_Y is reinserted at the inlet, like one
    /// leaving downstream (the boundary type `Open`). With the ideal stream this is the dilute-stream limit
    /// proper: in a periodic box the grains reflected off the obstacle recirculate across y
    /// and strike it again (see docs/model.md).
    Reinsert,
    /// Specular, frictionless mirrors at y = 0 and y = L_Y acting on the grain centre
    /// (LAMMPS `fix wall/reflect`; the boundary type `Reflect`): no force, no exit.
    Reflect,
}

/// The largest `thermal_steps + measure_steps` (10¹⁵: beyond it a step count loses its
/// exactness as a time `step · Δt`).
pub const MAX_STEPS: u64 = 1_000_000_000_000_000;

/// The memory a configuration may ask for ([`Config::memory_estimate`]): 8 GiB.
pub const MAX_MEMORY: f64 = 8.0 * 1024.0 * 1024.0 * 1024.0;

/// The whole configuration of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    /// Box, grain count and seed.
    pub system: SystemConfig,
    /// The obstacle.
    pub obstacle: ObstacleConfig,
    /// The contact law.
    pub contact: ContactConfig,
    /// Stream and boundaries.
    pub flow: FlowConfig,
    /// Time stepping and sampling.
    pub run: RunConfig,
}

/// `[system]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SystemConfig {
    /// Number of grains N.
    pub n: u64,
    /// Box length along the flow, L_X.
    pub lx: f64,
    /// Box length across the flow, L_Y.
    pub ly: f64,
    /// Seed of the random generator.
    pub seed: u64,
}

impl Default for SystemConfig {
    fn default() -> Self {
        Self {
            n: 2500,
            lx: 100.0,
            ly: 100.0,
            seed: 1,
        }
    }
}

/// `[obstacle]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ObstacleConfig {
    /// Whether the obstacle is present.
    pub enabled: bool,
    /// Its shape.
    pub shape: ObstacleShape,
    /// Major semi-axis a.
    pub a: f64,
    /// Aspect ratio k = b/a.
    pub k: f64,
    /// Tilt φ (radians).
    pub phi: f64,
    /// The polygon's vertices in its own frame (`obstacle.shape = "polygon"` only).
    pub vertices: Option<Vec<[f64; 2]>>,
}

/// Serde's derive, except that `vertices` is left out of a human-readable document when not
/// given (summary.json, and the configuration a checkpoint holds as JSON text, keep their keys
/// for the other shapes); a binary document always has it.
impl Serialize for ObstacleConfig {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let skip = s.is_human_readable() && self.vertices.is_none();
        let mut st = s.serialize_struct("ObstacleConfig", 6 - usize::from(skip))?;
        st.serialize_field("enabled", &self.enabled)?;
        st.serialize_field("shape", &self.shape)?;
        st.serialize_field("a", &self.a)?;
        st.serialize_field("k", &self.k)?;
        st.serialize_field("phi", &self.phi)?;
        if skip {
            st.skip_field("vertices")?;
        } else {
            st.serialize_field("vertices", &self.vertices)?;
        }
        st.end()
    }
}

impl Default for ObstacleConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            shape: ObstacleShape::Ellipse,
            a: 10.0,
            k: 0.8,
            phi: -std::f64::consts::FRAC_PI_4,
            vertices: None,
        }
    }
}

/// `obstacle.shape`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum ObstacleShape {
    /// The paper's tilted ellipse, semi-axes a and b = k·a.
    #[default]
    Ellipse,
    /// A tilted rectangle, half-sides a and b = k·a.
    Rectangle,
    /// A convex polygon, `obstacle.vertices`.
    Polygon,
}

impl ObstacleShape {
    /// Its name in the configuration (`obstacle.shape`).
    pub fn name(self) -> &'static str {
        match self {
            ObstacleShape::Ellipse => "ellipse",
            ObstacleShape::Rectangle => "rectangle",
            ObstacleShape::Polygon => "polygon",
        }
    }

    /// Whether `obstacle.a` and `obstacle.k` describe it (else it ignores them).
    pub fn uses_axes(self) -> bool {
        match self {
            ObstacleShape::Ellipse | ObstacleShape::Rectangle => true,
            ObstacleShape::Polygon => false,
        }
    }

    /// The key that gives its size, named by an error when it does not fit in the box.
    pub fn size_key(self) -> &'static str {
        match self {
            ObstacleShape::Ellipse | ObstacleShape::Rectangle => "obstacle.a",
            ObstacleShape::Polygon => "obstacle.vertices",
        }
    }
}

impl ObstacleConfig {
    /// The shape these keys describe, its centre (the origin of its own frame and of the
    /// polar angle α) at `centre`, whether or not `enabled` is set: the one place where a
    /// configuration becomes a [`Shape`], used by the engine's scene, the command line's plots
    /// and exports and the sweeps. Checks the shape's keys (`obstacle.phi`; for the ellipse
    /// and the rectangle `obstacle.a` and `obstacle.k`, for the polygon `obstacle.vertices`,
    /// given only with it); the error names the key.
    ///
    /// ```
    /// use granlift_engine::config::{ObstacleConfig, ObstacleShape};
    /// use granlift_geom::{Obstacle as _, Point};
    /// let mut o = ObstacleConfig::default();
    /// o.shape = ObstacleShape::Rectangle;
    /// let s = o.shape_at(Point::new(50.0, 50.0)).unwrap();
    /// assert_eq!(s.area(), 4.0 * 10.0 * 8.0);
    /// assert!(s.as_ellipse().is_none());
    /// o.k = 1.5;
    /// assert!(o.shape_at(Point::origin()).unwrap_err().to_string().contains("obstacle.k"));
    /// ```
    pub fn shape_at(&self, centre: Point) -> Result<Shape, EngineError> {
        if !(self.phi.is_finite() && self.phi.abs() <= 1000.0) {
            return Err(invalid(
                "obstacle.phi",
                self.phi,
                "must be finite and within [-1000, 1000] rad (the problem is pi-periodic in phi: reduce it)",
            ));
        }
        if let (Some(v), false) = (&self.vertices, self.shape == ObstacleShape::Polygon) {
            return Err(invalid(
                "obstacle.vertices",
                format!("{v:?}"),
                "applies only with obstacle.shape = \"polygon\"",
            ));
        }
        match self.shape {
            ObstacleShape::Polygon => {
                let v = self.vertices.as_deref().ok_or_else(|| {
                    invalid(
                        "obstacle.vertices",
                        "none",
                        "obstacle.shape = \"polygon\" needs its vertices [[x, y], ...]",
                    )
                })?;
                Polygon::new(v, centre, self.phi)
                    .map(Shape::Polygon)
                    .map_err(|e| invalid("obstacle.vertices", e.value(), e.reason()))
            }
            ObstacleShape::Ellipse | ObstacleShape::Rectangle => {
                positive("obstacle.a", self.a)?;
                if !(self.k.is_finite() && self.k > 0.0 && self.k <= 1.0) {
                    return Err(invalid("obstacle.k", self.k, "must be in (0, 1]"));
                }
                let (a, k, phi) = (self.a, self.k, self.phi);
                Ok(if self.shape == ObstacleShape::Ellipse {
                    Shape::Ellipse(Ellipse::from_aspect(a, k, centre, phi)?)
                } else {
                    Shape::Rectangle(Rectangle::from_aspect(a, k, centre, phi)?)
                })
            }
        }
    }

    /// The value of [`ObstacleShape::size_key`], for an error message.
    fn size_value(&self) -> String {
        match self.shape {
            ObstacleShape::Ellipse | ObstacleShape::Rectangle => self.a.to_string(),
            ObstacleShape::Polygon => format!("{:?}", self.vertices.as_deref().unwrap_or(&[])),
        }
    }
}

/// `[contact]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactConfig {
    /// Spring constant κ.
    pub kappa: f64,
    /// Normal damping rate γ_n; `None` when `e` is given instead.
    pub gamma_n: Option<f64>,
    /// Grain–grain normal restitution, converted to γ_n with the exact formula.
    pub e: Option<f64>,
    /// Tangential damping rate γ_t.
    pub gamma_t: f64,
    /// Coulomb coefficient μ.
    pub mu: f64,
    /// Clip the normal force at zero.
    pub clip: bool,
    /// Limit friction so it cannot reverse the sliding velocity within one step (the
    /// viscous law only).
    pub tangential_guard: bool,
    /// The contact law ([`granlift_contact::laws`]).
    pub law: ContactLawKind,
    /// Tangential spring constant κ_t of a history law ([`ContactLawKind::keeps_history`]);
    /// `None`: 2κ/7, as LAMMPS' `gran/hooke/history` with `Kt = NULL`.
    pub kappa_t: Option<f64>,
}

/// `contact.law`: which contact law the contacts follow (docs/model.md), named in
/// [`granlift_contact::laws`].
pub use granlift_contact::LawKind as ContactLawKind;

impl ContactConfig {
    /// κ_t of a history law (given, or 2κ/7); `None` for a law without tangential spring.
    pub fn kappa_t(&self) -> Option<f64> {
        self.law
            .keeps_history()
            .then(|| self.kappa_t.unwrap_or(2.0 * self.kappa / 7.0))
    }
}

impl Default for ContactConfig {
    fn default() -> Self {
        Self {
            kappa: 50_000.0,
            gamma_n: None,
            e: None,
            gamma_t: 0.1,
            mu: 1.0,
            clip: false,
            tangential_guard: true,
            law: ContactLawKind::Hooke,
            kappa_t: None,
        }
    }
}

/// `[flow]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FlowConfig {
    /// Stream speed U.
    pub u: f64,
    /// Relative spread f of the reinsertion vertical velocity.
    pub f: f64,
    /// Boundary along x.
    pub boundary_x: BoundaryX,
    /// Boundary along y.
    pub boundary_y: BoundaryY,
    /// Grain–grain contacts (false: ideal stream).
    pub grain_grain: bool,
}

impl Default for FlowConfig {
    fn default() -> Self {
        Self {
            u: 10.0,
            f: 0.1,
            boundary_x: BoundaryX::Reinsert,
            boundary_y: BoundaryY::Periodic,
            grain_grain: true,
        }
    }
}

/// `[run]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RunConfig {
    /// Time step Δt.
    pub dt: f64,
    /// Steps before measurement starts.
    pub thermal_steps: u64,
    /// Measured steps.
    pub measure_steps: u64,
    /// Steps per force block.
    pub block: u64,
    /// Sampling interval of fields and upstream density.
    pub field_every: u64,
    /// Number of α bins of the angular profiles.
    pub profile_bins: u64,
    /// Random tries per reinsertion.
    pub insert_tries: u64,
    /// Verlet-list skin (d): pairs closer than d + skin are listed; the list is rebuilt when a
    /// grain has moved skin/2. Changes speed only, not physics (up to summation order).
    pub skin: f64,
    /// Worker threads inside one run (1: serial). Results are bit-identical for any value.
    pub threads: u64,
    /// Sort the grains by cell at every neighbour-list rebuild and give each of the
    /// `threads` threads its own slab of them (owner computes; docs/performance.md). Changes
    /// the results (the order of pair sums), identically for every thread count, so a
    /// 1-thread run with it is the reference for a many-thread run with it.
    pub reorder: bool,
    /// The ballistic scheme: grains that cannot touch anything before the next neighbour-list
    /// rebuild are not stepped but advanced in closed form where read (docs/model.md,
    /// "Ballistic stepping"). Same physics up to rounding; with `reorder = true` every grain
    /// is stepped.
    pub ballistic: bool,
    /// Steps between checkpoints (0: only when the run is stopped).
    pub checkpoint_every: u64,
}

impl Default for RunConfig {
    fn default() -> Self {
        Self {
            dt: 0.001,
            thermal_steps: 20_000,
            measure_steps: 50_000,
            block: 1000,
            field_every: 10,
            profile_bins: 72,
            insert_tries: 100,
            skin: 0.5,
            threads: 1,
            reorder: false,
            ballistic: true,
            checkpoint_every: 1_000_000,
        }
    }
}

/// A type error with the dotted path of the field it is in, e.g. `system.n: invalid type …`.
fn path_error<E: std::fmt::Display>(e: serde_path_to_error::Error<E>) -> EngineError {
    let path = e.path().to_string();
    if path.is_empty() || path == "." {
        EngineError::Parse(e.inner().to_string())
    } else {
        EngineError::Parse(format!("`{path}`: {}", e.inner()))
    }
}

/// A grain–grain contact of two disks (diameter 1, mass 1, disk inertia) for the law's checks.
pub(crate) const GRAIN_GRAIN: granlift_contact::Pair = granlift_contact::Pair {
    m_eff: 0.5,
    r_eff: 0.25,
    inv_m_t: 6.0,
};

/// A grain–obstacle (or wall) contact for the law's checks, the surface taken as flat (the
/// stiffest case: the shortest contact, for the time-step checks); [`Config::grain_obstacle_pair`]
/// has the obstacle's own curvature.
pub(crate) const GRAIN_OBSTACLE: granlift_contact::Pair = granlift_contact::Pair {
    m_eff: 1.0,
    r_eff: 0.5,
    inv_m_t: 3.0,
};

fn invalid(field: &'static str, value: impl ToString, reason: &'static str) -> EngineError {
    EngineError::InvalidConfig {
        field,
        value: value.to_string(),
        reason,
    }
}

fn positive(field: &'static str, v: f64) -> Result<(), EngineError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(field, v, "must be a finite number > 0"))
    }
}

fn non_negative(field: &'static str, v: f64) -> Result<(), EngineError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(invalid(field, v, "must be a finite number >= 0"))
    }
}

impl Config {
    /// The paper's two systems (docs/reproduction.md) with all other keys at their defaults: small
    /// (`large = false`: N = 2500, L_X = L_Y = 100, a = 10) or large (N = 10000, L = 200,
    /// a = 40); the benchmark cases of `granlift bench` and `cargo bench`.
    pub fn paper_system(large: bool) -> Self {
        let mut c = Self::default();
        if large {
            c.system.n = 10_000;
            c.system.lx = 200.0;
            c.system.ly = 200.0;
            c.obstacle.a = 40.0;
        }
        c
    }

    /// A small, short run for examples, doc-tests and first tries (a second or so): 300
    /// grains in a 36 × 30 box past an ellipse with a = 4, 200 thermalisation and 1000
    /// measured steps in blocks of 250, every other key at its default.
    ///
    /// ```
    /// let c = granlift_engine::Config::small();
    /// assert!(c.validate().is_ok());
    /// assert_eq!((c.system.n, c.run.measure_steps), (300, 1000));
    /// ```
    pub fn small() -> Self {
        let mut c = Self::default();
        (c.system.n, c.system.lx, c.system.ly, c.obstacle.a) = (300, 36.0, 30.0, 4.0);
        (c.run.thermal_steps, c.run.measure_steps, c.run.block) = (200, 1_000, 250);
        c
    }

    /// Parses a JSON document.
    pub fn from_json_str(s: &str) -> Result<Self, EngineError> {
        let de = &mut serde_json::Deserializer::from_str(s);
        serde_path_to_error::deserialize(de).map_err(path_error)
    }

    /// Parses a generic document tree (e.g. after applying command-line overrides).
    pub fn from_value(v: serde_json::Value) -> Result<Self, EngineError> {
        serde_path_to_error::deserialize(v).map_err(path_error)
    }

    /// The configuration with the defaults that depend on other keys filled in: `contact.gamma_n`
    /// is set to its value in force when `contact.e` is not given (so that a summary says 10,
    /// not null, for the default), and `contact.kappa_t` to 2κ/7 under the history law.
    pub fn resolved(&self) -> Self {
        let mut c = self.clone();
        if c.contact.e.is_none() && c.contact.gamma_n.is_none() {
            c.contact.gamma_n = Some(10.0);
        }
        c.contact.kappa_t = c.contact.kappa_t();
        c
    }

    /// A grain–obstacle contact for the law's checks at the obstacle's most curved point
    /// (`R_eff = r ρ/(r + ρ)`, ρ its smallest radius of curvature; flat without an obstacle or
    /// for a flat-faced one): where a curvature-dependent law's impact overlaps deepest.
    pub(crate) fn grain_obstacle_pair(&self) -> granlift_contact::Pair {
        let rho = match self.obstacle_shape() {
            Ok(Some(shape)) => shape.min_radius_of_curvature(),
            _ => f64::INFINITY,
        };
        let r = GRAIN_OBSTACLE.r_eff;
        granlift_contact::Pair {
            r_eff: if rho.is_finite() {
                r * rho / (r + rho)
            } else {
                r
            },
            ..GRAIN_OBSTACLE
        }
    }

    /// The contact law of this configuration with its parameters (`contact.*`); an error
    /// names the key whose value the law refuses.
    pub fn law(&self) -> Result<granlift_contact::Law, EngineError> {
        let c = &self.contact;
        let contact = |source| EngineError::Contact {
            field: "contact",
            source,
        };
        let normal =
            granlift_contact::NormalLaw::new(c.kappa, self.gamma_n()?, c.clip).map_err(contact)?;
        let tangential = match c.kappa_t() {
            None => granlift_contact::TangentialLaw::new(c.gamma_t, c.mu),
            Some(kt) => granlift_contact::TangentialLaw::with_spring(c.gamma_t, c.mu, kt),
        }
        .map_err(contact)?;
        granlift_contact::Law::new(c.law, granlift_contact::ContactLaw { normal, tangential })
            .map_err(contact)
    }

    /// The obstacle of this configuration, if `obstacle.enabled`: [`ObstacleConfig::shape_at`]
    /// with the centre at the box centre `(L_X/2, L_Y/2)`, the shape every part of a run
    /// uses.
    pub fn obstacle_shape(&self) -> Result<Option<Shape>, EngineError> {
        let s = &self.system;
        let centre = Point::new(0.5 * s.lx, 0.5 * s.ly);
        self.obstacle
            .enabled
            .then(|| self.obstacle.shape_at(centre))
            .transpose()
    }

    /// The damping rate γ_n in force: given directly, or from the grain–grain restitution `e`
    /// by the exact formula with `m_eff = m/2`; 10 when neither is given.
    pub fn gamma_n(&self) -> Result<f64, EngineError> {
        match (self.contact.gamma_n, self.contact.e) {
            (Some(_), Some(_)) => Err(invalid(
                "contact.e",
                self.contact.e.unwrap_or_default(),
                "give either contact.gamma_n or contact.e, not both",
            )),
            (Some(g), None) => Ok(g),
            (None, Some(e)) => self
                .contact
                .law
                .gamma_n_for(e, self.contact.kappa, 0.5, self.contact.clip)
                .map_err(|source| EngineError::Contact {
                    field: "contact.e",
                    source,
                })?
                .ok_or_else(|| {
                    invalid(
                        "contact.e",
                        e,
                        "has no closed form to give gamma_n under this contact.law: give contact.gamma_n instead",
                    )
                }),
            (None, None) => Ok(10.0),
        }
    }

    /// Checks every value; the error names the offending field.
    pub fn validate(&self) -> Result<(), EngineError> {
        let s = &self.system;
        if s.n < 1 {
            return Err(invalid("system.n", s.n, "must be >= 1"));
        }
        positive("system.lx", s.lx)?;
        positive("system.ly", s.ly)?;
        if s.lx < 3.0 {
            return Err(invalid("system.lx", s.lx, "must be >= 3 grain diameters"));
        }
        if s.ly < 3.0 {
            return Err(invalid("system.ly", s.ly, "must be >= 3 grain diameters"));
        }
        if s.lx * s.ly > 1e10 {
            return Err(invalid(
                "system.lx",
                s.lx,
                "box area above 1e10 d² is not supported",
            ));
        }
        // The obstacle's own checks ([`ObstacleConfig::shape_at`]), then: its circumscribed
        // circle plus a grain must fit inside the box.
        let obstacle = self.obstacle_shape()?;
        if let Some(shape) = &obstacle {
            let o = &self.obstacle;
            let r = shape.circumradius() + 0.5;
            if 2.0 * r >= s.lx {
                return Err(invalid(
                    o.shape.size_key(),
                    o.size_value(),
                    "the obstacle does not fit in the box along x (its circumscribed circle plus d, 2a + d for the ellipse, must be below lx)",
                ));
            }
            if 2.0 * r >= s.ly {
                return Err(invalid(
                    o.shape.size_key(),
                    o.size_value(),
                    "the obstacle does not fit in the box along y (its circumscribed circle plus d, 2a + d for the ellipse, must be below ly)",
                ));
            }
        }
        let c = &self.contact;
        positive("contact.kappa", c.kappa)?;
        if let Some(g) = c.gamma_n {
            non_negative("contact.gamma_n", g)?;
        }
        if let Some(e) = c.e {
            if !(e.is_finite() && e > 0.0 && e <= 1.0) {
                return Err(invalid("contact.e", e, "must be in (0, 1]"));
            }
        }
        let g = self.gamma_n()?;
        non_negative("contact.gamma_t", c.gamma_t)?;
        non_negative("contact.mu", c.mu)?;
        if let Some(kt) = c.kappa_t {
            if !c.law.keeps_history() {
                return Err(invalid(
                    "contact.kappa_t",
                    kt,
                    "applies only with a contact.law that has a tangential spring (a history law)",
                ));
            }
            positive("contact.kappa_t", kt)?;
        }
        let law = self.law()?;
        let texts = law.texts();
        // Against a fixed body m_eff = m = 1: the dashpot must stay underdamped there too.
        let at_u = |pair| law.resolution(&pair, self.flow.u);
        if let Some(crit) = at_u(GRAIN_OBSTACLE).critical_gamma_n {
            if g >= crit {
                return Err(invalid("contact.gamma_n", g, texts.critical_reason));
            }
        }
        let f = &self.flow;
        if !(f.u.is_finite() && f.u > 0.0) {
            return Err(invalid(
                "flow.u",
                f.u,
                "must be a finite number > 0 (the stream moves along +x, docs/conventions.md)",
            ));
        }
        non_negative("flow.f", f.f)?;
        let r = &self.run;
        positive("run.dt", r.dt)?;
        // At least four steps per undamped contact at the stream speed, grain–grain or
        // grain–obstacle, whichever is shorter (the linear laws: grain–grain, ω₀ = √(2κ/m); the
        // paper's Δt = 0.001 gives ten).
        let t_c = at_u(GRAIN_GRAIN)
            .contact_time
            .min(at_u(GRAIN_OBSTACLE).contact_time);
        if r.dt > t_c / 4.0 {
            return Err(invalid("run.dt", r.dt, texts.dt_reason));
        }
        if r.measure_steps < 1 {
            return Err(invalid(
                "run.measure_steps",
                r.measure_steps,
                "must be >= 1",
            ));
        }
        if r.thermal_steps
            .checked_add(r.measure_steps)
            .is_none_or(|t| t > MAX_STEPS)
        {
            return Err(invalid(
                "run.measure_steps",
                r.measure_steps,
                "thermal_steps + measure_steps must be at most 10^15",
            ));
        }
        if r.block < 1 {
            return Err(invalid("run.block", r.block, "must be >= 1"));
        }
        if r.block > r.measure_steps {
            return Err(invalid(
                "run.block",
                r.block,
                "is longer than run.measure_steps: no complete block would be measured",
            ));
        }
        if r.field_every < 1 {
            return Err(invalid("run.field_every", r.field_every, "must be >= 1"));
        }
        if r.field_every > r.measure_steps {
            return Err(invalid(
                "run.field_every",
                r.field_every,
                "is longer than run.measure_steps: no field or upstream sample would be taken",
            ));
        }
        if !(1..=100_000).contains(&r.profile_bins) {
            return Err(invalid(
                "run.profile_bins",
                r.profile_bins,
                "must be in 1..=100000",
            ));
        }
        if !(r.skin.is_finite() && r.skin > 0.0 && r.skin <= 5.0) {
            return Err(invalid("run.skin", r.skin, "must be in (0, 5]"));
        }
        if s.lx < 2.0 * (1.0 + r.skin) + 1.0 || s.ly < 2.0 * (1.0 + r.skin) + 1.0 {
            return Err(invalid(
                "run.skin",
                r.skin,
                "the box must be wider than 2 (d + skin) + d",
            ));
        }
        if !(1..=256).contains(&r.threads) {
            return Err(invalid("run.threads", r.threads, "must be in 1..=256"));
        }
        if r.insert_tries < 1 {
            return Err(invalid("run.insert_tries", r.insert_tries, "must be >= 1"));
        }
        // Area fraction: refuse what random sequential placement cannot reach. The free area
        // is the box less the disk that placement keeps grain centres out of, the obstacle's
        // circumscribed circle enlarged by d/2 (scene::boundaries).
        let free = s.lx * s.ly
            - obstacle.as_ref().map_or(0.0, |o| {
                std::f64::consts::PI * (o.circumradius() + 0.5).powi(2)
            });
        let nu = s.n as f64 * std::f64::consts::PI * 0.25 / free;
        if nu > 0.5 {
            return Err(invalid(
                "system.n",
                s.n,
                "too many grains to place without overlap (area fraction above 0.5)",
            ));
        }
        let bytes = self.memory_estimate();
        if bytes > MAX_MEMORY {
            return Err(EngineError::InvalidConfig {
                field: "system.lx",
                value: format!("{} (with system.ly = {}, system.n = {})", s.lx, s.ly, s.n),
                reason: "the run would need more than 8 GiB (cell lists and field bins grow with the box area): shrink the box",
            });
        }
        Ok(())
    }

    /// An upper estimate of the memory a run of this configuration needs, in bytes: the
    /// grains' arrays and neighbour pairs, the two cell lists over the box and the field bins
    /// (see [`MAX_MEMORY`]).
    pub fn memory_estimate(&self) -> f64 {
        let s = &self.system;
        let n = s.n as f64;
        let area = s.lx * s.ly;
        let grains = n * (14.0 * 8.0 + 6.0 * 4.0 + 6.0 * 8.0);
        let cells = 2.0 * 4.0 * (area + 2.0 * (s.lx + s.ly) + 1.0);
        let bins = 3.0 * 8.0 * (s.lx.floor().max(1.0) * s.ly.floor().max(1.0));
        let profiles = 7.0 * 8.0 * self.run.profile_bins as f64;
        grains + cells + bins + profiles
    }
}
