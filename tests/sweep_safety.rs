//! Nothing of a sweep's lost through any path: a run the user put inside a sweep's
//! folder, a merge into a folder holding another sweep, a signal that stops the
//! running runs, a key given twice, a sweep varying the scene's name given again,
//! shards whose split was edited; the cost-only rows, and the default folders.

use crate::common::{binary, csv_table, path_str, sph1d, stderr};

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// `sph1d sweep sod` of 400-particle runs (k = 16, to t = 0.02) with `extra`.
fn small_sweep(extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "sweep",
        "sod",
        "--neighbors",
        "16",
        "--t-end",
        "0.02",
        "--threads",
        "2",
    ];
    args.extend_from_slice(extra);
    sph1d(&args)
}

/// The column `name` of `sweep.csv` in `folder`.
fn column(folder: &Path, name: &str) -> Vec<String> {
    let (header, rows) = csv_table(&folder.join("sweep.csv"));
    let at = header.iter().position(|h| h == name).unwrap();
    rows.into_iter().map(|row| row[at].clone()).collect()
}

fn wait_for(what: &str, done: impl Fn() -> bool) {
    let clock = Instant::now();
    while !done() {
        assert!(clock.elapsed() < Duration::from_secs(300), "no {what}");
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// A scene of some seconds a run (the seed, N = 10 000, k = 16, to t = 0.03), so that a
/// signal finds its runs running.
fn slow_scene(dir: &Path) -> String {
    let mut scene = sph1d::scene::Scene::seed();
    scene.name = "slow".to_string();
    scene.particles = 10_000;
    scene.sph.neighbors = 16;
    scene.t_end = 0.03;
    scene.snapshot_every = 0.03;
    scene.validate().unwrap();
    let path = dir.join("slow.toml");
    std::fs::write(&path, scene.to_toml()).unwrap();
    path_str(&path).to_string()
}

#[test]
fn a_key_given_twice_is_refused_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    let out = path_str(&out);
    for args in [
        &["--vary", "gamma=1.4", "--vary", "gamma=1.6"][..],
        &["--set", "sph.cfl=0.2", "--set", "sph.cfl=0.3"],
    ] {
        let mut all = vec!["--particles", "400", "--out", out];
        all.extend_from_slice(args);
        let output = small_sweep(&all);
        let text = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {text}");
        let key = args[1].split('=').next().unwrap();
        assert!(
            text.contains(&format!("`{key}` is given")) && text.contains("give each key once"),
            "{text}"
        );
    }
    assert!(!dir.path().join("sweep/runs").exists());
    let output = sph1d(&[
        "run",
        "sod",
        "--set",
        "gamma=1.4",
        "--set",
        "gamma = 1.6",
        "--out",
        out,
    ]);
    let text = stderr(&output);
    assert_eq!(output.status.code(), Some(2), "{text}");
    assert!(text.contains("`gamma` is given twice to --set"), "{text}");
}

#[test]
fn shards_whose_split_was_edited_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let folders: Vec<String> = (0..3)
        .map(|i| path_str(&dir.path().join(format!("shard{i}"))).to_string())
        .collect();
    for (i, folder) in folders.iter().enumerate() {
        let shard = format!("{i}/3");
        let output = small_sweep(&[
            "--particles",
            "400,500,600",
            "--shard",
            &shard,
            "--out",
            folder,
        ]);
        assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    }
    let file = Path::new(&folders[1]).join("shard.json");
    let text = std::fs::read_to_string(&file).unwrap();
    assert!(text.contains("\"shard\": \"1/3\""), "{text}");
    std::fs::write(
        &file,
        text.replace("\"shard\": \"1/3\"", "\"shard\": \"1/2\""),
    )
    .unwrap();
    let merged = dir.path().join("merged");
    let mut args = vec!["sweep", "merge"];
    args.extend(folders.iter().map(String::as_str));
    args.extend(["--out", path_str(&merged)]);
    let output = sph1d(&args);
    let text = stderr(&output);
    assert_eq!(output.status.code(), Some(2), "{text}");
    assert!(
        text.contains("is shard 1/2, but") && text.contains("is shard 0/3"),
        "{text}"
    );
    assert!(!merged.join("sweep.csv").exists());
}

#[test]
fn cost_only_rows_that_finished_have_no_error() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    let output = sph1d(&[
        "sweep",
        "blast-waves",
        "--particles",
        "400",
        "--neighbors",
        "16",
        "--t-end",
        "0.002",
        "--out",
        path_str(&out),
    ]);
    let text = stderr(&output);
    assert_eq!(output.status.code(), Some(0), "{text}");
    assert!(text.contains("the sweep reports cost only"), "{text}");
    assert_eq!(column(&out, "steps").len(), 1);
    assert!(!column(&out, "steps")[0].is_empty());
    assert_eq!(column(&out, "error"), [""]);
}

#[test]
fn sweep_and_scaling_default_to_folders_named_after_the_scene() {
    let dir = tempfile::tempdir().unwrap();
    let output = binary()
        .current_dir(dir.path())
        .args([
            "sweep",
            "sod",
            "--particles",
            "400",
            "--neighbors",
            "16",
            "--t-end",
            "0.02",
        ])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    assert!(dir.path().join("output/sod-sweep/sweep.csv").is_file());
    let output = binary()
        .current_dir(dir.path())
        .args([
            "scaling",
            "sod",
            "--finder",
            "grid",
            "--particles",
            "500",
            "--steps",
            "1",
            "--threads",
            "1",
            "--quiet",
        ])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    assert!(dir.path().join("output/sod-scaling/scaling.csv").is_file());
    for command in ["sweep", "scaling"] {
        let help = sph1d(&[command, "--help"]);
        let text = String::from_utf8_lossy(&help.stdout);
        assert!(
            text.contains(&format!("[default: output/SCENE-NAME-{command}]")),
            "{text}"
        );
    }
}

#[test]
fn a_sweep_that_varies_the_name_continues_with_the_same_command() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    let args = [
        "--particles",
        "400",
        "--vary",
        "name=a,b",
        "--out",
        path_str(&out),
    ];
    let output = small_sweep(&args);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let output = small_sweep(&args);
    let text = stderr(&output);
    assert_eq!(output.status.code(), Some(0), "{text}");
    assert_eq!(
        text.matches("finished before by this build: not run again")
            .count(),
        2,
        "{text}"
    );
}

#[test]
fn a_merge_into_a_folder_of_another_sweep_needs_overwrite() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name);
    let other = path("other");
    let output = small_sweep(&["--particles", "400,450", "--out", path_str(&other)]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let table = std::fs::read(other.join("sweep.csv")).unwrap();
    let shards: Vec<String> = (0..2)
        .map(|i| path_str(&path(&format!("shard{i}"))).to_string())
        .collect();
    for (i, folder) in shards.iter().enumerate() {
        let shard = format!("{i}/2");
        let output = small_sweep(&["--particles", "500,600", "--shard", &shard, "--out", folder]);
        assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    }
    let merge = |out: &Path, extra: &[&str]| {
        let mut args = vec![
            "sweep",
            "merge",
            &shards[0],
            &shards[1],
            "--out",
            path_str(out),
        ];
        args.extend_from_slice(extra);
        sph1d(&args)
    };
    let output = merge(&other, &[]);
    let text = stderr(&output);
    assert_eq!(output.status.code(), Some(2), "{text}");
    assert!(
        text.contains("holds another sweep") && text.contains("--overwrite"),
        "{text}"
    );
    assert!(std::fs::read(other.join("sweep.csv")).unwrap() == table);
    // Into one of its own shards' folders, and again into the same folder: the same
    // sweep.
    for out in [path("shard0"), path("merged"), path("merged")] {
        let output = merge(&out, &[]);
        assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    }
    // With --overwrite the other sweep's runs go with its table.
    let output = merge(&other, &["--overwrite"]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    assert_eq!(column(&other, "particles"), ["500", "600"]);
    let runs: Vec<_> = std::fs::read_dir(other.join("runs"))
        .map(|entries| entries.collect())
        .unwrap_or_default();
    assert!(runs.is_empty(), "{runs:?}");
}

#[test]
fn a_run_inside_a_sweeps_folder_is_not_replaced_without_overwrite() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    let output = small_sweep(&["--particles", "400,500", "--out", path_str(&out)]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    // Past the plan, of another scene; inside the plan, of the sweep's scene on the
    // schedule of a run.
    for (scene, folder) in [("toro1", "runs/009"), ("sod", "runs/001")] {
        let run = out.join(folder);
        let output = sph1d(&[
            "run",
            scene,
            "--particles",
            "400",
            "--neighbors",
            "16",
            "--t-end",
            "0.01",
            "--snapshot-every",
            "0.005",
            "--out",
            path_str(&run),
            "--overwrite",
            "--quiet",
        ]);
        assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
        let summary = std::fs::read(run.join("summary.json")).unwrap();
        let output = small_sweep(&["--particles", "400,500", "--out", path_str(&out)]);
        let text = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "{text}");
        assert!(
            text.contains(&format!("{} holds a run of scene `{scene}`", run.display()))
                && text.contains("--overwrite"),
            "{text}"
        );
        assert!(std::fs::read(run.join("summary.json")).unwrap() == summary);
    }
    let output = small_sweep(&[
        "--particles",
        "400,500",
        "--out",
        path_str(&out),
        "--overwrite",
    ]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    assert!(!out.join("runs/009").exists());
}

/// SIGTERM while both runs of a sweep run: each stops at its next step with its state
/// written, the sweep exits 143, and the printed command continues both runs from
/// their states to the results of an uninterrupted sweep. Meanwhile a run into one of
/// the sweep's run folders is refused by the sweep's lock.
#[test]
fn a_signal_stops_the_running_runs_and_the_same_command_continues_them() {
    let dir = tempfile::tempdir().unwrap();
    let scene = slow_scene(dir.path());
    let out = dir.path().join("sweep");
    let args = [
        "sweep",
        &scene,
        "--particles",
        "10000,10001",
        "--threads",
        "2",
        "--jobs",
        "2",
        "--out",
        path_str(&out),
    ];
    let child = binary()
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let started = |run: &str| out.join(run).join("snapshot_0000.npy").exists();
    wait_for("runs", || started("runs/000") && started("runs/001"));
    let inside = out.join("runs/001");
    let output = sph1d(&["run", "sod", "--out", path_str(&inside), "--overwrite"]);
    let text = stderr(&output);
    assert_eq!(output.status.code(), Some(2), "{text}");
    assert!(
        text.contains(&format!("is inside {}", out.display()))
            && text.contains(&format!("process {}", child.id())),
        "{text}"
    );
    let status = Command::new("sh")
        .args(["-c", &format!("kill -TERM {}", child.id())])
        .status()
        .unwrap();
    assert!(status.success());
    let output = child.wait_with_output().unwrap();
    let text = stderr(&output);
    assert_eq!(output.status.code(), Some(143), "{text}");
    assert!(
        text.contains("sweep interrupted by SIGTERM") && text.contains("2 runs stopped at a step"),
        "{text}"
    );
    for run in ["runs/000", "runs/001"] {
        let names = crate::common::names(&out.join(run));
        assert!(
            names.iter().any(|n| n.starts_with("interrupted_step_"))
                && !names.iter().any(|n| n == "summary.json"),
            "{run}: {names:?}"
        );
    }
    assert!(column(&out, "error")
        .iter()
        .all(|e| e.starts_with("interrupted at step")));
    let command = text
        .lines()
        .find_map(|line| line.split("): ").nth(1))
        .unwrap_or_else(|| panic!("no command in {text}"));
    let output = Command::new("sh")
        .args([
            "-c",
            &command.replacen("sph1d", env!("CARGO_BIN_EXE_sph1d"), 1),
        ])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let reference = dir.path().join("reference");
    let mut args = args.to_vec();
    *args.last_mut().unwrap() = path_str(&reference);
    let output = sph1d(&args);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    for name in ["steps", "l1_rho", "l1_v", "l1_p", "l1_u", "error"] {
        assert_eq!(column(&out, name), column(&reference, name), "{name}");
    }
}
