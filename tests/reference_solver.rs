//! `sph1d reference`: the finite-volume reference solve from the command line.

use crate::common::{code_and_stderr, path_str, sph1d};

#[test]
fn a_reference_is_written_as_a_snapshot_that_compare_takes() {
    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("sod_ref.npy");
    let output = sph1d(&[
        "reference",
        "sod",
        "--cells",
        "800",
        "-o",
        path_str(&reference),
    ]);
    assert_eq!(output.status.code(), Some(0), "{output:?}");
    let said = String::from_utf8_lossy(&output.stdout);
    assert!(said.contains("on 800 cells"), "{said}");
    assert!(
        said.contains("error estimate, L1 to the solve on 400 cells"),
        "{said}"
    );
    let snapshot = sph1d::snapshot::read(&reference).unwrap();
    assert_eq!(snapshot.meta.time, 0.1);
    assert_eq!(snapshot.particles.len(), 800);
    // Against the exact solution the 800-cell solve is within 2e-3 in L1(rho).
    let json = dir.path().join("l1.json");
    let output = sph1d(&["compare", path_str(&reference), "-o", path_str(&json)]);
    assert_eq!(output.status.code(), Some(0), "{output:?}");
    let l1: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let rho = l1["l1"]["rho"].as_f64().unwrap();
    assert!(rho > 0.0 && rho < 2e-3, "L1(rho) = {rho}");
}

#[test]
fn an_sph_run_compares_with_a_reference_of_its_scene() {
    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("ref.npy");
    let (code, err) = code_and_stderr(&[
        "reference",
        "sod",
        "--cells",
        "1000",
        "--time",
        "0.05",
        "-o",
        path_str(&reference),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let run = dir.path().join("run");
    crate::common::sod_run(&run, "400");
    let json = dir.path().join("against.json");
    let snapshot = run.join("snapshot_0005.npy");
    let output = sph1d(&[
        "compare",
        path_str(&snapshot),
        "--reference",
        path_str(&reference),
        "-o",
        path_str(&json),
    ]);
    assert_eq!(output.status.code(), Some(0), "{output:?}");
    let l1: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let rho = l1["l1"]["rho"].as_f64().unwrap();
    assert!(rho > 1e-4 && rho < 0.05, "L1(rho) = {rho}");
}

#[test]
fn bad_cell_counts_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r.npy");
    for (cells, says) in [
        ("801", "must be even"),
        ("4", "whole number in [8,"),
        ("x", "whole"),
    ] {
        let (code, err) =
            code_and_stderr(&["reference", "sod", "--cells", cells, "-o", path_str(&out)]);
        assert_eq!(code, Some(2), "--cells {cells}: {err}");
        assert!(err.contains(says), "--cells {cells}: {err}");
    }
    assert!(!out.exists());
}
