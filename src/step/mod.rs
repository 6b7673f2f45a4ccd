//! The time step: kick-drift-kick leapfrog with a signal-velocity time step.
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
//! that took $u < 0$ within 10 to 30 Courant steps (docs/limits.md).
//! With $h$ set by a neighbour count, $h_i \approx (k/4)\,\Delta x_i$ (16 spacings at
//! $k = 64$). Particles do overtake each other at the contact at $k = 64$, but a step
//! limited by the spacing $m_i/\rho_i$ instead (16 times smaller) gives the same
//! crossings and the same profile (docs/time-step.md): the crossing comes from the
//! contact's pressure blip, not from the integration. The finder and the force loop stay
//! exact through it, since the slots are re-sorted whenever the order changes.
//!
//! A step is one partitioned pass (`partition`, `pass`): every thread of the rayon pool
//! runs the phases of the step back to back, each on the chunks of slots it claims from
//! a shared counter, with a barrier between phases where a phase reads what the one
//! before wrote for other slots.
//!
//! The parts, by role: [`Simulation`] holds the state and takes a step
//! (`simulation`); `setup` turns the scene's settings into the engine's types;
//! `partition` hands the threads chunks of slots and shares the columns between
//! them; `pass` is what a thread runs on its chunks, phase after phase, with the one
//! dispatch from the settings to the loops of [`crate::sph`] (each compiled for one
//! kernel, pressure form and viscosity scale), and `force_pass` runs a pass over the
//! simulation's state; `kick` holds the kicks and the drift; `eos` the density and
//! equation of state with their state checks; [`StepTimes`] where a step's time goes.
//! [`stability`] holds the checks that stop a run leaving the physical regime, the
//! per-particle time-step limits and the last good state kept for output.

mod eos;
mod force_pass;
mod kick;
mod partition;
mod pass;
mod setup;
mod simulation;
pub mod stability;
mod timing;

#[cfg(test)]
mod tests;

pub use simulation::Simulation;
pub use timing::StepTimes;
