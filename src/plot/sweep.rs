//! The sweep figure: the density L1 error of each run against its wall time, log-log,
//! one colour and marker per series, the Pareto front joined, ringed and labelled.
//!
//! The front is an input: this module draws the front that `sph1d sweep` computes
//! ([`crate::study`]) and imports nothing from it. The axes are the log axes of
//! [`super::axes`]; the legend is a column beside the plot; the front's labels are
//! placed by `annotate_front` at the first candidate spot clear of other labels and,
//! if possible, of markers.

use std::path::Path;

use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters_backend::BackendCoord;

use super::axes::{fit_text, log_range, text_top, widest, Axis, Ranges, Ticks};
use super::error::PlotError;
use super::input::{SweepPoint, SweepSeries};
use super::markers::{draw_marker, series_style};
use super::render::{draw_title, render_png};
use super::style::{
    font, to_msg, Area, DrawResult, ANNOTATION_PX, AXIS_DESC_PX, GRID_BOLD, GRID_LIGHT, LEGEND_PX,
    TICK_PX,
};

/// Size of the sweep figure in pixels (width, height).
const SWEEP_SIZE: (u32, u32) = (1600, 1000);
/// Radius of the ring around Pareto-front points.
const FRONT_RING: u32 = 14;

/// Draws a log-log scatter (1600×1000 px) of the density L1 error against
/// wall-clock time, with the Pareto front `front` marked.
///
/// `front` holds the indices `(series, point)` of the front's points, as the caller
/// computed them (`sph1d sweep` does, [`crate::study::pareto::pareto_front`]); they are
/// drawn in order of wall time whatever their order here. Each series gets its own
/// colour and marker and a legend entry (the legend sits beside the plot, so it never
/// covers data). The front is joined by a bold dashed line, its points are ringed and
/// annotated with their labels, and it has its own legend entry. Points that are
/// non-finite or non-positive are skipped (so are front points that cannot be shown on
/// log axes), and a front label that fits nowhere without overlapping another label is
/// left out. An index in `front` that names no point is an error.
pub fn plot_sweep(
    path: &Path,
    title: &str,
    series: &[SweepSeries],
    front: &[(usize, usize)],
) -> Result<(), PlotError> {
    let total: usize = series.iter().map(|s| s.points.len()).sum();
    if total == 0 {
        return Err(PlotError::Empty {
            what: "sweep".to_string(),
        });
    }
    let (x_range, y_range) = axis_ranges(series, total)?;
    let mut shown: Vec<(usize, usize, &SweepPoint)> = Vec::with_capacity(front.len());
    for &(s, p) in front {
        let point = series
            .get(s)
            .and_then(|series| series.points.get(p))
            .ok_or(PlotError::FrontOutOfRange {
                series: s,
                point: p,
            })?;
        if usable(point) {
            shown.push((s, p, point));
        }
    }
    shown.sort_by(|a, b| {
        (a.2.wall_seconds.total_cmp(&b.2.wall_seconds))
            .then(a.2.l1_density.total_cmp(&b.2.l1_density))
            .then((a.0, a.1).cmp(&(b.0, b.1)))
    });
    let front: Vec<(usize, usize)> = shown.into_iter().map(|(s, p, _)| (s, p)).collect();
    render_png(path, SWEEP_SIZE, |root| {
        draw_sweep(root, title, series, &front, x_range, y_range, &usable)
    })
}

/// Whether a point can go on the log axes.
fn usable(p: &SweepPoint) -> bool {
    p.wall_seconds.is_finite()
        && p.l1_density.is_finite()
        && p.wall_seconds > 0.0
        && p.l1_density > 0.0
}

/// The x (wall time) and y (L1) ranges: every usable point, padded.
fn axis_ranges(series: &[SweepSeries], total: usize) -> Result<Ranges, PlotError> {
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
    Ok((
        log_range("sweep wall time", &tx)?,
        log_range("sweep L1(density)", &ty)?,
    ))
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
    let legend_w = (widest(root, &names, &legend_style) + 100).clamp(260, width * 3 / 10);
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
        let (color, shape) = series_style(i);
        for p in s.points.iter().filter(|p| usable(p)) {
            let at = (p.wall_seconds, p.l1_density);
            draw_marker(chart.plotting_area(), at, shape, 8, color).map_err(to_msg)?;
        }
    }

    annotate_front(root, &chart, series, front, &front_pts, usable)?;

    // Legend.
    const LEGEND_TEXT_X: i32 = 68;
    let row = 50;
    let mut y = 40;
    let ty = |y: i32| text_top(y, LEGEND_PX);
    let name_w = legend_w as i32 - LEGEND_TEXT_X - 12;
    for (i, s) in series.iter().enumerate() {
        let (color, shape) = series_style(i);
        draw_marker(&legend_area, (30, y), shape, 9, color).map_err(to_msg)?;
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

/// The text a point is annotated with: its label, unless every usable point has the
/// same label (it then tells the runs apart by nothing), when a front point is named
/// by its series and the others are not annotated.
pub(super) fn annotation(
    series: &[SweepSeries],
    (s, p): (usize, usize),
    on_front: bool,
    usable: &dyn Fn(&SweepPoint) -> bool,
) -> String {
    let mut labels = series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|p| usable(p))
        .map(|p| p.label.as_str());
    let first = labels.next().unwrap_or("");
    let informative = labels.any(|l| l != first);
    let point = &series[s].points[p];
    if informative {
        point.label.clone()
    } else if on_front {
        series[s].name.clone()
    } else {
        String::new()
    }
}

/// Writes the Pareto-front points' labels next to them, then those of the other
/// points, each at the first of a few candidate positions that stays inside the plot
/// and clear of other labels (and, for the other points, of markers). Labels that fit
/// nowhere are left out; the legend's marker still names the series.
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
    // (series, point), its coordinates, whether it is on the front.
    type Todo = ((usize, usize), (f64, f64), bool);
    let others: Vec<Todo> = series
        .iter()
        .enumerate()
        .flat_map(|(s, ser)| {
            ser.points
                .iter()
                .enumerate()
                .filter(|(_, q)| usable(q))
                .map(move |(p, q)| ((s, p), (q.wall_seconds, q.l1_density), false))
        })
        .filter(|(index, _, _)| !front.contains(index))
        .collect();
    let todo = front
        .iter()
        .zip(front_pts)
        .map(|(&index, &pt)| (index, pt, true))
        .chain(others);
    for ((s, p), pt, on_front) in todo {
        let label = &annotation(series, (s, p), on_front, usable);
        if label.is_empty() {
            continue;
        }
        let (cx, cy) = area.map_coordinate(&pt);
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
            .or_else(|| {
                near.iter()
                    .find(|b| on_front && free(b, false))
                    .map(|b| (*b, false))
            });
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
    use crate::plot::testing::{assert_inside, files_in, ink_at_edge, png_size};

    /// A sweep like `sod-matched`'s: eight series of one run each, all at the same N and
    /// k (so the runs' own labels tell them apart by nothing), long series names.
    fn same_resolution() -> Vec<SweepSeries> {
        (0..8)
            .map(|i| SweepSeries {
                name: format!(
                    "cfl={}, viscosity={}, conductivity={}",
                    [0.3, 0.8][i / 4],
                    ["constant", "morris-monaghan"][(i / 2) % 2],
                    i % 2 == 1
                ),
                points: vec![SweepPoint {
                    wall_seconds: 2.7 + 2.0 * i as f64,
                    l1_density: 4.2e-4 + 2e-5 * ((i * 5) % 8) as f64,
                    label: "N=7200 k=3".into(),
                }],
            })
            .collect()
    }

    #[test]
    fn every_point_inside_the_axes_labels_distinct_and_nothing_clipped() {
        let dir = tempfile::tempdir().unwrap();
        for (name, series, front) in [
            ("same.png", same_resolution(), vec![(0, 0), (4, 0), (2, 0)]),
            ("three.png", three_series(3), front_of(3)),
        ] {
            let total = series.iter().map(|s| s.points.len()).sum();
            let points = series
                .iter()
                .flat_map(|s| s.points.iter())
                .filter(|p| usable(p))
                .map(|p| (p.wall_seconds, p.l1_density));
            assert_inside(name, points, axis_ranges(&series, total).unwrap());
            let path = dir.path().join(name);
            plot_sweep(
                &path,
                "sod-matched: L1(ρ) at t = 0.2 against wall time, 1 thread",
                &series,
                &front,
            )
            .unwrap();
            assert_eq!(
                ink_at_edge(&path, 3),
                None,
                "{name}: text at the image's edge"
            );
        }
        // The front's points are named apart although their labels are the same.
        let series = same_resolution();
        let names: Vec<String> = [(0, 0), (4, 0), (2, 0)]
            .iter()
            .map(|&i| annotation(&series, i, true, &usable))
            .collect();
        assert!(
            names[0] != names[1] && names[1] != names[2] && names[0] != names[2],
            "{names:?}"
        );
        assert_eq!(annotation(&series, (1, 0), false, &usable), "");
        // Runs that differ in their labels are named by them, on the front or not.
        let three = three_series(2);
        assert_eq!(
            annotation(&three, (1, 2), false, &usable),
            three[1].points[2].label
        );
    }

    fn pt(t: f64, e: f64) -> SweepPoint {
        SweepPoint {
            wall_seconds: t,
            l1_density: e,
            label: format!("t={t} e={e}"),
        }
    }

    /// Three series of five runs each, and three runs that cannot go on log axes.
    fn three_series(count: usize) -> Vec<SweepSeries> {
        (0..count)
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
            .collect()
    }

    /// The Pareto front of [`three_series`]: the fastest run of each series (at a
    /// negative time), every zero-error run, and the first four runs of series 0.
    fn front_of(count: usize) -> Vec<(usize, usize)> {
        let mut front: Vec<(usize, usize)> = (0..count).flat_map(|s| [(s, 5), (s, 6)]).collect();
        front.extend((0..4).map(|p| (0, p)));
        front
    }

    #[test]
    fn sweep_png_is_valid() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sweep.png");
        let series = three_series(3);
        plot_sweep(&path, "sweep", &series, &front_of(3)).unwrap();
        let (w, h) = png_size(&path);
        assert!(w >= 1200 && h >= 900);

        // Degenerate: a single point, and all points equal.
        let one = [SweepSeries {
            name: "one".into(),
            points: vec![pt(2.0, 0.1), pt(2.0, 0.1)],
        }];
        plot_sweep(&dir.path().join("one.png"), "one", &one, &[(0, 0), (0, 1)]).unwrap();
        // No front at all is a figure too.
        plot_sweep(&dir.path().join("none.png"), "none", &series, &[]).unwrap();
        assert_eq!(files_in(dir.path()), ["none.png", "one.png", "sweep.png"]);
    }

    #[test]
    fn the_front_is_drawn_as_given_in_any_order() {
        let dir = tempfile::tempdir().unwrap();
        // Six series or more: every marker shape, the plus among them.
        let series = three_series(7);
        let front = front_of(7);
        let mut reversed = front.clone();
        reversed.reverse();
        let (a, b, c) = (
            dir.path().join("a.png"),
            dir.path().join("b.png"),
            dir.path().join("c.png"),
        );
        plot_sweep(&a, "sweep", &series, &front).unwrap();
        plot_sweep(&b, "sweep", &series, &reversed).unwrap();
        plot_sweep(&c, "sweep", &series, &front[..front.len() - 1]).unwrap();
        let read = |p: &Path| std::fs::read(p).unwrap();
        assert!(read(&a) == read(&b), "the front's order changed the figure");
        assert!(read(&a) != read(&c), "the front is not what was drawn");
    }

    #[test]
    fn sweep_errors() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.png");
        assert!(matches!(
            plot_sweep(&path, "t", &[], &[]),
            Err(PlotError::Empty { .. })
        ));
        let bad = [SweepSeries {
            name: "bad".into(),
            points: vec![pt(0.0, 1.0), pt(1.0, -1.0), pt(f64::NAN, 1.0)],
        }];
        assert!(matches!(
            plot_sweep(&path, "t", &bad, &[]),
            Err(PlotError::NoPositiveData { count: 3, .. })
        ));
        let series = three_series(2);
        for front in [[(0, 8)], [(2, 0)]] {
            let err = plot_sweep(&path, "t", &series, &front).unwrap_err();
            assert!(
                matches!(err, PlotError::FrontOutOfRange { series: s, point: p } if (s, p) == front[0]),
                "{err}"
            );
        }
        assert!(files_in(dir.path()).is_empty());
    }
}
