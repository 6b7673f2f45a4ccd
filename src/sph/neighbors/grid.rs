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
//!
//! **Counting.** Where the slots within $k$ of $r$ ascend from $x_{r-k}$ to $x_{r+k}$
//! over less than $L/2$ (no drop of the cyclic order and no periodic wrap between them),
//! the distances $\ell_s = x_r - x_{r-s}$ and $\rho_t = x_{r+t} - x_r$ do not decrease
//! with $s$ and $t$, so $P(s) = [\ell_s < \rho_{k+1-s}]$ holds for $s = 1, \dots, a$
//! and fails after: the run's left part $a$ is the number of $s$ with $P(s)$, and when
//! every comparison is strict ($\ell_a < \rho_{k+1-a}$, $\ell_{a+1} > \rho_{k-a}$) the
//! walk takes exactly those slots, whatever the ids. For $k \le 8$ the $k$ comparisons are
//! one vector comparison (`Window::counted`), with no branch on the data; one tie among
//! them (the middle pair of an odd $k$ on a uniform lattice) is decided by the ids as
//! the walk decides it, and more leave the slot to the slide.
//! Exactly coincident particles are the one case where the run may differ from the
//! reference's choice among equals.

use rayon::prelude::*;

use super::list::{NeighborFinder, NeighborList};
use super::ring::{nearer, periodic_distance};
use crate::lanes::{Wide, LANES};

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

/// The $k$ nearest of a slot $r$ as the run of slots $r - a, \dots, r + b$ with
/// $a + b = k$ ($r$ itself excluded); `left` is $a$.
#[derive(Clone, Copy, Debug)]
struct Window {
    left: usize,
}

/// The slot `s < n` steps before slot `r` on the ring of `n` slots.
#[inline(always)]
fn before(n: usize, r: usize, s: usize) -> usize {
    if r >= s {
        r - s
    } else {
        r + n - s
    }
}

/// The slot `s < n` steps after slot `r` on the ring of `n` slots.
#[inline(always)]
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
    // Inlined, with its comparison, into the lane form's function that calls it
    // ([`crate::lanes`]), so that it is compiled with that form's instructions.
    #[inline(always)]
    fn slid(self, position: &[f64], id: &[u32], length: f64, k: usize, r: usize) -> Window {
        let n = position.len();
        let x = position[r];
        #[inline(always)]
        fn precedes_of(
            x: f64,
            (position, id): (&[f64], &[u32]),
            length: f64,
            a: usize,
            b: usize,
        ) -> bool {
            nearer(
                periodic_distance(x, position[a], length),
                id[a],
                periodic_distance(x, position[b], length),
                id[b],
            )
        }
        let columns = (position, id);
        let mut left = (self.left + 1).min(k);
        let mut moved = false;
        while left > 0
            && precedes_of(
                x,
                columns,
                length,
                after(n, r, k - left + 1),
                before(n, r, left),
            )
        {
            left -= 1;
            moved = true;
        }
        if !moved {
            while left < k
                && precedes_of(
                    x,
                    columns,
                    length,
                    before(n, r, left + 1),
                    after(n, r, k - left),
                )
            {
                left += 1;
            }
        }
        Window { left }
    }

    /// Whether the slots within $k$ of slot `r` lie inside the array and ascend over
    /// less than half the ring, so that none of their distances to `r` wraps: there
    /// [`Window::counted`] and [`Window::farthest_plain`] apply. After a drop of the
    /// cyclic order every position is at most every position before it, so
    /// $x_{r-k} < x_{r+k}$ rules a drop out.
    #[inline]
    fn plain(position: &[f64], length: f64, k: usize, r: usize) -> bool {
        if r < k.max(LANES) || r + k >= position.len() {
            return false;
        }
        let (first_x, last_x) = (position[r - k], position[r + k]);
        first_x < last_x && last_x - first_x < 0.5 * length
    }

    /// The window of slot `r` by counting (module docs), for $2 \le k \le 8$ and a slot
    /// where [`Window::plain`] holds: the number of lanes where $\ell_s < \rho_{k+1-s}$,
    /// lane $l$ comparing $s = 8 - l$ (the lanes of $s > k$ are not looked at).
    ///
    /// One tie $\ell_s = \rho_{k+1-s} = d$ (the middle pair of an odd $k$ on a uniform
    /// lattice, every slot of it) is decided by the ids, as the merge decides it, when
    /// both sides rise strictly into it ($\ell_{s-1} < \ell_s$, $\rho_{k-s} <
    /// \rho_{k+1-s}$): then exactly $k - 1$ slots lie nearer than $d$, the merge takes
    /// them first, and its last step compares the two slots at $d$. `None` for two
    /// ties or more, or a tie without that rise. Where it is `Some`, it is the window
    /// [`Window::merged`] finds.
    #[inline(always)]
    fn counted<W: Wide>(position: &[f64], id: &[u32], k: usize, r: usize) -> Option<Window> {
        debug_assert!((1..=LANES).contains(&k));
        let looked_at = u8::MAX << (LANES - k);
        let x = position[r];
        let centre = W::splat(x);
        let left = centre - W::load_from(position, r - LANES);
        let right = W::load_from(position, r + k - (LANES - 1)) - centre;
        let nearer_left = W::bits(left.lt(right)) & looked_at;
        let nearer_right = W::bits(left.gt(right)) & looked_at;
        let ties = looked_at & !(nearer_left | nearer_right);
        let counted = nearer_left.count_ones() as usize;
        if ties == 0 {
            return Some(Window { left: counted });
        }
        if !ties.is_power_of_two() {
            return None;
        }
        // The tie's lane l compares slot r - s with slot r + t, s = 8 - l, t = k + 1 - s.
        let s = LANES - ties.trailing_zeros() as usize;
        let t = k + 1 - s;
        let rises_left = s == 1 || x - position[r - s + 1] < x - position[r - s];
        let rises_right = t == 1 || position[r + t - 1] - x < position[r + t] - x;
        (rises_left && rises_right).then(|| Window {
            left: counted + usize::from(id[r - s] < id[r + t]),
        })
    }

    /// [`Window::farthest`] where [`Window::plain`] holds: the same distances, as plain
    /// differences.
    #[inline]
    fn farthest_plain(self, position: &[f64], id: &[u32], k: usize, r: usize) -> (f64, bool) {
        let x = position[r];
        let (left, right) = (self.left, k - self.left);
        let (dl, dr) = (x - position[r - left], position[r + right] - x);
        if left == 0 {
            (dr, false)
        } else if right == 0 || !nearer(dl, id[r - left], dr, id[r + right]) {
            (dl, true)
        } else {
            (dr, false)
        }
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

impl NeighborFinder for GridFinder {
    /// The windows of the range: its first slot's merged, then each slid from the one
    /// before (or counted, for $k \le 8$ where the slots around are plain).
    #[inline(always)]
    fn smoothing_lengths_of<W: Wide>(
        &self,
        position: &[f64],
        id: &[u32],
        length: f64,
        k: usize,
        first: usize,
        smoothing_length: &mut [f64],
        mut counts: Option<(&mut [u32], &mut [u32])>,
    ) -> f64 {
        if smoothing_length.is_empty() {
            return 0.0;
        }
        let mut window = Window::merged(position, id, length, k, first);
        let mut largest = 0.0;
        for (s, h) in smoothing_length.iter_mut().enumerate() {
            let r = first + s;
            let plain = Window::plain(position, length, k, r);
            if s > 0 {
                let counted = if plain && k <= LANES {
                    Window::counted::<W>(position, id, k, r)
                } else {
                    None
                };
                window = counted.unwrap_or_else(|| window.slid(position, id, length, k, r));
            }
            let (far, left_is_farthest) = if plain {
                window.farthest_plain(position, id, k, r)
            } else {
                window.farthest(position, id, length, k, r)
            };
            *h = 0.5 * far;
            largest = f64::max(largest, *h);
            if let Some((before, after)) = counts.as_mut() {
                (before[s], after[s]) = window.support_counts(k, left_is_farthest);
            }
        }
        largest
    }

    fn neighbor_lists_into(
        &self,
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Positions in cyclic (x, id) order, ascending from slot 0 or rotated by `rotate`
    /// slots (so that the drop lies inside the array), with ids in slot order before
    /// the rotation.
    fn ring(mut position: Vec<f64>, rotate: usize) -> (Vec<f64>, Vec<u32>) {
        position.sort_by(f64::total_cmp);
        let mut id: Vec<u32> = (0..position.len() as u32).collect();
        position.rotate_left(rotate);
        id.rotate_left(rotate);
        (position, id)
    }

    /// Wherever counting decides a window, it is the merge's, and where the slots
    /// around a slot are plain its farthest neighbour is found alike, for random,
    /// lattice (exact ties between the two sides), clustered and coincident positions,
    /// with the drop at the array's end or inside it; counting decides every plain slot
    /// of random positions, so that the finder does use it.
    #[test]
    fn counted_windows_are_the_merged_ones() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let n = 400;
        let length = 1.0;
        let random: Vec<f64> = (0..n).map(|_| uniform() * length).collect();
        let lattice: Vec<f64> = (0..n).map(|i| i as f64 / n as f64).collect();
        let clustered: Vec<f64> = (0..n)
            .map(|i| 0.3 + 0.01 * (i / 7) as f64 + 1e-9 * uniform())
            .collect();
        let coincident: Vec<f64> = (0..n).map(|i| (i / 3) as f64 / n as f64).collect();
        for (what, positions) in [
            ("random", &random),
            ("lattice", &lattice),
            ("clustered", &clustered),
            ("coincident", &coincident),
        ] {
            for rotate in [0, n / 3] {
                let (x, id) = ring(positions.clone(), rotate);
                for k in (2..=16).chain([33, 64, 70]) {
                    let mut plain_slots = 0;
                    for r in 0..n {
                        if !Window::plain(&x, length, k, r) {
                            continue;
                        }
                        plain_slots += 1;
                        let merged = Window::merged(&x, &id, length, k, r);
                        let at = format!("{what}, rotated {rotate}: slot {r}, k {k}");
                        let (far, left_is_farthest) = merged.farthest(&x, &id, length, k, r);
                        let plain = merged.farthest_plain(&x, &id, k, r);
                        assert_eq!(plain.0.to_bits(), far.to_bits(), "{at}");
                        assert_eq!(plain.1, left_is_farthest, "{at}");
                        if k > LANES {
                            continue;
                        }
                        match Window::counted::<crate::lanes::portable::F64x8>(&x, &id, k, r) {
                            Some(counted) => assert_eq!(counted.left, merged.left, "{at}"),
                            None => {
                                assert!(what != "random" && what != "lattice", "{at}: undecided")
                            }
                        }
                    }
                    // All but the slots within k of the drop (and the first eight).
                    let expected = n - 4 * k - LANES;
                    assert!(plain_slots >= expected, "{what}: {plain_slots} plain slots");
                }
            }
        }
    }
}
