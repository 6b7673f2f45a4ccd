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
    validate_profile("particles", particles)?;
    if let Some(e) = exact {
        validate_profile("exact", e)?;
    }
    let panels = build_panels(particles, exact, units, window)?;
    render_png(path, PROFILE_SIZE, |root| {
        draw_profiles(root, title, &panels)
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

fn draw_profiles(root: &Area, title: &str, panels: &[Panel]) -> DrawResult {
    let (width, _) = root.dim_in_pixel();
    let (header, body) = root.split_vertically(84);

    // Legend in the header, right-aligned, so it never covers data.
    let has_exact = panels.iter().any(|p| !p.exact.is_empty());
    let has_window = panels.iter().any(|p| p.window.is_some());
    let legend = font(LEGEND_PX).color(&BLACK);
    let part_label = "SPH particles";
    let exact_label = "exact solution";
    let window_label = "L1 window";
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
mod tests {
    use super::*;
    use crate::plot::testing::{assert_inside, ink_at_edge, png_size};

    /// At N = 7200 with the exact line and the L1 window, in both units: every particle
    /// and exact sample inside its panel's axes, no text cut off by the image's edge.
    #[test]
    fn every_point_inside_the_axes_and_nothing_clipped() {
        let dir = tempfile::tempdir().unwrap();
        let parts = sod_like(7200, 0.02);
        let exact = sod_like(2000, 0.0);
        for units in [Units::Code, Units::Si] {
            let window = Some((-0.3, 0.4));
            let panels = build_panels(&parts.view(), Some(&exact.view()), units, window).unwrap();
            for panel in &panels {
                let points = panel.particles.iter().chain(panel.exact.iter().flatten());
                assert_inside(
                    &panel.caption,
                    points.copied(),
                    (panel.x_range, panel.y_range),
                );
            }
            let path = dir.path().join(format!("{units:?}.png"));
            let title =
                "sod-matched — t = 0.2000 — N = 7200, grid finder, η = 1 (exact valid to t = 0.2)";
            plot_profiles_in_window(
                &path,
                title,
                &parts.view(),
                Some(&exact.view()),
                units,
                window,
            )
            .unwrap();
            assert_eq!(
                ink_at_edge(&path, 3),
                None,
                "{units:?}: text at the image's edge"
            );
        }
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
        assert!(std::fs::metadata(&path).unwrap().len() > 10_000);
        // No temporary file left behind.
        let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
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
}
