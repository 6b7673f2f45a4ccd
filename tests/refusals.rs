//! Refusals of what cannot be run, each before anything starts and with exit 2: thread
//! counts past four per core, inputs that are not regular files, point and particle
//! counts beyond the memory, names, windows and snapshot counts out of range; and
//! messages that repeat nothing.

use crate::common::{binary, scene_file, sph1d, stderr};

use std::path::Path;

/// Runs the binary with `args` (and `env`), killing it and failing if it has not ended
/// within a minute.
fn within_a_minute(args: &[&str], env: &[(&str, &str)]) -> std::process::Output {
    use std::process::Stdio;
    let mut child = binary()
        .args(args)
        .envs(env.iter().copied())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let clock = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if clock.elapsed() > std::time::Duration::from_secs(60) {
            child.kill().unwrap();
            let output = child.wait_with_output().unwrap();
            panic!(
                "{args:?} {env:?} still running after a minute: {}",
                stderr(&output)
            );
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

/// An empty (or blank) `RAYON_NUM_THREADS` counts as unset, as rayon takes it: the run
/// starts one thread per core.
#[test]
fn an_empty_rayon_num_threads_counts_as_unset() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    for value in ["", " "] {
        let args = [
            "run",
            "sod",
            "--particles",
            "400",
            "--t-end",
            "0.002",
            "--out",
            out,
            "--quiet",
            "--overwrite",
        ];
        let output = within_a_minute(&args, &[("RAYON_NUM_THREADS", value)]);
        assert_eq!(
            output.status.code(),
            Some(0),
            "{value:?}: {}",
            stderr(&output)
        );
        let summary = std::fs::read_to_string(Path::new(out).join("summary.json")).unwrap();
        let cores = std::thread::available_parallelism().map_or(1, usize::from);
        assert!(
            summary.contains(&format!("\"threads\": {cores}")),
            "{value:?}: {summary}"
        );
    }
}

/// More than four threads per core, by the flag or by `RAYON_NUM_THREADS`, is refused
/// before any starts or anything is written.
#[test]
fn thread_counts_beyond_four_per_core_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    type Case<'a> = (&'a [&'a str], &'a [(&'a str, &'a str)], &'a str);
    let cases: [Case; 4] = [
        (&["--threads", "60000"], &[], "--threads 60000"),
        (
            &[],
            &[("RAYON_NUM_THREADS", "60000")],
            "RAYON_NUM_THREADS = 60000",
        ),
        (
            &[],
            &[("RAYON_NUM_THREADS", "many")],
            "RAYON_NUM_THREADS = \"many\"",
        ),
        (
            &["--threads", "60000", "--restart", "x.npy"],
            &[],
            "--threads 60000",
        ),
    ];
    for (extra, env, named) in cases {
        let mut args = vec!["run", "--out", out, "--quiet"];
        if !extra.contains(&"--restart") {
            args.extend(["sod", "--particles", "400", "--t-end", "0.01"]);
        }
        args.extend(extra);
        let output = within_a_minute(&args, env);
        let text = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {text}");
        let why = match env.first() {
            Some((_, "many")) => "a whole number of threads",
            _ => "threads per core",
        };
        assert!(text.contains(named) && text.contains(why), "{text}");
        assert!(!Path::new(out).exists(), "{args:?} wrote its folder");
    }
    let output = within_a_minute(&["sweep", "sod", "--threads", "60000", "--out", out], &[]);
    assert_eq!(output.status.code(), Some(2), "{}", stderr(&output));
    let output = within_a_minute(
        &[
            "scaling",
            "--particles",
            "1000",
            "--threads",
            "60000",
            "--out",
            out,
        ],
        &[],
    );
    assert_eq!(output.status.code(), Some(2), "{}", stderr(&output));
    assert!(!Path::new(out).exists());
}

/// A FIFO (or a folder) given as a snapshot or a scene is refused with exit 2 at once,
/// not read (which would block without a writer).
#[test]
fn inputs_that_are_not_regular_files_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe.npy");
    let status = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(status.success());
    let fifo = fifo.to_str().unwrap();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    let folder = dir.path().to_str().unwrap();
    for args in [
        vec!["compare", fifo],
        vec!["plot", fifo],
        vec!["run", "--restart", fifo, "--out", out],
        vec!["run", fifo, "--out", out],
        vec!["sweep", fifo, "--out", out],
        vec!["exact", fifo, "--time", "0.1", "-o", &format!("{out}.npy")],
        vec!["compare", folder],
    ] {
        let output = within_a_minute(&args, &[]);
        let text = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {text}");
        let what = if args.contains(&folder) {
            "is a folder"
        } else {
            "is a FIFO"
        };
        assert!(text.contains(what), "{args:?}: {text}");
    }
    assert!(!Path::new(out).exists());
}

/// `exact --points` gets the memory check of a run of as many particles: refused before
/// allocating, naming the flag.
#[test]
fn exact_points_beyond_the_memory_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("exact.npy");
    let output = within_a_minute(
        &[
            "exact",
            "sod",
            "--time",
            "0.1",
            "--points",
            "4294967295",
            "-o",
            out.to_str().unwrap(),
        ],
        &[],
    );
    let text = stderr(&output);
    assert_eq!(output.status.code(), Some(2), "{text}");
    assert!(
        text.contains("--points 4294967295") && text.contains("GiB are available"),
        "{text}"
    );
    assert!(!out.exists());
}

/// A sweep with a combination over the memory limit is refused with exit 2 before any
/// run, as a run of that size would be.
#[test]
fn a_sweep_combination_beyond_the_memory_is_refused_before_any_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    let output = within_a_minute(
        &[
            "sweep",
            "sod",
            "--particles",
            "400,4000000000",
            "--neighbors",
            "16",
            "--t-end",
            "0.01",
            "--out",
            out.to_str().unwrap(),
        ],
        &[],
    );
    let text = stderr(&output);
    assert_eq!(output.status.code(), Some(2), "{text}");
    assert!(
        text.contains("combination N = 4000000000") && text.contains("GiB are available"),
        "{text}"
    );
    assert!(!out.exists(), "a run was started");
}

/// Scene names that cannot name a folder of their own (`.`, `..`, longer than 255
/// bytes) and an `l1_window` of three numbers are refused with exit 2; a
/// `snapshot_every` of exactly t_end / 10^5 is accepted.
#[test]
fn scene_names_windows_and_the_snapshot_limit_are_checked_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let long = format!("name = \"sod\" => name = \"{}\"", "n".repeat(256));
    let cases = [
        ("name = \"sod\" => name = \"..\"", "`name` = \"..\""),
        ("name = \"sod\" => name = \".\"", "`name` = \".\""),
        (long.as_str(), "at most 255 bytes"),
        ("l1_window = [0.1, 0.2, 0.3]", "must be two numbers"),
    ];
    for (edit, expected) in cases {
        let scene = scene_file(dir.path(), edit);
        let output = sph1d(&["run", &scene, "--out", out.to_str().unwrap(), "--quiet"]);
        let text = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "{edit}: {text}");
        assert!(text.contains(expected), "{edit}: {text}");
        assert!(!out.exists(), "{edit}: wrote its folder");
        // Without --out the default folder output/NAME is never written either.
        let output = binary()
            .args(["run", &scene, "--quiet"])
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert_eq!(output.status.code(), Some(2), "{edit}: {}", stderr(&output));
    }
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(names, ["scene.toml"], "something was written");
    // 255 bytes is a folder name, and t_end / 10^5 is 10^5 snapshots, the limit.
    let mut scene = sph1d::scene::Scene::seed();
    scene.name = "n".repeat(255);
    scene.validate().unwrap();
    scene.name = "sod".to_string();
    scene.t_end = 0.05;
    scene.snapshot_every = 5e-7;
    assert_eq!(scene.t_end / scene.snapshot_every, 100000.00000000001);
    scene.validate().unwrap();
}

/// Messages say each thing once, and numbers as numbers: the OS cause of a failed
/// write appears once, and 1e-300 is not written out in 300 digits.
#[test]
fn messages_repeat_nothing_and_show_numbers_short() {
    let output = sph1d(&["exact", "sod", "--time", "0.1", "-o", "/proc/nowhere/x.npy"]);
    let text = stderr(&output);
    assert_eq!(output.status.code(), Some(1), "{text}");
    assert_eq!(
        text.matches("No such file or directory").count(),
        1,
        "{text}"
    );
    assert!(text.contains("/proc/nowhere"), "{text}");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let output = sph1d(&[
        "run",
        "sod",
        "--snapshot-every",
        "1e-300",
        "--out",
        out.to_str().unwrap(),
    ]);
    let text = stderr(&output);
    assert_eq!(output.status.code(), Some(2), "{text}");
    assert!(
        text.contains("`snapshot_every` = 1e-300") && text.len() < 300,
        "{text}"
    );
}
