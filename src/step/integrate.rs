//! Kick-drift-kick leapfrog with a signal-velocity time step.
//!
//! One step of length $\Delta t$, with $a^n, \dot u^n$ from the previous force pass:
//! $$v^{n+1/2} = v^n + \tfrac{\Delta t}{2} a^n, \quad u^{n+1/2} = u^n + \tfrac{\Delta t}{2}\dot u^n,
//! \quad x^{n+1} = x^n + \Delta t\, v^{n+1/2},$$
//! then the force pass at $x^{n+1}$ with the predicted $\tilde v = v^{n+1/2} +
//! \tfrac{\Delta t}{2} a^n$ and $\tilde u = u^{n+1/2} + \tfrac{\Delta t}{2}\dot u^n$, and
//! $$v^{n+1} = v^{n+1/2} + \tfrac{\Delta t}{2} a^{n+1}, \quad
//! u^{n+1} = u^{n+1/2} + \tfrac{\Delta t}{2}\dot u^{n+1}.$$
//!
//! A force pass: restore cyclic position order (counting sort, only when particles have
//! overtaken each other), smoothing lengths from the neighbour finder and density by
//! summation (or, with `smoothing = "density"`, both solved together from the previous
//! step's $h$, [`crate::sph::smoothing`], and the grad-h force terms), the equation of state,
//! then forces.
//!
//! Time step: the Courant condition on the signal velocity,
//! $$\Delta t = C \min_i \frac{h_i}{v^{\rm sig}_i},$$
//! optionally also limited by the energy and force conditions (`sph.energy_cfl` $= C_u$,
//! `sph.force_cfl` $= C_a$, off by default):
//! $$\Delta t \le C_u \min_i \frac{u_i}{|\dot u_i|}, \qquad
//! \Delta t \le C_a \min_i \sqrt{\frac{h_i}{|a_i|}}.$$
//! The energy condition keeps a half kick from taking more than a fraction $C_u/2$ of a
//! particle's $u$. It matters where the Courant step does not see the rate: with a
//! density ratio of $10^5$ and equal spacing, the thin-side particles next to the
//! interface have summed densities far above their own and cool by expansion at a rate
//! that took $u < 0$ within 10 to 30 Courant steps (README, "Limits").
//! With $h$ set by a neighbour count, $h_i \approx (k/4)\,\Delta x_i$ (16 spacings at
//! $k = 64$). Particles do overtake each other at the contact at $k = 64$, but a step
//! limited by the spacing $m_i/\rho_i$ instead (16 times smaller) gives the same
//! crossings and the same profile (README, "Time step"): the crossing comes from the
//! contact's pressure blip, not from the integration. The finder and the force loop stay
//! exact through it, since the slots are re-sorted whenever the order changes.

use std::sync::Mutex;
use std::time::Instant;

use rayon::prelude::*;

use crate::particles::Particles;
use crate::scene::{
    ConductivitySignalKind, KernelKind, ReconstructionKind, Scene, SmoothingKind, SphSettings,
    ViscosityKind,
};
use crate::sph::dissipation::{
    self, ConstantViscosity, Neighbourhood, PairViscosityScale, Reconstructed, Reconstruction,
    SlopeLimiter, SwitchInput, SwitchRule, SwitchedViscosity, ViscositySwitch,
};
use crate::sph::eos::IdealGas;
use crate::sph::hydro::{self, FinishedTile, ForceInput, ForceOutput, Then, TileFinish, Viscosity};
use crate::sph::kernel::{CubicSpline, Kernel, QuinticSpline, WendlandC2, WendlandC4, SUPPORT};
use crate::sph::lanes::{F64x8, Real, LANES};
use crate::sph::neighbors::grid::{cyclic_descents, CellGrid};
use crate::sph::neighbors::{self, NeighborFinder, SupportCounts};
use crate::sph::smoothing::{self, AveragedGradient, GradH, PairPressure};
use crate::step::spin;
use crate::step::stability::{self, particle_time_step, LastGood, Previous};
pub use crate::step::stability::{Instability, InstabilityReason};

/// Runs `$body` with `$kernel` bound to the kernel `$kind` names, so that each loop is
/// compiled for one kernel.
macro_rules! with_kernel {
    ($kind:expr, $kernel:ident => $body:expr) => {
        match $kind {
            KernelKind::CubicSpline => {
                let $kernel = &CubicSpline;
                $body
            }
            KernelKind::QuinticSpline => {
                let $kernel = &QuinticSpline;
                $body
            }
            KernelKind::WendlandC2 => {
                let $kernel = &WendlandC2;
                $body
            }
            KernelKind::WendlandC4 => {
                let $kernel = &WendlandC4;
                $body
            }
        }
    };
}

/// Pressure and sound speed of slot `i` from its $\rho$ and $u$, written to `pressure`
/// and `sound_speed`, and the slot's state checks ([`stability::check_state_of`]): the
/// slot and the reason when it fails.
#[allow(clippy::too_many_arguments)]
#[inline]
fn equation_of_state_of(
    gas: IdealGas,
    i: usize,
    x: f64,
    v: f64,
    rho: f64,
    u: f64,
    pressure: &mut f64,
    sound_speed: &mut f64,
) -> Option<(usize, InstabilityReason)> {
    *pressure = gas.pressure(rho, u);
    *sound_speed = gas.sound_speed(rho, *pressure);
    stability::check_state_of(x, v, rho, *pressure, u)
        .err()
        .map(|reason| (i, reason))
}

/// Pressure and sound speed of the slots from `i` on (one, or eight lane by lane) from
/// their $\rho$ and $u$, written at `at` in `pressure` and `sound_speed`, and whether
/// each passes [`stability::check_state_of`].
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn equation_of_state_at<R: Real>(
    gas: IdealGas,
    i: usize,
    (x, v, rho, u): (&[f64], &[f64], &[f64], &[f64]),
    pressure: &mut [f64],
    sound_speed: &mut [f64],
    at: usize,
) -> R::Mask {
    let (rho_i, u_i) = (R::load_from(rho, i), R::load_from(u, i));
    let p = gas.pressure(rho_i, u_i);
    gas.sound_speed(rho_i, p).store_to(sound_speed, at);
    p.store_to(pressure, at);
    stability::state_is_good(R::load_from(x, i), R::load_from(v, i), rho_i, p, u_i)
}

/// [`equation_of_state_at`] of a chunk of slots from `i0` (eight together when it holds
/// eight), and its first failing slot, if any, with the reason.
#[inline(always)]
fn equation_of_state_of_chunk(
    gas: IdealGas,
    i0: usize,
    state: (&[f64], &[f64], &[f64], &[f64]),
    pressure: &mut [f64],
    sound_speed: &mut [f64],
) -> Option<(usize, InstabilityReason)> {
    if pressure.len() == LANES
        && F64x8::all(equation_of_state_at::<F64x8>(
            gas,
            i0,
            state,
            pressure,
            sound_speed,
            0,
        ))
    {
        return None;
    }
    // Slot by slot, for the reason (every slot's P and c written, as in a good chunk).
    let (x, v, rho, u) = state;
    let mut first = None;
    for l in 0..pressure.len() {
        let i = i0 + l;
        let bad = equation_of_state_of(
            gas,
            i,
            x[i],
            v[i],
            rho[i],
            u[i],
            &mut pressure[l],
            &mut sound_speed[l],
        );
        first = first.or(bad);
    }
    first
}

/// The force loop with the viscosity's constant or switched coefficients, on $v_{ij}$ or,
/// with `reconstruction`, on the reconstructed velocities of the slopes `gradient`.
#[allow(clippy::too_many_arguments)]
fn forces_with<K: Kernel, G: PairPressure>(
    kernel: &K,
    viscosity: &Viscosity,
    switch: Option<ViscositySwitch>,
    alpha: &[f64],
    reconstruction: Option<(Reconstruction, &[f64])>,
    pressure: &G,
    input: &ForceInput,
    workspace: &mut hydro::ForceWorkspace,
    output: ForceOutput,
) {
    match switch {
        None => forces_reconstructed(
            kernel,
            viscosity,
            ConstantViscosity,
            reconstruction,
            pressure,
            input,
            workspace,
            output,
        ),
        Some(switch) => {
            let scale = SwitchedViscosity {
                alpha,
                half_inverse_alpha_max: 0.5 / switch.alpha_max,
            };
            forces_reconstructed(
                kernel,
                viscosity,
                scale,
                reconstruction,
                pressure,
                input,
                workspace,
                output,
            )
        }
    }
}

/// [`forces_with`] for one kind of coefficients.
#[allow(clippy::too_many_arguments)]
fn forces_reconstructed<K: Kernel, S: PairViscosityScale, G: PairPressure>(
    kernel: &K,
    viscosity: &Viscosity,
    scale: S,
    reconstruction: Option<(Reconstruction, &[f64])>,
    pressure: &G,
    input: &ForceInput,
    workspace: &mut hydro::ForceWorkspace,
    output: ForceOutput,
) {
    match reconstruction {
        None => forces_by_reach(
            kernel, viscosity, &scale, pressure, input, workspace, output,
        ),
        Some((reconstruction, velocity_gradient)) => {
            let scale = Reconstructed {
                inner: scale,
                velocity_gradient,
                reconstruction,
            };
            forces_by_reach(
                kernel, viscosity, &scale, pressure, input, workspace, output,
            )
        }
    }
}

/// The force loop for the supports' length: gathered from both sides when they span
/// fewer slots than a chunk, each pair once otherwise ([`hydro::gathered_forces_into`]
/// chooses, by [`hydro::gathers`]).
fn forces_by_reach<K: Kernel, S: PairViscosityScale, G: PairPressure>(
    kernel: &K,
    viscosity: &Viscosity,
    scale: &S,
    pressure: &G,
    input: &ForceInput,
    workspace: &mut hydro::ForceWorkspace,
    output: ForceOutput,
) {
    hydro::gathered_forces_into(kernel, viscosity, scale, pressure, input, workspace, output);
}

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
fn kick_and_drift_chunk(
    previous: &Previous,
    id: &[u32],
    times: (f64, f64, f64),
    i0: usize,
    [x, v, u, v_half, u_half]: [&mut [f64]; 5],
) -> usize {
    let (n, len) = (id.len(), x.len());
    if len == LANES {
        kick_and_drift_at::<F64x8>(previous, i0, times, [x, v, u, v_half, u_half], 0);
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
    let ahead = |l: usize| {
        if l + 1 < len {
            (x[l + 1], id[i0 + l + 1])
        } else {
            (x_next, id[next])
        }
    };
    (0..len).filter(|&l| ahead(l) < (x[l], id[i0 + l])).count()
}

/// What the closing kick reads: $v^{n+1/2}$, $u^{n+1/2}$, the new rates, and the state
/// its checks and time step need.
struct Kick<'a> {
    half: f64,
    velocity_half: &'a [f64],
    energy_half: &'a [f64],
    acceleration: &'a [f64],
    energy_rate: &'a [f64],
    position: &'a [f64],
    density: &'a [f64],
    pressure: &'a [f64],
    smoothing_length: &'a [f64],
    signal_velocity: &'a [f64],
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
    fn chunk(
        &self,
        sph: &SphSettings,
        i0: usize,
        velocity: &mut [f64],
        specific_energy: &mut [f64],
    ) -> (Option<(usize, InstabilityReason)>, f64) {
        if velocity.len() == LANES {
            let (good, dt) = self.at::<F64x8>(sph, i0, velocity, specific_energy, 0);
            if F64x8::all(good) {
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

/// The closing kick of each force tile as soon as its terms are final
/// ([`hydro::TileFinish`]), on the thread that computed them, into the workspace's
/// `velocity_next` and `energy_next` (the force loop still reads $v$): what
/// [`Kick::chunk`] does in a pass of its own, slot for slot the same.
struct TileKick<'a> {
    sph: &'a SphSettings,
    half: f64,
    velocity_half: &'a [f64],
    energy_half: &'a [f64],
    position: &'a [f64],
    density: &'a [f64],
    pressure: &'a [f64],
    smoothing_length: &'a [f64],
    /// The first failing slot with its reason, and the smallest Courant step, over the
    /// tiles finished so far (in any order: the first slot and the minimum are the same).
    outcome: Mutex<KickOutcome>,
}

/// The first failing slot of a closing kick with its reason, and the next Courant step.
type KickOutcome = (Option<(usize, InstabilityReason)>, f64);

/// The outcome of two sets of slots: the earlier failing slot, the smaller step.
fn combine_outcomes((bad_a, dt_a): KickOutcome, (bad_b, dt_b): KickOutcome) -> KickOutcome {
    let bad = match (bad_a, bad_b) {
        (Some(a), Some(b)) => Some(if a.0 <= b.0 { a } else { b }),
        (a, b) => a.or(b),
    };
    (bad, f64::min(dt_a, dt_b))
}

impl TileFinish for TileKick<'_> {
    fn finish(&self, first: usize, tile: FinishedTile<'_>) {
        let slots = first..first + tile.acceleration.len();
        let kick = Kick {
            half: self.half,
            velocity_half: &self.velocity_half[slots.clone()],
            energy_half: &self.energy_half[slots.clone()],
            acceleration: tile.acceleration,
            energy_rate: tile.energy_rate,
            position: &self.position[slots.clone()],
            density: &self.density[slots.clone()],
            pressure: &self.pressure[slots.clone()],
            smoothing_length: &self.smoothing_length[slots],
            signal_velocity: tile.signal_velocity,
        };
        let outcome = tile
            .velocity
            .chunks_mut(LANES)
            .zip(tile.specific_energy.chunks_mut(LANES))
            .enumerate()
            .map(|(chunk, (v, u))| {
                let (bad, dt) = kick.chunk(self.sph, chunk * LANES, v, u);
                (bad.map(|(i, reason)| (first + i, reason)), dt)
            })
            .fold((None, f64::INFINITY), combine_outcomes);
        let mut kept = self
            .outcome
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        *kept = combine_outcomes(
            std::mem::replace(&mut *kept, (None, f64::INFINITY)),
            outcome,
        );
    }
}

/// Scratch space owned by the simulation: sized once, reused every step.
#[derive(Clone, Debug, Default)]
struct Workspace {
    velocity_half: Vec<f64>,
    energy_half: Vec<f64>,
    /// $v^{n+1}$ and $u^{n+1}$ of a closing kick run in the force tiles ([`TileKick`]),
    /// swapped into the particles after the force pass.
    velocity_next: Vec<f64>,
    energy_next: Vec<f64>,
    scratch: Vec<f64>,
    scratch_u32: Vec<u32>,
    forces: hydro::ForceWorkspace,
    /// The support counts of the $h_i$ from the neighbour finder (neighbour smoothing
    /// with the pair-once force loop only), which end that loop's walks.
    counts: SupportCounts,
    /// $\Omega_i$ of the grad-h terms (density smoothing only).
    omega: Vec<f64>,
    /// $(\partial_x v)_i$ of the reconstructed viscosity (with `reconstruction` only).
    velocity_gradient: Vec<f64>,
    /// $h_i$ at the start of the step (density smoothing only): the one field of the
    /// last good state that density smoothing cannot recompute from the others, being
    /// the Newton iteration's result from the step before.
    last_good_smoothing_length: Vec<f64>,
}

/// Wall time of the steps taken so far, by part, in seconds: where a step's time goes
/// (the step loop's timing report, `summary.json`'s `step_seconds`).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct StepTimes {
    /// The opening kick and drift, and the counting sort when the order broke.
    pub drift: f64,
    /// The smoothing lengths: the neighbour finder, or the solve of $h = \eta m/\rho$
    /// (with the density it sums).
    pub smoothing: f64,
    /// Density, equation of state and state checks (neighbour smoothing; the equation
    /// of state and checks alone with density smoothing).
    pub density: f64,
    /// The force loop, and with them the viscosity switch and conductivity; and the
    /// closing kick where the force tiles run it (scenes without conductivity).
    pub forces: f64,
    /// The closing kick, its checks and the next Courant step, where it runs as a pass
    /// of its own (with conductivity); else the swap of its results into the particles.
    pub kick: f64,
}

impl StepTimes {
    /// The parts added up.
    pub fn total(&self) -> f64 {
        self.drift + self.smoothing + self.density + self.forces + self.kick
    }
}

/// A simulation: the scene, the particles and the time.
pub struct Simulation {
    /// The scene being run.
    pub scene: Scene,
    /// The particle state; forces are always those of the current positions.
    pub particles: Particles,
    /// Simulation time.
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// Number of times the counting sort reordered the slots.
    pub reorders: u64,
    /// Where the time of the steps taken went.
    pub step_times: StepTimes,
    /// The smoothing and density parts of the last force pass.
    pass_times: StepTimes,
    /// What the last force pass's solve of $h = \eta m/\rho$ found (density smoothing
    /// only; zero otherwise).
    pub smoothing: smoothing::Summary,
    gas: IdealGas,
    viscosity: Viscosity,
    switch: Option<ViscositySwitch>,
    reconstruction: Option<Reconstruction>,
    grid: CellGrid,
    finder: Box<dyn NeighborFinder>,
    workspace: Workspace,
    last_good: LastGood,
    /// The Courant step of the state the last [`Simulation::step`] left, from its closing
    /// kick, until [`Simulation::next_time_step`] takes it.
    courant: Option<f64>,
}

impl Simulation {
    /// Sets up the scene's initial conditions and the first force pass.
    pub fn new(scene: &Scene) -> Result<Simulation, Instability> {
        let particles = Particles::from_scene(scene);
        Simulation::from_state(scene, particles, 0.0, 0)
    }

    /// Starts from positions, velocities, energies and masses at `time` after `step`
    /// steps; densities and forces are computed from them.
    pub fn from_state(
        scene: &Scene,
        particles: Particles,
        time: f64,
        step: u64,
    ) -> Result<Simulation, Instability> {
        let mut simulation = Simulation::resume(scene, particles, time, step);
        let p = &mut simulation.particles;
        if cyclic_descents(&p.position, &p.id) > 1 {
            let order = simulation
                .grid
                .position_order(&p.position, &p.id, scene.length);
            p.permute(
                order,
                &mut simulation.workspace.scratch,
                &mut simulation.workspace.scratch_u32,
            );
            simulation.reorders += 1;
        }
        simulation.force_pass(0.0, None)?;
        simulation.prepare_output();
        Ok(simulation)
    }

    /// Continues from a complete state (a snapshot written by this code) as it is: the
    /// stored forces and signal velocities are those the next step uses, so the run
    /// goes on exactly as if it had never stopped.
    pub fn resume(scene: &Scene, particles: Particles, time: f64, step: u64) -> Simulation {
        let n = particles.len();
        let sph = &scene.sph;
        let rule = match sph.viscosity {
            ViscosityKind::Constant => None,
            ViscosityKind::MorrisMonaghan => Some(SwitchRule::MorrisMonaghan),
            ViscosityKind::CullenDehnen => Some(SwitchRule::CullenDehnen),
        };
        let switch = rule.map(|rule| ViscositySwitch {
            rule,
            alpha_min: sph.alpha_min,
            alpha_max: sph.alpha_max,
            decay: sph.alpha_decay,
        });
        let limiter = match sph.reconstruction {
            ReconstructionKind::None => None,
            ReconstructionKind::VanLeer => Some(SlopeLimiter::VanLeer),
            ReconstructionKind::Minmod => Some(SlopeLimiter::Minmod),
        };
        let reconstruction = limiter.map(|limiter| Reconstruction {
            limiter,
            eta_crit: sph.reconstruction_eta_crit,
            eta_fold: sph.reconstruction_eta_fold,
        });
        let mut particles = particles;
        match switch {
            Some(switch) if particles.viscosity_alpha.len() != n => {
                particles.viscosity_alpha = vec![switch.alpha_max; n];
            }
            Some(_) => {}
            None => particles.viscosity_alpha.clear(),
        }
        let mut simulation = Simulation {
            scene: scene.clone(),
            particles,
            time,
            step,
            reorders: 0,
            smoothing: smoothing::Summary::default(),
            gas: IdealGas { gamma: scene.gamma },
            viscosity: Viscosity {
                alpha: switch.map_or(sph.alpha, |s| s.alpha_max),
                beta: sph.beta,
                epsilon: sph.epsilon,
            },
            switch,
            reconstruction,
            grid: CellGrid::default(),
            finder: neighbors::finder(scene.sph.finder),
            workspace: Workspace::default(),
            last_good: LastGood::default(),
            courant: None,
            step_times: StepTimes::default(),
            pass_times: StepTimes::default(),
        };
        let ws = &mut simulation.workspace;
        for buffer in [
            &mut ws.velocity_half,
            &mut ws.energy_half,
            &mut ws.velocity_next,
            &mut ws.energy_next,
            &mut ws.scratch,
        ] {
            buffer.resize(n, 0.0);
        }
        ws.scratch_u32.resize(n, 0);
        if reconstruction.is_some() {
            ws.velocity_gradient.resize(n, 0.0);
        }
        simulation
    }

    /// Smoothing lengths, density, EOS and forces at the current positions, which the
    /// callers have put in cyclic position order (`from_state` once, `step` after each
    /// drift); with
    /// the viscosity switch, then advances each $\alpha_i$ by `dt` (the step just taken).
    /// With `closing` ($\Delta t/2$), the force tiles also run the step's closing kick
    /// where the scene adds nothing to the rates after the force loop (no
    /// conductivity): then it returns the kick's outcome, and leaves its $v$, $u$ in the
    /// workspace.
    fn force_pass(
        &mut self,
        dt: f64,
        closing: Option<f64>,
    ) -> Result<Option<KickOutcome>, Instability> {
        let start = Instant::now();
        let max_smoothing_length = match self.scene.sph.smoothing {
            SmoothingKind::Neighbors => Some(self.smoothing_lengths_from_neighbors()?),
            SmoothingKind::Density => None,
        };
        self.pass_times.smoothing = start.elapsed().as_secs_f64();
        with_kernel!(self.scene.sph.kernel, kernel => {
            self.density_and_forces(kernel, max_smoothing_length, dt, closing)
        })
    }

    /// Whether the force loop ends its walks at the neighbour finder's support counts:
    /// the pair-once loop does (with neighbour smoothing), the gathered one has no use
    /// for them, and then the finder does not count them.
    fn walks_end_at_counts(&self) -> bool {
        !hydro::gathers(self.scene.sph.neighbors, self.particles.len())
    }

    /// $h_i$ from the neighbour finder; returns the largest, checked against $L/4$.
    fn smoothing_lengths_from_neighbors(&mut self) -> Result<f64, Instability> {
        let length = self.scene.length;
        let k = self.scene.sph.neighbors;
        let counted = self.walks_end_at_counts();
        let p = &mut self.particles;
        let max_smoothing_length = if !counted {
            self.finder.smoothing_lengths_into(
                &p.position,
                &p.id,
                length,
                k,
                &mut p.smoothing_length,
            )
        } else {
            self.finder.smoothing_lengths_and_counts_into(
                &p.position,
                &p.id,
                length,
                k,
                &mut p.smoothing_length,
                &mut self.workspace.counts,
            )
        };
        let reach = SUPPORT * max_smoothing_length;
        if reach.is_nan() || reach >= 0.5 * length {
            let slot = p
                .smoothing_length
                .iter()
                .position(|&h| h == max_smoothing_length || h.is_nan())
                .unwrap_or(0);
            let reason = if max_smoothing_length.is_finite() {
                InstabilityReason::SupportTooWide {
                    smoothing_length: max_smoothing_length,
                    half_length: 0.5 * length,
                }
            } else {
                InstabilityReason::SmoothingLengthNotFinite {
                    smoothing_length: max_smoothing_length,
                }
            };
            return Err(self.instability(slot, reason));
        }
        Ok(max_smoothing_length)
    }

    /// Density by summation at the current positions and smoothing lengths, with the
    /// same loop as the force pass's: by the support counts
    /// ([`Simulation::smoothing_lengths_from_neighbors`] left them) where the force
    /// loop ends its walks at them.
    fn density<K: Kernel>(&mut self, kernel: &K) {
        let counted = self.walks_end_at_counts();
        let p = &mut self.particles;
        let (x, m, h, length) = (&p.position, &p.mass, &p.smoothing_length, self.scene.length);
        if counted {
            let counts = &self.workspace.counts;
            hydro::density_within_into(kernel, x, m, h, length, counts, &mut p.density);
        } else {
            hydro::density_into(kernel, x, m, h, length, &mut p.density);
        }
    }

    /// Density, EOS and forces with one kernel: the kernel is chosen once per pass, and
    /// each loop is compiled for it. With `max_smoothing_length` the $h_i$ are set (from
    /// the neighbour count); without, they are solved with the density
    /// ([`smoothing::solve_into`], starting from the previous step's).
    fn density_and_forces<K: Kernel>(
        &mut self,
        kernel: &K,
        max_smoothing_length: Option<f64>,
        dt: f64,
        closing: Option<f64>,
    ) -> Result<Option<KickOutcome>, Instability> {
        let length = self.scene.length;
        let max_smoothing_length_given = max_smoothing_length.is_some();
        // Slots to look at on each side, and the largest h.
        let (slots_per_side, max_smoothing_length) = match max_smoothing_length {
            Some(max_smoothing_length) => {
                let start = Instant::now();
                self.density_equation_of_state_and_check(kernel)?;
                self.pass_times.density = start.elapsed().as_secs_f64();
                (self.scene.sph.neighbors, max_smoothing_length)
            }
            None => {
                let p = &mut self.particles;
                let omega = &mut self.workspace.omega;
                omega.resize(p.len(), 0.0);
                let start = Instant::now();
                let solved = smoothing::solve_into(
                    kernel,
                    self.scene.sph.eta,
                    &p.position,
                    &p.mass,
                    length,
                    &mut p.smoothing_length,
                    &mut p.density,
                    omega,
                );
                match solved {
                    Ok(summary) => {
                        self.smoothing = summary;
                        self.pass_times.smoothing += start.elapsed().as_secs_f64();
                        let start = Instant::now();
                        self.equation_of_state_and_check()?;
                        self.pass_times.density = start.elapsed().as_secs_f64();
                        (summary.slots_per_side, summary.max_smoothing_length)
                    }
                    Err(failure) => {
                        return Err(self.instability(failure.slot, failure.error.into()))
                    }
                }
            }
        };
        if self.reconstruction.is_some() {
            let p = &self.particles;
            let around = Neighbourhood {
                position: &p.position,
                smoothing_length: &p.smoothing_length,
                slots_per_side,
                reach: SUPPORT * max_smoothing_length,
                length,
            };
            dissipation::velocity_gradients_into(
                kernel,
                &around,
                &p.mass,
                &p.velocity,
                &mut self.workspace.velocity_gradient,
            );
        }
        let reconstruction = self
            .reconstruction
            .map(|r| (r, self.workspace.velocity_gradient.as_slice()));
        let walks_end_at_counts = self.walks_end_at_counts();
        let views = hydro::force_views(&mut self.particles, slots_per_side, length);
        let (mut input, mut output, alpha) = (views.input, views.output, views.viscosity_alpha);
        if max_smoothing_length_given && walks_end_at_counts {
            input.counts = Some(&self.workspace.counts);
        }
        // The closing kick in the tiles, unless conductivity changes du/dt after them.
        let tile_kick = closing
            .filter(|_| !self.scene.sph.conductivity)
            .map(|half| TileKick {
                sph: &self.scene.sph,
                half,
                velocity_half: &self.workspace.velocity_half,
                energy_half: &self.workspace.energy_half,
                position: input.position,
                density: input.density,
                pressure: input.pressure,
                smoothing_length: input.smoothing_length,
                outcome: Mutex::new((None, f64::INFINITY)),
            });
        if let Some(kick) = &tile_kick {
            output.then = Some(Then {
                finish: kick,
                velocity: &mut self.workspace.velocity_next,
                specific_energy: &mut self.workspace.energy_next,
            });
        }
        let omega = &self.workspace.omega;
        let forces = &mut self.workspace.forces;
        if max_smoothing_length_given {
            forces_with(
                kernel,
                &self.viscosity,
                self.switch,
                alpha,
                reconstruction,
                &AveragedGradient,
                &input,
                forces,
                output,
            );
        } else {
            forces_with(
                kernel,
                &self.viscosity,
                self.switch,
                alpha,
                reconstruction,
                &GradH { omega },
                &input,
                forces,
                output,
            );
        }
        let kicked = tile_kick.map(|kick| {
            kick.outcome
                .into_inner()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
        });
        let sph = &self.scene.sph;
        if !sph.conductivity && self.switch.is_none() {
            return Ok(kicked);
        }
        let p = &mut self.particles;
        let around = Neighbourhood {
            position: &p.position,
            smoothing_length: &p.smoothing_length,
            slots_per_side,
            reach: SUPPORT * max_smoothing_length,
            length,
        };
        if sph.conductivity {
            let signal = match sph.conductivity_signal {
                ConductivitySignalKind::Pressure => dissipation::ConductivitySignal::Pressure,
                ConductivitySignalKind::Velocity => dissipation::ConductivitySignal::Velocity,
            };
            dissipation::add_conductivity(
                kernel,
                sph.alpha_u,
                signal,
                &around,
                &p.velocity,
                &p.mass,
                &p.density,
                &p.pressure,
                &p.specific_energy,
                &mut p.energy_rate,
            );
        }
        if let Some(switch) = self.switch.filter(|_| dt > 0.0) {
            let state = SwitchInput {
                velocity: &p.velocity,
                acceleration: &p.acceleration,
                mass: &p.mass,
                density: &p.density,
                sound_speed: &p.sound_speed,
                signal_velocity: &p.signal_velocity,
            };
            switch.evolve_into(kernel, &around, &state, dt, &mut p.viscosity_alpha);
        }
        Ok(kicked)
    }

    /// Pressure and sound speed of every slot from its density and energy, and the checks
    /// of [`stability::check_state_of`], in one pass; the first failing slot, if any.
    fn equation_of_state_and_check(&mut self) -> Result<(), Instability> {
        let gas = self.gas;
        let p = &mut self.particles;
        let state = (
            &p.position[..],
            &p.velocity[..],
            &p.density[..],
            &p.specific_energy[..],
        );
        let bad = p
            .pressure
            .par_chunks_mut(LANES)
            .zip(p.sound_speed.par_chunks_mut(LANES))
            .enumerate()
            .with_min_len(crate::PAR_MIN_LEN / LANES)
            .filter_map(|(chunk, (pressure, c))| {
                equation_of_state_of_chunk(gas, chunk * LANES, state, pressure, c)
            })
            .min_by_key(|&(i, _)| i);
        self.first_failure(bad)
    }

    /// [`Simulation::density`] and [`Simulation::equation_of_state_and_check`] in one
    /// pass: each chunk's densities, then their pressures, sound speeds and checks.
    fn density_equation_of_state_and_check<K: Kernel>(
        &mut self,
        kernel: &K,
    ) -> Result<(), Instability> {
        let (gas, length) = (self.gas, self.scene.length);
        // With support counts, each chunk's slots side by side, as far as its widest
        // support ([`hydro::densities_within`]).
        let counts = self.walks_end_at_counts().then_some(&self.workspace.counts);
        let p = &mut self.particles;
        let (x, v, m, h, u) = (
            &p.position,
            &p.velocity,
            &p.mass,
            &p.smoothing_length,
            &p.specific_energy,
        );
        let bad = p
            .density
            .par_chunks_mut(LANES)
            .zip(p.pressure.par_chunks_mut(LANES))
            .zip(p.sound_speed.par_chunks_mut(LANES))
            .enumerate()
            .with_min_len(crate::PAR_MIN_LEN / LANES)
            .filter_map(|(chunk, ((rho, pressure), c))| {
                let i0 = chunk * LANES;
                match counts {
                    Some(counts) => {
                        let sides = counts.widest(i0, rho.len());
                        hydro::densities_within(kernel, x, m, h, length, i0, sides, rho);
                    }
                    None => {
                        for (l, rho) in rho.iter_mut().enumerate() {
                            *rho = hydro::density_of(kernel, x, m, h, length, i0 + l);
                        }
                    }
                }
                // The chunk's own densities, at offset 0.
                let state = (&x[i0..], &v[i0..], &rho[..], &u[i0..]);
                equation_of_state_of_chunk(gas, 0, state, pressure, c)
                    .map(|(l, reason)| (i0 + l, reason))
            })
            .min_by_key(|&(i, _)| i);
        self.first_failure(bad)
    }

    /// `Ok` without a failing slot, else the instability of the first one.
    fn first_failure(&self, bad: Option<(usize, InstabilityReason)>) -> Result<(), Instability> {
        match bad {
            None => Ok(()),
            Some((i, reason)) => Err(self.instability(i, reason)),
        }
    }

    fn instability(&self, slot: usize, reason: InstabilityReason) -> Instability {
        Instability {
            step: self.step,
            time: self.time,
            id: self.particles.id.get(slot).copied().unwrap_or(0),
            position: self
                .particles
                .position
                .get(slot)
                .copied()
                .unwrap_or(f64::NAN),
            reason,
        }
    }

    /// Pressure and sound speed of the current density and energy. The force pass
    /// evaluates them with the predicted energies $\tilde u$, which the closing kick
    /// replaces by $u^{n+1}$; output calls this ([`Simulation::prepare_output`]) so that a snapshot's $P$ and $c$ are
    /// those of its own $\rho$ and $u$. The next force pass recomputes both, so the run
    /// itself does not change.
    pub fn refresh_equation_of_state(&mut self) {
        let p = &mut self.particles;
        self.gas.pressure_and_sound_speed_into(
            &p.density,
            &p.specific_energy,
            &mut p.pressure,
            &mut p.sound_speed,
        );
    }

    /// The columns a snapshot shows that the steps leave stale: pressure and sound
    /// speed of the current $\rho$ and $u$ ([`Simulation::refresh_equation_of_state`])
    /// and the pair counts of the current positions and $h$
    /// ([`hydro::interacting_pairs_into`]). Output calls this before each snapshot; the
    /// run itself does not change.
    pub fn prepare_output(&mut self) {
        self.refresh_equation_of_state();
        let p = &mut self.particles;
        // How far out pairs can interact: k slots with h from the k nearest, the widest
        // support's slots on one side with h = eta m / rho.
        let slots_per_side = match self.scene.sph.smoothing {
            SmoothingKind::Neighbors => self.scene.sph.neighbors,
            SmoothingKind::Density => {
                let counts = &mut self.workspace.counts;
                counts.count_into(&p.position, &p.smoothing_length, self.scene.length);
                let widest = counts.before.iter().chain(&counts.after).max();
                widest.map_or(0, |&s| s as usize)
            }
        };
        hydro::interacting_pairs_into(
            &p.position,
            &p.smoothing_length,
            slots_per_side,
            self.scene.length,
            &mut p.interacting_pairs,
        );
    }

    /// The largest stable time step of the current state: the minimum over the
    /// particles of [`particle_time_step`].
    pub fn courant_time_step(&self) -> f64 {
        let p = &self.particles;
        let sph = &self.scene.sph;
        (0..p.len())
            .into_par_iter()
            .with_min_len(crate::PAR_MIN_LEN)
            .map(|i| particle_time_step(sph, p, i))
            .reduce(|| f64::INFINITY, f64::min)
    }

    /// The Courant time step, checked against the scene's floor and step limit.
    pub fn time_step(&self) -> Result<f64, Instability> {
        self.checked_time_step(self.courant_time_step())
    }

    /// [`Simulation::time_step`] for the step after a [`Simulation::step`], from the
    /// Courant step its closing kick computed in the same pass (the number
    /// [`Simulation::courant_time_step`] would give, since the state is the same), so that
    /// the run loop needs no pass of its own; computed afresh otherwise. The caller must
    /// not have changed `particles` since the step.
    pub fn next_time_step(&mut self) -> Result<f64, Instability> {
        let dt = match self.courant.take() {
            Some(dt) => dt,
            None => self.courant_time_step(),
        };
        self.checked_time_step(dt)
    }

    /// `dt` checked against the scene's floor and step limit.
    fn checked_time_step(&self, dt: f64) -> Result<f64, Instability> {
        match stability::time_step_problem(&self.scene, self.step, dt) {
            None => Ok(dt),
            Some(reason) => {
                let slot = stability::time_step_slot(&self.scene.sph, &self.particles);
                Err(self.instability(slot, reason))
            }
        }
    }

    /// After a failed [`Simulation::step`]: puts back the state from the start of that
    /// step, exactly as the run had it (a no-op if no step was taken).
    pub fn restore_last_good(&mut self) {
        self.courant = None;
        if !self.last_good.restore_into(&mut self.particles) {
            return;
        }
        self.time = self.last_good.time;
        self.step = self.last_good.step;
        // h and rho of the kept positions, as the pass that ended the kept step had
        // them (same positions, same loops), and P, c of the kept energies.
        let p = &mut self.particles;
        match self.scene.sph.smoothing {
            SmoothingKind::Neighbors => {
                // The kept state passed the support check in its own step.
                let checked = self.smoothing_lengths_from_neighbors();
                debug_assert!(checked.is_ok(), "the kept state passed before: {checked:?}");
                with_kernel!(self.scene.sph.kernel, kernel => self.density(kernel));
            }
            SmoothingKind::Density => {
                // The kept h solves rho h = eta m at the kept positions: the solve
                // stops at its first evaluation, with the pass's rho bit for bit.
                let ws = &mut self.workspace;
                p.smoothing_length
                    .clone_from(&ws.last_good_smoothing_length);
                ws.omega.resize(p.len(), 0.0);
                let solved = with_kernel!(self.scene.sph.kernel, kernel => {
                    smoothing::solve_into(
                        kernel,
                        self.scene.sph.eta,
                        &p.position,
                        &p.mass,
                        self.scene.length,
                        &mut p.smoothing_length,
                        &mut p.density,
                        &mut ws.omega,
                    )
                });
                debug_assert!(solved.is_ok(), "the kept state solved before: {solved:?}");
            }
        }
        self.prepare_output();
    }

    /// Advances by one kick-drift-kick step of length `dt`. On an error `particles`
    /// holds a partly computed state (fields the step had not yet written hold stale
    /// numbers), and the state at the start of the step can be put back with
    /// [`Simulation::restore_last_good`]. The pool's other workers spin through the step ([`spin::with_workers_spinning`]).
    pub fn step(&mut self, dt: f64) -> Result<(), Instability> {
        spin::with_workers_spinning(|| self.advance(dt))
    }

    /// [`Simulation::step`] itself.
    fn advance(&mut self, dt: f64) -> Result<(), Instability> {
        let start = Instant::now();
        self.courant = None;
        if self.scene.sph.smoothing == SmoothingKind::Density {
            self.workspace
                .last_good_smoothing_length
                .clone_from(&self.particles.smoothing_length);
        }
        self.last_good
            .take(&mut self.particles, self.time, self.step);
        let length = self.scene.length;
        let half = 0.5 * dt;
        let p = &mut self.particles;
        let ws = &mut self.workspace;
        let previous = self.last_good.previous();
        let id = &p.id;
        // The opening kick and the drift, from the kept state into the particles,
        // counting where the cyclic order of (x, id) descends.
        let descents: usize = p
            .position
            .par_chunks_mut(LANES)
            .zip(p.velocity.par_chunks_mut(LANES))
            .zip(p.specific_energy.par_chunks_mut(LANES))
            .zip(ws.velocity_half.par_chunks_mut(LANES))
            .zip(ws.energy_half.par_chunks_mut(LANES))
            .enumerate()
            .with_min_len(crate::PAR_MIN_LEN / LANES)
            .map(|(chunk, ((((x, v), u), v_half), u_half))| {
                let out = [x, v, u, v_half, u_half];
                kick_and_drift_chunk(&previous, id, (half, dt, length), chunk * LANES, out)
            })
            .sum();
        self.time += dt;
        self.step += 1;
        // The force pass may reorder slots: carry the half-step values along.
        if descents > 1 {
            self.last_good.keep_order(p);
            let order = self.grid.position_order(&p.position, &p.id, length);
            p.permute(order, &mut ws.scratch, &mut ws.scratch_u32);
            for field in [&mut ws.velocity_half, &mut ws.energy_half] {
                ws.scratch
                    .par_iter_mut()
                    .zip(order.par_iter())
                    .with_min_len(crate::PAR_MIN_LEN)
                    .for_each(|(o, &from)| *o = field[from as usize]);
                std::mem::swap(field, &mut ws.scratch);
            }
            self.reorders += 1;
        }
        let drifted = Instant::now();
        let kicked = self.force_pass(dt, Some(half))?;
        let forced = Instant::now();
        // The closing kick, the checks and the next Courant step in one pass, unless the
        // force tiles ran it: then its v and u are swapped in.
        let p = &mut self.particles;
        let ws = &mut self.workspace;
        let (bad, courant) = match kicked {
            Some(outcome) => {
                std::mem::swap(&mut p.velocity, &mut ws.velocity_next);
                std::mem::swap(&mut p.specific_energy, &mut ws.energy_next);
                outcome
            }
            None => {
                let kick = Kick {
                    half,
                    velocity_half: &ws.velocity_half,
                    energy_half: &ws.energy_half,
                    acceleration: &p.acceleration,
                    energy_rate: &p.energy_rate,
                    position: &p.position,
                    density: &p.density,
                    pressure: &p.pressure,
                    smoothing_length: &p.smoothing_length,
                    signal_velocity: &p.signal_velocity,
                };
                let sph = &self.scene.sph;
                p.velocity
                    .par_chunks_mut(LANES)
                    .zip(p.specific_energy.par_chunks_mut(LANES))
                    .enumerate()
                    .with_min_len(crate::PAR_MIN_LEN / LANES)
                    .map(|(chunk, (v, u))| kick.chunk(sph, chunk * LANES, v, u))
                    .reduce(|| (None, f64::INFINITY), combine_outcomes)
            }
        };
        let pass = self.pass_times;
        let times = &mut self.step_times;
        times.drift += (drifted - start).as_secs_f64();
        times.smoothing += pass.smoothing;
        times.density += pass.density;
        times.forces += (forced - drifted).as_secs_f64() - pass.smoothing - pass.density;
        times.kick += forced.elapsed().as_secs_f64();
        match bad {
            None => {
                self.courant = Some(courant);
                Ok(())
            }
            Some((i, reason)) => Err(self.instability(i, reason)),
        }
    }
}
