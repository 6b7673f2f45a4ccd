//! Log-log figures of measured points with their fitted power laws: `sph1d scaling`'s
//! time per step against $N$ (`scaling.png`, one panel) and a sweep's L1 norms against
//! $N$ (`convergence.png`, one panel per quantity, two columns); with a linear x axis,
//! a sweep's L1 norms against the interface phase (`phase_spread.png`, no fits).
//!
//! Each [`PowerLawLine`] is drawn as markers joined by a solid line in its colour, and
//! its fit $y = c\,x^p$, when it has one, as a dashed line of the same colour across the
//! line's $x$ range; the legend, in a column beside the plot so that it covers no data,
//! has the line's name (which the caller gives the exponent) and an entry for the
//! dashed fits. The fit is an input: this module draws what it is given and computes
//! nothing (the fit is [`crate::study::fit`]'s). Axes are the axes of [`super::axes`],
//! logarithmic (the x axis linear where the panel says so); points that cannot go on
//! the axes are skipped.

use std::path::Path;

use plotters::prelude::*;

use super::axes::{
    fit_text, linear_range, log_range, log_range_with_ticks, text_top, widest, Axis, Ranges, Ticks,
};
use super::error::PlotError;
use super::markers::{draw_marker, series_style};
use super::render::{draw_title, render_png};
use super::style::{font, to_msg, Area, DrawResult, AXIS_DESC_PX, GRID_BOLD, GRID_LIGHT, TICK_PX};

/// Width of the figure in pixels; a panel row is [`PANEL_HEIGHT`] high (one panel
/// alone: 1000).
const WIDTH: u32 = 1600;
/// Height of one row of panels when there are several.
const PANEL_HEIGHT: u32 = 620;
/// Height of the title line.
const HEADER: u32 = 84;
/// Legend text size, and the smallest it is shrunk to before names are shortened.
const LEGEND_TEXT_PX: f64 = 22.0;
const LEGEND_MIN_PX: f64 = 16.0;
/// The legend entry of the dashed lines.
const FIT_LABEL: &str = "dashed: fit y = c·x^p";

/// One measured series and its fit.
#[derive(Debug, Clone, PartialEq)]
pub struct PowerLawLine {
    /// Legend entry, e.g. `"grid, step, 2 threads: p = 1.02"`.
    pub name: String,
    /// The points $(x, y)$.
    pub points: Vec<(f64, f64)>,
    /// The fit $y = c\,x^p$ as $(p, c)$, drawn dashed over the points' $x$ range.
    pub fit: Option<(f64, f64)>,
}

/// One log-log panel.
#[derive(Debug, Clone, PartialEq)]
pub struct PowerLawPanel {
    /// The x axis' description.
    pub x_desc: String,
    /// Whether the x axis is logarithmic (the y axis always is).
    pub x_log: bool,
    /// The y axis' description.
    pub y_desc: String,
    /// The series.
    pub lines: Vec<PowerLawLine>,
}

/// Whether a point can go on a panel's axes: finite, y > 0, and x > 0 on a log x axis.
fn usable(x_log: bool) -> impl Fn(&(f64, f64)) -> bool {
    move |&(x, y)| x.is_finite() && y.is_finite() && (x > 0.0 || !x_log) && y > 0.0
}

/// Draws `panels` (one: 1600×1000 px; more: two columns of 1600×620 px rows) under
/// `title` to the PNG `path`. No panel, or a panel without a point that can go on log
/// axes, is an error.
pub fn plot_power_laws(
    path: &Path,
    title: &str,
    panels: &[PowerLawPanel],
) -> Result<(), PlotError> {
    if panels.is_empty() {
        return Err(PlotError::Empty {
            what: title.to_string(),
        });
    }
    let ranges = panels
        .iter()
        .map(panel_ranges)
        .collect::<Result<Vec<_>, _>>()?;
    let (columns, rows) = match panels.len() {
        1 => (1, 1),
        n => (2, n.div_ceil(2)),
    };
    let height = match rows * columns {
        1 => 1000,
        _ => HEADER + PANEL_HEIGHT * rows as u32,
    };
    render_png(path, (WIDTH, height), |root| {
        let (header, body) = root.split_vertically(HEADER);
        draw_title(&header, title, 0)?;
        let areas = body.split_evenly((rows, columns));
        for ((panel, &(x_range, y_range)), area) in panels.iter().zip(&ranges).zip(&areas) {
            draw_panel(area, panel, x_range, y_range)?;
        }
        Ok(())
    })
}

/// Most labelled ticks on a panel's axes.
const MAX_TICKS: usize = 8;

/// A legend entry as the lines it takes when it is too long for one line of which
/// `fits` says whether it fits: the name, wrapped after its commas, then the exponent
/// after the last ": " (`"grid, step: p = 1.02"`) on a line of its own.
fn entry_lines(name: &str, fits: impl Fn(&str) -> bool) -> Vec<String> {
    let (head, tail) = match name.rsplit_once(": ") {
        Some((head, tail)) => (format!("{head}:"), Some(tail)),
        None => (name.to_string(), None),
    };
    let mut lines: Vec<String> = Vec::new();
    for word in head.split_inclusive(", ") {
        match lines.last_mut() {
            Some(line) if fits(format!("{line}{word}").trim_end()) => line.push_str(word),
            _ => lines.push(word.to_string()),
        }
    }
    let mut lines: Vec<String> = lines.iter().map(|l| l.trim_end().to_string()).collect();
    lines.extend(tail.map(str::to_string));
    lines
}

/// The x and y ranges of a panel's axes: every usable point of its lines, padded.
fn panel_ranges(panel: &PowerLawPanel) -> Result<Ranges, PlotError> {
    let total: usize = panel.lines.iter().map(|l| l.points.len()).sum();
    if total == 0 {
        return Err(PlotError::Empty {
            what: panel.y_desc.clone(),
        });
    }
    let (xs, ys): (Vec<f64>, Vec<f64>) = panel
        .lines
        .iter()
        .flat_map(|l| l.points.iter().copied())
        .filter(usable(panel.x_log))
        .unzip();
    if xs.is_empty() {
        return Err(PlotError::NoPositiveData {
            what: panel.y_desc.clone(),
            count: total,
        });
    }
    let x_range = match panel.x_log {
        true => log_range(&panel.x_desc, &xs)?,
        false => linear_range(&panel.x_desc, &xs)?,
    };
    let y_extremes = ys.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &y| {
        (lo.min(y), hi.max(y))
    });
    let y_range = log_range(&panel.y_desc, &ys)?;
    Ok((
        x_range,
        log_range_with_ticks(y_range, y_extremes, MAX_TICKS),
    ))
}

fn draw_panel(
    area: &Area,
    panel: &PowerLawPanel,
    x_range: (f64, f64),
    y_range: (f64, f64),
) -> DrawResult {
    // Legend column on the right, at most 30 % of the panel; an entry too long for it
    // goes on two lines, split before its exponent ("name: p = 1.02").
    let (width, _) = area.dim_in_pixel();
    let has_fit = panel.lines.iter().any(|l| l.fit.is_some());
    let mut pieces: Vec<String> = panel
        .lines
        .iter()
        .flat_map(|l| entry_lines(&l.name, |_| false))
        .collect();
    if has_fit {
        pieces.push(FIT_LABEL.to_string());
    }
    let legend_style = font(LEGEND_TEXT_PX).color(&BLACK);
    let legend_w = (widest(area, &pieces, &legend_style) + 76).clamp(180, width * 3 / 10);
    let (plot_area, legend_area) = area.split_horizontally(width - legend_w);

    let yt = Ticks::log(y_range, MAX_TICKS);
    let tick_style = font(TICK_PX).color(&BLACK);
    let y_labels = yt.labels();
    let y_area = widest(area, &y_labels, &tick_style) + AXIS_DESC_PX as u32 + 40;
    // On a log x axis, labelled ticks at least a label's width (and a gap) apart.
    let xt = match panel.x_log {
        true => {
            let plot_px = (width - legend_w).saturating_sub(y_area + 38).max(1) as f64;
            let per_decade = plot_px / (x_range.1 / x_range.0).log10();
            let labels = Ticks::log(x_range, MAX_TICKS).labels();
            let label_px = widest(area, &labels, &tick_style) as f64 + 16.0;
            Ticks::log_spaced(x_range, MAX_TICKS, label_px / per_decade)
        }
        false => Ticks::linear(x_range, MAX_TICKS),
    };
    let mut chart = ChartBuilder::on(&plot_area)
        .margin_top(18)
        .margin_right(30)
        .margin_left(8)
        .margin_bottom(8)
        .x_label_area_size(TICK_PX as u32 + AXIS_DESC_PX as u32 + 34)
        .y_label_area_size(y_area)
        .build_cartesian_2d(
            Axis::new(x_range, panel.x_log, &xt),
            Axis::new(y_range, true, &yt),
        )
        .map_err(to_msg)?;
    let fx = |v: &f64| xt.format(*v);
    let fy = |v: &f64| yt.format(*v);
    chart
        .configure_mesh()
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .x_desc(panel.x_desc.as_str())
        .y_desc(panel.y_desc.as_str())
        .label_style(tick_style)
        .axis_desc_style(font(AXIS_DESC_PX).color(&BLACK))
        .bold_line_style(GRID_BOLD.stroke_width(1))
        .light_line_style(GRID_LIGHT.stroke_width(1))
        .axis_style(BLACK.stroke_width(1))
        .draw()
        .map_err(to_msg)?;
    for (i, line) in panel.lines.iter().enumerate() {
        let (color, shape) = series_style(i);
        let points: Vec<(f64, f64)> = line
            .points
            .iter()
            .copied()
            .filter(usable(panel.x_log))
            .collect();
        chart
            .draw_series(LineSeries::new(
                points.iter().copied(),
                color.stroke_width(2),
            ))
            .map_err(to_msg)?;
        if let Some((exponent, prefactor)) = line.fit {
            let (lo, hi) = points.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), p| {
                (lo.min(p.0), hi.max(p.0))
            });
            if lo < hi {
                let at = |x: f64| (x, prefactor * x.powf(exponent));
                let ends = [at(lo), at(hi)];
                if ends.iter().all(usable(panel.x_log)) {
                    chart
                        .draw_series(DashedLineSeries::new(ends, 10, 7, color.stroke_width(2)))
                        .map_err(to_msg)?;
                }
            }
        }
        for &p in &points {
            draw_marker(chart.plotting_area(), p, shape, 7, color).map_err(to_msg)?;
        }
    }
    // Legend: marker on a solid line per series, then the dashed fits.
    const TEXT_X: i32 = 66;
    let row = 36;
    let mut y = 40;
    let max_w = legend_w as i32 - TEXT_X - 10;
    // Draws an entry at `y`, on two lines if it does not fit on one; returns the
    // height it took.
    let fits_at = |text: &str, size: f64| {
        legend_area
            .estimate_text_size(text, &font(size))
            .is_ok_and(|(w, _)| w as i32 <= max_w)
    };
    // An entry that fits on one line, shrunk if need be, stays on one; a longer one
    // wraps into lines that fit at the full size, so that its lines match.
    let entry = |y: i32, text: &str| -> Result<i32, String> {
        let lines = if fits_at(text, LEGEND_MIN_PX) {
            vec![text.to_string()]
        } else {
            entry_lines(text, |line| fits_at(line, LEGEND_TEXT_PX))
        };
        let mut at = y;
        for line in &lines {
            let (line, size) = fit_text(&legend_area, line, LEGEND_TEXT_PX, LEGEND_MIN_PX, max_w)?;
            legend_area
                .draw(&Text::new(
                    line,
                    (TEXT_X, text_top(at, size)),
                    font(size).color(&BLACK),
                ))
                .map_err(to_msg)?;
            at += 26;
        }
        Ok(row + 26 * (lines.len() as i32 - 1))
    };
    for (i, line) in panel.lines.iter().enumerate() {
        let (color, shape) = series_style(i);
        legend_area
            .draw(&PathElement::new(
                vec![(6, y), (54, y)],
                color.stroke_width(2),
            ))
            .map_err(to_msg)?;
        draw_marker(&legend_area, (30, y), shape, 7, color).map_err(to_msg)?;
        y += entry(y, &line.name)?;
    }
    if has_fit {
        legend_area
            .draw(&plotters::element::DashedPathElement::new(
                vec![(6, y), (54, y)],
                10,
                7,
                BLACK.stroke_width(2),
            ))
            .map_err(to_msg)?;
        entry(y, FIT_LABEL)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::testing::{assert_inside, files_in, ink_at_edge, png_size};

    /// Every panel's y axis has a labelled tick at or below its lowest point and at or
    /// above its highest: a convergence panel from 5e-3 down to 6.9e-4 (where 1-2-3-5
    /// ticks of the padded range stop at 1e-3), one within a factor of 1.3, one over
    /// four decades.
    #[test]
    fn labelled_ticks_bracket_every_panel_s_points() {
        for ys in [
            vec![5.0e-3, 2.6e-3, 1.3e-3, 6.9e-4],
            vec![4.1e-4, 3.6e-4, 3.2e-4],
            vec![2.3e-1, 1.1e-2, 4.0e-4, 7.7e-5],
        ] {
            let panel = PowerLawPanel {
                x_log: true,
                x_desc: "particles N".into(),
                y_desc: "L₁ error of u".into(),
                lines: vec![PowerLawLine {
                    name: "a".into(),
                    points: ys
                        .iter()
                        .enumerate()
                        .map(|(i, &y)| (800.0 * 2f64.powi(i as i32), y))
                        .collect(),
                    fit: None,
                }],
            };
            let (_, y_range) = panel_ranges(&panel).unwrap();
            let ticks = Ticks::log(y_range, MAX_TICKS);
            let values = ticks.labelled();
            let (lo, hi) = ys
                .iter()
                .fold((f64::INFINITY, 0.0f64), |(a, b), &y| (a.min(y), b.max(y)));
            assert!(
                values.first().is_some_and(|&t| t <= lo),
                "{ys:?}: {ticks:?}"
            );
            assert!(values.last().is_some_and(|&t| t >= hi), "{ys:?}: {ticks:?}");
            assert!(y_range.0 <= lo && y_range.1 >= hi);
        }
    }

    /// A legend entry too long for its column wraps after its commas, the exponent on
    /// a line of its own, so that nothing is cut.
    #[test]
    fn long_legend_entries_wrap_after_commas() {
        let fits = |s: &str| s.chars().count() <= 20;
        assert_eq!(
            entry_lines("eta=1, cubic-spline, grid, k=64: p = 1.00", fits),
            ["eta=1, cubic-spline,", "grid, k=64:", "p = 1.00"]
        );
        assert_eq!(
            entry_lines("grid step: p = 1.02", |_| false),
            ["grid step:", "p = 1.02"]
        );
        assert_eq!(entry_lines("N = 7200, k=3", |_| true), ["N = 7200, k=3"]);
    }

    /// A scaling-like panel (rising, two finders, long names) and convergence-like
    /// panels (falling, N from 400 to 1600, where 900 and 1000 would collide): every
    /// point inside its axes, and no text cut off by the image's edge.
    #[test]
    fn points_inside_the_axes_and_no_text_clipped() {
        let dir = tempfile::tempdir().unwrap();
        let rising = PowerLawPanel {
            x_log: true,
            x_desc: "particles N".into(),
            y_desc: "wall time per step or search [s]".into(),
            lines: vec![
                line("sort step, 2 threads: p = 2.12", 2.0),
                line("sort search, 2 threads: p = 2.07", 2.0),
                line("grid step, 2 threads: p = 1.04", 1.0),
                line(
                    "grid search, a name far too long for any legend column: p = 1.07",
                    1.0,
                ),
            ],
        };
        let falling = |q: &str| PowerLawPanel {
            x_log: true,
            x_desc: "particles N".into(),
            y_desc: format!("L₁ error of {q}"),
            lines: vec![PowerLawLine {
                name: "cubic-spline, eta=1: p = 1.04".into(),
                points: vec![(400.0, 4e-3), (800.0, 2e-3), (1600.0, 1e-3)],
                fit: Some((-1.0, 1.6)),
            }],
        };
        // A phase spread: a linear x axis from 0, two series, no fits.
        let phases = |q: &str| PowerLawPanel {
            x_log: false,
            x_desc: "interface_phase φ".into(),
            y_desc: format!("L₁ error of {q}"),
            lines: [("N = 7200, k=3", 4.4e-4), ("N = 7200, eta=1", 4.6e-4)]
                .map(|(name, top)| PowerLawLine {
                    name: name.into(),
                    points: vec![
                        (0.0, 0.9 * top),
                        (0.25, top),
                        (0.5, 0.74 * top),
                        (0.75, 0.8 * top),
                    ],
                    fit: None,
                })
                .to_vec(),
        };
        let cases = [
            ("scaling.png", vec![rising]),
            (
                "convergence.png",
                ["ρ", "v", "P", "u"].map(falling).to_vec(),
            ),
            (
                "phase_spread.png",
                ["ρ", "v", "P", "u"].map(phases).to_vec(),
            ),
        ];
        for (name, panels) in cases {
            for panel in &panels {
                let points = panel.lines.iter().flat_map(|l| l.points.iter().copied());
                assert_inside(
                    name,
                    points.filter(usable(panel.x_log)),
                    panel_ranges(panel).unwrap(),
                );
            }
            let path = dir.path().join(name);
            plot_power_laws(
                &path,
                "a title: time per step against N, k = 64, 2 threads",
                &panels,
            )
            .unwrap();
            assert_eq!(
                ink_at_edge(&path, 3),
                None,
                "{name}: text at the image's edge"
            );
        }
        // A long name keeps its exponent: it is split before it, not cut off.
        assert_eq!(
            entry_lines("eta=1, cubic-spline, grid: p = 1.00", |s| s.len() <= 26),
            ["eta=1, cubic-spline, grid:", "p = 1.00"]
        );
    }

    fn line(name: &str, slope: f64) -> PowerLawLine {
        PowerLawLine {
            name: name.to_string(),
            points: [1e3, 1e4, 1e5]
                .iter()
                .map(|&n: &f64| (n, 1e-6 * n.powf(slope)))
                .chain([(0.0, 1.0), (1e4, f64::NAN)])
                .collect(),
            fit: Some((slope, 1e-6)),
        }
    }

    #[test]
    fn one_panel_and_four_panels_are_drawn() {
        let dir = tempfile::tempdir().unwrap();
        let one = [PowerLawPanel {
            x_log: true,
            x_desc: "particles N".into(),
            y_desc: "seconds per step".into(),
            lines: vec![line("sort: p = 2", 2.0), line("grid: p = 1", 1.0)],
        }];
        plot_power_laws(&dir.path().join("scaling.png"), "scaling", &one).unwrap();
        assert_eq!(png_size(&dir.path().join("scaling.png")), (1600, 1000));
        let four: Vec<PowerLawPanel> = ["rho", "v", "P", "u"]
            .iter()
            .map(|q| PowerLawPanel {
                x_log: true,
                x_desc: "particles N".into(),
                y_desc: format!("L1({q})"),
                lines: vec![line("p = 1", -1.0)],
            })
            .collect();
        plot_power_laws(&dir.path().join("convergence.png"), "orders", &four).unwrap();
        assert_eq!(
            png_size(&dir.path().join("convergence.png")),
            (1600, HEADER + 2 * PANEL_HEIGHT)
        );
        assert_eq!(files_in(dir.path()), ["convergence.png", "scaling.png"]);
    }

    #[test]
    fn nothing_to_draw_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.png");
        assert!(matches!(
            plot_power_laws(&path, "t", &[]),
            Err(PlotError::Empty { .. })
        ));
        let bad = [PowerLawPanel {
            x_log: true,
            x_desc: "N".into(),
            y_desc: "t".into(),
            lines: vec![PowerLawLine {
                name: "bad".into(),
                points: vec![(0.0, 1.0), (1.0, -1.0)],
                fit: None,
            }],
        }];
        assert!(matches!(
            plot_power_laws(&path, "t", &bad),
            Err(PlotError::NoPositiveData { count: 2, .. })
        ));
        assert!(files_in(dir.path()).is_empty());
    }
}
