//! Outputs that cannot be written: a folder that cannot be made, a read-only file
//! system, a lock file that cannot be opened. Each is a failed output (exit 1), named
//! once with the system's cause; a stop by SIGTERM during a run's set-up is honoured.

use std::path::Path;
use std::process::Command;

use crate::common::{sph1d, stderr};

/// The options of a small run: N = 400, k = 16, to t = 0.01.
const SMALL: [&str; 6] = ["--particles", "400", "--neighbors", "16", "--t-end", "0.01"];

/// `command sod` (run or sweep) of a small run into `out`, quietly.
fn small(command: &str, out: &Path) -> std::process::Output {
    let mut args = vec![command, "sod", "--quiet", "--out", out.to_str().unwrap()];
    args.extend(SMALL);
    sph1d(&args)
}

/// The commands that write, each given `out` as its output (a folder, or a file for
/// `plot`, `exact` and `compare`), with `snapshot` an existing snapshot.
fn writing_commands(out: &Path, snapshot: &Path) -> Vec<(&'static str, Vec<String>)> {
    let out = out.to_str().unwrap();
    let snapshot = snapshot.to_str().unwrap().to_string();
    let words = |words: &[&str]| words.iter().map(|w| w.to_string()).collect::<Vec<_>>();
    vec![
        (
            "run",
            words(&[&["run", "sod", "-q", "--out", out][..], &SMALL].concat()),
        ),
        (
            "sweep",
            words(&[&["sweep", "sod", "-q", "--out", out][..], &SMALL].concat()),
        ),
        (
            "scaling",
            words(&[
                "scaling",
                "sod",
                "--particles",
                "1000",
                "--steps",
                "1",
                "--threads",
                "1",
                "-q",
                "--out",
                out,
            ]),
        ),
        ("plot", {
            let mut w = words(&["plot"]);
            w.extend([snapshot.clone(), "-o".into(), format!("{out}.png")]);
            w
        }),
        (
            "exact",
            words(&[
                "exact",
                "sod",
                "--time",
                "0.1",
                "--csv",
                "-o",
                &format!("{out}.csv"),
            ]),
        ),
        ("compare", {
            let mut w = words(&["compare"]);
            w.extend([snapshot, "-o".into(), format!("{out}.json")]);
            w
        }),
    ]
}

/// A small finished run, for the commands that read a snapshot.
fn snapshot_of_a_small_run(dir: &Path) -> std::path::PathBuf {
    let run = dir.join("run");
    let output = small("run", &run);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    run.join("snapshot_0001.npy")
}

/// An output under a regular file (so its folder cannot be made) is exit 1 for every
/// command that writes, with the system's cause said once and the path not repeated.
#[test]
fn an_output_whose_folder_cannot_be_made_is_exit_1_said_once() {
    let dir = tempfile::tempdir().unwrap();
    let snapshot = snapshot_of_a_small_run(dir.path());
    let file = dir.path().join("file");
    std::fs::write(&file, "not a folder").unwrap();
    let out = file.join("x");
    for (command, args) in writing_commands(&out, &snapshot) {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let output = sph1d(&args);
        let err = stderr(&output);
        assert_eq!(output.status.code(), Some(1), "{command}: {err}");
        assert_eq!(err.matches("error:").count(), 1, "{command}: {err}");
        assert!(err.contains("file"), "{command}: {err}");
        let cause = ["Not a directory", "File exists"];
        assert!(cause.iter().any(|c| err.contains(c)), "{command}: {err}");
        assert!(
            err.matches("file/x").count() <= 1 && !err.contains("at path"),
            "{command}: the path is named more than once: {err}"
        );
    }
    assert_eq!(std::fs::read(&file).unwrap(), b"not a folder");
}

/// Every command that writes is exit 1 on a read-only file system, naming the cause
/// once and no temporary file. The file system is a read-only tmpfs in a user
/// namespace; where that is not allowed the test says so and passes.
#[test]
fn a_read_only_file_system_is_exit_1_for_every_command() {
    let allowed = Command::new("unshare")
        .args([
            "-rm",
            "sh",
            "-c",
            "mount -t tmpfs -o ro,size=64k tmpfs /mnt",
        ])
        .output()
        .is_ok_and(|output| output.status.success());
    if !allowed {
        eprintln!("skipped: `unshare -rm` cannot mount a tmpfs here");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let snapshot = snapshot_of_a_small_run(dir.path());
    let mount = dir.path().join("ro");
    std::fs::create_dir_all(&mount).unwrap();
    let out = mount.join("x");
    let mut script = String::from("mount -t tmpfs -o ro,size=64k tmpfs \"$1\" || exit 99\n");
    let commands = writing_commands(&out, &snapshot);
    for (command, args) in &commands {
        let quoted: Vec<String> = args.iter().map(|a| format!("'{a}'")).collect();
        script.push_str(&format!(
            "\"$2\" {} 2>&1; echo \"{command}=$?\"\n",
            quoted.join(" ")
        ));
    }
    let output = Command::new("unshare")
        .args(["-rm", "sh", "-c", &script, "sh"])
        .arg(&mount)
        .arg(env!("CARGO_BIN_EXE_sph1d"))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&output.stdout).into_owned();
    assert_eq!(output.status.code(), Some(0), "{text}{}", stderr(&output));
    for (command, _) in &commands {
        assert!(text.contains(&format!("{command}=1")), "{command}: {text}");
    }
    assert_eq!(
        text.matches("Read-only file system").count(),
        commands.len(),
        "{text}"
    );
    assert!(
        !text.contains("at path"),
        "a temporary name is shown: {text}"
    );
}

/// A lock file that cannot be opened (a folder of that name) stops a run and a sweep
/// with exit 1, naming the lock file and the system's cause.
#[test]
fn a_lock_file_that_cannot_be_opened_gives_its_cause() {
    let dir = tempfile::tempdir().unwrap();
    for command in ["run", "sweep"] {
        let out = dir.path().join(command);
        std::fs::create_dir_all(out.join(".sph1d.lock")).unwrap();
        let output = small(command, &out);
        let err = stderr(&output);
        assert_eq!(output.status.code(), Some(1), "{command}: {err}");
        assert!(
            err.contains(".sph1d.lock")
                && err.contains("lock file")
                && err.contains("Is a directory"),
            "{command}: {err}"
        );
    }
}

/// The first SIGTERM during a large run's set-up (placement and the first force pass)
/// is honoured: the run stops before or at its first steps with exit 143 and writes
/// the state it stopped at.
#[test]
fn a_sigterm_during_set_up_stops_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("big");
    let mut child = crate::common::binary()
        .args([
            "run",
            "sod",
            "--particles",
            "1000000",
            "--t-end",
            "1",
            "--quiet",
        ])
        .arg("--out")
        .arg(&out)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(200));
    let killed = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let started = std::time::Instant::now();
    let output = loop {
        if child.try_wait().unwrap().is_some() {
            break child.wait_with_output().unwrap();
        }
        if started.elapsed() > std::time::Duration::from_secs(120) {
            child.kill().unwrap();
            panic!("the run did not stop within 120 s of SIGTERM");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    let err = stderr(&output);
    assert_eq!(output.status.code(), Some(143), "{err}");
    assert!(err.contains("interrupted by SIGTERM at step "), "{err}");
    let interrupted = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .any(|e| {
            e.file_name()
                .to_string_lossy()
                .starts_with("interrupted_step_")
        });
    assert!(interrupted, "no interrupted state written: {err}");
}
