//! Particle and field files that ParaView and OVITO open (docs/outputs.md, "Opening the
//! files in ParaView and OVITO").
//!
//! - VTK XML PolyData (`.vtp`): one vertex per grain at `(x, y, 0)`, with point data
//!   `velocity` (3 components, z = 0), `omega`, `radius` and `id`; the obstacle outline as a
//!   closed polyline. ASCII, inline: every number in the shortest decimal that reads back to
//!   the same `f64`.
//! - A `.pvd` collection lists the frames with their times (step · Δt), so ParaView plays
//!   them as a time series.
//! - Extended XYZ (`.xyz`): a frame is `N`, a comment line
//!   `Lattice="L_X 0 0 0 L_Y 0 0 0 1" Properties=species:S:1:pos:R:3:velo:R:3:omega:R:1:radius:R:1:id:I:1 Time=T Step=S pbc="X Y F"`
//!   and one line per grain (species `X`, the dummy element readers such as ASE accept).
//! - VTK XML ImageData (`fields.vti`): the density and velocity fields as cell data on the
//!   bins of `fields.csv`; bins no grain visited have no mean velocity, written as NaN.
//!
//! Written by hand: the formats are a few lines of XML or text, and the crates that write
//! them (vtkio, extxyz) bring far more than they would be used for.

use crate::files::write_atomic;
use anyhow::Context;
use granlift_engine::config::{BoundaryX, BoundaryY};
use granlift_engine::{Fields, RADIUS};
use granlift_engine::{Particles, Simulation};
use granlift_geom::{Obstacle as _, Shape};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// Points on the obstacle outline in `obstacle.vtp`.
const OUTLINE_POINTS: usize = 360;

/// The grains as VTK PolyData (`p` in identity order, full-step velocities).
pub fn particles_vtp(p: &Particles) -> String {
    let n = p.len();
    let mut s = String::with_capacity(n * 120 + 1024);
    let _ = write!(
        s,
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<PolyData>\n<Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n<PointData Scalars=\"radius\" Vectors=\"velocity\">\n"
    );
    s += "<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for i in 0..n {
        let _ = writeln!(s, "{} {} 0", p.vx[i], p.vy[i]);
    }
    s += "</DataArray>\n<DataArray type=\"Float64\" Name=\"omega\" format=\"ascii\">\n";
    for w in &p.omega {
        let _ = writeln!(s, "{w}");
    }
    s += "</DataArray>\n<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
    for _ in 0..n {
        let _ = writeln!(s, "{RADIUS}");
    }
    s += "</DataArray>\n<DataArray type=\"Int64\" Name=\"id\" format=\"ascii\">\n";
    for i in 0..n {
        let _ = writeln!(s, "{i}");
    }
    s += "</DataArray>\n</PointData>\n<Points>\n<DataArray type=\"Float64\" Name=\"position\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for i in 0..n {
        let _ = writeln!(s, "{} {} 0", p.x[i], p.y[i]);
    }
    s += "</DataArray>\n</Points>\n<Verts>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for i in 0..n {
        let _ = writeln!(s, "{i}");
    }
    s += "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for i in 1..=n {
        let _ = writeln!(s, "{i}");
    }
    s += "</DataArray>\n</Verts>\n</Piece>\n</PolyData>\n</VTKFile>\n";
    s
}

/// The obstacle's outline as a closed VTK polyline.
pub fn outline_vtp(e: &Shape) -> String {
    let points = outline(e, OUTLINE_POINTS);
    let m = points.len();
    let mut s = format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<PolyData>\n<Piece NumberOfPoints=\"{m}\" NumberOfVerts=\"0\" NumberOfLines=\"1\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n<Points>\n<DataArray type=\"Float64\" Name=\"position\" NumberOfComponents=\"3\" format=\"ascii\">\n"
    );
    for (x, y) in points {
        let _ = writeln!(s, "{x} {y} 0");
    }
    s += "</DataArray>\n</Points>\n<Lines>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for i in 0..m {
        let _ = write!(s, "{i} ");
    }
    s += "0\n</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    let _ = writeln!(s, "{}", m + 1);
    s += "</DataArray>\n</Lines>\n</Piece>\n</PolyData>\n</VTKFile>\n";
    s
}

/// `m` points around the obstacle, counter-clockwise (for the ellipse, from the end of its
/// major axis).
pub fn outline(e: &Shape, m: usize) -> Vec<(f64, f64)> {
    e.outline(m).into_iter().map(|p| (p.x, p.y)).collect()
}

/// A ParaView collection of `(time, file)` entries.
pub fn pvd(entries: &[(f64, String)]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n<Collection>\n",
    );
    for (t, f) in entries {
        let _ = writeln!(
            s,
            "<DataSet timestep=\"{t}\" group=\"\" part=\"0\" file=\"{f}\"/>"
        );
    }
    s += "</Collection>\n</VTKFile>\n";
    s
}

/// One extended-XYZ frame of the grains (`p` in identity order, full-step velocities).
pub fn xyz_frame(sim: &Simulation, p: &Particles) -> String {
    let c = sim.config();
    let flag = |b: bool| if b { "T" } else { "F" };
    let mut s = String::with_capacity(p.len() * 110 + 256);
    let _ = writeln!(s, "{}", p.len());
    let _ = writeln!(
        s,
        "Lattice=\"{} 0 0 0 {} 0 0 0 1\" Properties=species:S:1:pos:R:3:velo:R:3:omega:R:1:radius:R:1:id:I:1 Time={} Step={} pbc=\"{} {} F\"",
        c.system.lx,
        c.system.ly,
        sim.steps() as f64 * c.run.dt,
        sim.steps(),
        flag(c.flow.boundary_x == BoundaryX::Periodic),
        flag(c.flow.boundary_y == BoundaryY::Periodic),
    );
    for i in 0..p.len() {
        let _ = writeln!(
            s,
            "X {} {} 0 {} {} 0 {} {RADIUS} {i}",
            p.x[i], p.y[i], p.vx[i], p.vy[i], p.omega[i]
        );
    }
    s
}

/// The fields as VTK ImageData: cell data `number_density`, `area_fraction`, `velocity`
/// (mean, 3 components; NaN where no grain was seen) and `samples` of grains seen, on the
/// `nx × ny` bins of side `wx × wy` from the origin.
pub fn fields_vti(f: &Fields) -> String {
    let (nx, ny) = (f.nx, f.ny);
    let samples = f.samples.max(1) as f64;
    let area = f.wx * f.wy;
    let mut s = format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<ImageData WholeExtent=\"0 {nx} 0 {ny} 0 0\" Origin=\"0 0 0\" Spacing=\"{} {} 1\">\n<Piece Extent=\"0 {nx} 0 {ny} 0 0\">\n<CellData Scalars=\"number_density\" Vectors=\"velocity\">\n",
        f.wx, f.wy
    );
    s += "<DataArray type=\"Float64\" Name=\"number_density\" format=\"ascii\">\n";
    for c in &f.count {
        let _ = writeln!(s, "{}", c / samples / area);
    }
    s += "</DataArray>\n<DataArray type=\"Float64\" Name=\"area_fraction\" format=\"ascii\">\n";
    for c in &f.count {
        let _ = writeln!(
            s,
            "{}",
            c / samples / area * std::f64::consts::PI * RADIUS * RADIUS
        );
    }
    s += "</DataArray>\n<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for b in 0..nx * ny {
        let n = f.count[b];
        if n > 0.0 {
            let _ = writeln!(s, "{} {} 0", f.sum_vx[b] / n, f.sum_vy[b] / n);
        } else {
            s += "nan nan 0\n";
        }
    }
    s += "</DataArray>\n<DataArray type=\"Float64\" Name=\"grains_seen\" format=\"ascii\">\n";
    for c in &f.count {
        let _ = writeln!(s, "{c}");
    }
    s += "</DataArray>\n</CellData>\n</Piece>\n</ImageData>\n</VTKFile>\n";
    s
}

/// Writes the frames of a run into its (partial) output directory as the run goes:
/// `obstacle.vtp` once, then per frame `frames/STEP.vtp`, a new `frames.pvd` and one more
/// frame appended to `frames.xyz`.
pub struct FrameWriter {
    dir: PathBuf,
    width: usize,
    entries: Vec<(f64, String)>,
    xyz: std::fs::File,
    xyz_len: u64,
}

impl FrameWriter {
    /// Starts the frames of `sim` in `dir` (step numbers in file names padded to the digits of
    /// the run's last step, at least 6).
    pub fn new(dir: &Path, sim: &Simulation) -> anyhow::Result<Self> {
        std::fs::create_dir_all(dir.join("frames"))
            .with_context(|| format!("cannot create {}", dir.join("frames").display()))?;
        if let Some(e) = sim.obstacle_shape() {
            write_atomic(&dir.join("obstacle.vtp"), outline_vtp(e).as_bytes())?;
        }
        let xyz = std::fs::File::create(dir.join("frames.xyz"))
            .with_context(|| format!("cannot create {}", dir.join("frames.xyz").display()))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            width: Self::width(sim),
            entries: Vec::new(),
            xyz,
            xyz_len: 0,
        })
    }

    /// Takes the frames of a resumed run up where its checkpoint left them: the frames listed
    /// then, `frames.xyz` cut back to its length then (frames written after the checkpoint are
    /// written again, identically).
    pub fn resume(
        dir: &Path,
        sim: &Simulation,
        entries: Vec<(f64, String)>,
        xyz_len: u64,
    ) -> anyhow::Result<Self> {
        use std::io::{Seek, SeekFrom};
        let path = dir.join("frames.xyz");
        let mut xyz = std::fs::OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .with_context(|| format!("cannot open {}", path.display()))?;
        xyz.set_len(xyz_len)
            .and_then(|()| xyz.seek(SeekFrom::Start(xyz_len)).map(|_| ()))
            .with_context(|| format!("cannot cut {} back", path.display()))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            width: Self::width(sim),
            entries,
            xyz,
            xyz_len,
        })
    }

    fn width(sim: &Simulation) -> usize {
        let r = &sim.config().run;
        (r.thermal_steps + r.measure_steps).to_string().len().max(6)
    }

    /// The frames written so far and the length of `frames.xyz` (for a checkpoint).
    pub fn position(&self) -> (Vec<(f64, String)>, u64) {
        (self.entries.clone(), self.xyz_len)
    }

    /// Writes the current state as the next frame, unless the last frame is of this step
    /// already: a run resumed from a checkpoint taken at the step of a frame (step 0, where
    /// the frame and the checkpoint are both due before the first step) calls the frame hook
    /// at that step again, and the frame must not appear twice.
    pub fn write(&mut self, sim: &Simulation) -> anyhow::Result<()> {
        let name = format!("frames/{:0w$}.vtp", sim.steps(), w = self.width);
        if self.entries.last().is_some_and(|(_, last)| *last == name) {
            return Ok(());
        }
        let p = sim.full_step_state();
        write_atomic(&self.dir.join(&name), particles_vtp(&p).as_bytes())?;
        self.entries
            .push((sim.steps() as f64 * sim.config().run.dt, name));
        write_atomic(&self.dir.join("frames.pvd"), pvd(&self.entries).as_bytes())?;
        let frame = xyz_frame(sim, &p);
        self.xyz
            .write_all(frame.as_bytes())
            .with_context(|| format!("cannot write {}", self.dir.join("frames.xyz").display()))?;
        self.xyz_len += frame.len() as u64;
        Ok(())
    }

    /// Flushes `frames.xyz` to disk.
    pub fn sync(&self) -> anyhow::Result<()> {
        self.xyz
            .sync_all()
            .with_context(|| format!("cannot write {}", self.dir.join("frames.xyz").display()))
    }

    /// Flushes `frames.xyz` to disk, at the end.
    pub fn finish(self) -> anyhow::Result<()> {
        self.sync()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use granlift_geom::Point;

    /// A frame hook called twice at one step — as a run resumed from its step-0 checkpoint
    /// does — writes one frame, in a fresh writer and in a resumed one.
    #[test]
    fn a_step_gets_one_frame_even_when_resumed_at_it() {
        let dir = tempfile::tempdir().unwrap();
        let mut cfg = granlift_engine::Config::default();
        (cfg.system.n, cfg.system.lx, cfg.system.ly, cfg.obstacle.a) = (50, 20.0, 20.0, 2.0);
        let mut sim = Simulation::new(cfg).unwrap();
        let mut w = FrameWriter::new(dir.path(), &sim).unwrap();
        w.write(&sim).unwrap();
        let (entries, len) = w.position();
        w.write(&sim).unwrap();
        assert_eq!(
            w.position(),
            (entries.clone(), len),
            "second write at the same step"
        );
        drop(w);
        let mut w = FrameWriter::resume(dir.path(), &sim, entries, len).unwrap();
        w.write(&sim).unwrap();
        sim.advance(10, &mut |_| {}).unwrap();
        w.write(&sim).unwrap();
        w.finish().unwrap();
        let xyz = std::fs::read_to_string(dir.path().join("frames.xyz")).unwrap();
        let steps: Vec<&str> = xyz
            .lines()
            .filter_map(|l| l.split("Step=").nth(1))
            .map(|s| s.split(' ').next().unwrap())
            .collect();
        assert_eq!(steps, ["0", "10"]);
        let pvd = std::fs::read_to_string(dir.path().join("frames.pvd")).unwrap();
        assert_eq!(pvd.matches("<DataSet").count(), 2);
    }

    #[test]
    fn outline_lies_on_the_ellipse_and_files_are_well_formed() {
        let e =
            granlift_geom::Ellipse::from_aspect(10.0, 0.5, Point::new(50.0, 40.0), -0.7).unwrap();
        for (x, y) in outline(&Shape::Ellipse(e), 50) {
            let d = e.closest_point(Point::new(x, y)).distance;
            assert!(d.abs() < 1e-9, "{d}");
        }
        let p = Particles::zeroed(3);
        let v = particles_vtp(&p);
        assert_eq!(
            v.matches("<DataArray").count(),
            v.matches("</DataArray>").count()
        );
        assert!(v.contains("NumberOfPoints=\"3\""));
        assert!(pvd(&[(0.5, "frames/000010.vtp".into())]).contains("timestep=\"0.5\""));
    }
}
