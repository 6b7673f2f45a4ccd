//! Helpers shared by the integration tests.

use std::path::Path;
use std::process::{Command, Output};

/// Runs `f` on a rayon pool of `threads` threads.
pub fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

/// The `sph1d` binary, ready for arguments.
pub fn binary() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sph1d"))
}

/// Runs the `sph1d` binary with `args` to completion.
pub fn sph1d(args: &[&str]) -> Output {
    binary().args(args).output().unwrap()
}

/// The standard error of a finished command, as text.
pub fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// The bytes of the snapshot at `path` up to its `provenance` field: everything the run
/// computed and the scene it ran. The provenance (the build and thread count) and the
/// `crc32` field after it, which covers the provenance, are left out, so that runs on
/// different thread counts compare equal byte for byte.
pub fn state_bytes(path: &Path) -> Vec<u8> {
    let (_, header) = sph1d::npy::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let provenance = header
        .offset_of(sph1d::snapshot::PROVENANCE_FIELD_NAME)
        .unwrap();
    let mut bytes = std::fs::read(path).unwrap();
    bytes.truncate(header.data_offset as usize + provenance);
    bytes
}

/// `path` as text (the tests' paths are UTF-8).
pub fn path_str(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// Names in `folder`, sorted.
pub fn names(folder: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(folder)
        .unwrap()
        .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// The seed scene's TOML with `edit` applied (`FROM => TO` replaces the first FROM, any
/// other text is put first), written to `dir/scene.toml`; returns the file's path.
pub fn scene_file(dir: &Path, edit: &str) -> String {
    let base = sph1d::scene::Scene::seed().to_toml();
    let text = match edit.split_once(" => ") {
        Some((from, to)) => {
            assert!(base.contains(from), "{from} not in the seed scene");
            base.replacen(from, to, 1)
        }
        None => format!("{edit}\n{base}"),
    };
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

/// Runs the `sph1d` binary with `args`: its exit code and standard error.
pub fn code_and_stderr(args: &[&str]) -> (Option<i32>, String) {
    let output = sph1d(args);
    (output.status.code(), stderr(&output))
}

/// The header and rows of the CSV file at `path`.
pub fn csv_table(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header = reader.headers().unwrap().iter().map(String::from).collect();
    let rows = reader
        .records()
        .map(|r| r.unwrap().iter().map(String::from).collect())
        .collect();
    (header, rows)
}

/// A scene of about a second a run (the seed, N = 10 000, k = 16, to t = 0.01), named
/// `name`, with snapshots every `snapshot_every`, written to `dir/NAME.toml`: long
/// enough that a signal lands mid-run or mid-sweep. Returns the file's path.
pub fn long_scene(dir: &Path, name: &str, snapshot_every: f64) -> String {
    let mut scene = sph1d::scene::Scene::seed();
    scene.name = name.to_string();
    scene.particles = 10_000;
    scene.sph.neighbors = 16;
    scene.t_end = 0.01;
    scene.snapshot_every = snapshot_every;
    scene.validate().unwrap();
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, scene.to_toml()).unwrap();
    path.to_str().unwrap().to_string()
}

/// A small Sod run into `out`: snapshots 0-5 at t = 0, 0.01, ..., 0.05.
pub fn sod_run(out: &Path, particles: &str) {
    let (code, err) = code_and_stderr(&[
        "run",
        "sod",
        "--particles",
        particles,
        "--neighbors",
        "16",
        "--t-end",
        "0.05",
        "--snapshot-every",
        "0.01",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, Some(0), "{err}");
}
