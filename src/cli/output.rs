//! Where the output file of `exact`, `compare` and `plot` may go ([`Output::check`]),
//! before anything is written:
//!
//! - **Streams.** `-` is standard output. A name that is, or links to, a stream of this
//!   process (`/dev/stdout`, `/dev/stderr`, `/dev/fd/N`, `/proc/self/fd/N`) is written
//!   straight to that descriptor, so a pipe gets the bytes and a shell's `>> FILE` keeps
//!   what the file held; no temporary file is renamed over the stream's target.
//! - **Its kind of file.** A `.npy` name is a snapshot's: a PNG figure or a JSON report
//!   under one is refused, and an NPY file under a `.csv`, `.json` or `.png` name.
//! - **Not an input.** An output that is one of the files the command reads (the same
//!   file, through links or hard links too) is refused.
//! - **Not a run's.** In a run folder ([`folder::is_run_folder`]), a name the run owns
//!   ([`folder::owns`]: a snapshot, `summary.json`, ...) is refused, and so is any name in
//!   a folder whose lock a running sph1d holds ([`folder::holder`]), unless `--overwrite`.
//!   A snapshot's own products (`snapshot_NNNN.png` of `plot`, `snapshot_NNNN.l1.json`
//!   of `compare`) are what a run folder holds them under, and are written.
//!
//! Every refusal is bad input (exit 2). Folders, devices, FIFOs and sockets are refused
//! by the atomic write itself ([`crate::atomic::destination`]).

use std::path::{Path, PathBuf};

use super::{BadInput, WriteFailure};
use crate::run::folder;

/// Symbolic links followed from one name at most, as [`crate::atomic`] does.
const MAX_LINKS: usize = 40;

/// What a command writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// A snapshot-format NPY file.
    Npy,
    /// CSV text.
    Csv,
    /// A JSON report.
    Json,
    /// A PNG figure.
    Png,
}

impl Format {
    /// The kind of file, for messages.
    fn name(self) -> &'static str {
        match self {
            Format::Npy => "an NPY file",
            Format::Csv => "a CSV file",
            Format::Json => "a JSON report",
            Format::Png => "a PNG figure",
        }
    }

    /// Its usual extension.
    fn extension(self) -> &'static str {
        match self {
            Format::Npy => "npy",
            Format::Csv => "csv",
            Format::Json => "json",
            Format::Png => "png",
        }
    }
}

/// What a command asks to write.
#[derive(Clone, Copy, Debug)]
pub struct Request<'a> {
    /// The output path as given (`-` for standard output).
    pub path: &'a Path,
    /// What is written.
    pub format: Format,
    /// The files the command reads.
    pub inputs: &'a [&'a Path],
    /// The name under which the output is the input snapshot's own product (its
    /// `.png`, its `.l1.json`), written even in a run folder.
    pub product: Option<&'a Path>,
    /// `--overwrite`: write a run folder's name, or into a locked folder.
    pub overwrite: bool,
}

/// Where the output goes.
#[derive(Debug)]
pub enum Output {
    /// A file, written atomically.
    File(PathBuf),
    /// An open stream of this process: its descriptor and the name given.
    Stream {
        /// The file descriptor (1 standard output, 2 standard error, ...).
        descriptor: i32,
        /// What it is called in messages.
        shown: PathBuf,
    },
}

impl Output {
    /// Where `request`'s output may go, or why it may not (see the module
    /// documentation).
    pub fn check(request: Request<'_>) -> anyhow::Result<Output> {
        let path = request.path;
        if path.as_os_str() == "-" {
            return Ok(Output::Stream {
                descriptor: 1,
                shown: PathBuf::from("standard output"),
            });
        }
        if let Some(descriptor) = stream_descriptor(path) {
            return Ok(Output::Stream {
                descriptor,
                shown: path.to_path_buf(),
            });
        }
        check_extension(path, request.format)?;
        // A name that cannot be inspected (under a regular file) fails when written: exit 1.
        let destination = match crate::atomic::destination(path) {
            Ok(destination) => destination,
            Err(refusal) if refusal.is_refusal() => return Err(refusal.into()),
            Err(_) => path.to_path_buf(),
        };
        if let Some(input) = request
            .inputs
            .iter()
            .find(|input| folder::same_file(&destination, input))
        {
            return Err(BadInput(format!(
                "{}: this output is the input {}: an output never replaces what the command \
                 reads; give another name",
                path.display(),
                input.display()
            ))
            .into());
        }
        let own_product = request
            .product
            .is_some_and(|product| same_place(&destination, product));
        if !request.overwrite && !own_product {
            refuse_run_folder(path, &destination)?;
        }
        Ok(Output::File(path.to_path_buf()))
    }

    /// The output's name in messages (`wrote NAME`).
    pub fn shown(&self) -> &Path {
        match self {
            Output::File(path) => path,
            Output::Stream { shown, .. } => shown,
        }
    }

    /// Writes the output with `write`, which gets the path to write: the file itself,
    /// or for a stream a file in a temporary folder, whose bytes then go to the stream.
    pub fn write(&self, write: impl FnOnce(&Path) -> anyhow::Result<()>) -> anyhow::Result<()> {
        let (descriptor, shown) = match self {
            Output::File(path) => return write(path),
            Output::Stream { descriptor, shown } => (*descriptor, shown),
        };
        let folder = tempfile::tempdir().map_err(|e| WriteFailure::new(shown, e))?;
        let staged = folder.path().join("output");
        write(&staged)?;
        let bytes = std::fs::read(&staged).map_err(|e| WriteFailure::new(shown, e))?;
        to_descriptor(descriptor, &bytes).map_err(|e| WriteFailure::new(shown, e).into())
    }
}

/// Writes `bytes` to the open descriptor `descriptor`; a closed pipe is no failure.
fn to_descriptor(descriptor: i32, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write as _;
    use std::os::fd::BorrowedFd;
    if descriptor == 1 {
        // Through the process's own standard output, after what `say!` printed there.
        let mut stdout = std::io::stdout().lock();
        stdout.flush()?;
    }
    // SAFETY: the descriptor was found open in /proc/self/fd (or is a standard stream)
    // and is only borrowed for the `dup`.
    let borrowed = unsafe { BorrowedFd::borrow_raw(descriptor) };
    let owned = rustix::io::dup(borrowed)?;
    let mut file = std::fs::File::from(owned);
    match file.write_all(bytes).and_then(|()| file.flush()) {
        Err(error) if error.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => other,
    }
}

/// The descriptor of this process that `path` names, through links: `/dev/stdout`,
/// `/dev/stderr`, `/dev/stdin`, `/dev/fd/N`, `/proc/self/fd/N`, `/proc/thread-self/fd/N`
/// or `/proc/PID/fd/N` of this process.
fn stream_descriptor(path: &Path) -> Option<i32> {
    let mut current = path.to_path_buf();
    for _ in 0..=MAX_LINKS {
        if let Some(descriptor) = descriptor_of(&current) {
            return Some(descriptor);
        }
        let target = std::fs::read_link(&current).ok()?;
        current = match current.parent() {
            Some(folder) if target.is_relative() => folder.join(target),
            _ => target,
        };
    }
    None
}

/// The descriptor `path` names by its text, if it names one of this process's.
fn descriptor_of(path: &Path) -> Option<i32> {
    let text = path.to_str()?;
    match text {
        "/dev/stdin" => return Some(0),
        "/dev/stdout" => return Some(1),
        "/dev/stderr" => return Some(2),
        _ => {}
    }
    let pid = std::process::id().to_string();
    let number = ["/dev/fd/", "/proc/self/fd/", "/proc/thread-self/fd/"]
        .iter()
        .find_map(|prefix| text.strip_prefix(prefix))
        .or_else(|| {
            text.strip_prefix("/proc/")?
                .strip_prefix(pid.as_str())?
                .strip_prefix("/fd/")
        })?;
    number.parse().ok()
}

/// Refuses a name of another kind of file than `format`: a `.npy` name for anything
/// but NPY, a `.csv`, `.json` or `.png` name for NPY.
fn check_extension(path: &Path, format: Format) -> anyhow::Result<()> {
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let Some(extension) = extension else {
        return Ok(());
    };
    let wrong = match format {
        Format::Npy => ["csv", "json", "png"].contains(&extension.as_str()),
        _ => extension == "npy",
    };
    if !wrong {
        return Ok(());
    }
    let hint = match (format, extension.as_str()) {
        (Format::Npy, "csv") => " (or write CSV with --csv)",
        (_, "npy") => " (a .npy name is a snapshot's)",
        _ => "",
    };
    Err(BadInput(format!(
        "{}: a .{extension} name for {}: give it a .{} name{hint}",
        path.display(),
        format.name(),
        format.extension()
    ))
    .into())
}

/// Whether `a` and `b` are the same name in the same folder.
fn same_place(a: &Path, b: &Path) -> bool {
    let folder = |p: &Path| match p.parent() {
        Some(folder) if !folder.as_os_str().is_empty() => folder.to_path_buf(),
        _ => PathBuf::from("."),
    };
    a.file_name() == b.file_name() && folder::same_file(&folder(a), &folder(b))
}

/// Refuses `destination` (the file `path` names) in a folder a running sph1d has
/// locked, or when it is a name a run folder owns.
fn refuse_run_folder(path: &Path, destination: &Path) -> anyhow::Result<()> {
    let dir = match destination.parent() {
        Some(folder) if !folder.as_os_str().is_empty() => folder.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if let Some(pid) = folder::holder(&dir) {
        let process = pid.map_or("process unknown".to_string(), |pid| {
            format!("process {pid}")
        });
        return Err(BadInput(format!(
            "{}: {} is in use by a running sph1d ({process}): wait for it to finish, give \
             another name, or --overwrite to write there anyway",
            path.display(),
            dir.display()
        ))
        .into());
    }
    let name = destination.file_name().and_then(|n| n.to_str());
    if name.is_some_and(folder::owns) && folder::is_run_folder(&dir) {
        return Err(BadInput(format!(
            "{}: {} is a run folder, and this is a name its run owns: give another name, or \
             --overwrite to replace it",
            path.display(),
            dir.display()
        ))
        .into());
    }
    Ok(())
}
