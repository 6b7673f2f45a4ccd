//! Nothing lost through any path: a run never removes or replaces what it reads; no
//! command writes over a run's files, into a running run's folder or over its own input;
//! streams are written as streams; inputs that are not regular files are refused before
//! they block; an exact solution's file is treated as one; and each cause of a failed
//! write is said once.

use crate::common::{path_str, sph1d, stderr};

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// A short Sod run into `out` with snapshots at 0, 0.01 and 0.02 (`particles`).
fn sod_run(out: &Path, particles: &str) {
    let output = sph1d(&[
        "run",
        "sod",
        "--particles",
        particles,
        "--neighbors",
        "16",
        "--t-end",
        "0.02",
        "--snapshot-every",
        "0.01",
        "--quiet",
        "--out",
        path_str(out),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
}

/// A scene file `dir/NAME` whose particles come from `initial`.
fn initial_scene(dir: &Path, name: &str, initial: &str) -> PathBuf {
    let path = dir.join(name);
    let text = format!(
        "name = \"sod\"\nlength = 1.0\ninitial = \"{initial}\"\nt_end = 0.02\n\
         snapshot_every = 0.01\n"
    );
    std::fs::write(&path, text).unwrap();
    path
}

/// The exit code and stderr of `args`; fails if the command takes more than 20 s (a
/// blocked open), killing it.
fn bounded(args: &[&str]) -> (Option<i32>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_sph1d"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if started.elapsed() > Duration::from_secs(20) {
            child.kill().unwrap();
            let _ = child.wait();
            panic!("{args:?} blocked");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let output = child.wait_with_output().unwrap();
    (output.status.code(), stderr(&output))
}

/// A run refuses a folder where one of sph1d's names is its initial file, or its
/// scene file (through a link too), `--overwrite` or not, and the file stays.
#[test]
fn a_run_never_removes_or_replaces_what_it_reads() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    sod_run(&out, "400");
    let initial = out.join("snapshot_0002.npy");
    let before = std::fs::read(&initial).unwrap();
    let scene = initial_scene(dir.path(), "s.toml", "out/snapshot_0002.npy");
    for extra in [&[][..], &["--overwrite"]] {
        let mut args = vec!["run", path_str(&scene), "--quiet", "--out", path_str(&out)];
        args.extend(extra);
        let output = sph1d(&args);
        let err = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "{err}");
        assert!(
            err.contains("initial file") && err.contains("another --out"),
            "{err}"
        );
        assert_eq!(std::fs::read(&initial).unwrap(), before);
    }
    // A link named as a snapshot to the initial file elsewhere, a link named
    // summary.json to the scene file.
    let start = dir.path().join("start.npy");
    std::fs::copy(&initial, &start).unwrap();
    let scene = initial_scene(dir.path(), "t.toml", "start.npy");
    let scene_text = std::fs::read(&scene).unwrap();
    for (name, target) in [("snapshot_0001.npy", &start), ("summary.json", &scene)] {
        let linked = dir.path().join(format!("linked-{name}"));
        std::fs::create_dir(&linked).unwrap();
        std::os::unix::fs::symlink(target, linked.join(name)).unwrap();
        let output = sph1d(&["run", path_str(&scene), "-q", "--out", path_str(&linked)]);
        assert_eq!(output.status.code(), Some(2), "{}", stderr(&output));
        assert_eq!(std::fs::read(&start).unwrap(), before);
        assert_eq!(std::fs::read(&scene).unwrap(), scene_text);
    }
    // Elsewhere the same scene runs.
    let output = sph1d(&[
        "run",
        path_str(&scene),
        "-q",
        "--out",
        path_str(&dir.path().join("o")),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
}

/// `exact`, `compare` and `plot` refuse a name a run folder owns, and any name in a
/// folder a running sph1d has locked, unless `--overwrite`; a snapshot's own figure and
/// report are written.
#[test]
fn no_command_writes_over_a_run_folder_without_overwrite() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    sod_run(&run, "400");
    let snapshot = run.join("snapshot_0001.npy");
    let other = run.join("snapshot_0002.npy");
    let before = std::fs::read(&other).unwrap();
    let refused: [&[&str]; 4] = [
        &[
            "exact",
            "sod",
            "--time",
            "0.02",
            "--points",
            "400",
            "-o",
            path_str(&other),
        ],
        &[
            "compare",
            path_str(&snapshot),
            "-o",
            &format!("{}/summary.json", path_str(&run)),
        ],
        &[
            "plot",
            path_str(&snapshot),
            "-o",
            &format!("{}/snapshot_0002.png", path_str(&run)),
        ],
        &[
            "exact",
            "sod",
            "--time",
            "0.1",
            "--csv",
            "-o",
            &format!("{}/conservation.csv", path_str(&run)),
        ],
    ];
    for args in refused {
        let output = sph1d(args);
        let err = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("--overwrite"), "{err}");
    }
    assert_eq!(std::fs::read(&other).unwrap(), before);
    // The snapshot's own products, and names of the user's.
    for args in [
        &["plot", path_str(&snapshot)][..],
        &["compare", path_str(&snapshot)],
        &[
            "exact",
            "sod",
            "--time",
            "0.1",
            "-o",
            &format!("{}/exact.npy", path_str(&run)),
        ],
    ] {
        let output = sph1d(args);
        assert!(output.status.success(), "{args:?}: {}", stderr(&output));
    }
    // A running sph1d holds the lock: only the snapshot's own products go there.
    let lock = std::fs::File::open(run.join(".sph1d.lock")).unwrap();
    rustix::fs::flock(&lock, rustix::fs::FlockOperation::NonBlockingLockExclusive).unwrap();
    let mine = format!("{}/mine.npy", path_str(&run));
    let output = sph1d(&["exact", "sod", "--time", "0.1", "-o", &mine]);
    let err = stderr(&output);
    assert_eq!(output.status.code(), Some(2), "{err}");
    assert!(err.contains("in use by a running sph1d"), "{err}");
    let output = sph1d(&["plot", path_str(&snapshot)]);
    assert!(output.status.success(), "{}", stderr(&output));
    let output = sph1d(&["exact", "sod", "--time", "0.1", "-o", &mine, "--overwrite"]);
    assert!(output.status.success(), "{}", stderr(&output));
    drop(lock);
    let output = sph1d(&[
        "exact",
        "sod",
        "--time",
        "0.02",
        "-o",
        path_str(&other),
        "--overwrite",
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
}

/// An output that is an input (the same file, through a symbolic or a hard link) is
/// refused, and a `.npy` name for a figure or a report.
#[test]
fn an_output_that_is_an_input_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    sod_run(&run, "400");
    let s3 = dir.path().join("s3.npy");
    std::fs::copy(run.join("snapshot_0002.npy"), &s3).unwrap();
    let before = std::fs::read(&s3).unwrap();
    let link = dir.path().join("link.json");
    std::os::unix::fs::symlink(&s3, &link).unwrap();
    let hard = dir.path().join("hard.json");
    std::fs::hard_link(&s3, &hard).unwrap();
    let scene = dir.path().join("scene.toml");
    std::fs::write(&scene, sph1d::scene::Scene::seed().to_toml()).unwrap();
    let keep = dir.path().join("keep.npy");
    let cases: [&[&str]; 6] = [
        &["compare", path_str(&s3), "-o", path_str(&s3)],
        &["compare", path_str(&s3), "-o", path_str(&link)],
        &[
            "compare",
            path_str(&s3),
            "-o",
            path_str(&hard),
            "--overwrite",
        ],
        &[
            "exact",
            path_str(&scene),
            "--time",
            "0.1",
            "--csv",
            "-o",
            path_str(&scene),
        ],
        &["plot", path_str(&s3), "-o", path_str(&keep)],
        &["compare", path_str(&s3), "-o", path_str(&keep)],
    ];
    for args in cases {
        let output = sph1d(args);
        assert_eq!(
            output.status.code(),
            Some(2),
            "{args:?}: {}",
            stderr(&output)
        );
    }
    assert_eq!(std::fs::read(&s3).unwrap(), before);
    assert!(!keep.exists());
    assert_eq!(
        std::fs::read(&scene).unwrap(),
        sph1d::scene::Scene::seed().to_toml().as_bytes()
    );
}

/// `-`, `/dev/stdout` and `/proc/self/fd/1` are written as the stream they are: a pipe
/// gets the bytes, and a file opened for appending keeps what it held.
#[test]
fn streams_are_written_directly() {
    for name in ["-", "/dev/stdout", "/proc/self/fd/1"] {
        let output = sph1d(&[
            "exact", "sod", "--time", "0.1", "--points", "10", "--csv", "-o", name,
        ]);
        assert!(output.status.success(), "{name}: {}", stderr(&output));
        let text = String::from_utf8_lossy(&output.stdout);
        assert!(
            text.contains("x,rho,v,p,u\n") && text.lines().count() >= 12,
            "{name}: {text}"
        );
    }
    let dir = tempfile::tempdir().unwrap();
    let all = dir.path().join("all.csv");
    std::fs::write(&all, "earlier\n").unwrap();
    let appending = std::fs::OpenOptions::new().append(true).open(&all).unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_sph1d"))
        .args([
            "exact",
            "sod",
            "--time",
            "0.1",
            "--points",
            "10",
            "--csv",
            "-o",
            "/dev/stdout",
        ])
        .stdout(appending)
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", stderr(&output));
    let text = std::fs::read_to_string(&all).unwrap();
    assert!(
        text.starts_with("earlier\n") && text.contains("x,rho,v,p,u\n"),
        "{text}"
    );
    // A figure on a pipe is the PNG's bytes.
    let run = dir.path().join("run");
    sod_run(&run, "400");
    let output = sph1d(&["plot", path_str(&run.join("snapshot_0001.npy")), "-o", "-"]);
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(output.stdout.starts_with(b"\x89PNG"));
}

/// An input reached through a scene's `initial`, a shard, or the command line that is
/// not a regular file (a FIFO, a device, a file of /proc) is refused at once, without
/// blocking.
#[test]
fn inputs_that_are_not_regular_files_are_refused_without_blocking() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("fifo.npy");
    let mode = rustix::fs::Mode::RUSR | rustix::fs::Mode::WUSR;
    rustix::fs::mkfifoat(rustix::fs::CWD, &fifo, mode).unwrap();
    let out = dir.path().join("out");
    for (name, initial) in [
        ("f.toml", "fifo.npy"),
        ("z.toml", "/dev/zero"),
        ("p.toml", "/proc/self/status"),
    ] {
        let scene = initial_scene(dir.path(), name, initial);
        let (code, err) = bounded(&["run", path_str(&scene), "-q", "--out", path_str(&out)]);
        assert_eq!(code, Some(2), "{initial}: {err}");
        assert!(err.contains("not a regular file"), "{initial}: {err}");
    }
    // A shard.json that is a FIFO.
    let shard = dir.path().join("shard");
    std::fs::create_dir(&shard).unwrap();
    rustix::fs::mkfifoat(rustix::fs::CWD, shard.join("shard.json"), mode).unwrap();
    let merged = dir.path().join("merged");
    let (code, err) = bounded(&[
        "sweep",
        "merge",
        path_str(&shard),
        "--out",
        path_str(&merged),
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("not a regular file"), "{err}");
}

/// A message that cannot be written to stderr (a full disk) is no panic, and fails the
/// command that otherwise succeeded: exit 1, its file written.
#[test]
fn a_full_stderr_is_exit_1_without_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let exact = dir.path().join("exact.npy");
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let output: Output = Command::new(env!("CARGO_BIN_EXE_sph1d"))
        .args(["exact", "sod", "--time", "0.1", "-o", path_str(&exact)])
        .stderr(full)
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    assert!(exact.exists());
}

/// An exact solution's file is drawn as one (its title and legend say so), cannot be
/// restarted from, and `compare --reference` writes its own report beside the snapshot,
/// leaving the one against the exact solution.
#[test]
fn an_exact_file_is_treated_as_one_and_reports_do_not_collide() {
    let dir = tempfile::tempdir().unwrap();
    let exact = dir.path().join("exact.npy");
    let output = sph1d(&[
        "exact",
        "sod",
        "--time",
        "0.1",
        "--points",
        "400",
        "-o",
        path_str(&exact),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let read = sph1d::snapshot::read(&exact).unwrap();
    let scene = sph1d::scene::Scene::from_toml(&read.meta.scene, "exact").unwrap();
    let (title, label) =
        sph1d::cli::postprocess::figure_text(&read, &scene, sph1d::plot::Units::Code);
    assert!(
        title.contains("exact solution") && !title.contains("finder"),
        "{title}"
    );
    assert_ne!(label, sph1d::plot::PARTICLES_LABEL);
    let output = sph1d(&[
        "run",
        "--restart",
        path_str(&exact),
        "--out",
        path_str(&dir.path().join("r")),
    ]);
    let err = stderr(&output);
    assert_eq!(output.status.code(), Some(2), "{err}");
    assert!(
        err.contains("exact solution") && err.contains("not a run's snapshot"),
        "{err}"
    );

    let (run, reference) = (dir.path().join("run"), dir.path().join("reference"));
    sod_run(&run, "400");
    sod_run(&reference, "800");
    let snapshot = run.join("snapshot_0002.npy");
    let output = sph1d(&["compare", path_str(&snapshot)]);
    assert!(output.status.success(), "{}", stderr(&output));
    let against_exact = std::fs::read(run.join("snapshot_0002.l1.json")).unwrap();
    let output = sph1d(&[
        "compare",
        path_str(&snapshot),
        "--reference",
        path_str(&reference.join("snapshot_0002.npy")),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    assert_eq!(
        std::fs::read(run.join("snapshot_0002.l1.json")).unwrap(),
        against_exact
    );
    let report = std::fs::read_to_string(run.join("snapshot_0002.reference.l1.json")).unwrap();
    assert!(report.contains("\"reference\""), "{report}");
}

/// A write that fails names its file once, the figure's too, and a lock file that
/// cannot be opened is called a lock file.
#[test]
fn failed_writes_name_the_file_once() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    sod_run(&run, "400");
    // A name so long that the temporary file beside it cannot be created.
    let long = "a".repeat(246);
    for (args, name) in [
        (vec!["exact", "sod", "--time", "0.1"], format!("{long}.npy")),
        (
            vec!["plot", path_str(&run.join("snapshot_0001.npy"))],
            format!("{long}.png"),
        ),
    ] {
        let path = dir.path().join(&name);
        let mut args = args;
        args.extend(["-o", path_str(&path)]);
        let output = sph1d(&args);
        let err = stderr(&output);
        assert_eq!(output.status.code(), Some(1), "{err}");
        assert_eq!(err.matches(&name).count(), 1, "{err}");
        assert!(err.contains("File name too long"), "{err}");
    }
    let locked = dir.path().join("locked");
    std::fs::create_dir_all(locked.join(".sph1d.lock")).unwrap();
    let output = sph1d(&[
        "run",
        "sod",
        "--particles",
        "400",
        "--neighbors",
        "16",
        "-q",
        "--out",
        path_str(&locked),
    ]);
    let err = stderr(&output);
    assert_eq!(output.status.code(), Some(1), "{err}");
    assert!(
        err.contains("lock file") && !err.contains("output folder"),
        "{err}"
    );
}
