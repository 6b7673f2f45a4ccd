//! How a run stops: SIGINT or SIGTERM end it after the current step with that state
//! written as a snapshot, its path and the command that continues it printed, and exit
//! 130 or 143; continuing gives the uninterrupted run's bytes. The conservation log
//! always has a row for the last step.

use crate::common::{binary, in_pool, long_scene, sph1d, stderr};

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use sph1d::run::conservation;
use sph1d::run::{self, snapshot_name, Interrupt, RunError, RunOptions};

fn run_args<'a>(scene: &'a str, out: &'a Path) -> Vec<&'a str> {
    vec![
        "run",
        scene,
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--threads",
        "2",
    ]
}

/// Starts the run, sends `signal` once its first snapshot after the start is on disk,
/// and returns the exit code and the standard error.
fn signalled(scene: &str, out: &Path, signal: &str) -> (Option<i32>, String) {
    let child = binary()
        .args(run_args(scene, out))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let clock = Instant::now();
    while !out.join(snapshot_name(1)).exists() {
        assert!(clock.elapsed() < Duration::from_secs(120), "no snapshot 1");
        std::thread::sleep(Duration::from_millis(5));
    }
    // The shell's own `kill`, so that no `kill` program needs to be installed.
    let status = Command::new("sh")
        .args(["-c", &format!("kill {signal} {}", child.id())])
        .status()
        .unwrap();
    assert!(status.success());
    let output = child.wait_with_output().unwrap();
    (output.status.code(), stderr(&output))
}

#[test]
fn a_signal_stops_after_the_step_and_the_printed_restart_continues_bitwise() {
    let dir = tempfile::tempdir().unwrap();
    let scene = long_scene(dir.path(), "long", 0.001);
    let reference = dir.path().join("reference");
    let output = sph1d(&run_args(&scene, &reference));
    assert!(output.status.success(), "{}", stderr(&output));

    let out = dir.path().join("interrupted");
    let (code, message) = signalled(&scene, &out, "-INT");
    assert_eq!(code, Some(130), "{message}");
    assert!(
        message.contains("interrupted by SIGINT at step "),
        "{message}"
    );
    // A deliberate stop is no error.
    assert!(!message.contains("error:"), "{message}");
    let command = message
        .lines()
        .find_map(|line| line.strip_prefix("continue with: sph1d "))
        .unwrap_or_else(|| panic!("no restart command in {message}"));
    let args: Vec<&str> = command.split_whitespace().collect();
    assert_eq!(args[..2], ["run", "--restart"], "{command}");
    let snapshot = Path::new(args[2]);
    assert!(snapshot.starts_with(&out), "{command}");
    assert!(message.contains(&format!("the state is in {}", snapshot.display())));
    let state = sph1d::snapshot::read(snapshot).unwrap();
    assert!(state.meta.step > 0 && state.meta.time < 0.01);
    assert!(!out.join("summary.json").exists());

    let output = binary().args(&args).arg("--quiet").output().unwrap();
    assert!(output.status.success(), "{}", stderr(&output));
    for index in 0..=10 {
        let name = snapshot_name(index);
        assert!(
            std::fs::read(out.join(&name)).unwrap()
                == std::fs::read(reference.join(&name)).unwrap(),
            "{name} differs from the uninterrupted run's"
        );
    }
    assert!(
        std::fs::read(out.join(conservation::FILE_NAME)).unwrap()
            == std::fs::read(reference.join(conservation::FILE_NAME)).unwrap(),
        "conservation.csv differs"
    );

    let out = dir.path().join("terminated");
    let (code, message) = signalled(&scene, &out, "-TERM");
    assert_eq!(code, Some(143), "{message}");
    assert!(
        message.contains("interrupted by SIGTERM at step ")
            && message.contains("continue with: sph1d run --restart "),
        "{message}"
    );
}

/// In the library: a flag already raised stops the run before its first step, with the
/// state written and named in the error; restarting from it gives the uninterrupted
/// run's files.
#[test]
fn an_interrupt_writes_the_state_and_restarting_from_it_is_bitwise() {
    let mut scene = sph1d::scene::Scene::seed();
    scene.particles = 900;
    scene.sph.neighbors = 16;
    scene.t_end = 0.004;
    scene.snapshot_every = 0.002;
    scene.validate().unwrap();
    let full = tempfile::tempdir().unwrap();
    in_pool(2, || run::run(&scene, full.path(), &RunOptions::default())).unwrap();

    let dir = tempfile::tempdir().unwrap();
    let interrupt = Interrupt::new();
    interrupt.raise(2);
    let options = RunOptions {
        interrupt: Some(interrupt),
        ..RunOptions::default()
    };
    let error = in_pool(2, || run::run(&scene, dir.path(), &options)).unwrap_err();
    let RunError::Interrupted {
        signal: 2,
        snapshot,
        step: 0,
        ..
    } = &error
    else {
        panic!("{error}")
    };
    assert_eq!(snapshot, &dir.path().join("interrupted_step_000000.npy"));
    let text = error.to_string();
    assert!(
        text.contains("interrupted by SIGINT at step 0, t = ")
            && text.ends_with(&format!("sph1d run --restart {}", snapshot.display())),
        "{text}"
    );
    in_pool(1, || {
        run::resume(
            snapshot,
            &Default::default(),
            dir.path(),
            &RunOptions::default(),
        )
    })
    .unwrap();
    for name in [
        snapshot_name(1),
        snapshot_name(2),
        conservation::FILE_NAME.into(),
    ] {
        // Snapshots but for their provenance (the thread count differs).
        let read = |dir: &std::path::Path| match name.ends_with(".npy") {
            true => crate::common::state_bytes(&dir.join(&name)),
            false => std::fs::read(dir.join(&name)).unwrap(),
        };
        assert!(read(dir.path()) == read(full.path()), "{name} differs");
    }
}

#[test]
fn the_last_step_is_always_logged() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let output = sph1d(&[
        "run",
        "--out",
        out.to_str().unwrap(),
        "--particles",
        "400",
        "--neighbors",
        "8",
        "--t-end",
        "0.01",
        "--log-every",
        "7",
        "--quiet",
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let steps = summary["steps"].as_u64().unwrap();
    assert_ne!(
        steps % 7,
        0,
        "pick a run whose step count is not a multiple of 7"
    );
    let log = std::fs::read_to_string(out.join(conservation::FILE_NAME)).unwrap();
    let last: u64 = log
        .lines()
        .last()
        .and_then(|line| line.split(',').next())
        .and_then(|step| step.parse().ok())
        .unwrap();
    assert_eq!(last, steps, "{log}");
    let rows: Vec<&str> = log.lines().skip(1).collect();
    assert_eq!(rows.len() as u64, steps / 7 + 2, "{log}");
}

/// The command printed on SIGINT continues the run exactly: it repeats `--log-every`
/// (the continued log has the uninterrupted run's rows) and quotes a folder name that
/// is not UTF-8 so that the shell passes the very bytes.
#[test]
fn the_printed_restart_repeats_log_every_and_quotes_any_path() {
    use std::os::unix::ffi::OsStrExt;
    let dir = tempfile::tempdir().unwrap();
    let scene = long_scene(dir.path(), "long", 0.001);
    let reference = dir.path().join("reference");
    let mut args = run_args(&scene, &reference);
    args.extend(["--log-every", "7"]);
    let output = sph1d(&args);
    assert!(output.status.success(), "{}", stderr(&output));

    let name = std::ffi::OsStr::from_bytes(b"it's \xff run");
    let out = dir.path().join(name);
    let child = binary()
        .args([
            "run",
            &scene,
            "--quiet",
            "--threads",
            "2",
            "--log-every",
            "7",
            "--out",
        ])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let clock = Instant::now();
    while !out.join(snapshot_name(1)).exists() {
        assert!(clock.elapsed() < Duration::from_secs(120), "no snapshot 1");
        std::thread::sleep(Duration::from_millis(5));
    }
    let status = Command::new("sh")
        .args(["-c", &format!("kill -INT {}", child.id())])
        .status()
        .unwrap();
    assert!(status.success());
    let output = child.wait_with_output().unwrap();
    let text = stderr(&output);
    assert_eq!(output.status.code(), Some(130), "{text}");
    let command = text
        .lines()
        .find_map(|line| line.strip_prefix("continue with: "))
        .unwrap_or_else(|| panic!("{text}"));
    assert!(command.ends_with(" --log-every 7"), "{command}");
    let command = command.replacen("sph1d", env!("CARGO_BIN_EXE_sph1d"), 1);
    let output = Command::new("bash")
        .args(["-c", &format!("{command} --quiet")])
        .output()
        .unwrap();
    assert!(output.status.success(), "{command}: {}", stderr(&output));
    assert!(
        std::fs::read(out.join(conservation::FILE_NAME)).unwrap()
            == std::fs::read(reference.join(conservation::FILE_NAME)).unwrap(),
        "the continued log differs from the uninterrupted one"
    );
}
