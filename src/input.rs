//! Opening input files: every file `sph1d` reads (scenes, snapshots, initial files,
//! references, shards, summaries) is opened through [`open`], which reads only regular
//! files.
//!
//! A FIFO would block the open and the read until something writes to it, a device such
//! as `/dev/zero` never ends the read, and a file of `/proc` or `/sys` reports a size
//! that is not its length. [`open`] opens without blocking (`O_NONBLOCK`, so a FIFO
//! without a writer opens at once), asks the open file what it is, refuses anything but
//! a regular file outside `/proc` and `/sys` with [`NotRegular`] (an
//! [`io::ErrorKind::InvalidInput`] error), and only then switches the file back to
//! blocking reads. The check is of the file opened, not of its name, so a symbolic link
//! is followed and nothing can swap the file between the check and the read.
//!
//! This module depends on nothing else in the crate but [`crate::atomic::kind_name`].

use std::fs::File;
use std::io::{self, Read as _};
use std::path::Path;

/// An input that is not a regular file.
#[derive(Debug, thiserror::Error)]
#[error("is a {kind}, not a regular file: sph1d reads only regular files")]
pub struct NotRegular {
    /// What it is: `"folder"`, `"FIFO"`, `"character device"`, `"file of /proc"`, ...
    pub kind: &'static str,
}

/// The magic numbers of the file systems whose files are not data: procfs and sysfs.
const PSEUDO_FILE_SYSTEMS: [(i64, &str); 2] =
    [(0x9fa0, "file of /proc"), (0x6265_6572, "file of /sys")];

/// Opens `path` for reading, refusing anything but a regular file ([`NotRegular`], as
/// the source of an [`io::ErrorKind::InvalidInput`] error) without blocking on it.
pub fn open(path: &Path) -> io::Result<File> {
    use std::os::unix::fs::OpenOptionsExt as _;
    let file = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(rustix::fs::OFlags::NONBLOCK.bits() as i32)
        .open(path)?;
    let file_type = file.metadata()?.file_type();
    let kind = if file_type.is_dir() {
        Some("folder")
    } else if !file_type.is_file() {
        Some(crate::atomic::kind_name(file_type))
    } else {
        rustix::fs::fstatfs(&file).ok().and_then(|fs| {
            // `f_type` is `i64` here but narrower on other targets.
            #[allow(clippy::unnecessary_cast)]
            let magic = fs.f_type as i64;
            PSEUDO_FILE_SYSTEMS
                .iter()
                .find(|(known, _)| magic == *known)
                .map(|(_, kind)| *kind)
        })
    };
    if let Some(kind) = kind {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            NotRegular { kind },
        ));
    }
    rustix::fs::fcntl_setfl(&file, rustix::fs::OFlags::empty())?;
    Ok(file)
}

/// The whole of the regular file `path` ([`open`]).
pub fn read(path: &Path) -> io::Result<Vec<u8>> {
    let mut bytes = Vec::new();
    open(path)?.read_to_end(&mut bytes)?;
    Ok(bytes)
}

/// The whole of the regular file `path` ([`open`]) as UTF-8 text.
pub fn read_to_string(path: &Path) -> io::Result<String> {
    let mut text = String::new();
    open(path)?.read_to_string(&mut text)?;
    Ok(text)
}

/// Whether `error` is [`open`]'s refusal of a file that is not regular.
pub fn is_not_regular(error: &io::Error) -> bool {
    error
        .get_ref()
        .is_some_and(|inner| inner.downcast_ref::<NotRegular>().is_some())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_regular_files_are_read() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("scene.toml");
        std::fs::write(&file, "name = \"x\"\n").unwrap();
        assert_eq!(read_to_string(&file).unwrap(), "name = \"x\"\n");
        let fifo = dir.path().join("fifo.npy");
        rustix::fs::mkfifoat(
            rustix::fs::CWD,
            &fifo,
            rustix::fs::Mode::RUSR | rustix::fs::Mode::WUSR,
        )
        .unwrap();
        for (path, kind) in [
            (fifo.as_path(), "FIFO"),
            (dir.path(), "folder"),
            (Path::new("/dev/zero"), "character device"),
            (Path::new("/proc/self/status"), "file of /proc"),
        ] {
            let error = read(path).unwrap_err();
            assert!(is_not_regular(&error), "{}: {error}", path.display());
            assert!(error.to_string().contains(kind), "{error}");
        }
    }
}
