//! Smoothing lengths from the density: $h_i = \eta\, m_i / \rho_i$, solved per particle.
//!
//! In 1D the smoothing length of particle $i$ is tied to its own summed density,
//! $$\rho_i = \eta\,\frac{m_i}{h_i}, \qquad \rho_i(h) = \sum_j m_j W(r_{ij}, h),$$
//! self included, so that $2\eta$ is the number of particle spacings the kernel reaches
//! to either side (ndspmhd's `hfact`). Each particle solves
//! $$f(h) = \rho_i(h) - \eta\,\frac{m_i}{h} = 0, \qquad
//! f'(h) = \sum_j m_j \frac{\partial W}{\partial h}(r_{ij}, h) + \eta\,\frac{m_i}{h^2},$$
//! with $\partial W/\partial h = -(w(q) + q w'(q))/h^2$ from [`Kernel::dw_dh`]. The root is unique: $h f(h) =
//! \sum_j m_j\, h W(r_{ij}, h) - \eta m_i$ increases with $h$ (a kernel $h W$ at $q = r/h$
//! grows as $q$ shrinks), is $(hW(0, h) - \eta)\, m_i < 0$ as $h \to 0$ since $\eta$
//! exceeds every kernel's $hW(0, h)$ (at most 0.825, the quintic's), and is positive once
//! the support holds enough mass. So the sign of $f$ brackets the root. Newton–Raphson
//! starts from the previous step's $h_i$ (from $\eta$ times the mean distance to the two
//! slot neighbours when there is none); a Newton step that leaves the bracket
//! $[h_{\rm lo}, h_{\rm hi}]$ (initially $(0, L/4]$, where the support reaches half the
//! domain), or follows a Newton step that did not reduce $|f|$, is replaced by the
//! bracket's midpoint. Converged when $|f| \le 10^{-10}\,\eta m_i/h$ (the density is
//! $\eta m_i / h_i$ to a relative $10^{-10}$), within [`MAX_ITERATIONS`] evaluations;
//! otherwise the particle's [`SmoothingError`] stops the run.
//!
//! The grad-h term (Springel & Hernquist 2002, Price 2012) of the converged $h_i$, with
//! $\partial h_i/\partial\rho_i = -h_i/\rho_i$ in 1D:
//! $$\Omega_i = 1 - \frac{\partial h_i}{\partial \rho_i}\sum_j m_j
//! \frac{\partial W}{\partial h}(r_{ij}, h_i) = 1 + \frac{h_i}{\rho_i}\sum_j m_j
//! \frac{\partial W}{\partial h}(r_{ij}, h_i),$$
//! which the force loop's grad-h pair terms divide by ([`crate::sph::hydro::GradH`]).
//!
//! The particles within $2h$ of slot $i$ are the contiguous slots around it (the slots are
//! in cyclic position order, [`crate::sph::neighbors`]): each evaluation walks out from $i$ on
//! both sides until the first slot at $r \ge 2h$, so the neighbour count is whatever
//! $h$ gives. The largest number of slots any support spans on one side bounds the force
//! loop's reach: a pair interacts when $r_{ij} < 2\max(h_i, h_j)$, and then $j$ lies
//! within the support of $i$ or $i$ within that of $j$, the same number of slots apart.
//! A parallel gather, each particle's sums in a fixed order, so bitwise identical for
//! any thread count. The particles are solved eight at a time, one per lane of an
//! [`Wide`] number (slots $i_0, \dots, i_0 + 7$ side by side, their neighbours $s$ slots out
//! loaded together): each lane adds the same terms in the same order as the one-particle
//! [`solve`], the lanes out of reach adding exact zeros, and takes the same Newton or
//! bisection steps, so the results are those of [`solve`] bit for bit. A group that
//! would need a decision [`solve`] makes differently (a starting guess to replace, an
//! error, a support reaching the ends of the slot array) is solved one particle at a
//! time instead.

use rayon::prelude::*;

use crate::lanes::{LaneForm, Lanewise, Wide, LANES};
use crate::scheme::Constraint;
use crate::sph::kernel::{Kernel, SUPPORT};
use crate::sph::neighbors::{periodic_distance, periodic_separation, ring_slot, SupportCounts};

/// Most evaluations of $f$ per particle. Newton from the previous step's $h$ takes one
/// to three; a bisection from the whole bracket $(0, L/4]$ to the tolerance about 50.
pub const MAX_ITERATIONS: u32 = 64;

/// Why a particle's smoothing length could not be found.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum SmoothingError {
    /// The iteration cap was reached before the tolerance.
    #[error(
        "h = eta m / rho did not converge in {iterations} iterations: h = {smoothing_length:.6e}, \
         relative residual |rho h / (eta m) - 1| = {residual:.3e} > {tolerance:e} \
         (sph.smoothing_tolerance)"
    )]
    NotConverged {
        /// The last iterate.
        smoothing_length: f64,
        /// $|f|\,h / (\eta m)$ there.
        residual: f64,
        /// The tolerance it did not reach.
        tolerance: f64,
        /// Evaluations made.
        iterations: u32,
    },
    /// Even a support of half the domain (or of half the particles) holds too little
    /// mass: the particle is isolated.
    #[error(
        "h = eta m / rho needs a kernel support 2h of half the domain or more (h = \
         {smoothing_length:.6e}, L/2 = {half_length:.6e}); use a smaller eta or more particles"
    )]
    SupportTooWide {
        /// The smoothing length at which the support grew too wide.
        smoothing_length: f64,
        /// $L/2$.
        half_length: f64,
    },
    /// A position, mass or the starting $h$ is not finite.
    #[error("h = eta m / rho: a position, mass or smoothing length is not finite (h = {0})")]
    NotFinite(f64),
    /// The converged $\Omega_i$ is not positive, so the grad-h terms cannot divide by it.
    #[error("grad-h factor Omega = {0:.6e} is not > 0")]
    Omega(f64),
}

/// The converged solution of one particle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Solution {
    /// $h_i$.
    pub smoothing_length: f64,
    /// $\rho_i(h_i)$, the summed density.
    pub density: f64,
    /// $\Omega_i$.
    pub omega: f64,
    /// Slots within $2h_i$ just before and just after slot $i$: its support counts
    /// $(b_i, a_i)$ ([`SupportCounts`]).
    pub support: (u32, u32),
    /// Evaluations of $f$.
    pub iterations: u32,
    /// How many of them were bisection steps.
    pub bisections: u32,
}

/// What a pass over every particle found.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Summary {
    /// Most slots within $2h_i$ on one side of any slot $i$: how far the force loop
    /// must look.
    pub slots_per_side: usize,
    /// Largest $h_i$.
    pub max_smoothing_length: f64,
    /// Evaluations of $f$ over all particles.
    pub iterations: u64,
    /// Bisection steps over all particles.
    pub bisections: u64,
}

/// A particle whose solve failed, by slot.
#[derive(Clone, Debug, PartialEq)]
pub struct Failure {
    /// The slot.
    pub slot: usize,
    /// Why.
    pub error: SmoothingError,
}

/// $\rho_i(h)$, $\sum_j m_j \partial W/\partial h$ and the slots within reach before and
/// after slot $i$, at one $h$.
struct Sums {
    density: f64,
    density_dh: f64,
    support: (u32, u32),
}

/// The sums of slot `i` at smoothing length `h`, or `None` when the support holds half
/// the slots on a side (the two sides would overlap on the ring).
fn sums_at<K: Kernel>(
    kernel: &K,
    position: &[f64],
    mass: &[f64],
    length: f64,
    i: usize,
    h: f64,
) -> Option<Sums> {
    let n = position.len();
    let reach = SUPPORT * h;
    let inverse_h = 1.0 / h;
    let x = position[i];
    // h rho(h) and h^2 d rho / dh, scaled at the end.
    let mut density = mass[i] * kernel.w(0.0);
    let mut density_dh = mass[i] * kernel.dw_dh(0.0);
    let mut support = (0, 0);
    let cap = (n - 1) / 2;
    for forward in [true, false] {
        let mut j = i;
        let mut s = 0;
        loop {
            j = ring_slot(n, j, 1, forward);
            let r = periodic_distance(x, position[j], length);
            // A NaN distance (a position not finite) ends the walk too.
            if r.is_nan() || r >= reach {
                break;
            }
            if s == cap {
                return None;
            }
            let q = r * inverse_h;
            density += mass[j] * kernel.w(q);
            density_dh += mass[j] * kernel.dw_dh(q);
            s += 1;
        }
        if forward {
            support.1 = s as u32;
        } else {
            support.0 = s as u32;
        }
    }
    Some(Sums {
        density: density * inverse_h,
        density_dh: density_dh * (inverse_h * inverse_h),
        support,
    })
}

/// $\eta$ times the mean distance from slot `i` to its two slot neighbours: the
/// solution on a uniform lattice, the starting point when there is no previous $h$.
fn first_guess(position: &[f64], length: f64, eta: f64, i: usize) -> f64 {
    let n = position.len();
    let left = position[if i == 0 { n - 1 } else { i - 1 }];
    let right = position[if i + 1 == n { 0 } else { i + 1 }];
    let spacing = 0.5
        * (periodic_distance(position[i], left, length)
            + periodic_distance(position[i], right, length));
    if spacing > 0.0 {
        eta * spacing
    } else {
        eta * length / n as f64
    }
}

/// Solves $\rho_i(h) h = \eta m_i$ for slot `i`, starting from `guess` (used when
/// finite and $> 0$). Slots must be in cyclic position order, and $N \ge 3$.
pub fn solve<K: Kernel>(
    kernel: &K,
    constraint: Constraint,
    position: &[f64],
    mass: &[f64],
    length: f64,
    i: usize,
    guess: f64,
) -> Result<Solution, SmoothingError> {
    let Constraint { eta, tolerance } = constraint;
    let max_h = 0.25 * length;
    let too_wide = |h: f64| SmoothingError::SupportTooWide {
        smoothing_length: h,
        half_length: 0.5 * length,
    };
    let target = eta * mass[i];
    let mut h = if guess > 0.0 && guess.is_finite() {
        guess.min(max_h)
    } else {
        first_guess(position, length, eta, i).min(max_h)
    };
    if !(h > 0.0 && h.is_finite() && target.is_finite() && position[i].is_finite()) {
        return Err(SmoothingError::NotFinite(h));
    }
    let (mut lo, mut hi) = (0.0, max_h);
    let mut last_newton_failed = false;
    let mut previous_residual = f64::INFINITY;
    let mut bisections = 0;
    for iteration in 1..=MAX_ITERATIONS {
        let sums = sums_at(kernel, position, mass, length, i, h).ok_or_else(|| too_wide(h))?;
        let f = sums.density - target / h;
        if !f.is_finite() {
            return Err(SmoothingError::NotFinite(h));
        }
        let residual = f.abs() * h / target;
        if residual <= tolerance {
            let omega = 1.0 + h / sums.density * sums.density_dh;
            if !(omega > 0.0 && omega.is_finite()) {
                return Err(SmoothingError::Omega(omega));
            }
            return Ok(Solution {
                smoothing_length: h,
                density: sums.density,
                omega,
                support: sums.support,
                iterations: iteration,
                bisections,
            });
        }
        if f < 0.0 {
            lo = h;
        } else {
            hi = h;
        }
        if f < 0.0 && h == max_h {
            return Err(too_wide(h));
        }
        if residual >= previous_residual {
            last_newton_failed = true;
        }
        previous_residual = residual;
        let slope = sums.density_dh + target / (h * h);
        let newton = h - f / slope;
        h = if !last_newton_failed && newton > lo && newton < hi {
            newton
        } else {
            bisections += 1;
            last_newton_failed = false;
            previous_residual = f64::INFINITY;
            0.5 * (lo + hi)
        };
    }
    let sums = sums_at(kernel, position, mass, length, i, h).ok_or_else(|| too_wide(h))?;
    Err(SmoothingError::NotConverged {
        smoothing_length: h,
        residual: (sums.density - target / h).abs() * h / target,
        tolerance,
        iterations: MAX_ITERATIONS,
    })
}

/// The sums of [`sums_at`] for the eight slots from `i0` on, lane `l` for slot
/// `i0 + l` at smoothing length `h[l]` (the support counts as whole numbers, before
/// then after), walking at most `widest` slots out on each side
/// (so that every load stays within the slot array); `None` when a lane's support still
/// holds the slot `widest` out, where [`sums_at`] would walk on. Each lane adds its
/// terms in [`sums_at`]'s order, and the slots past its first one out of reach add
/// exact zeros (the distances grow along a side), so its sums are [`sums_at`]'s bit for
/// bit.
#[inline(always)]
fn group_sums_at<W: Wide, K: Kernel>(
    kernel: &K,
    position: &[f64],
    mass: &[f64],
    length: f64,
    i0: usize,
    widest: usize,
    h: W,
) -> Option<[W; 4]> {
    let zero = W::splat(0.0);
    let reach = W::splat(SUPPORT) * h;
    let inverse_h = W::splat(1.0) / h;
    let x = W::load_from(position, i0);
    let own_mass = W::load_from(mass, i0);
    let mut density = own_mass * kernel.w(zero);
    let mut density_dh = own_mass * kernel.dw_dh(zero);
    let mut support = [zero; 2];
    for forward in [true, false] {
        // Lanes whose walk on this side has not yet met a slot out of reach.
        let mut within = zero.ge(zero);
        let mut count = zero;
        for s in 1..=widest {
            let j = if forward { i0 + s } else { i0 - s };
            let r = periodic_separation(x, W::load_from(position, j), length).abs();
            // A NaN distance ends a lane's walk, as in `sums_at`.
            within = within & r.lt(reach);
            if W::none(within) {
                break;
            }
            let q = r * inverse_h;
            let m = W::load_from(mass, j);
            density = density + W::select(within, m * kernel.w(q), zero);
            density_dh = density_dh + W::select(within, m * kernel.dw_dh(q), zero);
            count = W::select(within, count + W::splat(1.0), count);
        }
        if !W::none(within) {
            return None;
        }
        support[usize::from(forward)] = count;
    }
    Some([
        density * inverse_h,
        density_dh * (inverse_h * inverse_h),
        support[0],
        support[1],
    ])
}

/// [`solve`] for the eight slots from `i0` on at once, lane `l` for slot `i0 + l` from
/// `guess[l]`: the same operations lane by lane, so the same solutions bit for bit, or
/// `None` where [`solve`] must decide (a guess that is not finite and $> 0$, any error,
/// a support reaching the ends of the slot array).
#[inline(always)]
fn solve_group<W: Wide, K: Kernel>(
    kernel: &K,
    constraint: Constraint,
    position: &[f64],
    mass: &[f64],
    length: f64,
    i0: usize,
    guess: W,
) -> Option<[Solution; LANES]> {
    let Constraint { eta, tolerance } = constraint;
    let n = position.len();
    if i0 + LANES > n {
        return None;
    }
    // Loads reach slots i0 - widest and i0 + 7 + widest; sums_at's own cap is (n - 1) / 2.
    let widest = ((n - 1) / 2).min(i0).min(n - LANES - i0);
    let (zero, one) = (W::splat(0.0), W::splat(1.0));
    let infinity = W::splat(f64::INFINITY);
    let finite = |v: W| v.abs().lt(infinity);
    let max_h = W::splat(0.25 * length);
    let target = W::splat(eta) * W::load_from(mass, i0);
    if !W::all(guess.gt(zero) & finite(guess)) {
        return None;
    }
    let mut h = guess.min(max_h);
    if !W::all(finite(target) & finite(W::load_from(position, i0))) {
        return None;
    }
    let (mut lo, mut hi) = (zero, max_h);
    let mut previous_residual = infinity;
    let mut bisections = zero;
    // Lanes still iterating.
    let mut active = zero.ge(zero);
    let mut solutions = [Solution {
        smoothing_length: 0.0,
        density: 0.0,
        omega: 0.0,
        support: (0, 0),
        iterations: 0,
        bisections: 0,
    }; LANES];
    for iteration in 1..=MAX_ITERATIONS {
        let [density, density_dh, before, after] =
            group_sums_at(kernel, position, mass, length, i0, widest, h)?;
        let f = density - target / h;
        if !W::all(!active | finite(f)) {
            return None;
        }
        let residual = f.abs() * h / target;
        let converged = active & W::splat(tolerance).ge(residual);
        if !W::none(converged) {
            let omega = one + h / density * density_dh;
            if !W::all(!converged | (omega.gt(zero) & finite(omega))) {
                return None;
            }
            let lanes = |v: W| {
                let mut out = [0.0; LANES];
                v.store(&mut out);
                out
            };
            let (hs, rhos, omegas) = (lanes(h), lanes(density), lanes(omega));
            let (before, after, counts) = (lanes(before), lanes(after), lanes(bisections));
            for (l, solution) in solutions.iter_mut().enumerate() {
                if W::lane(converged, l) {
                    *solution = Solution {
                        smoothing_length: hs[l],
                        density: rhos[l],
                        omega: omegas[l],
                        support: (before[l] as u32, after[l] as u32),
                        iterations: iteration,
                        bisections: counts[l] as u32,
                    };
                }
            }
            active = active & !converged;
            if W::none(active) {
                return Some(solutions);
            }
        }
        let below = f.lt(zero);
        lo = W::select(active & below, h, lo);
        hi = W::select(active & !below, h, hi);
        if !W::none(active & below & h.ge(max_h)) {
            return None;
        }
        // A Newton step that did not reduce |f| is followed by a bisection.
        let newton_failed = residual.ge(previous_residual);
        let slope = density_dh + target / (h * h);
        let newton = h - f / slope;
        let take_newton = !newton_failed & newton.gt(lo) & newton.lt(hi);
        let midpoint = W::splat(0.5) * (lo + hi);
        bisections = W::select(active & !take_newton, bisections + one, bisections);
        previous_residual = W::select(
            active,
            W::select(take_newton, residual, infinity),
            previous_residual,
        );
        h = W::select(active, W::select(take_newton, newton, midpoint), h);
    }
    None
}

/// What [`solve_into`] writes for every slot: $h_i$ (holding the starting guesses on
/// entry: the previous step's $h$, zero or NaN for none), $\rho_i$, $\Omega_i$ and the
/// support counts $(b_i, a_i)$ of the solved $h_i$, which the density and force loops
/// end their walks at.
pub struct Solved<'a> {
    /// $h_i$: the starting guesses on entry, the solutions on return.
    pub smoothing_length: &'a mut [f64],
    /// $\rho_i(h_i)$.
    pub density: &'a mut [f64],
    /// $\Omega_i$.
    pub omega: &'a mut [f64],
    /// $(b_i, a_i)$, resized to the slots.
    pub counts: &'a mut SupportCounts,
}

/// [`Solved`] for the slots of a range: one entry per slot of the range each.
pub struct SolvedSlots<'a> {
    /// $h_i$: the starting guesses on entry, the solutions on return.
    pub smoothing_length: &'a mut [f64],
    /// $\rho_i(h_i)$.
    pub density: &'a mut [f64],
    /// $\Omega_i$.
    pub omega: &'a mut [f64],
    /// $b_i$.
    pub before: &'a mut [u32],
    /// $a_i$.
    pub after: &'a mut [u32],
}

/// What the solve of a range of slots found, combined with another range's: the
/// largest supports and $h$, the counts added; the first failing slot.
fn combined(a: Result<Summary, Failure>, b: Result<Summary, Failure>) -> Result<Summary, Failure> {
    match (a, b) {
        (Ok(a), Ok(b)) => Ok(Summary {
            slots_per_side: a.slots_per_side.max(b.slots_per_side),
            max_smoothing_length: a.max_smoothing_length.max(b.max_smoothing_length),
            iterations: a.iterations + b.iterations,
            bisections: a.bisections + b.bisections,
        }),
        (Err(a), Err(b)) => Err(if a.slot <= b.slot { a } else { b }),
        (Err(e), Ok(_)) | (Ok(_), Err(e)) => Err(e),
    }
}

/// Solves every slot into `solved`. On failure the first failing slot is reported and
/// the outputs are partly updated.
pub fn solve_into<K: Kernel>(
    kernel: &K,
    constraint: Constraint,
    position: &[f64],
    mass: &[f64],
    length: f64,
    solved: Solved<'_>,
) -> Result<Summary, Failure> {
    let Solved {
        smoothing_length,
        density,
        omega,
        counts,
    } = solved;
    counts.resize(position.len());
    let block = crate::PAR_MIN_LEN;
    smoothing_length
        .par_chunks_mut(block)
        .zip(density.par_chunks_mut(block))
        .zip(omega.par_chunks_mut(block))
        .zip(counts.before.par_chunks_mut(block))
        .zip(counts.after.par_chunks_mut(block))
        .enumerate()
        .map(
            |(b, ((((smoothing_length, density), omega), before), after))| {
                let slots = SolvedSlots {
                    smoothing_length,
                    density,
                    omega,
                    before,
                    after,
                };
                LaneForm::chosen().run(Solve {
                    kernel,
                    constraint,
                    columns: (position, mass),
                    length,
                    first: b * block,
                    solved: slots,
                })
            },
        )
        .reduce(|| Ok(Summary::default()), combined)
}

/// [`solve_of`] on the lanes it is run with.
struct Solve<'a, K> {
    kernel: &'a K,
    constraint: Constraint,
    columns: (&'a [f64], &'a [f64]),
    length: f64,
    first: usize,
    solved: SolvedSlots<'a>,
}

impl<K: Kernel> Lanewise for Solve<'_, K> {
    type Output = Result<Summary, Failure>;
    #[inline(always)]
    fn run<W: Wide>(self) -> Self::Output {
        let (position, mass) = self.columns;
        let (kernel, constraint, length, first) =
            (self.kernel, self.constraint, self.length, self.first);
        solve_of::<W, K>(
            kernel,
            constraint,
            position,
            mass,
            length,
            first,
            self.solved,
        )
    }
}

/// [`solve_into`] of the slots `first .. first + solved.smoothing_length.len()`
/// (`first` a multiple of [`LANES`]), eight at a time where they can go together: the
/// same results slot for slot, whatever the range. On failure the range's first failing
/// slot is reported.
#[inline(always)]
pub fn solve_of<W: Wide, K: Kernel>(
    kernel: &K,
    constraint: Constraint,
    position: &[f64],
    mass: &[f64],
    length: f64,
    first: usize,
    solved: SolvedSlots<'_>,
) -> Result<Summary, Failure> {
    debug_assert_eq!(first % LANES, 0);
    let add = |summary: Summary, solution: &Solution| Summary {
        slots_per_side: summary
            .slots_per_side
            .max(solution.support.0.max(solution.support.1) as usize),
        max_smoothing_length: summary.max_smoothing_length.max(solution.smoothing_length),
        iterations: summary.iterations + u64::from(solution.iterations),
        bisections: summary.bisections + u64::from(solution.bisections),
    };
    let mut summary = Summary::default();
    let SolvedSlots {
        smoothing_length,
        density,
        omega,
        before,
        after,
    } = solved;
    for (group, ((((h, rho), om), before), after)) in smoothing_length
        .chunks_mut(LANES)
        .zip(density.chunks_mut(LANES))
        .zip(omega.chunks_mut(LANES))
        .zip(before.chunks_mut(LANES))
        .zip(after.chunks_mut(LANES))
        .enumerate()
    {
        let i0 = first + group * LANES;
        let together = match <&[f64; LANES]>::try_from(&*h) {
            Ok(guess) => solve_group::<W, K>(
                kernel,
                constraint,
                position,
                mass,
                length,
                i0,
                W::load(guess),
            ),
            Err(_) => None,
        };
        if let Some(solutions) = together {
            for (l, solution) in solutions.iter().enumerate() {
                h[l] = solution.smoothing_length;
                rho[l] = solution.density;
                om[l] = solution.omega;
                (before[l], after[l]) = solution.support;
                summary = add(summary, solution);
            }
            continue;
        }
        for l in 0..h.len() {
            let solution = solve(kernel, constraint, position, mass, length, i0 + l, h[l])
                .map_err(|error| Failure {
                    slot: i0 + l,
                    error,
                })?;
            h[l] = solution.smoothing_length;
            rho[l] = solution.density;
            om[l] = solution.omega;
            (before[l], after[l]) = solution.support;
            summary = add(summary, &solution);
        }
    }
    Ok(summary)
}

#[cfg(test)]
mod tests;
