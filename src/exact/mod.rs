//! The exact solution and the error norms against it: the ideal-gas Riemann solver and
//! its periodic two-problem superposition ([`riemann`]), the smooth sound wave
//! ([`wave`]), and the L1 norms of a particle state against the scene's solution over a
//! window of the tube ([`diagnostics`]).

pub mod diagnostics;
pub mod reference;
pub mod riemann;
pub mod wave;
