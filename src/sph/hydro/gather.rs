//! The force loop for short supports: each slot gathers its own side of every pair it
//! is in, looking out on both sides, instead of evaluating each pair once and sending
//! its terms to both particles ([`super::pair_once_forces_into`]).
//!
//! The equations are those of [`crate::sph::hydro`]: slot $i$ sums, over the slots $j$
//! with $0 < r_{ij} < 2\max(h_i, h_j)$,
//! $$\frac{dv_i}{dt} = -\sum_j m_j F_{ij}, \qquad \frac{du_i}{dt} = \sum_j m_j H_{ij}
//! v_{ij}, \qquad v^{\rm sig}_i = \max_j\,(c_i + c_j - 3\min(0, v_{ij} x_{ij}/r_{ij})),$$
//! with $F_{ij}$ and $H_{ij}$ of the pressure form ([`PairPressure::pair`]) and $\Pi_{ij}$
//! of [`Viscosity::pi`]. Every factor of a pair is symmetric in $(i, j)$ or changes sign
//! with it exactly ($x_{ji} = -x_{ij}$ in floating point too), so $F_{ji} = -F_{ij}$
//! bit for bit and the pair conserves momentum and energy as in the pair-once loop.
//!
//! Where supports span fewer slots than a chunk holds, the pair-once loop's chunks are
//! mostly empty and its per-slot work (the partners' sums, the tile halos) dominates;
//! here slot $i$'s first chunk is centred on it (slots $i - 4 \dots i + 3$, its own lane
//! adding nothing since $r_{ii} = 0$), which holds every pair of a support of up to three
//! slots a side. Further chunks of eight follow on a side while the next slot lies within
//! the reach $2\max(h_i, h_{\max})$, $h_{\max}$ the largest $h$ of the blocks within
//! `slots_per_side` slots: beyond it no pair interacts. Each slot writes only its own
//! entries and adds up its lanes in a fixed order ([`F64x8::sum_tree`]), so the results
//! are bitwise identical for any thread count.

use rayon::prelude::*;

use super::forces::TILE;
use super::pair::{ForceWorkspace, Pairs};
use super::pressure::PairPressure;
use super::views::{FinishedTile, ForceInput, ForceOutput, Viscosity};
use super::viscosity::PairViscosityScale;
use crate::lanes::{lane, F64x8, Real, LANES};
use crate::sph::kernel::{Kernel, SUPPORT};
use crate::sph::neighbors::{chunk_start, ring_slot};

/// Lanes of the centred chunk before slot $i$ (the rest, less one for $i$, after it).
const BEFORE: usize = LANES / 2;

/// Whether [`gathered_forces_into`] applies: supports of fewer slots a side than a chunk
/// holds, and enough slots that a side's chunks never reach round the ring to the other
/// side's.
pub fn gathers(slots_per_side: usize, n: usize) -> bool {
    slots_per_side < LANES && n > 4 * LANES
}

/// Running sums of slot $i$'s pairs, one per lane; added up at the end.
struct Sums {
    acceleration: F64x8,
    energy_rate: F64x8,
    signal_velocity: F64x8,
}

/// One pair's (or eight pairs', lane by lane) terms for slot $i$, zero where the pair
/// does not interact; `within` says whether slot $j$ lies inside the reach.
struct Terms<R: Real> {
    within: R::Mask,
    force: R,
    heating: R,
    signal: R,
}

/// Accelerations, energy rates and signal velocities of every slot, each
/// gathering its own side of its pairs; the same terms as [`super::pair_once_forces_into`], for
/// supports of fewer than [`LANES`] slots a side: only where [`gathers`] holds
/// ([`super::forces_into`] picks this loop or the pair-once one by it).
pub fn gathered_forces_into<K: Kernel, S: PairViscosityScale, G: PairPressure, O: Send>(
    kernel: &K,
    viscosity: &Viscosity,
    scale: &S,
    pressure: &G,
    input: &ForceInput,
    workspace: &mut ForceWorkspace,
    output: ForceOutput<'_, O>,
) -> Option<O> {
    let n = input.position.len();
    debug_assert!(
        gathers(input.slots_per_side, n),
        "supports too long to gather"
    );
    let side = input.slots_per_side.min((n - 1) / 2).max(1);
    workspace.prepare(pressure, input, Some(side));
    let walk = Walk {
        pairs: Pairs {
            kernel,
            viscosity: *viscosity,
            scale,
            input,
            factors: workspace,
            pressure: std::marker::PhantomData::<G>,
        },
        side,
    };
    output
        .acceleration
        .par_chunks_mut(LANES)
        .zip(output.energy_rate.par_chunks_mut(LANES))
        .zip(output.signal_velocity.par_chunks_mut(LANES))
        .enumerate()
        .with_min_len(crate::PAR_MIN_LEN / LANES)
        .for_each(|(chunk, ((acceleration, energy_rate), signal_velocity))| {
            for l in 0..acceleration.len() {
                let i = chunk * LANES + l;
                (acceleration[l], energy_rate[l], signal_velocity[l]) = walk.slot(i);
            }
        });
    // A finish, if any, once every slot's terms are final, in tiles as the pair-once loop
    // would run it.
    let then = output.then?;
    let finish = then.finish;
    output
        .acceleration
        .par_chunks(TILE)
        .zip(output.energy_rate.par_chunks(TILE))
        .zip(output.signal_velocity.par_chunks(TILE))
        .zip(then.velocity.par_chunks_mut(TILE))
        .zip(then.specific_energy.par_chunks_mut(TILE))
        .enumerate()
        .map(
            |(
                tile,
                ((((acceleration, energy_rate), signal_velocity), velocity), specific_energy),
            )| {
                let finished = FinishedTile {
                    acceleration,
                    energy_rate,
                    signal_velocity,
                    velocity,
                    specific_energy,
                };
                finish.finish(tile * TILE, finished)
            },
        )
        .reduce_with(|a, b| finish.combine(a, b))
}

/// What a slot's walk reads: the state, the per-slot factors and the block maxima of $h$.
struct Walk<'a, K, S, G> {
    pairs: Pairs<'a, K, S, G>,
    side: usize,
}

impl<K: Kernel, S: PairViscosityScale, G: PairPressure> Walk<'_, K, S, G> {
    /// Slot $i$'s terms of its pair with slot `j` (or with the eight slots from `j` on,
    /// lane by lane).
    #[inline(always)]
    fn terms<R: Real>(&self, reach: f64, i: usize, j: usize) -> Terms<R> {
        let p = self.pairs.pair::<R, usize, false>(i, j);
        let zero = R::splat(0.0);
        Terms {
            within: p.r.lt(R::splat(reach)),
            force: R::select(p.interacts, p.force, zero),
            heating: R::select(p.interacts, p.heating, zero),
            signal: R::select(p.interacts, p.signal, R::splat(f64::NEG_INFINITY)),
        }
    }

    /// $(dv/dt, du/dt, v^{\rm sig})$ of slot `i`.
    #[inline(always)]
    fn slot(&self, i: usize) -> (f64, f64, f64) {
        let input = self.pairs.input;
        let n = input.position.len();
        let (back, ahead) = (
            ring_slot(n, i, self.side, false),
            ring_slot(n, i, self.side, true),
        );
        let reach = SUPPORT
            * f64::max(
                input.smoothing_length[i],
                self.pairs.factors.max_over(back, ahead),
            );
        let mut sums = Sums {
            acceleration: F64x8::splat(0.0),
            energy_rate: F64x8::splat(0.0),
            signal_velocity: F64x8::splat(2.0 * input.sound_speed[i]),
        };
        // The centred chunk, when its slots are contiguous; else both sides from step 1.
        let (mut back, mut ahead) = (1, 1);
        if i >= BEFORE && i + LANES - BEFORE <= n {
            let t = self.terms::<F64x8>(reach, i, i - BEFORE);
            sums.add(&t);
            (back, ahead) = (BEFORE + 1, LANES - BEFORE);
            if !lane(t.within, 0) {
                back = usize::MAX;
            }
            if !lane(t.within, LANES - 1) {
                ahead = usize::MAX;
            }
        }
        for (from, forward) in [(back, false), (ahead, true)] {
            self.side_walk(reach, i, from, forward, &mut sums);
        }
        sums.total()
    }

    /// Slot `i`'s pairs on one side from `from` steps out, in chunks where contiguous,
    /// until the first slot out of reach or past `side` steps.
    #[inline(always)]
    fn side_walk(&self, reach: f64, i: usize, from: usize, forward: bool, sums: &mut Sums) {
        let n = self.pairs.input.position.len();
        let side = self.side;
        let mut s = from;
        while s <= side {
            // Lanes past `side` steps cannot interact, so a chunk may reach past it
            // (not round the ring: `gathers` asks for n > 4 LANES > 2 (side + LANES)).
            if let Some(start) = chunk_start::<LANES>(n, i, s, forward, n - 1) {
                let t = self.terms::<F64x8>(reach, i, start);
                sums.add(&t);
                let farthest = if forward { LANES - 1 } else { 0 };
                if !lane(t.within, farthest) {
                    break;
                }
                s += LANES;
            } else {
                let j = ring_slot(n, i, s, forward);
                let t = self.terms::<f64>(reach, i, j);
                if !t.within {
                    break;
                }
                sums.add_slot(&t);
                s += 1;
            }
        }
    }
}

impl Sums {
    #[inline(always)]
    fn add(&mut self, t: &Terms<F64x8>) {
        self.acceleration = self.acceleration - t.force;
        self.energy_rate = self.energy_rate + t.heating;
        self.signal_velocity = self.signal_velocity.larger(t.signal);
    }

    /// Adds one pair to lane 0.
    #[inline(always)]
    fn add_slot(&mut self, t: &Terms<f64>) {
        self.acceleration = self.acceleration.map_first(|a| a - t.force);
        self.energy_rate = self.energy_rate.map_first(|e| e + t.heating);
        self.signal_velocity = self.signal_velocity.map_first(|s| s.larger(t.signal));
    }

    /// The lanes added up in a fixed order ([`F64x8::sum_tree`]).
    #[inline(always)]
    fn total(&self) -> (f64, f64, f64) {
        let mut signal = [0.0; LANES];
        self.signal_velocity.store(&mut signal);
        (
            self.acceleration.sum_tree(),
            self.energy_rate.sum_tree(),
            signal.into_iter().fold(f64::NEG_INFINITY, f64::max),
        )
    }
}
