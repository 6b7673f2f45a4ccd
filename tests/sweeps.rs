//! Sweeps run through the library: every combination a row, failures rows with their
//! error, the table, the front, the phase spread, and the provenance of each run.

use sph1d::plot;
use sph1d::scene::{FinderKind, KernelKind, Scene, SceneError, SmoothingScale};
use sph1d::study::execute::{execute, Execution};
use sph1d::study::pareto::{figure_series, pareto_rows};
use sph1d::study::phase_spread::{phase_spread, phase_spread_csv};
use sph1d::study::plan::{SweepOutcome, SweepPlan, SweepRow};
use sph1d::study::table::to_csv;

/// Every row of `plan` on `base`, run one after another into `out`, and the number of
/// progress reports.
fn run_sweep(base: &Scene, plan: &SweepPlan, out: &std::path::Path) -> (Vec<SweepRow>, usize) {
    let mut reports = 0;
    let total = plan.combinations().len();
    let mut progress = |done: usize, all: usize, _: usize, _: &SweepRow| {
        reports += 1;
        assert_eq!((done, all), (reports, total));
    };
    let rows = execute(base, plan, out, &Execution::default(), &mut progress);
    (rows.into_iter().map(|(_, row)| row).collect(), reports)
}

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
    let (rows, seen) = run_sweep(&base, &plan, dir.path());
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
    base.sph.smoothing = sph1d::scene::SmoothingKind::Density;
    base.validate().unwrap();
    let plan = SweepPlan {
        particles: vec![400],
        smoothing: vec![base.sph.smoothing_scale()],
        kernels: vec![KernelKind::CubicSpline],
        finders: vec![FinderKind::Grid],
        varied: vec![("sph.eta".to_string(), vec!["1.0".into(), "1.5".into()])],
    };
    let dir = tempfile::tempdir().unwrap();
    let (rows, _) = run_sweep(&base, &plan, dir.path());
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
    let (rows, _) = run_sweep(&base, &plan, dir.path());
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

/// A finished run of this build is kept; `rerun`, or a run made by another build, runs
/// it again, and every row records the provenance of its run.
#[test]
fn finished_runs_are_kept_unless_rerun_or_made_by_another_build() {
    let mut base = Scene::seed();
    base.particles = 400;
    base.t_end = 0.002;
    base.snapshot_every = 0.002;
    let plan = SweepPlan {
        particles: vec![400],
        smoothing: vec![SmoothingScale::Neighbors(8)],
        kernels: vec![KernelKind::CubicSpline],
        finders: vec![FinderKind::Grid],
        varied: Vec::new(),
    };
    let dir = tempfile::tempdir().unwrap();
    let once = |rerun: bool| {
        let execution = Execution {
            rerun,
            ..Execution::default()
        };
        let mut progress = |_: usize, _: usize, _: usize, _: &SweepRow| {};
        let rows = execute(&base, &plan, dir.path(), &execution, &mut progress);
        rows.into_iter().next().unwrap().1.outcome
    };
    let first = once(false);
    assert!(matches!(first, SweepOutcome::Finished(_)), "{first:?}");
    let made = first.record().unwrap().provenance;
    assert_eq!(made, sph1d::provenance::Provenance::current());
    assert!(matches!(once(false), SweepOutcome::Recorded(_)));
    assert!(matches!(once(true), SweepOutcome::Finished(_)));
    // The summary of a run made by another version: run again.
    let summary = dir.path().join("runs/000/summary.json");
    let text = std::fs::read_to_string(&summary).unwrap();
    let version = format!("\"version\": \"{}\"", made.version);
    assert!(text.contains(&version), "{text}");
    std::fs::write(
        &summary,
        text.replace(&version, "\"version\": \"0.0.0-other\""),
    )
    .unwrap();
    assert!(matches!(once(false), SweepOutcome::Finished(_)));
    assert!(matches!(once(false), SweepOutcome::Recorded(_)));
    let csv = to_csv(&[SweepRow {
        outcome: once(false),
        ..plan.combinations().remove(0)
    }]);
    let line = csv.lines().nth(1).unwrap();
    assert!(
        line.contains(&format!(
            ",{},{},{},",
            made.version, made.commit, made.lanes
        )),
        "{csv}"
    );
}
