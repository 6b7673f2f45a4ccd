//! The force loop: pressure forces, artificial viscosity and signal velocities of every
//! slot, each pair evaluated once (module docs of [`crate::sph::hydro`]). The pair counts
//! that snapshots show are counted apart, at output times ([`super::interacting_pairs_into`]).

use rayon::prelude::*;

use super::pair::{Extras, ForceFactors, ForceWorkspace, GradientSums, Pairs};
use super::pressure::PairPressure;
use super::views::{ForceInput, ForceOutput, Viscosity};
use super::viscosity::PairViscosityScale;
use crate::lanes::{LaneForm, Lanes, Lanewise, Real, SlotIndex, Wide, LANES};
use crate::sph::kernel::Kernel;
use crate::sph::neighbors::{chunk_start, ring_slot, SupportCounts};

/// Slots per tile of the force loop: the tiles are summed in parallel, each on its own,
/// so their size (not the thread count) fixes the order of every sum. Small enough that
/// N = 3600 makes 15 tiles to balance over two cores, large enough that the halo (the
/// slots before a tile whose pairs reach into it, at most $k$) adds little.
pub const TILE: usize = 256;

/// One pair's contributions to both of its particles (or a chunk of eight pairs', lane
/// by lane), zero unless the pair interacts.
#[derive(Clone, Copy)]
struct PairTerms<R: Real> {
    /// $m_j F$ and $m_j H v_{ij}$ of the pair, for particle $i$.
    force: R,
    heating: R,
    /// The same for particle $j$: $m_i F$ and $m_i H v_{ji}$ with the roles swapped.
    partner_force: R,
    partner_heating: R,
    signal: R,
    /// $m_j v_{ij} \partial_r W(r_{ij}, h_i) x_{ij}/r_{ij}$ and $m_j \partial_r W(r_{ij},
    /// h_i) r_{ij}$, the pair's terms of $G_i$ and $D_i$, and the same for $j$ (zero unless
    /// asked for, [`GradientSums`]).
    gradient: R,
    norm: R,
    partner_gradient: R,
    partner_norm: R,
}

/// Running sums of one particle's forward pairs, one per lane of a chunk: lane `l` sums
/// the pairs at steps $\equiv l$ within the chunks (and the slot-by-slot pairs, which
/// come after the chunks, go to lane 0), so that the chunk loop accumulates in vector
/// registers. The lanes are added up in lane order at the end: a fixed order, whatever
/// the thread count.
struct Sums {
    acceleration: [f64; LANES],
    energy_rate: [f64; LANES],
    signal_velocity: [f64; LANES],
    gradient: [f64; LANES],
    norm: [f64; LANES],
}

/// One slot's totals: $dv/dt$, $du/dt$, $v^{\rm sig}$, $G$ and $D$.
type Totals = (f64, f64, f64, f64, f64);

impl Sums {
    fn new(signal_velocity: f64) -> Self {
        Sums::per_lane([signal_velocity; LANES])
    }

    /// Sums that start from `signal_velocity[l]` in lane `l`: eight slots side by side,
    /// one per lane, each summing its own pairs ([`ForwardWalk::side_by_side`]).
    fn per_lane(signal_velocity: [f64; LANES]) -> Self {
        Sums {
            acceleration: [0.0; LANES],
            energy_rate: [0.0; LANES],
            signal_velocity,
            gradient: [0.0; LANES],
            norm: [0.0; LANES],
        }
    }

    /// Adds a chunk's pairs, lane by lane (the gradient's sums where `gradient` asks).
    #[inline(always)]
    fn add_chunk<W: Wide>(&mut self, t: &PairTerms<W>, gradient: GradientSums) {
        let acceleration = &mut self.acceleration;
        (W::load(acceleration) - t.force).store(acceleration);
        let energy_rate = &mut self.energy_rate;
        (W::load(energy_rate) + t.heating).store(energy_rate);
        let signal = &mut self.signal_velocity;
        W::load(signal).larger(t.signal).store(signal);
        if gradient != GradientSums::None {
            (W::load(&self.gradient) + t.gradient).store(&mut self.gradient);
        }
        if gradient == GradientSums::WithNorm {
            (W::load(&self.norm) + t.norm).store(&mut self.norm);
        }
    }

    /// Adds one pair to lane 0.
    #[inline(always)]
    fn add_slot(&mut self, t: &PairTerms<f64>) {
        self.acceleration[0] -= t.force;
        self.energy_rate[0] += t.heating;
        self.signal_velocity[0] = self.signal_velocity[0].larger(t.signal);
        self.gradient[0] += t.gradient;
        self.norm[0] += t.norm;
    }

    /// $(dv/dt, du/dt, v^{\rm sig}, G, D)$.
    #[inline(always)]
    fn total(&self) -> Totals {
        (
            self.acceleration.iter().sum(),
            self.energy_rate.iter().sum(),
            self.signal_velocity
                .iter()
                .copied()
                .fold(f64::NEG_INFINITY, f64::max),
            self.gradient.iter().sum(),
            self.norm.iter().sum(),
        )
    }
}

/// The sums of a tile's slots over their pairs with earlier slots (the partners' side of
/// each pair), one entry per slot of the tile and `LANES` of padding, so that a chunk
/// that runs past the tile's end writes into the padding instead of being cut.
struct Partners {
    acceleration: [f64; TILE + LANES],
    energy_rate: [f64; TILE + LANES],
    signal_velocity: [f64; TILE + LANES],
    gradient: [f64; TILE + LANES],
    norm: [f64; TILE + LANES],
}

impl Partners {
    fn new() -> Self {
        Partners {
            acceleration: [0.0; TILE + LANES],
            energy_rate: [0.0; TILE + LANES],
            signal_velocity: [f64::NEG_INFINITY; TILE + LANES],
            gradient: [0.0; TILE + LANES],
            norm: [0.0; TILE + LANES],
        }
    }

    /// Adds the partners' side of a chunk's pairs to tile slots `t0 .. t0 + LANES` (the
    /// gradient's sums where `gradient` asks).
    #[inline(always)]
    fn add_chunk<W: Wide>(&mut self, t0: usize, terms: &PairTerms<W>, gradient: GradientSums) {
        #[inline(always)]
        fn lanes(a: &mut [f64; TILE + LANES], t0: usize) -> &mut [f64; LANES] {
            (&mut a[t0..t0 + LANES]).try_into().unwrap()
        }
        let acceleration = lanes(&mut self.acceleration, t0);
        (W::load(acceleration) - terms.partner_force).store(acceleration);
        let energy_rate = lanes(&mut self.energy_rate, t0);
        (W::load(energy_rate) + terms.partner_heating).store(energy_rate);
        let signal = lanes(&mut self.signal_velocity, t0);
        W::load(signal).larger(terms.signal).store(signal);
        if gradient != GradientSums::None {
            let sums = lanes(&mut self.gradient, t0);
            (W::load(sums) + terms.partner_gradient).store(sums);
        }
        if gradient == GradientSums::WithNorm {
            let sums = lanes(&mut self.norm, t0);
            (W::load(sums) + terms.partner_norm).store(sums);
        }
    }

    /// Adds the partner's side of a pair to tile slot `t`.
    #[inline(always)]
    fn add_slot(&mut self, t: usize, terms: &PairTerms<f64>) {
        self.acceleration[t] -= terms.partner_force;
        self.energy_rate[t] += terms.partner_heating;
        self.signal_velocity[t] = self.signal_velocity[t].larger(terms.signal);
        self.gradient[t] += terms.partner_gradient;
        self.norm[t] += terms.partner_norm;
    }
}

/// Accelerations, energy rates and signal velocities of every slot;
/// $\Pi_{ij}$ is multiplied by `scale` (1 for constant coefficients, the viscosity
/// switch's $\bar\alpha_{ij}/\alpha_{\max}$ otherwise; [`crate::sph::dissipation`]) and
/// evaluated on the velocity difference `scale` gives ($v_{ij}$, or the reconstructed
/// $\tilde v_{ij}$ of [`crate::sph::dissipation::Reconstructed`]), and the
/// pressure terms are those of `pressure` (the averaged kernel gradient above, or the
/// grad-h form of [`super::GradH`]).
///
/// Each pair is evaluated once, from its earlier slot $i$, and its terms go to both
/// particles. Slot $i$ visits the slots after it, nearest first, up to its forward
/// extent (the last slot whose support, or $i$'s, holds the other, from the input's
/// support counts: [`crate::sph::neighbors::SupportCounts::forward_extents_into`]):
/// beyond that no pair can interact.
///
/// The slots are summed in tiles of 256 slots (`TILE`), in parallel. A tile first walks
/// the slots before it whose pairs reach into it (its halo, at most $k$ slots, evaluated
/// again by the tile before) and then its own slots, in slot order. The tile's slots go
/// eight side by side where the steps stay inside the slot array (`side_by_side`): step
/// $s$ pairs lane $l$'s slot with the slot $s$ after it, up to the chunk's widest
/// forward extent, so that each slot's own side is summed step after step in its lane
/// with no sum across lanes; the rest (the halo, the slots near the end of the array, a
/// partial chunk) go slot by slot, visiting their partners in chunks of 8 (`LANES`)
/// where these are contiguous in memory and adding up their lanes at the end. The
/// partners' side of every pair goes to the tile's slots as it is found, and the two
/// totals are added last. Every sum thus has a fixed
/// order, set by the slots and the tile size alone: the same on any number of threads,
/// and for both neighbour finders (whose extents may differ only by slots that add
/// zeros).
/// The tiles are independent of each other, so a range of whole tiles can be summed
/// on its own ([`forces_of_tiles`], a thread's range in a partitioned step), with the
/// results of the whole pass.
#[allow(clippy::too_many_arguments)]
pub fn forces_into<K: Kernel, S: PairViscosityScale, G: PairPressure>(
    kernel: &K,
    viscosity: &Viscosity,
    scale: &S,
    pressure: &G,
    input: &ForceInput,
    extras: Extras,
    counts: &SupportCounts,
    workspace: &mut ForceWorkspace,
    output: ForceOutput<'_>,
) {
    workspace.prepare(pressure, input, counts);
    let factors = workspace.factors();
    let tiles = output.acceleration.len().div_ceil(TILE);
    let mut outputs = Vec::with_capacity(tiles);
    let mut rest = output;
    while !rest.acceleration.is_empty() {
        let (tile, after) = rest.split_at(TILE);
        outputs.push(tile);
        rest = after;
    }
    outputs
        .into_par_iter()
        .enumerate()
        .for_each(|(tile, output)| {
            LaneForm::chosen().run(Tiles {
                kernel,
                viscosity,
                scale,
                pressure,
                input,
                factors: &factors,
                extras,
                first: tile * TILE,
                output,
            });
        });
}

/// [`forces_of_tiles`] on the lanes it is run with.
struct Tiles<'a, K, S, G> {
    kernel: &'a K,
    viscosity: &'a Viscosity,
    scale: &'a S,
    pressure: &'a G,
    input: &'a ForceInput<'a>,
    factors: &'a ForceFactors<'a>,
    extras: Extras,
    first: usize,
    output: ForceOutput<'a>,
}

impl<K: Kernel, S: PairViscosityScale, G: PairPressure> Lanewise for Tiles<'_, K, S, G> {
    type Output = ();
    #[inline(always)]
    fn run<W: Wide>(self) {
        let Tiles {
            kernel,
            viscosity,
            scale,
            pressure,
            input,
            factors,
            extras,
            first,
            output,
        } = self;
        forces_of_tiles::<W, K, S, G>(
            kernel, viscosity, scale, pressure, input, factors, extras, first, output,
        )
    }
}

/// The terms of [`forces_into`] for the whole tiles of slots `first .. first +
/// output.acceleration.len()` (`first` a multiple of [`TILE`]), one tile after the
/// other, from the per-slot factors of every slot (`factors`, of
/// [`forces_into`]'s workspace or filled range by range with [`super::pressure_terms_of`] and
/// [`SupportCounts::forward_extents_of`]).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn forces_of_tiles<W: Wide, K: Kernel, S: PairViscosityScale, G: PairPressure>(
    kernel: &K,
    viscosity: &Viscosity,
    scale: &S,
    _pressure: &G,
    input: &ForceInput,
    factors: &ForceFactors,
    extras: Extras,
    first: usize,
    output: ForceOutput<'_>,
) {
    debug_assert_eq!(first % TILE, 0);
    let n = input.position.len();
    let walk = ForwardWalk {
        pairs: Pairs {
            kernel,
            viscosity: *viscosity,
            scale,
            input,
            factors,
            extras,
            pressure: std::marker::PhantomData::<G>,
        },
        side: input.slots_per_side.min((n - 1) / 2),
    };
    let mut rest = output;
    let mut tile = first / TILE;
    while !rest.acceleration.is_empty() {
        let (own, after) = rest.split_at(TILE);
        walk.tile::<W>(tile, own);
        rest = after;
        tile += 1;
    }
}

impl<'a> ForceOutput<'a> {
    /// The first `slots` slots (all of them, if fewer) and the rest.
    #[inline(always)]
    fn split_at(self, slots: usize) -> (ForceOutput<'a>, ForceOutput<'a>) {
        let at = slots.min(self.acceleration.len());
        let cut = |column: &'a mut [f64]| {
            let at = at.min(column.len());
            column.split_at_mut(at)
        };
        let (acceleration, acceleration_rest) = cut(self.acceleration);
        let (energy_rate, energy_rate_rest) = cut(self.energy_rate);
        let (signal_velocity, signal_velocity_rest) = cut(self.signal_velocity);
        let (gradient, gradient_rest) = cut(self.gradient);
        let (gradient_norm, gradient_norm_rest) = cut(self.gradient_norm);
        (
            ForceOutput {
                acceleration,
                energy_rate,
                signal_velocity,
                gradient,
                gradient_norm,
            },
            ForceOutput {
                acceleration: acceleration_rest,
                energy_rate: energy_rate_rest,
                signal_velocity: signal_velocity_rest,
                gradient: gradient_rest,
                gradient_norm: gradient_norm_rest,
            },
        )
    }
}

/// What a slot's walk over its forward pairs reads: the state, the per-slot factors and
/// the forward extents.
struct ForwardWalk<'a, K, S, G> {
    pairs: Pairs<'a, K, S, G>,
    side: usize,
}

impl<K: Kernel, S: PairViscosityScale, G: PairPressure> ForwardWalk<'_, K, S, G> {
    /// One tile's terms: its halo's pairs into it, then its own slots' walks.
    #[inline(always)]
    fn tile<W: Wide>(&self, tile: usize, output: ForceOutput<'_>) {
        let (input, side) = (self.pairs.input, self.side);
        let gradient_sums = self.pairs.extras.gradient;
        let n = input.position.len();
        let walk = self;
        let first = tile * TILE;
        let ForceOutput {
            acceleration,
            energy_rate,
            signal_velocity,
            gradient,
            gradient_norm,
        } = output;
        let len = acceleration.len();
        let with_gradient = gradient_sums != GradientSums::None;
        let with_norm = gradient_sums == GradientSums::WithNorm;
        let mut partners = Partners::new();
        // The halo, in slot order: only the pairs that reach into the tile.
        let halo = side.min(n - len);
        let mut unused = Sums::new(0.0);
        for back in (1..=halo).rev() {
            let i = ring_slot(n, first, back, false);
            walk.pairs_of::<W, false>(i, back, first, len, &mut partners, &mut unused);
        }
        let mut t = 0;
        while t < len {
            if t + LANES <= len {
                if let Some(sums) = walk.side_by_side::<W>(first, t, len, &mut partners) {
                    let lanes = t..t + LANES;
                    acceleration[lanes.clone()].copy_from_slice(&sums.acceleration);
                    energy_rate[lanes.clone()].copy_from_slice(&sums.energy_rate);
                    signal_velocity[lanes.clone()].copy_from_slice(&sums.signal_velocity);
                    if with_gradient {
                        gradient[lanes.clone()].copy_from_slice(&sums.gradient);
                    }
                    if with_norm {
                        gradient_norm[lanes].copy_from_slice(&sums.norm);
                    }
                    t += LANES;
                    continue;
                }
            }
            let mut sums = Sums::new(2.0 * input.sound_speed[first + t]);
            walk.pairs_of::<W, true>(first + t, 1, first, len, &mut partners, &mut sums);
            let (g, d);
            (acceleration[t], energy_rate[t], signal_velocity[t], g, d) = sums.total();
            if with_gradient {
                gradient[t] = g;
            }
            if with_norm {
                gradient_norm[t] = d;
            }
            t += 1;
        }
        for t in 0..len {
            acceleration[t] += partners.acceleration[t];
            energy_rate[t] += partners.energy_rate[t];
            signal_velocity[t] = signal_velocity[t].max(partners.signal_velocity[t]);
        }
        if with_gradient {
            for (g, p) in gradient[..len].iter_mut().zip(&partners.gradient[..len]) {
                *g += *p;
            }
        }
        if with_norm {
            for (d, p) in gradient_norm[..len].iter_mut().zip(&partners.norm[..len]) {
                *d += *p;
            }
        }
    }

    /// The terms of pair $(i, j)$ for slot $j$ after slot $i$ (or of slot $i$'s pairs with
    /// the eight slots from $j$ on, lane by lane), zero when the pair does not interact
    /// (not ahead, $W'$ vanishing for both smoothing lengths, or coincident particles). Each factor is symmetric in $(i, j)$ (the separation, $\Pi_{ij}$, the
    /// kernel derivatives) and evaluated once; the pressure terms of both particles follow
    /// from them with the roles swapped, exactly as a loop over the pair from $j$'s side
    /// would find them. Branch-free, and with one division (in $\Pi_{ij}$):
    /// $x_{ij}/r_{ij}$ is the sign of $x_{ij}$.
    #[inline(always)]
    fn pair_terms<R: Real, I: SlotIndex>(&self, i: I, j: usize) -> PairTerms<R> {
        let p = self.pairs.pair::<R, I>(i, j);
        let zero = R::splat(0.0);
        // Forward: slot j lies ahead of i, at x_ij <= 0.
        let interacts = (-p.dx).ge(zero) & p.interacts;
        let (partner_f, partner_heating) = G::pair(
            i.value_in(self.pairs.input.mass),
            p.pressure_term_j,
            i.value_in(self.pairs.factors.pressure_term),
            p.pi,
            p.dw_j,
            p.dw_i,
            -p.direction,
            -p.vij,
        );
        let mut terms = PairTerms {
            force: R::select(interacts, p.force, zero),
            heating: R::select(interacts, p.heating + p.conduction.0, zero),
            partner_force: R::select(interacts, partner_f, zero),
            partner_heating: R::select(interacts, partner_heating + p.conduction.1, zero),
            signal: R::select(interacts, p.signal, R::splat(f64::NEG_INFINITY)),
            gradient: zero,
            norm: zero,
            partner_gradient: zero,
            partner_norm: zero,
        };
        let gradient = self.pairs.extras.gradient;
        if gradient != GradientSums::None {
            // x_ij / r_ij = direction; j's terms have v_ji and x_ji, so the same sign.
            let mass_i = i.value_in::<R>(self.pairs.input.mass);
            let mass_j = R::load_from(self.pairs.input.mass, j);
            let along = p.vij * p.direction;
            terms.gradient = R::select(interacts, mass_j * p.dw_i * along, zero);
            terms.partner_gradient = R::select(interacts, mass_i * p.dw_j * along, zero);
            if gradient == GradientSums::WithNorm {
                let r = p.dx.abs();
                terms.norm = R::select(interacts, mass_j * p.dw_i * r, zero);
                terms.partner_norm = R::select(interacts, mass_i * p.dw_j * r, zero);
            }
        }
        terms
    }

    /// The pairs of the eight tile slots from `t0` on, side by side: step $s$ pairs lane
    /// $l$'s slot $i_0 + l$ with slot $i_0 + l + s$, for $s$ up to the chunk's widest
    /// forward extent (lanes past their own extent add exact zeros, as past the last
    /// chunk of a slot's walk). Each slot's own side is summed
    /// in its lane, step after step, and the partners' side of step $s$ goes to tile
    /// slots $t_0 + s, \dots$ (lanes past the tile's end to the padding; the next tile
    /// evaluates those pairs as its halo). The eight slots' own sums, or `None`, with
    /// nothing done, where the steps would run past the end of the slot array.
    #[inline(always)]
    fn side_by_side<W: Wide>(
        &self,
        first: usize,
        t0: usize,
        len: usize,
        partners: &mut Partners,
    ) -> Option<Sums> {
        let (input, factors) = (self.pairs.input, self.pairs.factors);
        let i0 = first + t0;
        // Decided by `side`, not by the extents, so that the sort and grid finders
        // (whose extents may differ by slots that add zeros) take the same path.
        if i0 + LANES + self.side > input.position.len() {
            return None;
        }
        let widest = (i0..i0 + LANES)
            .map(|i| factors.forward_extent(i))
            .max()
            .unwrap_or(0);
        let mut sums = Sums::per_lane(std::array::from_fn(|l| 2.0 * input.sound_speed[i0 + l]));
        for s in 1..=widest {
            let t = self.pair_terms::<W, Lanes>(Lanes(i0), i0 + s);
            let gradient = self.pairs.extras.gradient;
            sums.add_chunk(&t, gradient);
            if t0 + s < len {
                partners.add_chunk(t0 + s, &t, gradient);
            }
        }
        Some(sums)
    }

    /// Evaluates the pairs of slot `i` with the slots `from` steps after it and on, up to
    /// its forward extent: the partners' side of each goes to `partners` when the partner
    /// lies in the tile of `len` slots starting at `first`, and slot `i`'s own side to
    /// `own_sums` when `OWNER` (slot `i` lies in the tile; not for its halo).
    #[inline(always)]
    fn pairs_of<W: Wide, const OWNER: bool>(
        &self,
        i: usize,
        from: usize,
        first: usize,
        len: usize,
        partners: &mut Partners,
        own_sums: &mut Sums,
    ) {
        let input = self.pairs.input;
        let n = input.position.len();
        let side = self.side;
        // The last slot to look at: the last possible partner.
        let last = self.pairs.factors.forward_extent(i);
        if last == 0 || from > last {
            return;
        }
        // The tile slot of slot j, or `len` and beyond when j lies outside the tile.
        let tile_slot = |j: usize| if j >= first { j - first } else { j + n - first };
        // With supports shorter than a chunk, a chunk may reach past `side`: the slots
        // there cannot interact with slot i (a pair that interacts lies within `side`
        // steps), so their lanes add exact zeros.
        let chunk_limit = if side < LANES { n - 1 } else { side };
        let mut s = from;
        while s <= last {
            if let Some(start) = chunk_start::<LANES>(n, i, s, true, chunk_limit) {
                let t = self.pair_terms::<W, usize>(i, start);
                let gradient = self.pairs.extras.gradient;
                if OWNER {
                    own_sums.add_chunk(&t, gradient);
                }
                // The partners' sums of the chunk's slots, or the padding as a sink when
                // they lie outside the tile, so that the lanes need no branch.
                let t0 = tile_slot(start);
                partners.add_chunk(if t0 < len { t0 } else { TILE }, &t, gradient);
                s += LANES;
            } else {
                let j = ring_slot(n, i, s, true);
                let t = self.pair_terms::<f64, usize>(i, j);
                if OWNER {
                    own_sums.add_slot(&t);
                }
                let tj = tile_slot(j);
                if tj < len {
                    partners.add_slot(tj, &t);
                }
                s += 1;
            }
        }
    }
}
