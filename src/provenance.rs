//! What made an output: the sph1d version, the commit it was built from, the form of
//! its lane type and the thread count of the run's pool. `summary.json`, `sweep.csv`,
//! `shard.json` and every snapshot (its `provenance` field) record it, so that a
//! result says which build and pool produced it, and a sweep can tell a run of another
//! build from its own ([`Provenance::same_build`]).
//!
//! The lane form is read through [`lane_form`] alone: the form chosen when the program
//! started ([`crate::lanes::LaneForm::chosen`]).
//!
//! ```
//! let made = sph1d::provenance::Provenance::of_this_build(2);
//! assert_eq!(made.version, env!("CARGO_PKG_VERSION"));
//! assert!(made.same_build(&sph1d::provenance::Provenance::of_this_build(1)));
//! ```

use serde::{Deserialize, Serialize};

/// The version of this build (`Cargo.toml`).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The commit this build was made from: `git rev-parse --short=12 HEAD`, with
/// `-modified` when the tracked sources differed from it, or `unknown` outside a git
/// checkout (`src/build.rs`).
pub const COMMIT: &str = env!("SPH1D_COMMIT");

/// The form of the lanes the pair loops run on in this process: the widest this
/// processor has, or the one `SPH1D_LANES` forces (`avx512`, `avx2` or `portable`,
/// [`crate::lanes::LaneForm::chosen`]).
pub fn lane_form() -> &'static str {
    crate::lanes::LaneForm::chosen().name()
}

/// The build and the thread count behind an output.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Provenance {
    /// sph1d's version, [`VERSION`].
    pub version: String,
    /// The commit of the build, [`COMMIT`].
    pub commit: String,
    /// The lane form, [`lane_form`].
    pub lanes: String,
    /// Worker threads of the run's pool.
    pub threads: usize,
}

impl Provenance {
    /// This build, with `threads` worker threads.
    pub fn of_this_build(threads: usize) -> Provenance {
        Provenance {
            version: VERSION.to_string(),
            commit: COMMIT.to_string(),
            lanes: lane_form().to_string(),
            threads,
        }
    }

    /// This build, with the thread count of the rayon pool the caller runs in
    /// (`rayon::current_num_threads`).
    pub fn current() -> Provenance {
        Provenance::of_this_build(rayon::current_num_threads())
    }

    /// Whether `other` was made by the same build (version, commit and lane form; the
    /// thread count may differ, as results do not depend on it).
    pub fn same_build(&self, other: &Provenance) -> bool {
        (&self.version, &self.commit, &self.lanes) == (&other.version, &other.commit, &other.lanes)
    }

    /// The one-line text of `sph1d --version` and of the outputs' titles: `0.1.0
    /// (commit 52d4239abcde, avx2 lanes, 2 threads)`.
    pub fn describe(&self) -> String {
        format!(
            "{} (commit {}, {} lanes, {})",
            self.version,
            self.commit,
            self.lanes,
            crate::counted(self.threads, "thread")
        )
    }
}
