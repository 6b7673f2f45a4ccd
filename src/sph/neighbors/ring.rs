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
/// wherever it decides a result when no drop in position (from near $L$ to near 0) lies
/// between the slots, and the reach is shorter than $L/2$ (a slot whose plain distance
/// exceeds $L/2$ then lies beyond the reach both ways).
#[inline(always)]
pub fn separation<R: Real, const WRAP: bool>(xi: R, xj: R, length: f64) -> R {
    if WRAP {
        periodic_separation(xi, xj, length)
    } else {
        xi - xj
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
#[inline(always)]
pub fn periodic_distance(xi: f64, xj: f64, length: f64) -> f64 {
    periodic_separation(xi, xj, length).abs()
}

/// The ordering of candidates: nearer first, then smaller id.
#[inline(always)]
pub fn nearer(distance_a: f64, id_a: u32, distance_b: f64, id_b: u32) -> bool {
    distance_a < distance_b || (distance_a == distance_b && id_a < id_b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn periodic_separation_wraps() {
        assert_eq!(periodic_separation(0.1, 0.9, 1.0), 0.1 - 0.9 + 1.0);
        assert_eq!(periodic_separation(0.9, 0.1, 1.0), 0.9 - 0.1 - 1.0);
        assert_eq!(periodic_separation(0.6, 0.4, 1.0), 0.6 - 0.4);
        assert_eq!(periodic_distance(0.0, 0.5, 1.0), 0.5);
    }
}
