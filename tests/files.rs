//! Nothing lost, nothing clobbered (issue 13): what the binary does with the files it
//! writes when the disk is full, when an output name is a device, a symbolic link or a
//! folder.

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
