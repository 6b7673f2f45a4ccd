//! PNG figures for `sph1d`: shock-tube profiles and accuracy/cost sweeps.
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
//! written atomically: the image is rendered to a temporary file in the
//! destination directory and then renamed over the destination.

use std::fs;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::OnceLock;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::coord::Shift;
use plotters::element::{DashedPathElement, Drawable, PointCollection};
use plotters::prelude::*;
use plotters::style::register_font;
use plotters_backend::{BackendCoord, DrawingErrorKind};

/// The embedded font: a Latin/Greek/symbols subset of DejaVu Sans
/// (Bitstream Vera licence + Arev licence, see `DejaVuSans-LICENSE.txt`).
static FONT_BYTES: &[u8] = include_bytes!("../../data/fonts/DejaVuSans-subset.ttf");

/// Size of the profile figure in pixels (width, height).
const PROFILE_SIZE: (u32, u32) = (1600, 1200);
/// Size of the sweep figure in pixels (width, height).
const SWEEP_SIZE: (u32, u32) = (1600, 1000);

const TITLE_PX: f64 = 40.0;
const AXIS_DESC_PX: f64 = 30.0;
const TICK_PX: f64 = 25.0;
const LEGEND_PX: f64 = 27.0;
const ANNOTATION_PX: f64 = 20.0;
const CAPTION_PX: f64 = 30.0;
/// Radius of the ring around Pareto-front points.
const FRONT_RING: u32 = 14;

const PARTICLE_COLOR: RGBColor = RGBColor(31, 119, 180);
const EXACT_COLOR: RGBColor = RGBColor(0, 0, 0);
const GRID_BOLD: RGBColor = RGBColor(205, 205, 205);
const GRID_LIGHT: RGBColor = RGBColor(242, 242, 242);

/// Colour cycle for sweep series (the "tab10" palette).
const SERIES_COLORS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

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
    /// Creating, renaming or removing a file failed.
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

/// Scale factor applied to pressure and specific energy in [`Units::Si`].
const SI_SCALE: f64 = 1e5;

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

/// Draws a 2×2 figure (1600×1200 px) of density, velocity, pressure and
/// specific internal energy against x.
///
/// `particles` are drawn as small blue points; `exact` (if given; it is
/// expected on a fine, sorted x grid) as a solid black line on top. `title`
/// is written across the top (e.g. `"sod — t = 0.1000 — 3600 particles,
/// grid, k = 64"`). Non-finite samples are skipped; a panel with no finite
/// sample is an error. Constant fields get a non-degenerate axis range.
pub fn plot_profiles(
    path: &Path,
    title: &str,
    particles: &Profile,
    exact: Option<&Profile>,
    units: Units,
) -> Result<(), PlotError> {
    validate_profile("particles", particles)?;
    if let Some(e) = exact {
        validate_profile("exact", e)?;
    }
    let panels = build_panels(particles, exact, units)?;
    write_atomically(path, PROFILE_SIZE, |root| {
        draw_profiles(root, title, &panels)
    })
}

/// Draws a log-log scatter (1600×1000 px) of the density L1 error against
/// wall-clock time.
///
/// Each series gets its own colour and marker and a legend entry (the legend
/// sits beside the plot, so it never covers data). The Pareto front over all
/// series (see [`pareto_front`]) is joined by a bold dashed line, its points
/// are ringed and annotated with their labels, and it has its own legend
/// entry. Points that are non-finite or non-positive are skipped (so are
/// front points that cannot be shown on log axes), and a front label that
/// fits nowhere without overlapping another label is left out.
pub fn plot_sweep(path: &Path, title: &str, series: &[SweepSeries]) -> Result<(), PlotError> {
    let total: usize = series.iter().map(|s| s.points.len()).sum();
    if total == 0 {
        return Err(PlotError::Empty {
            what: "sweep".to_string(),
        });
    }
    let usable = |p: &SweepPoint| {
        p.wall_seconds.is_finite()
            && p.l1_density.is_finite()
            && p.wall_seconds > 0.0
            && p.l1_density > 0.0
    };
    let (tx, ty): (Vec<f64>, Vec<f64>) = series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|p| usable(p))
        .map(|p| (p.wall_seconds, p.l1_density))
        .unzip();
    if tx.is_empty() {
        return Err(PlotError::NoPositiveData {
            what: "sweep".to_string(),
            count: total,
        });
    }
    let x_range = log_range("sweep wall time", &tx)?;
    let y_range = log_range("sweep L1(density)", &ty)?;
    let front: Vec<(usize, usize)> = pareto_front(series)
        .into_iter()
        .filter(|&(s, p)| usable(&series[s].points[p]))
        .collect();
    write_atomically(path, SWEEP_SIZE, |root| {
        draw_sweep(root, title, series, &front, x_range, y_range, &usable)
    })
}

/// Indices `(series, point)` of the Pareto front over all series, sorted by
/// wall time (ties by error, then by index).
///
/// A point is on the front if no other point is at least as fast *and* at
/// least as accurate while being strictly better in one of the two. Points
/// with a non-finite time or error are ignored. Exact duplicates do not
/// dominate each other, so both are kept.
pub fn pareto_front(series: &[SweepSeries]) -> Vec<(usize, usize)> {
    let pts: Vec<(usize, usize, f64, f64)> = series
        .iter()
        .enumerate()
        .flat_map(|(si, s)| {
            s.points
                .iter()
                .enumerate()
                .map(move |(pi, p)| (si, pi, p.wall_seconds, p.l1_density))
        })
        .filter(|&(_, _, t, e)| t.is_finite() && e.is_finite())
        .collect();
    let mut front: Vec<(usize, usize, f64, f64)> = pts
        .iter()
        .copied()
        .filter(|&(_, _, t, e)| {
            !pts.iter()
                .any(|&(_, _, t2, e2)| t2 <= t && e2 <= e && (t2 < t || e2 < e))
        })
        .collect();
    front.sort_by(|a, b| {
        a.2.total_cmp(&b.2)
            .then(a.3.total_cmp(&b.3))
            .then((a.0, a.1).cmp(&(b.0, b.1)))
    });
    front.into_iter().map(|(s, p, _, _)| (s, p)).collect()
}

// ---------------------------------------------------------------------------
// Validation and data preparation
// ---------------------------------------------------------------------------

fn validate_profile(name: &'static str, p: &Profile) -> Result<(), PlotError> {
    let n = p.x.len();
    let fields: [(&'static str, usize); 4] = [
        ("density", p.density.len()),
        ("velocity", p.velocity.len()),
        ("pressure", p.pressure.len()),
        ("specific_energy", p.specific_energy.len()),
    ];
    for (field, len) in fields {
        if len != n {
            return Err(PlotError::LengthMismatch {
                profile: name,
                field,
                expected: n,
                found: len,
            });
        }
    }
    if n == 0 {
        return Err(PlotError::Empty {
            what: format!("{name} profile"),
        });
    }
    Ok(())
}

/// Finite `(x, y)` pairs of one quantity, in input order.
type Points = Vec<(f64, f64)>;

/// The four plotted fields of a [`Profile`].
#[derive(Debug, Clone, Copy)]
enum Quantity {
    Density,
    Velocity,
    Pressure,
    SpecificEnergy,
}

impl<'a> Profile<'a> {
    fn get(&self, q: Quantity) -> &'a [f64] {
        match q {
            Quantity::Density => self.density,
            Quantity::Velocity => self.velocity,
            Quantity::Pressure => self.pressure,
            Quantity::SpecificEnergy => self.specific_energy,
        }
    }
}

/// One of the four sub-plots, with everything it needs to be drawn.
struct Panel {
    caption: String,
    y_desc: String,
    particles: Points,
    /// Runs of consecutive finite samples of the exact solution.
    exact: Vec<Points>,
    x_range: (f64, f64),
    y_range: (f64, f64),
}

fn finite_pairs(x: &[f64], y: &[f64], scale: f64) -> Points {
    x.iter()
        .zip(y)
        .map(|(&a, &b)| (a, b * scale))
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .collect()
}

fn finite_runs(x: &[f64], y: &[f64], scale: f64) -> Vec<Points> {
    let mut runs = Vec::new();
    let mut cur = Vec::new();
    for (&a, &b) in x.iter().zip(y) {
        let b = b * scale;
        if a.is_finite() && b.is_finite() {
            cur.push((a, b));
        } else if !cur.is_empty() {
            runs.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        runs.push(cur);
    }
    runs
}

fn build_panels(
    particles: &Profile,
    exact: Option<&Profile>,
    units: Units,
) -> Result<Vec<Panel>, PlotError> {
    let (plain, scaled, si_scale) = match units {
        Units::Code => ("(code units)", ["(code units)", "(code units)"], 1.0),
        Units::Si => ("(code units, unscaled)", ["[Pa]", "[J/kg]"], SI_SCALE),
    };
    let fields = [
        ("density", "density", "ρ", plain, Quantity::Density, 1.0),
        ("velocity", "velocity", "v", plain, Quantity::Velocity, 1.0),
        (
            "pressure",
            "pressure",
            "p",
            scaled[0],
            Quantity::Pressure,
            si_scale,
        ),
        (
            "specific_energy",
            "specific internal energy",
            "u",
            scaled[1],
            Quantity::SpecificEnergy,
            si_scale,
        ),
    ];

    let mut panels = Vec::with_capacity(4);
    for (field, name, symbol, unit, get, scale) in fields {
        let pts = finite_pairs(particles.x, particles.get(get), scale);
        if pts.is_empty() {
            return Err(PlotError::NoFiniteData {
                what: format!("particles `{field}` against `x`"),
                count: particles.x.len(),
            });
        }
        let runs = match exact {
            Some(e) => {
                let runs = finite_runs(e.x, e.get(get), scale);
                if runs.is_empty() {
                    return Err(PlotError::NoFiniteData {
                        what: format!("exact `{field}` against `x`"),
                        count: e.x.len(),
                    });
                }
                runs
            }
            None => Vec::new(),
        };
        let all = || pts.iter().chain(runs.iter().flatten());
        let xs: Vec<f64> = all().map(|p| p.0).collect();
        let ys: Vec<f64> = all().map(|p| p.1).collect();
        panels.push(Panel {
            caption: format!("{name} {symbol}"),
            y_desc: format!("{symbol} {unit}"),
            x_range: linear_range(&format!("{field}: x"), &xs)?,
            y_range: linear_range(&format!("{field}: values"), &ys)?,
            particles: pts,
            exact: runs,
        });
    }
    Ok(panels)
}

/// Axis range for finite `values` (non-empty): padded by 5 % of the span,
/// and widened around the value when the data are (nearly) constant.
fn linear_range(what: &str, values: &[f64]) -> Result<(f64, f64), PlotError> {
    let (lo, hi) = min_max(values);
    let bad = || PlotError::BadRange {
        what: what.to_string(),
        min: lo,
        max: hi,
    };
    if !(lo.is_finite() && hi.is_finite()) {
        return Err(bad());
    }
    let span = hi - lo;
    let mag = lo.abs().max(hi.abs());
    let (lo, hi) = if span <= mag * 1e-9 || span < f64::MIN_POSITIVE * 1e6 {
        // Constant data: give it a sensible window around its value.
        let half = if mag > 1e-300 { mag * 0.1 } else { 1.0 };
        let mid = 0.5 * (lo + hi);
        (mid - half, mid + half)
    } else {
        (lo - 0.05 * span, hi + 0.05 * span)
    };
    if !(lo.is_finite() && hi.is_finite() && hi - lo > 0.0 && (hi - lo).is_finite()) {
        return Err(bad());
    }
    Ok((lo, hi))
}

/// Log-axis range for finite positive `values` (non-empty), padded by 5 % of
/// the span in decades, half a decade each way for constant data.
fn log_range(what: &str, values: &[f64]) -> Result<(f64, f64), PlotError> {
    let (lo, hi) = min_max(values);
    let (a, b) = (lo.log10(), hi.log10());
    let span = b - a;
    let (a, b) = if span < 1e-6 {
        (a - 0.5, b + 0.5)
    } else {
        (a - 0.05 * span, b + 0.05 * span)
    };
    let (l, h) = (10f64.powf(a), 10f64.powf(b));
    if !(l.is_finite() && h.is_finite() && l > 0.0 && h > l) {
        return Err(PlotError::BadRange {
            what: what.to_string(),
            min: lo,
            max: hi,
        });
    }
    Ok((l, h))
}

fn min_max(values: &[f64]) -> (f64, f64) {
    values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        })
}

// ---------------------------------------------------------------------------
// Ticks
// ---------------------------------------------------------------------------

/// How tick labels of one axis are written.
#[derive(Debug, Clone, Copy, PartialEq)]
enum LabelFormat {
    /// Fixed-point with this many decimals.
    Fixed(usize),
    /// `1.5e6` with this many mantissa decimals.
    Scientific(usize),
    /// Shortest form that round-trips (for 1-2-5 × 10^k ticks on log axes).
    Shortest,
    /// `10⁻⁶` (for power-of-ten ticks spanning many decades).
    PowerOfTen,
}

/// Tick positions (chosen here, not by plotters) and their label format.
#[derive(Debug, Clone)]
struct Ticks {
    /// Labelled ticks with a bold grid line.
    bold: Vec<f64>,
    /// Unlabelled minor grid lines.
    light: Vec<f64>,
    format: LabelFormat,
}

impl Ticks {
    /// At most `max_ticks` ticks at multiples of 1, 2 or 5 × 10^k in `[lo, hi]`.
    fn linear((lo, hi): (f64, f64), max_ticks: usize) -> Self {
        let step = nice_step(lo, hi, max_ticks);
        let k = (step.log10() + 1e-9).floor() as i32;
        let mantissa = (step / 10f64.powi(k)).round();
        let sub = step / if mantissa == 2.0 { 4.0 } else { 5.0 };
        let mag = lo.abs().max(hi.abs());
        let format = if !(1e-3..1e6).contains(&mag) {
            let e = mag.log10().floor() as i32;
            LabelFormat::Scientific((e - k).clamp(0, 15) as usize)
        } else {
            LabelFormat::Fixed((-k).clamp(0, 15) as usize)
        };
        Self {
            bold: multiples(lo, hi, step),
            light: multiples(lo, hi, sub),
            format,
        }
    }

    /// Ticks for a logarithmic axis over `[lo, hi]` (`0 < lo < hi`): powers
    /// of ten for wide ranges, 1-2-5 or 1…9 × 10^k for narrower ones, plain
    /// linear ticks within a factor of two or so.
    fn log((lo, hi): (f64, f64), max_ticks: usize) -> Self {
        let decades = (hi / lo).log10();
        let (k0, k1) = (lo.log10().floor() as i32 - 1, hi.log10().ceil() as i32 + 1);
        let gen_ticks = |mantissas: &[f64]| -> Vec<f64> {
            (k0..=k1)
                .flat_map(|k| mantissas.iter().map(move |m| m * 10f64.powi(k)))
                .filter(|v| *v >= lo * (1.0 - 1e-9) && *v <= hi * (1.0 + 1e-9))
                .collect()
        };
        let all9 = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0];
        let light_all9 = |bold: &[f64]| {
            if decades <= 10.0 {
                gen_ticks(&all9)
            } else {
                bold.to_vec()
            }
        };
        let shortest = |bold: Vec<f64>, light: Vec<f64>| Self {
            bold,
            light,
            format: LabelFormat::Shortest,
        };
        if decades > 2.5 {
            let powers = gen_ticks(&[1.0]);
            if powers.len() >= 2 {
                let every = powers.len().div_ceil(max_ticks.max(2)) as i64;
                let bold: Vec<f64> = powers
                    .iter()
                    .copied()
                    .filter(|v| (v.log10().round() as i64).rem_euclid(every) == 0)
                    .collect();
                let light = light_all9(&powers);
                let plain = bold.iter().all(|v| (1e-3..1e5).contains(v));
                return Self {
                    bold,
                    light,
                    format: if plain {
                        LabelFormat::Shortest
                    } else {
                        LabelFormat::PowerOfTen
                    },
                };
            }
        }
        if decades > 0.8 {
            let c = gen_ticks(&[1.0, 2.0, 5.0]);
            if (2..=max_ticks).contains(&c.len()) {
                let light = light_all9(&c);
                return shortest(c, light);
            }
        }
        if decades > 0.25 {
            let c = gen_ticks(&all9);
            if (2..=max_ticks).contains(&c.len()) {
                return shortest(c, Vec::new());
            }
        }
        let lin = Self::linear((lo, hi), max_ticks.min(6));
        shortest(lin.bold, Vec::new())
    }

    fn format(&self, v: f64) -> String {
        let s = match self.format {
            LabelFormat::Fixed(d) => format!("{v:.d$}"),
            LabelFormat::Scientific(_) if v == 0.0 => "0".to_string(),
            LabelFormat::Scientific(d) => format!("{v:.d$e}"),
            LabelFormat::Shortest => format_shortest(v),
            LabelFormat::PowerOfTen => power_of_ten(v),
        };
        strip_negative_zero(s)
    }

    fn labels(&self) -> Vec<String> {
        self.bold.iter().map(|&v| self.format(v)).collect()
    }
}

/// The finest step of the form 1, 2 or 5 × 10^k giving at most `max_ticks`
/// multiples in `[lo, hi]`.
fn nice_step(lo: f64, hi: f64, max_ticks: usize) -> f64 {
    let span = (hi - lo).abs();
    let count = |step: f64| ((hi / step).floor() - (lo / step).ceil() + 1.0).max(0.0);
    let mut k = span.log10().ceil() as i32 + 1;
    let mut best = 10f64.powi(k);
    for _ in 0..40 {
        for m in [5.0, 2.0, 1.0] {
            let step = m * 10f64.powi(k - 1);
            if count(step) > max_ticks.max(2) as f64 {
                return best;
            }
            best = step;
        }
        k -= 1;
    }
    best
}

/// Multiples of `step` in `[lo, hi]` (at most 1001 of them, else none).
fn multiples(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let (i0, i1) = ((lo / step).ceil(), (hi / step).floor());
    if !(i0.is_finite() && i1.is_finite() && step > 0.0) || i1 < i0 || i1 - i0 > 1000.0 {
        return Vec::new();
    }
    (0..=(i1 - i0) as usize)
        .map(|j| (i0 + j as f64) * step)
        .collect()
}

/// `-0.00` → `0.00`.
fn strip_negative_zero(s: String) -> String {
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => s,
    }
}

/// `10⁻⁶`-style label for a power of ten.
fn power_of_ten(v: f64) -> String {
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let k = v.log10().round() as i64;
    let digits: String = k
        .unsigned_abs()
        .to_string()
        .chars()
        .filter_map(|c| c.to_digit(10).map(|d| SUP[d as usize]))
        .collect();
    format!("10{}{digits}", if k < 0 { "⁻" } else { "" })
}

/// Fewest significant digits that reproduce `v`: plain decimals for
/// 0.001…99999, otherwise `2e-5` style.
fn format_shortest(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let e = v.abs().log10().floor() as i32;
    let mut last = String::new();
    for sig in 1..=6i32 {
        last = if (-3..=4).contains(&e) {
            let d = (sig - 1 - e).max(0) as usize;
            format!("{v:.d$}")
        } else {
            let d = (sig - 1) as usize;
            format!("{v:.d$e}")
        };
        if last
            .parse::<f64>()
            .is_ok_and(|p| (p - v).abs() <= 1e-9 * v.abs())
        {
            break;
        }
    }
    last
}

/// A plotters axis over `[lo, hi]`, linear or logarithmic, whose grid and
/// labels are the precomputed [`Ticks`] (so label precision always matches
/// the tick spacing).
#[derive(Debug, Clone)]
struct Axis {
    lo: f64,
    hi: f64,
    log: bool,
    bold: Vec<f64>,
    light: Vec<f64>,
}

impl Axis {
    fn new((lo, hi): (f64, f64), log: bool, ticks: &Ticks) -> Self {
        Self {
            lo,
            hi,
            log,
            bold: ticks.bold.clone(),
            light: ticks.light.clone(),
        }
    }

    fn transform(&self, v: f64) -> f64 {
        if self.log {
            v.log10()
        } else {
            v
        }
    }
}

impl Ranged for Axis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let (a, b) = (self.transform(self.lo), self.transform(self.hi));
        let frac = (self.transform(*value) - a) / (b - a);
        if !frac.is_finite() {
            return if frac > 0.0 { limit.1 } else { limit.0 };
        }
        // `as` saturates, so far-away points cannot overflow.
        limit.0 + (f64::from(limit.1 - limit.0) * frac + 1e-3).floor() as i32
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.light.clone()
        } else {
            self.bold.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

// ---------------------------------------------------------------------------
// Markers
// ---------------------------------------------------------------------------

/// Marker shapes cycled through by sweep series.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Shape {
    Circle,
    Square,
    Triangle,
    Diamond,
    Cross,
    Plus,
}

const SHAPES: [Shape; 6] = [
    Shape::Circle,
    Shape::Square,
    Shape::Triangle,
    Shape::Diamond,
    Shape::Cross,
    Shape::Plus,
];

/// A point marker of any [`Shape`], usable in chart or pixel coordinates.
struct Marker<C> {
    at: C,
    shape: Shape,
    size: i32,
    color: RGBColor,
}

impl<'a, C: 'a> PointCollection<'a, C> for &'a Marker<C> {
    type Point = &'a C;
    type IntoIter = std::iter::Once<&'a C>;
    fn point_iter(self) -> Self::IntoIter {
        std::iter::once(&self.at)
    }
}

impl<C, DB: DrawingBackend> Drawable<DB> for Marker<C> {
    fn draw<I: Iterator<Item = BackendCoord>>(
        &self,
        mut pos: I,
        backend: &mut DB,
        _parent_dim: (u32, u32),
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        let Some((x, y)) = pos.next() else {
            return Ok(());
        };
        let s = self.size;
        let fill = self.color.filled();
        let outline = BLACK.mix(0.6).stroke_width(1);
        let thick = self.color.stroke_width(3);
        match self.shape {
            Shape::Circle => {
                backend.draw_circle((x, y), s as u32, &fill, true)?;
                backend.draw_circle((x, y), s as u32, &outline, false)?;
            }
            Shape::Square => {
                let r = s * 85 / 100;
                backend.draw_rect((x - r, y - r), (x + r, y + r), &fill, true)?;
                backend.draw_rect((x - r, y - r), (x + r, y + r), &outline, false)?;
            }
            Shape::Triangle => {
                let pts = [
                    (x, y - s - 1),
                    (x + s, y + s * 3 / 4),
                    (x - s, y + s * 3 / 4),
                ];
                polygon(backend, &pts, &fill, &outline)?;
            }
            Shape::Diamond => {
                let r = s + 1;
                let pts = [(x, y - r), (x + r, y), (x, y + r), (x - r, y)];
                polygon(backend, &pts, &fill, &outline)?;
            }
            Shape::Cross => {
                let r = s * 8 / 10;
                backend.draw_line((x - r, y - r), (x + r, y + r), &thick)?;
                backend.draw_line((x - r, y + r), (x + r, y - r), &thick)?;
            }
            Shape::Plus => {
                backend.draw_line((x - s, y), (x + s, y), &thick)?;
                backend.draw_line((x, y - s), (x, y + s), &thick)?;
            }
        }
        Ok(())
    }
}

fn polygon<DB: DrawingBackend, S: plotters_backend::BackendStyle>(
    backend: &mut DB,
    pts: &[BackendCoord],
    fill: &S,
    outline: &S,
) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
    backend.fill_polygon(pts.iter().copied(), fill)?;
    let closed = pts.iter().chain(pts.first()).copied();
    backend.draw_path(closed, outline)
}

// ---------------------------------------------------------------------------
// Rendering
// ---------------------------------------------------------------------------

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

/// Renders with `draw` into a temporary PNG next to `path`, then renames it
/// over `path`. Panics inside the drawing library are turned into errors.
fn write_atomically<F>(path: &Path, size: (u32, u32), draw: F) -> Result<(), PlotError>
where
    F: FnOnce(&Area) -> DrawResult,
{
    ensure_font()?;
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "plot".to_string());
    let tmp = dir.join(format!(
        ".{name}.{}.{}.tmp.png",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    // Creating the file up front turns a missing or read-only directory into
    // a clear I/O error instead of an opaque encoder error.
    fs::File::create(&tmp).map_err(|source| PlotError::Io {
        action: "create temporary file",
        path: tmp.clone(),
        source,
    })?;

    let rendered = catch_unwind(AssertUnwindSafe(|| -> DrawResult {
        let root = BitMapBackend::new(&tmp, size).into_drawing_area();
        root.fill(&WHITE).map_err(to_msg)?;
        draw(&root)?;
        root.present().map_err(to_msg)
    }));
    let message = match rendered {
        Ok(Ok(())) => None,
        Ok(Err(m)) => Some(m),
        Err(panic) => Some(match panic.downcast_ref::<&str>() {
            Some(s) => format!("plotting library panicked: {s}"),
            None => match panic.downcast_ref::<String>() {
                Some(s) => format!("plotting library panicked: {s}"),
                None => "plotting library panicked".to_string(),
            },
        }),
    };
    if let Some(message) = message {
        let _ = fs::remove_file(&tmp);
        return Err(PlotError::Render {
            path: path.to_path_buf(),
            message,
        });
    }
    fs::rename(&tmp, path).map_err(|source| {
        let _ = fs::remove_file(&tmp);
        PlotError::Io {
            action: "move the rendered image to",
            path: path.to_path_buf(),
            source,
        }
    })
}

/// Width in pixels of the widest of `labels` in `style`.
fn widest(area: &Area, labels: &[String], style: &TextStyle) -> u32 {
    labels
        .iter()
        .filter_map(|l| area.estimate_text_size(l, style).ok())
        .map(|(w, _)| w)
        .max()
        .unwrap_or(0)
}

/// Top of a text element whose lower-case letters are centred on `center_y`.
///
/// (plotters' ab_glyph text is positioned by its top edge, with the baseline
/// about half the font size below it.)
fn text_top(center_y: i32, px: f64) -> i32 {
    center_y - (0.27 * px).round() as i32
}

/// `text` at the largest size from `px` down to `min_px` (steps of 2 px)
/// that fits in `max_w` pixels, shortened with "…" if even `min_px` is too wide.
fn fit_text(
    area: &Area,
    text: &str,
    px: f64,
    min_px: f64,
    max_w: i32,
) -> Result<(String, f64), String> {
    let width = |t: &str, size: f64| {
        area.estimate_text_size(t, &font(size))
            .map(|(w, _)| w as i32)
            .map_err(to_msg)
    };
    let mut size = px;
    while size >= min_px {
        if width(text, size)? <= max_w {
            return Ok((text.to_string(), size));
        }
        size -= 2.0;
    }
    let size = min_px;
    let chars: Vec<char> = text.chars().collect();
    for n in (0..chars.len()).rev() {
        let t: String = chars[..n].iter().chain(['…'].iter()).collect();
        if width(&t, size)? <= max_w {
            return Ok((t, size));
        }
    }
    Ok(("…".to_string(), size))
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

fn draw_profiles(root: &Area, title: &str, panels: &[Panel]) -> DrawResult {
    let (width, _) = root.dim_in_pixel();
    let (header, body) = root.split_vertically(84);

    // Legend in the header, right-aligned, so it never covers data.
    let has_exact = panels.iter().any(|p| !p.exact.is_empty());
    let legend = font(LEGEND_PX).color(&BLACK);
    let part_label = "SPH particles";
    let exact_label = "exact solution";
    let text_w = |s: &str| {
        header
            .estimate_text_size(s, &legend)
            .map(|(w, _)| w as i32)
            .map_err(to_msg)
    };
    let mut x = width as i32 - 40 - text_w(part_label)? - 30;
    if has_exact {
        x -= text_w(exact_label)? + 100;
    }
    draw_title(&header, title, width as i32 - x + 10)?;
    let y = 38;
    let ty = text_top(y, LEGEND_PX);
    header
        .draw(&Circle::new((x + 10, y), 6, PARTICLE_COLOR.filled()))
        .map_err(to_msg)?;
    header
        .draw(&Text::new(part_label, (x + 26, ty), legend.clone()))
        .map_err(to_msg)?;
    if has_exact {
        let x = x + 26 + text_w(part_label)? + 50;
        header
            .draw(&PathElement::new(
                vec![(x, y), (x + 44, y)],
                EXACT_COLOR.stroke_width(3),
            ))
            .map_err(to_msg)?;
        header
            .draw(&Text::new(exact_label, (x + 56, ty), legend.clone()))
            .map_err(to_msg)?;
    }

    let cells = body.split_evenly((2, 2));
    for (cell, panel) in cells.iter().zip(panels) {
        draw_panel(cell, panel)?;
    }
    Ok(())
}

fn draw_panel(area: &Area, panel: &Panel) -> DrawResult {
    let xt = Ticks::linear(panel.x_range, 8);
    let yt = Ticks::linear(panel.y_range, 7);
    let tick_style = font(TICK_PX).color(&BLACK);
    let y_area = widest(area, &yt.labels(), &tick_style) + AXIS_DESC_PX as u32 + 36;

    let mut chart = ChartBuilder::on(area)
        .caption(panel.caption.as_str(), font(CAPTION_PX).color(&BLACK))
        .margin_top(14)
        .margin_right(34)
        .margin_left(8)
        .margin_bottom(8)
        .x_label_area_size(TICK_PX as u32 + AXIS_DESC_PX as u32 + 30)
        .y_label_area_size(y_area)
        .build_cartesian_2d(
            Axis::new(panel.x_range, false, &xt),
            Axis::new(panel.y_range, false, &yt),
        )
        .map_err(to_msg)?;
    let fx = |v: &f64| xt.format(*v);
    let fy = |v: &f64| yt.format(*v);
    chart
        .configure_mesh()
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .x_desc("position x")
        .y_desc(panel.y_desc.as_str())
        .label_style(tick_style)
        .axis_desc_style(font(AXIS_DESC_PX).color(&BLACK))
        .bold_line_style(GRID_BOLD.stroke_width(1))
        .light_line_style(GRID_LIGHT.stroke_width(1))
        .axis_style(BLACK.stroke_width(1))
        .draw()
        .map_err(to_msg)?;

    let dot = PARTICLE_COLOR.mix(0.75).filled();
    chart
        .draw_series(panel.particles.iter().map(|&p| Circle::new(p, 2, dot)))
        .map_err(to_msg)?;
    for run in &panel.exact {
        chart
            .draw_series(LineSeries::new(
                run.iter().copied(),
                EXACT_COLOR.stroke_width(2),
            ))
            .map_err(to_msg)?;
    }
    Ok(())
}

/// Axis-aligned pixel box, for keeping annotations apart.
#[derive(Debug, Clone, Copy)]
struct PixelBox {
    x0: i32,
    y0: i32,
    x1: i32,
    y1: i32,
}

impl PixelBox {
    fn around((x, y): BackendCoord, r: i32) -> Self {
        Self {
            x0: x - r,
            y0: y - r,
            x1: x + r,
            y1: y + r,
        }
    }
    fn overlaps(&self, o: &Self) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }
}

fn draw_sweep(
    root: &Area,
    title: &str,
    series: &[SweepSeries],
    front: &[(usize, usize)],
    x_range: (f64, f64),
    y_range: (f64, f64),
    usable: &dyn Fn(&SweepPoint) -> bool,
) -> DrawResult {
    let (width, _) = root.dim_in_pixel();
    let (header, body) = root.split_vertically(84);
    draw_title(&header, title, 0)?;

    // Legend column on the right, sized to the longest entry, so it never
    // covers data.
    let legend_style = font(LEGEND_PX).color(&BLACK);
    let front_label = "Pareto front".to_string();
    let mut names: Vec<String> = series.iter().map(|s| s.name.clone()).collect();
    names.push(front_label.clone());
    let legend_w = (widest(root, &names, &legend_style) + 100).clamp(260, width * 2 / 5);
    let (plot_area, legend_area) = body.split_horizontally(width - legend_w);

    let xt = Ticks::log(x_range, 10);
    let yt = Ticks::log(y_range, 10);
    let tick_style = font(TICK_PX).color(&BLACK);
    let y_area = widest(root, &yt.labels(), &tick_style) + AXIS_DESC_PX as u32 + 40;
    let mut chart = ChartBuilder::on(&plot_area)
        .margin_top(18)
        .margin_right(30)
        .margin_left(8)
        .margin_bottom(8)
        .x_label_area_size(TICK_PX as u32 + AXIS_DESC_PX as u32 + 34)
        .y_label_area_size(y_area)
        .build_cartesian_2d(Axis::new(x_range, true, &xt), Axis::new(y_range, true, &yt))
        .map_err(to_msg)?;
    let fx = |v: &f64| xt.format(*v);
    let fy = |v: &f64| yt.format(*v);
    chart
        .configure_mesh()
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .x_desc("wall-clock time [s]")
        .y_desc("L₁ error of density ρ")
        .label_style(tick_style)
        .axis_desc_style(font(AXIS_DESC_PX).color(&BLACK))
        .bold_line_style(GRID_BOLD.stroke_width(1))
        .light_line_style(GRID_LIGHT.stroke_width(1))
        .axis_style(BLACK.stroke_width(1))
        .draw()
        .map_err(to_msg)?;

    // Pareto front underneath the markers.
    let front_pts: Vec<(f64, f64)> = front
        .iter()
        .map(|&(s, p)| {
            let q = &series[s].points[p];
            (q.wall_seconds, q.l1_density)
        })
        .collect();
    if front_pts.len() > 1 {
        chart
            .draw_series(DashedLineSeries::new(
                front_pts.iter().copied(),
                14,
                8,
                BLACK.stroke_width(3),
            ))
            .map_err(to_msg)?;
    }
    chart
        .draw_series(
            front_pts
                .iter()
                .map(|&p| Circle::new(p, FRONT_RING, BLACK.stroke_width(2))),
        )
        .map_err(to_msg)?;

    for (i, s) in series.iter().enumerate() {
        let color = SERIES_COLORS[i % SERIES_COLORS.len()];
        let shape = SHAPES[i % SHAPES.len()];
        chart
            .draw_series(s.points.iter().filter(|p| usable(p)).map(|p| Marker {
                at: (p.wall_seconds, p.l1_density),
                shape,
                size: 8,
                color,
            }))
            .map_err(to_msg)?;
    }

    annotate_front(root, &chart, series, front, &front_pts, usable)?;

    // Legend.
    const LEGEND_TEXT_X: i32 = 68;
    let row = 50;
    let mut y = 40;
    let ty = |y: i32| text_top(y, LEGEND_PX);
    let name_w = legend_w as i32 - LEGEND_TEXT_X - 12;
    for (i, s) in series.iter().enumerate() {
        legend_area
            .draw(&Marker {
                at: (30, y),
                shape: SHAPES[i % SHAPES.len()],
                size: 9,
                color: SERIES_COLORS[i % SERIES_COLORS.len()],
            })
            .map_err(to_msg)?;
        let (name, _) = fit_text(&legend_area, &s.name, LEGEND_PX, LEGEND_PX, name_w)?;
        legend_area
            .draw(&Text::new(
                name,
                (LEGEND_TEXT_X, ty(y)),
                legend_style.clone(),
            ))
            .map_err(to_msg)?;
        y += row;
    }
    legend_area
        .draw(&DashedPathElement::new(
            vec![(4, y), (56, y)],
            10,
            6,
            BLACK.stroke_width(3),
        ))
        .map_err(to_msg)?;
    legend_area
        .draw(&Circle::new((30, y), FRONT_RING, BLACK.stroke_width(2)))
        .map_err(to_msg)?;
    legend_area
        .draw(&Text::new(
            front_label,
            (LEGEND_TEXT_X, ty(y)),
            legend_style,
        ))
        .map_err(to_msg)?;
    Ok(())
}

/// Writes each Pareto-front point's label next to it, at the first of a few
/// candidate positions that stays inside the plot and clear of other labels
/// (and, if possible, of markers). Labels that fit nowhere are left out.
fn annotate_front<CT>(
    root: &Area,
    chart: &ChartContext<'_, BitMapBackend<'_>, CT>,
    series: &[SweepSeries],
    front: &[(usize, usize)],
    front_pts: &[(f64, f64)],
    usable: &dyn Fn(&SweepPoint) -> bool,
) -> DrawResult
where
    CT: CoordTranslate<From = (f64, f64)>,
{
    let area = chart.plotting_area();
    let (xr, yr) = area.get_pixel_range();
    let markers: Vec<PixelBox> = series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|p| usable(p))
        .map(|p| PixelBox::around(area.map_coordinate(&(p.wall_seconds, p.l1_density)), 10))
        .chain(
            front_pts
                .iter()
                .map(|p| PixelBox::around(area.map_coordinate(p), FRONT_RING as i32 + 2)),
        )
        .collect();
    let style = font(ANNOTATION_PX).color(&RGBColor(30, 30, 30));
    let h = (ANNOTATION_PX * 1.05).round() as i32;
    let above = (ANNOTATION_PX * 0.3).round() as i32;
    let mut placed: Vec<PixelBox> = Vec::new();
    for (&(s, p), pt) in front.iter().zip(front_pts) {
        let label = &series[s].points[p].label;
        if label.is_empty() {
            continue;
        }
        let (cx, cy) = area.map_coordinate(pt);
        let w = root.estimate_text_size(label, &style).map_err(to_msg)?.0 as i32;
        let boxes_at = |gap: i32| {
            [
                (cx + gap, cy - gap - h / 2),
                (cx - gap - w, cy + gap - h / 2),
                (cx + gap, cy + gap - h / 2),
                (cx - gap - w, cy - gap - h / 2),
                (cx + gap + 2, cy - h / 2),
                (cx - gap - 2 - w, cy - h / 2),
                (cx - w / 2, cy - gap - h - 2),
                (cx - w / 2, cy + gap + 2),
            ]
            .map(|(x0, y0)| PixelBox {
                x0: x0 - 2,
                y0,
                x1: x0 + w + 2,
                y1: y0 + h,
            })
        };
        let near = boxes_at(FRONT_RING as i32 + 4);
        let far = boxes_at(FRONT_RING as i32 + 22);
        let inside =
            |b: &PixelBox| b.x0 >= xr.start && b.x1 < xr.end && b.y0 >= yr.start && b.y1 < yr.end;
        let free = |b: &PixelBox, avoid_markers: bool| {
            inside(b)
                && !placed.iter().any(|o| o.overlaps(b))
                && !(avoid_markers && markers.iter().any(|o| o.overlaps(b)))
        };
        // Prefer a spot clear of markers; otherwise accept one over a marker
        // but then without the opaque background, so the marker stays visible.
        let spot = near
            .iter()
            .chain(&far)
            .find(|b| free(b, true))
            .map(|b| (*b, true))
            .or_else(|| near.iter().find(|b| free(b, false)).map(|b| (*b, false)));
        if let Some((b, clear)) = spot {
            if clear {
                root.draw(&Rectangle::new(
                    [(b.x0, b.y0), (b.x1, b.y1)],
                    WHITE.mix(0.8).filled(),
                ))
                .map_err(to_msg)?;
            }
            root.draw(&Text::new(
                label.clone(),
                (b.x0 + 2, b.y0 + above),
                style.clone(),
            ))
            .map_err(to_msg)?;
            placed.push(b);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn png_size(path: &Path) -> (u32, u32) {
        let bytes = fs::read(path).expect("read png");
        assert!(bytes.len() > 24, "png too short");
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG magic");
        assert_eq!(&bytes[12..16], b"IHDR", "IHDR chunk first");
        let w = u32::from_be_bytes([bytes[16], bytes[17], bytes[18], bytes[19]]);
        let h = u32::from_be_bytes([bytes[20], bytes[21], bytes[22], bytes[23]]);
        (w, h)
    }

    struct Owned {
        x: Vec<f64>,
        rho: Vec<f64>,
        v: Vec<f64>,
        p: Vec<f64>,
        u: Vec<f64>,
    }

    impl Owned {
        fn view(&self) -> Profile<'_> {
            Profile {
                x: &self.x,
                density: &self.rho,
                velocity: &self.v,
                pressure: &self.p,
                specific_energy: &self.u,
            }
        }
    }

    /// Sod-like shape: rarefaction ramp, contact and shock as steps.
    fn sod_like(n: usize, noise: f64) -> Owned {
        let mut seed: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut rnd = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut o = Owned {
            x: vec![],
            rho: vec![],
            v: vec![],
            p: vec![],
            u: vec![],
        };
        for i in 0..n {
            let x = -0.5 + (i as f64 + 0.5) / n as f64;
            let (rho, v, p) = if x < -0.12 {
                (1.0, 0.0, 1.0)
            } else if x < -0.007 {
                // Rarefaction fan: a smooth ramp.
                let s = (x + 0.12) / 0.113;
                (1.0 - 0.574 * s, 0.927 * s, 1.0 - 0.697 * s)
            } else if x < 0.086 {
                (0.426, 0.927, 0.303)
            } else if x < 0.175 {
                (0.266, 0.927, 0.303)
            } else {
                (0.125, 0.0, 0.1)
            };
            let rho = rho * (1.0 + noise * rnd());
            let v = v + noise * rnd();
            let p = p * (1.0 + noise * rnd());
            o.x.push(x);
            o.rho.push(rho);
            o.v.push(v);
            o.p.push(p);
            o.u.push(p / (0.4 * rho));
        }
        o
    }

    #[test]
    fn sod_profile_png_is_large_enough() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sod.png");
        let parts = sod_like(800, 0.02);
        let exact = sod_like(2000, 0.0);
        plot_profiles(
            &path,
            "sod — t = 0.1000 — 800 particles",
            &parts.view(),
            Some(&exact.view()),
            Units::Code,
        )
        .unwrap();
        let (w, h) = png_size(&path);
        assert!(w >= 1200 && h >= 900, "{w}x{h}");
        assert!(fs::metadata(&path).unwrap().len() > 10_000);
        // No temporary file left behind.
        let left: Vec<_> = fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(left.len(), 1);
    }

    #[test]
    fn si_units_plot() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("si.png");
        let parts = sod_like(300, 0.01);
        plot_profiles(&path, "si", &parts.view(), None, Units::Si).unwrap();
        assert!(png_size(&path).0 >= 1200);
    }

    #[test]
    fn constant_and_initial_data_do_not_panic() {
        let dir = tempfile::tempdir().unwrap();
        let n = 100;
        let x: Vec<f64> = (0..n).map(|i| i as f64 / n as f64 - 0.5).collect();
        let zeros = vec![0.0; n];
        let ones = vec![1.0; n];
        let big = vec![2.5e5; n];
        let tiny = vec![1e-300; n];
        // t = 0: a step in density/pressure, v = 0 everywhere.
        let rho: Vec<f64> = x
            .iter()
            .map(|&x| if x < 0.0 { 1.0 } else { 0.125 })
            .collect();
        let cases: [(&str, Profile); 3] = [
            (
                "t0",
                Profile {
                    x: &x,
                    density: &rho,
                    velocity: &zeros,
                    pressure: &rho,
                    specific_energy: &ones,
                },
            ),
            (
                "const",
                Profile {
                    x: &x,
                    density: &ones,
                    velocity: &zeros,
                    pressure: &big,
                    specific_energy: &tiny,
                },
            ),
            (
                "same_x",
                Profile {
                    x: &ones,
                    density: &ones,
                    velocity: &zeros,
                    pressure: &ones,
                    specific_energy: &ones,
                },
            ),
        ];
        for (name, prof) in cases {
            let path = dir.path().join(format!("{name}.png"));
            plot_profiles(&path, name, &prof, Some(&prof), Units::Si).unwrap();
            assert!(png_size(&path).0 >= 1200);
        }
        // A single particle.
        let one = [0.3];
        let prof = Profile {
            x: &one,
            density: &one,
            velocity: &one,
            pressure: &one,
            specific_energy: &one,
        };
        plot_profiles(&dir.path().join("one.png"), "one", &prof, None, Units::Code).unwrap();
    }

    #[test]
    fn length_mismatch_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let x = [0.0, 1.0, 2.0];
        let short = [1.0, 2.0];
        let ok = [1.0, 2.0, 3.0];
        let prof = Profile {
            x: &x,
            density: &ok,
            velocity: &ok,
            pressure: &short,
            specific_energy: &ok,
        };
        let err =
            plot_profiles(&dir.path().join("a.png"), "t", &prof, None, Units::Code).unwrap_err();
        assert!(
            matches!(
                err,
                PlotError::LengthMismatch {
                    profile: "particles",
                    field: "pressure",
                    expected: 3,
                    found: 2
                }
            ),
            "{err}"
        );
        // The same check applies to the exact solution.
        let good = Profile {
            x: &x,
            density: &ok,
            velocity: &ok,
            pressure: &ok,
            specific_energy: &ok,
        };
        let err = plot_profiles(
            &dir.path().join("b.png"),
            "t",
            &good,
            Some(&prof),
            Units::Code,
        )
        .unwrap_err();
        assert!(matches!(
            err,
            PlotError::LengthMismatch {
                profile: "exact",
                ..
            }
        ));
        assert!(!dir.path().join("a.png").exists());
    }

    #[test]
    fn empty_and_non_finite_inputs_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.png");
        let empty: [f64; 0] = [];
        let prof = Profile {
            x: &empty,
            density: &empty,
            velocity: &empty,
            pressure: &empty,
            specific_energy: &empty,
        };
        assert!(matches!(
            plot_profiles(&path, "t", &prof, None, Units::Code),
            Err(PlotError::Empty { .. })
        ));

        let x = [0.0, 1.0, 2.0];
        let nan = [f64::NAN, f64::INFINITY, f64::NAN];
        let ok = [1.0, 2.0, 3.0];
        let all_nan = Profile {
            x: &nan,
            density: &nan,
            velocity: &nan,
            pressure: &nan,
            specific_energy: &nan,
        };
        let err = plot_profiles(&path, "t", &all_nan, None, Units::Code).unwrap_err();
        assert!(
            matches!(err, PlotError::NoFiniteData { count: 3, .. }),
            "{err}"
        );

        // One field all-NaN is enough to fail, and the message names it.
        let one_bad = Profile {
            x: &x,
            density: &ok,
            velocity: &nan,
            pressure: &ok,
            specific_energy: &ok,
        };
        let err = plot_profiles(&path, "t", &one_bad, None, Units::Code).unwrap_err();
        assert!(err.to_string().contains("velocity"), "{err}");

        // Some NaNs are skipped, not fatal.
        let some_nan = [1.0, f64::NAN, 3.0];
        let partial = Profile {
            x: &x,
            density: &some_nan,
            velocity: &ok,
            pressure: &ok,
            specific_energy: &ok,
        };
        plot_profiles(&path, "t", &partial, Some(&partial), Units::Code).unwrap();

        // Finite but enormous values whose span overflows are reported.
        let huge = [-f64::MAX, f64::MAX, 0.0];
        let overflow = Profile {
            x: &x,
            density: &huge,
            velocity: &ok,
            pressure: &ok,
            specific_energy: &ok,
        };
        let err = plot_profiles(&path, "t", &overflow, None, Units::Code).unwrap_err();
        assert!(matches!(err, PlotError::BadRange { .. }), "{err}");
    }

    #[test]
    fn io_error_names_the_path() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("no_such_dir").join("x.png");
        let parts = sod_like(10, 0.0);
        let err = plot_profiles(&path, "t", &parts.view(), None, Units::Code).unwrap_err();
        assert!(matches!(err, PlotError::Io { .. }), "{err}");
        assert!(err.to_string().contains("no_such_dir"), "{err}");
    }

    fn pt(t: f64, e: f64) -> SweepPoint {
        SweepPoint {
            wall_seconds: t,
            l1_density: e,
            label: format!("t={t} e={e}"),
        }
    }

    #[test]
    fn pareto_front_hand_made() {
        let series = vec![
            SweepSeries {
                name: "a".into(),
                points: vec![pt(1.0, 0.10), pt(2.0, 0.05), pt(4.0, 0.06), pt(8.0, 0.01)],
            },
            SweepSeries {
                name: "b".into(),
                points: vec![
                    pt(0.5, 0.20),
                    pt(2.0, 0.05), // duplicate of (0,1): kept
                    pt(3.0, 0.05), // same error, slower: dominated
                    pt(8.0, 0.02), // same time, worse: dominated
                    pt(f64::NAN, 0.0001),
                    pt(16.0, 0.005),
                ],
            },
            SweepSeries {
                name: "empty".into(),
                points: vec![],
            },
        ];
        assert_eq!(
            pareto_front(&series),
            vec![(1, 0), (0, 0), (0, 1), (1, 1), (0, 3), (1, 5)]
        );
        assert!(pareto_front(&[]).is_empty());
    }

    #[test]
    fn sweep_png_is_valid() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sweep.png");
        let series: Vec<SweepSeries> = (0..3)
            .map(|s| SweepSeries {
                name: format!("kernel {s} / grid"),
                points: (0..5)
                    .map(|i| {
                        let n = 100.0 * 2f64.powi(i);
                        pt(
                            1e-3 * n * (1.0 + s as f64),
                            0.5 / n * (1.0 + 0.3 * s as f64),
                        )
                    })
                    .chain([pt(-1.0, 0.1), pt(1.0, 0.0), pt(f64::INFINITY, 1.0)])
                    .collect(),
            })
            .collect();
        plot_sweep(&path, "sweep", &series).unwrap();
        let (w, h) = png_size(&path);
        assert!(w >= 1200 && h >= 900);

        // Degenerate: a single point, and all points equal.
        let one = [SweepSeries {
            name: "one".into(),
            points: vec![pt(2.0, 0.1), pt(2.0, 0.1)],
        }];
        plot_sweep(&dir.path().join("one.png"), "one", &one).unwrap();
    }

    #[test]
    fn sweep_errors() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.png");
        assert!(matches!(
            plot_sweep(&path, "t", &[]),
            Err(PlotError::Empty { .. })
        ));
        let bad = [SweepSeries {
            name: "bad".into(),
            points: vec![pt(0.0, 1.0), pt(1.0, -1.0), pt(f64::NAN, 1.0)],
        }];
        assert!(matches!(
            plot_sweep(&path, "t", &bad),
            Err(PlotError::NoPositiveData { count: 3, .. })
        ));
    }

    #[test]
    fn tick_choice_and_formatting() {
        let t = Ticks::linear((-0.55, 0.55), 8);
        assert_eq!(t.labels(), ["-0.4", "-0.2", "0.0", "0.2", "0.4"]);
        let t = Ticks::linear((-1.0, 1.0), 7);
        assert_eq!(t.labels(), ["-1.0", "-0.5", "0.0", "0.5", "1.0"]);
        let t = Ticks::linear((0.0, 1.05e5), 7);
        assert_eq!(t.labels()[1], "20000");
        let t = Ticks::linear((0.0, 3e6), 7);
        assert_eq!(t.format(1.5e6), "1.5e6");
        assert!(t.bold.len() <= 7 && t.bold.len() >= 2);

        let t = Ticks::log((0.012, 3.5), 10);
        assert_eq!(t.labels(), ["0.02", "0.05", "0.1", "0.2", "0.5", "1", "2"]);
        let t = Ticks::log((1e-7, 1e3), 10);
        assert!(t.bold.len() <= 10, "{:?}", t.labels());
        assert_eq!(t.labels(), ["10⁻⁶", "10⁻⁴", "10⁻²", "10⁰", "10²"]);
        let t = Ticks::log((1.2, 1.6), 10);
        assert!(t.bold.len() >= 2, "{:?}", t.labels());
        assert_eq!(t.labels()[0], "1.2");

        assert_eq!(format_shortest(0.002), "0.002");
        assert_eq!(format_shortest(20.0), "20");
        assert_eq!(format_shortest(2e-5), "2e-5");
        assert_eq!(format_shortest(0.30000000000000004), "0.3");
        assert_eq!(strip_negative_zero("-0.00".into()), "0.00");
    }
}
