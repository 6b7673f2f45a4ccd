//! Keeping the pool's other workers awake through a step.
//!
//! A step is a chain of about eight parallel passes with short serial stretches between
//! them. Between two passes, rayon's idle workers yield a few dozen times and then go to
//! sleep, and waking a sleeping worker takes the kernel tens of microseconds (more on a
//! virtual machine), while at N = 3600 a whole pass lasts a few hundred: at small N the
//! wake-ups were a large part of a 2-thread step. [`with_workers_spinning`] runs a
//! closure while every other worker of the current pool polls rayon's queues, taking
//! each piece of work as soon as it is posted, the way persistent workers with spin
//! barriers would; they return to rayon's own idling when the closure returns.
//!
//! A spinner gives up after [`MAX_IDLE`] without finding work, and after [`MAX_SPIN`]
//! in all (by then a step is long enough that wake-ups no longer matter). A worker can
//! pick up a spinner while it waits inside a job of its own (with more than two threads,
//! or when several runs share one pool); that job then resumes only when the spinner
//! returns, so the bounds turn what would otherwise wait for the other step's end, and
//! possibly for that very job, into a delay of at most [`MAX_SPIN`] plus the piece of
//! work the spinner is running: never a deadlock.
//!
//! Which worker runs which piece never changes a result: every sum in the passes has an
//! order fixed by the slots alone.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Idle polls between two yields of the processor to the operating system, so that a
/// spinning worker lets other threads of the process (the snapshot writer) run.
const POLLS_PER_OS_YIELD: u32 = 64;

/// How long a spinner polls without finding work before it returns to rayon's own
/// idling: longer than the serial stretches between the passes of a step (tens of
/// microseconds), short next to a step.
pub const MAX_IDLE: Duration = Duration::from_millis(1);

/// How long a spinner polls at most: a step of N = 36 000 on two threads takes about
/// 5 ms.
pub const MAX_SPIN: Duration = Duration::from_millis(50);

/// Runs `work` on the current thread while the other workers of the current rayon pool
/// spin, taking the pool's pending work at once; `work`'s result. With one thread, or
/// outside a pool of more than one, just runs `work`.
pub fn with_workers_spinning<T: Send>(work: impl FnOnce() -> T + Send) -> T {
    let threads = rayon::current_num_threads();
    let owner = rayon::current_thread_index();
    if threads < 2 || owner.is_none() {
        return work();
    }
    let done = AtomicBool::new(false);
    rayon::scope(|scope| {
        for _ in 1..threads {
            scope.spawn(|_| spin_until(&done, owner));
        }
        let result = work();
        done.store(true, Ordering::Release);
        result
    })
}

/// Polls the pool for work until `done`, until it has found none for [`MAX_IDLE`], or
/// for [`MAX_SPIN`] in all.
/// The thread that runs `work` (`owner`) may pick up a spinner itself while it waits for
/// a pass; it leaves at once, since spinning there would wait for its own work.
fn spin_until(done: &AtomicBool, owner: Option<usize>) {
    if rayon::current_thread_index() == owner {
        return;
    }
    let started = Instant::now();
    let mut idle_polls = 0u32;
    let mut idle_since = started;
    while !done.load(Ordering::Acquire) {
        match rayon::yield_now() {
            Some(rayon::Yield::Executed) => {
                idle_polls = 0;
                if started.elapsed() > MAX_SPIN {
                    return;
                }
            }
            _ => {
                if idle_polls == 0 {
                    idle_since = Instant::now();
                }
                idle_polls += 1;
                if idle_polls.is_multiple_of(POLLS_PER_OS_YIELD) {
                    if idle_since.elapsed() > MAX_IDLE || started.elapsed() > MAX_SPIN {
                        return;
                    }
                    std::thread::yield_now();
                } else {
                    std::hint::spin_loop();
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rayon::prelude::*;

    #[test]
    fn work_runs_once_and_parallel_passes_inside_complete() {
        for threads in [1, 2, 4] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let total: u64 = pool.install(|| {
                (0..200)
                    .map(|round| {
                        with_workers_spinning(|| {
                            (0..10_000u64)
                                .into_par_iter()
                                .map(|i| i * round)
                                .sum::<u64>()
                        })
                    })
                    .sum()
            });
            let expected: u64 = (0..200).map(|r| r * (0..10_000u64).sum::<u64>()).sum();
            assert_eq!(total, expected, "{threads} threads");
        }
        // Outside any pool: runs the work directly.
        assert_eq!(with_workers_spinning(|| 7), 7);
    }

    /// Several spinning steps at once in one pool, each with nested parallel work, so
    /// that workers can pick up spinners while inside jobs of their own: all complete,
    /// with the right sums. (With the idle bound lifted it also completed in the one
    /// try made: the cycle it guards against needs an unlucky interleaving.)
    #[test]
    fn concurrent_spinning_steps_in_one_pool_complete() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(4)
            .build()
            .unwrap();
        let step = |round: u64| {
            with_workers_spinning(|| {
                (0..20_000u64)
                    .into_par_iter()
                    .map(|i| {
                        (0..8u64)
                            .into_par_iter()
                            .map(|j| i ^ j ^ round)
                            .sum::<u64>()
                    })
                    .sum::<u64>()
            })
        };
        let serial = |round: u64| -> u64 {
            (0..20_000u64)
                .map(|i| (0..8u64).map(|j| i ^ j ^ round).sum::<u64>())
                .sum()
        };
        let totals: Vec<u64> = pool.install(|| {
            (0..12u64)
                .into_par_iter()
                .map(|run| (0..10).map(|r| step(run * 10 + r)).sum())
                .collect()
        });
        for (run, total) in totals.into_iter().enumerate() {
            let expected: u64 = (0..10).map(|r| serial(run as u64 * 10 + r)).sum();
            assert_eq!(total, expected, "run {run}");
        }
    }
}
