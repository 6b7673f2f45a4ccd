//! The partitioned step: every thread of the current rayon pool runs the passes of a
//! step back to back, with a barrier between two passes where the second reads what
//! the first wrote for the neighbours' slots.
//!
//! A step is one [`rayon::broadcast`] ([`on_every_thread`]): one job per thread of the
//! pool, so `--threads` and `RAYON_NUM_THREADS` keep their meaning. Inside it the
//! threads wait for each other at a [`Barrier`] (tens of nanoseconds when they arrive
//! together) instead of forking and joining a pass's tasks through rayon's queues.
//!
//! **Chunks.** Within a pass the threads take chunks of whole force tiles
//! ([`crate::sph::hydro::TILE`] slots, so that the force loop's sums keep the order the
//! tiles fix) from a shared counter ([`Claims`]) until none is left: a thread that is
//! woken late or taken off its core by another process leaves its chunks to the
//! others instead of holding every thread at the next barrier. Which thread computes
//! a slot never changes a result: every pass is a gather whose sums have an order
//! fixed by the slots alone, and the reductions over chunks and threads (the smallest
//! time step, the first failing slot, the largest $h$, the count of slots out of
//! order) do not depend on how the slots are grouped.
//!
//! **Columns.** [`Column`] is the one place where the threads share the state's
//! columns: within a pass each thread writes only the slots of its own chunks
//! ([`Column::write`]) and reads whole only the columns no thread writes in that pass
//! ([`Column::read`]); the barrier between two passes orders the writes of one before
//! the reads of the next.
//!
//! **Deadlock freedom.** The jobs of one broadcast never wait for rayon's work (no
//! parallel iterator, no join, no yield to rayon inside): each runs to its end once
//! started. Rayon queues every broadcast on every thread at once and in the same order
//! (first in, first out), so two steps that share a pool (two simulations stepped from
//! two threads) run one after the other on every thread, never each waiting for the
//! other's job.

use std::marker::PhantomData;
use std::ops::Range;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Condvar, Mutex, PoisonError};
use std::time::{Duration, Instant};

use crate::sph::hydro::TILE;

/// How long a waiting thread polls before it sleeps until the phase is done: longer
/// than the wait for a balanced phase's last chunk on a quiet machine (a few
/// microseconds), short enough that a thread waiting for one the operating system has
/// taken off its core (another process running) gives its core back soon.
const SPIN: Duration = Duration::from_micros(50);

/// Polls between two looks at the clock while spinning.
const POLLS_PER_CLOCK: u32 = 64;

/// The phases of a pass whose slots the threads claim chunk by chunk ([`Claims`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Phase {
    Drift,
    Density,
    Extents,
    Forces,
    Switch,
}

/// Chunks a pass's slots are claimed in, per thread and phase: enough that a thread
/// which starts late or is taken off its core leaves its share to the others, few
/// enough that the claims and each chunk's set-up cost nothing next to its work.
const CHUNKS_PER_THREAD: usize = 8;

/// The chunks of slots the threads of a pass take, phase by phase, and the gate between
/// two phases. Each chunk is whole force tiles ([`TILE`] slots, the last one may be
/// shorter); a thread takes the next unclaimed chunk of the phase ([`Claims::next`])
/// until none is left, marking each done when its writes and its report are made
/// ([`Claims::finish`]), then waits until every chunk of the phase is done
/// ([`Claims::wait`]) before it reads what other chunks wrote. The gate counts chunks,
/// not threads: a thread that starts late (rayon wakes a sleeping thread in tens of
/// microseconds) finds the early phases done by the others and joins where they are.
/// Which thread takes a chunk never changes a result (module docs); on one thread the
/// chunk is every slot.
#[derive(Debug)]
pub(super) struct Claims {
    next: [AtomicUsize; 5],
    done: [AtomicUsize; 5],
    slots: usize,
    chunk: usize,
    chunks: usize,
    /// Threads asleep in [`Claims::wait`].
    sleepers: AtomicUsize,
    lock: Mutex<()>,
    woken: Condvar,
}

impl Claims {
    /// The claims of `slots` slots for `threads` threads.
    pub(super) fn new(slots: usize, threads: usize) -> Claims {
        let tiles = slots.div_ceil(TILE);
        let chunk = if threads < 2 {
            slots.max(1)
        } else {
            (tiles / (CHUNKS_PER_THREAD * threads)).max(1) * TILE
        };
        Claims {
            next: Default::default(),
            done: Default::default(),
            slots,
            chunk,
            chunks: slots.div_ceil(chunk),
            sleepers: AtomicUsize::new(0),
            lock: Mutex::new(()),
            woken: Condvar::new(),
        }
    }

    /// The next unclaimed chunk of `phase`, if any is left.
    pub(super) fn next(&self, phase: Phase) -> Option<Range<usize>> {
        // Relaxed: the gate between the phases orders the chunks' writes and reads.
        let start = self.next[phase as usize].fetch_add(self.chunk, Ordering::Relaxed);
        (start < self.slots).then(|| start..(start + self.chunk).min(self.slots))
    }

    /// Marks one chunk of `phase` done: every write made for it before the call is
    /// seen by every thread after its [`Claims::wait`] of the phase. The last chunk
    /// wakes the threads asleep there.
    pub(super) fn finish(&self, phase: Phase) {
        if self.done[phase as usize].fetch_add(1, Ordering::SeqCst) + 1 == self.chunks
            && self.sleepers.load(Ordering::SeqCst) > 0
        {
            let _guard = self.lock.lock().unwrap_or_else(PoisonError::into_inner);
            self.woken.notify_all();
        }
    }

    /// Waits until every chunk of `phase` is done, spinning for [`SPIN`], then asleep.
    /// A sleeper counts itself, then looks at the count of done chunks, under the lock
    /// it waits on, and the last chunk's [`Claims::finish`] adds to that count before
    /// it looks at the sleepers (all sequentially consistent): either it sees the
    /// sleeper, or the sleeper sees the phase done.
    pub(super) fn wait(&self, phase: Phase) {
        let done = || self.done[phase as usize].load(Ordering::SeqCst) >= self.chunks;
        let started = Instant::now();
        let mut polls = 0u32;
        while !done() {
            polls += 1;
            if polls.is_multiple_of(POLLS_PER_CLOCK) && started.elapsed() > SPIN {
                break;
            }
            std::hint::spin_loop();
        }
        if done() {
            return;
        }
        let mut guard = self.lock.lock().unwrap_or_else(PoisonError::into_inner);
        self.sleepers.fetch_add(1, Ordering::SeqCst);
        while !done() {
            guard = self
                .woken
                .wait(guard)
                .unwrap_or_else(PoisonError::into_inner);
        }
        self.sleepers.fetch_sub(1, Ordering::SeqCst);
    }
}

/// Runs `op(thread, threads)` once on every thread of the current rayon pool (on the
/// calling thread alone for a pool of one) and returns the results in thread order.
/// `op` must not wait for rayon's work (module docs).
pub(super) fn on_every_thread<R: Send>(op: impl Fn(usize, usize) -> R + Sync) -> Vec<R> {
    let threads = rayon::current_num_threads();
    if threads < 2 {
        return vec![op(0, 1)];
    }
    rayon::broadcast(|context| op(context.index(), context.num_threads()))
}

/// A column of the state (a slice of one field, one entry per slot), shared by the
/// threads of a partitioned step. The borrow it was made from is held for as long as
/// the column lives, so nothing outside the step can touch the slots meanwhile.
pub(super) struct Column<'a, T> {
    start: *mut T,
    len: usize,
    borrowed: PhantomData<&'a mut [T]>,
}

// SAFETY: a column is a `&mut [T]` shared between threads under the discipline of
// `read` and `write`, which keeps every access either shared and read-only or exclusive
// to one thread, as for a `&[T]` (needs `T: Sync`) or a `&mut [T]` (needs `T: Send`).
unsafe impl<T: Send + Sync> Sync for Column<'_, T> {}
// SAFETY: as above; the column only refers to the borrowed slice.
unsafe impl<T: Send + Sync> Send for Column<'_, T> {}

impl<'a, T> Column<'a, T> {
    /// The column of `values`, borrowed for the column's life.
    pub(super) fn new(values: &'a mut [T]) -> Self {
        Column {
            start: values.as_mut_ptr(),
            len: values.len(),
            borrowed: PhantomData,
        }
    }

    /// Number of slots.
    pub(super) fn len(&self) -> usize {
        self.len
    }

    /// Every slot, to read.
    ///
    /// # Safety
    /// No thread may write any slot of the column while the returned slice lives (the
    /// column is read-only in the current pass).
    pub(super) unsafe fn read(&self) -> &[T] {
        // SAFETY: `start` and `len` come from a live `&'a mut [T]`; the caller
        // guarantees that no write overlaps the shared borrow.
        unsafe { std::slice::from_raw_parts(self.start, self.len) }
    }

    /// The slots of `range`, to write.
    ///
    /// # Safety
    /// `range` must be the calling thread's own in the current pass: no other thread
    /// may read or write any of its slots while the returned slice lives, and the caller
    /// holds no other borrow of them.
    #[allow(clippy::mut_from_ref)]
    pub(super) unsafe fn write(&self, range: Range<usize>) -> &mut [T] {
        assert!(range.start <= range.end && range.end <= self.len);
        // SAFETY: in bounds (checked above) of a live `&'a mut [T]`, and exclusive to
        // this thread by the caller's guarantee.
        unsafe { std::slice::from_raw_parts_mut(self.start.add(range.start), range.len()) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The chunks of a phase cover every slot once, in order, each of whole tiles, and
    /// the phases are claimed apart; one thread takes every slot at once.
    #[test]
    fn claims_cover_every_slot_once_in_whole_tiles() {
        for (n, threads) in [
            (0, 1),
            (100, 2),
            (3600, 1),
            (3600, 2),
            (3600, 3),
            (36_000, 2),
            (1000, 8),
        ] {
            let claims = Claims::new(n, threads);
            let mut next = 0;
            let mut chunks = 0;
            while let Some(chunk) = claims.next(Phase::Forces) {
                assert_eq!(chunk.start, next, "n {n}, {threads} threads");
                assert!(chunk.start % TILE == 0 && !chunk.is_empty());
                assert!(chunk.end % TILE == 0 || chunk.end == n);
                next = chunk.end;
                chunks += 1;
            }
            assert_eq!(next, n);
            if threads == 1 {
                assert!(chunks <= 1);
            }
            assert_eq!(
                claims.next(Phase::Drift).map(|c| c.start),
                (n > 0).then_some(0)
            );
        }
        // 15 tiles on 2 threads: one tile a chunk, so a late thread loses little.
        assert_eq!(
            Claims::new(15 * TILE, 2).next(Phase::Density),
            Some(0..TILE)
        );
    }

    /// The gate orders every chunk's writes before every read of the next phase, pass
    /// after pass, also when a thread starts after the others have done the first
    /// phase.
    #[test]
    fn the_gate_separates_phases() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .unwrap();
        let slots = 40 * TILE;
        let (mut written, mut seen) = (vec![0u64; slots], vec![0u64; slots]);
        for pass in 1..=200u64 {
            let claims = Claims::new(slots, 3);
            let (written_column, seen_column) = (Column::new(&mut written), Column::new(&mut seen));
            pool.install(|| {
                on_every_thread(|t, _| {
                    if t == 2 && pass % 50 == 0 {
                        std::thread::sleep(Duration::from_millis(2));
                    }
                    while let Some(chunk) = claims.next(Phase::Drift) {
                        // SAFETY: the chunk's own slots, in the phase that writes them.
                        for (s, w) in unsafe { written_column.write(chunk.clone()) }
                            .iter_mut()
                            .enumerate()
                        {
                            *w = pass * (chunk.start + s) as u64;
                        }
                        claims.finish(Phase::Drift);
                    }
                    claims.wait(Phase::Drift);
                    while let Some(chunk) = claims.next(Phase::Density) {
                        // SAFETY: `written` is read-only in this phase, `seen` written
                        // for the chunk's own slots.
                        let total: u64 = unsafe { written_column.read() }.iter().sum();
                        unsafe { seen_column.write(chunk) }.fill(total);
                        claims.finish(Phase::Density);
                    }
                    claims.wait(Phase::Density);
                })
            });
            let expected = pass * (slots as u64 * (slots as u64 - 1) / 2);
            assert!(seen.iter().all(|&v| v == expected), "pass {pass}");
        }
    }
}
