//! The kicks and the drift of a kick-drift-kick step ([`crate::step`]): the opening
//! kick and drift $v^{n+1/2} = v^n + \tfrac{\Delta t}{2}a^n$,
//! $x^{n+1} = x^n + \Delta t\,v^{n+1/2}$ (wrapped into $[0, L)$), and the closing kick
//! $v^{n+1} = v^{n+1/2} + \tfrac{\Delta t}{2}a^{n+1}$ with its state checks and the
//! next Courant step, each on a range of slots (a thread's, in the partitioned step).

use super::stability::{self, InstabilityReason, Previous};
use crate::lanes::{Real, Wide, LANES};
use crate::scene::SphSettings;

/// The opening kick and drift of slot `i` from the state the step starts from:
/// $(x^{n+1}, v^{n+1/2})$ of slot `i` (or of the eight slots from `i` on, lane by lane),
/// $x^{n+1}$ wrapped into $[0, L)$.
#[inline(always)]
fn drift<R: Real>(previous: &Previous, i: usize, half: f64, dt: f64, length: f64) -> (R, R) {
    let v_half = R::load_from(previous.velocity, i)
        + R::splat(half) * R::load_from(previous.acceleration, i);
    let moved = R::load_from(previous.position, i) + R::splat(dt) * v_half;
    let l = R::splat(length);
    let below = R::select(moved.lt(R::splat(0.0)), moved + l, moved);
    let wrapped = R::select(moved.ge(l), moved - l, below);
    // Rounding can put x - L + L back at L.
    (R::select(wrapped.ge(l), R::splat(0.0), wrapped), v_half)
}

/// The opening kick and the drift of slot `i` (or of the eight slots from `i` on, lane
/// by lane), from the kept state into `x`, `v`, `u`, $v^{n+1/2}$ and $u^{n+1/2}$ at `at`.
#[inline(always)]
fn kick_and_drift_at<R: Real>(
    previous: &Previous,
    i: usize,
    (half, dt, length): (f64, f64, f64),
    [x, v, u, v_half, u_half]: [&mut [f64]; 5],
    at: usize,
) {
    let (moved, vh) = drift::<R>(previous, i, half, dt, length);
    let dudt = R::load_from(previous.energy_rate, i);
    let uh = R::load_from(previous.specific_energy, i) + R::splat(half) * dudt;
    moved.store_to(x, at);
    vh.store_to(v_half, at);
    uh.store_to(u_half, at);
    (vh + R::splat(half) * R::load_from(previous.acceleration, i)).store_to(v, at);
    (uh + R::splat(half) * dudt).store_to(u, at);
}

/// [`kick_and_drift_at`] of the chunk of slots from `i0` on (eight together when it
/// holds eight); how many of them are followed, in the cyclic order of (x, id), by a
/// slot that comes before them. The chunk also drifts the slot after it, from the same
/// kept numbers as that slot's own chunk, so to the same bits.
#[inline(always)]
pub(super) fn kick_and_drift_chunk<W: Wide>(
    previous: &Previous,
    id: &[u32],
    times: (f64, f64, f64),
    i0: usize,
    [x, v, u, v_half, u_half]: [&mut [f64]; 5],
) -> usize {
    let (n, len) = (id.len(), x.len());
    if len == LANES {
        kick_and_drift_at::<W>(previous, i0, times, [x, v, u, v_half, u_half], 0);
    } else {
        for l in 0..len {
            let out = [&mut *x, &mut *v, &mut *u, &mut *v_half, &mut *u_half];
            kick_and_drift_at::<f64>(previous, i0 + l, times, out, l);
        }
    }
    let last = i0 + len - 1;
    let next = if last + 1 == n { 0 } else { last + 1 };
    let (half, dt, length) = times;
    let (x_next, _) = drift::<f64>(previous, next, half, dt, length);
    // A `for` loop, not an iterator's `count`, to stay inlined in the lane form's
    // function ([`crate::lanes`]).
    let mut descents = 0;
    for l in 0..len {
        let ahead = if l + 1 < len {
            (x[l + 1], id[i0 + l + 1])
        } else {
            (x_next, id[next])
        };
        descents += usize::from(ahead < (x[l], id[i0 + l]));
    }
    descents
}

/// What the closing kick reads: $v^{n+1/2}$, $u^{n+1/2}$, the new rates, and the state
/// its checks and time step need.
pub(super) struct Kick<'a> {
    pub(super) half: f64,
    pub(super) velocity_half: &'a [f64],
    pub(super) energy_half: &'a [f64],
    pub(super) acceleration: &'a [f64],
    pub(super) energy_rate: &'a [f64],
    pub(super) position: &'a [f64],
    pub(super) density: &'a [f64],
    pub(super) pressure: &'a [f64],
    pub(super) smoothing_length: &'a [f64],
    pub(super) signal_velocity: &'a [f64],
}

impl Kick<'_> {
    /// The closing kick of the slots from `i` on (one, or eight lane by lane), written
    /// at `at` in `velocity` and `specific_energy`: whether each passes
    /// [`stability::check_state_of`], and its Courant step.
    #[inline(always)]
    fn at<R: Real>(
        &self,
        sph: &SphSettings,
        i: usize,
        velocity: &mut [f64],
        specific_energy: &mut [f64],
        at: usize,
    ) -> (R::Mask, R) {
        let half = R::splat(self.half);
        let (a, dudt) = (
            R::load_from(self.acceleration, i),
            R::load_from(self.energy_rate, i),
        );
        let v = R::load_from(self.velocity_half, i) + half * a;
        let u = R::load_from(self.energy_half, i) + half * dudt;
        v.store_to(velocity, at);
        u.store_to(specific_energy, at);
        let good = stability::state_is_good(
            R::load_from(self.position, i),
            v,
            R::load_from(self.density, i),
            R::load_from(self.pressure, i),
            u,
        );
        let h = R::load_from(self.smoothing_length, i);
        let signal = R::load_from(self.signal_velocity, i);
        (good, stability::time_step_of(sph, h, signal, u, dudt, a))
    }

    /// [`Kick::at`] of a chunk of slots from `i0` (eight together when it holds eight):
    /// its first failing slot with the reason, and its smallest Courant step.
    #[inline(always)]
    pub(super) fn chunk<W: Wide>(
        &self,
        sph: &SphSettings,
        i0: usize,
        velocity: &mut [f64],
        specific_energy: &mut [f64],
    ) -> (Option<(usize, InstabilityReason)>, f64) {
        if velocity.len() == LANES {
            let (good, dt) = self.at::<W>(sph, i0, velocity, specific_energy, 0);
            if W::all(good) {
                let mut lanes = [0.0; LANES];
                dt.store(&mut lanes);
                return (None, lanes.into_iter().fold(f64::INFINITY, f64::min));
            }
        }
        // Slot by slot, for the reason.
        let (mut first, mut courant) = (None, f64::INFINITY);
        for l in 0..velocity.len() {
            let i = i0 + l;
            let (_, dt) = self.at::<f64>(sph, i, velocity, specific_energy, l);
            if first.is_none() {
                first = stability::check_state_of(
                    self.position[i],
                    velocity[l],
                    self.density[i],
                    self.pressure[i],
                    specific_energy[l],
                )
                .err()
                .map(|reason| (i, reason));
            }
            courant = courant.min(dt);
        }
        (first, courant)
    }
}

/// The first failing slot of a closing kick with its reason, and the next Courant step.
pub(super) type KickOutcome = (Option<(usize, InstabilityReason)>, f64);

/// The outcome of two sets of slots: the earlier failing slot, the smaller step (the
/// same for any grouping of the slots).
pub(super) fn combine_outcomes(
    (bad_a, dt_a): KickOutcome,
    (bad_b, dt_b): KickOutcome,
) -> KickOutcome {
    let bad = match (bad_a, bad_b) {
        (Some(a), Some(b)) => Some(if a.0 <= b.0 { a } else { b }),
        (a, b) => a.or(b),
    };
    (bad, f64::min(dt_a, dt_b))
}

/// [`kick_and_drift_chunk`] of the slots `first .. first + x.len()` (`first` a
/// multiple of [`LANES`]), into their entries `x`, `v`, `u`, $v^{n+1/2}$ and
/// $u^{n+1/2}$; how many of them are followed by a slot that comes before them.
#[inline(always)]
pub(super) fn kick_and_drift_of<W: Wide>(
    previous: &Previous,
    id: &[u32],
    times: (f64, f64, f64),
    first: usize,
    [x, v, u, v_half, u_half]: [&mut [f64]; 5],
) -> usize {
    // A `for` loop, not an iterator's `sum`: the chunk's lane code must be inlined into
    // the function the lane form's instructions are enabled in ([`crate::lanes`]).
    let mut descents = 0;
    for (chunk, ((((x, v), u), v_half), u_half)) in x
        .chunks_mut(LANES)
        .zip(v.chunks_mut(LANES))
        .zip(u.chunks_mut(LANES))
        .zip(v_half.chunks_mut(LANES))
        .zip(u_half.chunks_mut(LANES))
        .enumerate()
    {
        let out = [x, v, u, v_half, u_half];
        descents += kick_and_drift_chunk::<W>(previous, id, times, first + chunk * LANES, out);
    }
    descents
}

impl Kick<'_> {
    /// The closing kick of all the slots the kick reads (its slices are those of one
    /// range, indexed from 0), into `velocity` and `specific_energy`: the first failing
    /// slot, numbered from `first`, and the smallest Courant step.
    #[inline(always)]
    pub(super) fn of_range<W: Wide>(
        &self,
        sph: &SphSettings,
        first: usize,
        velocity: &mut [f64],
        specific_energy: &mut [f64],
    ) -> KickOutcome {
        let mut outcome = (None, f64::INFINITY);
        for (chunk, (v, u)) in velocity
            .chunks_mut(LANES)
            .zip(specific_energy.chunks_mut(LANES))
            .enumerate()
        {
            let (bad, dt) = self.chunk::<W>(sph, chunk * LANES, v, u);
            let bad = bad.map(|(i, reason)| (first + i, reason));
            outcome = combine_outcomes(outcome, (bad, dt));
        }
        outcome
    }
}
