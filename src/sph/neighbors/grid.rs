//! The counting-sort cell grid and the window finder it enables.
//!
//! **Ordering.** The domain is cut into $N_c = N$ cells of width $L/N_c$; particles are
//! binned by $c_i = \lfloor x_i N_c / L \rfloor$ with a counting sort (histogram, prefix
//! sum, stable scatter of slot numbers), then each cell's few particles are sorted by
//! $(x, \mathrm{id})$. The result is a permutation that puts the slots in position
//! order, in $O(N)$. The integrator applies it whenever the slots are no longer in
//! cyclic position order (checked every step, $O(N)$), which in 1D is rare: particles
//! seldom overtake each other, and a particle wrapping round $0 \equiv L$ keeps the
//! cyclic order.
//!
//! **Finding.** With slots in cyclic position order, the $k$ nearest of slot $r$ are a
//! contiguous run of slots $r - a, \dots, r + b$ with $a + b = k$: walking out from $r$,
//! the next-nearest is always the nearer of the two frontier slots $r - a - 1$ and
//! $r + b + 1$ (ties to the smaller id). That is $O(k)$ per particle, with no candidate
//! outside the run ever examined, instead of scanning whole adjacent cells (at an 8:1
//! density contrast a cell of width $2h_{\max}$ holds about ten times $k$ candidates).
//! The smoothing lengths need only the run's ends, and the run of slot $r + 1$ is that
//! of slot $r$ moved right by a few slots: each task merges once, for the first slot of
//! its range, then slides the run slot by slot (until every slot in it comes before the
//! two slots just outside it), $O(1)$ amortised per particle.
//! Exactly coincident particles are the one case where the run may differ from the
//! reference's choice among equals.

use rayon::prelude::*;

use super::list::{NeighborFinder, NeighborList};
use super::ring::{nearer, periodic_distance};
use super::support::SupportCounts;

/// Counting sort of particles into cells, producing a position-order permutation.
#[derive(Clone, Debug, Default)]
pub struct CellGrid {
    /// First entry of each cell in `order`; length $N_c + 1$.
    cell_start: Vec<usize>,
    /// Cell of each slot.
    cell_of: Vec<u32>,
    /// Slots in position order.
    order: Vec<u32>,
}

impl CellGrid {
    /// The permutation that sorts slots by `(position, id)`: slot `s` of the sorted
    /// state is slot `order[s]` of the current one. Positions must lie in `[0, length)`.
    pub fn position_order(&mut self, position: &[f64], id: &[u32], length: f64) -> &[u32] {
        let n = position.len();
        let cells = n.max(1);
        let scale = cells as f64 / length;
        self.cell_of.resize(n, 0);
        self.cell_of
            .par_iter_mut()
            .zip(position.par_iter())
            .with_min_len(crate::PAR_MIN_LEN)
            .for_each(|(c, &x)| *c = ((x * scale) as usize).min(cells - 1) as u32);
        self.cell_start.clear();
        self.cell_start.resize(cells + 1, 0);
        for &c in &self.cell_of {
            self.cell_start[c as usize + 1] += 1;
        }
        for c in 0..cells {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.order.resize(n, 0);
        // Scatter with a moving cursor per cell: reuse `cell_start[c]` and restore after.
        for (slot, &c) in self.cell_of.iter().enumerate() {
            let cursor = &mut self.cell_start[c as usize];
            self.order[*cursor] = slot as u32;
            *cursor += 1;
        }
        for c in (1..=cells).rev() {
            self.cell_start[c] = self.cell_start[c - 1];
        }
        self.cell_start[0] = 0;
        let key = |s: u32| (position[s as usize], id[s as usize]);
        for c in 0..cells {
            let run = &mut self.order[self.cell_start[c]..self.cell_start[c + 1]];
            // Insertion sort: cells hold a handful of particles.
            for a in 1..run.len() {
                let mut b = a;
                while b > 0 && key(run[b]) < key(run[b - 1]) {
                    run.swap(b, b - 1);
                    b -= 1;
                }
            }
        }
        &self.order
    }
}

/// Number of places where the cyclic sequence of `(position, id)` descends. A sequence
/// is in cyclic position order exactly when this is at most 1.
pub fn cyclic_descents(position: &[f64], id: &[u32]) -> usize {
    let n = position.len();
    (0..n)
        .into_par_iter()
        .with_min_len(crate::PAR_MIN_LEN)
        .filter(|&s| {
            let t = if s + 1 == n { 0 } else { s + 1 };
            (position[t], id[t]) < (position[s], id[s])
        })
        .count()
}

/// Visits the `k` nearest of slot `r`, nearest first, as `(slot, distance)`, and returns
/// how many of them lie before `r` (the rest lie after it). Requires cyclic position
/// order and `2k < N`.
#[inline]
pub fn visit_k_nearest(
    position: &[f64],
    id: &[u32],
    length: f64,
    k: usize,
    r: usize,
    mut visit: impl FnMut(usize, f64),
) -> usize {
    let n = position.len();
    let mut taken_left = 0;
    let x = position[r];
    let mut left = if r == 0 { n - 1 } else { r - 1 };
    let mut right = if r + 1 == n { 0 } else { r + 1 };
    let mut d_left = periodic_distance(x, position[left], length);
    let mut d_right = periodic_distance(x, position[right], length);
    for _ in 0..k {
        if nearer(d_left, id[left], d_right, id[right]) {
            visit(left, d_left);
            taken_left += 1;
            left = if left == 0 { n - 1 } else { left - 1 };
            d_left = periodic_distance(x, position[left], length);
        } else {
            visit(right, d_right);
            right = if right + 1 == n { 0 } else { right + 1 };
            d_right = periodic_distance(x, position[right], length);
        }
    }
    taken_left
}

/// Slots whose windows one task finds by sliding from its first slot's merged window.
const WINDOW_RUN: usize = 1024;

/// The $k$ nearest of a slot $r$ as the run of slots $r - a, \dots, r + b$ with
/// $a + b = k$ ($r$ itself excluded); `left` is $a$.
#[derive(Clone, Copy, Debug)]
struct Window {
    left: usize,
}

/// The slot `s < n` steps before slot `r` on the ring of `n` slots.
#[inline]
fn before(n: usize, r: usize, s: usize) -> usize {
    if r >= s {
        r - s
    } else {
        r + n - s
    }
}

/// The slot `s < n` steps after slot `r` on the ring of `n` slots.
#[inline]
fn after(n: usize, r: usize, s: usize) -> usize {
    if r + s >= n {
        r + s - n
    } else {
        r + s
    }
}

impl Window {
    /// The window of slot `r` by the two-sided merge.
    fn merged(position: &[f64], id: &[u32], length: f64, k: usize, r: usize) -> Window {
        Window {
            left: visit_k_nearest(position, id, length, k, r, |_, _| {}),
        }
    }

    /// The window of slot `r`, found from the window `self` of slot `r - 1`: shifted by
    /// one slot, then moved right while the slot just beyond its right end comes before
    /// its left end in the order of `r`'s neighbours, or else left while the slot just
    /// beyond its left end comes before its right end. It ends as the run whose slots
    /// all come before the two slots just outside it, which (with distances increasing
    /// slot by slot on each side) is the set of the $k$ nearest the merge finds.
    /// $O(1)$ amortised, since windows move right with $r$.
    fn slid(self, position: &[f64], id: &[u32], length: f64, k: usize, r: usize) -> Window {
        let n = position.len();
        let x = position[r];
        let precedes = |a: usize, b: usize| {
            nearer(
                periodic_distance(x, position[a], length),
                id[a],
                periodic_distance(x, position[b], length),
                id[b],
            )
        };
        let mut left = (self.left + 1).min(k);
        let mut moved = false;
        while left > 0 && precedes(after(n, r, k - left + 1), before(n, r, left)) {
            left -= 1;
            moved = true;
        }
        if !moved {
            while left < k && precedes(before(n, r, left + 1), after(n, r, k - left)) {
                left += 1;
            }
        }
        Window { left }
    }

    /// Distance from slot `r` to the last of its $k$ nearest (the later in order of the
    /// window's two ends), and whether that is the left end.
    #[inline]
    fn farthest(
        self,
        position: &[f64],
        id: &[u32],
        length: f64,
        k: usize,
        r: usize,
    ) -> (f64, bool) {
        let n = position.len();
        let x = position[r];
        let right = k - self.left;
        let distance = |slot: usize| periodic_distance(x, position[slot], length);
        match (self.left, right) {
            (0, _) => (distance(after(n, r, right)), false),
            (_, 0) => (distance(before(n, r, self.left)), true),
            (left, right) => {
                let (l, rr) = (before(n, r, left), after(n, r, right));
                let (dl, dr) = (distance(l), distance(rr));
                if nearer(dl, id[l], dr, id[rr]) {
                    (dr, false)
                } else {
                    (dl, true)
                }
            }
        }
    }

    /// The window's slots on each side less the farthest one: support counts for $2h$ =
    /// the distance to it ([`SupportCounts`]), every slot outside lying at least that
    /// far. They are [`SupportCounts::count_into`]'s counts, but for a slot at the other
    /// end at the very same distance, or coincident with the farthest: that slot is then
    /// counted, and adds zeros.
    #[inline]
    fn support_counts(self, k: usize, left_is_farthest: bool) -> (u32, u32) {
        let (left, right) = (self.left, k - self.left);
        let (left_out, right_out) = (
            usize::from(left_is_farthest),
            usize::from(!left_is_farthest),
        );
        (
            left.saturating_sub(left_out) as u32,
            right.saturating_sub(right_out) as u32,
        )
    }
}

/// The window finder over slots kept in position order by [`CellGrid`].
#[derive(Clone, Copy, Debug, Default)]
pub struct GridFinder;

impl GridFinder {
    /// $h$ of every slot, and with `counts` its support counts, from the windows.
    fn windows_into(
        position: &[f64],
        id: &[u32],
        length: f64,
        k: usize,
        smoothing_length: &mut [f64],
        counts: Option<&mut SupportCounts>,
    ) -> f64 {
        let n = position.len();
        // One task's slots, from the merged window of its first one: their h, and their
        // support counts into `counted`; the largest h.
        let run = |chunk: usize, hs: &mut [f64], mut counted: Option<(&mut [u32], &mut [u32])>| {
            let first = chunk * WINDOW_RUN;
            let mut window = Window::merged(position, id, length, k, first);
            let mut largest = 0.0;
            for (s, h) in hs.iter_mut().enumerate() {
                let r = first + s;
                if s > 0 {
                    window = window.slid(position, id, length, k, r);
                }
                let (far, left_is_farthest) = window.farthest(position, id, length, k, r);
                *h = 0.5 * far;
                largest = f64::max(largest, *h);
                if let Some((before, after)) = counted.as_mut() {
                    (before[s], after[s]) = window.support_counts(k, left_is_farthest);
                }
            }
            largest
        };
        match counts {
            None => smoothing_length
                .par_chunks_mut(WINDOW_RUN)
                .enumerate()
                .map(|(chunk, hs)| run(chunk, hs, None))
                .reduce(|| 0.0, f64::max),
            Some(counts) => {
                counts.resize(n);
                smoothing_length
                    .par_chunks_mut(WINDOW_RUN)
                    .zip(counts.before.par_chunks_mut(WINDOW_RUN))
                    .zip(counts.after.par_chunks_mut(WINDOW_RUN))
                    .enumerate()
                    .map(|(chunk, ((hs, before), after))| run(chunk, hs, Some((before, after))))
                    .reduce(|| 0.0, f64::max)
            }
        }
    }
}

impl NeighborFinder for GridFinder {
    fn smoothing_lengths_into(
        &mut self,
        position: &[f64],
        id: &[u32],
        length: f64,
        k: usize,
        smoothing_length: &mut [f64],
    ) -> f64 {
        Self::windows_into(position, id, length, k, smoothing_length, None)
    }

    fn smoothing_lengths_and_counts_into(
        &mut self,
        position: &[f64],
        id: &[u32],
        length: f64,
        k: usize,
        smoothing_length: &mut [f64],
        counts: &mut SupportCounts,
    ) -> f64 {
        Self::windows_into(position, id, length, k, smoothing_length, Some(counts))
    }

    fn neighbor_lists_into(
        &mut self,
        position: &[f64],
        id: &[u32],
        length: f64,
        k: usize,
        list: &mut NeighborList,
    ) {
        let n = position.len();
        list.offsets.clear();
        list.offsets.extend((0..=n).map(|i| i * k));
        list.indices.resize(n * k, 0);
        list.indices
            .par_chunks_mut(k.max(1))
            .enumerate()
            .for_each(|(r, out)| {
                let mut next = out.iter_mut();
                visit_k_nearest(position, id, length, k, r, |slot, _| {
                    if let Some(o) = next.next() {
                        *o = slot as u32;
                    }
                });
            });
    }
}
