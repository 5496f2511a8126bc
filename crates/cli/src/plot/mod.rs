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
    encode_png(&rgb, w, h)
}

/// Encodes RGB pixels as PNG, losslessly: with a palette when the image has at most 256
/// colours (a chart's usually has), as RGB otherwise; best compression, adaptive filters.
fn encode_png(rgb: &[u8], w: u32, h: u32) -> anyhow::Result<Vec<u8>> {
    let mut colours: Vec<[u8; 3]> = Vec::new();
    let mut index = std::collections::BTreeMap::new();
    let mut indexed = Vec::with_capacity(rgb.len() / 3);
    for p in rgb.chunks_exact(3) {
        let c = [p[0], p[1], p[2]];
        let i = *index.entry(c).or_insert_with(|| {
            colours.push(c);
            colours.len() - 1
        });
        if colours.len() > 256 {
            break;
        }
        indexed.push(i as u8);
    }
    let mut out = Vec::new();
    {
        let mut enc = ::png::Encoder::new(&mut out, w, h);
        enc.set_depth(::png::BitDepth::Eight);
        enc.set_compression(::png::Compression::Best);
        enc.set_adaptive_filter(::png::AdaptiveFilterType::Adaptive);
        let data: &[u8] = if colours.len() <= 256 {
            enc.set_color(::png::ColorType::Indexed);
            enc.set_palette(colours.concat());
            &indexed
        } else {
            enc.set_color(::png::ColorType::Rgb);
            rgb
        };
        let mut w = enc.write_header().context("encoding PNG")?;
        w.write_image_data(data).context("encoding PNG")?;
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

#[cfg(test)]
mod tests {
    /// Decodes a PNG to RGB.
    fn decode(bytes: &[u8]) -> (::png::ColorType, Vec<u8>) {
        let mut dec = ::png::Decoder::new(std::io::Cursor::new(bytes));
        dec.set_transformations(::png::Transformations::EXPAND);
        let mut r = dec.read_info().unwrap();
        let stored = r.info().color_type;
        let mut buf = vec![0; r.output_buffer_size()];
        let info = r.next_frame(&mut buf).unwrap();
        buf.truncate(info.buffer_size());
        (stored, buf)
    }

    /// Few colours: a palette image; many: RGB; the pixels come back unchanged either way.
    #[test]
    fn png_encoding_is_lossless() {
        let (w, h) = (20u32, 20u32);
        let few: Vec<u8> = (0..w * h)
            .flat_map(|i| [(i % 3) as u8 * 80, 7, 200])
            .collect();
        let (t, back) = decode(&super::encode_png(&few, w, h).unwrap());
        assert_eq!((t, back), (::png::ColorType::Indexed, few));
        let many: Vec<u8> = (0..w * h)
            .flat_map(|i| [i as u8, (i / 256) as u8, 9])
            .collect();
        let (t, back) = decode(&super::encode_png(&many, w, h).unwrap());
        assert_eq!((t, back), (::png::ColorType::Rgb, many));
    }
}
