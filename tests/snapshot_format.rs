//! The snapshot format pinned: a golden file, and the README's numpy example kept equal
//! to the script CI runs.

use sph1d::run::{run, snapshot_name, RunOptions};
use sph1d::scene::Scene;

/// 64-bit FNV-1a: enough to notice any changed byte, no crypto crate needed.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |hash, &b| {
        (hash ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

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

const GOLDEN_BYTES: usize = 29792;
const GOLDEN_COLUMNS_FNV1A: u64 = 0xae19_0329_440c_cc03;
const GOLDEN_FILE_FNV1A: u64 = 0x8b44_2755_b367_f970;
const GOLDEN_HEADER: &str = concat!(
    "{'descr': [('time', '<f8'), ('step', '<u8'), ('gamma', '<f8'), ('length', '<f8'), ",
    "('x', '<f8', (300,)), ('v', '<f8', (300,)), ('u', '<f8', (300,)), ('m', '<f8', ",
    "(300,)), ('rho', '<f8', (300,)), ('p', '<f8', (300,)), ('c', '<f8', (300,)), ",
    "('h', '<f8', (300,)), ('a', '<f8', (300,)), ('dudt', '<f8', (300,)), ",
    "('vsig', '<f8', (300,)), ('id', '<u4', (300,)), ('neighbors', '<u4', (300,)), ",
    "('scene', '|S376'), ('crc32', '<u4', (18,))], 'fortran_order': False, 'shape': (), }",
    "                                \n",
);

/// The t = 0 snapshot of the golden scene, whose bytes depend only on the initial
/// conditions, the first force pass and the format.
///
/// What a failure means:
/// - header or byte length: the file format changed (field set, order, dtypes,
///   padding), or the recorded scene text changed length (its size is the `|S376`).
///   Readers of old files (numpy users, restart) are affected; change it only on
///   purpose, say so in the README, and update the pins.
/// - the column digest alone: the numbers changed: the initial conditions, the
///   smoothing lengths, density, EOS or forces of the first force pass. This changes
///   only on purpose: a physics change, or a change of the arithmetic of the loops
///   (the order of a sum, a division replaced by a multiplication), checked against
///   the previous digest's run to agree at round-off and noted in the commit. Last
///   re-pinned when the pair-once force loop came to evaluate eight slots side by side
///   with support counts (`side_by_side` in `hydro::forces`: step s pairs each lane's
///   slot with the slot s after it, each slot's own side summed over the steps in
///   order, instead of in lanes added up at the end): the seed run's t = 0
///   acceleration within 1.7e-15 of the largest, every other column bit for bit, and
///   the steps of the seed, Toro 1-5, Cullen-Dehnen, Morris-Monaghan, conductivity,
///   reconstructed and k = 8, 12, 33 runs unchanged, their L1 norms to 7 digits and
///   energy change to 6 (`sod-matched`, with density smoothing, bit for bit).
///   (Before that: when the density came to sum each chunk's eight slots side by side,
///   `hydro::densities_within`; when the density's sixteen lanes came to be added as a
///   tree; when the force loop came to evaluate each pair once, in tiles.)
/// - the file digest alone (header and columns fine): the scene text recorded in the
///   snapshot changed, e.g. a new scene key or a changed TOML serialisation (the CRC-32
///   of the scene changes with it).
///
/// Header and length were last re-pinned when the closing `crc32` field (the CRC-32 of
/// each other field) was added: 18 × 4 bytes more, the header's padding shorter by as
/// much as the field's description, the columns' digest unchanged. The file digest
/// also follows the columns (through their CRC-32s).
#[test]
fn golden_snapshot_is_pinned() {
    let dir = tempfile::tempdir().unwrap();
    run(&golden_scene(), dir.path(), &RunOptions::default()).unwrap();
    let bytes = std::fs::read(dir.path().join(snapshot_name(0))).unwrap();
    let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let header = std::str::from_utf8(&bytes[10..10 + header_len]).unwrap();
    let data = 10 + header_len;
    // time, step, gamma, length, then 11 f8 and 2 u4 columns of 300.
    let columns = &bytes[data + 32..data + 32 + 300 * (11 * 8 + 2 * 4)];
    let (columns_digest, file_digest) = (fnv1a(columns), fnv1a(&bytes));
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
