//! Atomic writes of whole files: every file `sph1d` writes goes through [`AtomicFile`]:
//! whole byte strings through [`write_atomically`], snapshots through their memory map
//! ([`crate::snapshot::write`]).
//!
//! The bytes go to a temporary file in the destination's own folder (so the final
//! rename never crosses a file system), named `.NAME.XXXXXX.tmp` after the destination
//! `NAME`; the file is synced and then renamed over the destination. A reader sees
//! either the old file or the complete new one, never a torn one. The temporary file
//! is removed on every failure path (creation, write, sync or rename); only a process
//! killed in the middle of a write leaves it behind.
//!
//! A rename replaces whatever has the destination's name, so [`destination`] first says
//! what is to be replaced: a missing name or a regular file is written as given; a
//! symbolic link is followed (link after link) and its final target is written, so
//! the link stays and the file it names gets the new bytes; a folder, a device
//! (`/dev/full`), a FIFO or a socket is refused with [`DestinationError`], which the
//! command line reports as bad input (exit 2). Snapshots go through the same check.
//!
//! This module depends on nothing else in the crate, so the plotting code, the
//! snapshot writer, the run loop and the command line can all use it.

use std::fs::File;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// Symbolic links followed from one name at most (as Linux's own limit, `ELOOP`).
const MAX_LINKS: usize = 40;

/// Why a destination is refused before anything is written.
#[derive(Debug, thiserror::Error)]
pub enum DestinationError {
    /// The destination is a folder.
    #[error("`{}` is a folder, not a file: give a file name", path.display())]
    Folder {
        /// The destination (after following links).
        path: PathBuf,
    },
    /// The destination is a device, a FIFO or a socket: renaming over it would replace
    /// the node with a regular file.
    #[error("`{}` is a {kind}, not a regular file: sph1d writes only regular files", path.display())]
    NotRegular {
        /// The destination (after following links).
        path: PathBuf,
        /// What it is: `"character device"`, `"block device"`, `"FIFO"`, `"socket"`.
        kind: &'static str,
    },
    /// The destination's type cannot be found out (no permission, a loop of links).
    #[error("cannot inspect `{}`", path.display())]
    Inspect {
        /// The name being inspected.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: io::Error,
    },
}

impl DestinationError {
    /// Whether the destination was refused for what it is (a folder, a device, a FIFO, a
    /// socket: bad input), rather than because it could not be inspected.
    pub fn is_refusal(&self) -> bool {
        !matches!(self, Self::Inspect { .. })
    }

    /// The destination concerned.
    pub fn path(&self) -> &Path {
        match self {
            Self::Folder { path } | Self::NotRegular { path, .. } | Self::Inspect { path, .. } => {
                path
            }
        }
    }
}

/// What a file type is, for a message.
pub fn kind_name(file_type: std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt as _;
        if file_type.is_char_device() {
            return "character device";
        }
        if file_type.is_block_device() {
            return "block device";
        }
        if file_type.is_fifo() {
            return "FIFO";
        }
        if file_type.is_socket() {
            return "socket";
        }
    }
    let _ = file_type;
    "special file"
}

/// The file a write to `path` must replace: `path` itself when it does not exist or is
/// a regular file, the final target when it is a symbolic link (a dangling link gives
/// the missing file it names). Refuses folders, devices, FIFOs and sockets.
pub fn destination(path: &Path) -> Result<PathBuf, DestinationError> {
    let mut current = path.to_path_buf();
    for _ in 0..=MAX_LINKS {
        let metadata = match std::fs::symlink_metadata(&current) {
            Ok(metadata) => metadata,
            Err(error) if error.kind() == io::ErrorKind::NotFound => return Ok(current),
            Err(source) => {
                return Err(DestinationError::Inspect {
                    path: current,
                    source,
                })
            }
        };
        let file_type = metadata.file_type();
        if file_type.is_file() {
            return Ok(current);
        }
        if file_type.is_dir() {
            return Err(DestinationError::Folder { path: current });
        }
        if !file_type.is_symlink() {
            return Err(DestinationError::NotRegular {
                path: current,
                kind: kind_name(file_type),
            });
        }
        let target = std::fs::read_link(&current).map_err(|source| DestinationError::Inspect {
            path: current.clone(),
            source,
        })?;
        current = match current.parent() {
            Some(folder) if target.is_relative() => folder.join(target),
            _ => target,
        };
    }
    Err(DestinationError::Inspect {
        path: path.to_path_buf(),
        source: io::Error::other(format!("more than {MAX_LINKS} symbolic links")),
    })
}

/// Why a file could not be written; each variant names the destination (the I/O error
/// is its `source`, which the command line prints after it).
#[derive(Debug, thiserror::Error)]
pub enum AtomicWriteError {
    /// The destination is not a file that may be replaced; nothing was written.
    #[error(transparent)]
    Refused(#[from] DestinationError),
    /// The temporary file could not be created in the destination's folder.
    #[error("cannot create a temporary file in `{}` for `{}`", folder.display(), path.display())]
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
    #[error("cannot write `{}`", path.display())]
    Write {
        /// The destination.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: io::Error,
    },
    /// The finished temporary file could not be renamed over the destination.
    #[error("cannot move the finished file to `{}`", path.display())]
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
            Self::Refused(refusal) => refusal.path(),
            Self::CreateTemporary { path, .. }
            | Self::Write { path, .. }
            | Self::Persist { path, .. } => path,
        }
    }
}

/// The system's error inside `tempfile`'s, which appends the random temporary name
/// (`… at path "…/.NAME.XXXXXX.tmp"`): the name tells the user nothing the message's
/// folder does not. `tempfile` keeps the system's error private, so its text is cut
/// before the suffix; the kind is kept.
fn without_temporary_path(error: io::Error) -> io::Error {
    if error.get_ref().is_none() {
        return error;
    }
    let text = error.to_string();
    match text.rsplit_once(" at path ") {
        Some((cause, _)) => io::Error::new(error.kind(), cause.to_string()),
        None => error,
    }
}

/// Writes `bytes` to `path` atomically, replacing the file if it exists (through a
/// symbolic link, its target; see [`destination`] for what is refused).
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
    let mut file = AtomicFile::create(path)?;
    fill(file.file_mut()).map_err(|source| AtomicWriteError::Write {
        path: file.path().to_path_buf(),
        source,
    })?;
    file.persist()
}

/// A file being written atomically: a temporary file beside its destination, named
/// `.NAME.XXXXXX.tmp`, that [`AtomicFile::persist`] syncs and renames over the
/// destination. Dropped without `persist` (on any error), it is removed. The one
/// temporary, sync and rename path of every file sph1d writes, snapshots included.
#[derive(Debug)]
pub struct AtomicFile {
    temporary: tempfile::NamedTempFile,
    /// The destination, after following links ([`destination`]).
    path: PathBuf,
    folder: PathBuf,
}

impl AtomicFile {
    /// Creates the temporary file of a write to `path`, checked by [`destination`].
    /// Its permissions are those of a newly created file (`0o666` less the umask on
    /// Unix), as `std::fs::write` gives a new file.
    pub fn create(path: &Path) -> Result<AtomicFile, AtomicWriteError> {
        let path = destination(path)?;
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
        let temporary =
            builder
                .tempfile_in(&folder)
                .map_err(|source| AtomicWriteError::CreateTemporary {
                    path: path.clone(),
                    folder: folder.clone(),
                    source: without_temporary_path(source),
                })?;
        Ok(AtomicFile {
            temporary,
            path,
            folder,
        })
    }

    /// The destination the file will replace (links followed).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The open temporary file.
    pub fn file(&self) -> &File {
        self.temporary.as_file()
    }

    /// The open temporary file, to write to.
    pub fn file_mut(&mut self) -> &mut File {
        self.temporary.as_file_mut()
    }

    /// Syncs the temporary file, renames it over the destination and syncs the folder,
    /// so that the rename itself is durable where the file system allows opening a
    /// folder. On failure the temporary file is removed and the destination is as it was.
    pub fn persist(self) -> Result<(), AtomicWriteError> {
        let AtomicFile {
            temporary,
            path,
            folder,
        } = self;
        temporary
            .as_file()
            .sync_all()
            .map_err(|source| AtomicWriteError::Write {
                path: path.clone(),
                source,
            })?;
        // On failure the error carries the temporary file back; dropping it deletes it.
        temporary
            .persist(&path)
            .map_err(|error| AtomicWriteError::Persist {
                path: path.clone(),
                source: error.error,
            })?;
        if let Ok(folder) = File::open(&folder) {
            let _ = folder.sync_all();
        }
        Ok(())
    }
}

/// Names in `folder`, sorted: what the tests of atomic and snapshot writes compare.
#[cfg(test)]
pub(crate) fn names(folder: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(folder)
        .unwrap()
        .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn a_folder_is_refused_and_nothing_is_left() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("figure.png");
        std::fs::create_dir(&path).unwrap();
        std::fs::write(path.join("inside"), "x").unwrap();
        let error = write_atomically(&path, b"png").unwrap_err();
        assert!(
            matches!(
                error,
                AtomicWriteError::Refused(DestinationError::Folder { .. })
            ),
            "{error}"
        );
        assert!(error.to_string().contains("figure.png"), "{error}");
        assert_eq!(error.path(), path);
        assert_eq!(names(dir.path()), ["figure.png"]);
        assert_eq!(names(&path), ["inside"]);
    }

    #[test]
    fn failed_persist_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("figure.png");
        // The destination turns into a non-empty folder while the bytes are written,
        // after the check of the destination: the rename must fail.
        let error = write_atomically_with(&path, |file| {
            std::fs::create_dir(&path)?;
            std::fs::write(path.join("inside"), "x")?;
            file.write_all(b"png")
        })
        .unwrap_err();
        assert!(matches!(error, AtomicWriteError::Persist { .. }), "{error}");
        assert!(error.to_string().contains("figure.png"), "{error}");
        assert_eq!(names(dir.path()), ["figure.png"]);
        assert!(path.is_dir());
    }

    #[cfg(unix)]
    #[test]
    fn a_symbolic_link_is_written_through() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("real.json");
        std::fs::write(&target, "old").unwrap();
        let link = dir.path().join("link.json");
        std::os::unix::fs::symlink("real.json", &link).unwrap();
        let chained = dir.path().join("chained.json");
        std::os::unix::fs::symlink(&link, &chained).unwrap();
        write_atomically(&chained, b"new").unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert!(std::fs::symlink_metadata(&chained)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
        assert_eq!(
            names(dir.path()),
            ["chained.json", "link.json", "real.json"]
        );
        // A dangling link creates the file it names.
        let dangling = dir.path().join("dangling.json");
        std::os::unix::fs::symlink("made.json", &dangling).unwrap();
        write_atomically(&dangling, b"made").unwrap();
        assert_eq!(
            std::fs::read(dir.path().join("made.json")).unwrap(),
            b"made"
        );
        // A loop of links is refused.
        let (a, b) = (dir.path().join("a"), dir.path().join("b"));
        std::os::unix::fs::symlink("b", &a).unwrap();
        std::os::unix::fs::symlink("a", &b).unwrap();
        let error = write_atomically(&a, b"x").unwrap_err();
        let chain = format!("{:#}", anyhow::Error::from(error));
        assert!(chain.contains("more than 40 symbolic links"), "{chain}");
    }

    #[cfg(unix)]
    #[test]
    fn devices_and_sockets_are_refused_and_stay() {
        use std::os::unix::fs::FileTypeExt as _;
        let full = Path::new("/dev/full");
        if full.exists() {
            let error = write_atomically(full, b"x").unwrap_err();
            assert!(
                error.to_string().contains("/dev/full")
                    && error.to_string().contains("character device"),
                "{error}"
            );
            let metadata = std::fs::symlink_metadata(full).unwrap();
            assert!(metadata.file_type().is_char_device());
        }
        let dir = tempfile::tempdir().unwrap();
        let socket = dir.path().join("figure.png");
        let _listener = std::os::unix::net::UnixListener::bind(&socket).unwrap();
        let link = dir.path().join("link.png");
        std::os::unix::fs::symlink(&socket, &link).unwrap();
        for path in [&socket, &link] {
            let error = write_atomically(path, b"png").unwrap_err();
            assert!(
                matches!(
                    error,
                    AtomicWriteError::Refused(DestinationError::NotRegular { kind: "socket", .. })
                ),
                "{error}"
            );
        }
        assert!(std::fs::symlink_metadata(&socket)
            .unwrap()
            .file_type()
            .is_socket());
        assert_eq!(names(dir.path()), ["figure.png", "link.png"]);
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
