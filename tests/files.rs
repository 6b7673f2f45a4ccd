//! Nothing lost, nothing clobbered (issue 13): what the binary does with the files it
//! writes when the disk is full, when an output name is a device, a symbolic link or a
//! folder, and with a snapshot whose data no longer match their checksums.

use crate::common::{sph1d, stderr};

use std::path::Path;
use std::process::Command;

/// Names in `folder`, sorted.
fn names(folder: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(folder)
        .unwrap()
        .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// Whether this machine lets an unprivileged user mount a tmpfs in a user namespace.
fn can_mount_tmpfs() -> bool {
    Command::new("unshare")
        .args(["-rm", "sh", "-c", "mount -t tmpfs -o size=64k tmpfs /mnt"])
        .output()
        .is_ok_and(|output| output.status.success())
}

/// A run on a file system that fills up after four snapshots: exit 1 naming the
/// snapshot and its size, no temporary file, the earlier snapshots complete. (Before
/// the space was reserved, the memory-mapped write died of SIGBUS.) The file system is
/// a 1500 KiB tmpfs in a user namespace; where that is not allowed the test says so and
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
    // The file as sph1d wrote it before the `crc32` field: its description replaced by
    // spaces in the header (so the data offset stays), the field's bytes cut off.
    let good = std::fs::read(out.join("snapshot_0002.npy")).unwrap();
    let data = data_offset(&good);
    let header = std::str::from_utf8(&good[10..data]).unwrap();
    let field = ", ('crc32', '<u4', (18,))";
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
    old.extend_from_slice(&good[data..good.len() - 18 * 4]);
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
