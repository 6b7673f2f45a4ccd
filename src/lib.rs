//! sph1d: fast, data-oriented, parallel 1D Smoothed Particle Hydrodynamics.
//!
//! Dependencies point one way. The layers, bottom first: a module imports only from
//! modules of its own layer or the layers before it, and no modules import each other
//! in a cycle (`tests/layers.rs` reads `src/` and fails on any import that points up):
//!
//! 1. [`lanes`], [`gas`], [`scheme`], [`npy`], [`atomic`], [`fnv`], [`provenance`] and
//!    [`progress`]: the SIMD lane type the loops are generic over, the ideal gas and its
//!    uniform states, the scheme's choices the scene names and the engine implements,
//!    the NPY format, the atomic write of every output file, the digest, what made an
//!    output, and progress bars;
//! 2. [`particles`]: the structure of arrays;
//! 3. [`scene`]: the TOML description of a problem, its keys and checks;
//! 4. [`sph`]: the physics engine: [`sph::neighbors`] and smoothing lengths (or
//!    [`sph::smoothing`]: $h = \eta m/\rho$) → density ([`sph::hydro`]) and the equation
//!    of state ([`gas`]) → forces ([`sph::hydro`], [`sph::dissipation`]);
//! 5. [`exact`]: the exact Riemann solution ([`exact::riemann`]), the sound wave, a
//!    scene's exact solution ([`exact::solution`]) and the error norms against it or a
//!    reference run ([`exact::diagnostics`]);
//! 6. [`initial`]: a scene's particles (or cells) at $t = 0$: two states, regions, a wave, a
//!    smoothed start, or a numpy file;
//! 7. [`finite_volume`]: a second-order finite-volume solution of a scene's Euler
//!    problem, the reference for scenes without an exact solution;
//! 8. [`step`]: the kick-drift-kick integrator ([`step::Simulation`]) and its stability
//!    checks ([`step::stability`]);
//! 9. [`snapshot`]: the snapshot files;
//! 10. [`run`]: the run loop, writing snapshots ([`run::output`]), the conservation log
//!     ([`run::conservation`]) and summaries; [`run::restart`] continues a run from a
//!     snapshot;
//! 11. [`plot`]: PNG figures of profiles, sweeps and power laws;
//! 12. [`study`]: sweeps and their analyses, shards, and the scaling measurement;
//! 13. [`cli`]: the command line, with the `exact`, `compare`, `reference` and `plot`
//!     subcommands ([`cli::postprocess`]), `sweep` ([`cli::sweep`]) and `scaling`;
//! 14. [`testing`]: what only tests and benches use.
//!
//! The crate root holds what every layer may use: [`counted`], [`message_of`],
//! [`PAR_MIN_LEN`] and the [`note!`] macro; [`say!`] prints through [`cli`], so only the
//! command line uses it.
//!
//! Every item has one public path, the one its folder shows (`sph1d::sph::kernel`,
//! `sph1d::step::Simulation`).
#![deny(missing_docs)]

pub mod atomic;
pub mod cli;
pub mod exact;
pub mod finite_volume;
pub mod fnv;
pub mod gas;
pub mod initial;
pub mod lanes;
pub mod npy;
pub mod particles;
pub mod plot;
pub mod progress;
pub mod provenance;
pub mod run;
pub mod scene;
pub mod scheme;
pub mod snapshot;
pub mod sph;
pub mod step;
pub mod study;
pub mod testing;

/// Smallest number of particles a rayon task handles in the per-particle loops: enough
/// work to amortise the task's cost, small enough to balance two cores at N = 3600.
pub const PAR_MIN_LEN: usize = 512;

/// `count` and `noun`, plural unless the count is 1, for messages: "1 thread",
/// "2 threads", "0 runs", "1 byte".
pub fn counted(count: impl std::fmt::Display, noun: &str) -> String {
    let count = count.to_string();
    match count.as_str() {
        "1" => format!("1 {noun}"),
        _ => format!("{count} {noun}s"),
    }
}

/// The message of an error and its causes, `: `-separated, each cause once: a cause
/// whose text the message already shows (quoting aside) is not repeated. What the
/// command line prints for an error, and a sweep's `error` column.
pub fn message_of(error: &(dyn std::error::Error + 'static)) -> String {
    let mut text = String::new();
    let mut next = Some(error);
    while let Some(cause) = next {
        next = cause.source();
        let part = cause.to_string();
        if text.replace('`', "").contains(&part.replace('`', "")) {
            continue;
        }
        if !text.is_empty() {
            text.push_str(": ");
        }
        text.push_str(&part);
    }
    text
}

/// Prints a line of results on stdout ([`cli::say`]): a closed pipe (`sph1d ... |
/// head`) is ignored instead of panicking as `println!` does, and any other failure (a
/// full disk) makes the command end with exit 1 once it is done.
#[macro_export]
macro_rules! say {
    ($($arg:tt)*) => {
        $crate::cli::say(format_args!($($arg)*))
    };
}

/// Prints a line of status, progress or warning on stderr (`wrote FILE`, `[3/8] N =
/// ...`, an error message), ignoring a write that fails: `eprintln!` panics on a stderr
/// that is a full disk (`2>/dev/full`), which would replace the exit code the command
/// earned by 101.
#[macro_export]
macro_rules! note {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}
