//! The `exact`, `compare` and `plot` subcommands, driven through the command line.

use crate::common::{in_pool, path_str};

use std::path::Path;

use clap::Parser;
use sph1d::cli::{self, Cli};
use sph1d::exact::diagnostics::Window;
use sph1d::exact::reference;
use sph1d::exact::solution::ExactSolution;
use sph1d::run::{run, snapshot_name, RunOptions};
use sph1d::scene::Scene;
use sph1d::snapshot;

fn sph1d(args: &[&str]) -> anyhow::Result<()> {
    let cli = Cli::try_parse_from(std::iter::once("sph1d").chain(args.iter().copied()))?;
    cli::run(cli)
}

fn small_run(dir: &Path, t_end: f64, snapshot_every: f64) -> sph1d::run::RunSummary {
    let mut scene = Scene::seed();
    scene.particles = 600;
    scene.sph.neighbors = 16;
    scene.t_end = t_end;
    scene.snapshot_every = snapshot_every;
    scene.validate().unwrap();
    in_pool(2, || run(&scene, dir, &RunOptions::default())).unwrap()
}

/// Width and height from a PNG's IHDR chunk.
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(
        &bytes[..8],
        b"\x89PNG\r\n\x1a\n",
        "{} is not a PNG",
        path.display()
    );
    assert_eq!(&bytes[12..16], b"IHDR");
    let word = |at: usize| u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap());
    (word(16), word(20))
}

#[test]
fn exact_past_the_validity_time_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("late.npy");
    let err = sph1d(&["exact", "sod", "--time", "0.2", "-o", path_str(&out)]).unwrap_err();
    let message = format!("{err:#}");
    // The seed's validity time is 0.142681... (the two shocks meet).
    assert!(message.contains("0.2"), "{message}");
    assert!(message.contains("validity time 0.14268"), "{message}");
    assert_eq!(cli::exit_code(&err), 2);
    assert!(!out.exists());
    let err = sph1d(&["exact", "sod", "--time", "-1", "-o", path_str(&out)]).unwrap_err();
    assert!(format!("{err:#}").contains("-1"), "{err:#}");
}

#[test]
fn exact_profile_is_a_snapshot_with_zero_error() {
    let dir = tempfile::tempdir().unwrap();
    let npy = dir.path().join("exact.npy");
    sph1d(&[
        "exact",
        "sod",
        "--time",
        "0.1",
        "--points",
        "500",
        "-o",
        path_str(&npy),
    ])
    .unwrap();
    let exact = snapshot::read(&npy).unwrap();
    assert_eq!(exact.meta.time, 0.1);
    assert_eq!(exact.particles.len(), 500);
    assert!((exact.particles.position[0] - 0.001).abs() < 1e-15);
    // Against itself, through `compare`: all four norms are zero.
    let json = dir.path().join("exact.json");
    sph1d(&["compare", path_str(&npy), "-o", path_str(&json)]).unwrap();
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    for q in ["rho", "v", "p", "u"] {
        assert_eq!(report["l1"][q], 0.0, "{q}: {report}");
    }
    assert_eq!(report["particles"], 500);

    let csv = dir.path().join("exact.csv");
    sph1d(&[
        "exact",
        "sod",
        "--time",
        "0.1",
        "--points",
        "500",
        "--csv",
        "-o",
        path_str(&csv),
    ])
    .unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("x,rho,v,p,u"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 500);
    for (i, row) in rows.iter().enumerate() {
        let p = &exact.particles;
        let want = [p.position[i], p.density[i], p.velocity[i], p.pressure[i]];
        assert_eq!(row[..4], want, "row {i}");
        assert_eq!(row[4], p.specific_energy[i], "row {i}");
    }
}

#[test]
fn compare_window_restricts_the_mean() {
    let dir = tempfile::tempdir().unwrap();
    small_run(dir.path(), 0.02, 0.01);
    let snap = dir.path().join(snapshot_name(2));
    let json = dir.path().join("all.json");
    sph1d(&["compare", path_str(&snap), "-o", path_str(&json)]).unwrap();
    let all: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(all["particles"], 600);
    assert!(all["window"].is_null());
    // Default output: next to the snapshot.
    sph1d(&["compare", path_str(&snap)]).unwrap();
    assert!(dir.path().join("snapshot_0002.l1.json").exists());

    // At t = 0.02 both fans are within 0.03 of x = 0 and x = 0.5: 0.2 < x < 0.3 holds
    // the undisturbed left state. SPH keeps v = 0 and u there to round-off; its density
    // carries only the lattice summation error of k = 16 (6.25e-4), far below the error
    // at the waves.
    let json = dir.path().join("window.json");
    sph1d(&[
        "compare",
        path_str(&snap),
        "--window",
        "0.2",
        "0.3",
        "-o",
        path_str(&json),
    ])
    .unwrap();
    let quiet: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let s = snapshot::read(&snap).unwrap();
    let inside = s
        .particles
        .position
        .iter()
        .filter(|&&x| 0.2 < x && x < 0.3)
        .count();
    assert_eq!(quiet["particles"], inside as u64);
    assert_eq!(quiet["window"]["lower"], 0.2);
    let quiet_rho = quiet["l1"]["rho"].as_f64().unwrap();
    let all_rho = all["l1"]["rho"].as_f64().unwrap();
    for q in ["v", "u"] {
        assert!(quiet["l1"][q].as_f64().unwrap() < 1e-12, "{q}: {quiet}");
    }
    assert!(quiet_rho < 1e-3, "{quiet}");
    assert!(all_rho > 10.0 * quiet_rho, "{all} vs {quiet}");
    // The same numbers as the library's comparison.
    let scene = Scene::from_toml(&s.meta.scene, "stored").unwrap();
    let window = Some(Window::new(0.2, 0.3).unwrap());
    let direct = ExactSolution::of(&scene)
        .unwrap()
        .compare(&s.particles, s.meta.time, window)
        .unwrap();
    assert_eq!(quiet["l1"]["p"].as_f64().unwrap(), direct.l1.p);

    let err = sph1d(&["compare", path_str(&snap), "--window", "0.3", "0.2"]).unwrap_err();
    assert!(format!("{err:#}").contains("0.3 < x < 0.2"), "{err:#}");
    let err = sph1d(&["compare", path_str(&snap), "--window", "0.2001", "0.2002"]).unwrap_err();
    assert!(format!("{err:#}").contains("none of the 600"), "{err:#}");
    assert!(sph1d(&["compare", path_str(&snap), "--window", "0.2"]).is_err());
}

#[test]
fn plot_draws_large_pngs_from_real_snapshots() {
    let dir = tempfile::tempdir().unwrap();
    // Past the validity time (0.1427): the run reports no L1 and says why.
    let summary = small_run(dir.path(), 0.15, 0.05);
    assert!(summary.l1.is_none());
    let note = summary.l1_note.clone().unwrap();
    assert!(note.contains("validity time 0.14268"), "{note}");
    let json = std::fs::read_to_string(dir.path().join("summary.json")).unwrap();
    assert!(!json.contains("\"l1\""), "{json}");
    assert!(json.contains("\"l1_note\""), "{json}");

    // A folder: its last snapshot, past validity (drawn without the exact line).
    sph1d(&["plot", path_str(dir.path())]).unwrap();
    let last = dir.path().join("snapshot_0003.png");
    let (w, h) = png_size(&last);
    assert!(w >= 1200 && h >= 900, "{w}x{h}");
    assert!(!dir.path().join("snapshot_0002.png").exists());

    // One snapshot within validity, SI units, to a named file.
    let named = dir.path().join("t005.png");
    sph1d(&[
        "plot",
        path_str(&dir.path().join(snapshot_name(1))),
        "--units",
        "si",
        "-o",
        path_str(&named),
    ])
    .unwrap();
    let (w, h) = png_size(&named);
    assert!(w >= 1200 && h >= 900, "{w}x{h}");

    sph1d(&["plot", path_str(dir.path()), "--all"]).unwrap();
    for index in 0..=3 {
        let png = dir.path().join(format!("snapshot_{index:04}.png"));
        assert!(png_size(&png).0 >= 1200, "{}", png.display());
    }

    assert!(sph1d(&["plot", path_str(dir.path()), "--all", "-o", "x.png"]).is_err());
    let empty = tempfile::tempdir().unwrap();
    let err = sph1d(&["plot", path_str(empty.path())]).unwrap_err();
    assert!(
        format!("{err:#}").contains("no snapshot_NNNN.npy"),
        "{err:#}"
    );
    let err = sph1d(&["plot", path_str(&dir.path().join("summary.json"))]).unwrap_err();
    assert!(format!("{err:#}").contains("summary.json"), "{err:#}");
}

/// `compare` takes the scene's `l1_window` by default, as the run's own summary does;
/// `--window A B` and `--all` override it, and the printed line names the window used.
#[test]
fn compare_uses_the_scene_s_window_unless_told_otherwise() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("matched");
    let mut scene = Scene::load("sod-matched").unwrap();
    scene.particles = 1800;
    scene.t_end = 0.01;
    scene.snapshot_every = 0.01;
    scene.validate().unwrap();
    let summary = in_pool(2, || run(&scene, &out, &RunOptions::default())).unwrap();
    let snap = out.join(snapshot_name(1));
    let report = |extra: &[&str]| {
        let json = dir.path().join("report.json");
        let mut args = vec!["compare", path_str(&snap), "-o", path_str(&json)];
        args.extend(extra);
        sph1d(&args).unwrap();
        serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(&json).unwrap()).unwrap()
    };
    let default = report(&[]);
    assert_eq!(default["window"]["lower"], 0.7);
    assert_eq!(default["window"]["upper"], 1.4);
    let l1 = summary.l1.unwrap();
    assert_eq!(default["l1"]["rho"].as_f64(), Some(l1.rho), "{default}");
    let given = report(&["--window", "0.1", "1.9"]);
    assert_eq!(given["window"]["lower"], 0.1);
    let all = report(&["--all"]);
    assert!(all["window"].is_null());
    assert_eq!(all["particles"], 1800);
    // The printed line, from the binary.
    for (extra, text) in [
        (&[][..], "with 0.7 < x < 1.4 (the scene's l1_window)"),
        (
            &["--window", "0.1", "1.9"][..],
            "with 0.1 < x < 1.9 (--window)",
        ),
        (&["--all"][..], "of 1800 particles (all particles)"),
    ] {
        let output = crate::common::sph1d(&[&["compare", path_str(&snap)][..], extra].concat());
        let stdout = String::from_utf8_lossy(&output.stdout);
        assert!(
            output.status.success(),
            "{}",
            crate::common::stderr(&output)
        );
        assert!(stdout.contains(text), "{extra:?}: {stdout}");
    }
}

/// A snapshot whose compared columns hold NaN is refused as `--restart` refuses it.
#[test]
fn compare_refuses_a_snapshot_with_nan() {
    let dir = tempfile::tempdir().unwrap();
    small_run(dir.path(), 0.002, 0.002);
    let mut state = snapshot::read(&dir.path().join(snapshot_name(1))).unwrap();
    state.particles.velocity[3] = f64::NAN;
    let bad = dir.path().join("nan.npy");
    snapshot::write(&bad, &state.meta, &state.particles).unwrap();
    let err = sph1d(&["compare", path_str(&bad)]).unwrap_err();
    let message = format!("{err:#}");
    assert!(
        message.contains("nan.npy: cannot compare") && message.contains("`v` is NaN in slot 3"),
        "{message}"
    );
    assert_eq!(cli::exit_code(&err), 2);
    assert!(!dir.path().join("nan.l1.json").exists());
    let later = sph1d::run::restart::Changes::t_end(0.004);
    let restart = sph1d::run::restart::load(&bad, &later).err().unwrap();
    assert!(
        restart.to_string().contains("`v` is NaN in slot 3"),
        "{restart}"
    );
}

/// Output that cannot be written is exit 1, as the README defines; bad input (an output
/// file that is a folder) stays 2.
#[test]
fn write_failures_are_exit_1() {
    let dir = tempfile::tempdir().unwrap();
    small_run(dir.path(), 0.002, 0.002);
    let snap = dir.path().join(snapshot_name(1));
    let a_file = dir.path().join("a_file");
    std::fs::write(&a_file, "x").unwrap();
    let inside = a_file.join("out");
    let inside = path_str(&inside);
    for args in [
        vec!["compare", path_str(&snap), "-o", inside],
        vec!["exact", "sod", "--time", "0.1", "--csv", "-o", inside],
        vec!["exact", "sod", "--time", "0.1", "-o", inside],
    ] {
        let err = sph1d(&args).unwrap_err();
        let message = format!("{err:#}");
        assert_eq!(cli::exit_code(&err), 1, "{args:?}: {message}");
        assert!(message.contains("cannot write"), "{args:?}: {message}");
    }
    // An output file that is a folder is refused as bad input (README.md, "Exit codes").
    let args = ["exact", "sod", "--time", "0.1", "-o", path_str(dir.path())];
    let err = sph1d(&args).unwrap_err();
    assert_eq!(cli::exit_code(&err), 2, "{err:#}");
}

/// `compare --reference` scores a run against a run of 4 times as many particles, at
/// the same time, instead of the exact solution: at t = 0.02 the 400-particle run is
/// closer to the 1600-particle one (L1(ρ) 6.2e-3) than to the exact solution (8.2e-3;
/// the fine run's own is 3.1e-3); the reference against itself is 0. Past the
/// exact solution's validity, only a reference can score a run. A reference at another
/// time is bad input (exit 2) naming both times. A scene of three regions, which has no
/// exact solution, is scored against a reference too.
#[test]
fn compare_against_a_reference_run() {
    let dir = tempfile::tempdir().unwrap();
    let run_into = |name: &str, particles: &str, t_end: &str| {
        let out = dir.path().join(name);
        let args = [
            "run",
            "sod",
            "--particles",
            particles,
            "--neighbors",
            "16",
            "--t-end",
            t_end,
            "--snapshot-every",
            "0.01",
            "--out",
            path_str(&out),
            "--quiet",
        ];
        in_pool(2, || sph1d(&args)).unwrap();
        out
    };
    let coarse = run_into("A", "400", "0.02");
    let fine = run_into("B", "1600", "0.02");
    let (a, b) = (coarse.join(snapshot_name(2)), fine.join(snapshot_name(2)));
    let json = dir.path().join("report.json");
    let report = |args: &[&str]| {
        sph1d(&[args, &["-o", path_str(&json)]].concat()).unwrap();
        serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(&json).unwrap()).unwrap()
    };
    let rho = |report: &serde_json::Value| report["l1"]["rho"].as_f64().unwrap();
    let exact = report(&["compare", path_str(&a)]);
    let against = report(&["compare", path_str(&a), "--reference", path_str(&b)]);
    assert_eq!(against["reference"], path_str(&b), "{against}");
    assert!(exact.get("reference").is_none(), "{exact}");
    assert!(against.get("validity_time").is_none(), "{against}");
    assert!(exact["validity_time"].as_f64().unwrap() > 0.14, "{exact}");
    assert_eq!(against["particles"], 400);
    assert!(
        rho(&against) < rho(&exact) && rho(&against) > 0.1 * rho(&exact),
        "{against} vs {exact}"
    );
    // The same numbers as the library's comparison.
    let (s, r) = (snapshot::read(&a).unwrap(), snapshot::read(&b).unwrap());
    let direct = reference::compare_with_reference(
        &s.particles,
        &r.particles,
        s.meta.length,
        s.meta.time,
        None,
    )
    .unwrap();
    assert_eq!(rho(&against), direct.l1.rho);
    let itself = report(&["compare", path_str(&b), "--reference", path_str(&b)]);
    for q in ["rho", "v", "p", "u"] {
        assert_eq!(itself["l1"][q], 0.0, "{q}: {itself}");
    }
    // The window options work as without a reference.
    let quiet = report(&[
        "compare",
        path_str(&a),
        "--reference",
        path_str(&b),
        "--window",
        "0.2",
        "0.3",
    ]);
    assert_eq!(quiet["window"]["lower"], 0.2);
    assert!(quiet["l1"]["v"].as_f64().unwrap() < 1e-12, "{quiet}");
    // The printed line names the reference.
    let output = crate::common::sph1d(&["compare", path_str(&a), "--reference", path_str(&b)]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    let named = format!("against the reference {} (1600 particles)", path_str(&b));
    assert!(
        output.status.success() && stdout.contains(&named),
        "{stdout}"
    );

    let earlier = fine.join(snapshot_name(1));
    let err = sph1d(&["compare", path_str(&a), "--reference", path_str(&earlier)]).unwrap_err();
    let message = format!("{err:#}");
    assert_eq!(cli::exit_code(&err), 2, "{message}");
    assert!(
        message.contains("has t = 0.02") && message.contains("has t = 0.01"),
        "{message}"
    );

    // Past the validity time (0.1427) there is no exact solution to compare with.
    let coarse = run_into("late-A", "400", "0.15");
    let fine = run_into("late-B", "800", "0.15");
    let (a, b) = (last_snapshot(&coarse), last_snapshot(&fine));
    let err = sph1d(&["compare", path_str(&a)]).unwrap_err();
    assert!(format!("{err:#}").contains("validity time"), "{err:#}");
    let against = report(&["compare", path_str(&a), "--reference", path_str(&b)]);
    assert_eq!(against["time"], 0.15);
    assert!(rho(&against) > 0.0 && rho(&against) < 0.1, "{against}");

    // Three regions have no exact solution at all: a reference scores the run.
    let blast = |name: &str, particles: &str| {
        let out = dir.path().join(name);
        let args = [
            "run",
            "blast-waves",
            "--particles",
            particles,
            "--neighbors",
            "16",
            "--out",
            path_str(&out),
            "--quiet",
        ];
        in_pool(2, || sph1d(&args)).unwrap();
        last_snapshot(&out)
    };
    let (a, b) = (blast("blast-A", "400"), blast("blast-B", "800"));
    let err = sph1d(&["compare", path_str(&a)]).unwrap_err();
    assert!(format!("{err:#}").contains("no exact solution"), "{err:#}");
    assert_eq!(cli::exit_code(&err), 2);
    let against = report(&["compare", path_str(&a), "--reference", path_str(&b)]);
    assert!(against.get("validity_time").is_none(), "{against}");
    assert!(
        rho(&against) > 0.0 && rho(&against).is_finite(),
        "{against}"
    );
}

/// The last snapshot of a run folder.
fn last_snapshot(run: &Path) -> std::path::PathBuf {
    cli::postprocess::run_snapshots(run).unwrap().pop().unwrap()
}
