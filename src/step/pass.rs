//! One partitioned pass over the state ([`super::partition`]): what each thread runs on
//! the chunks of slots it claims, phase after phase, and what it reports.
//!
//! The phases of a step, each done (every chunk of it, [`Claims::wait`]) before the
//! next reads what it wrote:
//! 1. the opening kick and drift; *done*; if the slots left cyclic position order,
//!    every thread stops here, and the step reorders them and starts again at 2;
//! 2. the smoothing lengths and support counts (the neighbour finder, or the solve of
//!    $h = \eta m/\rho$ with the density), the density, the equation of state with the
//!    state checks, and the force loop's per-slot pressure terms; *done*;
//! 3. the forward extents of the force walks (and the velocity gradients of the
//!    reconstruction); *done*;
//! 4. the force loop on the chunk's tiles, the conductivity, and the closing kick with
//!    its checks and Courant step; with a viscosity switch, *done*, then the switch's
//!    $\alpha_i$.
//!
//! Phase 2 needs only the positions of the other slots (and its own smoothing lengths),
//! phase 3 their support counts, phase 4 their densities, pressures, sound speeds,
//! pressure terms and extents, the switch their accelerations: each wait comes
//! before the first read of what the other threads wrote. A failure found in a phase
//! (a support too wide, an $h$ that does not converge, a bad state) stops every thread
//! once its phase is done, and the step reports the first failing slot.

use std::ops::Range;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use super::eos::{density_and_equation_of_state_of, equation_of_state_of};
use super::kick::{combine_outcomes, kick_and_drift_of, Kick, KickOutcome};
use super::partition::{Claims, Column, Phase};
use super::stability::{InstabilityReason, Previous};
use crate::gas::IdealGas;
use crate::lanes::{LaneForm, Lanewise, Wide};
use crate::scene::FinderKind;
use crate::scene::{SmoothingKind, SphSettings};
use crate::sph::dissipation::{
    acceleration_gradient_sums_of, velocity_gradients_of, Neighbourhood, Reconstructed,
    Reconstruction, SwitchRule, SwitchSums, ViscositySwitch,
};
use crate::sph::hydro::{
    extent_block, forces_of_tiles, pressure_terms_of, AveragedGradient, ConstantViscosity, Extras,
    ForceFactors, ForceInput, ForceOutput, GradH, GradientSums, PairPressure, PairViscosityScale,
    SwitchedViscosity, Viscosity,
};
use crate::sph::kernel::{Kernel, SUPPORT};
use crate::sph::neighbors::{GridFinder, NeighborFinder, SortFinder, SupportCounts};
use crate::sph::smoothing::{self, Failure, SolvedSlots, Summary};

/// Which phases a pass runs.
#[derive(Clone, Copy, Debug)]
pub(super) struct Plan {
    /// The opening kick and drift, $(\Delta t/2, \Delta t)$.
    pub drift: Option<(f64, f64)>,
    /// Phases 3 and 4 (without: the smoothing lengths and the density only).
    pub forces: bool,
    /// The closing kick, $\Delta t/2$.
    pub kick: Option<f64>,
    /// The step the switch advances its $\alpha_i$ by (0: not advanced).
    pub switch_dt: f64,
}

/// What one thread found in a pass, read by the others once a phase is done and by the step
/// after the pass.
#[derive(Clone, Debug, Default)]
pub(super) struct Report {
    /// Slots of the range followed, in cyclic order, by a slot that comes before them.
    pub descents: usize,
    /// The largest $h_i$ of the range (neighbour smoothing).
    pub largest_smoothing_length: f64,
    /// The solve of $h = \eta m/\rho$ of the range (density smoothing).
    pub smoothing: Option<Result<Summary, Failure>>,
    /// The range's first slot whose state fails the checks after the equation of state.
    pub state: Option<(usize, InstabilityReason)>,
    /// The closing kick's outcome.
    pub kick: Option<KickOutcome>,
    /// When the thread left each phase (thread 0's are the pass's part times).
    pub times: PhaseTimes,
}

/// What a chunk of phase 2 found: its first failing state, its solve of $h$ (density
/// smoothing) and its largest $h$.
type Chunk = (
    Option<(usize, InstabilityReason)>,
    Option<Result<Summary, Failure>>,
    f64,
);

impl Report {
    /// One more chunk's first failing state, solve and largest $h$
    /// ([`Pass::smoothing_and_density`]).
    fn add(&mut self, (state, smoothing, largest): Chunk) {
        self.state = match (self.state, state) {
            (Some(a), Some(b)) => Some(if b.0 < a.0 { b } else { a }),
            (a, b) => a.or(b),
        };
        self.smoothing = match (self.smoothing.take(), smoothing) {
            (Some(Err(a)), Some(Err(b))) => Some(Err(if b.slot < a.slot { b } else { a })),
            (Some(Err(a)), _) | (_, Some(Err(a))) => Some(Err(a)),
            (Some(Ok(a)), Some(Ok(b))) => Some(Ok(Summary {
                slots_per_side: a.slots_per_side.max(b.slots_per_side),
                max_smoothing_length: a.max_smoothing_length.max(b.max_smoothing_length),
                iterations: a.iterations + b.iterations,
                bisections: a.bisections + b.bisections,
            })),
            (a, b) => a.or(b),
        };
        self.largest_smoothing_length = self.largest_smoothing_length.max(largest);
    }
}

/// When a thread left each phase of a pass, and how long it spent on the parts that
/// its chunks interleave with another (thread 0's are the pass's part times).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct PhaseTimes {
    /// The drift done.
    pub drifted: Option<Instant>,
    /// Time spent finding smoothing lengths, within phase 2.
    pub smoothing: Duration,
    /// The density and equation of state done.
    pub densities: Option<Instant>,
    /// Time spent in the closing kick, within phase 4.
    pub kick: Duration,
    /// The force loop, the conductivity and the closing kick done.
    pub kicked: Option<Instant>,
    /// The switch done.
    pub switched: Option<Instant>,
}

/// How a thread's pass ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Ended {
    /// Every planned phase ran.
    Done,
    /// The drift broke the cyclic position order: the slots must be reordered.
    Reorder,
    /// A check failed (the reports say which).
    Failed,
}

/// The columns a pass writes, shared by its threads.
pub(super) struct Columns<'a> {
    pub position: Column<'a, f64>,
    pub velocity: Column<'a, f64>,
    pub specific_energy: Column<'a, f64>,
    pub velocity_half: Column<'a, f64>,
    pub energy_half: Column<'a, f64>,
    pub smoothing_length: Column<'a, f64>,
    pub before: Column<'a, u32>,
    pub after: Column<'a, u32>,
    pub density: Column<'a, f64>,
    pub pressure: Column<'a, f64>,
    pub sound_speed: Column<'a, f64>,
    pub omega: Column<'a, f64>,
    pub pressure_term: Column<'a, f64>,
    pub inverse_smoothing_length: Column<'a, f64>,
    pub forward_extent: Column<'a, u32>,
    pub velocity_gradient: Column<'a, f64>,
    /// The force loop's sums of the velocity gradient for the switch, $G_i$ and $D_i$,
    /// and the gather's $A_i$ ([`crate::sph::dissipation::SwitchSums`]).
    pub gradient: Column<'a, f64>,
    pub gradient_norm: Column<'a, f64>,
    pub acceleration_gradient: Column<'a, f64>,
    pub acceleration: Column<'a, f64>,
    pub energy_rate: Column<'a, f64>,
    pub signal_velocity: Column<'a, f64>,
    pub velocity_next: Column<'a, f64>,
    pub energy_next: Column<'a, f64>,
    pub viscosity_alpha: Column<'a, f64>,
}

/// Everything a pass reads besides the columns: the settings, the columns no phase
/// writes, the state the step starts from, the chunks' claims and the threads' reports.
pub(super) struct Pass<'a, K> {
    pub kernel: &'a K,
    pub sph: &'a SphSettings,
    pub length: f64,
    pub gas: IdealGas,
    pub viscosity: Viscosity,
    pub switch: Option<ViscositySwitch>,
    pub reconstruction: Option<Reconstruction>,
    pub finder: FinderKind,
    pub form: LaneForm,
    pub plan: Plan,
    pub id: &'a [u32],
    pub mass: &'a [f64],
    pub previous: Previous<'a>,
    pub columns: Columns<'a>,
    pub claims: Claims,
    pub reports: &'a [Mutex<Report>],
}

/// Locks a report: its lock is never held across a panic of the pass's own code but
/// for a bug, so a poisoned one is taken as it is.
fn report(reports: &[Mutex<Report>], t: usize) -> std::sync::MutexGuard<'_, Report> {
    reports[t]
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

impl<K: Kernel> Pass<'_, K> {
    /// Every thread's reports, folded with `f` from `init`.
    fn fold<T>(&self, init: T, mut f: impl FnMut(T, &Report) -> T) -> T {
        let mut value = init;
        for t in 0..self.reports.len() {
            value = f(value, &report(self.reports, t));
        }
        value
    }

    /// Thread `t`'s part of the pass: in each phase, the chunks it claims
    /// ([`Claims::next`]), each added to the thread's report before it is marked done,
    /// then the wait for the phase's last chunk. A thread that starts late finds the
    /// phases the others finished done and joins the first one still open.
    pub(super) fn run_thread(&self, t: usize) -> Ended {
        let mut times = PhaseTimes::default();
        let form = self.form;
        let claims = &self.claims;
        if let Some(drift) = self.plan.drift {
            while let Some(range) = claims.next(Phase::Drift) {
                let descents = form.run(Drift {
                    pass: self,
                    drift,
                    range,
                });
                report(self.reports, t).descents += descents;
                claims.finish(Phase::Drift);
            }
            claims.wait(Phase::Drift);
            times.drifted = Some(Instant::now());
            if self.fold(0, |sum, r| sum + r.descents) > 1 {
                report(self.reports, t).times = times;
                return Ended::Reorder;
            }
        }
        while let Some(range) = claims.next(Phase::Density) {
            let chunk = form.run(Smoothing {
                pass: self,
                range,
                times: &mut times,
            });
            report(self.reports, t).add(chunk);
            claims.finish(Phase::Density);
        }
        claims.wait(Phase::Density);
        times.densities = Some(Instant::now());
        report(self.reports, t).times = times;
        let Some((slots_per_side, largest)) = self.smoothing_found() else {
            return Ended::Failed;
        };
        if self.fold(false, |bad, r| bad || r.state.is_some()) {
            return Ended::Failed;
        }
        if !self.plan.forces {
            return Ended::Done;
        }
        while let Some(range) = claims.next(Phase::Extents) {
            form.run(Extents {
                pass: self,
                range,
                found: (slots_per_side, largest),
            });
            claims.finish(Phase::Extents);
        }
        claims.wait(Phase::Extents);
        while let Some(range) = claims.next(Phase::Forces) {
            let chunk = form.run(Forces {
                pass: self,
                range,
                found: slots_per_side,
                times: &mut times,
            });
            let mut own = report(self.reports, t);
            own.kick = match (own.kick, chunk) {
                (Some(a), Some(b)) => Some(combine_outcomes(a, b)),
                (a, b) => a.or(b),
            };
            drop(own);
            claims.finish(Phase::Forces);
        }
        times.kicked = Some(Instant::now());
        if let Some(switch) = self.switch.filter(|_| self.plan.switch_dt > 0.0) {
            claims.wait(Phase::Forces);
            while let Some(range) = claims.next(Phase::Switch) {
                form.run(Switch {
                    pass: self,
                    switch,
                    range,
                });
                claims.finish(Phase::Switch);
            }
            times.switched = Some(Instant::now());
        }
        report(self.reports, t).times = times;
        Ended::Done
    }

    /// Phase 1 on `range`: the opening kick and drift from the kept state; the range's
    /// descents of the cyclic order.
    #[inline(always)]
    fn drift<W: Wide>(&self, (half, dt): (f64, f64), range: Range<usize>) -> usize {
        let c = &self.columns;
        // SAFETY: phase 1 writes the range's own slots of these five columns only, and
        // reads none of them (it reads the kept state).
        let out = unsafe {
            [
                c.position.write(range.clone()),
                c.velocity.write(range.clone()),
                c.specific_energy.write(range.clone()),
                c.velocity_half.write(range.clone()),
                c.energy_half.write(range.clone()),
            ]
        };
        let times = (half, dt, self.length);
        kick_and_drift_of::<W>(&self.previous, self.id, times, range.start, out)
    }

    /// Phase 2 on `range`: smoothing lengths and support counts, density, equation of
    /// state and checks, and pressure terms. The range's first failing
    /// state, its solve of $h$ (density smoothing) and its largest $h$.
    #[inline(always)]
    fn smoothing_and_density<W: Wide>(&self, range: Range<usize>, times: &mut PhaseTimes) -> Chunk {
        let started = Instant::now();
        let c = &self.columns;
        let first = range.start;
        // SAFETY: phase 2 reads the positions, velocities and energies, which no thread
        // writes in it, and writes the range's own slots of the other columns below
        // (and reads of those only its own).
        let (x, v, u) = unsafe {
            (
                c.position.read(),
                c.velocity.read(),
                c.specific_energy.read(),
            )
        };
        let own = |column| own_slots(column, &range);
        let (h, rho, pressure, sound_speed) = (
            own(&c.smoothing_length),
            own(&c.density),
            own(&c.pressure),
            own(&c.sound_speed),
        );
        let (before, after) =
            unsafe { (c.before.write(range.clone()), c.after.write(range.clone())) };
        let (mut smoothing, mut largest) = (None, 0.0);
        let omega: &mut [f64] = match self.sph.smoothing {
            SmoothingKind::Neighbors => {
                let k = self.sph.neighbors;
                let counts = Some((&mut *before, &mut *after));
                let (id, length) = (self.id, self.length);
                largest = match self.finder {
                    FinderKind::Grid => {
                        GridFinder.smoothing_lengths_of::<W>(x, id, length, k, first, h, counts)
                    }
                    FinderKind::Sort => {
                        SortFinder.smoothing_lengths_of::<W>(x, id, length, k, first, h, counts)
                    }
                };
                times.smoothing += started.elapsed();
                // A support of half the ring or more stops the step before the density.
                if SUPPORT * largest >= 0.5 * self.length || largest.is_nan() {
                    return (None, None, largest);
                }
                &mut []
            }
            SmoothingKind::Density => {
                let omega = own(&c.omega);
                let solved = SolvedSlots {
                    smoothing_length: &mut *h,
                    density: &mut *rho,
                    omega: &mut *omega,
                    before: &mut *before,
                    after: &mut *after,
                };
                let constraint = self.sph.constraint();
                let (kernel, mass, length) = (self.kernel, self.mass, self.length);
                let solve =
                    smoothing::solve_of::<W, K>(kernel, constraint, x, mass, length, first, solved);
                times.smoothing += started.elapsed();
                let failed = solve.is_err();
                smoothing = Some(solve);
                if failed {
                    return (None, smoothing, 0.0);
                }
                omega
            }
        };
        let state = match self.sph.smoothing {
            SmoothingKind::Neighbors => density_and_equation_of_state_of::<W, K>(
                self.kernel,
                self.gas,
                self.length,
                first,
                (x, v, self.mass, u),
                (h, before, after),
                [&mut *rho, &mut *pressure, &mut *sound_speed],
            ),
            SmoothingKind::Density => {
                equation_of_state_of::<W>(self.gas, first, (x, v, u), rho, pressure, sound_speed)
            }
        };
        if !self.plan.forces {
            return (state, smoothing, largest);
        }
        let (pressure_term, inverse_h) = (own(&c.pressure_term), own(&c.inverse_smoothing_length));
        let slots = (&*pressure, &*rho, &*h);
        // The forms' per-slot factors of the range's slots, numbered from 0 in `omega`.
        match self.sph.smoothing {
            SmoothingKind::Neighbors => {
                pressure_terms_of(&AveragedGradient, 0, slots, pressure_term, inverse_h)
            }
            SmoothingKind::Density => {
                let form = GradH { omega };
                pressure_terms_of(&form, 0, slots, pressure_term, inverse_h)
            }
        }
        (state, smoothing, largest)
    }

    /// After phase 2: the most slots between two particles that interact and the
    /// largest $h$, or `None` when the smoothing lengths failed (a support too wide, a
    /// solve that failed).
    fn smoothing_found(&self) -> Option<(usize, f64)> {
        match self.sph.smoothing {
            SmoothingKind::Neighbors => {
                let largest = self.fold(0.0, |h: f64, r| h.max(r.largest_smoothing_length));
                let reach = SUPPORT * largest;
                (!reach.is_nan() && reach < 0.5 * self.length)
                    .then_some((self.sph.neighbors, largest))
            }
            SmoothingKind::Density => {
                let mut found = Some((0, 0.0));
                for t in 0..self.reports.len() {
                    match (&report(self.reports, t).smoothing, found) {
                        (Some(Err(_)), _) => found = None,
                        (Some(Ok(s)), Some((side, largest))) => {
                            found = Some((
                                s.slots_per_side.max(side),
                                s.max_smoothing_length.max(largest),
                            ))
                        }
                        _ => {}
                    }
                }
                found
            }
        }
    }

    /// The neighbourhood of the pair walks outside the force loop.
    fn neighbourhood<'b>(
        &self,
        position: &'b [f64],
        smoothing_length: &'b [f64],
        slots_per_side: usize,
        largest: f64,
    ) -> Neighbourhood<'b> {
        Neighbourhood {
            position,
            smoothing_length,
            slots_per_side,
            reach: SUPPORT * largest,
            length: self.length,
        }
    }

    /// Phase 3 on `range`: the forward extents of the force walks, and the velocity
    /// gradients of the reconstruction.
    #[inline(always)]
    fn extents_and_gradients(&self, range: Range<usize>, slots_per_side: usize, largest: f64) {
        let c = &self.columns;
        let n = c.position.len();
        let side = slots_per_side.min(n.saturating_sub(1) / 2);
        let block = extent_block(n, side);
        // SAFETY: phase 3 reads the support counts, positions, masses, velocities and
        // smoothing lengths, which no thread writes in it, and writes the range's own
        // extents and gradients.
        let (before, after) = unsafe { (c.before.read(), c.after.read()) };
        let extent = unsafe { c.forward_extent.write(range.clone()) };
        for (b, extent) in extent.chunks_mut(block).enumerate() {
            let first = range.start + b * block;
            SupportCounts::forward_extents_of(before, after, first, side, extent);
        }
        if self.reconstruction.is_some() {
            let (x, v, h) = unsafe {
                (
                    c.position.read(),
                    c.velocity.read(),
                    c.smoothing_length.read(),
                )
            };
            let around = self.neighbourhood(x, h, slots_per_side, largest);
            let gradient = unsafe { c.velocity_gradient.write(range.clone()) };
            velocity_gradients_of(self.kernel, &around, self.mass, v, range.start, gradient);
        }
    }

    /// Phase 4's force loop on the range's tiles, with the conductivity and the sums of
    /// the velocity gradient that a scene asks for.
    #[inline(always)]
    fn forces<W: Wide>(&self, range: Range<usize>, slots_per_side: usize) {
        let c = &self.columns;
        // SAFETY: phase 4 reads every column below but the rates and sums, which it
        // writes for the range's own slots only (and the kick's own columns).
        let input = unsafe {
            ForceInput {
                position: c.position.read(),
                velocity: c.velocity.read(),
                specific_energy: c.specific_energy.read(),
                mass: self.mass,
                density: c.density.read(),
                pressure: c.pressure.read(),
                sound_speed: c.sound_speed.read(),
                smoothing_length: c.smoothing_length.read(),
                slots_per_side,
                length: self.length,
            }
        };
        let factors = unsafe {
            ForceFactors {
                pressure_term: c.pressure_term.read(),
                inverse_smoothing_length: c.inverse_smoothing_length.read(),
                forward_extent: c.forward_extent.read(),
            }
        };
        let extras = self.extras();
        let own_or_none = |column, wanted: bool| own_slots_if(column, &range, wanted);
        let output = unsafe {
            ForceOutput {
                acceleration: c.acceleration.write(range.clone()),
                energy_rate: c.energy_rate.write(range.clone()),
                signal_velocity: c.signal_velocity.write(range.clone()),
                gradient: own_or_none(&c.gradient, extras.gradient != GradientSums::None),
                gradient_norm: own_or_none(
                    &c.gradient_norm,
                    extras.gradient == GradientSums::WithNorm,
                ),
            }
        };
        let alpha = unsafe { c.viscosity_alpha.read() };
        let omega = unsafe { c.omega.read() };
        let gradient = unsafe { c.velocity_gradient.read() };
        let loop_with = ForceLoop {
            pass: self,
            input: &input,
            factors: &factors,
            extras,
            first: range.start,
        };
        match self.sph.smoothing {
            SmoothingKind::Neighbors => {
                loop_with.with_scale::<W, _>(&AveragedGradient, alpha, gradient, output)
            }
            SmoothingKind::Density => {
                loop_with.with_scale::<W, _>(&GradH { omega }, alpha, gradient, output)
            }
        }
    }

    /// What the force loop adds for the scene: its conductivity, and the sums its
    /// viscosity switch needs.
    fn extras(&self) -> Extras {
        let sph = self.sph;
        Extras {
            conductivity: sph
                .conductivity
                .then_some((0.5 * sph.alpha_u, sph.conductivity_signal)),
            gradient: match self.switch.map(|s| s.rule) {
                None => GradientSums::None,
                Some(SwitchRule::MorrisMonaghan) => GradientSums::Numerator,
                Some(SwitchRule::CullenDehnen) => GradientSums::WithNorm,
            },
        }
    }

    /// Phase 4's closing kick on `range`, into the next velocities and energies.
    #[inline(always)]
    fn closing_kick<W: Wide>(&self, half: f64, range: Range<usize>) -> KickOutcome {
        let c = &self.columns;
        // SAFETY: the range's own slots: the rates this thread just wrote, the kept half
        // step, and its own entries of the next state; positions, densities, pressures
        // and smoothing lengths are read-only in phase 4.
        let kick = unsafe {
            Kick {
                half,
                velocity_half: c.velocity_half.write(range.clone()),
                energy_half: c.energy_half.write(range.clone()),
                acceleration: c.acceleration.write(range.clone()),
                energy_rate: c.energy_rate.write(range.clone()),
                position: &c.position.read()[range.clone()],
                density: &c.density.read()[range.clone()],
                pressure: &c.pressure.read()[range.clone()],
                smoothing_length: &c.smoothing_length.read()[range.clone()],
                signal_velocity: c.signal_velocity.write(range.clone()),
            }
        };
        let (velocity, energy) = unsafe {
            (
                c.velocity_next.write(range.clone()),
                c.energy_next.write(range.clone()),
            )
        };
        kick.of_range::<W>(self.sph, range.start, velocity, energy)
    }

    /// Once phase 4 is done: the switch's $\alpha_i$ of `range`, from
    /// the force loop's sums (and, for Cullen & Dehnen, the gradient of the
    /// accelerations, gathered here).
    #[inline(always)]
    fn evolve_switch<W: Wide>(&self, switch: ViscositySwitch, range: Range<usize>) {
        let c = &self.columns;
        // SAFETY: once phase 4 is done nothing but the range's own alpha and A_i is written.
        let (x, a) = unsafe { (c.position.read(), c.acceleration.read()) };
        let own = |column| own_slots_to_read(column, &range);
        let (h, rho, sound_speed, signal) = (
            own(&c.smoothing_length),
            own(&c.density),
            own(&c.sound_speed),
            own(&c.signal_velocity),
        );
        let cullen_dehnen = switch.rule == SwitchRule::CullenDehnen;
        let gradient = own(&c.gradient);
        let gradient_norm: &[f64] = if cullen_dehnen {
            own(&c.gradient_norm)
        } else {
            &[]
        };
        let acceleration_gradient: &[f64] = if cullen_dehnen {
            let (before, after) = unsafe { (c.before.read(), c.after.read()) };
            let counts = (h, &before[range.clone()], &after[range.clone()]);
            let sums = own_slots(&c.acceleration_gradient, &range);
            let columns = (x, self.mass, a);
            acceleration_gradient_sums_of::<W, K>(
                self.kernel,
                columns,
                self.length,
                range.start,
                counts,
                sums,
            );
            sums
        } else {
            &[]
        };
        let sums = SwitchSums {
            gradient,
            gradient_norm,
            acceleration_gradient,
            density: rho,
            sound_speed,
            smoothing_length: h,
            signal_velocity: signal,
        };
        let alpha = unsafe { c.viscosity_alpha.write(range.clone()) };
        switch.advance_from_sums(&sums, self.plan.switch_dt, alpha);
    }
}

/// Phase 1 of a thread ([`Pass::drift`]) on the lanes it is run with.
struct Drift<'p, 'a, K> {
    pass: &'p Pass<'a, K>,
    drift: (f64, f64),
    range: Range<usize>,
}

impl<K: Kernel> Lanewise for Drift<'_, '_, K> {
    type Output = usize;
    #[inline(always)]
    fn run<W: Wide>(self) -> usize {
        self.pass.drift::<W>(self.drift, self.range)
    }
}

/// Phase 2 of a thread ([`Pass::smoothing_and_density`]) on the lanes it is run with.
struct Smoothing<'p, 'a, K> {
    pass: &'p Pass<'a, K>,
    range: Range<usize>,
    times: &'p mut PhaseTimes,
}

impl<K: Kernel> Lanewise for Smoothing<'_, '_, K> {
    type Output = Chunk;
    #[inline(always)]
    fn run<W: Wide>(self) -> Self::Output {
        self.pass.smoothing_and_density::<W>(self.range, self.times)
    }
}

/// Phase 3 of a thread ([`Pass::extents_and_gradients`]) on the lanes it is run with;
/// `found` is the most slots between two particles that interact and the largest $h$.
struct Extents<'p, 'a, K> {
    pass: &'p Pass<'a, K>,
    range: Range<usize>,
    found: (usize, f64),
}

impl<K: Kernel> Lanewise for Extents<'_, '_, K> {
    type Output = ();
    #[inline(always)]
    fn run<W: Wide>(self) {
        let (side, largest) = self.found;
        self.pass.extents_and_gradients(self.range, side, largest)
    }
}

/// Phase 4 of a thread, the force loop and the closing kick ([`Pass::forces`],
/// [`Pass::closing_kick`]), on the lanes it is run with; `found` is the most slots
/// between two particles that interact.
struct Forces<'p, 'a, K> {
    pass: &'p Pass<'a, K>,
    range: Range<usize>,
    found: usize,
    times: &'p mut PhaseTimes,
}

impl<K: Kernel> Lanewise for Forces<'_, '_, K> {
    type Output = Option<KickOutcome>;
    #[inline(always)]
    fn run<W: Wide>(self) -> Option<KickOutcome> {
        let (pass, range) = (self.pass, self.range);
        let slots_per_side = self.found;
        pass.forces::<W>(range.clone(), slots_per_side);
        let half = pass.plan.kick?;
        let started = Instant::now();
        let kick = pass.closing_kick::<W>(half, range);
        self.times.kick += started.elapsed();
        Some(kick)
    }
}

/// The switch's step of a thread ([`Pass::evolve_switch`]) on the lanes it is run with.
struct Switch<'p, 'a, K> {
    pass: &'p Pass<'a, K>,
    switch: ViscositySwitch,
    range: Range<usize>,
}

impl<K: Kernel> Lanewise for Switch<'_, '_, K> {
    type Output = ();
    #[inline(always)]
    fn run<W: Wide>(self) {
        self.pass.evolve_switch::<W>(self.switch, self.range)
    }
}

/// The slots of `range` of `column`, to write (in the phase where they are the thread's own).
#[allow(clippy::mut_from_ref)]
fn own_slots<'c>(column: &'c Column<'_, f64>, range: &Range<usize>) -> &'c mut [f64] {
    // SAFETY: called for the thread's own range, whose slots no other thread touches in
    // the phase, once per column and phase (each slice is the only borrow of them).
    unsafe { column.write(range.clone()) }
}

/// [`own_slots`] where `wanted`, else no slots.
#[allow(clippy::mut_from_ref)]
fn own_slots_if<'c>(
    column: &'c Column<'_, f64>,
    range: &Range<usize>,
    wanted: bool,
) -> &'c mut [f64] {
    if wanted {
        own_slots(column, range)
    } else {
        &mut []
    }
}

/// The slots of `range` of `column`, to read (in a phase where no thread writes them).
fn own_slots_to_read<'c>(column: &'c Column<'_, f64>, range: &Range<usize>) -> &'c [f64] {
    // SAFETY: called where the column is read-only in the phase.
    unsafe { &column.read()[range.clone()] }
}

/// The force loop of a thread's tiles, compiled for each pressure form and viscosity
/// scale.
struct ForceLoop<'a, 'b, K> {
    pass: &'a Pass<'b, K>,
    input: &'a ForceInput<'a>,
    factors: &'a ForceFactors<'a>,
    extras: Extras,
    first: usize,
}

impl<K: Kernel> ForceLoop<'_, '_, K> {
    /// The loop with the pressure form `pressure`, and the viscosity's constant or
    /// switched coefficients (`alpha`), on $v_{ij}$ or on the reconstructed velocities
    /// of the slopes `gradient`.
    #[inline(always)]
    fn with_scale<W: Wide, G: PairPressure>(
        &self,
        pressure: &G,
        alpha: &[f64],
        gradient: &[f64],
        output: ForceOutput<'_>,
    ) {
        match self.pass.switch {
            None => self.reconstructed::<W, G, _>(pressure, ConstantViscosity, gradient, output),
            Some(switch) => {
                let scale = SwitchedViscosity {
                    alpha,
                    half_inverse_alpha_max: 0.5 / switch.alpha_max,
                };
                self.reconstructed::<W, G, _>(pressure, scale, gradient, output)
            }
        }
    }

    /// The loop with `scale`, reconstructed or not.
    #[inline(always)]
    fn reconstructed<W: Wide, G: PairPressure, S: PairViscosityScale>(
        &self,
        pressure: &G,
        scale: S,
        velocity_gradient: &[f64],
        output: ForceOutput<'_>,
    ) {
        match self.pass.reconstruction {
            None => self.run::<W, G, S>(pressure, &scale, output),
            Some(reconstruction) => {
                let scale = Reconstructed {
                    inner: scale,
                    velocity_gradient,
                    reconstruction,
                };
                self.run::<W, G, _>(pressure, &scale, output)
            }
        }
    }

    #[inline(always)]
    fn run<W: Wide, G: PairPressure, S: PairViscosityScale>(
        &self,
        pressure: &G,
        scale: &S,
        output: ForceOutput<'_>,
    ) {
        let pass = self.pass;
        forces_of_tiles::<W, K, S, G>(
            pass.kernel,
            &pass.viscosity,
            scale,
            pressure,
            self.input,
            self.factors,
            self.extras,
            self.first,
            output,
        );
    }
}
