//! sph1d: fast, data-oriented, parallel 1D Smoothed Particle Hydrodynamics.
//!
//! Data flows one way, and the modules depend on each other in that order:
//! [`scene`] (TOML) → [`particles`] (structure of arrays) → [`neighbors`] and smoothing
//! lengths (or [`smoothing`]: $h = \eta m/\rho$) → density ([`hydro`]) and [`eos`] → forces ([`hydro`]) → [`integrate`]
//! (kick-drift-kick) → [`snapshot`] (written by [`output`]), the [`conservation`] log
//! and [`run`] summaries; [`restart`] continues a run from a snapshot; [`cli`] drives it.
//! The exact
//! solution ([`riemann`]) gives the error norms of [`diagnostics`]; [`postprocess`] holds
//! the `exact`, `compare` and `plot` subcommands, which draw with [`plot`]; [`sweep`] times
//! and scores many runs against each other.
#![deny(missing_docs)]

pub mod cli;
pub mod conservation;
pub mod diagnostics;
pub mod dissipation;
pub mod eos;
pub mod hydro;
pub mod integrate;
pub mod kernel;
pub mod memory;
pub mod neighbors;
pub mod output;
pub mod particles;
pub mod plot;
pub mod postprocess;
pub mod restart;
pub mod riemann;
pub mod run;
pub mod scene;
pub mod smoothing;
pub mod snapshot;
pub mod stability;
pub mod sweep;

/// Smallest number of particles a rayon task handles in the per-particle loops: enough
/// work to amortise the task's cost, small enough to balance two cores at N = 3600.
pub const PAR_MIN_LEN: usize = 512;

/// Prints a line on stdout, ignoring a closed pipe (`sph1d ... | head`) instead of
/// panicking as `println!` does.
#[macro_export]
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}
