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
