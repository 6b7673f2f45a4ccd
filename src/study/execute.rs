//! The executor of a sweep: runs the rows of a plan, one or several at a time, each into
//! its folder `runs/NNN`, and returns them with their outcomes, in the plan's order.
//!
//! Each run's step-loop wall time must be its own, so runs at a time each get a pool of
//! their own: `jobs` pools of `threads / jobs` threads ([`job_pools`]), each taking the
//! next row not yet taken (an atomic counter), the finished rows handed back over a
//! channel. Results do not depend on a pool's thread count, bit for bit. By default
//! small runs (at most [`SMALL_RUN`] particles) go one per thread ([`default_jobs`]).
//!
//! A row whose folder holds a finished run of its scene made by this build
//! ([`finished_before`]) is not run again, unless asked ([`Execution::rerun`]): its
//! outcome is that run's record, its wall time and provenance included. A run made by
//! another build (version, commit or lane form, [`Provenance::same_build`]) is run
//! again. Each finished run is reported to the [`Progress`] sink as it ends.
//!
//! A termination signal ([`Execution::interrupt`]) reaches the running runs: each stops
//! at its next step and writes its state as `interrupted_step_NNNNNN.npy`
//! ([`crate::run::interrupt`]), its row [`SweepOutcome::Interrupted`], and no run starts
//! after it. A row whose folder holds such a state of exactly its scene
//! ([`interrupted_before`]) continues from it ([`run::resume`]), unless asked to run
//! again, so the sweep given again goes on where each run stopped.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{mpsc, Arc};

use super::plan::{row_scene, RunRecord, SweepOutcome, SweepPlan, SweepRow};
use super::shard::Shard;
use crate::provenance::Provenance;
use crate::run::{self, Interrupt};
use crate::scene::Scene;

/// The largest particle count of a run that the default `--jobs` runs beside others,
/// one thread each: below it a run's step is short enough that the synchronisation
/// of two threads costs more than it gains (docs/performance.md).
pub const SMALL_RUN: usize = 20_000;

/// Runs at a time when none is asked for: one per thread when every run of `plan` has
/// at most [`SMALL_RUN`] particles, else 1.
pub fn default_jobs(threads: usize, plan: &SweepPlan) -> usize {
    let small = plan
        .combinations()
        .iter()
        .all(|row| row.particles <= SMALL_RUN);
    if small {
        threads
    } else {
        1
    }
}

/// One thread pool per job, each with `threads / jobs` threads; `pool` itself when
/// there is one job.
pub fn job_pools(
    pool: rayon::ThreadPool,
    jobs: usize,
    threads: usize,
) -> Result<Vec<rayon::ThreadPool>, rayon::ThreadPoolBuildError> {
    if jobs <= 1 {
        return Ok(vec![pool]);
    }
    (0..jobs)
        .map(|_| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads / jobs)
                .build()
        })
        .collect()
}

/// Where the executor reports each run as it ends: `done` of `total`, the row's index
/// in the plan, and the row with its outcome. Any `FnMut` of those is one.
pub trait Progress {
    /// Run `index` of the plan ended, the `done`-th of `total`.
    fn finished(&mut self, done: usize, total: usize, index: usize, row: &SweepRow);
}

impl<F: FnMut(usize, usize, usize, &SweepRow)> Progress for F {
    fn finished(&mut self, done: usize, total: usize, index: usize, row: &SweepRow) {
        self(done, total, index, row)
    }
}

/// How a sweep's rows are run.
pub struct Execution<'a> {
    /// Only the rows of this shard, or all of them.
    pub shard: Option<Shard>,
    /// Set by a termination signal: once set, no run starts, the rows not run are left
    /// [`SweepOutcome::NotRun`], and the running runs stop at their next step.
    pub interrupt: Option<Interrupt>,
    /// The pools the runs share, one run at a time each; none: one run at a time in the
    /// current pool.
    pub pools: &'a [rayon::ThreadPool],
    /// Run the rows again whose folder holds a finished run of this build.
    pub rerun: bool,
}

impl Default for Execution<'_> {
    /// Every row, one at a time in the current pool, never stopped, finished runs kept.
    fn default() -> Self {
        Execution {
            shard: None,
            interrupt: None,
            pools: &[],
            rerun: false,
        }
    }
}

/// Runs the rows of `plan` on `base` that `execution` admits, writing each into
/// `out/runs/NNN` (NNN its index in [`SweepPlan::combinations`]'s order), and reports
/// each to `progress` in the order they finish; returns the rows with their indices,
/// in the plan's order.
pub fn execute(
    base: &Scene,
    plan: &SweepPlan,
    out: &Path,
    execution: &Execution,
    progress: &mut dyn Progress,
) -> Vec<(usize, SweepRow)> {
    let mut rows: Vec<(usize, SweepRow)> = plan
        .combinations()
        .into_iter()
        .enumerate()
        .filter(|(index, _)| execution.shard.is_none_or(|shard| shard.holds(*index)))
        .collect();
    let total = rows.len();
    let pools = execution.pools;
    let interrupt = execution.interrupt.as_ref();
    let stop = || interrupt.and_then(Interrupt::signal).is_some();
    if pools.len() <= 1 {
        for (done, (index, row)) in rows.iter_mut().enumerate() {
            if stop() {
                break;
            }
            match pools.first() {
                Some(pool) => pool.install(|| run_row(base, out, *index, row, execution)),
                None => run_row(base, out, *index, row, execution),
            }
            progress.finished(done + 1, total, *index, row);
        }
        return rows;
    }
    let planned = rows.clone();
    let next = AtomicUsize::new(0);
    let (finished, results) = mpsc::channel::<(usize, SweepRow)>();
    std::thread::scope(|scope| {
        for pool in pools {
            let finished = finished.clone();
            let (planned, next, stop) = (&planned, &next, &stop);
            scope.spawn(move || {
                while !stop() {
                    let slot = next.fetch_add(1, Ordering::Relaxed);
                    let Some((index, row)) = planned.get(slot) else {
                        break;
                    };
                    let mut row = row.clone();
                    pool.install(|| run_row(base, out, *index, &mut row, execution));
                    if finished.send((slot, row)).is_err() {
                        break;
                    }
                }
            });
        }
        drop(finished);
        for (done, (slot, row)) in results.iter().enumerate() {
            rows[slot].1 = row;
            let (index, row) = &rows[slot];
            progress.finished(done + 1, total, *index, row);
        }
    });
    rows
}

/// Runs `row` (number `index` of the plan) into `out/runs/NNN`, or takes the record of
/// the finished run there, or continues its interrupted run (neither when
/// [`Execution::rerun`]), and sets its outcome.
fn run_row(base: &Scene, out: &Path, index: usize, row: &mut SweepRow, execution: &Execution) {
    let folder = run_folder(out, index);
    let rerun = execution.rerun;
    row.outcome = match row_scene(base, row) {
        Ok(scene) => {
            row.smoothing = scene.sph.smoothing_scale();
            // runs/NNN is the sweep's own: a new sweep replaces whatever ran there.
            let options = run::RunOptions {
                overwrite: true,
                interrupt: execution.interrupt.clone(),
                ..run::RunOptions::default()
            };
            match finished_before(&folder, &scene).filter(|_| !rerun) {
                Some(record) => SweepOutcome::Recorded(Box::new(record)),
                None => match interrupted_before(&folder, &scene).filter(|_| !rerun) {
                    Some(state) => SweepOutcome::of_run(run::resume(
                        &state,
                        &run::restart::Changes::default(),
                        &folder,
                        &options,
                    )),
                    None => SweepOutcome::of_run(run::run(&scene, &folder, &options)),
                },
            }
        }
        Err(error) => SweepOutcome::Rejected(Arc::new(error)),
    };
}

/// The state a run of exactly `scene` wrote in `folder` when a signal stopped it: the
/// `interrupted_step_NNNNNN.npy` of the highest step whose stored scene is `scene`'s
/// text, if there is one.
pub fn interrupted_before(folder: &Path, scene: &Scene) -> Option<PathBuf> {
    let text = scene.to_toml();
    let mut states: Vec<(String, PathBuf)> = std::fs::read_dir(folder)
        .ok()?
        .filter_map(|entry| {
            let entry = entry.ok()?;
            let name = entry.file_name().into_string().ok()?;
            let digits = name
                .strip_prefix("interrupted_step_")?
                .strip_suffix(".npy")?;
            let step = (digits.len() >= 6 && digits.bytes().all(|b| b.is_ascii_digit()))
                .then(|| format!("{digits:0>20}"))?;
            entry
                .file_type()
                .ok()?
                .is_file()
                .then(|| (step, entry.path()))
        })
        .collect();
    states.sort();
    states
        .into_iter()
        .rev()
        .find(|(_, path)| crate::snapshot::read_scene(path).is_ok_and(|stored| stored == text))
        .map(|(_, path)| path)
}

/// The folder of the sweep's run number `index`: `out/runs/NNN`.
pub fn run_folder(out: &Path, index: usize) -> PathBuf {
    out.join("runs").join(format!("{index:03}"))
}

/// The record of a run of `scene` that this build finished in `folder`, if there is
/// one: its `summary.json` names the scene, its particle count, its end time and a
/// provenance of this build ([`Provenance::same_build`]), and its snapshot at the end
/// time holds exactly `scene` (every setting, varied or not).
pub fn finished_before(folder: &Path, scene: &Scene) -> Option<RunRecord> {
    let bytes = crate::input::read(&folder.join("summary.json")).ok()?;
    let summary: serde_json::Value = serde_json::from_slice(&bytes).ok()?;
    let matches = summary.get("scene")?.as_str()? == scene.name
        && summary.get("particles")?.as_u64()? == scene.particles as u64
        && summary.get("time")?.as_f64()?.to_bits() == scene.t_end.to_bits();
    if !matches {
        return None;
    }
    let record: RunRecord = serde_json::from_value(summary).ok()?;
    if !record.provenance.same_build(&Provenance::current()) {
        return None;
    }
    let stored = crate::snapshot::read_scene(&folder.join(run::snapshot_name(1))).ok()?;
    (stored == scene.to_toml()).then_some(record)
}
