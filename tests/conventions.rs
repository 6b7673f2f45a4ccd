//! The conventions of the command line: results on stdout, status (`wrote FILE`),
//! progress and errors on stderr, each message once; a full disk behind either stream
//! is no panic, and a failure (exit 1) when a message or result is lost; `--quiet` silences the progress of
//! every command that has any; counts read "1 thread", "2 threads".

use crate::common::{binary, path_str, sph1d, stderr};

use std::path::Path;
use std::process::{Output, Stdio};

/// `/dev/full`, where every write fails with "No space left on device".
fn full_disk() -> Stdio {
    std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap()
        .into()
}

/// Runs sph1d with `args`, its stdout and stderr captured except the one on `/dev/full`.
fn with_full(stream: &str, args: &[&str]) -> Output {
    let mut command = binary();
    command.args(args);
    match stream {
        "stdout" => command.stdout(full_disk()),
        _ => command.stderr(full_disk()),
    };
    command.output().unwrap()
}

/// A short seed run into `out`.
fn small_run(out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "run",
        "sod",
        "--particles",
        "400",
        "--neighbors",
        "16",
        "--t-end",
        "0.002",
        "--quiet",
        "--out",
        path_str(out),
    ];
    args.extend(extra);
    sph1d(&args)
}

/// `exact`, `compare` and `plot` print their results on stdout and `wrote FILE` on
/// stderr; a run its summary on stdout and nothing on stderr with --quiet.
#[test]
fn results_go_to_stdout_and_status_to_stderr() {
    let dir = tempfile::tempdir().unwrap();
    let exact = dir.path().join("exact.npy");
    let output = sph1d(&["exact", "sod", "--time", "0.1", "-o", path_str(&exact)]);
    assert!(output.status.success(), "{}", stderr(&output));
    let (out, err) = (String::from_utf8_lossy(&output.stdout), stderr(&output));
    assert!(
        out.contains("exact solution at t = 0.1") && out.contains("p* ="),
        "{out}"
    );
    assert!(!out.contains("wrote"), "{out}");
    assert_eq!(err.trim(), format!("wrote {}", exact.display()));

    let run = dir.path().join("run");
    let output = small_run(&run, &[]);
    assert!(output.status.success(), "{}", stderr(&output));
    let out = String::from_utf8_lossy(&output.stdout);
    assert!(out.contains("L1 against the exact solution"), "{out}");
    assert_eq!(stderr(&output), "");

    let snapshot = run.join("snapshot_0001.npy");
    let output = sph1d(&["compare", path_str(&snapshot)]);
    assert!(output.status.success(), "{}", stderr(&output));
    let out = String::from_utf8_lossy(&output.stdout);
    assert!(out.contains("L1  rho") && !out.contains("wrote"), "{out}");
    let json = run.join("snapshot_0001.l1.json");
    assert_eq!(stderr(&output).trim(), format!("wrote {}", json.display()));

    let output = sph1d(&["plot", path_str(&snapshot)]);
    assert!(output.status.success(), "{}", stderr(&output));
    assert_eq!(String::from_utf8_lossy(&output.stdout), "");
    assert!(stderr(&output).starts_with(&format!(
        "wrote {}",
        run.join("snapshot_0001.png").display()
    )));
}

/// With stderr on a full disk, a command never panics (101): one whose messages were
/// lost ends with exit 1 (its files written), bad input keeps its 2, and a command
/// with nothing to say keeps its 0.
#[test]
fn a_full_stderr_is_no_panic() {
    let dir = tempfile::tempdir().unwrap();
    let exact = dir.path().join("exact.npy");
    let output = with_full(
        "stderr",
        &["exact", "sod", "--time", "0.1", "-o", path_str(&exact)],
    );
    assert_eq!(output.status.code(), Some(1));
    assert!(exact.exists());
    let output = with_full("stderr", &["exact", "no-such-scene", "--time", "0.1"]);
    assert_eq!(output.status.code(), Some(2));
    let run = dir.path().join("run");
    let output = with_full(
        "stderr",
        &[
            "run",
            "sod",
            "--particles",
            "400",
            "--neighbors",
            "16",
            "--t-end",
            "0.002",
            "--out",
            path_str(&run),
        ],
    );
    assert_eq!(output.status.code(), Some(0));
    let sweep = dir.path().join("sweep");
    let output = with_full(
        "stderr",
        &[
            "sweep",
            "sod",
            "--particles",
            "400",
            "--neighbors",
            "16",
            "--t-end",
            "0.002",
            "--threads",
            "1",
            "-o",
            path_str(&sweep),
        ],
    );
    assert_eq!(output.status.code(), Some(1));
    assert!(sweep.join("sweep.csv").exists());
}

/// With stdout on a full disk, a command whose results are lost fails with exit 1 and
/// says so once: completion scripts, the man page, the key list, exact's results, the
/// help and the version.
#[test]
fn a_full_stdout_is_exit_1_said_once() {
    let dir = tempfile::tempdir().unwrap();
    let exact = dir.path().join("exact.npy");
    for args in [
        &["completions", "bash"][..],
        &["completions", "zsh"],
        &["man"],
        &["keys"],
        &["exact", "sod", "--time", "0.1", "-o", path_str(&exact)],
        &["--help"],
        &["sweep", "-h"],
        &["--version"],
    ] {
        let output = with_full("stdout", args);
        let text = stderr(&output);
        assert_eq!(output.status.code(), Some(1), "{args:?}: {text}");
        assert_eq!(text.matches("error:").count(), 1, "{args:?}: {text}");
        assert_eq!(
            text.matches("cannot write standard output").count(),
            1,
            "{args:?}: {text}"
        );
        assert_eq!(
            text.matches("No space left on device").count(),
            1,
            "{args:?}: {text}"
        );
    }
}

/// Each refusal is said once, on one `error:` line: a restart's `--set` of a key that
/// changes the physics, a sweep combination the scene rejects.
#[test]
fn refusals_are_said_once() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let output = small_run(&run, &[]);
    assert!(output.status.success(), "{}", stderr(&output));
    let snapshot = run.join("snapshot_0001.npy");
    let output = sph1d(&[
        "run",
        "--restart",
        path_str(&snapshot),
        "--set",
        "sph.alpha=0.5",
        "--out",
        path_str(&dir.path().join("restart")),
    ]);
    let text = stderr(&output);
    assert_eq!(output.status.code(), Some(2), "{text}");
    assert_eq!(text.lines().count(), 1, "{text}");
    assert_eq!(text.matches("error:").count(), 1, "{text}");
    assert_eq!(
        text.matches("a restart may change only").count(),
        1,
        "{text}"
    );

    let sweep = dir.path().join("sweep");
    let output = sph1d(&[
        "sweep",
        "sod",
        "--particles",
        "400",
        "--neighbors",
        "8",
        "--t-end",
        "0.002",
        "--vary",
        "sph.cfl=0.3,2",
        "-o",
        path_str(&sweep),
    ]);
    let text = stderr(&output);
    assert_eq!(output.status.code(), Some(2), "{text}");
    assert_eq!(text.lines().count(), 1, "{text}");
    assert_eq!(text.matches("must be in (0, 1]").count(), 1, "{text}");
    assert!(!sweep.exists());
}

/// `--quiet` is taken by `run`, `sweep` and `scaling`: a sweep prints no line per run
/// (it does without), a scaling study no line per point.
#[test]
fn quiet_silences_the_progress_of_sweeps_and_scaling() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = |name: &str, quiet: &[&str]| {
        let out = dir.path().join(name);
        let mut args = vec![
            "sweep",
            "sod",
            "--particles",
            "400",
            "--neighbors",
            "16",
            "--t-end",
            "0.002",
            "--threads",
            "1",
            "-o",
            path_str(&out),
        ];
        args.extend(quiet);
        let output = binary().args(&args).output().unwrap();
        assert!(output.status.success(), "{}", stderr(&output));
        assert!(out.join("sweep.csv").exists());
        stderr(&output)
    };
    let loud = sweep("loud", &[]);
    assert!(loud.contains("[1/1] N = 400"), "{loud}");
    let quiet = sweep("quiet", &["--quiet"]);
    assert!(!quiet.contains("[1/1]"), "{quiet}");
    assert!(quiet.contains("wrote"), "{quiet}");

    let scaling = |name: &str, quiet: &[&str]| {
        let out = dir.path().join(name);
        let mut args = vec![
            "scaling",
            "--particles",
            "400",
            "--neighbors",
            "16",
            "--steps",
            "1",
            "--finder",
            "grid",
            "--threads",
            "1",
            "-o",
            path_str(&out),
        ];
        args.extend(quiet);
        let output = binary().args(&args).output().unwrap();
        assert!(output.status.success(), "{}", stderr(&output));
        stderr(&output)
    };
    let loud = scaling("scaling-loud", &[]);
    assert!(
        loud.contains("grid N = 400, k = 16, 1 thread: step"),
        "{loud}"
    );
    let quiet = scaling("scaling-quiet", &["-q"]);
    assert!(!quiet.contains("N = 400"), "{quiet}");
}

/// One thread, one shard, one combination: singular; two: plural.
#[test]
fn counts_of_one_are_singular() {
    assert_eq!(sph1d::counted(1, "thread"), "1 thread");
    assert_eq!(sph1d::counted(2_u64, "step"), "2 steps");
    assert_eq!(sph1d::counted(0, "run"), "0 runs");
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let output = small_run(&run, &["--threads", "1"]);
    let out = String::from_utf8_lossy(&output.stdout);
    assert!(out.contains(", 1 thread: t = "), "{out}");
    assert!(!out.contains("1 threads"), "{out}");

    let shard = dir.path().join("shard");
    let output = sph1d(&[
        "sweep",
        "sod",
        "--particles",
        "400",
        "--neighbors",
        "16",
        "--t-end",
        "0.002",
        "--threads",
        "1",
        "--quiet",
        "--shard",
        "0/1",
        "-o",
        path_str(&shard),
    ]);
    let text = stderr(&output);
    assert!(output.status.success(), "{text}");
    assert!(text.contains("shard 0/1: 1 of 1 combination,"), "{text}");
    let merged = dir.path().join("merged");
    let output = sph1d(&["sweep", "merge", path_str(&shard), "-o", path_str(&merged)]);
    let text = stderr(&output);
    assert!(output.status.success(), "{text}");
    assert!(text.contains("merged 1 shard: 1 combination"), "{text}");
    let csv = std::fs::read_to_string(merged.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 2, "{csv}");
}

/// Nothing is left in the temporary folder (`TMPDIR`): not by the commands, whose
/// temporary files sit next to their output and are renamed or removed, nor by the A/B
/// script of benches/scripts, which keeps its results and runs in one folder that it
/// removes however it ends.
#[test]
fn the_temporary_folder_is_left_empty() {
    let dir = tempfile::tempdir().unwrap();
    let tmp = dir.path().join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    let left = || std::fs::read_dir(&tmp).unwrap().count();
    let run = dir.path().join("run");
    let sweep = dir.path().join("sweep");
    let man = dir.path().join("man");
    let snapshot = run.join("snapshot_0001.npy");
    for args in [
        vec![
            "run",
            "sod",
            "--particles",
            "400",
            "--neighbors",
            "16",
            "--t-end",
            "0.002",
            "--quiet",
            "-o",
            path_str(&run),
        ],
        vec!["compare", path_str(&snapshot)],
        vec!["plot", path_str(&snapshot)],
        vec![
            "exact",
            "sod",
            "--time",
            "0.1",
            "-o",
            path_str(&dir.path().join("e.csv")),
            "--csv",
        ],
        vec![
            "sweep",
            "sod",
            "--particles",
            "400",
            "--neighbors",
            "16",
            "--t-end",
            "0.002",
            "--threads",
            "1",
            "--quiet",
            "-o",
            path_str(&sweep),
        ],
        vec!["man", "-o", path_str(&man)],
    ] {
        let output = binary().args(&args).env("TMPDIR", &tmp).output().unwrap();
        assert!(output.status.success(), "{args:?}: {}", stderr(&output));
        assert_eq!(left(), 0, "{args:?} left files in TMPDIR");
    }
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/scripts/ab.sh");
    let output = std::process::Command::new("bash")
        .arg(script)
        .args([
            env!("CARGO_BIN_EXE_sph1d"),
            env!("CARGO_BIN_EXE_sph1d"),
            "1",
        ])
        .arg("tiny|--particles 200 --neighbors 8 --t-end 0.001 --snapshot-every 0.001")
        .env("TMPDIR", &tmp)
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success() && out.contains("ratio"),
        "{out}{}",
        stderr(&output)
    );
    assert_eq!(left(), 0, "ab.sh left files in TMPDIR");
}
