//! The time step: the kick-drift-kick integrator that drives a force pass of
//! [`crate::sph`] ([`integrate`]), and the checks that stop a run leaving the physical
//! regime, with the per-particle time-step limits and the last good state kept for
//! output ([`stability`]); [`spin`] keeps the pool's workers awake through a step.

pub mod integrate;
pub mod spin;
pub mod stability;
