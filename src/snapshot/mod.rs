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
//! - `scene`: the scene's TOML text as bytes (`|S<n>`), every key written, defaults
//!   included, so a snapshot alone reproduces its run;
//! - `provenance`: the JSON of what wrote it ([`Provenance`]: version, commit, lane
//!   form, thread count), NUL-padded to [`PROVENANCE_BYTES`] (`|S256`);
//! - `crc32` (`<u4` array of $K$): the CRC-32 of each field above, in order ($K = 19$,
//!   20 with `alpha`). numpy refuses extra keys in the header dictionary, so the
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
//! header and file length ([`crate::npy::open`], any NPY version) and the field set
//! (any layout) before reading any column, then every field against its CRC-32
//! ([`SnapshotError::Checksum`] names the first that differs). A file written before
//! the checksums (no `crc32` field), or before the provenance, reads as before, with a
//! warning on stderr for the missing checksums.
//!
//! The record's fields are in `layout`; this module writes and reads the files.
//! A snapshot is also a starting state ([`crate::initial::file`]).

mod layout;

use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};

use memmap2::{MmapMut, MmapOptions};

use crate::atomic::{AtomicFile, AtomicWriteError, DestinationError};
use crate::npy::{self, NpyError};
use crate::particles::Particles;
use crate::provenance::Provenance;

#[cfg(target_endian = "big")]
compile_error!("snapshots are written as little-endian memory images");

pub use layout::{file_bytes, ALPHA_FIELD_NAME};
use layout::{scene_field_bytes, Layout};
pub use layout::{PROVENANCE_BYTES, PROVENANCE_FIELD_NAME};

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
    /// The file is not an NPY file of one record, or its length is not the one its
    /// header describes.
    #[error("{}: not an sph1d snapshot: {source}", path.display())]
    Format {
        /// The file concerned.
        path: PathBuf,
        /// What is wrong with it.
        source: NpyError,
    },
    /// The record's fields are not those of a snapshot.
    #[error(
        "{}: not an sph1d snapshot: the header does not describe the sph1d record layout \
         (its fields are {found})",
        path.display()
    )]
    Layout {
        /// The file concerned.
        path: PathBuf,
        /// Its fields, as the header describes them.
        found: String,
    },
    /// The `alpha` column to write is not one value per particle.
    #[error(
        "{}: {} for {}",
        path.display(),
        crate::counted(values, "alpha value"),
        crate::counted(particles, "particle")
    )]
    AlphaLength {
        /// The snapshot that was to be written.
        path: PathBuf,
        /// The `alpha` values given.
        values: usize,
        /// The particles.
        particles: usize,
    },
    /// The provenance to write does not fit its field.
    #[error(
        "{}: the provenance text of {bytes} bytes does not fit the {PROVENANCE_BYTES} of \
         its field",
        path.display()
    )]
    ProvenanceLength {
        /// The snapshot that was to be written.
        path: PathBuf,
        /// The length of the provenance's JSON text.
        bytes: usize,
    },
    /// The `provenance` field is not the JSON of a provenance.
    #[error("{}: not an sph1d snapshot: the provenance is not readable: {source}", path.display())]
    Provenance {
        /// The file concerned.
        path: PathBuf,
        /// What the JSON reader says.
        source: serde_json::Error,
    },
    /// The `scene` field is not UTF-8 text.
    #[error("{}: not an sph1d snapshot: the scene text is not UTF-8", path.display())]
    SceneText {
        /// The file concerned.
        path: PathBuf,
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

/// A snapshot read back: its run-level values, what wrote it and the particle state.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// Run-level values.
    pub meta: SnapshotMeta,
    /// The build and thread count that wrote it; `None` for a snapshot written before
    /// snapshots recorded them.
    pub provenance: Option<Provenance>,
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
///
/// The `provenance` field records this build and the thread count of the calling
/// thread's rayon pool ([`Provenance::current`]); [`write_with_provenance`] takes it
/// given, for a writer thread outside the run's pool.
pub fn write(
    path: &Path,
    meta: &SnapshotMeta,
    particles: &Particles,
) -> Result<usize, SnapshotError> {
    write_reserving(path, meta, &Provenance::current(), particles, reserve_space)
}

/// [`write()`] with the `provenance` to record.
pub fn write_with_provenance(
    path: &Path,
    meta: &SnapshotMeta,
    provenance: &Provenance,
    particles: &Particles,
) -> Result<usize, SnapshotError> {
    write_reserving(path, meta, provenance, particles, reserve_space)
}

/// [`write_with_provenance`] with the space reservation given, so tests can make it
/// fail.
fn write_reserving(
    path: &Path,
    meta: &SnapshotMeta,
    provenance: &Provenance,
    particles: &Particles,
    reserve: impl FnOnce(&File, u64) -> std::io::Result<()>,
) -> Result<usize, SnapshotError> {
    let n = particles.len();
    let alpha = &particles.viscosity_alpha;
    let with_alpha = !alpha.is_empty();
    if with_alpha && alpha.len() != n {
        return Err(SnapshotError::AlphaLength {
            path: path.to_path_buf(),
            values: alpha.len(),
            particles: n,
        });
    }
    // Serialising a struct of strings and a number cannot fail.
    let mut made = serde_json::to_string(provenance)
        .unwrap_or_default()
        .into_bytes();
    if made.len() > PROVENANCE_BYTES {
        return Err(SnapshotError::ProvenanceLength {
            path: path.to_path_buf(),
            bytes: made.len(),
        });
    }
    made.resize(PROVENANCE_BYTES, 0);
    let mut out = AtomicFile::create(path)?;
    let path = &out.path().to_path_buf();
    let layout = Layout::today(n, scene_field_bytes(meta.scene.len()), with_alpha);
    let (scene_bytes, header, total) = (layout.scene_bytes, layout.header(), layout.file_bytes());
    reserve(out.file(), total as u64).map_err(|source| SnapshotError::Reserve {
        path: path.to_path_buf(),
        bytes: total as u64,
        source,
    })?;
    let file = out.file_mut();
    let mut cursor = 0;
    let mut checksums = Vec::with_capacity(layout.checksummed_field_names().len());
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
        put(&npy::MAGIC[..], false)?;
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
        put(&scene, true)?;
        put(&made, true)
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
    reader: std::io::BufReader<File>,
    header: npy::Header,
    layout: Layout,
}

/// Opens `path` and checks magic, version, header, length and field set.
fn open_checked(path: &Path) -> Result<Opened, SnapshotError> {
    let (reader, header) = npy::open(path).map_err(|error| match error {
        NpyError::Io { action, source } => SnapshotError::Io {
            path: path.to_path_buf(),
            action,
            source,
        },
        source => SnapshotError::Format {
            path: path.to_path_buf(),
            source,
        },
    })?;
    let layout = Layout::of(&header.fields).ok_or_else(|| {
        let found: Vec<String> = header.fields.iter().map(ToString::to_string).collect();
        SnapshotError::Layout {
            path: path.to_path_buf(),
            found: found.join(", "),
        }
    })?;
    Ok(Opened {
        reader,
        header,
        layout,
    })
}

/// The bytes of field `name` of an opened snapshot, read without the columns.
fn read_field(path: &Path, opened: &mut Opened, name: &str) -> Result<Vec<u8>, SnapshotError> {
    use std::io::{Seek, SeekFrom};
    let (offset, bytes) = match (opened.header.offset_of(name), opened.header.field(name)) {
        (Some(offset), Some(field)) => (offset, field.bytes().unwrap_or(0)),
        _ => (0, 0),
    };
    let at = opened.header.data_offset + offset as u64;
    opened
        .reader
        .seek(SeekFrom::Start(at))
        .map_err(io(path, "seek"))?;
    let mut raw = vec![0u8; bytes];
    opened
        .reader
        .read_exact(&mut raw)
        .map_err(io(path, "read"))?;
    Ok(raw)
}

/// The scene text stored in a snapshot, read without the columns (and without checking
/// their checksums): what a run folder's earlier run was.
pub fn read_scene(path: &Path) -> Result<String, SnapshotError> {
    let mut opened = open_checked(path)?;
    let raw = read_field(path, &mut opened, "scene")?;
    scene_text(path, &raw)
}

/// The time and the scene text stored in a snapshot, read without the columns (and
/// without checking their checksums): where an earlier run's snapshot lies in its run.
pub fn read_time_and_scene(path: &Path) -> Result<(f64, String), SnapshotError> {
    let mut opened = open_checked(path)?;
    let scene = scene_text(path, &read_field(path, &mut opened, "scene")?)?;
    let raw = read_field(path, &mut opened, "time")?;
    let time = <[u8; 8]>::try_from(raw.as_slice()).map_or(f64::NAN, f64::from_le_bytes);
    Ok((time, scene))
}

/// The scene text of a `scene` field's bytes (NUL-padded UTF-8).
fn scene_text(path: &Path, raw: &[u8]) -> Result<String, SnapshotError> {
    let end = raw.iter().position(|&b| b == 0).unwrap_or(raw.len());
    std::str::from_utf8(&raw[..end])
        .map(str::to_string)
        .map_err(|_| SnapshotError::SceneText {
            path: path.to_path_buf(),
        })
}

/// The provenance of a `provenance` field's bytes (NUL-padded JSON).
fn provenance_of(path: &Path, raw: &[u8]) -> Result<Provenance, SnapshotError> {
    let end = raw.iter().position(|&b| b == 0).unwrap_or(raw.len());
    serde_json::from_slice(&raw[..end]).map_err(|source| SnapshotError::Provenance {
        path: path.to_path_buf(),
        source,
    })
}

/// Reads and validates a snapshot.
pub fn read(path: &Path) -> Result<Snapshot, SnapshotError> {
    let Opened {
        mut reader, layout, ..
    } = open_checked(path)?;
    let Layout {
        n,
        scene_bytes,
        with_alpha,
        with_provenance,
        with_checksums,
    } = layout;
    // Read in order, straight into the (aligned) columns, so the file's own alignment
    // never matters; the length was checked against the header just above.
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
    let mut provenance_raw = vec![0u8; if with_provenance { PROVENANCE_BYTES } else { 0 }];
    if with_provenance {
        take(&mut provenance_raw)?;
    }
    if with_checksums {
        let mut stored = vec![0u8; 4 * computed.len()];
        reader.read_exact(&mut stored).map_err(io(path, "read"))?;
        let names = layout.checksummed_field_names();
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
    let provenance = match with_provenance {
        true => Some(provenance_of(path, &provenance_raw)?),
        false => None,
    };
    Ok(Snapshot {
        meta: SnapshotMeta {
            time,
            step,
            gamma,
            length,
            scene,
        },
        provenance,
        particles,
    })
}

#[cfg(test)]
mod tests;
