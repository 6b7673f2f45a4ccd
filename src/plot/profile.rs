//! The shock-tube profile figure: density, velocity, pressure and specific internal
//! energy against position, 2×2 panels, the exact solution (if given) as a line and the
//! SPH particles as dots over it, the L1 window (if given) shaded.
//!
//! The panels use the linear axes of [`super::axes`], their ranges taken from the
//! particles and the exact solution together; non-finite samples are skipped, and the
//! exact line is broken where it is not finite.

use std::path::Path;

use plotters::prelude::*;

use super::axes::{linear_range, text_top, widest, Axis, Ticks};
use super::error::PlotError;
use super::input::{Profile, Units};
use super::render::{draw_title, render_png};
use super::style::{
    font, to_msg, Area, DrawResult, AXIS_DESC_PX, CAPTION_PX, GRID_BOLD, GRID_LIGHT, LEGEND_PX,
    TICK_PX,
};

/// Size of the profile figure in pixels (width, height).
const PROFILE_SIZE: (u32, u32) = (1600, 1200);

const PARTICLE_COLOR: RGBColor = RGBColor(31, 119, 180);
const EXACT_COLOR: RGBColor = RGBColor(0, 0, 0);

/// Scale factor applied to pressure and specific energy in [`Units::Si`] (the
/// original code's factor); velocity is scaled by its square root.
const SI_SCALE: f64 = 1e5;

const WINDOW_COLOR: RGBColor = RGBColor(255, 236, 179);

/// Draws a 2×2 figure (1600×1200 px) of density, velocity, pressure and
/// specific internal energy against x.
///
/// `particles` are drawn as small blue points over `exact` (if given; it is
/// expected on a fine, sorted x grid), a solid black line. `title`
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
    plot_profiles_in_window(path, title, particles, exact, units, None)
}

/// The legend's name of the points of a run's snapshot.
pub const PARTICLES_LABEL: &str = "SPH particles";

/// [`plot_profiles`] with the L1 window `A < x < B` (in code units) shaded in every panel
/// and named in the legend.
pub fn plot_profiles_in_window(
    path: &Path,
    title: &str,
    particles: &Profile,
    exact: Option<&Profile>,
    units: Units,
    window: Option<(f64, f64)>,
) -> Result<(), PlotError> {
    plot_samples_in_window(
        path,
        title,
        PARTICLES_LABEL,
        particles,
        exact,
        units,
        window,
    )
}

/// [`plot_profiles_in_window`] with the points named `label` in the legend instead of
/// [`PARTICLES_LABEL`]: the samples of an exact solution are no particles.
pub fn plot_samples_in_window(
    path: &Path,
    title: &str,
    label: &str,
    particles: &Profile,
    exact: Option<&Profile>,
    units: Units,
    window: Option<(f64, f64)>,
) -> Result<(), PlotError> {
    validate_profile("particles", particles)?;
    if let Some(e) = exact {
        validate_profile("exact", e)?;
    }
    let panels = build_panels(particles, exact, units, window)?;
    render_png(path, PROFILE_SIZE, |root| {
        draw_profiles(root, title, label, &panels)
    })
}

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
pub(super) struct Panel {
    caption: String,
    x_desc: String,
    y_desc: String,
    /// The shaded L1 window, in plotted units.
    window: Option<(f64, f64)>,
    pub(super) particles: Points,
    /// Runs of consecutive finite samples of the exact solution.
    pub(super) exact: Vec<Points>,
    pub(super) x_range: (f64, f64),
    pub(super) y_range: (f64, f64),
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

pub(super) fn build_panels(
    particles: &Profile,
    exact: Option<&Profile>,
    units: Units,
    window: Option<(f64, f64)>,
) -> Result<Vec<Panel>, PlotError> {
    // Units and scale factors of x, ρ, v, P, u.
    let (units_of, scales) = match units {
        Units::Code => (["(code units)"; 5], [1.0; 5]),
        Units::Si => (
            ["[m]", "[kg/m³]", "[m/s]", "[Pa]", "[J/kg]"],
            [1.0, 1.0, SI_SCALE.sqrt(), SI_SCALE, SI_SCALE],
        ),
    };
    let x_desc = format!("position x {}", units_of[0]);
    let fields = [
        (
            "density",
            "density",
            "ρ",
            units_of[1],
            Quantity::Density,
            scales[1],
        ),
        (
            "velocity",
            "velocity",
            "v",
            units_of[2],
            Quantity::Velocity,
            scales[2],
        ),
        (
            "pressure",
            "pressure",
            "P",
            units_of[3],
            Quantity::Pressure,
            scales[3],
        ),
        (
            "specific_energy",
            "specific internal energy",
            "u",
            units_of[4],
            Quantity::SpecificEnergy,
            scales[4],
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
            x_desc: x_desc.clone(),
            y_desc: format!("{symbol} {unit}"),
            window: window.map(|(a, b)| (a * scales[0], b * scales[0])),
            x_range: linear_range(&format!("{field}: x"), &xs)?,
            y_range: linear_range(&format!("{field}: values"), &ys)?,
            particles: pts,
            exact: runs,
        });
    }
    Ok(panels)
}

fn draw_profiles(root: &Area, title: &str, part_label: &str, panels: &[Panel]) -> DrawResult {
    let (width, _) = root.dim_in_pixel();
    let (header, body) = root.split_vertically(84);

    // Legend in the header, right-aligned, so it never covers data.
    let has_exact = panels.iter().any(|p| !p.exact.is_empty());
    let has_window = panels.iter().any(|p| p.window.is_some());
    let legend = font(LEGEND_PX).color(&BLACK);
    let exact_label = "exact solution";
    let window_label = "L₁ window";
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
    if has_window {
        x -= text_w(window_label)? + 90;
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
    let mut next = x + 26 + text_w(part_label)? + 50;
    if has_exact {
        let x = next;
        header
            .draw(&PathElement::new(
                vec![(x, y), (x + 44, y)],
                EXACT_COLOR.stroke_width(3),
            ))
            .map_err(to_msg)?;
        header
            .draw(&Text::new(exact_label, (x + 56, ty), legend.clone()))
            .map_err(to_msg)?;
        next = x + 56 + text_w(exact_label)? + 44;
    }
    if has_window {
        let x = next;
        header
            .draw(&Rectangle::new(
                [(x, y - 12), (x + 30, y + 12)],
                WINDOW_COLOR.filled(),
            ))
            .map_err(to_msg)?;
        header
            .draw(&Text::new(window_label, (x + 42, ty), legend.clone()))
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
        .x_desc(panel.x_desc.as_str())
        .y_desc(panel.y_desc.as_str())
        .label_style(tick_style)
        .axis_desc_style(font(AXIS_DESC_PX).color(&BLACK))
        .bold_line_style(GRID_BOLD.stroke_width(1))
        .light_line_style(GRID_LIGHT.stroke_width(1))
        .axis_style(BLACK.stroke_width(1))
        .draw()
        .map_err(to_msg)?;

    if let Some((a, b)) = panel.window {
        let (lo, hi) = panel.x_range;
        let (a, b) = (a.max(lo), b.min(hi));
        if a < b {
            let (y0, y1) = panel.y_range;
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(a, y0), (b, y1)],
                    WINDOW_COLOR.mix(0.6).filled(),
                )))
                .map_err(to_msg)?;
        }
    }
    for run in &panel.exact {
        chart
            .draw_series(LineSeries::new(
                run.iter().copied(),
                EXACT_COLOR.stroke_width(2),
            ))
            .map_err(to_msg)?;
    }
    let dot = PARTICLE_COLOR.mix(0.75).filled();
    chart
        .draw_series(panel.particles.iter().map(|&p| Circle::new(p, 2, dot)))
        .map_err(to_msg)?;
    Ok(())
}

#[cfg(test)]
mod tests;
