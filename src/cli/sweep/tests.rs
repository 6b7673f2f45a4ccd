use super::*;
use crate::scene::SceneError;

#[test]
fn combinations_cover_every_value_and_failures_are_rows() {
    let mut base = Scene::seed();
    base.particles = 400;
    base.t_end = 0.004;
    let plan = SweepPlan {
        particles: vec![400],
        smoothing: vec![SmoothingScale::Neighbors(8), SmoothingScale::Neighbors(300)],
        kernels: vec![KernelKind::CubicSpline, KernelKind::WendlandC4],
        finders: vec![FinderKind::Grid],
        varied: vec![("sph.cfl".to_string(), vec!["0.2".into(), "0.3".into()])],
    };
    assert_eq!(plan.combinations().len(), 8);
    let dir = tempfile::tempdir().unwrap();
    let mut seen = 0;
    let rows = run_sweep(&base, &plan, dir.path(), |_, total, _| {
        seen += 1;
        assert_eq!(total, 8);
    });
    assert_eq!(seen, 8);
    // k = 300 needs at least 601 particles: a row with its error, not a stop.
    for row in &rows {
        match row.smoothing {
            SmoothingScale::Neighbors(8) => {
                assert!(row.outcome.summary().is_some_and(|s| s.l1.is_some()))
            }
            _ => match &row.outcome {
                SweepOutcome::Rejected(error) => match error.as_ref() {
                    SceneError::Invalid { key, value, .. } => {
                        assert_eq!((key.as_str(), value.as_str()), ("particles", "400"));
                        assert!(row.outcome.to_string().contains("particles"));
                    }
                    other => panic!("{other}"),
                },
                other => panic!("{other:?}"),
            },
        }
    }
    let csv = to_csv(&rows);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 9);
    assert!(lines[0].starts_with("particles,neighbors,kernel,finder,sph.cfl,steps"));
    assert!(lines.iter().any(|l| l.contains("wendland-c4")));
    // At least one finished run is on the front, and no failed one.
    let front = pareto_rows(&rows);
    assert!(!front.is_empty());
    assert!(front.iter().all(|&i| rows[i].outcome.summary().is_some()));
    let (series, front) = figure_series(&rows);
    // The figure's front is the CSV's: one point per run on it.
    assert_eq!(front.len(), pareto_rows(&rows).len());
    plot::plot_sweep(&dir.path().join("sweep.png"), "test", &series, &front).unwrap();
    assert!(dir.path().join("sweep.png").exists());
}

#[test]
fn density_mode_rows_name_eta_not_k() {
    let mut base = Scene::seed();
    base.particles = 400;
    base.t_end = 0.002;
    base.sph.smoothing = crate::scene::SmoothingKind::Density;
    base.validate().unwrap();
    let plan = SweepPlan {
        particles: vec![400],
        smoothing: vec![base.sph.smoothing_scale()],
        kernels: vec![KernelKind::CubicSpline],
        finders: vec![FinderKind::Grid],
        varied: vec![("sph.eta".to_string(), vec!["1.0".into(), "1.5".into()])],
    };
    let dir = tempfile::tempdir().unwrap();
    let rows = run_sweep(&base, &plan, dir.path(), |_, _, _| {});
    let scales: Vec<SmoothingScale> = rows.iter().map(|r| r.smoothing).collect();
    assert_eq!(scales, [SmoothingScale::Eta(1.0), SmoothingScale::Eta(1.5)]);
    assert!(rows.iter().all(|r| r.outcome.summary().is_some()));
    let summary = rows[1].outcome.summary().unwrap();
    assert_eq!(summary.smoothing, SmoothingScale::Eta(1.5));
    let json = serde_json::to_string(summary).unwrap();
    assert!(
        json.contains("\"eta\":1.5") && !json.contains("neighbors"),
        "{json}"
    );
    let csv = to_csv(&rows);
    let lines: Vec<&str> = csv.lines().collect();
    assert!(
        lines[0].starts_with("particles,eta,kernel,finder,sph.eta,steps"),
        "{csv}"
    );
    assert!(
        lines[2].starts_with("400,1.5,cubic-spline,grid,1.5,"),
        "{csv}"
    );
    // A sweep over both modes has both columns, each row filling its own.
    let mut mixed = rows[..1].to_vec();
    mixed.push(SweepRow {
        smoothing: SmoothingScale::Neighbors(8),
        ..rows[0].clone()
    });
    let csv = to_csv(&mixed);
    let lines: Vec<&str> = csv.lines().collect();
    assert!(
        lines[0].starts_with("particles,neighbors,eta,kernel"),
        "{csv}"
    );
    assert!(lines[1].starts_with("400,,1,cubic-spline"), "{csv}");
    assert!(lines[2].starts_with("400,8,,cubic-spline"), "{csv}");
}

#[test]
fn vary_needs_a_key_and_values() {
    assert!(parse_vary("sph.alpha=0.5,1").is_ok());
    assert!(parse_vary("sph.alpha").is_err());
    assert!(parse_vary("=1").is_err());
    assert!(parse_vary("sph.alpha=1,").is_err());
    let error = parse_vary("particles=400,800").unwrap_err().to_string();
    assert!(error.contains("use --particles 400,800"), "{error}");
}

#[test]
fn a_sweep_over_the_interface_phase_has_a_spread() {
    let mut base = Scene::seed();
    base.particles = 400;
    base.t_end = 0.004;
    base.snapshot_every = 0.004;
    let plan = SweepPlan {
        particles: vec![400],
        smoothing: vec![SmoothingScale::Neighbors(8)],
        kernels: vec![KernelKind::CubicSpline],
        finders: vec![FinderKind::Grid],
        varied: vec![(
            "interface_phase".to_string(),
            vec!["0".into(), "0.5".into(), "1".into()],
        )],
    };
    let dir = tempfile::tempdir().unwrap();
    let rows = run_sweep(&base, &plan, dir.path(), |_, _, _| {});
    // Phase 1 is refused naming the key; the other two make one series.
    match &rows[2].outcome {
        SweepOutcome::Rejected(error) => assert!(error.to_string().contains("interface_phase")),
        other => panic!("{other:?}"),
    }
    let series = phase_spread(&rows);
    assert_eq!(series.len(), 1);
    assert_eq!(series[0].runs.len(), 2);
    let rho: Vec<f64> = rows[..2]
        .iter()
        .map(|row| row.outcome.record().unwrap().l1.unwrap().rho)
        .collect();
    // The phase moves the error, and the spread is made of those two runs.
    assert_ne!(rho[0], rho[1]);
    let (mean, min, max) = series[0].spread(0);
    assert_eq!((min, max), (rho[0].min(rho[1]), rho[0].max(rho[1])));
    assert_eq!(mean, 0.5 * (rho[0] + rho[1]));
    assert!(phase_spread_csv(&series)
        .lines()
        .nth(1)
        .unwrap()
        .contains(",2,0 0.5,"));
}
