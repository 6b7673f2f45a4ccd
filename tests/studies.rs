//! Sweeps and scaling studies keep what they did: one sweep at a time in a folder, no
//! sweep into another scene's folder without --overwrite, and a signal stops them (a
//! sweep's running runs at their next step, a scaling study after the current point)
//! with what is done written and exit 130 or 143; a rerun of the sweep does not run its
//! finished runs again.

use crate::common::{binary, long_scene, sph1d, state_bytes, stderr};

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn sweep_args<'a>(scene: &'a str, particles: &'a str, out: &'a Path) -> Vec<&'a str> {
    vec![
        "sweep",
        scene,
        "--particles",
        particles,
        "--threads",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]
}

fn spawn(args: &[&str]) -> Child {
    binary()
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn wait_for(what: &str, done: impl Fn() -> bool) {
    let clock = Instant::now();
    while !done() {
        assert!(clock.elapsed() < Duration::from_secs(300), "no {what}");
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// The shell's own `kill`, so that no `kill` program needs to be installed.
fn signal(child: &Child, signal: &str) {
    let status = Command::new("sh")
        .args(["-c", &format!("kill {signal} {}", child.id())])
        .status()
        .unwrap();
    assert!(status.success());
}

fn csv_rows(path: &Path) -> Vec<csv::StringRecord> {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header = reader.headers().unwrap().clone();
    assert!(header.iter().any(|h| h == "error"), "{header:?}");
    reader.records().map(Result::unwrap).collect()
}

/// A second sweep into a folder a sweep is writing is refused naming the first; SIGINT
/// stops the first, its running runs at their next step, with a partial sweep.csv,
/// exit 130 and the command that continues it, which does not run the finished runs
/// again.
#[test]
fn a_sweep_is_locked_stops_on_sigint_and_resumes_without_rerunning() {
    let dir = tempfile::tempdir().unwrap();
    let scene = long_scene(dir.path(), "long", 0.01);
    let out = dir.path().join("sweep");
    // Six runs: with one run per core (the default for runs this small) at most three
    // have started when the first has finished.
    let particles = "10000,10001,10002,10003,10004,10005";
    let child = spawn(&sweep_args(&scene, particles, &out));
    let first = out.join("runs/000/summary.json");
    wait_for("lock", || {
        std::fs::read_to_string(out.join(sph1d::run::folder::LOCK_FILE_NAME))
            .is_ok_and(|pid| pid.trim() == child.id().to_string())
    });
    let second = sph1d(&sweep_args(&scene, particles, &out));
    let text = stderr(&second);
    assert_eq!(second.status.code(), Some(2), "{text}");
    assert!(
        text.contains("in use by another sph1d run")
            && text.contains(&format!("process {}", child.id())),
        "{text}"
    );
    wait_for("first run", || first.exists());
    let summary = std::fs::read(&first).unwrap();
    signal(&child, "-INT");
    let output = child.wait_with_output().unwrap();
    let text = stderr(&output);
    assert_eq!(output.status.code(), Some(130), "{text}");
    assert!(
        text.contains("sweep interrupted by SIGINT after") && text.contains("continue with"),
        "{text}"
    );
    assert!(!text.contains("error:"), "{text}");
    let rows = csv_rows(&out.join("sweep.csv"));
    assert_eq!(rows.len(), 6);
    let not_run = rows
        .iter()
        .filter(|r| r.iter().next_back() == Some("not run"))
        .count();
    assert!((1..6).contains(&not_run), "{rows:?}");
    // The runs running at the signal stopped at a step, and go on from there.
    let stopped = rows
        .iter()
        .filter(|r| {
            r.iter()
                .next_back()
                .unwrap()
                .starts_with("interrupted at step")
        })
        .count();
    // The printed command continues the sweep: the finished runs are not run again.
    let command = text.lines().last().unwrap();
    let command = command.split("): ").nth(1).unwrap();
    let output = Command::new("sh")
        .args([
            "-c",
            &command.replacen("sph1d", env!("CARGO_BIN_EXE_sph1d"), 1),
        ])
        .output()
        .unwrap();
    let text = stderr(&output);
    assert_eq!(output.status.code(), Some(0), "{text}");
    assert_eq!(
        text.matches("finished before by this build: not run again")
            .count(),
        6 - not_run - stopped,
        "{text}"
    );
    assert!(
        std::fs::read(&first).unwrap() == summary,
        "run 000 ran again"
    );
    let rows = csv_rows(&out.join("sweep.csv"));
    assert!(
        rows.iter().all(|r| r.iter().next_back() == Some("")),
        "{rows:?}"
    );
}

/// A sweep into the folder of another scene's sweep is refused; with --overwrite it
/// replaces that sweep's runs, leaving none of them beside its own.
#[test]
fn a_sweep_into_another_scenes_sweep_needs_overwrite() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    let mut scene = sph1d::scene::Scene::seed();
    scene.name = "other".to_string();
    scene.validate().unwrap();
    let other = dir.path().join("other.toml");
    std::fs::write(&other, scene.to_toml()).unwrap();
    let small = |scene: &str, particles: &str, extra: &[&str]| {
        let mut args = vec![
            "sweep",
            scene,
            "--particles",
            particles,
            "--neighbors",
            "16",
            "--t-end",
            "0.02",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend(extra);
        sph1d(&args)
    };
    let output = small("sod", "400,500,600", &[]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let csv = std::fs::read(out.join("sweep.csv")).unwrap();
    let output = small(other.to_str().unwrap(), "400", &[]);
    let text = stderr(&output);
    assert_eq!(output.status.code(), Some(2), "{text}");
    assert!(
        text.contains("holds a sweep of scene `sod`, not `other`") && text.contains("--overwrite"),
        "{text}"
    );
    assert!(std::fs::read(out.join("sweep.csv")).unwrap() == csv);
    assert!(out.join("runs/002/summary.json").exists());
    // A file of the user's own in the folder: --overwrite removes only the sweep's.
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let output = small(other.to_str().unwrap(), "400", &["--overwrite"]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    assert_eq!(std::fs::read(out.join("notes.txt")).unwrap(), b"mine");
    let runs: Vec<String> = std::fs::read_dir(out.join("runs"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(runs, ["000"]);
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("runs/000/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["scene"], "other");
    assert_eq!(csv_rows(&out.join("sweep.csv")).len(), 1);
}

/// SIGTERM stops a scaling study after the current point: the points measured are
/// written and the exit code is 143.
#[test]
fn scaling_stops_on_sigterm_with_the_points_measured() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("scaling");
    let child = spawn(&[
        "scaling",
        "sod",
        "--finder",
        "grid",
        "--particles",
        "1000,2000,4000,8000,16000,32000,64000,128000,256000,512000,1000000,2000000",
        "--steps",
        "3",
        "--threads",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    // Signal once the first point is measured: its line is on stderr (without
    // --quiet, which silences it).
    let mut child = child;
    let mut err = child.stderr.take().unwrap();
    let mut seen = Vec::new();
    let clock = Instant::now();
    while !String::from_utf8_lossy(&seen).contains("particle-updates/s") {
        assert!(
            clock.elapsed() < Duration::from_secs(300),
            "no point measured"
        );
        let mut byte = [0u8; 1];
        use std::io::Read;
        if err.read(&mut byte).unwrap() == 0 {
            break;
        }
        seen.push(byte[0]);
    }
    signal(&child, "-TERM");
    use std::io::Read;
    err.read_to_end(&mut seen).unwrap();
    let status = child.wait().unwrap();
    let text = String::from_utf8_lossy(&seen);
    assert_eq!(status.code(), Some(143), "{text}");
    assert!(text.contains("scaling interrupted by SIGTERM"), "{text}");
    assert!(!text.contains("error:"), "{text}");
    let rows = std::fs::read_to_string(out.join("scaling.csv")).unwrap();
    let measured = rows.lines().count() - 1;
    assert!((1..12).contains(&measured), "{rows}");
}

/// `--vary` on a key with an axis of its own is refused with exit 2, naming the option
/// that sweeps it.
#[test]
fn vary_on_a_key_with_its_own_axis_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    for (vary, option) in [
        ("particles=400,800", "--particles 400,800"),
        ("sph.neighbors=8,16", "--neighbors 8,16"),
        ("sph.kernel=wendland-c4", "--kernel wendland-c4"),
        ("sph.finder=sort,grid", "--finder sort,grid"),
    ] {
        let output = sph1d(&[
            "sweep",
            "sod",
            "--vary",
            vary,
            "--out",
            out.to_str().unwrap(),
        ]);
        let text = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "{vary}: {text}");
        assert!(
            text.contains("a sweep axis of its own") && text.contains(option),
            "{vary}: {text}"
        );
        assert!(!out.exists());
    }
}

/// A sweep that varies `interface_phase` writes the spread of each series over the
/// phases (`phase_spread.csv`: its mean, minimum and maximum of each L1, from the runs'
/// own L1 norms in `sweep.csv`) and its figure, `phase_spread.png`.
#[test]
fn a_sweep_over_the_interface_phase_writes_its_spread_and_figure() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("phase");
    let output = sph1d(&[
        "sweep",
        "sod",
        "--particles",
        "200,400",
        "--set",
        "sph.neighbors=16",
        "--set",
        "t_end=0.01",
        "--set",
        "snapshot_every=0.01",
        "--vary",
        "interface_phase=0,0.25,0.5",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let read = |name: &str| std::fs::read_to_string(out.join(name)).unwrap();
    let column = |header: &str, name: &str| header.split(',').position(|c| c == name).unwrap();
    let sweep = read("sweep.csv");
    let mut lines = sweep.lines();
    let header = lines.next().unwrap();
    let (n, rho) = (column(header, "particles"), column(header, "l1_rho"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 6);
    let spread = read("phase_spread.csv");
    let mut lines = spread.lines();
    let header = lines.next().unwrap();
    let at = |name: &str| column(header, name);
    let series: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(series.len(), 2, "{spread}");
    for s in &series {
        let values: Vec<f64> = rows
            .iter()
            .filter(|r| r[n] == s[at("particles")])
            .map(|r| r[rho].parse().unwrap())
            .collect();
        assert_eq!(values.len(), 3);
        let parse = |name: &str| s[at(name)].parse::<f64>().unwrap();
        let mean = values.iter().sum::<f64>() / 3.0;
        let min = values.iter().copied().fold(f64::INFINITY, f64::min);
        let max = values.iter().copied().fold(0.0, f64::max);
        for (name, expected) in [
            ("l1_rho_mean", mean),
            ("l1_rho_min", min),
            ("l1_rho_max", max),
        ] {
            let got = parse(name);
            assert!(
                (got - expected).abs() <= 1e-6 * expected,
                "{name}: {got} against {expected}"
            );
        }
        assert_eq!(s[at("runs")], "3");
        assert_eq!(s[at("phases")], "0 0.25 0.5");
    }
    let png = std::fs::read(out.join("phase_spread.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG"), "not a PNG");
}

/// `--jobs 2` runs two combinations at a time: the same runs bit for bit (every
/// snapshot), the same `sweep.csv` rows in the plan's order but for the wall times, and
/// `--jobs` beyond the thread count is refused before any run.
#[test]
fn jobs_run_combinations_side_by_side_with_the_same_results() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = |jobs: &str, threads: &str| {
        let out = dir.path().join(format!("jobs{jobs}"));
        let output = sph1d(&[
            "sweep",
            "sod",
            "--particles",
            "400,800",
            "--neighbors",
            "8,16",
            "--set",
            "t_end=0.02",
            "--threads",
            threads,
            "--jobs",
            jobs,
            "--out",
            out.to_str().unwrap(),
        ]);
        (out, output)
    };
    let (one, output) = sweep("1", "2");
    assert!(output.status.success(), "{}", stderr(&output));
    let (two, output) = sweep("2", "2");
    assert!(output.status.success(), "{}", stderr(&output));
    let without_wall_times = |out: &Path| -> Vec<Vec<String>> {
        let text = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let timed = [
            "wall_seconds",
            "total_wall_seconds",
            "particle_updates_per_second",
            "pareto",
            "threads",
        ];
        lines
            .map(|line| {
                line.split(',')
                    .zip(&header)
                    .filter(|(_, name)| !timed.contains(name))
                    .map(|(field, _)| field.to_string())
                    .collect()
            })
            .collect()
    };
    assert_eq!(without_wall_times(&one), without_wall_times(&two));
    assert_eq!(without_wall_times(&one).len(), 4);
    for run in ["000", "001", "002", "003"] {
        for snapshot in ["snapshot_0000.npy", "snapshot_0001.npy"] {
            let path = |out: &Path| out.join("runs").join(run).join(snapshot);
            assert!(
                state_bytes(&path(&one)) == state_bytes(&path(&two)),
                "runs/{run}/{snapshot} differs"
            );
        }
    }
    let (refused, output) = sweep("3", "2");
    assert_eq!(output.status.code(), Some(2), "{}", stderr(&output));
    assert!(stderr(&output).contains("--jobs 3"), "{}", stderr(&output));
    assert!(!refused.join("runs").exists());
}

/// `--rerun` runs the finished runs of a sweep again; without it they are kept.
#[test]
fn rerun_runs_the_finished_runs_again() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    let sweep = |extra: &[&str]| {
        let mut args = vec![
            "sweep",
            "sod",
            "--particles",
            "400",
            "--neighbors",
            "8",
            "--t-end",
            "0.002",
        ];
        args.extend(["--out", out.to_str().unwrap()]);
        args.extend(extra);
        let output = sph1d(&args);
        assert!(output.status.success(), "{}", stderr(&output));
        stderr(&output)
    };
    assert!(!sweep(&[]).contains("not run again"));
    assert!(sweep(&[]).contains("finished before by this build: not run again"));
    assert!(!sweep(&["--rerun"]).contains("not run again"));
}
