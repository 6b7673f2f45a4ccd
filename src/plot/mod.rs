//! PNG figures for `sph1d`: shock-tube profiles ([`plot_profiles`]) and the
//! accuracy/cost figure of a parameter sweep ([`plot_sweep`]).
//!
//! This module holds what both figures share: the input types ([`Profile`],
//! [`SweepSeries`]), [`PlotError`], the embedded font, text sizes, the title line and
//! the rendering of a figure into a PNG file. [`axes`] provides the axes (ranges,
//! ticks, tick labels) and the fitting of text into a width, [`markers`] the sweep's
//! point markers, [`profile`] draws the 2×2 profile figure and [`sweep`] the Pareto
//! figure. The public items are re-exported here, so `sph1d::plot::plot_profiles` and
//! the like keep their paths.
//!
//! Everything is drawn with `plotters` on its pure-Rust bitmap backend. Text
//! uses a DejaVu Sans subset embedded in the binary (`data/fonts/`), so no
//! system font, fontconfig or C graphics library is needed at build or run
//! time.
//!
//! Both entry points validate their input and return a [`PlotError`] instead
//! of panicking: mismatched lengths, empty data, data with no finite values
//! (or, on logarithmic axes, no positive values) and I/O failures are all
//! reported with the name of the offending array or path. Individual
//! non-finite (and, on log axes, non-positive) points are skipped. Files are
//! written atomically ([`crate::atomic`]): the image is rendered in memory, encoded
//! as PNG and written to a temporary file in the destination folder that is then
//! renamed over the destination.

pub mod axes;
pub mod markers;
pub mod profile;
pub mod sweep;

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use image::codecs::png::PngEncoder;
use image::{ColorType, ImageEncoder};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::register_font;

use crate::atomic::{self, AtomicWriteError};
use axes::{fit_text, text_top};

pub use profile::plot_profiles;
pub use sweep::plot_sweep;

/// The embedded font: a Latin/Greek/symbols subset of DejaVu Sans
/// (Bitstream Vera licence + Arev licence, see `DejaVuSans-LICENSE.txt`).
static FONT_BYTES: &[u8] = include_bytes!("../../data/fonts/DejaVuSans-subset.ttf");

const TITLE_PX: f64 = 40.0;
const AXIS_DESC_PX: f64 = 30.0;
const TICK_PX: f64 = 25.0;
const LEGEND_PX: f64 = 27.0;
const ANNOTATION_PX: f64 = 20.0;
const CAPTION_PX: f64 = 30.0;

const GRID_BOLD: RGBColor = RGBColor(205, 205, 205);
const GRID_LIGHT: RGBColor = RGBColor(242, 242, 242);

/// Errors returned by the plotting functions.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlotError {
    /// A field of a [`Profile`] does not have as many values as its `x`.
    #[error("{profile} profile: `{field}` has {found} values but `x` has {expected}")]
    LengthMismatch {
        /// Which profile (`"particles"` or `"exact"`).
        profile: &'static str,
        /// Name of the offending field.
        field: &'static str,
        /// Length of `x`.
        expected: usize,
        /// Length of the offending field.
        found: usize,
    },
    /// There is nothing to plot at all.
    #[error("{what}: no data points")]
    Empty {
        /// What was empty.
        what: String,
    },
    /// Every value (or every `(x, y)` pair) is NaN or infinite.
    #[error("{what}: none of the {count} points is finite")]
    NoFiniteData {
        /// What was being plotted.
        what: String,
        /// Number of points that were examined.
        count: usize,
    },
    /// No point is both finite and strictly positive, as logarithmic axes need.
    #[error("{what}: none of the {count} points is finite and positive (needed on log axes)")]
    NoPositiveData {
        /// What was being plotted.
        what: String,
        /// Number of points that were examined.
        count: usize,
    },
    /// The data span a range that cannot be mapped to an axis (e.g. overflow).
    #[error("{what}: data range [{min}, {max}] cannot be drawn on an axis")]
    BadRange {
        /// What was being plotted.
        what: String,
        /// Smallest finite value.
        min: f64,
        /// Largest finite value.
        max: f64,
    },
    /// Creating, writing or renaming a file failed.
    #[error("cannot {action} `{}`: {source}", path.display())]
    Io {
        /// What was being attempted.
        action: &'static str,
        /// The file concerned.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The drawing library reported an error (or panicked) while rendering.
    #[error("rendering `{}` failed: {message}", path.display())]
    Render {
        /// The destination image.
        path: PathBuf,
        /// The library's message.
        message: String,
    },
    /// The embedded font could not be parsed (a build problem, not a data problem).
    #[error("the embedded font could not be loaded")]
    Font,
    /// A Pareto-front index given to [`plot_sweep`] names no point of the series.
    #[error(
        "sweep: the Pareto front names point {point} of series {series}, which does not exist"
    )]
    FrontOutOfRange {
        /// Index of the series.
        series: usize,
        /// Index of the point within the series.
        point: usize,
    },
}

impl From<AtomicWriteError> for PlotError {
    fn from(error: AtomicWriteError) -> Self {
        let (action, path, source) = match error {
            AtomicWriteError::CreateTemporary { folder, source, .. } => {
                ("create a temporary file in", folder, source)
            }
            AtomicWriteError::Write { path, source } => ("write", path, source),
            AtomicWriteError::Persist { path, source } => {
                ("move the rendered image to", path, source)
            }
        };
        PlotError::Io {
            action,
            path,
            source,
        }
    }
}

/// How physical quantities are labelled and scaled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Units {
    /// Plot code values as they are, labelled "code units".
    #[default]
    Code,
    /// Pressure ×1e5 shown in Pa and specific internal energy ×1e5 shown in
    /// J/kg; density and velocity are plotted unscaled and labelled so.
    Si,
}

/// One snapshot of the flow along the tube: all slices must have the length of `x`.
#[derive(Debug, Clone, Copy)]
pub struct Profile<'a> {
    /// Position of each sample (particle or grid point).
    pub x: &'a [f64],
    /// Mass density ρ.
    pub density: &'a [f64],
    /// Velocity v.
    pub velocity: &'a [f64],
    /// Pressure p.
    pub pressure: &'a [f64],
    /// Specific internal energy u.
    pub specific_energy: &'a [f64],
}

/// One run of a parameter sweep: its cost and its density error.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPoint {
    /// Wall-clock time of the run in seconds.
    pub wall_seconds: f64,
    /// L1 error of the density against the exact solution.
    pub l1_density: f64,
    /// Short description of the run, e.g. `"N=3600 k=8"`; shown next to Pareto-front points.
    pub label: String,
}

/// A family of sweep runs sharing one configuration, drawn with one colour and marker.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSeries {
    /// Legend entry, e.g. `"cubic-spline / grid"`.
    pub name: String,
    /// The runs of this family.
    pub points: Vec<SweepPoint>,
}

/// A whole figure or a part of it, in pixel coordinates.
type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// What the drawing closures return: plotters' error rendered as text.
type DrawResult = Result<(), String>;

fn to_msg<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

fn font(px: f64) -> TextStyle<'static> {
    TextStyle::from((FontFamily::SansSerif, px))
}

/// Registers the embedded font once per process.
fn ensure_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED
        .get_or_init(|| register_font("sans-serif", FontStyle::Normal, FONT_BYTES).is_ok());
    if ok {
        Ok(())
    } else {
        Err(PlotError::Font)
    }
}

/// Renders a `size` figure with `draw` in memory, encodes it as PNG and writes it to
/// `path` atomically. Panics inside the drawing library are turned into errors.
fn render_png<F>(path: &Path, size: (u32, u32), draw: F) -> Result<(), PlotError>
where
    F: FnOnce(&Area) -> DrawResult,
{
    ensure_font()?;
    let mut pixels = vec![0u8; size.0 as usize * size.1 as usize * 3];
    let rendered = catch_unwind(AssertUnwindSafe(|| -> DrawResult {
        let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
        root.fill(&WHITE).map_err(to_msg)?;
        draw(&root)?;
        root.present().map_err(to_msg)
    }));
    let render_error = |message| PlotError::Render {
        path: path.to_path_buf(),
        message,
    };
    match rendered {
        Ok(Ok(())) => {}
        Ok(Err(message)) => return Err(render_error(message)),
        Err(panic) => {
            let message = match panic.downcast_ref::<&str>() {
                Some(s) => format!("plotting library panicked: {s}"),
                None => match panic.downcast_ref::<String>() {
                    Some(s) => format!("plotting library panicked: {s}"),
                    None => "plotting library panicked".to_string(),
                },
            };
            return Err(render_error(message));
        }
    }
    // The encoder `image` uses when plotters saves a bitmap to a `.png` path.
    let mut png = Vec::new();
    PngEncoder::new(&mut png)
        .write_image(&pixels, size.0, size.1, ColorType::Rgb8)
        .map_err(|e| render_error(format!("PNG encoding failed: {e}")))?;
    atomic::write_atomically(path, &png)?;
    Ok(())
}

/// Title at the top left, shrunk or shortened to leave `reserved` pixels free on the right.
fn draw_title(header: &Area, title: &str, reserved: i32) -> DrawResult {
    let (width, _) = header.dim_in_pixel();
    let max_w = width as i32 - 56 - reserved;
    let (text, px) = fit_text(header, title, TITLE_PX, 26.0, max_w)?;
    header
        .draw(&Text::new(
            text,
            (28, text_top(38, px)),
            font(px).color(&BLACK),
        ))
        .map_err(to_msg)
}

#[cfg(test)]
mod testing {
    //! Helpers shared by the figure tests.
    use std::path::Path;

    /// Width and height of the PNG at `path`, checking its signature.
    pub(super) fn png_size(path: &Path) -> (u32, u32) {
        let bytes = std::fs::read(path).expect("read png");
        assert!(bytes.len() > 24, "png too short");
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG magic");
        assert_eq!(&bytes[12..16], b"IHDR", "IHDR chunk first");
        let w = u32::from_be_bytes([bytes[16], bytes[17], bytes[18], bytes[19]]);
        let h = u32::from_be_bytes([bytes[20], bytes[21], bytes[22], bytes[23]]);
        (w, h)
    }

    /// Names of the files in `folder`, sorted.
    pub(super) fn files_in(folder: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(folder)
            .expect("read folder")
            .map(|entry| {
                entry
                    .expect("entry")
                    .file_name()
                    .to_string_lossy()
                    .into_owned()
            })
            .collect();
        names.sort();
        names
    }
}
