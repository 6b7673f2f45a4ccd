//! The physics engine: everything a force pass computes from the particle state.
//!
//! In the order a pass runs: [`neighbors`] puts the slots in position order and sets
//! $h_i$ from a neighbour count $k$ (or [`smoothing`] solves $h_i = \eta m_i/\rho_i$
//! together with the density), [`hydro`] sums the density with a [`kernel`], the ideal gas
//! ([`crate::gas`]) gives pressure and sound speed, and [`hydro`] sums the pressure forces and the
//! artificial viscosity, optionally scaled per particle and joined by conductivity
//! ([`dissipation`]). None of these modules knows about time stepping or output.

pub mod dissipation;
pub mod hydro;
pub mod kernel;
pub mod neighbors;
pub mod smoothing;
