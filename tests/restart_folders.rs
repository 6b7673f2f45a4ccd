//! Restarts through the binary: refused restarts name what is wrong, a restart in its
//! own folder keeps its origin and numbers its snapshots up in time, and one into the
//! folder of another run of the scene is refused without `--overwrite`.

use crate::common::{code_and_stderr, sod_run};

/// The bytes of `dir/name`.
fn file_bytes(dir: &Path, name: &str) -> Vec<u8> {
    std::fs::read(dir.join(name)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(name).display()))
}

use std::path::Path;

use sph1d::run::{self, conservation, snapshot_name};

#[test]
fn the_binary_restarts_and_refuses_bad_restarts() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let out_s = out.to_str().unwrap();
    let (code, err) = code_and_stderr(&[
        "run",
        "sod",
        "--particles",
        "600",
        "--neighbors",
        "8",
        "--t-end",
        "0.004",
        "--snapshot-every",
        "0.001",
        "--out",
        out_s,
        "--quiet",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let last = file_bytes(&out, &snapshot_name(4));
    let from = out.join(snapshot_name(2));
    let from_s = from.to_str().unwrap();
    // No --out: the run goes on in the snapshot's own folder.
    std::fs::remove_file(out.join(snapshot_name(4))).unwrap();
    let (code, err) = code_and_stderr(&["run", "--restart", from_s, "--quiet"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        file_bytes(&out, &snapshot_name(4)) == last,
        "restart in place differs"
    );

    // Conflicting options are refused by the parser (exit 2), naming both.
    let (code, err) = code_and_stderr(&["run", "--restart", from_s, "--particles", "700"]);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("--restart") && err.contains("--particles"),
        "{err}"
    );
    // An end time not after the snapshot's time.
    let (code, err) = code_and_stderr(&["run", "--restart", from_s, "--t-end", "0.002", "--quiet"]);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("not after") && err.contains("snapshot_0002.npy"),
        "{err}"
    );
    // A damaged snapshot.
    let damaged = dir.path().join("damaged.npy");
    let good = file_bytes(&out, &snapshot_name(2));
    std::fs::write(&damaged, &good[..good.len() / 2]).unwrap();
    let (code, err) = code_and_stderr(&["run", "--restart", damaged.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("damaged.npy") && err.contains("truncated"),
        "{err}"
    );
    // A valid snapshot file whose state was tampered with (an id repeated).
    let mut snapshot = sph1d::snapshot::read(&from).unwrap();
    snapshot.particles.id[1] = snapshot.particles.id[0];
    let tampered = dir.path().join("tampered.npy");
    sph1d::snapshot::write(&tampered, &snapshot.meta, &snapshot.particles).unwrap();
    let (code, err) = code_and_stderr(&["run", "--restart", tampered.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("tampered.npy") && err.contains("permutation"),
        "{err}"
    );
}

/// The time stored in each `snapshot_NNNN.npy` of `dir`, by number.
fn snapshot_times(dir: &Path) -> Vec<(usize, f64)> {
    let mut times: Vec<(usize, f64)> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|entry| {
            let name = entry.unwrap().file_name().into_string().unwrap();
            let number = name.strip_prefix("snapshot_")?.strip_suffix(".npy")?;
            let number: usize = number.parse().ok()?;
            let (time, _) = sph1d::snapshot::read_time_and_scene(&dir.join(&name)).unwrap();
            Some((number, time))
        })
        .collect();
    times.sort_by_key(|&(number, _)| number);
    times
}

/// A restart in its own folder with another snapshot interval keeps the snapshot it
/// starts from and every earlier one byte for byte, removes the later ones of the old
/// run, and numbers its own so that the times rise with the number.
#[test]
fn a_restart_in_place_keeps_its_origin_and_times_rise_with_the_number() {
    let dir = tempfile::tempdir().unwrap();
    for (every, expected) in [
        ("0.02", vec![0.0, 0.01, 0.02, 0.04, 0.05]),
        (
            "0.005",
            vec![0.0, 0.01, 0.02, 0.025, 0.03, 0.035, 0.04, 0.045, 0.05],
        ),
    ] {
        let out = dir.path().join(every);
        sod_run(&out, "400");
        let before: Vec<Vec<u8>> = (0..=2)
            .map(|i| file_bytes(&out, &snapshot_name(i)))
            .collect();
        // A figure of every snapshot and an L1 file of the last, which the restart
        // replaces or removes.
        let (code, err) = code_and_stderr(&["plot", out.to_str().unwrap(), "--all"]);
        assert_eq!(code, Some(0), "{err}");
        let last = out.join(snapshot_name(5));
        let (code, err) = code_and_stderr(&["compare", last.to_str().unwrap()]);
        assert_eq!(code, Some(0), "{err}");
        assert!(
            out.join("snapshot_0005.png").exists() && out.join("snapshot_0005.l1.json").exists()
        );
        let source = out.join(snapshot_name(2));
        let (code, err) = code_and_stderr(&[
            "run",
            "--restart",
            source.to_str().unwrap(),
            "--snapshot-every",
            every,
            "--quiet",
        ]);
        assert_eq!(code, Some(0), "{every}: {err}");
        for (i, old) in before.iter().enumerate() {
            assert!(
                file_bytes(&out, &snapshot_name(i)) == *old,
                "{every}: snapshot {i} was replaced by the restart"
            );
        }
        let times = snapshot_times(&out);
        assert!(
            times.windows(2).all(|w| w[0].1 < w[1].1),
            "{every}: times do not rise with the number: {times:?}"
        );
        let found: Vec<f64> = times.iter().map(|&(_, t)| t).collect();
        assert_eq!(found.len(), expected.len(), "{every}: {times:?}");
        for (t, e) in found.iter().zip(&expected) {
            assert!((t - e).abs() < 1e-12, "{every}: {times:?}");
        }
        let summary: serde_json::Value =
            serde_json::from_slice(&file_bytes(&out, "summary.json")).unwrap();
        let from = Path::new(summary["restarted_from"].as_str().unwrap());
        let (time, _) = sph1d::snapshot::read_time_and_scene(from).unwrap();
        assert_eq!(time, 0.02, "{every}: restarted_from names another state");
        // No figure or L1 file of a removed or replaced snapshot is left either: only
        // the kept snapshots' figures remain.
        for entry in std::fs::read_dir(&out).unwrap() {
            let name = entry.unwrap().file_name().into_string().unwrap();
            if name.ends_with(".png") || name.ends_with(".l1.json") {
                let number: usize = name["snapshot_".len()..][..4].parse().unwrap();
                assert!(number <= 2, "{every}: {name} of the old run is left");
            }
        }
        for (number, _) in &times {
            assert!(out.join(snapshot_name(*number)).exists());
        }
    }
}

/// A restart into a folder holding another run of the same scene (another N) is
/// refused, leaving that run as it was; with --overwrite it replaces that run whole.
#[test]
fn a_restart_into_another_run_of_the_scene_is_refused_without_overwrite() {
    let dir = tempfile::tempdir().unwrap();
    let (other, mine) = (dir.path().join("n800"), dir.path().join("n400"));
    sod_run(&other, "800");
    sod_run(&mine, "400");
    let listing = |dir: &Path| -> Vec<(String, Vec<u8>)> {
        let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            // The lock file records the PID of the last process that locked the folder.
            .filter(|name| name != run::folder::LOCK_FILE_NAME)
            .map(|name| {
                let content = std::fs::read(dir.join(&name)).unwrap();
                (name, content)
            })
            .collect();
        files.sort();
        files
    };
    let before = listing(&other);
    let source = mine.join(snapshot_name(2));
    let restart = |extra: &[&str]| {
        let mut args = vec![
            "run",
            "--restart",
            source.to_str().unwrap(),
            "--out",
            other.to_str().unwrap(),
            "--quiet",
        ];
        args.extend(extra);
        code_and_stderr(&args)
    };
    let (code, err) = restart(&[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("holds another run of scene `sod`")
            && err.contains("particles = 800, not 400")
            && err.contains("--overwrite"),
        "{err}"
    );
    assert!(
        listing(&other) == before,
        "the refused restart changed the folder"
    );
    let (code, err) = restart(&["--overwrite"]);
    assert_eq!(code, Some(0), "{err}");
    for (number, _) in snapshot_times(&other) {
        let scene = sph1d::snapshot::read_scene(&other.join(snapshot_name(number))).unwrap();
        assert!(
            scene.contains("particles = 400"),
            "snapshot {number}: {scene}"
        );
    }
    let log = String::from_utf8(file_bytes(&other, conservation::FILE_NAME)).unwrap();
    let start: serde_json::Value =
        serde_json::from_slice(&file_bytes(&other, "summary.json")).unwrap();
    let first_step = log.lines().nth(1).unwrap().split(',').next().unwrap();
    assert_eq!(first_step, start["start_step"].to_string(), "{log}");
}
