//! The run folder: one run at a time in a folder (a killed run's lock does not block),
//! a run given again replaces only the files a run writes, another scene's folder needs
//! `--overwrite`, and a restart in its own folder keeps what came before it.

use crate::common::{names, sph1d, stderr};

use std::path::Path;

/// `sph1d run sod` (600 particles, snapshots every 0.001) into `out` with `extra`.
fn run_into(out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "run",
        "sod",
        "--particles",
        "600",
        "--neighbors",
        "8",
        "--snapshot-every",
        "0.001",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    args.extend_from_slice(extra);
    sph1d(&args)
}

#[test]
fn a_second_run_into_a_folder_in_use_is_refused_and_a_killed_ones_lock_does_not_block() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("busy");
    // A run long enough to be still going when the second one starts.
    let mut first = crate::common::binary()
        .args([
            "run",
            "sod",
            "--particles",
            "20000",
            "--threads",
            "1",
            "--quiet",
        ])
        .args(["--out", out.to_str().unwrap()])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let pid = first.id().to_string();
    let lock = out.join(sph1d::run::folder::LOCK_FILE_NAME);
    let clock = std::time::Instant::now();
    while std::fs::read_to_string(&lock)
        .map(|t| t.trim().to_string())
        .ok()
        != Some(pid.clone())
    {
        assert!(clock.elapsed().as_secs() < 60, "the first run never locked");
        assert!(
            first.try_wait().unwrap().is_none(),
            "the first run ended early"
        );
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    let second = run_into(&out, &["--t-end", "0.002"]);
    let err = stderr(&second);
    let still_running = first.try_wait().unwrap().is_none();
    first.kill().unwrap(); // SIGKILL: the lock file stays behind with its PID
    first.wait().unwrap();
    assert!(
        still_running,
        "the first run ended before the second was refused"
    );
    assert_eq!(second.status.code(), Some(2), "{err}");
    assert!(
        err.contains("busy") && err.contains("in use") && err.contains(&format!("process {pid}")),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&lock).unwrap().trim(), pid);
    let third = run_into(&out, &["--t-end", "0.002"]);
    assert!(third.status.success(), "{}", stderr(&third));
    assert_ne!(std::fs::read_to_string(&lock).unwrap().trim(), pid);
}

/// The names in `folder` that are not hidden.
fn visible(folder: &Path) -> Vec<String> {
    names(folder)
        .into_iter()
        .filter(|name| !name.starts_with('.'))
        .collect()
}

#[test]
fn a_rerun_replaces_the_earlier_runs_files_and_keeps_the_users() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let first = run_into(&out, &["--t-end", "0.004"]);
    assert!(first.status.success(), "{}", stderr(&first));
    let out_s = out.to_str().unwrap();
    assert!(sph1d(&["plot", out_s, "--all"]).status.success());
    let fourth = out.join("snapshot_0004.npy");
    assert!(sph1d(&["compare", fourth.to_str().unwrap()])
        .status
        .success());
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    std::fs::write(out.join("snapshot_0004.npy.tmp"), "left by a killed run").unwrap();
    std::fs::create_dir(out.join("figures")).unwrap();
    // The same command with an earlier end time: fewer snapshots.
    let again = run_into(&out, &["--t-end", "0.002"]);
    assert!(again.status.success(), "{}", stderr(&again));
    let mut expected = vec!["conservation.csv", "figures", "notes.txt"];
    expected.extend([
        "snapshot_0000.npy",
        "snapshot_0001.npy",
        "snapshot_0002.npy",
    ]);
    expected.push("summary.json");
    assert_eq!(visible(&out), expected);
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("\"snapshots\": 3"), "{summary}");
    // plot DIR draws this run's last snapshot.
    let plotted = sph1d(&["plot", out_s]);
    assert!(stderr(&plotted).contains("snapshot_0002.png"));
}

#[test]
fn another_scenes_folder_is_refused_unless_overwrite() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    assert!(run_into(&out, &["--t-end", "0.002"]).status.success());
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let before = visible(&out);
    let out_s = out.to_str().unwrap();
    let toro = [
        "run",
        "toro1",
        "--particles",
        "600",
        "--neighbors",
        "8",
        "--t-end",
        "0.002",
    ];
    let mut args = toro.to_vec();
    args.extend(["--snapshot-every", "0.001", "--out", out_s, "--quiet"]);
    let refused = sph1d(&args);
    let err = stderr(&refused);
    assert_eq!(refused.status.code(), Some(2), "{err}");
    assert!(
        err.contains("run")
            && err.contains("`sod`")
            && err.contains("`toro1`")
            && err.contains("--overwrite"),
        "{err}"
    );
    assert_eq!(visible(&out), before);
    // A failed run leaves no summary: then only the snapshots tell the scene.
    std::fs::remove_file(out.join("summary.json")).unwrap();
    assert_eq!(sph1d(&args).status.code(), Some(2));
    args.push("--overwrite");
    let replaced = sph1d(&args);
    assert!(replaced.status.success(), "{}", stderr(&replaced));
    assert_eq!(visible(&out), before);
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("\"scene\": \"toro1\""), "{summary}");
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
}

#[test]
fn a_failed_run_leaves_no_earlier_summary_and_a_rerun_clears_its_last_good_state() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    assert!(run_into(&out, &["--t-end", "0.002"]).status.success());
    assert!(out.join("summary.json").exists());
    let failed = run_into(&out, &["--t-end", "0.002", "--max-steps", "1"]);
    assert_eq!(failed.status.code(), Some(1), "{}", stderr(&failed));
    assert!(!out.join("summary.json").exists());
    let last_good: Vec<String> = visible(&out)
        .into_iter()
        .filter(|name| name.starts_with("last_good_step_"))
        .collect();
    assert_eq!(last_good.len(), 1, "{:?}", visible(&out));
    let again = run_into(&out, &["--t-end", "0.002"]);
    assert!(again.status.success(), "{}", stderr(&again));
    assert!(!out.join(&last_good[0]).exists());
    assert!(out.join("summary.json").exists());
}

#[test]
fn a_restart_in_its_folder_keeps_the_earlier_snapshots_and_its_source() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    assert!(run_into(&out, &["--t-end", "0.004"]).status.success());
    let out_s = out.to_str().unwrap();
    assert!(sph1d(&["plot", out_s, "--all"]).status.success());
    let kept = std::fs::read(out.join("snapshot_0001.npy")).unwrap();
    let from = out.join("snapshot_0002.npy");
    // A shorter end time: snapshots 3 and 4 of the earlier run (and their figures) go.
    let output = sph1d(&[
        "run",
        "--restart",
        from.to_str().unwrap(),
        "--t-end",
        "0.003",
        "--quiet",
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let mut expected = vec!["conservation.csv", "summary.json"];
    expected.extend([
        "snapshot_0000.npy",
        "snapshot_0001.npy",
        "snapshot_0002.npy",
    ]);
    expected.extend([
        "snapshot_0000.png",
        "snapshot_0001.png",
        "snapshot_0002.png",
    ]);
    expected.push("snapshot_0003.npy");
    expected.sort_unstable();
    assert_eq!(visible(&out), expected);
    assert!(std::fs::read(out.join("snapshot_0001.npy")).unwrap() == kept);
    // A restart from a file of the folder that a new run would remove (a last good
    // state) keeps that file.
    let source = out.join("last_good_step_000020.npy");
    std::fs::copy(&from, &source).unwrap();
    let output = sph1d(&["run", "--restart", source.to_str().unwrap(), "--quiet"]);
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(source.exists());
    assert!(out.join("snapshot_0004.npy").exists());
}
