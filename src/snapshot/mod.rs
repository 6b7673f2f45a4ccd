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
//! Every `f8` column starts on an 8-byte boundary, so the columns are written and read
//! through a memory map with `bytemuck` casts of whole slices. numpy reads it with no
//! project code: `s = np.load(path, mmap_mode="r"); s["x"], float(s["time"])`.
//!
//! Writes are atomic: the file is built under a temporary name in the same folder, its
//! bytes reserved on disk before it is mapped (so a full disk is an error, not a
//! `SIGBUS`), unmapped and fsynced, then renamed; every failure removes the temporary
//! file. The destination must be a regular file or a missing name (a symbolic link is
//! written through): [`crate::atomic::destination`]. Reads check magic, version,
//! header, field set (any layout) and file length before mapping anything, then every
//! field against its CRC-32 ([`SnapshotError::Checksum`] names the first that
//! differs). A file written before the checksums (no `crc32` field) reads as before,
//! with a warning on stderr.
//!
//! The header format is in `layout`; this module writes and reads the files.

mod layout;

use std::fs::{File, OpenOptions};
use std::io::Read;
use std::path::{Path, PathBuf};

use memmap2::{Mmap, MmapMut, UncheckedAdvice};

use crate::atomic::{self, DestinationError};
use crate::particles::Particles;

#[cfg(target_endian = "big")]
compile_error!("snapshots are written as little-endian memory images");

pub use layout::{file_bytes, ALPHA_FIELD_NAME, CHECKSUM_FIELD_NAME};
use layout::{header, parse_header, record_bytes, scene_field_bytes, Layout, MAGIC, PREAMBLE};

/// Why a snapshot could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum SnapshotError {
    /// The destination is not a file that may be replaced (a folder, a device, a FIFO,
    /// a socket); nothing was written.
    #[error(transparent)]
    Refused(#[from] DestinationError),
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

/// The temporary name a snapshot is built under: `<path>.tmp`, which never matches
/// `snapshot_*.npy`.
pub fn temporary_path(path: &Path) -> PathBuf {
    let mut temporary = path.as_os_str().to_owned();
    temporary.push(".tmp");
    PathBuf::from(temporary)
}

/// Columns at least this long (bytes) leave the resident set once copied into the map.
const RELEASE_AFTER_WRITE: usize = 1 << 20;

/// The temporary file of a write in progress, removed when dropped unless the write
/// got as far as renaming it into place.
struct Temporary {
    path: PathBuf,
    renamed: bool,
}

impl Drop for Temporary {
    fn drop(&mut self) {
        if !self.renamed {
            let _ = std::fs::remove_file(&self.path);
        }
    }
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

/// Writes a snapshot atomically: to `<path>.tmp` in the same folder, with its space
/// reserved on disk first, unmapped and fsynced, then renamed over `path`. Returns the
/// file's size in bytes. The `alpha` column is written when
/// `particles.viscosity_alpha` is not empty. A symbolic link `path` is written through
/// (its target is replaced); a folder, device, FIFO or socket is refused
/// ([`atomic::destination`]). On every error the temporary file is removed and an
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
            reason: format!("{} alpha values for {n} particles", alpha.len()),
        });
    }
    let path = &atomic::destination(path)?;
    let scene_bytes = scene_field_bytes(meta.scene.len());
    let header = header(n, scene_bytes, with_alpha);
    let total = file_bytes(n, meta.scene.len(), with_alpha);
    let mut temporary = Temporary {
        path: temporary_path(path),
        renamed: false,
    };
    // A temporary left by a killed run is replaced, never written through.
    match std::fs::remove_file(&temporary.path) {
        Ok(()) => {}
        Err(error) if error.kind() == std::io::ErrorKind::NotFound => {}
        Err(error) => return Err(io(&temporary.path, "remove the stale temporary")(error)),
    }
    let file = OpenOptions::new()
        .read(true)
        .write(true)
        .create_new(true)
        .open(&temporary.path)
        .map_err(io(&temporary.path, "create"))?;
    reserve(&file, total as u64).map_err(|source| SnapshotError::Reserve {
        path: path.to_path_buf(),
        bytes: total as u64,
        source,
    })?;
    // SAFETY: the file was just created under a private temporary name and its `total`
    // bytes reserved on disk; no other process maps or resizes it while this map lives.
    let mut map = unsafe { MmapMut::map_mut(&file) }.map_err(io(&temporary.path, "map"))?;
    let mut cursor = 0;
    let mut checksums = Vec::with_capacity(layout::checksummed_field_names(with_alpha).len());
    // Copies `bytes` into the map; a field's bytes also get their CRC-32.
    let mut put = |bytes: &[u8], field: bool| {
        if field {
            checksums.push(crc32fast::hash(bytes));
        }
        map[cursor..cursor + bytes.len()].copy_from_slice(bytes);
        if bytes.len() >= RELEASE_AFTER_WRITE {
            // SAFETY: on a shared file mapping, MADV_DONTNEED only drops this process's
            // page-table entries for the range: the written bytes stay in the page cache
            // and reach the file with the fsync below, and a later access
            // would re-read them from there. It keeps a large snapshot from adding its
            // whole size to the resident set. Advisory: a refusal changes nothing.
            let _ = unsafe {
                map.unchecked_advise_range(UncheckedAdvice::DontNeed, cursor, bytes.len())
            };
        }
        cursor += bytes.len();
    };
    put(MAGIC, false);
    put(&[1, 0], false);
    put(&(header.len() as u16).to_le_bytes(), false);
    put(header.as_bytes(), false);
    put(&meta.time.to_le_bytes(), true);
    put(&meta.step.to_le_bytes(), true);
    put(&meta.gamma.to_le_bytes(), true);
    put(&meta.length.to_le_bytes(), true);
    for column in particles.float_fields() {
        put(bytemuck::cast_slice(column), true);
    }
    if with_alpha {
        put(bytemuck::cast_slice(alpha), true);
    }
    put(bytemuck::cast_slice(&particles.id), true);
    put(bytemuck::cast_slice(&particles.interacting_pairs), true);
    let mut scene = meta.scene.as_bytes().to_vec();
    scene.resize(scene_bytes, 0);
    put(&scene, true);
    let checksum_bytes: &[u8] = bytemuck::cast_slice(&checksums);
    map[cursor..cursor + checksum_bytes.len()].copy_from_slice(checksum_bytes);
    // Unmapped before the fsync, not flushed through the map with msync: unmapping hands
    // the dirty pages to the page cache, which the fsync writes out, and a page cleaned
    // while still mapped costs a TLB shootdown on every core running the simulation.
    drop(map);
    file.sync_all().map_err(io(&temporary.path, "fsync"))?;
    drop(file);
    std::fs::rename(&temporary.path, path).map_err(io(path, "rename into place"))?;
    temporary.renamed = true;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        // Make the rename itself durable; not all file systems allow opening a folder.
        if let Ok(dir) = File::open(dir) {
            let _ = dir.sync_all();
        }
    }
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
            "{file_len} bytes is too short for an NPY file"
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
            "file is {file_len} bytes, but its header describes {expected_len} (truncated or damaged)"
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
    let Opened { file, data, layout } = open_checked(path)?;
    let Layout {
        n,
        scene_bytes,
        with_alpha,
        with_checksums,
    } = layout;
    // SAFETY: the file's length was checked against the header just above; sph1d writes
    // snapshots only under temporary names and renames them into place, so no writer
    // of ours changes a file under this name while it is mapped.
    let map = unsafe { Mmap::map(&file) }.map_err(io(path, "map"))?;
    let mut cursor = data;
    let mut computed = Vec::new();
    // The next `bytes` of the record; a field's bytes also get their CRC-32 when the
    // file carries checksums.
    let mut take = |bytes: usize| {
        let slice = &map[cursor..cursor + bytes];
        if with_checksums {
            computed.push(crc32fast::hash(slice));
        }
        cursor += bytes;
        slice
    };
    let scalar = |b: &[u8]| {
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        a
    };
    let time = f64::from_le_bytes(scalar(take(8)));
    let step = u64::from_le_bytes(scalar(take(8)));
    let gamma = f64::from_le_bytes(scalar(take(8)));
    let length = f64::from_le_bytes(scalar(take(8)));
    let mut particles = Particles::default();
    particles.resize(n);
    // Copy bytes into the (aligned) columns, so the file's own alignment never matters.
    for column in particles.float_fields_mut() {
        let bytes: &mut [u8] = bytemuck::cast_slice_mut(column.as_mut_slice());
        bytes.copy_from_slice(take(8 * n));
    }
    if with_alpha {
        particles.viscosity_alpha.resize(n, 0.0);
        let bytes: &mut [u8] = bytemuck::cast_slice_mut(particles.viscosity_alpha.as_mut_slice());
        bytes.copy_from_slice(take(8 * n));
    }
    for column in [&mut particles.id, &mut particles.interacting_pairs] {
        let bytes: &mut [u8] = bytemuck::cast_slice_mut(column.as_mut_slice());
        bytes.copy_from_slice(take(4 * n));
    }
    let scene_raw = take(scene_bytes);
    if with_checksums {
        let stored = &map[cursor..];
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
        eprintln!(
            "warning: {}: written without checksums (by an sph1d before they were added), \
             so damage to its data cannot be detected",
            path.display()
        );
    }
    let scene = scene_text(path, scene_raw)?;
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
