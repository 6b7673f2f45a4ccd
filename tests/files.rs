//! Nothing lost, nothing clobbered: what the binary does with the files it
//! writes when the disk is full, when an output name is a device, a symbolic link or a
//! folder, and with a snapshot whose data no longer match their checksums.

use crate::common::{names, sph1d, stderr};

use std::path::Path;
use std::process::Command;

/// Whether this machine lets an unprivileged user mount a tmpfs in a user namespace.
fn can_mount_tmpfs() -> bool {
    Command::new("unshare")
        .args(["-rm", "sh", "-c", "mount -t tmpfs -o size=64k tmpfs /mnt"])
        .output()
        .is_ok_and(|output| output.status.success())
}

/// A run on a file system that fills up after four snapshots: exit 1 naming the
/// snapshot and its size, no temporary file, the earlier snapshots complete (the space
/// is reserved before the memory-mapped write, which would otherwise die of SIGBUS). The
/// file system is a 1500 KiB tmpfs in a user namespace; where that is not allowed the test says so and
/// passes.
#[test]
fn a_full_disk_is_an_io_error_that_keeps_the_earlier_snapshots() {
    if !can_mount_tmpfs() {
        eprintln!("skipped: `unshare -rm` cannot mount a tmpfs here");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (mount, copy) = (dir.path().join("mount"), dir.path().join("copy"));
    std::fs::create_dir_all(&mount).unwrap();
    std::fs::create_dir_all(&copy).unwrap();
    // Inside the namespace: mount, run, then copy what the run left out of the mount.
    let script = r#"mount -t tmpfs -o size=1500k tmpfs "$1" || exit 99
"$2" run sod --out "$1/o" --quiet
code=$?
cp -a "$1/o/." "$3/"
exit $code"#;
    let output = Command::new("unshare")
        .args(["-rm", "sh", "-c", script, "sh"])
        .arg(&mount)
        .arg(env!("CARGO_BIN_EXE_sph1d"))
        .arg(&copy)
        .output()
        .unwrap();
    let err = stderr(&output);
    assert_eq!(output.status.code(), Some(1), "{err}");
    let bytes = std::fs::metadata(copy.join("snapshot_0000.npy"))
        .unwrap()
        .len();
    assert!(
        err.contains("snapshot_0004.npy")
            && err.contains(&format!("reserve {bytes} bytes"))
            && err.contains("No space left on device"),
        "{err}"
    );
    let left: Vec<String> = names(&copy)
        .into_iter()
        .filter(|name| !name.starts_with('.'))
        .collect();
    assert_eq!(
        left,
        [
            "conservation.csv",
            "snapshot_0000.npy",
            "snapshot_0001.npy",
            "snapshot_0002.npy",
            "snapshot_0003.npy"
        ]
    );
    for index in 0..4 {
        let path = copy.join(sph1d::run::snapshot_name(index));
        sph1d::snapshot::read(&path).unwrap();
    }
    assert!(!names(&copy).iter().any(|name| name.ends_with(".tmp")));
}

/// A conservation log that fills the disk is cut back to its last whole row: exit 1
/// naming the log, and every line on disk a complete row of seven fields. The file
/// system is a 64 KiB tmpfs with room for the lock file, the first snapshot and a few
/// KiB of the log.
#[test]
fn a_full_disk_leaves_the_conservation_log_at_a_whole_row() {
    if !can_mount_tmpfs() {
        eprintln!("skipped: `unshare -rm` cannot mount a tmpfs here");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (mount, copy) = (dir.path().join("mount"), dir.path().join("copy"));
    std::fs::create_dir_all(&mount).unwrap();
    std::fs::create_dir_all(&copy).unwrap();
    let script = r#"mount -t tmpfs -o size=64k tmpfs "$1" || exit 99
dd if=/dev/zero of="$1/fill" bs=4096 count=10 2>/dev/null
"$2" run sod --particles 100 --neighbors 16 --t-end 2 --snapshot-every 2 --out "$1/o" --quiet
code=$?
cp -a "$1/o/." "$3/"
exit $code"#;
    let output = Command::new("unshare")
        .args(["-rm", "sh", "-c", script, "sh"])
        .arg(&mount)
        .arg(env!("CARGO_BIN_EXE_sph1d"))
        .arg(&copy)
        .output()
        .unwrap();
    let err = stderr(&output);
    assert_eq!(output.status.code(), Some(1), "{err}");
    assert!(
        err.contains("conservation.csv") && err.contains("No space left on device"),
        "{err}"
    );
    let log = std::fs::read_to_string(copy.join("conservation.csv")).unwrap();
    assert!(
        log.ends_with('\n'),
        "a partial last line: {:?}",
        log.lines().last()
    );
    let mut lines = log.lines();
    assert_eq!(lines.next(), Some(sph1d::run::conservation::HEADER));
    let rows: Vec<&str> = lines.collect();
    assert!(rows.len() > 10, "{} rows", rows.len());
    for row in rows {
        assert_eq!(row.split(',').count(), 7, "{row}");
    }
}

/// A working directory deeper than the system's path limit (4096 bytes) fails at the
/// first file the run writes, the snapshot at t = 0, before any step: exit 1 with the
/// operating system's cause, not after the whole run.
#[test]
fn a_working_directory_beyond_the_path_limit_fails_before_the_first_step() {
    let dir = tempfile::tempdir().unwrap();
    // 22 folders of 200 bytes, entered one by one (no path names them all at once).
    let script = r#"cd "$1" || exit 99
name=$(printf 'd%.0s' $(seq 200))
for i in $(seq 22); do mkdir "$name" && cd -P "$name" || exit 99; done
"$2" run sod --particles 100 --neighbors 16 --t-end 0.01 --quiet --out o"#;
    let output = Command::new("sh")
        .args(["-c", script, "sh"])
        .arg(dir.path())
        .arg(env!("CARGO_BIN_EXE_sph1d"))
        .output()
        .unwrap();
    let err = stderr(&output);
    assert_eq!(output.status.code(), Some(1), "{err}");
    assert!(
        err.contains("snapshot_0000.npy") && err.contains("File name too long"),
        "{err}"
    );
}

/// A sweep that fills the disk: exit 1, and every failure it prints (a run's row, the
/// sweep's own files) gives the operating system's cause, once, after the path, once.
#[test]
fn a_sweep_on_a_full_disk_names_each_cause_once() {
    if !can_mount_tmpfs() {
        eprintln!("skipped: `unshare -rm` cannot mount a tmpfs here");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let mount = dir.path().join("mount");
    std::fs::create_dir_all(&mount).unwrap();
    let script = r#"mount -t tmpfs -o size=256k tmpfs "$1" || exit 99
dd if=/dev/zero of="$1/fill" bs=4096 count=54 2>/dev/null
"$2" sweep sod --particles 200,400 --set sph.neighbors=16 --set t_end=0.01 \
  --set snapshot_every=0.01 --jobs 1 --out "$1/s" >/dev/null"#;
    let output = Command::new("unshare")
        .args(["-rm", "sh", "-c", script, "sh"])
        .arg(&mount)
        .arg(env!("CARGO_BIN_EXE_sph1d"))
        .output()
        .unwrap();
    let err = stderr(&output);
    assert_eq!(output.status.code(), Some(1), "{err}");
    let failures: Vec<&str> = err
        .lines()
        .filter(|line| line.contains("failed:") || line.starts_with("error:"))
        .collect();
    assert!(!failures.is_empty(), "{err}");
    for line in failures {
        assert_eq!(line.matches("No space left on device").count(), 1, "{line}");
        assert!(!line.contains("cannot write `"), "the path twice: {line}");
    }
}

/// A sweep's figure that does not fit on the disk is a failed output: `sweep.png` and
/// `convergence.png` each give exit 1, naming the figure and the operating system's
/// cause, after the table beside it was written (`scaling.png`: the full-disk test of
/// figures and standard output below). The script first makes the sweep with room to
/// spare, to learn the sizes, then fills the disk to leave room for everything written
/// before the figure and half the figure: a margin of tens of pages against files whose
/// size varies from run to run (wall times in the tables), but not room for the figure.
#[test]
fn a_sweep_figure_on_a_full_disk_is_a_failed_output() {
    if !can_mount_tmpfs() {
        eprintln!("skipped: `unshare -rm` cannot mount a tmpfs here");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let mount = dir.path().join("mount");
    std::fs::create_dir_all(&mount).unwrap();
    let script = r#"M=$1; B=$2; LOG=$3
mount -t tmpfs -o size=4m tmpfs "$M" || exit 99
sweep() { "$B" sweep sod --particles 100,200 --set sph.neighbors=16 --set t_end=0.01 --jobs 1 \
  --set snapshot_every=0.01 --out "$1" >/dev/null 2>"$LOG.$2"; }
kb() { du -sk "$@" | awk '{s += $1} END {print s}'; }
# Fills the disk to leave $1 KiB.
leave() {
  rm -f "$M/fill"
  avail=$(df -k --output=avail "$M" | tail -1)
  dd if=/dev/zero of="$M/fill" bs=1024 count=$((avail - $1)) 2>/dev/null
}
sweep "$M/room" room || exit 98
sweep_png=$(kb "$M/room/sweep.png")
convergence_png=$(kb "$M/room/convergence.png")
before_sweep=$(( $(kb "$M/room") - sweep_png - convergence_png - $(kb "$M/room/convergence.csv") ))
before_convergence=$(( $(kb "$M/room") - convergence_png ))
rm -rf "$M/room"
leave $(( before_sweep + sweep_png / 2 )); sweep "$M/a" sweep.png; echo "sweep.png $?"
rm -rf "$M/a"
leave $(( before_convergence + convergence_png / 2 )); sweep "$M/b" convergence.png
echo "convergence.png $?""#;
    let log = dir.path().join("stderr");
    let output = Command::new("unshare")
        .args(["-rm", "sh", "-c", script, "sh"])
        .arg(&mount)
        .arg(env!("CARGO_BIN_EXE_sph1d"))
        .arg(&log)
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", stderr(&output));
    let codes = String::from_utf8_lossy(&output.stdout);
    for (figure, table) in [
        ("sweep.png", "sweep.csv"),
        ("convergence.png", "convergence.csv"),
    ] {
        let err = std::fs::read_to_string(log.with_extension(figure)).unwrap();
        assert!(codes.contains(&format!("{figure} 1")), "{codes}\n{err}");
        let last = err.lines().last().unwrap_or_default();
        assert!(
            last.starts_with("error: wrote")
                && last.contains(table)
                && last.contains(&format!("{figure}`"))
                && last.contains("No space left on device"),
            "{figure}: {err}"
        );
    }
}

#[test]
fn devices_are_refused_and_stay_devices() {
    use std::os::unix::fs::FileTypeExt as _;
    let full = Path::new("/dev/full");
    if !full.exists() {
        eprintln!("skipped: no /dev/full");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let snapshot = dir.path().join("exact.npy");
    let made = sph1d(&[
        "exact",
        "sod",
        "--time",
        "0.1",
        "-o",
        snapshot.to_str().unwrap(),
    ]);
    assert!(made.status.success(), "{}", stderr(&made));
    for args in [
        &["exact", "sod", "--time", "0.1", "-o", "/dev/full"][..],
        &["exact", "sod", "--time", "0.1", "--csv", "-o", "/dev/full"],
        &["plot", snapshot.to_str().unwrap(), "-o", "/dev/full"],
        &["compare", snapshot.to_str().unwrap(), "-o", "/dev/full"],
    ] {
        let output = sph1d(args);
        let err = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("/dev/full") && err.contains("character device"),
            "{args:?}: {err}"
        );
        let metadata = std::fs::symlink_metadata(full).unwrap();
        assert!(metadata.file_type().is_char_device(), "{args:?}");
    }
}

#[test]
fn symbolic_links_are_written_through() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("kept.npy");
    let link = dir.path().join("link.npy");
    std::fs::write(&target, "old").unwrap();
    std::os::unix::fs::symlink("kept.npy", &link).unwrap();
    let output = sph1d(&[
        "exact",
        "sod",
        "--time",
        "0.1",
        "-o",
        link.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(sph1d::snapshot::read(&target).unwrap().meta.time, 0.1);
    let figure = dir.path().join("figure.png");
    let figure_link = dir.path().join("figure-link.png");
    std::fs::write(&figure, "old").unwrap();
    std::os::unix::fs::symlink(&figure, &figure_link).unwrap();
    let output = sph1d(&[
        "plot",
        target.to_str().unwrap(),
        "-o",
        figure_link.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(std::fs::symlink_metadata(&figure_link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(std::fs::read(&figure).unwrap().starts_with(b"\x89PNG"));
    assert_eq!(
        names(dir.path()),
        ["figure-link.png", "figure.png", "kept.npy", "link.npy"]
    );
}

#[test]
fn a_folder_as_the_output_file_is_refused_and_nothing_is_left() {
    let dir = tempfile::tempdir().unwrap();
    let folder = dir.path().join("results");
    std::fs::create_dir(&folder).unwrap();
    let folder_s = folder.to_str().unwrap();
    for args in [
        &["exact", "sod", "--time", "0.1", "-o", folder_s][..],
        &["exact", "sod", "--time", "0.1", "--csv", "-o", folder_s],
    ] {
        let output = sph1d(args);
        let err = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("results") && err.contains("is a folder"),
            "{err}"
        );
        assert_eq!(names(dir.path()), ["results"], "{args:?}");
        assert!(names(&folder).is_empty());
    }
}

/// A short seed run in `out`: 600 particles, snapshots 0 to 4.
fn short_run(out: &Path) {
    let output = sph1d(&[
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
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
}

/// The byte offset of the data after the NPY header.
fn data_offset(bytes: &[u8]) -> usize {
    10 + u16::from_le_bytes([bytes[8], bytes[9]]) as usize
}

#[test]
fn a_flipped_bit_is_refused_by_restart_and_compare_naming_the_column() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    short_run(&out);
    let good = std::fs::read(out.join("snapshot_0002.npy")).unwrap();
    // One bit of the density column: fields time, step, gamma, length (32 bytes), then
    // x, v, u, m of 600 doubles each before rho.
    let mut bytes = good.clone();
    let rho = data_offset(&bytes) + 32 + 4 * 600 * 8;
    bytes[rho + 8 * 300 + 2] ^= 0x04;
    let damaged = dir.path().join("flipped.npy");
    std::fs::write(&damaged, &bytes).unwrap();
    let damaged_s = damaged.to_str().unwrap();
    let elsewhere = dir.path().join("elsewhere");
    for args in [
        &[
            "run",
            "--restart",
            damaged_s,
            "--out",
            elsewhere.to_str().unwrap(),
            "--quiet",
        ][..],
        &["compare", damaged_s],
        &["plot", damaged_s],
    ] {
        let output = sph1d(args);
        let err = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("flipped.npy") && err.contains("`rho`") && err.contains("CRC-32"),
            "{args:?}: {err}"
        );
    }
    assert!(!elsewhere.exists());
    assert_eq!(names(dir.path()), ["flipped.npy", "run"]);
}

#[test]
fn snapshots_without_checksums_restart_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    short_run(&out);
    let reference = std::fs::read(out.join("snapshot_0004.npy")).unwrap();
    // The file as sph1d wrote it before the `crc32` and `provenance` fields: their
    // descriptions replaced by spaces in the header (so the data offset stays), their
    // bytes cut off.
    let good = std::fs::read(out.join("snapshot_0002.npy")).unwrap();
    let data = data_offset(&good);
    let header = std::str::from_utf8(&good[10..data]).unwrap();
    let field = ", ('provenance', '|S256'), ('crc32', '<u4', (19,))";
    assert!(header.contains(field), "{header}");
    let old_header = header.replacen(field, "", 1);
    let old_header = format!(
        "{:<width$}\n",
        old_header.trim_end(),
        width = header.len() - 1
    );
    assert_eq!(old_header.len(), header.len());
    let mut old = good[..10].to_vec();
    old.extend_from_slice(old_header.as_bytes());
    old.extend_from_slice(&good[data..good.len() - 19 * 4 - sph1d::snapshot::PROVENANCE_BYTES]);
    let from = out.join("snapshot_0002.npy");
    std::fs::write(&from, &old).unwrap();
    let output = sph1d(&["compare", from.to_str().unwrap()]);
    let err = stderr(&output);
    assert!(output.status.success(), "{err}");
    assert!(
        err.contains("snapshot_0002.npy") && err.contains("without checksums"),
        "{err}"
    );
    let output = sph1d(&["run", "--restart", from.to_str().unwrap(), "--quiet"]);
    let err = stderr(&output);
    assert!(output.status.success(), "{err}");
    assert!(err.contains("without checksums"), "{err}");
    // The restarted run writes checksummed snapshots, the same as before.
    assert!(std::fs::read(out.join("snapshot_0004.npy")).unwrap() == reference);
}

/// Output that cannot be written for want of space is exit 1 naming the cause, also
/// for a figure (`plot`, `scaling.png`) and for standard output redirected to a file
/// (`completions`, `man`): never exit 0 with a truncated file, never exit 2.
#[test]
fn a_full_disk_under_figures_and_standard_output_is_exit_1() {
    if !can_mount_tmpfs() {
        eprintln!("skipped: `unshare -rm` cannot mount a tmpfs here");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let output = crate::common::sph1d(&[
        "run",
        "sod",
        "--particles",
        "400",
        "--neighbors",
        "16",
        "--t-end",
        "0.01",
        "--quiet",
        "--out",
        run.to_str().unwrap(),
    ]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let mount = dir.path().join("mount");
    std::fs::create_dir_all(&mount).unwrap();
    // Three 64 KiB file systems: one with two pages free (the lock file and
    // scaling.csv fit, the figure not), two full.
    let script = r#"for d in a b c; do
  mkdir -p "$1/$d" && mount -t tmpfs -o size=64k tmpfs "$1/$d" || exit 99
done
dd if=/dev/zero of="$1/a/fill" bs=4096 count=14 2>/dev/null
dd if=/dev/zero of="$1/b/fill" bs=4096 2>/dev/null
dd if=/dev/zero of="$1/c/fill" bs=4096 2>/dev/null
"$2" scaling sod --finder grid --particles 1000 --steps 1 --threads 1 --quiet --out "$1/a/s"
echo "scaling=$?" >&2
"$2" plot "$3" -o "$1/c/x.png"
echo "plot=$?" >&2
"$2" completions bash > "$1/b/completions"
echo "completions=$?" >&2
"$2" man > "$1/b/man"
echo "man=$?" >&2
exit 0"#;
    let output = Command::new("unshare")
        .args(["-rm", "sh", "-c", script, "sh"])
        .arg(&mount)
        .arg(env!("CARGO_BIN_EXE_sph1d"))
        .arg(run.join("snapshot_0001.npy"))
        .output()
        .unwrap();
    let err = stderr(&output);
    assert_eq!(output.status.code(), Some(0), "{err}");
    for command in ["scaling", "plot", "completions", "man"] {
        assert!(err.contains(&format!("{command}=1")), "{command}: {err}");
    }
    assert!(
        err.contains("wrote") && err.contains("but not the figure") && err.contains("scaling.png"),
        "{err}"
    );
    assert!(err.matches("No space left on device").count() >= 4, "{err}");
    assert!(err.contains("cannot write standard output"), "{err}");
}
