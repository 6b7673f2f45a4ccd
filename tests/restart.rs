//! Restart: a run continued from one of its snapshots writes, from then on, the same
//! bytes as the uninterrupted run; bad restarts give clear errors.

use crate::common::{code_and_stderr, in_pool, sod_run, state_bytes};

use std::path::Path;

use sph1d::run::conservation;
use sph1d::run::restart::Changes;
use sph1d::run::{self, snapshot_name, RunOptions, RunSummary};
use sph1d::scene::Scene;

/// Snapshot interval: a power of two, so that `i * every` is exact and a run that ends
/// at `3 * every` lands on the same times as a longer one.
const EVERY: f64 = 1.0 / 256.0;

fn scene(t_end: f64) -> Scene {
    let mut scene = Scene::seed();
    scene.particles = 900;
    scene.sph.neighbors = 16;
    scene.left.as_mut().unwrap().velocity = 0.3;
    scene.t_end = t_end;
    scene.snapshot_every = EVERY;
    scene.validate().unwrap();
    scene
}

fn bytes(dir: &Path, name: &str) -> Vec<u8> {
    std::fs::read(dir.join(name)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(name).display()))
}

/// A snapshot's bytes but for its provenance, which records the thread count.
fn state(dir: &Path, name: &str) -> Vec<u8> {
    state_bytes(&dir.join(name))
}

fn changes(t_end: Option<f64>) -> Changes {
    Changes {
        t_end,
        ..Changes::default()
    }
}

fn resume_in(snapshot: &Path, t_end: Option<f64>, out: &Path, threads: usize) -> RunSummary {
    in_pool(threads, || {
        run::resume(snapshot, &changes(t_end), out, &RunOptions::default())
    })
    .unwrap()
}

#[test]
fn restarted_runs_write_the_uninterrupted_bytes() {
    let full = tempfile::tempdir().unwrap();
    let t_end = 6.0 * EVERY;
    let summary = in_pool(2, || {
        run::run(&scene(t_end), full.path(), &RunOptions::default())
    })
    .unwrap();
    assert_eq!(summary.snapshots, 7);
    let full_log = String::from_utf8(bytes(full.path(), conservation::FILE_NAME)).unwrap();
    assert_eq!(full_log.lines().count() as u64, summary.steps + 2);

    // Restart from snapshot 2 into another folder, on a different thread count.
    let other = tempfile::tempdir().unwrap();
    let restarted = resume_in(&full.path().join(snapshot_name(2)), None, other.path(), 1);
    assert_eq!(restarted.steps, summary.steps);
    assert_eq!(restarted.snapshots, 4);
    assert!(!other.path().join(snapshot_name(2)).exists());
    for index in 3..=6 {
        let name = snapshot_name(index);
        assert!(
            state(full.path(), &name) == state(other.path(), &name),
            "{name} differs after a restart from snapshot 2"
        );
    }
    // Its log starts with the restart state (dt = 0), then the same rows.
    let log = String::from_utf8(bytes(other.path(), conservation::FILE_NAME)).unwrap();
    let first = log.lines().nth(1).unwrap();
    let step2 = restarted.start_step;
    assert!(first.starts_with(&format!("{step2},")) && first.split(',').nth(2) == Some("0e0"));
    let after = |text: &str| -> Vec<String> {
        text.lines()
            .skip(1)
            .filter(|row| row.split(',').next().unwrap().parse::<u64>().unwrap() > step2)
            .map(str::to_string)
            .collect()
    };
    assert_eq!(after(&log), after(&full_log));

    // A shorter run extended in its own folder: the snapshots after the restart and
    // the whole log are those of the longer run.
    let short = tempfile::tempdir().unwrap();
    in_pool(2, || {
        run::run(&scene(3.0 * EVERY), short.path(), &RunOptions::default())
    })
    .unwrap();
    assert_ne!(
        bytes(short.path(), &snapshot_name(3)),
        bytes(full.path(), &snapshot_name(3))
    );
    resume_in(
        &short.path().join(snapshot_name(3)),
        Some(t_end),
        short.path(),
        2,
    );
    for index in 4..=6 {
        let name = snapshot_name(index);
        assert!(
            bytes(full.path(), &name) == bytes(short.path(), &name),
            "{name} differs after extending a run"
        );
    }
    assert_eq!(
        bytes(short.path(), conservation::FILE_NAME),
        full_log.as_bytes()
    );
}

#[test]
fn switch_scenes_restart_bitwise_and_check_their_alpha_column() {
    for switch in ["morris-monaghan", "cullen-dehnen"] {
        let t_end = 6.0 * EVERY;
        let scene = scene(t_end)
            .with_overrides(&[format!("sph.viscosity={switch}")])
            .unwrap();
        let full = tempfile::tempdir().unwrap();
        let summary = in_pool(2, || run::run(&scene, full.path(), &RunOptions::default())).unwrap();
        let from = full.path().join(snapshot_name(2));
        let stored = sph1d::snapshot::read(&from).unwrap();
        let alpha = &stored.particles.viscosity_alpha;
        assert_eq!(alpha.len(), scene.particles, "{switch}: no alpha column");
        // The switch has moved alpha off its start, so the column carries information.
        assert!(
            alpha.iter().any(|&a| a < scene.sph.alpha_max),
            "{switch}: alpha still at the start value"
        );
        let other = tempfile::tempdir().unwrap();
        let restarted = resume_in(&from, None, other.path(), 1);
        assert_eq!(restarted.steps, summary.steps, "{switch}");
        for index in 3..=6 {
            let name = snapshot_name(index);
            assert!(
                state(full.path(), &name) == state(other.path(), &name),
                "{switch}: {name} differs after a restart from snapshot 2"
            );
        }
        // Without its alpha column, or with an alpha outside [alpha_min, alpha_max],
        // the snapshot is refused with a clear error.
        let bad = full.path().join("bad.npy");
        let mut snapshot = stored.clone();
        snapshot.particles.viscosity_alpha.clear();
        sph1d::snapshot::write(&bad, &snapshot.meta, &snapshot.particles).unwrap();
        let err = sph1d::run::restart::load(&bad, &Default::default())
            .err()
            .unwrap()
            .to_string();
        assert!(
            err.contains("bad.npy") && err.contains(switch) && err.contains("no `alpha`"),
            "{err}"
        );
        let mut snapshot = stored.clone();
        snapshot.particles.viscosity_alpha[5] = 2.0 * scene.sph.alpha_max;
        sph1d::snapshot::write(&bad, &snapshot.meta, &snapshot.particles).unwrap();
        let err = sph1d::run::restart::load(&bad, &Default::default())
            .err()
            .unwrap()
            .to_string();
        assert!(err.contains("`alpha` = 2 in slot 5"), "{err}");
    }
    // A constant-viscosity scene's snapshot with an alpha column is refused too.
    let dir = tempfile::tempdir().unwrap();
    in_pool(2, || {
        run::run(&scene(EVERY), dir.path(), &RunOptions::default())
    })
    .unwrap();
    let mut snapshot = sph1d::snapshot::read(&dir.path().join(snapshot_name(0))).unwrap();
    snapshot.particles.viscosity_alpha = vec![0.5; snapshot.particles.len()];
    let bad = dir.path().join("bad.npy");
    sph1d::snapshot::write(&bad, &snapshot.meta, &snapshot.particles).unwrap();
    let err = sph1d::run::restart::load(&bad, &Default::default())
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("constant viscosity"), "{err}");
}

#[test]
fn next_snapshot_index_follows_the_time() {
    assert_eq!(run::next_snapshot_index(0.0, 0.01), 1);
    for i in 1..200 {
        let time = i as f64 * 0.01;
        assert_eq!(run::next_snapshot_index(time, 0.01), i + 1, "at {time}");
        assert_eq!(
            run::next_snapshot_index(time - 1e-6, 0.01),
            i,
            "before {time}"
        );
    }
    // A run that ended off the schedule (t_end = 0.025) goes on with snapshot 3.
    assert_eq!(run::next_snapshot_index(0.025, 0.01), 3);
}

#[test]
fn equal_spacing_with_the_energy_limit_restarts_bitwise() {
    // Two masses and a time step set by u / |du/dt|: both come back from the snapshot
    // columns (m, u, dudt), so the restarted run is again the uninterrupted one.
    let mut scene = Scene::load("ratio-1e5").unwrap();
    scene.particles = 800;
    scene.t_end = 4.0 * EVERY / 32.0;
    scene.snapshot_every = EVERY / 32.0;
    scene.validate().unwrap();
    let full = tempfile::tempdir().unwrap();
    let summary = run::run(&scene, full.path(), &RunOptions::default()).unwrap();
    assert_eq!(summary.snapshots, 5);
    let other = tempfile::tempdir().unwrap();
    let restarted = resume_in(&full.path().join(snapshot_name(2)), None, other.path(), 1);
    assert_eq!(restarted.steps, summary.steps);
    for index in 3..=4 {
        let name = snapshot_name(index);
        assert!(
            state(full.path(), &name) == state(other.path(), &name),
            "{name} differs after a restart from snapshot 2"
        );
    }
}

/// A run stopped by `max_steps` cannot go on under the same limit, but a restart from
/// its last good state may raise it, and then writes the snapshots of a run given that
/// limit from the start, byte for byte. `--set` on a restart takes only the keys that
/// do not change the physics.
#[test]
fn a_restart_may_raise_the_step_limit_and_change_only_limits_and_cadence() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let small = [
        "sod",
        "--particles",
        "600",
        "--neighbors",
        "8",
        "--t-end",
        "0.004",
        "--snapshot-every",
        "0.001",
        "--quiet",
    ];
    let run_with = |out: &str, extra: &[&str]| {
        let mut args = vec!["run", "--out", out];
        args.extend(small);
        args.extend(extra);
        code_and_stderr(&args)
    };
    let (code, err) = run_with(&path("reference"), &["--max-steps", "1000"]);
    assert_eq!(code, Some(0), "{err}");
    let (code, err) = run_with(&path("stopped"), &["--max-steps", "5"]);
    assert_eq!(code, Some(1), "{err}");
    let last_good = path("stopped/last_good_step_000005.npy");

    let (code, err) = code_and_stderr(&["run", "--restart", &last_good, "--quiet"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("at step 5, not below the limit max_steps = 5")
            && err.contains("give a larger --max-steps"),
        "{err}"
    );
    let (code, err) = code_and_stderr(&[
        "run",
        "--restart",
        &last_good,
        "--max-steps",
        "1000",
        "--out",
        &path("raised"),
        "--quiet",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let raised = dir.path().join("raised");
    let reference = dir.path().join("reference");
    let mut compared = 0;
    for index in 1..=4 {
        let name = snapshot_name(index);
        if raised.join(&name).exists() {
            assert!(
                bytes(&raised, &name) == bytes(&reference, &name),
                "{name} differs from the run given max_steps = 1000 from the start"
            );
            compared += 1;
        }
    }
    assert!(compared >= 1, "the restart wrote no snapshot");

    let from = path("reference/snapshot_0002.npy");
    for set in ["sph.cfl=0.2", "particles=700", "gamma=1.6"] {
        let (code, err) = code_and_stderr(&["run", "--restart", &from, "--set", set, "--quiet"]);
        assert_eq!(code, Some(2), "{set}: {err}");
        assert!(
            err.contains(set) && err.contains("a restart may change only t_end"),
            "{set}: {err}"
        );
    }
    let (code, err) = code_and_stderr(&[
        "run",
        "--restart",
        &from,
        "--set",
        "t_end=0.005",
        "--set",
        "l1_window=[0.2, 0.8]",
        "--out",
        &path("extended"),
        "--quiet",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let summary: serde_json::Value =
        serde_json::from_slice(&bytes(&dir.path().join("extended"), "summary.json")).unwrap();
    assert_eq!(summary["time"], 0.005);
    assert_eq!(summary["l1_window"]["lower"], 0.2);
}

/// A snapshot whose state a step would stop as unstable (written with valid checksums)
/// is refused by a restart with exit 2, naming the check: the support 2h reaching half
/// the tube, a density or pressure not > 0.
#[test]
fn a_restart_applies_the_state_checks_of_a_step() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    sod_run(&out, "400");
    let stored = sph1d::snapshot::read(&out.join(snapshot_name(2))).unwrap();
    type Edit = fn(&mut sph1d::particles::Particles);
    let cases: [(&str, Edit, &str); 3] = [
        (
            "wide",
            |p| p.smoothing_length.fill(10.0),
            "the kernel support 2h reaches half the domain",
        ),
        ("density", |p| p.density[7] = 0.0, "slot 7"),
        ("pressure", |p| p.pressure[3] = -1.0, "slot 3"),
    ];
    for (name, edit, expected) in cases {
        let mut snapshot = stored.clone();
        edit(&mut snapshot.particles);
        let bad = dir.path().join(format!("{name}.npy"));
        sph1d::snapshot::write(&bad, &snapshot.meta, &snapshot.particles).unwrap();
        let (code, err) = code_and_stderr(&[
            "run",
            "--restart",
            bad.to_str().unwrap(),
            "--out",
            dir.path().join(name).to_str().unwrap(),
            "--quiet",
        ]);
        assert_eq!(code, Some(2), "{name}: {err}");
        assert!(
            err.contains("cannot restart") && err.contains(expected),
            "{name}: {err}"
        );
        assert!(!dir.path().join(name).exists(), "{name}: the run started");
    }
}

/// A scene edited inside a snapshot, with its checksums recomputed, is validated like any
/// scene file and run as edited (docs/method.md, "Restart"): an unknown kernel is refused
/// with exit 2 naming the key, a known one runs and is the kernel of the snapshots and
/// the summary it writes.
#[test]
fn a_scene_edited_in_a_snapshot_is_validated_and_run_as_edited() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    sod_run(&out, "400");
    let stored = sph1d::snapshot::read(&out.join(snapshot_name(2))).unwrap();
    let original = "kernel = \"cubic-spline\"";
    assert!(
        stored.meta.scene.contains(original),
        "{}",
        stored.meta.scene
    );
    for (kernel, expected) in [("bogus", Some(2)), ("wendland-c4", Some(0))] {
        let mut snapshot = stored.clone();
        snapshot.meta.scene = snapshot
            .meta
            .scene
            .replace(original, &format!("kernel = \"{kernel}\""));
        let edited = dir.path().join(format!("{kernel}.npy"));
        sph1d::snapshot::write(&edited, &snapshot.meta, &snapshot.particles).unwrap();
        let folder = dir.path().join(kernel);
        let (code, err) = code_and_stderr(&[
            "run",
            "--restart",
            edited.to_str().unwrap(),
            "--out",
            folder.to_str().unwrap(),
            "--quiet",
        ]);
        assert_eq!(code, expected, "{kernel}: {err}");
        if code == Some(2) {
            assert!(err.contains("kernel") && err.contains("bogus"), "{err}");
            assert!(!folder.exists(), "the refused run started");
            continue;
        }
        let (_, scene) =
            sph1d::snapshot::read_time_and_scene(&folder.join(snapshot_name(3))).unwrap();
        assert!(scene.contains("kernel = \"wendland-c4\""), "{scene}");
        let summary = std::fs::read_to_string(folder.join("summary.json")).unwrap();
        assert!(summary.contains("wendland-c4"), "{summary}");
    }
}
