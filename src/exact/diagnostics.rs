//! Error norms of a particle state against the exact solution of its scene.
//!
//! For a quantity $q \in \{\rho, v, P, u\}$ the L1 norm is the mean over the particles
//! in a window $W = \{i : A < x_i < B\}$ (all particles when no window is given)
//! $$L_1(q) = \frac{1}{|W|} \sum_{i \in W} \big|q_i - q_{\rm exact}(x_i, t)\big|,$$
//! where $q_{\rm exact}$ is the scene's exact solution
//! ([`crate::exact::solution::ExactSolution::compare`]) or a reference run
//! ([`crate::exact::reference`]): [`l1_against`] is the one sum of both. The sums run
//! in storage order, so the norms are the same on any number of threads. An empty
//! window is an error, as is a time past the exact solution's validity.

use serde::{Deserialize, Serialize};

use crate::exact::riemann::RiemannError;
use crate::exact::wave::WaveBreaks;
use crate::particles::Particles;

/// Why error norms or an exact profile could not be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DiagnosticsError {
    /// The window bounds are not finite with lower < upper.
    #[error("window {lower} < x < {upper} is not an interval: need finite A < B")]
    InvalidWindow {
        /// Lower bound A.
        lower: f64,
        /// Upper bound B.
        upper: f64,
    },
    /// No particle lies inside the window.
    #[error("window {lower} < x < {upper} holds none of the {}", crate::counted(.particles, "particle"))]
    EmptyWindow {
        /// Lower bound A.
        lower: f64,
        /// Upper bound B.
        upper: f64,
        /// Particles in the state.
        particles: usize,
    },
    /// The state holds no particles.
    #[error("no particles to compare")]
    NoParticles,
    /// An exact profile was asked for on no points.
    #[error("an exact profile needs at least 1 point, got {0}")]
    NoPoints(usize),
    /// The exact solution does not exist (vacuum) or is not valid at this time.
    #[error(transparent)]
    Exact(#[from] RiemannError),
    /// The sound wave has broken into a shock by this time.
    #[error(transparent)]
    Wave(#[from] WaveBreaks),
    /// The scene's initial state has no exact solution here.
    #[error(
        "scene `{scene}` has no exact solution ({reason}): compare with a reference run, \
         `sph1d compare SNAPSHOT --reference REFERENCE.npy`"
    )]
    NoExact {
        /// The scene's name.
        scene: String,
        /// Why: its form of initial state.
        reason: String,
    },
}

/// L1 norms of density, velocity, pressure and specific internal energy.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct L1Norms {
    /// Density $\rho$.
    pub rho: f64,
    /// Velocity $v$.
    pub v: f64,
    /// Pressure $P$.
    pub p: f64,
    /// Specific internal energy $u$.
    pub u: f64,
}

/// The open interval $A < x < B$ that restricts a comparison.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Window {
    /// Lower bound A (excluded).
    pub lower: f64,
    /// Upper bound B (excluded).
    pub upper: f64,
}

impl Window {
    /// A window $A < x < B$; A and B must be finite with A < B.
    pub fn new(lower: f64, upper: f64) -> Result<Window, DiagnosticsError> {
        if lower.is_finite() && upper.is_finite() && lower < upper {
            Ok(Window { lower, upper })
        } else {
            Err(DiagnosticsError::InvalidWindow { lower, upper })
        }
    }

    /// True if `x` lies strictly inside.
    pub fn contains(&self, x: f64) -> bool {
        self.lower < x && x < self.upper
    }
}

/// The outcome of comparing a particle state with the exact solution.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// The time compared at.
    pub time: f64,
    /// Particles inside the window (all particles without one).
    pub particles: usize,
    /// The window, if any.
    pub window: Option<Window>,
    /// The norms.
    pub l1: L1Norms,
}

/// L1 norms of `particles` against `target(x)`, the $(\rho, v, P, u)$ a comparison
/// holds them to at position $x$, over the particles inside `window`: the one sum of
/// every comparison, in storage order, so the same on any number of threads.
pub fn l1_against<E: From<DiagnosticsError>>(
    particles: &Particles,
    time: f64,
    window: Option<Window>,
    mut target: impl FnMut(f64) -> Result<[f64; 4], E>,
) -> Result<Comparison, E> {
    let mut sums = [0.0; 4];
    let mut count = 0usize;
    for i in 0..particles.len() {
        let x = particles.position[i];
        if window.is_some_and(|w| !w.contains(x)) {
            continue;
        }
        let target = target(x)?;
        let state = [
            particles.density[i],
            particles.velocity[i],
            particles.pressure[i],
            particles.specific_energy[i],
        ];
        for q in 0..4 {
            sums[q] += (state[q] - target[q]).abs();
        }
        count += 1;
    }
    if count == 0 {
        return Err(match window {
            Some(w) => DiagnosticsError::EmptyWindow {
                lower: w.lower,
                upper: w.upper,
                particles: particles.len(),
            },
            None => DiagnosticsError::NoParticles,
        }
        .into());
    }
    let mean = |sum: f64| sum / count as f64;
    Ok(Comparison {
        time,
        particles: count,
        window,
        l1: L1Norms {
            rho: mean(sums[0]),
            v: mean(sums[1]),
            p: mean(sums[2]),
            u: mean(sums[3]),
        },
    })
}
