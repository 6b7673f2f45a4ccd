//! The integration tests, one binary: each file of `tests/` is a module of it, so the
//! library links once (ripgrep's `tests/tests.rs`). Shared helpers are in `common`.

mod common;

mod cli;
mod completions;
mod conventions;
mod files;
mod finders;
mod folders;
mod golden;
mod help;
mod kill;
mod layers;
mod limits;
mod messages;
mod nothing_lost;
mod options;
mod outputs;
mod physics;
mod postprocess;
mod properties;
mod readme;
mod reference;
mod reference_solver;
mod refusals;
mod restart;
mod restart_folders;
mod scaling;
mod scenes;
mod shards;
mod smoothing;
mod snapshot_format;
mod stability;
mod stopping;
mod studies;
mod sweep_safety;
mod sweeps;
mod toro;
