//! Instability checks and the last good state.
//!
//! After every equation-of-state pass and after every closing kick the integrator checks
//! each particle ([`check_state_of`], fused into those passes; [`check_particle`] for one
//! slot of a [`Particles`]): position $x$, velocity $v$, density $\rho$, pressure $P$
//! and specific energy $u$ finite, $\rho > 0$, $P > 0$ and $u \ge 0$ (a negative $u$ is
//! reported, never clamped); and that the largest kernel support stays inside half the
//! domain, $2h_{\max} < L/2$, so that no particle sees its own periodic image. Before
//! every step it checks the Courant step against the floor,
//! $$\Delta t \ge f_{\rm floor}\, t_{\rm end},$$
//! and the step count against `max_steps` ([`time_step_problem`]); both cost O(1) on
//! top of the reduction that computes $\Delta t$ ([`time_step_of`] per particle, fused
//! into the closing kick).
//!
//! [`LastGood`] keeps the state at the start of the step being taken, in buffers sized
//! once and swapped with the particles' each step (the step reads its starting state
//! from them and writes the new one into the particles), so that when a step fails the
//! state before it can be written out exactly as the run had it: the columns a step
//! cannot recompute (64 bytes per particle, [`crate::run::memory`]); $h$, $\rho$, $P$ and
//! $c$ are recomputed from them on restore.

use crate::lanes::Real;
use crate::particles::Particles;
use crate::scene::{Scene, SphSettings};
use crate::sph::smoothing::SmoothingError;

/// A run that left the physical regime, found by the checks after every force pass or
/// before a step: where and when, and the typed [`InstabilityReason`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "unstable at step {step}, t = {time:.6e}: particle id {id} at x = {position:.6e}: {reason}"
)]
pub struct Instability {
    /// Step number at which the check failed.
    pub step: u64,
    /// Simulation time.
    pub time: f64,
    /// Id of the first offending particle (by slot).
    pub id: u32,
    /// Its position.
    pub position: f64,
    /// The quantity that failed, with its value and the limit it broke.
    pub reason: InstabilityReason,
}

/// Why a state or a step is refused: the quantity, its value and the limit. The
/// per-particle variants come from [`check_particle`], the support from the neighbour
/// smoothing lengths, the step ones from [`time_step_problem`].
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum InstabilityReason {
    /// The position is NaN or infinite.
    #[error("position x = {x}")]
    Position {
        /// $x_i$.
        x: f64,
    },
    /// The velocity is NaN or infinite.
    #[error("velocity v = {v}")]
    Velocity {
        /// $v_i$.
        v: f64,
    },
    /// The density is not finite and $> 0$.
    #[error("density rho = {rho}")]
    Density {
        /// $\rho_i$.
        rho: f64,
    },
    /// The specific internal energy is not finite and $\ge 0$ (never clamped).
    #[error("specific internal energy u = {u}")]
    Energy {
        /// $u_i$.
        u: f64,
    },
    /// The pressure is not finite and $> 0$.
    #[error("pressure P = {pressure} (u = {u}, rho = {rho})")]
    Pressure {
        /// $P_i$.
        pressure: f64,
        /// $u_i$ it came from.
        u: f64,
        /// $\rho_i$ it came from.
        rho: f64,
    },
    /// The largest kernel support $2h$ reaches half the domain, so a particle would see
    /// its own periodic image.
    #[error(
        "smoothing length h = {smoothing_length:.6e}: the kernel support 2h reaches half the \
         domain (L/2 = {half_length:.6e}); use fewer neighbours or more particles"
    )]
    SupportTooWide {
        /// The largest $h_i$.
        smoothing_length: f64,
        /// $L/2$.
        half_length: f64,
    },
    /// A neighbour-count smoothing length is NaN or infinite (a position was not finite).
    #[error("smoothing length h = {smoothing_length}: a position is not finite")]
    SmoothingLengthNotFinite {
        /// The offending $h_i$.
        smoothing_length: f64,
    },
    /// $h = \eta m/\rho$ could not be solved for the particle.
    #[error(transparent)]
    Smoothing(#[from] SmoothingError),
    /// The Courant step is below the floor, or not a positive finite number.
    #[error(
        "time step dt = {dt:.6e} (the limit of this particle) is below the floor \
         time_step_floor * t_end = {time_step_floor:e} * {t_end:e} = {floor:.6e}"
    )]
    TimeStepBelowFloor {
        /// The Courant step $\Delta t$.
        dt: f64,
        /// The scene's `time_step_floor` $f_{\rm floor}$.
        time_step_floor: f64,
        /// The scene's `t_end`.
        t_end: f64,
        /// $f_{\rm floor}\, t_{\rm end}$.
        floor: f64,
    },
    /// `max_steps` steps were taken before the end time.
    #[error(
        "step count: {steps} steps taken before t_end = {t_end:e}, the limit max_steps = \
         {max_steps} (this particle sets the time step, dt = {dt:.6e})"
    )]
    StepLimit {
        /// Steps taken.
        steps: u64,
        /// The scene's `max_steps`.
        max_steps: u64,
        /// The scene's `t_end`.
        t_end: f64,
        /// The Courant step the next step would take.
        dt: f64,
    },
}

/// The time step particle `i` allows: $C h_i / v^{\rm sig}_i$, and, when they are on,
/// $C_u u_i / |\dot u_i|$ and $C_a \sqrt{h_i / |a_i|}$ (module docs).
#[inline]
pub fn particle_time_step(sph: &SphSettings, p: &Particles, i: usize) -> f64 {
    time_step_of(
        sph,
        p.smoothing_length[i],
        p.signal_velocity[i],
        p.specific_energy[i],
        p.energy_rate[i],
        p.acceleration[i],
    )
}

/// [`particle_time_step`] of a particle with smoothing length `h`, signal velocity
/// `signal_velocity`, specific energy `u` and its rate `energy_rate`, and acceleration
/// `acceleration`.
#[inline(always)]
pub fn time_step_of<R: Real>(
    sph: &SphSettings,
    h: R,
    signal_velocity: R,
    u: R,
    energy_rate: R,
    acceleration: R,
) -> R {
    let mut dt = R::splat(sph.cfl) * h / signal_velocity;
    if sph.energy_cfl > 0.0 {
        dt = dt.min(R::splat(sph.energy_cfl) * u / energy_rate.abs());
    }
    if sph.force_cfl > 0.0 {
        dt = dt.min(R::splat(sph.force_cfl) * (h / acceleration.abs()).sqrt());
    }
    dt
}

/// Particle `i`'s state after a force pass: `Ok` if $x$, $v$ are finite, $\rho > 0$,
/// $u \ge 0$ and $P > 0$ (all finite), otherwise the first failing quantity in that order.
/// Plain comparisons and an enum returned by value, no allocation: it runs for every
/// particle after every force pass.
#[inline]
pub fn check_particle(p: &Particles, i: usize) -> Result<(), InstabilityReason> {
    check_state_of(
        p.position[i],
        p.velocity[i],
        p.density[i],
        p.pressure[i],
        p.specific_energy[i],
    )
}

/// [`check_particle`] of a particle at `x` with velocity `v`, density `rho`, `pressure`
/// and specific energy `u`.
#[inline]
pub fn check_state_of(
    x: f64,
    v: f64,
    rho: f64,
    pressure: f64,
    u: f64,
) -> Result<(), InstabilityReason> {
    if !x.is_finite() {
        Err(InstabilityReason::Position { x })
    } else if !v.is_finite() {
        Err(InstabilityReason::Velocity { v })
    } else if !(rho > 0.0 && rho.is_finite()) {
        Err(InstabilityReason::Density { rho })
    } else if !(u >= 0.0 && u.is_finite()) {
        Err(InstabilityReason::Energy { u })
    } else if !(pressure > 0.0 && pressure.is_finite()) {
        Err(InstabilityReason::Pressure { pressure, u, rho })
    } else {
        Ok(())
    }
}

/// Whether [`check_state_of`] passes, lane by lane: the same comparisons, without the
/// reason (which [`check_state_of`] gives for a lane that fails).
#[inline(always)]
pub fn state_is_good<R: Real>(x: R, v: R, rho: R, pressure: R, u: R) -> R::Mask {
    let zero = R::splat(0.0);
    let infinity = R::splat(f64::INFINITY);
    // |q| < inf: finite, and false for NaN.
    let finite = |q: R| q.abs().lt(infinity);
    finite(x)
        & finite(v)
        & rho.gt(zero)
        & finite(rho)
        & u.ge(zero)
        & finite(u)
        & pressure.gt(zero)
        & finite(pressure)
}

/// What is wrong with taking a step of Courant length `dt` after `step` steps: the step
/// limit, then the floor (which also refuses a NaN or infinite `dt`).
pub fn time_step_problem(scene: &Scene, step: u64, dt: f64) -> Option<InstabilityReason> {
    if step >= scene.max_steps {
        return Some(InstabilityReason::StepLimit {
            steps: step,
            max_steps: scene.max_steps,
            t_end: scene.t_end,
            dt,
        });
    }
    let floor = scene.time_step_floor * scene.t_end;
    if !(dt > 0.0 && dt.is_finite() && dt >= floor) {
        return Some(InstabilityReason::TimeStepBelowFloor {
            dt,
            time_step_floor: scene.time_step_floor,
            t_end: scene.t_end,
            floor,
        });
    }
    None
}

/// The slot with the smallest [`particle_time_step`] (or the first NaN): the particle
/// that sets the time step. Serial; used only to report a failure.
pub fn time_step_slot(sph: &SphSettings, p: &Particles) -> usize {
    let mut best = (0, f64::INFINITY);
    for i in 0..p.len() {
        let dt = particle_time_step(sph, p, i);
        if dt.is_nan() {
            return i;
        }
        if dt < best.1 {
            best = (i, dt);
        }
    }
    best.0
}

/// The state at the start of the current step, with its time and step count: the fields
/// the step cannot recompute (positions, velocities, energies, masses, ids, the forces and
/// signal velocities of the pass that ended the previous step, the pair counts and the
/// switch's $\alpha_i$). Smoothing lengths, densities, pressures and sound speeds follow
/// from those and are recomputed on restore
/// ([`crate::step::Simulation::restore_last_good`]), which keeps the copy at 64 of
/// the state's 96 bytes per particle.
///
/// Nothing is copied for the fields a step writes anew: [`LastGood::take`] swaps them out
/// of the particles, and the step reads the state it starts from here
/// ([`LastGood::previous`]) while it writes the new one into the particles. Ids and
/// masses change only when the slots are reordered, and are copied then
/// ([`LastGood::keep_order`]); the switch's $\alpha_i$, advanced in place, are copied.
#[derive(Clone, Debug, Default)]
pub struct LastGood {
    position: Vec<f64>,
    velocity: Vec<f64>,
    specific_energy: Vec<f64>,
    acceleration: Vec<f64>,
    energy_rate: Vec<f64>,
    signal_velocity: Vec<f64>,
    viscosity_alpha: Vec<f64>,
    /// Ids and masses, copied when the step reorders the slots (`order_kept`).
    id: Vec<u32>,
    mass: Vec<f64>,
    order_kept: bool,
    /// Whether a state was taken.
    taken: bool,
    /// Simulation time of the copy.
    pub time: f64,
    /// Steps taken when the copy was made.
    pub step: u64,
}

/// The state a step starts from, as [`LastGood::take`] moved it out of the particles.
#[derive(Clone, Copy, Debug)]
pub struct Previous<'a> {
    /// $x^n$.
    pub position: &'a [f64],
    /// $v^n$.
    pub velocity: &'a [f64],
    /// $u^n$.
    pub specific_energy: &'a [f64],
    /// $(dv/dt)^n$.
    pub acceleration: &'a [f64],
    /// $(du/dt)^n$.
    pub energy_rate: &'a [f64],
}

impl LastGood {
    /// Keeps the state of `particles` at the start of a step: their positions,
    /// velocities, energies, accelerations, energy rates and signal velocities move here
    /// (in O(1), no allocation once the fields have their size), and the particles'
    /// fields of those names are left holding stale numbers, which the step must
    /// overwrite: the kick and drift write $x$, $v$, $u$ from [`LastGood::previous`], the
    /// force pass the rest. (The pair counts are counted afresh for each snapshot,
    /// [`crate::step::Simulation::prepare_output`].)
    pub fn take(&mut self, particles: &mut Particles, time: f64, step: u64) {
        let p = particles;
        let n = p.len();
        for (kept, field) in [
            (&mut self.position, &mut p.position),
            (&mut self.velocity, &mut p.velocity),
            (&mut self.specific_energy, &mut p.specific_energy),
            (&mut self.acceleration, &mut p.acceleration),
            (&mut self.energy_rate, &mut p.energy_rate),
            (&mut self.signal_velocity, &mut p.signal_velocity),
        ] {
            kept.resize(n, 0.0);
            std::mem::swap(kept, field);
        }
        self.viscosity_alpha.clone_from(&p.viscosity_alpha);
        self.order_kept = false;
        self.taken = true;
        self.time = time;
        self.step = step;
    }

    /// Copies the ids and masses of `particles` before the step reorders them (once a
    /// step).
    pub fn keep_order(&mut self, particles: &Particles) {
        if !self.order_kept {
            self.id.clone_from(&particles.id);
            self.mass.clone_from(&particles.mass);
            self.order_kept = true;
        }
    }

    /// The state the current step starts from.
    pub fn previous(&self) -> Previous<'_> {
        Previous {
            position: &self.position,
            velocity: &self.velocity,
            specific_energy: &self.specific_energy,
            acceleration: &self.acceleration,
            energy_rate: &self.energy_rate,
        }
    }

    /// Puts the kept fields back into `particles` (a copy: the kept state stays); false
    /// (and nothing changed) if nothing was taken yet. The caller recomputes $h$,
    /// $\rho$, $P$ and $c$.
    pub fn restore_into(&self, particles: &mut Particles) -> bool {
        if !self.taken {
            return false;
        }
        let p = particles;
        if self.order_kept {
            p.id.clone_from(&self.id);
            p.mass.clone_from(&self.mass);
        }
        for (to, from) in [
            (&mut p.position, &self.position),
            (&mut p.velocity, &self.velocity),
            (&mut p.specific_energy, &self.specific_energy),
            (&mut p.acceleration, &self.acceleration),
            (&mut p.energy_rate, &self.energy_rate),
            (&mut p.signal_velocity, &self.signal_velocity),
            (&mut p.viscosity_alpha, &self.viscosity_alpha),
        ] {
            to.clone_from(from);
        }
        true
    }
}

#[cfg(test)]
mod tests;
