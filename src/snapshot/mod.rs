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
mod tests {
    use super::*;
    use crate::scene::Scene;

    fn sample() -> (SnapshotMeta, Particles) {
        let scene = Scene::seed();
        let mut particles = Particles::from_scene(&scene);
        for (k, field) in particles.float_fields_mut().into_iter().enumerate() {
            for (i, value) in field.iter_mut().enumerate() {
                *value += (k * 1000 + i) as f64 * 0.25;
            }
        }
        particles
            .interacting_pairs
            .iter_mut()
            .enumerate()
            .for_each(|(i, c)| *c = i as u32 % 70);
        let meta = SnapshotMeta {
            time: 0.0125,
            step: 42,
            gamma: scene.gamma,
            length: scene.length,
            scene: scene.to_toml(),
        };
        (meta, particles)
    }

    #[test]
    fn round_trip_keeps_every_field() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("snapshot_0001.npy");
        let (meta, particles) = sample();
        write(&path, &meta, &particles).unwrap();
        let back = read(&path).unwrap();
        assert_eq!(back.meta, meta);
        assert_eq!(back.particles, particles);
        assert_eq!(read_scene(&path).unwrap(), meta.scene);
        assert!(!dir.path().join("snapshot_0001.npy.tmp").exists());
    }

    /// Columns of 1 MiB and more leave the resident set as they are written: what is
    /// read back must still be every byte that was written.
    #[test]
    fn round_trip_of_columns_released_after_writing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("snapshot_0002.npy");
        let mut scene = Scene::seed();
        scene.particles = 300_000;
        assert!(scene.particles * 4 >= RELEASE_AFTER_WRITE);
        let mut particles = Particles::from_scene(&scene);
        for (k, field) in particles.float_fields_mut().into_iter().enumerate() {
            for (i, value) in field.iter_mut().enumerate() {
                *value += (k * 7 + i) as f64 * 0.5;
            }
        }
        let meta = SnapshotMeta {
            time: 0.5,
            step: 7,
            gamma: scene.gamma,
            length: scene.length,
            scene: scene.to_toml(),
        };
        write(&path, &meta, &particles).unwrap();
        let back = read(&path).unwrap();
        assert_eq!(back.meta, meta);
        assert_eq!(back.particles, particles);
    }

    #[test]
    fn the_alpha_column_round_trips_and_only_when_present() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.npy");
        let (meta, mut particles) = sample();
        let n = particles.len();
        let without = write(&path, &meta, &particles).unwrap();
        let plain = std::fs::read(&path).unwrap();
        particles.viscosity_alpha = (0..n).map(|i| 0.1 + i as f64 * 1e-4).collect();
        let with = write(&path, &meta, &particles).unwrap();
        // The column, its CRC-32 and the header's growth (whole 64-byte blocks).
        let scene_bytes = scene_field_bytes(meta.scene.len());
        let growth = header(n, scene_bytes, true).len() - header(n, scene_bytes, false).len();
        assert_eq!(growth % 64, 0);
        assert_eq!(with, without + 8 * n + 4 + growth);
        assert_eq!(with, file_bytes(n, meta.scene.len(), true));
        let bytes = std::fs::read(&path).unwrap();
        let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        let text = std::str::from_utf8(&bytes[PREAMBLE..PREAMBLE + header_len]).unwrap();
        assert!(text.contains("('vsig', '<f8', (3600,)), ('alpha', '<f8', (3600,)), ('id'"));
        assert_eq!((PREAMBLE + header_len) % 64, 0);
        let back = read(&path).unwrap();
        assert_eq!(back.particles, particles);
        // The same state without alpha is the old layout, byte for byte.
        particles.viscosity_alpha.clear();
        write(&path, &meta, &particles).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), plain);
        assert!(read(&path).unwrap().particles.viscosity_alpha.is_empty());
        // An alpha column of the wrong length is refused on write and on read.
        particles.viscosity_alpha = vec![0.5; n - 1];
        let err = write(&path, &meta, &particles).unwrap_err().to_string();
        assert!(err.contains("3599 alpha values for 3600"), "{err}");
        let short_alpha = header(n, scene_field_bytes(meta.scene.len()), true).replacen(
            "('alpha', '<f8', (3600,))",
            "('alpha', '<f8', (3599,))",
            1,
        );
        std::fs::write(&path, with_header(&bytes, &short_alpha)).unwrap();
        let err = read(&path).unwrap_err().to_string();
        assert!(err.contains("record layout"), "{err}");
        // A header that announces alpha on a file without the column is short.
        let announced = header(n, scene_field_bytes(meta.scene.len()), true);
        std::fs::write(&path, with_header(&plain, &announced)).unwrap();
        let err = read(&path).unwrap_err().to_string();
        assert!(err.contains("truncated or damaged"), "{err}");
    }

    #[test]
    fn damaged_files_give_errors() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.npy");
        let (meta, particles) = sample();
        write(&path, &meta, &particles).unwrap();
        let good = std::fs::read(&path).unwrap();
        let cases: Vec<(&str, Vec<u8>)> = vec![
            ("empty", vec![]),
            ("too short", good[..5].to_vec()),
            ("truncated", good[..good.len() - 1].to_vec()),
            ("header only", good[..200].to_vec()),
            ("foreign", b"hello, this is not a snapshot at all".to_vec()),
            ("bad magic", [b"\x93NUMPX", &good[6..]].concat()),
            ("bad version", [&good[..6], &[3, 0], &good[8..]].concat()),
            ("extra byte", [&good[..], &[0]].concat()),
        ];
        for (what, bytes) in cases {
            std::fs::write(&path, &bytes).unwrap();
            let err = read(&path).expect_err(what).to_string();
            assert!(err.contains("s.npy"), "{what}: {err}");
        }
        let mut renamed = good.clone();
        let at = good.windows(5).position(|w| w == b"'rho'").unwrap();
        renamed[at + 1..at + 4].copy_from_slice(b"rhx");
        std::fs::write(&path, &renamed).unwrap();
        let err = read(&path).unwrap_err().to_string();
        assert!(err.contains("record layout"), "{err}");
        assert!(read(&dir.path().join("missing.npy")).is_err());
    }

    /// `good` with its header replaced by `text` (the length field follows the text).
    fn with_header(good: &[u8], text: &str) -> Vec<u8> {
        let header_len = u16::from_le_bytes([good[8], good[9]]) as usize;
        let mut bytes = good[..8].to_vec();
        bytes.extend_from_slice(&(text.len() as u16).to_le_bytes());
        bytes.extend_from_slice(text.as_bytes());
        bytes.extend_from_slice(&good[PREAMBLE + header_len..]);
        bytes
    }

    #[test]
    fn hand_damaged_headers_give_errors() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.npy");
        let (meta, particles) = sample();
        write(&path, &meta, &particles).unwrap();
        let good = std::fs::read(&path).unwrap();
        let n = particles.len();
        let scene_bytes = scene_field_bytes(meta.scene.len());
        let header_len = u16::from_le_bytes([good[8], good[9]]) as usize;
        let past_end = [&good[..8], &u16::MAX.to_le_bytes(), &good[10..200]].concat();
        let cases: Vec<(&str, Vec<u8>, &str)> = vec![
            (
                "N larger than the file",
                with_header(&good, &header(n + 1000, scene_bytes, false)),
                "truncated or damaged",
            ),
            (
                "N beyond any file",
                with_header(&good, &header(usize::MAX / 4, scene_bytes, false)),
                "more than any file can hold",
            ),
            (
                "N not a number",
                with_header(
                    &good,
                    &header(n, scene_bytes, false).replace("(3600,)", "(36x0,)"),
                ),
                "no `x` column",
            ),
            ("header length past the end", past_end, "runs past the end"),
            (
                "header length too short",
                [
                    &good[..8],
                    &((header_len - 64) as u16).to_le_bytes(),
                    &good[10..],
                ]
                .concat(),
                "",
            ),
            (
                "header not text",
                [&good[..PREAMBLE], &[0xff, 0xfe], &good[PREAMBLE + 2..]].concat(),
                "not text",
            ),
            (
                "one column shorter",
                with_header(
                    &good,
                    &header(n, scene_bytes, false).replacen(
                        "('v', '<f8', (3600,))",
                        "('v', '<f8', (3599,))",
                        1,
                    ),
                ),
                "record layout",
            ),
            (
                "fortran order",
                with_header(
                    &good,
                    &header(n, scene_bytes, false).replace("False", "True"),
                ),
                "record layout",
            ),
            (
                "scene size larger than the file",
                with_header(&good, &header(n, scene_bytes + 8, false)),
                "truncated or damaged",
            ),
        ];
        for (what, bytes, message) in cases {
            std::fs::write(&path, &bytes).unwrap();
            let err = read(&path).expect_err(what).to_string();
            assert!(
                err.contains("s.npy") && err.contains(message),
                "{what}: {err}"
            );
        }
    }

    #[test]
    fn foreign_numpy_file_is_refused() {
        // The exact bytes of `np.save("a.npy", np.arange(10))` (numpy 2.4).
        let mut header = "{'descr': '<i8', 'fortran_order': False, 'shape': (10,), }".to_string();
        header.extend(std::iter::repeat_n(' ', 128 - PREAMBLE - header.len() - 1));
        header.push('\n');
        let mut bytes = b"\x93NUMPY\x01\x00\x76\x00".to_vec();
        bytes.extend_from_slice(header.as_bytes());
        for i in 0..10i64 {
            bytes.extend_from_slice(&i.to_le_bytes());
        }
        assert_eq!(bytes.len(), 208);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.npy");
        std::fs::write(&path, &bytes).unwrap();
        let err = read(&path).unwrap_err().to_string();
        assert!(
            err.contains("a.npy") && err.contains("not an sph1d snapshot"),
            "{err}"
        );
    }

    #[test]
    fn other_padding_still_reads() {
        // numpy accepts (and other writers may use) any padding of the header; the
        // reader copies the columns, so even a data offset that is not a multiple of 8
        // reads back every value. (numpy's own re-save of a snapshot is byte-identical:
        // tests/python/check_snapshot.py checks that.)
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.npy");
        let (meta, particles) = sample();
        write(&path, &meta, &particles).unwrap();
        let good = std::fs::read(&path).unwrap();
        let scene_bytes = scene_field_bytes(meta.scene.len());
        let text = header(particles.len(), scene_bytes, false);
        let trimmed = text.trim_end();
        let spaces = (1..8)
            .find(|spaces| !(PREAMBLE + trimmed.len() + spaces + 1).is_multiple_of(8))
            .unwrap();
        let repadded = format!("{trimmed}{}\n", " ".repeat(spaces));
        assert_ne!((PREAMBLE + repadded.len()) % 8, 0);
        std::fs::write(&path, with_header(&good, &repadded)).unwrap();
        let back = read(&path).unwrap();
        assert_eq!(back.meta, meta);
        assert_eq!(back.particles, particles);
    }

    use crate::atomic::names;

    #[test]
    fn a_full_disk_is_an_error_that_keeps_the_old_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("snapshot_0003.npy");
        let (meta, particles) = sample();
        write(&path, &meta, &particles).unwrap();
        let old = std::fs::read(&path).unwrap();
        let full = |_: &File, _: u64| Err(std::io::Error::from_raw_os_error(28));
        let error = write_reserving(&path, &meta, &particles, full).unwrap_err();
        let bytes = file_bytes(particles.len(), meta.scene.len(), false);
        assert!(matches!(error, SnapshotError::Reserve { .. }), "{error}");
        let message = format!("{:#}", anyhow::Error::from(error));
        assert!(
            message.contains("snapshot_0003.npy")
                && message.contains(&format!("{bytes} bytes"))
                && message.contains("No space left on device"),
            "{message}"
        );
        assert_eq!(std::fs::read(&path).unwrap(), old);
        assert_eq!(names(dir.path()), ["snapshot_0003.npy"]);
    }

    #[test]
    fn reserving_gives_the_file_its_size() {
        let dir = tempfile::tempdir().unwrap();
        let file = File::create(dir.path().join("f")).unwrap();
        reserve_space(&file, 12_345).unwrap();
        assert_eq!(file.metadata().unwrap().len(), 12_345);
    }

    #[test]
    fn refused_and_failed_writes_leave_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let (meta, particles) = sample();
        // A folder as the destination: refused before anything is created.
        let folder = dir.path().join("exact.npy");
        std::fs::create_dir(&folder).unwrap();
        let error = write(&folder, &meta, &particles).unwrap_err();
        assert!(matches!(error, SnapshotError::Refused(_)), "{error}");
        assert!(error.to_string().contains("exact.npy"), "{error}");
        // A rename that fails: the destination becomes a non-empty folder while the
        // snapshot is built (the reservation runs in between).
        let path = dir.path().join("snapshot_0001.npy");
        let racing = |file: &File, bytes: u64| {
            std::fs::create_dir(&path)?;
            std::fs::write(path.join("inside"), "x")?;
            reserve_space(file, bytes)
        };
        let error = write_reserving(&path, &meta, &particles, racing).unwrap_err();
        assert!(error.to_string().contains("rename"), "{error}");
        assert_eq!(names(dir.path()), ["exact.npy", "snapshot_0001.npy"]);
        // A stale temporary (a killed write) is replaced, even a symbolic link one.
        let target = dir.path().join("elsewhere");
        std::fs::write(&target, "keep").unwrap();
        let fresh = dir.path().join("s.npy");
        #[cfg(unix)]
        std::os::unix::fs::symlink(&target, temporary_path(&fresh)).unwrap();
        write(&fresh, &meta, &particles).unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"keep");
        assert!(!temporary_path(&fresh).exists());
        assert_eq!(read(&fresh).unwrap().particles, particles);
    }

    #[cfg(unix)]
    #[test]
    fn a_symbolic_link_is_written_through_and_a_device_refused() {
        let dir = tempfile::tempdir().unwrap();
        let (meta, particles) = sample();
        let target = dir.path().join("real.npy");
        std::fs::write(&target, "old").unwrap();
        let link = dir.path().join("snapshot_0000.npy");
        std::os::unix::fs::symlink("real.npy", &link).unwrap();
        write(&link, &meta, &particles).unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(read(&target).unwrap().particles, particles);
        assert_eq!(names(dir.path()), ["real.npy", "snapshot_0000.npy"]);
        if Path::new("/dev/full").exists() {
            let error = write(Path::new("/dev/full"), &meta, &particles).unwrap_err();
            assert!(error.to_string().contains("character device"), "{error}");
        }
    }

    /// Byte offsets of each checksummed field of a file written by `write`, by name.
    fn field_offsets(
        bytes: &[u8],
        n: usize,
        scene_bytes: usize,
        with_alpha: bool,
    ) -> Vec<(String, usize)> {
        let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        let mut offset = PREAMBLE + header_len;
        let mut offsets = Vec::new();
        for name in layout::checksummed_field_names(with_alpha) {
            offsets.push((name.clone(), offset));
            offset += match name.as_str() {
                "time" | "step" | "gamma" | "length" => 8,
                "id" | "neighbors" => 4 * n,
                "scene" => scene_bytes,
                _ => 8 * n,
            };
        }
        assert_eq!(offset + 4 * offsets.len(), bytes.len());
        offsets
    }

    #[test]
    fn a_flipped_bit_in_any_field_is_caught_and_named() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.npy");
        let (meta, mut particles) = sample();
        let n = particles.len();
        particles.viscosity_alpha = vec![0.5; n];
        write(&path, &meta, &particles).unwrap();
        let good = std::fs::read(&path).unwrap();
        let scene_bytes = scene_field_bytes(meta.scene.len());
        let offsets = field_offsets(&good, n, scene_bytes, true);
        assert_eq!(offsets.len(), 19);
        for (name, offset) in offsets {
            // A bit in the middle of the field (for a scalar, its last byte).
            let mut bytes = good.clone();
            let at = match name.as_str() {
                "time" | "step" | "gamma" | "length" => offset + 7,
                "scene" => offset + 3,
                "id" | "neighbors" => offset + 2 * n + 1,
                _ => offset + 4 * n + 1,
            };
            bytes[at] ^= 0x10;
            std::fs::write(&path, &bytes).unwrap();
            let error = read(&path).unwrap_err();
            assert!(
                matches!(&error, SnapshotError::Checksum { field, .. } if *field == name),
                "{name}: {error}"
            );
            let message = error.to_string();
            assert!(
                message.contains("s.npy") && message.contains(&format!("`{name}`")),
                "{message}"
            );
        }
        // A flipped bit in the checksums themselves is caught too.
        let mut bytes = good.clone();
        let last = bytes.len() - 1;
        bytes[last] ^= 0x01;
        std::fs::write(&path, &bytes).unwrap();
        let error = read(&path).unwrap_err().to_string();
        assert!(error.contains("`scene`"), "{error}");
    }

    #[test]
    fn snapshots_without_checksums_still_read() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("old.npy");
        let (meta, particles) = sample();
        write(&path, &meta, &particles).unwrap();
        let good = std::fs::read(&path).unwrap();
        let scene_bytes = scene_field_bytes(meta.scene.len());
        let checksums = 4 * layout::checksummed_field_names(false).len();
        let old_header = layout::header_of(particles.len(), scene_bytes, false, false);
        let mut old = with_header(&good[..good.len() - checksums], &old_header);
        std::fs::write(&path, &old).unwrap();
        let back = read(&path).unwrap();
        assert_eq!(back.meta, meta);
        assert_eq!(back.particles, particles);
        assert_eq!(read_scene(&path).unwrap(), meta.scene);
        // Without checksums a damaged column cannot be told: it reads.
        let header_len = u16::from_le_bytes([old[8], old[9]]) as usize;
        old[PREAMBLE + header_len + 40] ^= 0x10;
        std::fs::write(&path, &old).unwrap();
        assert_ne!(read(&path).unwrap().particles, particles);
    }

    #[test]
    fn file_bytes_is_the_written_size() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.npy");
        let (meta, particles) = sample();
        let written = write(&path, &meta, &particles).unwrap();
        let on_disk = std::fs::metadata(&path).unwrap().len() as usize;
        assert_eq!(written, on_disk);
        assert_eq!(
            file_bytes(particles.len(), meta.scene.len(), false),
            on_disk
        );
    }
}
