//! Distances and walks on the periodic ring: [`periodic_separation`] (the one place the
//! periodic distance is computed), [`periodic_distance`], the candidate ordering
//! [`nearer`], and the slot arithmetic of walking outwards from a particle,
//! [`ring_slot`] and [`chunk_start`].

use crate::lanes::Real;

/// Signed periodic separation $x_i - x_j$ wrapped into $[-L/2, L/2]$, for positions in $[0, L)$.
/// Generic over [`Real`], so that the pair loops evaluate it on chunks of eight slots.
#[inline(always)]
pub fn periodic_separation<R: Real>(xi: R, xj: R, length: f64) -> R {
    let dx = xi - xj;
    let above = dx.gt(R::splat(0.5 * length));
    let below = dx.lt(R::splat(-0.5 * length));
    // Most pairs do not wrap: then no lane needs the selects.
    if R::none(above) && R::none(below) {
        return dx;
    }
    let unwrapped_below = R::select(below, dx + R::splat(length), dx);
    R::select(above, dx - R::splat(length), unwrapped_below)
}

/// [`periodic_separation`] where `WRAP`, else the plain difference $x_i - x_j$: the same
/// wherever it decides a result, for slots `j` inside a run [`unwrapped_run_end`] gives.
#[inline(always)]
pub fn separation<R: Real, const WRAP: bool>(xi: R, xj: R, length: f64) -> R {
    if WRAP {
        periodic_separation(xi, xj, length)
    } else {
        xi - xj
    }
}

/// How far out from slot `i` on one side the walks may take separations without the
/// periodic wrap: forward, the slots `i ..= end`; backward, `end ..= i` (`end = i` for
/// none). Slots must be in cyclic position order, and the walk's reach from `i`, `reach`,
/// shorter than $L/2$.
///
/// In cyclic order the positions ascend from slot to slot except at most once, where
/// they drop from near $L$ to near 0, and every position after the drop is at most every
/// position before it. So when $x_i < x_e$ for a slot $e$ after $i$ (in the array), no
/// drop lies between them, and every slot $j$ in between has $x_i \le x_j \le x_e$: its
/// plain difference $x_i - x_j$ is the separation along the ring's shorter way, which
/// [`periodic_separation`] returns too, unless $|x_i - x_j| > L/2$. Such a slot lies
/// beyond the reach both ways (its plain distance exceeds $L/2$, and its wrapped one
/// points back across $i$), so the walks' masks give it zero either way and the results
/// are the same bit for bit. The slots checked as $e$ are the array's last slot (so in the
/// usual layout, with the drop at the array's end, every forward walk is plain) and the
/// slot `steps` away; backward the same with the first slot.
#[inline]
pub fn unwrapped_run_end(
    position: &[f64],
    i: usize,
    forward: bool,
    steps: usize,
    reach: f64,
    length: f64,
) -> usize {
    let n = position.len();
    let x = position[i];
    // A NaN reach or position fails every test: no plain run.
    let short = reach < 0.5 * length;
    if !short {
        return i;
    }
    if forward {
        if x < position[n - 1] {
            n - 1
        } else if i + steps < n && x < position[i + steps] {
            i + steps
        } else {
            i
        }
    } else if position[0] < x {
        0
    } else if i >= steps && position[i - steps] < x {
        i - steps
    } else {
        i
    }
}

/// The slot `s` steps from `i`, forward or backward, on a ring of `n` slots (`s < n`).
#[inline]
pub fn ring_slot(n: usize, i: usize, s: usize, forward: bool) -> usize {
    if forward {
        if i + s >= n {
            i + s - n
        } else {
            i + s
        }
    } else if i >= s {
        i - s
    } else {
        i + n - s
    }
}

/// First slot of the chunk of `LANES` slots at steps `s .. s + LANES` from `i` on one
/// side, when those slots are contiguous in memory and at most `limit` steps away.
/// Forward, the chunk's slots ascend with the step; backward, they descend.
#[inline]
pub fn chunk_start<const LANES: usize>(
    n: usize,
    i: usize,
    s: usize,
    forward: bool,
    limit: usize,
) -> Option<usize> {
    let last = s + LANES - 1;
    if last > limit {
        None
    } else if forward {
        (i + last < n).then_some(i + s)
    } else {
        (i >= last).then(|| i - last)
    }
}

/// Periodic distance $|x_i - x_j|$ on the ring of length $L$.
#[inline]
pub fn periodic_distance(xi: f64, xj: f64, length: f64) -> f64 {
    periodic_separation(xi, xj, length).abs()
}

/// The ordering of candidates: nearer first, then smaller id.
#[inline]
pub fn nearer(distance_a: f64, id_a: u32, distance_b: f64, id_b: u32) -> bool {
    distance_a < distance_b || (distance_a == distance_b && id_a < id_b)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The plain runs of a ring of ten slots whose positions drop after slot 5.
    #[test]
    fn plain_runs_end_at_the_drop() {
        let position: Vec<f64> = (0..10)
            .map(|s| ((s + 4) % 10) as f64 / 10.0 + 0.05)
            .collect();
        let run = |i, forward, steps| unwrapped_run_end(&position, i, forward, steps, 0.2, 1.0);
        // Before the drop: forward up to slot `steps` away if that is before it too.
        assert_eq!(run(1, true, 3), 4);
        assert_eq!(run(1, true, 5), 1);
        // Forward from after the drop: to the array's end; backward to its start.
        assert_eq!(run(7, true, 2), 9);
        assert_eq!(run(4, false, 2), 0);
        // Backward from after the drop: down to slot `steps` away if after it too.
        assert_eq!(run(9, false, 3), 6);
        assert_eq!(run(9, false, 4), 9);
        // A reach of L/2 or a NaN one: no plain run.
        assert_eq!(unwrapped_run_end(&position, 1, true, 3, 0.5, 1.0), 1);
        assert_eq!(unwrapped_run_end(&position, 1, true, 3, f64::NAN, 1.0), 1);
    }

    #[test]
    fn periodic_separation_wraps() {
        assert_eq!(periodic_separation(0.1, 0.9, 1.0), 0.1 - 0.9 + 1.0);
        assert_eq!(periodic_separation(0.9, 0.1, 1.0), 0.9 - 0.1 - 1.0);
        assert_eq!(periodic_separation(0.6, 0.4, 1.0), 0.6 - 0.4);
        assert_eq!(periodic_distance(0.0, 0.5, 1.0), 0.5);
    }
}
