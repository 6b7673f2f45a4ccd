//! Tests of the axes: tick choice, formatting, ranges and the figures drawn with them.

use super::*;
use crate::plot::testing::files_in;
use crate::plot::{plot_profiles, plot_sweep, Profile, SweepPoint, SweepSeries, Units};

/// Labelled log ticks keep the gap asked for: N from 180 to 3500 gives 1-2-3-5
/// ticks (2000 and 3000 0.18 decades apart) without one, 1-2-5 with a gap of 0.2
/// decades, 1-3 with 0.35 and powers of ten with 0.6.
#[test]
fn log_ticks_keep_their_gap() {
    let range = (180.0, 3500.0);
    assert_eq!(
        Ticks::log(range, 8).labels(),
        ["200", "300", "500", "1000", "2000", "3000"]
    );
    for (gap, expected) in [
        (0.2, &["200", "500", "1000", "2000"][..]),
        (0.35, &["300", "1000", "3000"][..]),
        (0.6, &["1000"][..]),
    ] {
        let ticks = Ticks::log_spaced(range, 8, gap);
        let close = ticks.bold.windows(2).any(|w| (w[1] / w[0]).log10() < gap);
        assert!(!close, "gap {gap}: {:?}", ticks.labels());
        if expected.len() > 1 {
            assert_eq!(ticks.labels(), expected, "gap {gap}");
        }
    }
}

#[test]
fn tick_choice_and_formatting() {
    let t = Ticks::linear((-0.55, 0.55), 8);
    assert_eq!(t.labels(), ["-0.4", "-0.2", "0.0", "0.2", "0.4"]);
    let t = Ticks::linear((-1.0, 1.0), 7);
    assert_eq!(t.labels(), ["-1.0", "-0.5", "0.0", "0.5", "1.0"]);
    let t = Ticks::linear((0.0, 1.05e5), 7);
    assert_eq!(t.labels()[1], "2.0e4");
    let t = Ticks::linear((0.0, 3.1e5), 7);
    assert_eq!(t.labels().last().unwrap(), "3.0e5");
    let t = Ticks::linear((0.0, 9000.0), 7);
    assert_eq!(t.labels()[1], "2000");
    let t = Ticks::linear((0.0, 3e6), 7);
    assert_eq!(t.format(1.5e6), "1.5e6");
    assert!(t.bold.len() <= 7 && t.bold.len() >= 2);

    let t = Ticks::log((0.012, 3.5), 10);
    assert_eq!(t.labels(), ["0.02", "0.05", "0.1", "0.2", "0.5", "1", "2"]);
    let t = Ticks::log((1e-7, 1e3), 10);
    assert!(t.bold.len() <= 10, "{:?}", t.labels());
    assert_eq!(t.labels(), ["10⁻⁶", "10⁻⁴", "10⁻²", "10⁰", "10²"]);
    // No 900 next to 1000; a tick near each end of a decade.
    let t = Ticks::log((370.0, 1730.0), 8);
    assert_eq!(t.labels(), ["500", "1000"]);
    let t = Ticks::log((2.5, 21.0), 10);
    assert_eq!(t.labels(), ["3", "5", "10", "20"]);
    let t = Ticks::log((1.2, 1.6), 10);
    assert!(t.bold.len() >= 2, "{:?}", t.labels());
    assert_eq!(t.labels()[0], "1.2");

    assert_eq!(format_shortest(0.002), "0.002");
    assert_eq!(format_shortest(20.0), "20");
    assert_eq!(format_shortest(20000.0), "2e4");
    assert_eq!(format_shortest(2e-5), "2e-5");
    assert_eq!(format_shortest(0.30000000000000004), "0.3");
    assert_eq!(strip_negative_zero("-0.00".into()), "0.00");
}

fn series_of(points: Vec<(f64, f64)>) -> Vec<SweepSeries> {
    vec![SweepSeries {
        name: "a series name long enough to need fitting into the legend column".into(),
        points: points
            .into_iter()
            .map(|(wall_seconds, l1_density)| SweepPoint {
                wall_seconds,
                l1_density,
                label: "N=100 k=8".into(),
            })
            .collect(),
    }]
}

#[test]
fn linear_ticks_have_no_figure_without_points_on_the_axes() {
    assert!(matches!(
        linear_range("x", &[]),
        Err(PlotError::Empty { .. })
    ));
    assert!(matches!(
        linear_range("x", &[f64::NAN, f64::INFINITY]),
        Err(PlotError::NoFiniteData { count: 2, .. })
    ));
    // The profile figure (linear axes) refuses the same, and writes nothing.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("profile.png");
    let empty: [f64; 0] = [];
    let none = Profile {
        x: &empty,
        density: &empty,
        velocity: &empty,
        pressure: &empty,
        specific_energy: &empty,
    };
    assert!(matches!(
        plot_profiles(&path, "t", &none, None, Units::Code),
        Err(PlotError::Empty { .. })
    ));
    let x = [0.0, 1.0];
    let off = [f64::NAN, f64::NEG_INFINITY];
    let off_axes = Profile {
        x: &x,
        density: &off,
        velocity: &off,
        pressure: &off,
        specific_energy: &off,
    };
    assert!(matches!(
        plot_profiles(&path, "t", &off_axes, None, Units::Code),
        Err(PlotError::NoFiniteData { count: 2, .. })
    ));
    assert!(files_in(dir.path()).is_empty());
}

#[test]
fn log_ticks_have_no_figure_without_points_on_the_axes() {
    assert!(matches!(log_range("t", &[]), Err(PlotError::Empty { .. })));
    assert!(matches!(
        log_range("t", &[0.0, -1.0, f64::NAN, f64::INFINITY]),
        Err(PlotError::NoPositiveData { count: 4, .. })
    ));
    // Within a decade, where the hand-written ticks matter, the sweep figure
    // still refuses points that are all off its log axes.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sweep.png");
    assert!(matches!(
        plot_sweep(&path, "t", &series_of(vec![]), &[]),
        Err(PlotError::Empty { .. })
    ));
    let off = series_of(vec![(1.2, 0.0), (1.5, -0.01), (0.0, 0.011)]);
    assert!(matches!(
        plot_sweep(&path, "t", &off, &[(0, 0), (0, 1)]),
        Err(PlotError::NoPositiveData { count: 3, .. })
    ));
    assert!(files_in(dir.path()).is_empty());
}

#[test]
fn fitted_labels_have_no_figure_without_points_on_the_axes() {
    // A title and a legend entry too long for the figure, and a front label, but
    // no point to draw them for: an error, not a figure of labels alone.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("labels.png");
    let title = "a title ".repeat(40);
    assert!(matches!(
        plot_sweep(&path, &title, &series_of(vec![]), &[]),
        Err(PlotError::Empty { .. })
    ));
    let off = series_of(vec![(f64::NAN, 0.1), (-1.0, 0.2)]);
    assert!(matches!(
        plot_sweep(&path, &title, &off, &[(0, 1)]),
        Err(PlotError::NoPositiveData { count: 2, .. })
    ));
    assert!(files_in(dir.path()).is_empty());
    // With one point on the axes the same labels are fitted and the figure drawn.
    let one = series_of(vec![(f64::NAN, 0.1), (2.0, 0.2)]);
    plot_sweep(&path, &title, &one, &[(0, 1)]).unwrap();
    assert_eq!(files_in(dir.path()), ["labels.png"]);
}
