//! The exact solution and the error norms against it: the ideal-gas Riemann solver and
//! its periodic two-problem superposition ([`riemann`]), the smooth sound wave
//! ([`wave`]), the exact solution of a scene ([`solution`]), and the L1 norms of a
//! particle state over a window of the tube ([`diagnostics`]) against it or against a
//! reference run ([`mod@reference`]).

pub mod diagnostics;
pub mod reference;
pub mod riemann;
pub mod solution;
pub mod wave;
