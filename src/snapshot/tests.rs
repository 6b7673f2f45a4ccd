use super::*;
use crate::scene::Scene;
use layout::{PREAMBLE, PROVENANCE_BYTES};

/// The header text written today for `n` particles.
fn header(n: usize, scene_bytes: usize, with_alpha: bool) -> String {
    Layout::today(n, scene_bytes, with_alpha).header()
}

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
    assert_eq!(back.provenance, Some(Provenance::current()));
    assert_eq!(read_scene(&path).unwrap(), meta.scene);
    assert_eq!(names(dir.path()), ["snapshot_0001.npy"]);
    // A provenance given is the one recorded.
    let made = Provenance::of_this_build(7);
    write_with_provenance(&path, &meta, &made, &particles).unwrap();
    assert_eq!(read(&path).unwrap().provenance, Some(made));
}

/// Columns longer than a map window (64 KiB in the tests) are written through several
/// windows, each unmapped once filled: what is read back must still be every byte that
/// was written.
#[test]
fn round_trip_across_map_windows() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("snapshot_0002.npy");
    let mut scene = Scene::seed();
    scene.particles = 300_000;
    assert!(scene.particles * 8 > 20 * WINDOW);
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
    assert!(err.contains("truncated or damaged"), "{err}");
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
            "more bytes than any file holds",
        ),
        (
            "N not a number",
            with_header(
                &good,
                &header(n, scene_bytes, false).replace("(3600,)", "(36x0,)"),
            ),
            "not a Python literal",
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
            "not a Python literal",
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
            "truncated or damaged",
        ),
        (
            "fortran order",
            with_header(
                &good,
                &header(n, scene_bytes, false).replace("False", "True"),
            ),
            "Fortran-ordered",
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
    // The bytes of `np.save("a.npy", np.arange(10))` (numpy 2.4): an array, no record.
    let dictionary = "{'descr': '<i8', 'fortran_order': False, 'shape': (10,), }";
    let data: Vec<u8> = (0..10i64).flat_map(i64::to_le_bytes).collect();
    let bytes = crate::npy::file(1, dictionary, &data).unwrap();
    assert_eq!(bytes.len(), 208);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.npy");
    std::fs::write(&path, &bytes).unwrap();
    let err = read(&path).unwrap_err().to_string();
    assert!(
        err.contains("a.npy") && err.contains("not an sph1d snapshot"),
        "{err}"
    );
    // A record of other fields is refused by its layout.
    let fields = [crate::npy::Field::array(
        "x",
        crate::npy::Dtype::Float64,
        10,
    )];
    let dictionary = crate::npy::record_dictionary(&fields, false);
    std::fs::write(&path, crate::npy::file(1, &dictionary, &[0; 80]).unwrap()).unwrap();
    let err = read(&path).unwrap_err();
    assert!(matches!(err, SnapshotError::Layout { .. }), "{err}");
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
    let error =
        write_reserving(&path, &meta, &Provenance::current(), &particles, full).unwrap_err();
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
    let error =
        write_reserving(&path, &meta, &Provenance::current(), &particles, racing).unwrap_err();
    assert!(
        matches!(
            error,
            SnapshotError::Write(AtomicWriteError::Persist { .. })
        ),
        "{error}"
    );
    assert_eq!(names(dir.path()), ["exact.npy", "snapshot_0001.npy"]);
    // A temporary left by a killed write is never written through: each write has a
    // fresh random name (the run folder's claim removes stale ones).
    let fresh = dir.path().join("s.npy");
    let stale = dir.path().join(".s.npy.AbCdEf.tmp");
    #[cfg(unix)]
    std::os::unix::fs::symlink(dir.path().join("elsewhere"), &stale).unwrap();
    std::fs::write(dir.path().join("elsewhere"), "keep").unwrap();
    write(&fresh, &meta, &particles).unwrap();
    assert_eq!(
        std::fs::read(dir.path().join("elsewhere")).unwrap(),
        b"keep"
    );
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
    for name in Layout::today(n, scene_bytes, with_alpha).checksummed_field_names() {
        offsets.push((name.clone(), offset));
        offset += match name.as_str() {
            "time" | "step" | "gamma" | "length" => 8,
            "id" | "neighbors" => 4 * n,
            "scene" => scene_bytes,
            "provenance" => PROVENANCE_BYTES,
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
    assert_eq!(offsets.len(), 20);
    for (name, offset) in offsets {
        // A bit in the middle of the field (for a scalar, its last byte).
        let mut bytes = good.clone();
        let at = match name.as_str() {
            "time" | "step" | "gamma" | "length" => offset + 7,
            "scene" | "provenance" => offset + 3,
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
    assert!(error.contains("`provenance`"), "{error}");
}

#[test]
fn snapshots_without_checksums_still_read() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("old.npy");
    let (meta, particles) = sample();
    write(&path, &meta, &particles).unwrap();
    let good = std::fs::read(&path).unwrap();
    let scene_bytes = scene_field_bytes(meta.scene.len());
    let today = Layout::today(particles.len(), scene_bytes, false);
    let checksums = 4 * today.checksummed_field_names().len();
    let old = Layout {
        with_provenance: false,
        with_checksums: false,
        ..today
    };
    let cut = good.len() - checksums - PROVENANCE_BYTES;
    let mut old = with_header(&good[..cut], &old.header());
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

/// A snapshot written before the `provenance` field (checksums, no provenance) reads,
/// with no provenance; one written today records this build.
#[test]
fn snapshots_without_provenance_still_read() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("old.npy");
    let (meta, particles) = sample();
    write(&path, &meta, &particles).unwrap();
    assert_eq!(read(&path).unwrap().provenance, Some(Provenance::current()));
    let good = std::fs::read(&path).unwrap();
    let n = particles.len();
    let scene_bytes = scene_field_bytes(meta.scene.len());
    let offsets = field_offsets(&good, n, scene_bytes, false);
    let (at, _) = offsets
        .iter()
        .position(|(name, _)| name == "provenance")
        .map(|k| (offsets[k].1, k))
        .unwrap();
    let mut crc = Vec::new();
    for (k, (name, offset)) in offsets.iter().enumerate() {
        let end = offsets
            .get(k + 1)
            .map_or(good.len() - 4 * offsets.len(), |next| next.1);
        if name != "provenance" {
            crc.extend(crc32fast::hash(&good[*offset..end]).to_le_bytes());
        }
    }
    let old = Layout {
        with_provenance: false,
        ..Layout::today(n, scene_bytes, false)
    };
    let mut bytes = with_header(&good[..at], &old.header());
    bytes.extend(crc);
    std::fs::write(&path, &bytes).unwrap();
    let back = read(&path).unwrap();
    assert_eq!(
        (back.meta, back.particles, back.provenance),
        (meta, particles, None)
    );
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

mod as_start;
