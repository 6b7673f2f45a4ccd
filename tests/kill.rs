//! Atomic snapshots under SIGKILL: a real run is killed many times at seeded random
//! moments and resumed each time from its latest snapshot. Every `snapshot_*.npy` left
//! behind must read back and equal the uninterrupted run's file, and the run finished
//! after the last kill must leave exactly the snapshots and conservation log of the
//! uninterrupted run.

use crate::common::binary;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use sph1d::run::conservation;
use sph1d::run::snapshot_name;
use sph1d::snapshot;

const KILLS: usize = 30;

/// A scene that spends most of its time writing snapshots (one every few steps), so
/// that many kills land inside a write.
fn write_scene(dir: &Path) -> PathBuf {
    let mut scene = sph1d::scene::Scene::seed();
    scene.name = "kill".to_string();
    scene.particles = 5000;
    scene.sph.neighbors = 8;
    scene.t_end = 0.01;
    scene.snapshot_every = 0.0001;
    scene.validate().unwrap();
    let path = dir.join("kill.toml");
    std::fs::write(&path, scene.to_toml()).unwrap();
    path
}

fn command(args: &[&str]) -> Command {
    let mut command = binary();
    command
        .args(args)
        .args(["--quiet", "--threads", "2"])
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    command
}

/// Snapshot indices present in `dir`; every other file must be one the run writes.
fn snapshot_indices(dir: &Path) -> Vec<usize> {
    let mut indices = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        if let Some(index) = name
            .strip_prefix("snapshot_")
            .and_then(|rest| rest.strip_suffix(".npy"))
        {
            indices.push(index.parse::<usize>().unwrap());
        } else {
            assert!(
                // The temporary of a snapshot write a kill cut short (`.NAME.XXXXXX.tmp`).
                (name.starts_with(".snapshot_")
                    && name.contains(".npy.")
                    && name.ends_with(".tmp"))
                    || name == sph1d::run::folder::LOCK_FILE_NAME
                    || name == conservation::FILE_NAME
                    || name == "summary.json",
                "unexpected file {name}"
            );
        }
    }
    indices.sort_unstable();
    indices
}

/// Deletes leftover temporary files; returns how many there were.
fn remove_temporaries(dir: &Path) -> usize {
    let mut count = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.to_string_lossy().ends_with(".tmp") {
            std::fs::remove_file(path).unwrap();
            count += 1;
        }
    }
    count
}

#[test]
fn killed_runs_leave_only_complete_snapshots() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write_scene(dir.path());
    let scene = scene.to_str().unwrap();
    let reference = dir.path().join("reference");
    let killed = dir.path().join("killed");
    std::fs::create_dir(&killed).unwrap();

    let clock = Instant::now();
    let status = command(&["run", scene, "--out", reference.to_str().unwrap()])
        .status()
        .unwrap();
    assert!(status.success());
    let reference_seconds = clock.elapsed().as_secs_f64();
    let last = *snapshot_indices(&reference).last().unwrap();
    assert_eq!(last, 100);

    // Kill moments uniform in [0, T / KILLS): together about half an uninterrupted run
    // time T, so the run is still going at the last kill. Seeded (xorshift64).
    let mut state: u64 = 0x5eed_0003;
    let mut random = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut kills, mut interrupted_writes, mut restarts) = (0, 0, 0);
    let mut checked_from = 0;
    for _ in 0..KILLS {
        let latest = snapshot_indices(&killed).last().copied();
        let mut child = match latest {
            None => command(&["run", scene, "--out", killed.to_str().unwrap()]),
            Some(index) => {
                restarts += 1;
                let from = killed.join(snapshot_name(index));
                command(&["run", "--restart", from.to_str().unwrap()])
            }
        }
        .spawn()
        .unwrap();
        std::thread::sleep(Duration::from_secs_f64(
            random() * reference_seconds / KILLS as f64,
        ));
        if child.try_wait().unwrap().is_none() {
            child.kill().unwrap(); // SIGKILL on Unix
            kills += 1;
        }
        child.wait().unwrap();
        // Every snapshot this round may have touched must be complete: it reads, and
        // (the run being deterministic) it is the uninterrupted run's file, byte for
        // byte. The second check also catches a torn write of the right length, which
        // the reader cannot tell from a complete one.
        let indices = snapshot_indices(&killed);
        for &index in indices.iter().filter(|&&i| i >= checked_from) {
            let path = killed.join(snapshot_name(index));
            if let Err(e) = snapshot::read(&path) {
                panic!("after kill {kills}: {e}");
            }
            let reference = std::fs::read(reference.join(snapshot_name(index))).unwrap();
            assert!(
                std::fs::read(&path).unwrap() == reference,
                "after kill {kills}: {} is not the complete snapshot",
                path.display()
            );
        }
        checked_from = indices.last().copied().unwrap_or(0);
        interrupted_writes += remove_temporaries(&killed);
    }
    // Finish the run and compare with the uninterrupted one, byte for byte.
    let latest = *snapshot_indices(&killed).last().unwrap();
    if latest < last {
        let from = killed.join(snapshot_name(latest));
        let status = command(&["run", "--restart", from.to_str().unwrap()])
            .status()
            .unwrap();
        assert!(status.success());
    }
    assert_eq!(snapshot_indices(&killed), snapshot_indices(&reference));
    for index in 0..=last {
        let name = snapshot_name(index);
        let ours = std::fs::read(killed.join(&name)).unwrap();
        assert!(
            ours == std::fs::read(reference.join(&name)).unwrap(),
            "{name} differs"
        );
    }
    assert!(
        std::fs::read(killed.join(conservation::FILE_NAME)).unwrap()
            == std::fs::read(reference.join(conservation::FILE_NAME)).unwrap(),
        "conservation.csv differs"
    );
    eprintln!(
        "{kills} kills ({interrupted_writes} inside a snapshot write), {restarts} restarts, \
         uninterrupted run {reference_seconds:.2} s, test {:.2} s",
        clock.elapsed().as_secs_f64()
    );
    assert!(
        kills >= KILLS / 2,
        "only {kills} of {KILLS} runs were still going when killed"
    );
    // Without kills inside writes the test would prove nothing about atomicity.
    assert!(
        interrupted_writes > 0,
        "no kill landed inside a snapshot write"
    );
}
