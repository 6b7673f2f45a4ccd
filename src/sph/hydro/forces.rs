//! The force loop: pressure forces, artificial viscosity, signal velocities and pair
//! counts of every slot, each pair evaluated once (module docs of
//! [`crate::sph::hydro`]).

use rayon::prelude::*;

use super::views::{ForceInput, ForceOutput, Viscosity};
use crate::sph::dissipation::PairViscosityScale;
use crate::sph::kernel::{Kernel, SUPPORT};
use crate::sph::neighbors::{chunk_start, periodic_separation, ring_slot};
use crate::sph::smoothing::PairPressure;

/// Slots evaluated together in the force loop: a fixed-size chunk the compiler can
/// vectorise, each lane with its own running sums (see `Sums`), added up in lane order
/// at the end. The order of every sum depends only on the slots, never on the threads.
const LANES: usize = 8;

/// Scratch of the force loop, owned by the caller and reused every step: the per-particle
/// factors each pair would otherwise recompute ($P_j/\rho_j^2$ and $1/h_j$), and the
/// largest $h$ of each block of slots, which bounds how far out from slot $i$ a pair can
/// still interact.
#[derive(Clone, Debug, Default)]
pub struct ForceWorkspace {
    pressure_term: Vec<f64>,
    inverse_smoothing_length: Vec<f64>,
    block_max_smoothing_length: Vec<f64>,
}

/// Slots per tile of the force loop: the tiles are summed in parallel, each on its own,
/// so their size (not the thread count) fixes the order of every sum. Small enough that
/// N = 3600 makes 15 tiles to balance over two cores, large enough that the halo (the
/// slots before a tile whose pairs reach into it, at most $k$) adds little.
pub const TILE: usize = 256;

/// The particle whose pairs are being evaluated, looking forward to later slots.
#[derive(Clone, Copy)]
struct Own {
    x: f64,
    v: f64,
    h: f64,
    m: f64,
    rho: f64,
    c: f64,
    pressure_term: f64,
    inverse_h: f64,
    reach: f64,
}

/// One pair's contributions to both of its particles, zero unless the pair interacts;
/// `within` says whether the slot lies inside the forward reach.
#[derive(Clone, Copy)]
struct PairTerms {
    within: bool,
    /// $m_j F$ and $m_j H v_{ij}$ of the pair, for particle $i$.
    force: f64,
    heating: f64,
    /// The same for particle $j$: $m_i F$ and $m_i H v_{ji}$ with the roles swapped.
    partner_force: f64,
    partner_heating: f64,
    signal: f64,
    pairs: u32,
}

/// The terms of pair $(i, j)$ for slot $j$ after slot $i$, zero when the pair does not
/// interact (outside the reach, $W'$ vanishing for both smoothing lengths, or coincident
/// particles). Each factor is symmetric in $(i, j)$ (the separation, $\Pi_{ij}$, the
/// kernel derivatives) and evaluated once; the pressure terms of both particles follow
/// from them with the roles swapped, exactly as a loop over the pair from $j$'s side
/// would find them. Branch-free, so that a chunk of pairs vectorises, and with one
/// division (in $\Pi_{ij}$): $x_{ij}/r_{ij}$ is the sign of $x_{ij}$.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn pair_terms<K: Kernel, G: PairPressure>(
    kernel: &K,
    viscosity: &Viscosity,
    own: &Own,
    length: f64,
    xj: f64,
    vj: f64,
    hj: f64,
    rhoj: f64,
    cj: f64,
    pressure_term_j: f64,
    inverse_hj: f64,
    mj: f64,
    viscosity_scale: f64,
) -> PairTerms {
    let dx = periodic_separation(own.x, xj, length);
    let r = dx.abs();
    // Forward: slot j lies ahead of i, at x_ij <= 0.
    let out = -dx;
    let within = out >= 0.0 && out < own.reach;
    // The pair interacts inside either support; w' vanishes beyond both on its own
    // (up to rounding of q at the edge), so the kernel needs no support test here.
    let interacts = within && r < SUPPORT * f64::max(own.h, hj) && r != 0.0;
    let dw_i = kernel.dw(r * own.inverse_h) * (own.inverse_h * own.inverse_h);
    let dw_j = kernel.dw(r * inverse_hj) * (inverse_hj * inverse_hj);
    let direction = 1.0f64.copysign(dx);
    let vij = own.v - vj;
    let approach = vij * dx;
    let pi = viscosity_scale
        * viscosity.pi(
            approach,
            r,
            0.5 * (own.h + hj),
            0.5 * (own.c + cj),
            0.5 * (own.rho + rhoj),
        );
    let (f, heating) = G::pair(
        mj,
        own.pressure_term,
        pressure_term_j,
        pi,
        dw_i,
        dw_j,
        direction,
        vij,
    );
    let (partner_f, partner_heating) = G::pair(
        own.m,
        pressure_term_j,
        own.pressure_term,
        pi,
        dw_j,
        dw_i,
        -direction,
        -vij,
    );
    let signal = own.c + cj - 3.0 * (vij * direction).min(0.0);
    PairTerms {
        within,
        force: if interacts { f } else { 0.0 },
        heating: if interacts { heating } else { 0.0 },
        partner_force: if interacts { partner_f } else { 0.0 },
        partner_heating: if interacts { partner_heating } else { 0.0 },
        signal: if interacts { signal } else { f64::NEG_INFINITY },
        pairs: u32::from(interacts),
    }
}

/// Running sums of one particle's forward pairs, one per lane of a chunk: lane `l` sums
/// the pairs at steps $\equiv l$ within the chunks (and the slot-by-slot pairs go to
/// lane 0), so that the chunk loop accumulates in vector registers. The lanes are added
/// up in lane order at the end: a fixed order, whatever the thread count.
struct Sums {
    acceleration: [f64; LANES],
    energy_rate: [f64; LANES],
    signal_velocity: [f64; LANES],
    pairs: [u32; LANES],
}

impl Sums {
    fn new(signal_velocity: f64) -> Self {
        Sums {
            acceleration: [0.0; LANES],
            energy_rate: [0.0; LANES],
            signal_velocity: [signal_velocity; LANES],
            pairs: [0; LANES],
        }
    }

    #[inline(always)]
    fn add(&mut self, l: usize, t: &PairTerms) {
        self.acceleration[l] -= t.force;
        self.energy_rate[l] += t.heating;
        self.signal_velocity[l] = self.signal_velocity[l].max(t.signal);
        self.pairs[l] += t.pairs;
    }

    /// $(dv/dt, du/dt, v^{\rm sig}, \text{pairs})$.
    fn total(&self) -> (f64, f64, f64, u32) {
        (
            self.acceleration.iter().sum(),
            self.energy_rate.iter().sum(),
            self.signal_velocity
                .iter()
                .copied()
                .fold(f64::NEG_INFINITY, f64::max),
            self.pairs.iter().sum(),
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
    pairs: [u32; TILE + LANES],
}

impl Partners {
    fn new() -> Self {
        Partners {
            acceleration: [0.0; TILE + LANES],
            energy_rate: [0.0; TILE + LANES],
            signal_velocity: [f64::NEG_INFINITY; TILE + LANES],
            pairs: [0; TILE + LANES],
        }
    }

    /// Adds the partner's side of a pair to tile slot `t`.
    #[inline(always)]
    fn add(&mut self, t: usize, terms: &PairTerms) {
        self.acceleration[t] -= terms.partner_force;
        self.energy_rate[t] += terms.partner_heating;
        self.signal_velocity[t] = self.signal_velocity[t].max(terms.signal);
        self.pairs[t] += terms.pairs;
    }
}

/// Accelerations, energy rates, signal velocities and pair counts of every slot;
/// $\Pi_{ij}$ is multiplied by `scale` (1 for constant coefficients, the viscosity
/// switch's $\bar\alpha_{ij}/\alpha_{\max}$ otherwise; [`crate::sph::dissipation`]), and the
/// pressure terms are those of `pressure` (the averaged kernel gradient above, or the
/// grad-h form of [`crate::sph::smoothing::GradH`]).
///
/// Each pair is evaluated once, from its earlier slot $i$, and its terms go to both
/// particles. Slot $i$ visits the slots after it, nearest first, up to $k$ of them and
/// until one lies at $r_{ij} \ge 2\max(h_i, \max_j h_j)$, the maximum over the blocks
/// of slots that those $k$ slots touch: beyond that no pair can interact. Slots are
/// visited in chunks of 8 (`LANES`) where they are contiguous in memory, and a chunk is
/// the last one when its farthest slot is out of reach.
///
/// The slots are summed in tiles of [`TILE`], in parallel. A tile first walks the slots
/// before it whose pairs reach into it (its halo, at most $k$ slots, evaluated again by
/// the tile before) and then its own slots, in slot order; each slot of the tile adds up
/// its own side of its forward pairs in lanes and its partners' side of its backward
/// pairs in slot order, and the two totals are added last. Every sum thus has a fixed
/// order, set by the slots and the tile size alone: the same on any number of threads.
pub fn forces_into<K: Kernel, S: PairViscosityScale, G: PairPressure>(
    kernel: &K,
    viscosity: &Viscosity,
    scale: &S,
    pressure: &G,
    input: &ForceInput,
    workspace: &mut ForceWorkspace,
    output: ForceOutput,
) {
    let n = input.position.len();
    let side = input.slots_per_side.min((n - 1) / 2);
    let block = (side / 2).max(1);
    let blocks = n.div_ceil(block);
    let ws = workspace;
    ws.pressure_term.resize(n, 0.0);
    ws.inverse_smoothing_length.resize(n, 0.0);
    ws.block_max_smoothing_length.resize(blocks, 0.0);
    ws.block_max_smoothing_length
        .par_iter_mut()
        .zip(ws.pressure_term.par_chunks_mut(block))
        .zip(ws.inverse_smoothing_length.par_chunks_mut(block))
        .enumerate()
        .with_min_len((crate::PAR_MIN_LEN / block).max(1))
        .for_each(|(b, ((h_max, pressure_term), inverse_h))| {
            let first = b * block;
            *h_max = 0.0;
            for (s, (pt, ih)) in pressure_term
                .iter_mut()
                .zip(inverse_h.iter_mut())
                .enumerate()
            {
                let h = input.smoothing_length[first + s];
                let rho = input.density[first + s];
                *pt = pressure.pressure_term(first + s, input.pressure[first + s], rho);
                *ih = 1.0 / h;
                *h_max = f64::max(*h_max, h);
            }
        });
    let walk = ForwardWalk {
        kernel,
        viscosity: *viscosity,
        scale,
        input,
        pressure_term: &ws.pressure_term,
        inverse_smoothing_length: &ws.inverse_smoothing_length,
        block_max_smoothing_length: &ws.block_max_smoothing_length,
        block,
        side,
        pressure: std::marker::PhantomData::<G>,
    };
    output
        .acceleration
        .par_chunks_mut(TILE)
        .zip(output.energy_rate.par_chunks_mut(TILE))
        .zip(output.signal_velocity.par_chunks_mut(TILE))
        .zip(output.interacting_pairs.par_chunks_mut(TILE))
        .enumerate()
        .for_each(
            |(tile, (((acceleration, energy_rate), signal_velocity), pairs))| {
                let first = tile * TILE;
                let len = acceleration.len();
                let mut partners = Partners::new();
                // The halo, in slot order: only the pairs that reach into the tile.
                let halo = side.min(n - len);
                let mut unused = Sums::new(0.0);
                for back in (1..=halo).rev() {
                    let i = ring_slot(n, first, back, false);
                    walk.pairs_of::<false>(i, back, first, len, &mut partners, &mut unused);
                }
                for t in 0..len {
                    let mut sums = Sums::new(2.0 * input.sound_speed[first + t]);
                    walk.pairs_of::<true>(first + t, 1, first, len, &mut partners, &mut sums);
                    (
                        acceleration[t],
                        energy_rate[t],
                        signal_velocity[t],
                        pairs[t],
                    ) = sums.total();
                }
                for t in 0..len {
                    acceleration[t] += partners.acceleration[t];
                    energy_rate[t] += partners.energy_rate[t];
                    signal_velocity[t] = signal_velocity[t].max(partners.signal_velocity[t]);
                    pairs[t] += partners.pairs[t];
                }
            },
        );
}

/// What a slot's walk over its forward pairs reads: the state, the per-slot factors and
/// the block maxima of $h$.
struct ForwardWalk<'a, K, S, G> {
    kernel: &'a K,
    viscosity: Viscosity,
    scale: &'a S,
    input: &'a ForceInput<'a>,
    pressure_term: &'a [f64],
    inverse_smoothing_length: &'a [f64],
    block_max_smoothing_length: &'a [f64],
    block: usize,
    side: usize,
    pressure: std::marker::PhantomData<G>,
}

impl<K: Kernel, S: PairViscosityScale, G: PairPressure> ForwardWalk<'_, K, S, G> {
    /// Largest h over slots `first..=last` (cyclically), by whole blocks.
    fn max_over(&self, first: usize, last: usize) -> f64 {
        let block_max = self.block_max_smoothing_length;
        let (a, b) = (first / self.block, last / self.block);
        if first <= last {
            block_max[a..=b].iter().copied().fold(0.0, f64::max)
        } else {
            block_max[a..]
                .iter()
                .chain(&block_max[..=b])
                .copied()
                .fold(0.0, f64::max)
        }
    }

    /// Evaluates the pairs of slot `i` with the slots `from` steps after it and on, up to
    /// the reach: the partners' side of each goes to `partners` when the partner lies in
    /// the tile of `len` slots starting at `first`, and slot `i`'s own side to `own_sums`
    /// when `OWNER` (slot `i` lies in the tile; not for its halo).
    #[inline(always)]
    fn pairs_of<const OWNER: bool>(
        &self,
        i: usize,
        from: usize,
        first: usize,
        len: usize,
        partners: &mut Partners,
        own_sums: &mut Sums,
    ) {
        let input = self.input;
        let n = input.position.len();
        let side = self.side;
        if side == 0 || from > side {
            return;
        }
        let h = input.smoothing_length[i];
        let reach = SUPPORT
            * f64::max(
                h,
                self.max_over(ring_slot(n, i, 1, true), ring_slot(n, i, side, true)),
            );
        let own = Own {
            x: input.position[i],
            v: input.velocity[i],
            h,
            m: input.mass[i],
            rho: input.density[i],
            c: input.sound_speed[i],
            pressure_term: self.pressure_term[i],
            inverse_h: self.inverse_smoothing_length[i],
            reach,
        };
        // By value, so that the vectorised chunk loop reads no memory conditionally.
        let viscosity = self.viscosity;
        // The tile slot of slot j, or `len` and beyond when j lies outside the tile.
        let tile_slot = |j: usize| if j >= first { j - first } else { j + n - first };
        let mut s = from;
        while s <= side {
            if let Some(start) = chunk_start::<LANES>(n, i, s, true, side) {
                let xs = &input.position[start..][..LANES];
                let vs = &input.velocity[start..][..LANES];
                let hs = &input.smoothing_length[start..][..LANES];
                let rhos = &input.density[start..][..LANES];
                let cs = &input.sound_speed[start..][..LANES];
                let pts = &self.pressure_term[start..][..LANES];
                let ihs = &self.inverse_smoothing_length[start..][..LANES];
                let ms = &input.mass[start..][..LANES];
                // The partners' sums of the chunk's slots, or the padding as a sink when
                // they lie outside the tile, so that the lane loop has no branch.
                let t0 = tile_slot(start);
                let t0 = if t0 < len { t0 } else { TILE };
                let partner_acceleration: &mut [f64; LANES] = (&mut partners.acceleration
                    [t0..t0 + LANES])
                    .try_into()
                    .unwrap();
                let partner_energy_rate: &mut [f64; LANES] = (&mut partners.energy_rate
                    [t0..t0 + LANES])
                    .try_into()
                    .unwrap();
                let partner_signal: &mut [f64; LANES] = (&mut partners.signal_velocity
                    [t0..t0 + LANES])
                    .try_into()
                    .unwrap();
                let partner_pairs: &mut [u32; LANES] =
                    (&mut partners.pairs[t0..t0 + LANES]).try_into().unwrap();
                let mut within = [false; LANES];
                let mut partner_force = [0.0; LANES];
                let mut partner_heating = [0.0; LANES];
                let mut signal = [0.0; LANES];
                let mut pair_count = [0; LANES];
                for l in 0..LANES {
                    let t = pair_terms::<K, G>(
                        self.kernel,
                        &viscosity,
                        &own,
                        input.length,
                        xs[l],
                        vs[l],
                        hs[l],
                        rhos[l],
                        cs[l],
                        pts[l],
                        ihs[l],
                        ms[l],
                        self.scale.scale(i, start + l),
                    );
                    within[l] = t.within;
                    if OWNER {
                        own_sums.add(l, &t);
                    }
                    partner_force[l] = t.partner_force;
                    partner_heating[l] = t.partner_heating;
                    signal[l] = t.signal;
                    pair_count[l] = t.pairs;
                }
                for l in 0..LANES {
                    partner_acceleration[l] -= partner_force[l];
                    partner_energy_rate[l] += partner_heating[l];
                    partner_signal[l] = partner_signal[l].max(signal[l]);
                    partner_pairs[l] += pair_count[l];
                }
                if !within[LANES - 1] {
                    break;
                }
                s += LANES;
            } else {
                let j = ring_slot(n, i, s, true);
                let t = pair_terms::<K, G>(
                    self.kernel,
                    &viscosity,
                    &own,
                    input.length,
                    input.position[j],
                    input.velocity[j],
                    input.smoothing_length[j],
                    input.density[j],
                    input.sound_speed[j],
                    self.pressure_term[j],
                    self.inverse_smoothing_length[j],
                    input.mass[j],
                    self.scale.scale(i, j),
                );
                if !t.within {
                    break;
                }
                if OWNER {
                    own_sums.add(0, &t);
                }
                let tj = tile_slot(j);
                if tj < len {
                    partners.add(tj, &t);
                }
                s += 1;
            }
        }
    }
}
