//! Support counts: how many slots on each side of a slot lie inside its support.
//!
//! With slots in cyclic position order, the slots at $r_{ij} < 2h_i$ from slot $i$ are
//! the $b_i$ slots just before it and the $a_i$ slots just after it (distances grow
//! slot by slot on each side), so
//! $$b_i = \max\{s : d(i, i - s') < 2h_i \ \forall s' \le s\}, \qquad
//! a_i = \max\{s : d(i, i + s') < 2h_i \ \forall s' \le s\}.$$
//! With $h_i$ from the $k$ nearest, the run of the $k$ nearest has the farthest on its
//! edge ($d = 2h_i$, outside), so $a_i + b_i \le k - 1$. The pair $(i, j)$ with $j$ the
//! slot $s$ steps after $i$ can interact ($r_{ij} < 2\max(h_i, h_j)$) only when
//! $s \le a_i$ or $s \le b_j$: the force loop's forward walk from $i$ ends at
//! $$e_i = \max\bigl(a_i, \max\{s : b_{i+s} \ge s\}\bigr)$$
//! ([`SupportCounts::forward_extents_into`]), with no distance test deciding where it stops.
//!
//! [`SupportCounts::count_into`] finds the counts from any $h$ by walking out from each
//! slot; the grid finder finds them with the smoothing lengths, from its windows (the
//! window less its farthest slot), equal to those but where slots tie at the support's
//! edge. Counts that include such slots (at $r = 2h_i$, outside) still end the walks
//! past every slot inside, and the slots add zeros: a loop's results do not depend on
//! which of the two it is given.

use rayon::prelude::*;

use super::ring::{periodic_distance, ring_slot};
use crate::sph::kernel::SUPPORT;

/// The support counts of every slot, $b_i$ and $a_i$ (module docs).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SupportCounts {
    /// $b_i$: slots just before slot $i$ at $r < 2h_i$.
    pub before: Vec<u32>,
    /// $a_i$: slots just after slot $i$ at $r < 2h_i$.
    pub after: Vec<u32>,
}

impl SupportCounts {
    /// Room for `n` slots (contents unspecified until written).
    pub fn resize(&mut self, n: usize) {
        self.before.resize(n, 0);
        self.after.resize(n, 0);
    }

    /// Number of slots counted.
    pub fn len(&self) -> usize {
        self.before.len()
    }

    /// True when no slot is counted.
    pub fn is_empty(&self) -> bool {
        self.before.is_empty()
    }

    /// The counts of every slot for smoothing lengths `smoothing_length`, by walking out
    /// from each slot until the first slot at $r \ge 2h_i$ (at most $N - 1$ slots on the
    /// two sides together). Slots must be in cyclic position order.
    pub fn count_into(&mut self, position: &[f64], smoothing_length: &[f64], length: f64) {
        let n = position.len();
        self.resize(n);
        let block = crate::PAR_MIN_LEN;
        self.before
            .par_chunks_mut(block)
            .zip(self.after.par_chunks_mut(block))
            .enumerate()
            .for_each(|(b, (before, after))| {
                let first = b * block;
                let h = &smoothing_length[first..first + before.len()];
                Self::count_of(position, length, first, h, before, after);
            });
    }

    /// [`SupportCounts::count_into`] of the slots `first .. first + before.len()`, whose
    /// smoothing lengths are `smoothing_length`, into `before` and `after`.
    pub fn count_of(
        position: &[f64],
        length: f64,
        first: usize,
        smoothing_length: &[f64],
        before: &mut [u32],
        after: &mut [u32],
    ) {
        let n = position.len();
        for (s, ((b_i, a_i), &h)) in before
            .iter_mut()
            .zip(after.iter_mut())
            .zip(smoothing_length)
            .enumerate()
        {
            let i = first + s;
            let reach = SUPPORT * h;
            let inside = |s: usize, forward: bool| {
                periodic_distance(position[i], position[ring_slot(n, i, s, forward)], length)
                    < reach
            };
            let mut a = 0;
            while a + 1 < n && inside(a + 1, true) {
                a += 1;
            }
            let mut b = 0;
            while a + b + 1 < n && inside(b + 1, false) {
                b += 1;
            }
            (*b_i, *a_i) = (b as u32, a as u32);
        }
    }

    /// The most slots inside a support before and after any of the slots `first ..
    /// first + len`: $(\max b_i, \max a_i)$.
    #[inline]
    pub fn widest(&self, first: usize, len: usize) -> (usize, usize) {
        let slots = first..first + len;
        let most = |counts: &[u32]| counts[slots.clone()].iter().copied().max().unwrap_or(0);
        (most(&self.before) as usize, most(&self.after) as usize)
    }

    /// $e_i$ of the slots `first .. first + extent.len()` into `extent` (module docs),
    /// looking at most `side` slots ahead of each (the most slots between two particles
    /// that interact), with `extent.len() + side < N`.
    ///
    /// Slot $j$, $t_j$ steps after `first`, reaches back to the slot $t_j - b_j$ steps
    /// after it, so $i + e_i$ is the farthest $j$ with $t_j - \min(b_j, \text{side})
    /// \le t_i$ (or $i + a_i$): one pass over the slots ahead marks each $j$ at the first
    /// slot it reaches, and a running maximum carries it forward, $O(1)$ per slot instead
    /// of a scan of `side`.
    pub fn forward_extents_into(&self, first: usize, side: usize, extent: &mut [u32]) {
        Self::forward_extents_of(&self.before, &self.after, first, side, extent);
    }

    /// [`SupportCounts::forward_extents_into`] from the counts `before` and `after` of
    /// every slot.
    #[inline(always)]
    pub fn forward_extents_of(
        before: &[u32],
        after: &[u32],
        first: usize,
        side: usize,
        extent: &mut [u32],
    ) {
        let n = before.len();
        let side = side.min(n.saturating_sub(1));
        let len = extent.len();
        if len == 0 {
            return;
        }
        debug_assert!(len + side < n, "{len} slots and {side} ahead of {n}");
        // extent[t] first holds the farthest step t_j (+ 1, 0 for none) of the slots j
        // whose support reaches back exactly to step t (to step 0, for those reaching
        // further); the running maximum then turns it into i + e_i.
        // The steps t_j ascend, so each mark is the last one stored there.
        extent.fill(0);
        let ahead = (len - 1 + side).min(n - 1);
        let mut mark = |t_j: usize, before_j: u32| {
            let reached = t_j.saturating_sub(before_j.min(side as u32) as usize);
            if reached < len {
                extent[reached] = t_j as u32 + 1;
            }
        };
        if first + ahead < n {
            for (t_j, &before_j) in before[first..=first + ahead].iter().enumerate().skip(1) {
                mark(t_j, before_j);
            }
        } else {
            for t_j in 1..=ahead {
                mark(t_j, before[ring_slot(n, first, t_j, true)]);
            }
        }
        let mut farthest = 0;
        for (t, e) in extent.iter_mut().enumerate() {
            farthest = farthest.max(*e);
            let reaching_back = (farthest as usize).saturating_sub(t + 1);
            *e = after[first + t].max(reaching_back.min(side) as u32);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// $e_i$ of one slot by its definition: the farthest of the `side` slots ahead whose
    /// `before` count reaches back to slot `i`, or `after[i]`.
    fn scanned_extent(counts: &SupportCounts, i: usize, side: usize) -> u32 {
        let n = counts.len();
        let reaching_back = (1..=side.min(n - 1))
            .filter(|&s| counts.before[ring_slot(n, i, s, true)] as usize >= s)
            .max()
            .unwrap_or(0);
        counts.after[i].max(reaching_back as u32)
    }

    /// $e_i$ of one slot from [`SupportCounts::forward_extents_into`], checked against
    /// its definition.
    fn extent_of(counts: &SupportCounts, i: usize, side: usize) -> u32 {
        let mut extent = [0];
        counts.forward_extents_into(i, side, &mut extent);
        assert_eq!(extent[0], scanned_extent(counts, i, side), "slot {i}");
        extent[0]
    }

    /// Blocks of slots at every offset and length agree with the definition slot by
    /// slot, for random counts up to and beyond `side` (the ring included).
    #[test]
    fn block_extents_match_the_definition() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = |below: u32| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state % u64::from(below)) as u32
        };
        for (n, side) in [(9, 4), (40, 8), (97, 16), (300, 64)] {
            for _ in 0..20 {
                let counts = SupportCounts {
                    before: (0..n).map(|_| next(side as u32 + 3)).collect(),
                    after: (0..n).map(|_| next(side as u32 + 1)).collect(),
                };
                for len in 1..=side.min(n - 1 - side) {
                    let first = next((n - len + 1) as u32) as usize;
                    let mut extent = vec![u32::MAX; len];
                    counts.forward_extents_into(first, side, &mut extent);
                    for (t, &e) in extent.iter().enumerate() {
                        let expected = scanned_extent(&counts, first + t, side);
                        assert_eq!(e, expected, "n {n} side {side} block {first}+{t}");
                    }
                }
            }
        }
    }

    /// Counts of a lattice: with $2h = 3.5\Delta x$, three slots a side.
    #[test]
    fn lattice_counts_three_a_side() {
        let n = 20;
        let position: Vec<f64> = (0..n).map(|i| i as f64 / n as f64).collect();
        let h = vec![1.75 / n as f64; n];
        let mut counts = SupportCounts::default();
        counts.count_into(&position, &h, 1.0);
        assert_eq!(counts.before, vec![3; n]);
        assert_eq!(counts.after, vec![3; n]);
        for i in 0..n {
            assert_eq!(extent_of(&counts, i, 8), 3);
        }
    }

    /// A wide support behind a slot sets its forward extent: slot 10's support spans six
    /// slots back, so slots 4 to 9 reach it.
    #[test]
    fn a_wide_support_ahead_extends_the_walk() {
        let n = 30;
        let position: Vec<f64> = (0..n).map(|i| i as f64 / n as f64).collect();
        let mut h = vec![0.75 / n as f64; n];
        h[10] = 3.25 / n as f64;
        let mut counts = SupportCounts::default();
        counts.count_into(&position, &h, 1.0);
        assert_eq!((counts.before[10], counts.after[10]), (6, 6));
        assert_eq!((counts.before[3], counts.after[3]), (1, 1));
        for i in 4..10 {
            assert_eq!(extent_of(&counts, i, 12), 10 - i as u32, "slot {i}");
        }
        assert_eq!(extent_of(&counts, 3, 12), 1);
        assert_eq!(extent_of(&counts, 10, 12), 6);
    }

    /// Across the end of the slot array, and with positions that wrap round $L$.
    #[test]
    fn counts_wrap_round_the_ring() {
        let n = 16;
        let position: Vec<f64> = (0..n).map(|i| ((i + 11) % n) as f64 / n as f64).collect();
        let h = vec![1.25 / n as f64; n];
        let mut counts = SupportCounts::default();
        counts.count_into(&position, &h, 1.0);
        assert_eq!(counts.before, vec![2; n]);
        assert_eq!(counts.after, vec![2; n]);
        for i in 0..n {
            assert_eq!(extent_of(&counts, i, 4), 2);
        }
    }
}
