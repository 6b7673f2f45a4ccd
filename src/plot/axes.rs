//! Axes and text fitting: the hand-written parts of the figures that plotters lacks.
//!
//! - Axis ranges (`linear_range`, `log_range`) from the data, padded, with a
//!   non-degenerate window for constant data; no data, or none that can go on the axis,
//!   is a [`PlotError`].
//! - Ticks (`Ticks`) and their labels: linear 1-2-5 ticks with a light grid at a
//!   fifth (or quarter) of the step and labels whose precision matches the step, and
//!   logarithmic ticks that stay readable over less than a decade (1-2-5 or 1…9 × 10^k,
//!   down to plain linear ticks within a factor of two), where plotters' log axis
//!   labels only powers of ten. Plotters' own linear axis does not give the same
//!   figure: its light lines are the finest 1-2-5 step under a fixed count, not a
//!   fixed subdivision of the bold step (no count matched this grid on more than 82 %
//!   of 40 000 random ranges), its default labels do not follow the step, and its
//!   bold ticks, though the same 1-2-5 choice, lose the last tick to rounding on about
//!   0.1 % of ranges (3.0 … 3.8 for 2.86 … 4.12). So `Axis` hands plotters
//!   precomputed ticks.
//! - Text fitting: `fit_text` shrinks a title or legend entry, then shortens it with
//!   "…", until it fits a width; `widest` and `text_top` measure and place text.

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::prelude::*;

use super::error::PlotError;
use super::style::{font, to_msg, Area};

/// The x and y ranges of a figure's axes.
pub(super) type Ranges = ((f64, f64), (f64, f64));

/// Axis range for the finite ones of `values`: padded by 5 % of the span, and widened
/// around the value when the data are (nearly) constant. No values, or none finite, is
/// an error: there would be nothing on the axis.
pub(super) fn linear_range(what: &str, values: &[f64]) -> Result<(f64, f64), PlotError> {
    let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    on_axis(what, values, &finite, |what, count| {
        PlotError::NoFiniteData { what, count }
    })?;
    let (lo, hi) = min_max(&finite);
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

/// Log-axis range for the finite positive ones of `values`, padded by 5 % of the span
/// in decades, half a decade each way for constant data. No values, or none finite and
/// positive, is an error: there would be nothing on the axis.
pub(super) fn log_range(what: &str, values: &[f64]) -> Result<(f64, f64), PlotError> {
    let usable: Vec<f64> = values
        .iter()
        .copied()
        .filter(|v| v.is_finite() && *v > 0.0)
        .collect();
    on_axis(what, values, &usable, |what, count| {
        PlotError::NoPositiveData { what, count }
    })?;
    let (lo, hi) = min_max(&usable);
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

/// `range` (a log axis's, from [`log_range`]) widened where needed so that a labelled
/// tick of [`Ticks::log`] lies at or below `min` and at or above `max`: every point
/// then reads between two labels. The first candidate that does so is taken: the
/// range itself; within half a decade, widened to the next multiple of its own tick
/// step; widened to the nearest value below (above) the data on a ladder, 1-2-3-5,
/// then 1-2-5, then powers of ten.
pub(super) fn log_range_with_ticks(
    range: (f64, f64),
    (min, max): (f64, f64),
    max_ticks: usize,
) -> (f64, f64) {
    let covers = |range: (f64, f64)| {
        let ticks = Ticks::log(range, max_ticks);
        match (ticks.bold.first(), ticks.bold.last()) {
            (Some(&first), Some(&last)) => {
                first <= min * (1.0 + 1e-9) && last >= max * (1.0 - 1e-9)
            }
            _ => false,
        }
    };
    if covers(range) {
        return range;
    }
    let ticks = Ticks::log(range, max_ticks);
    if ticks.bold.len() >= 2 && (range.1 / range.0).log10() <= 0.45 {
        let step = ticks.bold[1] - ticks.bold[0];
        let (lo, hi) = ((min / step).floor() * step, (max / step).ceil() * step);
        let widened = (
            range.0.min(lo * (1.0 - 1e-9)),
            range.1.max(hi * (1.0 + 1e-9)),
        );
        if lo > 0.0 && covers(widened) {
            return widened;
        }
    }
    let ladders: [&[f64]; 3] = [&[1.0, 2.0, 3.0, 5.0], &[1.0, 2.0, 5.0], &[1.0]];
    for ladder in ladders {
        let rungs = |v: f64| {
            let k = v.log10().floor() as i32;
            (k - 1..=k + 1).flat_map(move |k| ladder.iter().map(move |m| m * 10f64.powi(k)))
        };
        let below = rungs(min).filter(|&r| r <= min).fold(f64::NAN, f64::max);
        let above = rungs(max).filter(|&r| r >= max).fold(f64::NAN, f64::min);
        let widened = (range.0.min(below / 1.02), range.1.max(above * 1.02));
        if covers(widened) {
            return widened;
        }
    }
    range
}

/// `Err` when `values` is empty (`Empty`) or none of them can go on the axis (`none`).
fn on_axis(
    what: &str,
    values: &[f64],
    usable: &[f64],
    none: fn(String, usize) -> PlotError,
) -> Result<(), PlotError> {
    if values.is_empty() {
        return Err(PlotError::Empty {
            what: what.to_string(),
        });
    }
    if usable.is_empty() {
        return Err(none(what.to_string(), values.len()));
    }
    Ok(())
}

fn min_max(values: &[f64]) -> (f64, f64) {
    values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        })
}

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
pub(super) struct Ticks {
    /// Labelled ticks with a bold grid line.
    bold: Vec<f64>,
    /// Unlabelled minor grid lines.
    light: Vec<f64>,
    format: LabelFormat,
}

impl Ticks {
    /// At most `max_ticks` ticks at multiples of 1, 2 or 5 × 10^k in `[lo, hi]`.
    pub(super) fn linear((lo, hi): (f64, f64), max_ticks: usize) -> Self {
        let step = nice_step(lo, hi, max_ticks);
        let k = (step.log10() + 1e-9).floor() as i32;
        let mantissa = (step / 10f64.powi(k)).round();
        let sub = step / if mantissa == 2.0 { 4.0 } else { 5.0 };
        let mag = lo.abs().max(hi.abs());
        // Up to four digits before the point; 300000 is written 3.0e5.
        let format = if !(1e-3..1e4).contains(&mag) {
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
    pub(super) fn log(range: (f64, f64), max_ticks: usize) -> Self {
        Self::log_spaced(range, max_ticks, 0.0)
    }

    /// [`Ticks::log`] with labelled ticks at least `min_gap` decades apart (for an x
    /// axis, the decades its widest label takes): a ladder whose closest pair is nearer
    /// (2 and 3 of 1-2-3-5 are 0.18 decades apart) gives way to a coarser one.
    pub(super) fn log_spaced((lo, hi): (f64, f64), max_ticks: usize, min_gap: f64) -> Self {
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
                let plain = bold.iter().all(|v| (1e-3..1e4).contains(v));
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
        // Within a decade and a half, 1-2-3-5 puts a labelled tick near each end.
        if decades > 0.45 && decades <= 1.5 && min_gap <= (3.0f64 / 2.0).log10() {
            let c = gen_ticks(&[1.0, 2.0, 3.0, 5.0]);
            if (3..=max_ticks).contains(&c.len()) {
                let light = light_all9(&c);
                return shortest(c, light);
            }
        }
        // From 0.45 decades up, 1…9 would crowd the labels at the decade (900, 1000).
        if decades > 0.45 && min_gap <= 2f64.log10() {
            let c = gen_ticks(&[1.0, 2.0, 5.0]);
            if (2..=max_ticks).contains(&c.len()) {
                let light = light_all9(&c);
                return shortest(c, light);
            }
        }
        // Labels too wide for 1-2-5: 1-3, then powers of ten.
        if decades > 0.45 && min_gap > 2f64.log10() {
            // (Powers of ten, the last resort, even if only one falls in the range.)
            let ladders: [(&[f64], f64, usize); 2] =
                [(&[1.0, 3.0], 3f64.log10(), 2), (&[1.0], 1.0, 1)];
            for (ladder, gap, fewest) in ladders {
                let c = gen_ticks(ladder);
                if (min_gap <= gap || fewest == 1) && (fewest..=max_ticks).contains(&c.len()) {
                    let light = light_all9(&c);
                    return shortest(c, light);
                }
            }
        }
        if decades > 0.25 && min_gap <= (10f64 / 9.0).log10() {
            let c = gen_ticks(&all9);
            if (2..=max_ticks).contains(&c.len()) {
                return shortest(c, Vec::new());
            }
        }
        let lin = Self::linear((lo, hi), max_ticks.min(6));
        shortest(lin.bold, Vec::new())
    }

    pub(super) fn format(&self, v: f64) -> String {
        let s = match self.format {
            LabelFormat::Fixed(d) => format!("{v:.d$}"),
            LabelFormat::Scientific(_) if v == 0.0 => "0".to_string(),
            LabelFormat::Scientific(d) => format!("{v:.d$e}"),
            LabelFormat::Shortest => format_shortest(v),
            LabelFormat::PowerOfTen => power_of_ten(v),
        };
        strip_negative_zero(s)
    }

    /// The labelled ticks' values.
    #[cfg(test)]
    pub(super) fn labelled(&self) -> &[f64] {
        &self.bold
    }

    pub(super) fn labels(&self) -> Vec<String> {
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
/// 0.001…9999, otherwise `2e-5` style.
fn format_shortest(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let e = v.abs().log10().floor() as i32;
    let mut last = String::new();
    for sig in 1..=6i32 {
        last = if (-3..=3).contains(&e) {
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
pub(super) struct Axis {
    lo: f64,
    hi: f64,
    log: bool,
    bold: Vec<f64>,
    light: Vec<f64>,
}

impl Axis {
    pub(super) fn new((lo, hi): (f64, f64), log: bool, ticks: &Ticks) -> Self {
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

/// Width in pixels of the widest of `labels` in `style`.
pub(super) fn widest(area: &Area, labels: &[String], style: &TextStyle) -> u32 {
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
pub(super) fn text_top(center_y: i32, px: f64) -> i32 {
    center_y - (0.27 * px).round() as i32
}

/// `text` at the largest size from `px` down to `min_px` (steps of 2 px)
/// that fits in `max_w` pixels, shortened with "…" if even `min_px` is too wide.
pub(super) fn fit_text(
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

#[cfg(test)]
mod tests;
