//! How many runs of a sweep go at a time (`--jobs`), the thread pool of each, and how
//! the outputs' titles name them: `jobs` pools of `threads / jobs` threads, each taking
//! the next run not yet taken ([`super::run_sweep_indices`]).

use anyhow::Context as _;

use super::SweepPlan;

/// "1 thread", "2 threads"; with several jobs, "2 runs at a time, 1 thread each".
pub(super) fn threads_text(threads: usize, jobs: usize) -> String {
    match jobs {
        1 => crate::counted(threads, "thread"),
        jobs => format!(
            "{jobs} runs at a time, {} each",
            crate::counted(threads / jobs, "thread")
        ),
    }
}

/// The largest particle count of a run that the default `--jobs` runs beside others,
/// one thread each: below it a run's step is short enough that the synchronisation
/// of two threads costs more than it gains (docs/performance.md).
pub const SMALL_RUN: usize = 20_000;

/// Runs at a time: `--jobs`, at most the thread count; by default one per thread when
/// every run of `plan` has at most [`SMALL_RUN`] particles, else 1.
pub(super) fn jobs_of(
    jobs: Option<u16>,
    threads: usize,
    plan: &SweepPlan,
) -> anyhow::Result<usize> {
    match jobs {
        Some(jobs) if jobs as usize > threads => Err(crate::cli::BadInput(format!(
            "--jobs {jobs}: more runs at a time than the sweep's {} (each run needs one;              give --threads)",
            threads_text(threads, 1)
        ))
        .into()),
        Some(jobs) => Ok(jobs as usize),
        None => {
            let small = plan.combinations().iter().all(|row| row.particles <= SMALL_RUN);
            Ok(if small { threads } else { 1 })
        }
    }
}

/// One thread pool per job, each with `threads / jobs` threads; the sweep's own `pool`
/// when there is one job.
pub(super) fn job_pools(
    pool: rayon::ThreadPool,
    jobs: usize,
    threads: usize,
) -> anyhow::Result<Vec<rayon::ThreadPool>> {
    if jobs == 1 {
        return Ok(vec![pool]);
    }
    (0..jobs)
        .map(|_| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads / jobs)
                .build()
                .context("cannot start the worker threads of a sweep job")
        })
        .collect()
}
