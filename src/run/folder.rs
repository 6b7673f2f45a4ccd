//! The output folder of a run: one run at a time, and no file of an earlier run left
//! beside the new ones.
//!
//! [`claim`] creates the folder, locks it and clears what an earlier run left, before
//! the run writes anything:
//!
//! - **Lock.** An advisory `flock` on `DIR/.sph1d.lock`, held until the
//!   [`ClaimedFolder`] is dropped. A second run into the same folder is refused at once
//!   with [`FolderError::InUse`], naming the process that holds the lock (the file holds
//!   its PID, for the message only). The kernel drops the lock when that process dies,
//!   however it dies, so a lock file left by a killed run never blocks; the file itself
//!   stays (deleting it would let two runs lock two different files). On a file system
//!   without locks (`ENOLCK`, `EOPNOTSUPP`) the run goes on with a warning.
//! - **Which files are sph1d's.** Only regular files with the names a run or the
//!   post-processing of its snapshots writes: `snapshot_NNNN.npy` and its
//!   `snapshot_NNNN.png` and `snapshot_NNNN.l1.json`, the same three of
//!   `last_good_step_NNNNNN` and of `interrupted_step_NNNNNN`, `summary.json`,
//!   `conservation.csv`, and the temporaries of all of these (`NAME.tmp`,
//!   `.NAME.XXXXXX.tmp`). Every other file or folder is left alone, so a folder holding
//!   only files of the user's is used as it is.
//! - **Same scene.** The scene of the earlier run is the `scene` of `summary.json`, or
//!   else the `name` in the scene text stored in its snapshots. A folder holding the
//!   output of a scene of another name is refused ([`FolderError::OtherScene`]) unless
//!   the run was asked to overwrite it; the scene's own folder (`output/NAME`) is the
//!   default, so the name is what says whose folder it is. Changed settings of the same
//!   scene (more particles, another kernel) replace the earlier run.
//! - **Clearing.** A new run removes all of the earlier run's files. A restart keeps the
//!   snapshots before the first one it will write, their figures and the conservation
//!   log (which [`crate::run::conservation`] cuts at the snapshot's step), and removes
//!   the rest: later snapshots, `summary.json`, `last_good_*` and `interrupted_*` files,
//!   but never the snapshot it restarts from. So a run that fails never leaves the
//!   summary of an earlier run, and `plot DIR` never draws a stale snapshot.
//!
//! A name of sph1d's that is not a regular file is never removed: a symbolic link is
//! written through and a device, FIFO or socket refused ([`crate::atomic::destination`]),
//! for `summary.json` and `conservation.csv` here before the run starts, for snapshots
//! by the snapshot writer. A symbolic link `DIR` to a folder is followed; one to nothing
//! is refused.

use std::fs::{File, OpenOptions};
use std::io::{self, Read, Seek, Write};
use std::path::{Path, PathBuf};

use crate::snapshot;

/// Name of the lock file in a run folder.
pub const LOCK_FILE_NAME: &str = ".sph1d.lock";

/// Why a folder cannot be used for a run.
#[derive(Debug, thiserror::Error)]
pub enum FolderError {
    /// The path exists and is not a folder.
    #[error("output folder {}: exists and is not a folder", path.display())]
    NotAFolder {
        /// The output path.
        path: PathBuf,
    },
    /// Another run holds the folder's lock.
    #[error(
        "output folder {} is in use by another sph1d run ({}): wait for it to finish or use another --out",
        path.display(),
        match pid {
            Some(pid) => format!("process {pid}"),
            None => "process unknown".to_string(),
        }
    )]
    InUse {
        /// The folder.
        path: PathBuf,
        /// The PID recorded by the run holding the lock, if it could be read.
        pid: Option<u32>,
    },
    /// The folder holds the output of a scene of another name.
    #[error(
        "output folder {} holds the output of scene `{found}`, not `{wanted}`: use another --out, or --overwrite to replace sph1d's files there",
        path.display()
    )]
    OtherScene {
        /// The folder.
        path: PathBuf,
        /// The scene of the earlier run.
        found: String,
        /// The scene of this run.
        wanted: String,
    },
    /// The path is a symbolic link to nothing.
    #[error(
        "output folder {} is a symbolic link to {}, which does not exist",
        path.display(),
        target.display()
    )]
    DanglingLink {
        /// The output path.
        path: PathBuf,
        /// Where the link points.
        target: PathBuf,
    },
    /// A file with a name the run writes is not a regular file (nor a link to one).
    #[error(transparent)]
    Refused(#[from] crate::atomic::DestinationError),
    /// Creating, locking, listing or clearing the folder failed.
    #[error("output folder {}: cannot {action}", path.display())]
    Io {
        /// The file or folder concerned.
        path: PathBuf,
        /// What was being done.
        action: &'static str,
        /// The I/O error.
        #[source]
        source: io::Error,
    },
}

impl FolderError {
    /// Whether the folder was refused (bad input, exit 2) rather than could not be
    /// written (exit 1).
    pub fn is_refusal(&self) -> bool {
        !matches!(self, Self::Io { .. })
    }
}

/// What a run keeps of an earlier run in its folder.
#[derive(Clone, Copy, Debug)]
pub enum Keep<'a> {
    /// Nothing: a new run.
    Nothing,
    /// A restart: the snapshots numbered below `first_new` (with their figures), the
    /// conservation log, and `source`, the snapshot restarted from.
    Restart {
        /// The number of the first snapshot the restarted run writes.
        first_new: usize,
        /// The snapshot the run restarts from.
        source: &'a Path,
    },
}

/// A locked output folder; the lock is released when this is dropped.
#[derive(Debug)]
pub struct ClaimedFolder {
    _lock: File,
}

/// What a name in a run folder is, if sph1d writes it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    /// `snapshot_NNNN.npy`.
    Snapshot(usize),
    /// `snapshot_NNNN.png` or `snapshot_NNNN.l1.json`.
    SnapshotProduct(usize),
    /// `last_good_step_NNNNNN.npy` or `interrupted_step_NNNNNN.npy`.
    LastGood,
    /// `last_good_step_NNNNNN.png` or `.l1.json`.
    LastGoodProduct,
    /// `summary.json`.
    Summary,
    /// `conservation.csv`.
    Log,
    /// A temporary file of any of these.
    Temporary,
}

/// The number of `snapshot_NNNN` (at least four digits), or `None`.
fn snapshot_number(stem: &str) -> Option<usize> {
    let digits = stem.strip_prefix("snapshot_")?;
    (digits.len() >= 4 && digits.bytes().all(|b| b.is_ascii_digit()))
        .then(|| digits.parse().ok())
        .flatten()
}

/// Whether `stem` is `last_good_step_NNNNNN` or `interrupted_step_NNNNNN` (at least six
/// digits): a state written when a run stopped early, handled alike.
fn is_last_good(stem: &str) -> bool {
    ["last_good_step_", "interrupted_step_"]
        .iter()
        .any(|prefix| {
            stem.strip_prefix(prefix).is_some_and(|digits| {
                digits.len() >= 6 && digits.bytes().all(|b| b.is_ascii_digit())
            })
        })
}

/// What `name` is, if a run (or `plot` or `compare` of its snapshots) writes it.
fn kind(name: &str) -> Option<Kind> {
    if let Some(inner) = name.strip_suffix(".tmp") {
        // `NAME.tmp` of a snapshot, `.NAME.XXXXXX.tmp` of an atomic write.
        let atomic = inner
            .strip_prefix('.')
            .and_then(|rest| rest.rsplit_once('.'))
            .map(|(target, _random)| target);
        let own = |target: &str| kind(target).is_some_and(|k| k != Kind::Temporary);
        return (own(inner) || atomic.is_some_and(own)).then_some(Kind::Temporary);
    }
    match name {
        "summary.json" => return Some(Kind::Summary),
        "conservation.csv" => return Some(Kind::Log),
        _ => {}
    }
    let (stem, product) = if let Some(stem) = name.strip_suffix(".npy") {
        (stem, false)
    } else if let Some(stem) = name.strip_suffix(".png") {
        (stem, true)
    } else if let Some(stem) = name.strip_suffix(".l1.json") {
        (stem, true)
    } else {
        return None;
    };
    match (snapshot_number(stem), is_last_good(stem), product) {
        (Some(number), _, false) => Some(Kind::Snapshot(number)),
        (Some(number), _, true) => Some(Kind::SnapshotProduct(number)),
        (None, true, false) => Some(Kind::LastGood),
        (None, true, true) => Some(Kind::LastGoodProduct),
        (None, false, _) => None,
    }
}

/// Creates `out` if needed, locks it and removes what an earlier run left there (see
/// the module documentation): refuses a folder in use by another run, and one holding
/// the output of a scene named other than `scene_name` unless `overwrite`.
pub fn claim(
    out: &Path,
    scene_name: &str,
    keep: Keep<'_>,
    overwrite: bool,
) -> Result<ClaimedFolder, FolderError> {
    let io_error = |path: &Path, action: &'static str| {
        let path = path.to_path_buf();
        move |source| FolderError::Io {
            path,
            action,
            source,
        }
    };
    if out.exists() && !out.is_dir() {
        return Err(FolderError::NotAFolder {
            path: out.to_path_buf(),
        });
    }
    if let Ok(target) = std::fs::read_link(out) {
        if !out.exists() {
            return Err(FolderError::DanglingLink {
                path: out.to_path_buf(),
                target,
            });
        }
    }
    std::fs::create_dir_all(out).map_err(io_error(out, "create"))?;
    let lock = lock(out)?;
    let mut ours = Vec::new();
    for entry in std::fs::read_dir(out).map_err(io_error(out, "list"))? {
        let entry = entry.map_err(io_error(out, "list"))?;
        let name = entry.file_name();
        let Some(kind) = name.to_str().and_then(kind) else {
            continue;
        };
        let path = entry.path();
        let file_type = entry.file_type().map_err(io_error(&path, "inspect"))?;
        if file_type.is_file() {
            ours.push((kind, path));
        } else if matches!(kind, Kind::Summary | Kind::Log) {
            // Written in place or renamed over: it must be a file, or a link to one.
            crate::atomic::destination(&path)?;
        }
    }
    if !overwrite {
        if let Some(found) = earlier_scene(&ours) {
            if found != scene_name {
                return Err(FolderError::OtherScene {
                    path: out.to_path_buf(),
                    found,
                    wanted: scene_name.to_string(),
                });
            }
        }
    }
    for (kind, path) in ours {
        let remove = match keep {
            Keep::Nothing => true,
            Keep::Restart { first_new, source } => {
                let kept = match kind {
                    Kind::Snapshot(n) | Kind::SnapshotProduct(n) => n < first_new,
                    Kind::Log => true,
                    _ => false,
                };
                !kept && !same_file(&path, source)
            }
        };
        if remove {
            match std::fs::remove_file(&path) {
                Err(error) if error.kind() != io::ErrorKind::NotFound => {
                    return Err(io_error(&path, "remove the earlier run's file")(error))
                }
                _ => {}
            }
        }
    }
    Ok(ClaimedFolder { _lock: lock })
}

/// Whether `a` and `b` name the same file.
fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// Takes the folder's lock and records this process's PID in the lock file.
fn lock(out: &Path) -> Result<File, FolderError> {
    let path = out.join(LOCK_FILE_NAME);
    let error = |action: &'static str| {
        let path = path.clone();
        move |source| FolderError::Io {
            path,
            action,
            source,
        }
    };
    let mut file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .map_err(error("open the lock file"))?;
    use rustix::fs::FlockOperation;
    match rustix::fs::flock(&file, FlockOperation::NonBlockingLockExclusive) {
        Ok(()) => {}
        Err(rustix::io::Errno::WOULDBLOCK) => {
            let mut text = String::new();
            let _ = file.read_to_string(&mut text);
            return Err(FolderError::InUse {
                path: out.to_path_buf(),
                pid: text.trim().parse().ok(),
            });
        }
        Err(errno @ (rustix::io::Errno::NOLCK | rustix::io::Errno::OPNOTSUPP)) => {
            // A file system without locks (some network ones): run, but say so.
            eprintln!(
                "warning: cannot lock {} ({}): nothing stops a second run from writing there",
                path.display(),
                std::io::Error::from(errno)
            );
        }
        Err(errno) => return Err(error("lock")(errno.into())),
    }
    file.set_len(0).map_err(error("write the lock file"))?;
    file.rewind().map_err(error("write the lock file"))?;
    writeln!(file, "{}", std::process::id()).map_err(error("write the lock file"))?;
    Ok(file)
}

/// The scene name of the run that wrote `files`: `summary.json`'s `scene`, else the
/// `name` in the scene text of its lowest-numbered readable snapshot (or `last_good`
/// file). `None` if no file tells.
fn earlier_scene(files: &[(Kind, PathBuf)]) -> Option<String> {
    let from_summary = files
        .iter()
        .find(|(kind, _)| *kind == Kind::Summary)
        .and_then(|(_, path)| std::fs::read(path).ok())
        .and_then(|bytes| serde_json::from_slice::<serde_json::Value>(&bytes).ok())
        .and_then(|summary| summary.get("scene")?.as_str().map(str::to_string));
    if from_summary.is_some() {
        return from_summary;
    }
    let mut snapshots: Vec<(usize, &PathBuf)> = files
        .iter()
        .filter_map(|(kind, path)| match kind {
            Kind::Snapshot(n) => Some((*n, path)),
            Kind::LastGood => Some((usize::MAX, path)),
            _ => None,
        })
        .collect();
    snapshots.sort();
    snapshots.into_iter().find_map(|(_, path)| {
        let scene = snapshot::read_scene(path).ok()?;
        let table: toml::Table = scene.parse().ok()?;
        table.get("name")?.as_str().map(str::to_string)
    })
}

#[cfg(test)]
mod tests {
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
        drop(claim(&link, "sod", Keep::Nothing, false).unwrap());
        assert!(real.join(LOCK_FILE_NAME).exists());
        let dangling = dir.path().join("dangling");
        std::os::unix::fs::symlink("nowhere", &dangling).unwrap();
        let error = claim(&dangling, "sod", Keep::Nothing, false).unwrap_err();
        assert!(matches!(error, FolderError::DanglingLink { .. }), "{error}");
        assert!(
            error.is_refusal() && error.to_string().contains("nowhere"),
            "{error}"
        );
        // A socket named as the summary: refused, not removed, not written to.
        let socket = real.join("summary.json");
        let _listener = std::os::unix::net::UnixListener::bind(&socket).unwrap();
        let error = claim(&real, "sod", Keep::Nothing, false).unwrap_err();
        assert!(
            error.is_refusal() && error.to_string().contains("socket"),
            "{error}"
        );
        assert!(std::fs::symlink_metadata(&socket).is_ok());
        let error = claim(Path::new("/dev/null"), "sod", Keep::Nothing, false).unwrap_err();
        assert!(matches!(error, FolderError::NotAFolder { .. }), "{error}");
    }

    #[test]
    fn a_second_claim_is_refused_naming_the_first_process() {
        let dir = tempfile::tempdir().unwrap();
        let first = claim(dir.path(), "sod", Keep::Nothing, false).unwrap();
        let error = claim(dir.path(), "sod", Keep::Nothing, false).unwrap_err();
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
        claim(dir.path(), "sod", Keep::Nothing, false).unwrap();
    }
}
