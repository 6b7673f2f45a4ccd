//! The snapshot format pinned: a golden file, and the README's numpy example kept equal
//! to the script CI runs.

use sph1d::fnv::fnv1a;
use sph1d::provenance::Provenance;
use sph1d::run::{run, snapshot_name, RunOptions};
use sph1d::scene::Scene;
use sph1d::snapshot::PROVENANCE_BYTES;

/// The golden scene: the seed with 300 particles and k = 8.
fn golden_scene() -> Scene {
    let mut scene = Scene::seed();
    scene.particles = 300;
    scene.sph.neighbors = 8;
    scene.t_end = 1e-4;
    scene.snapshot_every = 1e-4;
    scene.validate().unwrap();
    scene
}

const GOLDEN_BYTES: usize = 30452;
const GOLDEN_COLUMNS_FNV1A: u64 = 0xae19_0329_440c_cc03;
const GOLDEN_FILE_FNV1A: u64 = 0x85bd_f786_dff9_1898;
const GOLDEN_HEADER: &str = concat!(
    "{'descr': [('time', '<f8'), ('step', '<u8'), ('gamma', '<f8'), ('length', '<f8'), ",
    "('x', '<f8', (300,)), ('v', '<f8', (300,)), ('u', '<f8', (300,)), ('m', '<f8', ",
    "(300,)), ('rho', '<f8', (300,)), ('p', '<f8', (300,)), ('c', '<f8', (300,)), ",
    "('h', '<f8', (300,)), ('a', '<f8', (300,)), ('dudt', '<f8', (300,)), ",
    "('vsig', '<f8', (300,)), ('id', '<u4', (300,)), ('neighbors', '<u4', (300,)), ",
    "('scene', '|S776'), ('provenance', '|S256'), ('crc32', '<u4', (19,))], ",
    "'fortran_order': False, 'shape': (), }",
    "       \n",
);

/// The t = 0 snapshot of the golden scene, whose bytes depend only on the initial
/// conditions, the first force pass, the format and (its `provenance` field alone) the
/// build that wrote it.
///
/// What a failure means:
/// - header or byte length: the file format changed (field set, order, dtypes,
///   padding), or the recorded scene text changed length (its size is the `|S...` of
///   `scene`). Readers of old files (numpy users, restart) are affected; change it only
///   on purpose, say so in the README, and update the pins.
/// - the column digest alone: the numbers changed: the initial conditions, the
///   smoothing lengths, density, EOS or forces of the first force pass. This changes
///   only on purpose: a physics change, or a change of the arithmetic of the loops
///   (the order of a sum, a division replaced by a multiplication), checked against
///   the previous digest's run to agree at round-off and noted in the commit.
/// - the file digest alone (header and columns fine): the bytes before the
///   `provenance` field changed elsewhere, i.e. the scene text recorded in the
///   snapshot, e.g. a new scene key or a changed TOML serialisation.
/// - the provenance: the snapshot does not record this build and thread count.
///
/// The `provenance` field and the `crc32` field after it (which covers the provenance)
/// differ from build to build, so they are not digested; the reader checks the CRC-32s.
#[test]
fn golden_snapshot_is_pinned() {
    let dir = tempfile::tempdir().unwrap();
    let threads = 2;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| run(&golden_scene(), dir.path(), &RunOptions::default()))
        .unwrap();
    let path = dir.path().join(snapshot_name(0));
    let bytes = std::fs::read(&path).unwrap();
    let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let header = std::str::from_utf8(&bytes[10..10 + header_len]).unwrap();
    let data = 10 + header_len;
    // time, step, gamma, length, then 11 f8 and 2 u4 columns of 300.
    let columns = &bytes[data + 32..data + 32 + 300 * (11 * 8 + 2 * 4)];
    let provenance_at = bytes.len() - 4 * 19 - PROVENANCE_BYTES;
    let (columns_digest, file_digest) = (fnv1a(columns), fnv1a(&bytes[..provenance_at]));
    eprintln!(
        "golden: {} bytes, columns {columns_digest:#018x}, file {file_digest:#018x}\n{header:?}",
        bytes.len()
    );
    assert_eq!(
        header, GOLDEN_HEADER,
        "the snapshot header (format) changed"
    );
    assert_eq!(
        bytes.len(),
        GOLDEN_BYTES,
        "the snapshot size (format) changed"
    );
    assert_eq!(
        columns_digest, GOLDEN_COLUMNS_FNV1A,
        "the t = 0 particle data changed: initial conditions or first force pass"
    );
    assert_eq!(
        file_digest, GOLDEN_FILE_FNV1A,
        "the snapshot bytes changed outside the header and columns: the scene text"
    );
    let snapshot = sph1d::snapshot::read(&path).unwrap();
    assert_eq!(
        snapshot.provenance,
        Some(Provenance::of_this_build(threads))
    );
    let text = &bytes[provenance_at..provenance_at + PROVENANCE_BYTES];
    let json = std::str::from_utf8(text).unwrap().trim_end_matches('\0');
    assert!(json.starts_with("{\"version\":\""), "{json}");
}

#[test]
fn fnv1a_matches_its_reference_values() {
    assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
    assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
    assert_eq!(fnv1a(b"foobar"), 0x8594_4171_f739_67e8);
}

#[test]
fn readme_quotes_the_numpy_check() {
    let root = env!("CARGO_MANIFEST_DIR");
    let script = std::fs::read_to_string(format!("{root}/tests/python/check_snapshot.py")).unwrap();
    let readme = std::fs::read_to_string(format!("{root}/README.md")).unwrap();
    let example = script
        .split("# README example begins\n")
        .nth(1)
        .and_then(|rest| rest.split("# README example ends\n").next())
        .expect("markers in check_snapshot.py");
    assert!(example.contains("np.load(path, mmap_mode=\"r\")"));
    let quoted = format!("```python\n{example}```");
    assert!(
        readme.contains(&quoted),
        "README.md must quote tests/python/check_snapshot.py's example verbatim:\n{quoted}"
    );
}
