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
//! ([`SupportCounts::forward_extent`]), with no distance test deciding where it stops.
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
        self.before
            .par_iter_mut()
            .zip(self.after.par_iter_mut())
            .enumerate()
            .with_min_len(crate::PAR_MIN_LEN)
            .for_each(|(i, (before, after))| {
                let reach = SUPPORT * smoothing_length[i];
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
                (*before, *after) = (b as u32, a as u32);
            });
    }

    /// $e_i$ of slot `i` (module docs), looking at most `side` slots ahead (the most
    /// slots between two particles that interact).
    #[inline]
    pub fn forward_extent(&self, i: usize, side: usize) -> u32 {
        let (before, n) = (&self.before, self.len());
        // The farthest of the slots ahead, `start` steps and on, whose support reaches
        // back to slot i.
        let reaching_back = |start: u32, ahead: &[u32]| {
            let mut farthest = 0;
            for (s, &b) in ahead.iter().enumerate() {
                let s = start + s as u32;
                farthest = farthest.max(if b >= s { s } else { 0 });
            }
            farthest
        };
        let side = side.min(n.saturating_sub(1));
        let farthest = if i + side < n {
            reaching_back(1, &before[i + 1..=i + side])
        } else {
            // The slots up to the end of the array, then those from slot 0 on.
            let tail = n - 1 - i;
            reaching_back(1, &before[i + 1..])
                .max(reaching_back(tail as u32 + 1, &before[..side - tail]))
        };
        self.after[i].max(farthest)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
            assert_eq!(counts.forward_extent(i, 8), 3);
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
            assert_eq!(counts.forward_extent(i, 12), 10 - i as u32, "slot {i}");
        }
        assert_eq!(counts.forward_extent(3, 12), 1);
        assert_eq!(counts.forward_extent(10, 12), 6);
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
            assert_eq!(counts.forward_extent(i, 4), 2);
        }
    }
}
