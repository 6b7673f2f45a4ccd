//! Snapshots: one NPY file holding a single record whose fields are the SoA columns.
//!
//! Layout (NPY format 1.0, little-endian): the 6-byte magic `\x93NUMPY`, version
//! `1 0`, a `u16` header length, and a Python-literal header
//! `{'descr': [...], 'fortran_order': False, 'shape': (), }` padded with spaces to a
//! multiple of 64 bytes; then one packed record of
//! - scalars `time` (`<f8`), `step` (`<u8`), `gamma` (`<f8`), `length` (`<f8`);
//! - `<f8` arrays of length $N$: `x v u m rho p c h a dudt vsig`, then `alpha` (the
//!   per-particle viscosity coefficient $\alpha_i$) only when the scene uses a viscosity
//!   switch, so a scene without one writes exactly the layout it always had;
//! - `<u4` arrays of length $N$: `id neighbors`;
//! - `scene`: the scene's TOML text as bytes (`|S<n>`), so a snapshot is self-contained;
//! - `crc32` (`<u4` array of $K$): the CRC-32 of each field above, in order ($K = 18$,
//!   19 with `alpha`). numpy refuses extra keys in the header dictionary, so the
//!   checksums are a field: numpy still loads and re-saves the file byte for byte.
//!
//! Every `f8` column starts on an 8-byte boundary, so the columns are written through
//! memory maps (windows of the file, each unmapped once filled) and read straight into
//! the particle columns, with `bytemuck` casts of whole slices. numpy reads it with no
//! project code: `s = np.load(path, mmap_mode="r"); s["x"], float(s["time"])`.
//!
//! Writes are atomic ([`crate::atomic::AtomicFile`], the one temporary, sync and
//! rename path of every file sph1d writes): the file is built under a temporary name
//! in the same folder, its bytes reserved on disk before it is mapped (so a full disk is an error, not a
//! `SIGBUS`), unmapped and fsynced, then renamed; every failure removes the temporary
//! file. The destination must be a regular file or a missing name (a symbolic link is
//! written through): [`crate::atomic::destination`]. Reads check magic, version,
//! header, field set (any layout) and file length before reading any column, then every
//! field against its CRC-32 ([`SnapshotError::Checksum`] names the first that
//! differs). A file written before the checksums (no `crc32` field) reads as before,
//! with a warning on stderr.
//!
//! The header format is in `layout`; this module writes and reads the files, and
//! `record` reads a starting state from any single-record NPY file ([`read_initial`]).

mod layout;
mod record;

use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};

use memmap2::{MmapMut, MmapOptions};

use crate::atomic::{AtomicFile, AtomicWriteError, DestinationError};
use crate::particles::Particles;

#[cfg(target_endian = "big")]
compile_error!("snapshots are written as little-endian memory images");

pub use layout::{file_bytes, ALPHA_FIELD_NAME, CHECKSUM_FIELD_NAME};
use layout::{header, parse_header, record_bytes, scene_field_bytes, Layout, MAGIC, PREAMBLE};
pub use record::{read_initial, InitialColumns, InitialError, Requirement};

/// Why a snapshot could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum SnapshotError {
    /// The destination is not a file that may be replaced (a folder, a device, a FIFO,
    /// a socket); nothing was written.
    #[error(transparent)]
    Refused(#[from] DestinationError),
    /// The temporary file could not be created, synced or renamed into place; nothing
    /// was replaced.
    #[error(transparent)]
    Write(AtomicWriteError),
    /// The file system has no room for the snapshot; nothing was written.
    #[error("{path}: cannot reserve {bytes} bytes ({:.1} MB) for the snapshot", *bytes as f64 / 1e6)]
    Reserve {
        /// The snapshot that was to be written.
        path: PathBuf,
        /// Its size.
        bytes: u64,
        /// The I/O error (`ENOSPC` on a full disk, `EDQUOT` over a quota).
        source: std::io::Error,
    },
    /// A file system operation failed.
    #[error("{path}: cannot {action}")]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// What was being done.
        action: &'static str,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A field's bytes do not match the CRC-32 stored for it: the file is damaged.
    #[error(
        "{}: the `{field}` field does not match its CRC-32 checksum: the file is damaged",
        path.display()
    )]
    Checksum {
        /// The file concerned.
        path: PathBuf,
        /// The field whose bytes changed.
        field: String,
    },
    /// The file is not a complete sph1d snapshot.
    #[error("{path}: not a valid sph1d snapshot: {reason}")]
    Invalid {
        /// The file concerned.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
}

/// Run-level values stored beside the particle columns.
#[derive(Clone, Debug, PartialEq)]
pub struct SnapshotMeta {
    /// Simulation time.
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// Adiabatic index.
    pub gamma: f64,
    /// Domain length.
    pub length: f64,
    /// The scene's TOML text.
    pub scene: String,
}

/// A snapshot read back: its run-level values and the particle state.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// Run-level values.
    pub meta: SnapshotMeta,
    /// Every particle field.
    pub particles: Particles,
}

impl From<AtomicWriteError> for SnapshotError {
    fn from(error: AtomicWriteError) -> Self {
        match error {
            AtomicWriteError::Refused(refusal) => SnapshotError::Refused(refusal),
            other => SnapshotError::Write(other),
        }
    }
}

fn io<'a>(
    path: &'a Path,
    action: &'static str,
) -> impl FnOnce(std::io::Error) -> SnapshotError + 'a {
    move |source| SnapshotError::Io {
        path: path.to_path_buf(),
        action,
        source,
    }
}

/// Bytes of the file mapped at once while a snapshot is written (64 MiB; 64 KiB in the
/// unit tests, so that they cross windows): each window is unmapped once filled, which
/// hands its pages to the page cache, so a large snapshot never adds more than this to
/// the resident set.
const WINDOW: usize = if cfg!(test) { 1 << 16 } else { 1 << 26 };

/// Maps `len` bytes of `file` from `offset`, to be written.
fn map_window(file: &File, offset: u64, len: usize) -> std::io::Result<MmapMut> {
    // SAFETY: `file` is the private temporary file of an atomic write (a random name
    // that no other process opens), its space reserved on disk up to the snapshot's
    // size, which every window lies within; nothing resizes it while the map lives.
    unsafe { MmapOptions::new().offset(offset).len(len).map_mut(file) }
}

/// Copies `bytes` into `file` from `offset` through memory maps of at most [`WINDOW`]
/// bytes.
fn write_mapped(file: &File, offset: usize, bytes: &[u8]) -> std::io::Result<()> {
    for (k, piece) in bytes.chunks(WINDOW).enumerate() {
        let mut map = map_window(file, (offset + k * WINDOW) as u64, piece.len())?;
        map.copy_from_slice(piece);
    }
    Ok(())
}

/// Reserves `bytes` for `file` on disk, so that writing through the memory map can
/// never meet a full disk: there a store into a page without a block is `SIGBUS`, not
/// an error. Where the file system cannot preallocate (`EOPNOTSUPP`), the file is only
/// sized, as before.
fn reserve_space(file: &File, bytes: u64) -> std::io::Result<()> {
    use rustix::fs::FallocateFlags;
    match rustix::fs::fallocate(file, FallocateFlags::empty(), 0, bytes) {
        Ok(()) => Ok(()),
        Err(rustix::io::Errno::OPNOTSUPP | rustix::io::Errno::NOSYS) => file.set_len(bytes),
        Err(errno) => Err(errno.into()),
    }
}

/// Writes a snapshot atomically ([`AtomicFile`]): to a temporary file in the same
/// folder, with its space reserved on disk first, written through memory maps, unmapped
/// and fsynced, then renamed over `path`. Returns the
/// file's size in bytes. The `alpha` column is written when
/// `particles.viscosity_alpha` is not empty. A symbolic link `path` is written through
/// (its target is replaced); a folder, device, FIFO or socket is refused
/// ([`crate::atomic::destination`]). On every error the temporary file is removed and an
/// earlier file at `path` is left as it was.
pub fn write(
    path: &Path,
    meta: &SnapshotMeta,
    particles: &Particles,
) -> Result<usize, SnapshotError> {
    write_reserving(path, meta, particles, reserve_space)
}

/// [`write`] with the space reservation given, so tests can make it fail.
fn write_reserving(
    path: &Path,
    meta: &SnapshotMeta,
    particles: &Particles,
    reserve: impl FnOnce(&File, u64) -> std::io::Result<()>,
) -> Result<usize, SnapshotError> {
    let n = particles.len();
    let alpha = &particles.viscosity_alpha;
    let with_alpha = !alpha.is_empty();
    if with_alpha && alpha.len() != n {
        return Err(SnapshotError::Invalid {
            path: path.to_path_buf(),
            reason: format!(
                "{} for {}",
                crate::counted(alpha.len(), "alpha value"),
                crate::counted(n, "particle")
            ),
        });
    }
    let mut out = AtomicFile::create(path)?;
    let path = &out.path().to_path_buf();
    let scene_bytes = scene_field_bytes(meta.scene.len());
    let header = header(n, scene_bytes, with_alpha);
    let total = file_bytes(n, meta.scene.len(), with_alpha);
    reserve(out.file(), total as u64).map_err(|source| SnapshotError::Reserve {
        path: path.to_path_buf(),
        bytes: total as u64,
        source,
    })?;
    let file = out.file_mut();
    let mut cursor = 0;
    let mut checksums = Vec::with_capacity(layout::checksummed_field_names(with_alpha).len());
    // Copies `bytes` into the file; a field's bytes also get their CRC-32.
    let mut put = |bytes: &[u8], field: bool| -> std::io::Result<()> {
        if field {
            checksums.push(crc32fast::hash(bytes));
        }
        write_mapped(file, cursor, bytes)?;
        cursor += bytes.len();
        Ok(())
    };
    let mut fill = || -> std::io::Result<()> {
        put(MAGIC, false)?;
        put(&[1, 0], false)?;
        put(&(header.len() as u16).to_le_bytes(), false)?;
        put(header.as_bytes(), false)?;
        put(&meta.time.to_le_bytes(), true)?;
        put(&meta.step.to_le_bytes(), true)?;
        put(&meta.gamma.to_le_bytes(), true)?;
        put(&meta.length.to_le_bytes(), true)?;
        for column in particles.float_fields() {
            put(bytemuck::cast_slice(column), true)?;
        }
        if with_alpha {
            put(bytemuck::cast_slice(alpha), true)?;
        }
        put(bytemuck::cast_slice(&particles.id), true)?;
        put(bytemuck::cast_slice(&particles.interacting_pairs), true)?;
        let mut scene = meta.scene.as_bytes().to_vec();
        scene.resize(scene_bytes, 0);
        put(&scene, true)
    };
    fill().map_err(io(path, "write"))?;
    write_mapped(file, cursor, bytemuck::cast_slice(&checksums)).map_err(io(path, "write"))?;
    // Unmapped before the fsync (each window as it was filled), not flushed through the
    // map with msync: unmapping hands the dirty pages to the page cache, which the fsync
    // writes out, and a page cleaned while still mapped costs a TLB shootdown on every
    // core running the simulation.
    out.persist()?;
    Ok(total)
}

/// A snapshot file opened, its header parsed and its length checked against it.
struct Opened {
    file: File,
    /// Offset of the record.
    data: usize,
    layout: Layout,
}

/// Opens `path` and checks magic, version, header and length.
fn open_checked(path: &Path) -> Result<Opened, SnapshotError> {
    let invalid = |reason: String| SnapshotError::Invalid {
        path: path.to_path_buf(),
        reason,
    };
    let mut file = File::open(path).map_err(io(path, "open"))?;
    let file_len = file.metadata().map_err(io(path, "stat"))?.len() as usize;
    let mut preamble = [0u8; PREAMBLE];
    if file_len < PREAMBLE {
        return Err(invalid(format!(
            "{} is too short for an NPY file",
            crate::counted(file_len, "byte")
        )));
    }
    file.read_exact(&mut preamble).map_err(io(path, "read"))?;
    if &preamble[..6] != MAGIC {
        return Err(invalid("no NPY magic (not a .npy file)".to_string()));
    }
    if preamble[6..8] != [1, 0] {
        return Err(invalid(format!(
            "NPY version {}.{}, expected 1.0",
            preamble[6], preamble[7]
        )));
    }
    let header_len = u16::from_le_bytes([preamble[8], preamble[9]]) as usize;
    if PREAMBLE + header_len > file_len {
        return Err(invalid(format!(
            "header of {header_len} bytes runs past the end of the {file_len}-byte file"
        )));
    }
    let mut header_bytes = vec![0u8; header_len];
    file.read_exact(&mut header_bytes)
        .map_err(io(path, "read"))?;
    let text = std::str::from_utf8(&header_bytes)
        .map_err(|_| invalid("header is not text".to_string()))?;
    let layout = parse_header(text).map_err(invalid)?;
    let Layout {
        n,
        scene_bytes,
        with_alpha,
        with_checksums,
    } = layout;
    let expected_len = record_bytes(n, scene_bytes, with_alpha, with_checksums)
        .and_then(|record| record.checked_add(PREAMBLE + header_len))
        .ok_or_else(|| {
            invalid(format!(
                "header describes N = {n} particles and a {scene_bytes}-byte scene, \
                 more than any file can hold"
            ))
        })?;
    if file_len != expected_len {
        return Err(invalid(format!(
            "file is {}, but its header describes {expected_len} (truncated or damaged)",
            crate::counted(file_len, "byte")
        )));
    }
    Ok(Opened {
        file,
        data: PREAMBLE + header_len,
        layout,
    })
}

/// The scene text stored in a snapshot, read without the columns (and without checking
/// their checksums): what a run folder's earlier run was.
pub fn read_scene(path: &Path) -> Result<String, SnapshotError> {
    use std::io::{Seek, SeekFrom};
    let Opened {
        mut file,
        data,
        layout,
    } = open_checked(path)?;
    let Layout {
        n,
        scene_bytes,
        with_alpha,
        ..
    } = layout;
    let before_scene = record_bytes(n, 0, with_alpha, false).unwrap_or(usize::MAX);
    file.seek(SeekFrom::Start((data + before_scene) as u64))
        .map_err(io(path, "seek"))?;
    let mut raw = vec![0u8; scene_bytes];
    file.read_exact(&mut raw).map_err(io(path, "read"))?;
    scene_text(path, &raw)
}

/// The time and the scene text stored in a snapshot, read without the columns (and
/// without checking their checksums): where an earlier run's snapshot lies in its run.
pub fn read_time_and_scene(path: &Path) -> Result<(f64, String), SnapshotError> {
    use std::io::{Seek, SeekFrom};
    let scene = read_scene(path)?;
    let Opened { mut file, data, .. } = open_checked(path)?;
    file.seek(SeekFrom::Start(data as u64))
        .map_err(io(path, "seek"))?;
    let mut raw = [0u8; 8];
    file.read_exact(&mut raw).map_err(io(path, "read"))?;
    Ok((f64::from_le_bytes(raw), scene))
}

/// The scene text of a `scene` field's bytes (NUL-padded UTF-8).
fn scene_text(path: &Path, raw: &[u8]) -> Result<String, SnapshotError> {
    let end = raw.iter().position(|&b| b == 0).unwrap_or(raw.len());
    std::str::from_utf8(&raw[..end])
        .map(str::to_string)
        .map_err(|_| SnapshotError::Invalid {
            path: path.to_path_buf(),
            reason: "scene text is not UTF-8".to_string(),
        })
}

/// Reads and validates a snapshot.
pub fn read(path: &Path) -> Result<Snapshot, SnapshotError> {
    use std::io::{Seek, SeekFrom};
    let Opened {
        mut file,
        data,
        layout,
    } = open_checked(path)?;
    file.seek(SeekFrom::Start(data as u64))
        .map_err(io(path, "seek"))?;
    let Layout {
        n,
        scene_bytes,
        with_alpha,
        with_checksums,
    } = layout;
    // Read in order, straight into the (aligned) columns, so the file's own alignment
    // never matters; the length was checked against the header just above.
    let mut reader = std::io::BufReader::new(file);
    let mut computed = Vec::new();
    // The next `bytes.len()` bytes of the record into `bytes`; a field's bytes also get
    // their CRC-32 when the file carries checksums.
    let mut take = |bytes: &mut [u8]| -> Result<(), SnapshotError> {
        reader.read_exact(bytes).map_err(io(path, "read"))?;
        if with_checksums {
            computed.push(crc32fast::hash(bytes));
        }
        Ok(())
    };
    let mut scalar = || -> Result<[u8; 8], SnapshotError> {
        let mut a = [0u8; 8];
        take(&mut a)?;
        Ok(a)
    };
    let time = f64::from_le_bytes(scalar()?);
    let step = u64::from_le_bytes(scalar()?);
    let gamma = f64::from_le_bytes(scalar()?);
    let length = f64::from_le_bytes(scalar()?);
    let mut particles = Particles::default();
    particles.resize(n);
    for column in particles.float_fields_mut() {
        take(bytemuck::cast_slice_mut(column.as_mut_slice()))?;
    }
    if with_alpha {
        particles.viscosity_alpha.resize(n, 0.0);
        take(bytemuck::cast_slice_mut(
            particles.viscosity_alpha.as_mut_slice(),
        ))?;
    }
    for column in [&mut particles.id, &mut particles.interacting_pairs] {
        take(bytemuck::cast_slice_mut(column.as_mut_slice()))?;
    }
    let mut scene_raw = vec![0u8; scene_bytes];
    take(&mut scene_raw)?;
    if with_checksums {
        let mut stored = vec![0u8; 4 * computed.len()];
        reader.read_exact(&mut stored).map_err(io(path, "read"))?;
        let names = layout::checksummed_field_names(with_alpha);
        let mismatch = names
            .iter()
            .zip(&computed)
            .enumerate()
            .find(|(k, (_, &crc))| {
                let word = [0, 1, 2, 3].map(|b| stored[4 * k + b]);
                u32::from_le_bytes(word) != crc
            });
        if let Some((_, (name, _))) = mismatch {
            return Err(SnapshotError::Checksum {
                path: path.to_path_buf(),
                field: name.clone(),
            });
        }
    } else {
        crate::note!(
            "warning: {}: written without checksums (by an sph1d before they were added), \
             so damage to its data cannot be detected",
            path.display()
        );
    }
    let scene = scene_text(path, &scene_raw)?;
    Ok(Snapshot {
        meta: SnapshotMeta {
            time,
            step,
            gamma,
            length,
            scene,
        },
        particles,
    })
}

#[cfg(test)]
mod tests;
