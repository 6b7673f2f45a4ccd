//! Whole runs: conservation, determinism across threads and finders, the seed scene.

use crate::common::{in_pool, state_bytes};

use std::path::Path;

use sph1d::exact::solution::ExactSolution;
use sph1d::run::{run, snapshot_name, RunOptions, RunSummary};
use sph1d::scene::{FinderKind, Scene};
use sph1d::snapshot;

fn small_scene(particles: usize, neighbors: usize, t_end: f64) -> Scene {
    let mut scene = Scene::seed();
    scene.particles = particles;
    scene.sph.neighbors = neighbors;
    scene.t_end = t_end;
    scene.snapshot_every = t_end / 2.0;
    scene.validate().unwrap();
    scene
}

fn run_in(scene: &Scene, dir: &Path, threads: usize) -> RunSummary {
    in_pool(threads, || run(scene, dir, &RunOptions::default())).unwrap()
}

#[test]
fn seed_scene_runs_to_the_end_physically() {
    let dir = tempfile::tempdir().unwrap();
    let scene = Scene::seed();
    let summary = run_in(&scene, dir.path(), 2);
    assert_eq!(summary.time, 0.1);
    assert_eq!(summary.snapshots, 11);
    let last = snapshot::read(&dir.path().join(snapshot_name(10))).unwrap();
    assert_eq!(last.meta.time, 0.1);
    let p = &last.particles;
    assert_eq!(p.len(), 3600);
    for i in 0..p.len() {
        assert!(p.density[i] > 0.0 && p.density[i].is_finite(), "rho[{i}]");
        assert!(p.pressure[i] > 0.0 && p.pressure[i].is_finite(), "p[{i}]");
        assert!(p.specific_energy[i] > 0.0, "u[{i}]");
    }
    // Momentum is conserved to round-off; energy within the integrator's error.
    assert!(
        summary.momentum_relative_change.abs() < 1e-12,
        "{summary:?}"
    );
    assert!(summary.energy_relative_change.abs() < 1e-4, "{summary:?}");
    // The step loop's time by part is reported, each part a duration (how much of the
    // step loop the parts cover is measured by benches/scripts/profile.sh, not here: a
    // test asserts no wall-clock time).
    let parts = summary.step_seconds;
    for seconds in [
        parts.drift,
        parts.smoothing,
        parts.density,
        parts.forces,
        parts.kick,
    ] {
        assert!(seconds.is_finite() && seconds >= 0.0, "{parts:?}");
    }
    // Far from both fans the initial states are untouched.
    for i in 0..p.len() {
        if (p.position[i] - 0.3).abs() < 0.02 {
            assert!((p.density[i] - 1.0).abs() < 1e-6, "rho = {}", p.density[i]);
        }
    }
    // The L1 norms against the exact solution are in the summary, computed from the
    // final state (the last snapshot); measured 0.0058, 0.014, 0.0065, 0.018.
    let l1 = summary.l1.expect("t_end = 0.1 is within the validity time");
    let comparison = ExactSolution::of(&scene)
        .unwrap()
        .compare(p, 0.1, None)
        .unwrap();
    assert_eq!(comparison.l1, l1);
    assert!(l1.rho > 0.0 && l1.rho < 0.01, "{l1:?}");
    assert!(l1.v > 0.0 && l1.v < 0.03, "{l1:?}");
    assert!(l1.p > 0.0 && l1.p < 0.01, "{l1:?}");
    assert!(l1.u > 0.0 && l1.u < 0.03, "{l1:?}");
    let summary_json = std::fs::read_to_string(dir.path().join("summary.json")).unwrap();
    let parsed: serde_json::Value = serde_json::from_str(&summary_json).unwrap();
    for (q, value) in [("rho", l1.rho), ("v", l1.v), ("p", l1.p), ("u", l1.u)] {
        assert_eq!(parsed["l1"][q].as_f64(), Some(value), "l1.{q}");
    }
    for part in ["drift", "smoothing", "density", "forces", "kick"] {
        assert!(parsed["step_seconds"][part].is_f64(), "step_seconds.{part}");
    }
    let made: sph1d::provenance::Provenance =
        serde_json::from_value(parsed["provenance"].clone()).unwrap();
    assert_eq!(made, sph1d::provenance::Provenance::of_this_build(2));
    for key in [
        "particles",
        "steps",
        "wall_seconds",
        "particle_updates_per_second",
        "time",
    ] {
        assert!(
            summary_json.contains(&format!("\"{key}\"")),
            "{key} missing"
        );
    }
}

#[test]
fn momentum_is_conserved_with_moving_states() {
    let dir = tempfile::tempdir().unwrap();
    let mut scene = small_scene(1200, 16, 0.05);
    scene.left.as_mut().unwrap().velocity = 0.7;
    scene.right.as_mut().unwrap().velocity = -0.3;
    let summary = run_in(&scene, dir.path(), 2);
    assert!(summary.momentum_initial.abs() > 0.1);
    let change = (summary.momentum_final - summary.momentum_initial) / summary.momentum_initial;
    assert!(change.abs() < 1e-12, "relative momentum change {change}");
}

#[test]
fn energy_drift_shrinks_with_the_courant_number() {
    // KDK is second order: halving the Courant number must cut the drift well down.
    let mut drift = Vec::new();
    for cfl in [0.3, 0.15] {
        let dir = tempfile::tempdir().unwrap();
        let mut scene = small_scene(1800, 16, 0.05);
        scene.sph.cfl = cfl;
        drift.push(run_in(&scene, dir.path(), 2).energy_relative_change.abs());
    }
    assert!(drift[0] < 1e-4, "{drift:?}");
    assert!(drift[1] < 0.5 * drift[0], "{drift:?}");
}

/// Snapshot `index` in `dir` but for its provenance, which records the thread count.
fn snapshot_bytes(dir: &Path, index: usize) -> Vec<u8> {
    state_bytes(&dir.join(snapshot_name(index)))
}

#[test]
fn snapshots_are_bitwise_identical_on_one_and_two_threads() {
    let scene = small_scene(3600, 64, 0.02);
    let (one, two) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let s1 = run_in(&scene, one.path(), 1);
    let s2 = run_in(&scene, two.path(), 2);
    assert_eq!(s1.steps, s2.steps);
    for index in 0..=2 {
        assert_eq!(
            snapshot_bytes(one.path(), index),
            snapshot_bytes(two.path(), index),
            "snapshot {index} differs between 1 and 2 threads"
        );
        let threads = |dir: &Path| {
            let snapshot = snapshot::read(&dir.join(snapshot_name(index))).unwrap();
            snapshot.provenance.unwrap().threads
        };
        assert_eq!((threads(one.path()), threads(two.path())), (1, 2));
    }
}

#[test]
fn sort_and_grid_finders_give_identical_runs() {
    let mut scene = small_scene(600, 16, 0.02);
    let grid = tempfile::tempdir().unwrap();
    run_in(&scene, grid.path(), 2);
    scene.sph.finder = FinderKind::Sort;
    let sort = tempfile::tempdir().unwrap();
    run_in(&scene, sort.path(), 2);
    let a = snapshot::read(&grid.path().join(snapshot_name(2))).unwrap();
    let b = snapshot::read(&sort.path().join(snapshot_name(2))).unwrap();
    assert_eq!(a.meta.step, b.meta.step);
    assert_eq!(a.particles, b.particles);
}
