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
    let err = plot_profiles(&dir.path().join("a.png"), "t", &prof, None, Units::Code).unwrap_err();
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
