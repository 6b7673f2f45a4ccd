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
//!   without locks (`ENOLCK`, `EOPNOTSUPP`) the run goes on with a warning. A folder
//!   inside one that another process holds locked (a run into a running sweep's
//!   `runs/NNN`) is refused too ([`FolderError::InsideInUse`]); the sweep's own runs,
//!   in the process that holds the lock, are not.
//! - **Which files are sph1d's.** Only regular files with the names a run or the
//!   post-processing of its snapshots writes: `snapshot_NNNN.npy` and its
//!   `snapshot_NNNN.png`, `snapshot_NNNN.l1.json` and `snapshot_NNNN.reference.l1.json`,
//!   the same four of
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
//!   snapshots of its run at or before its time (by the time stored in each), their
//!   figures and the conservation log (which [`crate::run::conservation`] cuts at the
//!   snapshot's step), and removes the rest: later snapshots, `summary.json`,
//!   `last_good_*` and `interrupted_*` files, but never the snapshot it restarts from.
//!   Its own snapshots are numbered from one above the highest kept when the schedule
//!   would reuse a kept number ([`ClaimedFolder::first_number`]), so numbers rise with
//!   time. So a run that fails never leaves the summary of an earlier run, and `plot
//!   DIR` never draws a stale snapshot.
//! - **Same run.** A restart into a folder holding snapshots of another run of the
//!   scene (other physics: any key but the restart's own) is refused
//!   ([`FolderError::OtherRun`]) unless asked to overwrite, which removes all of that
//!   run's files.
//!
//! - **What the run reads.** A file the run reads (its scene file, its `initial` file)
//!   is never removed or written over: a folder in which a name of sph1d's is that file
//!   (or a link to it) is refused ([`FolderError::Input`]), `--overwrite` or not. The
//!   snapshot a restart continues from is kept, as above, and never written.
//!
//! A name of sph1d's that is not a regular file is never removed: a symbolic link is
//! written through and a device, FIFO or socket refused ([`crate::atomic::destination`]),
//! for `summary.json` and `conservation.csv` here before the run starts, for snapshots
//! by the snapshot writer. A symbolic link `DIR` to a folder is followed; one to nothing
//! is refused.

use std::fs::{File, OpenOptions};
use std::io::{self, Read, Seek, Write};
use std::path::{Path, PathBuf};

use crate::run::restart::RESTART_KEYS;
use crate::scene::Scene;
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
    /// The folder is inside the folder of another process's run, sweep or scaling
    /// study, such as a sweep's `runs/NNN`.
    #[error(
        "output folder {} is inside {}, which another sph1d process is writing ({}): \
         wait for it to finish or use another --out",
        path.display(),
        holder.display(),
        match pid {
            Some(pid) => format!("process {pid}"),
            None => "process unknown".to_string(),
        }
    )]
    InsideInUse {
        /// The folder.
        path: PathBuf,
        /// The locked folder it is inside.
        holder: PathBuf,
        /// The PID recorded by the process holding that lock, if it could be read.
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
    /// The folder holds the output of another run of the same scene, one a restart
    /// cannot continue (other physics: another particle count, kernel, ...).
    #[error(
        "output folder {} holds another run of scene `{scene}` ({key} = {found}, not {wanted}): \
         use another --out, or --overwrite to replace sph1d's files there",
        path.display()
    )]
    OtherRun {
        /// The folder.
        path: PathBuf,
        /// The scene's name.
        scene: String,
        /// The first scene key that differs.
        key: String,
        /// Its value in the folder's run.
        found: String,
        /// Its value in this run.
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
    /// A name of sph1d's in the folder is a file the run reads.
    #[error(
        "{} is the run's {role}{}, and a run into {} removes or replaces that name: \
         move the file out of the folder, or use another --out",
        path.display(),
        if path == input { String::new() } else { format!(" ({})", input.display()) },
        folder.display()
    )]
    Input {
        /// The name in the folder.
        path: PathBuf,
        /// The file the run reads, as given.
        input: PathBuf,
        /// What the run reads it as: `"scene file"`, `"initial file"`.
        role: &'static str,
        /// The folder.
        folder: PathBuf,
    },
    /// A file with a name the run writes is not a regular file (nor a link to one).
    #[error(transparent)]
    Refused(#[from] crate::atomic::DestinationError),
    /// Creating, locking, listing or clearing the folder failed.
    #[error("cannot {action} {}", path.display())]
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
    /// A restart: the snapshots of the same run at or before `time` (with their
    /// figures), the conservation log, and `source`, the snapshot restarted from.
    Restart {
        /// The number the restarted run's schedule gives its first snapshot.
        first_new: usize,
        /// The time of the state restarted from.
        time: f64,
        /// The snapshot the run restarts from.
        source: &'a Path,
        /// The restarted run's scene: the earlier run must have the same physics.
        scene: &'a Scene,
    },
}

/// A file a run reads, which its folder must not remove or replace ([`claim`]).
#[derive(Clone, Copy, Debug)]
pub struct Input<'a> {
    /// The file, as given.
    pub path: &'a Path,
    /// What the run reads it as: `"scene file"`, `"initial file"`.
    pub role: &'static str,
}

/// A locked output folder; the lock is released when this is dropped.
#[derive(Debug)]
pub struct ClaimedFolder {
    _lock: File,
    /// The number of the first snapshot the run writes: 0 for a new run; for a restart
    /// the schedule's number, or one more than the highest snapshot kept, if larger.
    pub first_number: usize,
}

/// What a name in a run folder is, if sph1d writes it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    /// `snapshot_NNNN.npy`.
    Snapshot(usize),
    /// `snapshot_NNNN.png`, `snapshot_NNNN.l1.json` or `snapshot_NNNN.reference.l1.json`.
    SnapshotProduct(usize),
    /// `last_good_step_NNNNNN.npy` or `interrupted_step_NNNNNN.npy`.
    LastGood,
    /// `last_good_step_NNNNNN.png`, `.l1.json` or `.reference.l1.json`.
    LastGoodProduct,
    /// `summary.json`.
    Summary,
    /// `conservation.csv`.
    Log,
    /// A temporary file of any of these.
    Temporary,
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
    } else if let Some(stem) = name.strip_suffix(".reference.l1.json") {
        (stem, true)
    } else if let Some(stem) = name.strip_suffix(".l1.json") {
        (stem, true)
    } else {
        return None;
    };
    match (super::snapshot_number(stem), is_last_good(stem), product) {
        (Some(number), _, false) => Some(Kind::Snapshot(number)),
        (Some(number), _, true) => Some(Kind::SnapshotProduct(number)),
        (None, true, false) => Some(Kind::LastGood),
        (None, true, true) => Some(Kind::LastGoodProduct),
        (None, false, _) => None,
    }
}

/// Creates `out` if needed, locks it and removes what an earlier run left there (see
/// the module documentation): refuses a folder in use by another run, and one holding
/// the output of a scene named other than `scene_name` unless `overwrite`, and one in
/// which a name of sph1d's is one of the `inputs` the run reads.
pub fn claim(
    out: &Path,
    scene_name: &str,
    keep: Keep<'_>,
    overwrite: bool,
    inputs: &[Input<'_>],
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
    std::fs::create_dir_all(out).map_err(io_error(out, "create the output folder"))?;
    let lock = lock(out)?;
    let mut ours = Vec::new();
    for entry in std::fs::read_dir(out).map_err(io_error(out, "list the output folder"))? {
        let entry = entry.map_err(io_error(out, "list the output folder"))?;
        let name = entry.file_name();
        let Some(kind) = name.to_str().and_then(kind) else {
            continue;
        };
        let path = entry.path();
        refuse_inputs(out, &path, inputs)?;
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
    let (remove, first_number) = match keep {
        Keep::Nothing => (vec![true; ours.len()], 0),
        Keep::Restart {
            first_new,
            time,
            source,
            scene,
        } => restart_plan(out, &ours, first_new, time, source, scene, overwrite)?,
    };
    for ((_, path), remove) in ours.iter().zip(remove) {
        if remove {
            match std::fs::remove_file(path) {
                Err(error) if error.kind() != io::ErrorKind::NotFound => {
                    return Err(io_error(path, "remove the earlier run's file")(error))
                }
                _ => {}
            }
        }
    }
    Ok(ClaimedFolder {
        _lock: lock,
        first_number,
    })
}

/// Refuses the name `path` in the folder `out` when it is (or links to) one of `inputs`.
fn refuse_inputs(out: &Path, path: &Path, inputs: &[Input<'_>]) -> Result<(), FolderError> {
    match inputs.iter().find(|input| same_file(path, input.path)) {
        Some(input) => Err(FolderError::Input {
            path: path.to_path_buf(),
            input: input.path.to_path_buf(),
            role: input.role,
            folder: out.to_path_buf(),
        }),
        None => Ok(()),
    }
}

/// The scene keys of `scene` that are its physics: all but the [`RESTART_KEYS`].
fn physics(scene: &Scene) -> toml::Table {
    let mut table: toml::Table = scene.to_toml().parse().unwrap_or_default();
    for key in RESTART_KEYS {
        table.remove(key);
    }
    table
}

/// The first key (dotted) whose value differs between `a` and `b`, with both values.
fn first_difference(a: &toml::Table, b: &toml::Table) -> Option<(String, String, String)> {
    let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
    keys.sort();
    keys.dedup();
    let shown = |v: Option<&toml::Value>| v.map_or("(none)".to_string(), |v| v.to_string());
    for key in keys {
        match (a.get(key), b.get(key)) {
            (Some(toml::Value::Table(x)), Some(toml::Value::Table(y))) => {
                if let Some((inner, found, wanted)) = first_difference(x, y) {
                    return Some((format!("{key}.{inner}"), found, wanted));
                }
            }
            (x, y) if x != y => return Some((key.clone(), shown(x), shown(y))),
            _ => {}
        }
    }
    None
}

/// Which of `ours` a restart at `time` removes, and the number of its first snapshot.
///
/// A snapshot of another run (other physics) is refused unless `overwrite`, which
/// removes all of that run's files. Of the same run, the snapshots at or before `time`
/// are kept with their figures, the later ones removed; `source` is never removed, and
/// the new snapshots are numbered from one above the highest kept, if the schedule's
/// `first_new` would reuse a kept one's number, so numbers always rise with time.
fn restart_plan(
    out: &Path,
    ours: &[(Kind, PathBuf)],
    first_new: usize,
    time: f64,
    source: &Path,
    scene: &Scene,
    overwrite: bool,
) -> Result<(Vec<bool>, usize), FolderError> {
    let wanted = physics(scene);
    // Each snapshot's time and whether it is of this run (`None`: unreadable).
    let mut other = None;
    let read: Vec<Option<(f64, bool)>> = ours
        .iter()
        .map(|(kind, path)| {
            if !matches!(kind, Kind::Snapshot(_) | Kind::LastGood) {
                return None;
            }
            let (stored_time, text) = snapshot::read_time_and_scene(path).ok()?;
            let stored = Scene::from_toml(&text, &path.display().to_string()).ok()?;
            let found = physics(&stored);
            let difference = first_difference(&found, &wanted);
            let same = difference.is_none();
            if other.is_none() {
                other = difference;
            }
            Some((stored_time, same))
        })
        .collect();
    if let Some((key, found, wanted)) = other {
        if !overwrite {
            return Err(FolderError::OtherRun {
                path: out.to_path_buf(),
                scene: scene.name.clone(),
                key,
                found,
                wanted,
            });
        }
        // Replace that run: nothing of it is kept, not even its log.
        let remove = ours
            .iter()
            .map(|(_, path)| !same_file(path, source))
            .collect();
        return Ok((remove, first_new));
    }
    let mut kept_numbers = std::collections::BTreeSet::new();
    let mut snapshot_numbers = std::collections::BTreeSet::new();
    for ((kind, path), read) in ours.iter().zip(&read) {
        if let Kind::Snapshot(n) = *kind {
            snapshot_numbers.insert(n);
            let kept = match read {
                Some((stored_time, _)) => *stored_time <= time,
                None => n < first_new,
            };
            if kept || same_file(path, source) {
                kept_numbers.insert(n);
            }
        }
    }
    let first_number = kept_numbers
        .last()
        .map_or(first_new, |&highest| first_new.max(highest + 1));
    let remove = ours
        .iter()
        .map(|(kind, path)| {
            let kept = match *kind {
                Kind::Snapshot(n) => kept_numbers.contains(&n),
                Kind::SnapshotProduct(n) => {
                    kept_numbers.contains(&n) || (!snapshot_numbers.contains(&n) && n < first_new)
                }
                Kind::Log => true,
                _ => false,
            };
            !kept && !same_file(path, source)
        })
        .collect();
    Ok((remove, first_number))
}

/// Creates `out` if needed and locks it, as [`claim`] does, without looking at its
/// files: the folder of a sweep or a scaling study, whose runs claim their own folders.
pub fn lock_folder(out: &Path) -> Result<ClaimedFolder, FolderError> {
    if out.exists() && !out.is_dir() {
        return Err(FolderError::NotAFolder {
            path: out.to_path_buf(),
        });
    }
    std::fs::create_dir_all(out).map_err(|source| FolderError::Io {
        path: out.to_path_buf(),
        action: "create the output folder",
        source,
    })?;
    Ok(ClaimedFolder {
        _lock: lock(out)?,
        first_number: 0,
    })
}

/// The scene of the run whose output is in `out` (see [`claim`]), if any file tells.
pub fn scene_of(out: &Path) -> Option<String> {
    let files: Vec<(Kind, PathBuf)> = std::fs::read_dir(out)
        .ok()?
        .filter_map(|entry| {
            let entry = entry.ok()?;
            let kind = entry.file_name().to_str().and_then(kind)?;
            entry
                .file_type()
                .ok()?
                .is_file()
                .then(|| (kind, entry.path()))
        })
        .collect();
    earlier_scene(&files)
}

/// Whether `name` is a name a run folder owns: one a run, or the `plot` and `compare`
/// of its snapshots, writes (see the module documentation).
pub fn owns(name: &str) -> bool {
    kind(name).is_some()
}

/// Whether `dir` is the folder of an sph1d run (or sweep, or scaling study): it has
/// the lock file, or files that tell a run's scene.
pub fn is_run_folder(dir: &Path) -> bool {
    std::fs::symlink_metadata(dir.join(LOCK_FILE_NAME)).is_ok() || scene_of(dir).is_some()
}

/// The process holding the lock of `dir` now, if one does (`Some(None)`: one whose PID
/// cannot be read); `None` when no sph1d run, sweep or scaling study is writing there.
pub fn holder(dir: &Path) -> Option<Option<u32>> {
    let mut file = crate::input::open(&dir.join(LOCK_FILE_NAME)).ok()?;
    use rustix::fs::FlockOperation;
    match rustix::fs::flock(&file, FlockOperation::NonBlockingLockShared) {
        Err(rustix::io::Errno::WOULDBLOCK) => {
            let mut text = String::new();
            let _ = file.read_to_string(&mut text);
            Some(text.trim().parse().ok())
        }
        // Closing the file drops the shared lock at once.
        _ => None,
    }
}

/// Removes a run's folder: sph1d's files in it (as [`claim`] with nothing kept), its
/// lock file, then the folder itself if nothing else is left in it.
pub fn remove_run(out: &Path, scene_name: &str) -> Result<(), FolderError> {
    drop(claim(out, scene_name, Keep::Nothing, true, &[])?);
    let lock = out.join(LOCK_FILE_NAME);
    match std::fs::remove_file(&lock) {
        Err(error) if error.kind() != io::ErrorKind::NotFound => {
            return Err(FolderError::Io {
                path: lock,
                action: "remove the earlier run's file",
                source: error,
            })
        }
        _ => {}
    }
    // A folder that still holds the user's files stays.
    let _ = std::fs::remove_dir(out);
    Ok(())
}

/// Whether `a` and `b` name the same file (links followed, hard links included).
pub fn same_file(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt as _;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(a), Ok(b)) => (a.dev(), a.ino()) == (b.dev(), b.ino()),
        _ => false,
    }
}

/// Refuses `out` when a folder above it is locked by another process (see the module
/// documentation). A lock file is only opened when it is a regular file, and only
/// tried, with a shared lock released at once.
fn refuse_locked_ancestor(out: &Path) -> Result<(), FolderError> {
    let Ok(absolute) = std::path::absolute(out) else {
        return Ok(());
    };
    // The nearest folder that exists, with links and `..` resolved.
    let Some(existing) = absolute
        .ancestors()
        .find_map(|folder| std::fs::canonicalize(folder).ok())
    else {
        return Ok(());
    };
    let same = std::fs::canonicalize(out).is_ok_and(|own| own == existing);
    let above = existing.ancestors().skip(usize::from(same));
    for holder in above {
        let path = holder.join(LOCK_FILE_NAME);
        if !std::fs::metadata(&path).is_ok_and(|m| m.is_file()) {
            continue;
        }
        let Ok(mut file) = File::open(&path) else {
            continue;
        };
        use rustix::fs::FlockOperation;
        if let Err(rustix::io::Errno::WOULDBLOCK) =
            rustix::fs::flock(&file, FlockOperation::NonBlockingLockShared)
        {
            let mut text = String::new();
            let _ = file.read_to_string(&mut text);
            let pid: Option<u32> = text.trim().parse().ok();
            // The lock of this very process: a sweep's own run.
            if pid != Some(std::process::id()) {
                return Err(FolderError::InsideInUse {
                    path: out.to_path_buf(),
                    holder: holder.to_path_buf(),
                    pid,
                });
            }
        }
    }
    Ok(())
}

/// Takes the folder's lock and records this process's PID in the lock file; refuses a
/// folder inside one another process holds locked first.
fn lock(out: &Path) -> Result<File, FolderError> {
    refuse_locked_ancestor(out)?;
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
            crate::note!(
                "warning: cannot lock {} ({}): nothing stops a second run from writing there",
                path.display(),
                std::io::Error::from(errno)
            );
        }
        Err(errno) => return Err(error("take the lock of")(errno.into())),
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
        .and_then(|(_, path)| crate::input::read(path).ok())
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
mod tests;
