//! `sph1d scaling`: the table, the figure and the fits of a small run, the budget and
//! memory stops, and the refusal of bad input before anything is written.

use crate::common::{sph1d, stderr};

/// The rows of a CSV file as maps from column to value.
fn csv_rows(path: &std::path::Path) -> Vec<std::collections::HashMap<String, String>> {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header = reader.headers().unwrap().clone();
    reader
        .records()
        .map(|record| {
            let record = record.unwrap();
            header
                .iter()
                .map(String::from)
                .zip(record.iter().map(String::from))
                .collect()
        })
        .collect()
}

#[test]
fn scaling_writes_one_row_per_finder_and_n_and_fits_each_part() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("scaling");
    let output = sph1d(&[
        "scaling",
        "--particles",
        "1000,500,2000",
        "--neighbors",
        "16",
        "--steps",
        "2",
        "--threads",
        "1,2",
        "--out",
        out.to_str().unwrap(),
    ]);
    let errors = stderr(&output);
    assert_eq!(output.status.code(), Some(0), "{errors}");
    // stderr is a pipe here: plain lines, no progress bar.
    assert!(
        !errors.contains('\r') && !errors.contains('\x1b'),
        "{errors}"
    );
    let rows = csv_rows(&out.join("scaling.csv"));
    let points: Vec<(&str, &str, &str)> = rows
        .iter()
        .map(|r| {
            (
                r["threads"].as_str(),
                r["finder"].as_str(),
                r["particles"].as_str(),
            )
        })
        .collect();
    let mut expected = Vec::new();
    for threads in ["1", "2"] {
        for finder in ["sort", "grid"] {
            for n in ["500", "1000", "2000"] {
                expected.push((threads, finder, n));
            }
        }
    }
    assert_eq!(points, expected);
    for row in &rows {
        assert_eq!(row["neighbors"], "16");
        let step: f64 = row["seconds_per_step"].parse().unwrap();
        let search: f64 = row["search_seconds_per_step"].parse().unwrap();
        let rate: f64 = row["particle_updates_per_second"].parse().unwrap();
        let n: f64 = row["particles"].parse().unwrap();
        assert!(step > 0.0 && search > 0.0, "{row:?}");
        assert!((rate * step / n - 1.0).abs() < 1e-5, "{row:?}");
    }
    let stdout = String::from_utf8_lossy(&output.stdout);
    for part in ["sort step", "sort search", "grid step", "grid search"] {
        for threads in ["1 thread", "2 threads"] {
            let line = format!("{part}, {threads}: p = ");
            assert!(stdout.contains(&line), "{line} missing in\n{stdout}");
        }
    }
    assert!(out.join("scaling.png").metadata().unwrap().len() > 1000);
}

#[test]
fn scaling_stops_a_finder_at_the_budget_and_the_memory() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("scaling");
    // The sort finder's estimate at 2e5 is minutes; 4e9 particles need 900 GB.
    let output = sph1d(&[
        "scaling",
        "--particles",
        "500,200000,4000000000",
        "--neighbors",
        "8",
        "--steps",
        "1",
        "--budget",
        "5",
        "--out",
        out.to_str().unwrap(),
    ]);
    let errors = stderr(&output);
    assert_eq!(output.status.code(), Some(0), "{errors}");
    assert!(
        errors.contains("sort finder, ") && errors.contains(": not started at N = 200000 or above"),
        "{errors}"
    );
    assert!(errors.contains("over the budget of 5 s"), "{errors}");
    assert!(
        errors.contains("not started at N = 4000000000") && errors.contains("MemAvailable"),
        "{errors}"
    );
    let rows = csv_rows(&out.join("scaling.csv"));
    let points: Vec<(&str, &str)> = rows
        .iter()
        .map(|r| (r["finder"].as_str(), r["particles"].as_str()))
        .collect();
    assert_eq!(
        points,
        [("sort", "500"), ("grid", "500"), ("grid", "200000")]
    );
}

#[test]
fn scaling_refuses_bad_input_before_writing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("never");
    let out = out.to_str().unwrap();
    for (args, named) in [
        (&["--particles", "100"][..], "`particles` = 100"),
        (&["--budget", "0"], "--budget"),
        (&["--steps", "0"], "--steps"),
        (&["--finder", "octree"], "--finder"),
        (
            &["--set", "sph.smoothing=density"],
            "--set sph.smoothing=neighbors",
        ),
    ] {
        let mut argv = vec!["scaling", "--out", out];
        argv.extend_from_slice(args);
        let output = sph1d(&argv);
        let message = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {message}");
        assert!(message.contains(named), "{args:?}: {message}");
    }
    assert!(!dir.path().join("never").exists());
}
