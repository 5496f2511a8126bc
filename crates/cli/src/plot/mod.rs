//! Plots, drawn with `plotters` into SVG or PNG by the file's extension.
//!
//! - [`chart`]: x–y charts of series with error bars (lift versus φ, profiles versus α, force
//!   time series, the theory curves, log–log fits).
//! - [`style`]: the one style of every chart: palette, markers, dash patterns, error bars.
//! - [`map`]: spatial plots in the box's own coordinates (d), square bins kept square: a field
//!   over its bins with a colour bar and optional velocity arrows, and the grains of a
//!   snapshot; the obstacle outline and its points A, B, C, D on both.
//!
//! Every figure is a [`Figure`], drawn by the same code for both formats. Text is set in
//! DejaVu Sans, embedded in the binary (crate `dejavu`) so that a PNG renders the same on a
//! machine without fonts. Files are written atomically.

pub mod chart;
pub mod map;
pub mod style;

use anyhow::{anyhow, bail, Context};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Something that draws itself on a plotters drawing area of either backend.
pub trait Figure {
    /// Size in pixels (the SVG's too).
    fn size(&self) -> (u32, u32);
    /// Draws the figure on `root` (already filled white).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()>;
}

/// A plotters error as an `anyhow` one (plotters' error types borrow their backend's).
pub fn pe<T, E: std::fmt::Debug>(r: Result<T, E>) -> anyhow::Result<T> {
    r.map_err(|e| anyhow!("drawing failed: {e:?}"))
}

/// Registers the embedded font once for plotters' `sans-serif` family.
fn fonts() -> anyhow::Result<()> {
    static DONE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    let ok = *DONE.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
            .is_ok()
            && plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold())
                .is_ok()
    });
    if !ok {
        bail!("the embedded DejaVu Sans font could not be loaded");
    }
    Ok(())
}

/// The figure as SVG text.
pub fn svg(fig: &impl Figure) -> anyhow::Result<String> {
    fonts()?;
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, fig.size()).into_drawing_area();
        pe(root.fill(&WHITE))?;
        fig.draw(&root)?;
        pe(root.present())?;
    }
    Ok(s)
}

/// The figure as PNG bytes.
pub fn png(fig: &impl Figure) -> anyhow::Result<Vec<u8>> {
    fonts()?;
    let (w, h) = fig.size();
    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        pe(root.fill(&WHITE))?;
        fig.draw(&root)?;
        pe(root.present())?;
    }
    let mut out = Vec::new();
    {
        let mut enc = ::png::Encoder::new(&mut out, w, h);
        enc.set_color(::png::ColorType::Rgb);
        enc.set_depth(::png::BitDepth::Eight);
        let mut w = enc.write_header().context("encoding PNG")?;
        w.write_image_data(&rgb).context("encoding PNG")?;
    }
    Ok(out)
}

/// Writes the figure to `path`, SVG or PNG by its extension, atomically; an existing file is
/// refused unless `force`.
pub fn save(fig: &impl Figure, path: &Path, force: bool) -> anyhow::Result<()> {
    if path.exists() && !force {
        bail!("{} exists (--force replaces it)", path.display());
    }
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    let bytes = match ext.as_deref() {
        Some("svg") => svg(fig)?.into_bytes(),
        Some("png") => png(fig)?,
        _ => bail!(
            "{}: the plot's format follows the extension, .svg or .png",
            path.display()
        ),
    };
    if let Some(dir) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    crate::files::write_atomic(path, &bytes)
}

/// Writes `stem.svg` and `stem.png` (the extensions appended, so that a stem with a dot,
/// `coll_ang_prof_k0.8`, keeps it).
pub fn save_both(fig: &impl Figure, stem: &Path, force: bool) -> anyhow::Result<()> {
    let with = |ext: &str| {
        let mut s = stem.as_os_str().to_owned();
        s.push(ext);
        std::path::PathBuf::from(s)
    };
    save(fig, &with(".svg"), force)?;
    save(fig, &with(".png"), force)
}

/// A caption font of `size` pixels.
pub fn font(size: u32) -> TextStyle<'static> {
    ("sans-serif", size).into_font().color(&BLACK)
}
