use super::*;

#[test]
fn names_of_sph1d_files_are_recognised() {
    let cases = [
        ("snapshot_0003.npy", Some(Kind::Snapshot(3))),
        ("snapshot_12345.npy", Some(Kind::Snapshot(12345))),
        ("snapshot_0003.png", Some(Kind::SnapshotProduct(3))),
        ("snapshot_0003.l1.json", Some(Kind::SnapshotProduct(3))),
        ("last_good_step_000042.npy", Some(Kind::LastGood)),
        ("last_good_step_000042.png", Some(Kind::LastGoodProduct)),
        ("interrupted_step_000042.npy", Some(Kind::LastGood)),
        (
            "interrupted_step_000042.l1.json",
            Some(Kind::LastGoodProduct),
        ),
        ("summary.json", Some(Kind::Summary)),
        ("conservation.csv", Some(Kind::Log)),
        ("snapshot_0003.npy.tmp", Some(Kind::Temporary)),
        (".summary.json.a1B2c3.tmp", Some(Kind::Temporary)),
        (".snapshot_0003.png.XyZ123.tmp", Some(Kind::Temporary)),
        ("snapshot_003.npy", None),
        ("snapshot_0003.npy.bak", None),
        ("snapshot_final.npy", None),
        ("my_snapshot_0003.npy", None),
        ("notes.txt", None),
        ("exact_t0.1.npy", None),
        ("sweep.csv", None),
        (".sph1d.lock", None),
        ("data.tmp", None),
        (".notes.txt.abc.tmp", None),
        ("snapshot_0003.npy.tmp.tmp", None),
    ];
    for (name, expected) in cases {
        assert_eq!(kind(name), expected, "{name}");
    }
}

#[cfg(unix)]
#[test]
fn links_to_folders_are_followed_and_others_refused() {
    let dir = tempfile::tempdir().unwrap();
    let real = dir.path().join("real");
    std::fs::create_dir(&real).unwrap();
    let link = dir.path().join("link");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    drop(claim(&link, "sod", Keep::Nothing, false, &[]).unwrap());
    assert!(real.join(LOCK_FILE_NAME).exists());
    let dangling = dir.path().join("dangling");
    std::os::unix::fs::symlink("nowhere", &dangling).unwrap();
    let error = claim(&dangling, "sod", Keep::Nothing, false, &[]).unwrap_err();
    assert!(matches!(error, FolderError::DanglingLink { .. }), "{error}");
    assert!(
        error.is_refusal() && error.to_string().contains("nowhere"),
        "{error}"
    );
    // A socket named as the summary: refused, not removed, not written to.
    let socket = real.join("summary.json");
    let _listener = std::os::unix::net::UnixListener::bind(&socket).unwrap();
    let error = claim(&real, "sod", Keep::Nothing, false, &[]).unwrap_err();
    assert!(
        error.is_refusal() && error.to_string().contains("socket"),
        "{error}"
    );
    assert!(std::fs::symlink_metadata(&socket).is_ok());
    let error = claim(Path::new("/dev/null"), "sod", Keep::Nothing, false, &[]).unwrap_err();
    assert!(matches!(error, FolderError::NotAFolder { .. }), "{error}");
}

#[test]
fn a_second_claim_is_refused_naming_the_first_process() {
    let dir = tempfile::tempdir().unwrap();
    let first = claim(dir.path(), "sod", Keep::Nothing, false, &[]).unwrap();
    let error = claim(dir.path(), "sod", Keep::Nothing, false, &[]).unwrap_err();
    let pid = std::process::id();
    assert!(
        matches!(error, FolderError::InUse { pid: Some(p), .. } if p == pid),
        "{error}"
    );
    assert!(
        error.to_string().contains(&format!("process {pid}")),
        "{error}"
    );
    assert!(error.is_refusal());
    drop(first);
    claim(dir.path(), "sod", Keep::Nothing, false, &[]).unwrap();
}
