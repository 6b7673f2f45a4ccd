//! Atomic writes of whole files: every file `sph1d` writes apart from snapshots (which
//! keep their own memory-mapped path, [`crate::snapshot::write`]) goes through
//! [`write_atomically`].
//!
//! The bytes go to a temporary file in the destination's own folder (so the final
//! rename never crosses a file system), named `.NAME.XXXXXX.tmp` after the destination
//! `NAME`; the file is synced and then renamed over the destination. A reader sees
//! either the old file or the complete new one, never a torn one. The temporary file
//! is removed on every failure path (creation, write, sync or rename); only a process
//! killed in the middle of a write leaves it behind. This module depends on nothing
//! else in the crate, so the plotting code, the run loop and the command line can all
//! use it.

use std::fs::File;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// Why a file could not be written; each variant names the destination.
#[derive(Debug, thiserror::Error)]
pub enum AtomicWriteError {
    /// The temporary file could not be created in the destination's folder.
    #[error("cannot create a temporary file in `{}` for `{}`: {source}", folder.display(), path.display())]
    CreateTemporary {
        /// The destination.
        path: PathBuf,
        /// Its folder, where the temporary file goes.
        folder: PathBuf,
        /// The underlying error.
        #[source]
        source: io::Error,
    },
    /// Writing or syncing the temporary file failed.
    #[error("cannot write `{}`: {source}", path.display())]
    Write {
        /// The destination.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: io::Error,
    },
    /// The finished temporary file could not be renamed over the destination.
    #[error("cannot move the finished file to `{}`: {source}", path.display())]
    Persist {
        /// The destination.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: io::Error,
    },
}

impl AtomicWriteError {
    /// The destination that could not be written.
    pub fn path(&self) -> &Path {
        match self {
            Self::CreateTemporary { path, .. }
            | Self::Write { path, .. }
            | Self::Persist { path, .. } => path,
        }
    }
}

/// Writes `bytes` to `path` atomically, replacing the file if it exists.
///
/// File permissions are those of a newly created file (`0o666` less the umask on Unix),
/// as `std::fs::write` gives a new file.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), AtomicWriteError> {
    write_atomically_with(path, |file| file.write_all(bytes))
}

/// Writes `path` atomically with `fill`, which gets the open temporary file.
fn write_atomically_with(
    path: &Path,
    fill: impl FnOnce(&mut File) -> io::Result<()>,
) -> Result<(), AtomicWriteError> {
    let folder = match path.parent() {
        Some(folder) if !folder.as_os_str().is_empty() => folder.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .map(|name| name.to_string_lossy().into_owned())
        .unwrap_or_default();
    let prefix = format!(".{name}.");
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    // Dropping `temporary` on any early return below deletes the file.
    let mut temporary =
        builder
            .tempfile_in(&folder)
            .map_err(|source| AtomicWriteError::CreateTemporary {
                path: path.to_path_buf(),
                folder: folder.clone(),
                source,
            })?;
    let write_error = |source| AtomicWriteError::Write {
        path: path.to_path_buf(),
        source,
    };
    fill(temporary.as_file_mut()).map_err(write_error)?;
    temporary.as_file().sync_all().map_err(write_error)?;
    // On failure the error carries the temporary file back; dropping it deletes it.
    temporary
        .persist(path)
        .map_err(|error| AtomicWriteError::Persist {
            path: path.to_path_buf(),
            source: error.error,
        })?;
    // Make the rename itself durable where the file system allows opening a folder.
    if let Ok(folder) = File::open(&folder) {
        let _ = folder.sync_all();
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Names in `folder`, sorted.
    fn names(folder: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(folder)
            .unwrap()
            .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn writes_the_bytes() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("summary.json");
        write_atomically(&path, b"{\"steps\": 3}\n").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"{\"steps\": 3}\n");
        assert_eq!(names(dir.path()), ["summary.json"]);
    }

    #[cfg(unix)]
    #[test]
    fn permissions_are_those_of_a_new_file() {
        use std::os::unix::fs::PermissionsExt as _;
        let dir = tempfile::tempdir().unwrap();
        let ours = dir.path().join("ours");
        let plain = dir.path().join("plain");
        write_atomically(&ours, b"x").unwrap();
        std::fs::write(&plain, b"x").unwrap();
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode();
        assert_eq!(mode(&ours), mode(&plain));
    }

    #[test]
    fn replaces_an_existing_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sweep.csv");
        std::fs::write(&path, "a much longer old content that must disappear\n").unwrap();
        write_atomically(&path, b"new\n").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new\n");
        assert_eq!(names(dir.path()), ["sweep.csv"]);
    }

    #[test]
    fn failed_write_leaves_no_temporary_and_the_old_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("l1.json");
        std::fs::write(&path, "old").unwrap();
        let error = write_atomically_with(&path, |file| {
            file.write_all(b"half")?;
            Err(io::Error::other("disk full"))
        })
        .unwrap_err();
        assert!(matches!(error, AtomicWriteError::Write { .. }), "{error}");
        assert!(error.to_string().contains("l1.json"), "{error}");
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        assert_eq!(names(dir.path()), ["l1.json"]);
    }

    #[test]
    fn failed_persist_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        // The destination is an existing (non-empty) folder: the rename must fail.
        let path = dir.path().join("figure.png");
        std::fs::create_dir(&path).unwrap();
        std::fs::write(path.join("inside"), "x").unwrap();
        let error = write_atomically(&path, b"png").unwrap_err();
        assert!(matches!(error, AtomicWriteError::Persist { .. }), "{error}");
        assert!(error.to_string().contains("figure.png"), "{error}");
        assert_eq!(error.path(), path);
        assert_eq!(names(dir.path()), ["figure.png"]);
        assert!(path.is_dir());
    }

    #[test]
    fn missing_folder_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("no_such_folder").join("exact.csv");
        let error = write_atomically(&path, b"x").unwrap_err();
        assert!(
            matches!(error, AtomicWriteError::CreateTemporary { .. }),
            "{error}"
        );
        assert!(error.to_string().contains("no_such_folder"), "{error}");
        assert_eq!(names(dir.path()), Vec::<String>::new());
    }
}
