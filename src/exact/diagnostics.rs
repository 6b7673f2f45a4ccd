//! Error norms of a particle state against the exact solution of its scene.
//!
//! For a quantity $q \in \{\rho, v, P, u\}$ the L1 norm is the mean over the particles
//! in a window $W = \{i : A < x_i < B\}$ (all particles when no window is given)
//! $$L_1(q) = \frac{1}{|W|} \sum_{i \in W} \big|q_i - q_{\rm exact}(x_i, t)\big|,$$
//! where $q_{\rm exact}$ is the scene's exact solution ([`ExactSolution`]): the
//! superposed solution of the periodic tube's two Riemann problems
//! ([`crate::exact::riemann::PeriodicTube`]) for two states (or two regions), the
//! uniform state for one region, the simple wave of [`crate::exact::wave`] for a sound
//! wave; three regions or more, or particles from a file, have none
//! ([`DiagnosticsError::NoExact`]); and
//! $u_{\rm exact} = P_{\rm exact}/((\gamma - 1)\rho_{\rm exact})$. The sums run in
//! storage order, so the norms are the same on any number of threads. An empty window
//! is an error, as is a time past the exact solution's validity.
//!
//! [`exact_profile`] samples the same exact solution on the uniform grid
//! $x_j = (j + \tfrac12) L / M$, $j = 0, \dots, M - 1$, as particle columns.

use serde::{Deserialize, Serialize};

use crate::exact::riemann::{PeriodicTube, RiemannError};
use crate::exact::wave::{SimpleWave, WaveBreaks};
use crate::gas::{FluidState, IdealGas};
use crate::particles::Particles;
use crate::scene::{Profile, Scene};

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

/// The exact solution of a scene.
#[derive(Clone, Debug, PartialEq)]
pub enum ExactSolution {
    /// Two states: the periodic tube's two Riemann problems.
    Tube(Box<PeriodicTube>),
    /// One region: the state stays.
    Uniform(FluidState),
    /// A sound wave.
    Wave(SimpleWave),
}

impl ExactSolution {
    /// The exact state at `x` (any real, wrapped periodically) and time `t` ≥ 0.
    pub fn sample(&self, x: f64, t: f64) -> Result<FluidState, DiagnosticsError> {
        Ok(match self {
            ExactSolution::Tube(tube) => tube.sample(x, t)?,
            ExactSolution::Uniform(state) => *state,
            ExactSolution::Wave(wave) => wave.sample(x, t)?,
        })
    }

    /// The last time the solution holds (infinite if it always does).
    pub fn validity_time(&self) -> f64 {
        match self {
            ExactSolution::Tube(tube) => tube.validity_time(),
            ExactSolution::Uniform(_) => f64::INFINITY,
            ExactSolution::Wave(wave) => wave.break_time,
        }
    }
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

/// The exact solution of `scene` ([`ExactSolution`]), or why it has none.
pub fn exact_solution(scene: &Scene) -> Result<ExactSolution, DiagnosticsError> {
    let none = |reason: String| DiagnosticsError::NoExact {
        scene: scene.name.clone(),
        reason,
    };
    let tube = |interface, left, right| {
        PeriodicTube::new(scene.length, interface, left, right, scene.gamma)
            .map(|tube| ExactSolution::Tube(Box::new(tube)))
            .map_err(DiagnosticsError::from)
    };
    match scene.profile() {
        Profile::TwoStates {
            interface,
            left,
            right,
        } => tube(interface, left, right),
        Profile::Regions([only]) => Ok(ExactSolution::Uniform(only.state())),
        Profile::Regions([left, right]) => tube(right.from, left.state(), right.state()),
        Profile::Regions(regions) => Err(none(format!("{} regions", regions.len()))),
        Profile::Wave(wave) => Ok(ExactSolution::Wave(SimpleWave::new(
            wave.background(),
            wave.amplitude,
            wave.wavelengths,
            scene.length,
            scene.gamma,
        ))),
        Profile::File(path) => Err(none(format!("particles from {}", path.display()))),
    }
}

/// L1 norms of `particles` at `time` against the exact solution of `scene`, over the
/// particles inside `window` (all of them if `None`).
pub fn compare(
    scene: &Scene,
    particles: &Particles,
    time: f64,
    window: Option<Window>,
) -> Result<Comparison, DiagnosticsError> {
    if particles.is_empty() {
        return Err(DiagnosticsError::NoParticles);
    }
    let exact = exact_solution(scene)?;
    let eos = IdealGas { gamma: scene.gamma };
    l1_against(particles, time, window, |x| {
        let state = exact.sample(x, time)?;
        let energy = eos.specific_energy(state.density, state.pressure);
        Ok([state.density, state.velocity, state.pressure, energy])
    })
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

/// The exact solution of `scene` at `time` on `points` uniform grid points, as particle
/// columns: `position`, `density`, `velocity`, `pressure`, `specific_energy` and
/// `sound_speed` hold the exact values and `id` the grid index $j$; `mass`,
/// `smoothing_length`, `acceleration`, `energy_rate` and `signal_velocity` have no
/// meaning for an exact profile and are NaN; `interacting_pairs` is 0.
pub fn exact_profile(
    scene: &Scene,
    time: f64,
    points: usize,
) -> Result<Particles, DiagnosticsError> {
    if points == 0 {
        return Err(DiagnosticsError::NoPoints(points));
    }
    let exact = exact_solution(scene)?;
    let eos = IdealGas { gamma: scene.gamma };
    let mut profile = Particles::default();
    profile.resize(points);
    for field in [
        &mut profile.mass,
        &mut profile.smoothing_length,
        &mut profile.acceleration,
        &mut profile.energy_rate,
        &mut profile.signal_velocity,
    ] {
        field.fill(f64::NAN);
    }
    let spacing = scene.length / points as f64;
    for j in 0..points {
        let x = (j as f64 + 0.5) * spacing;
        let state = exact.sample(x, time)?;
        profile.id[j] = j as u32;
        profile.position[j] = x;
        profile.density[j] = state.density;
        profile.velocity[j] = state.velocity;
        profile.pressure[j] = state.pressure;
        profile.specific_energy[j] = eos.specific_energy(state.density, state.pressure);
        profile.sound_speed[j] = eos.sound_speed(state.density, state.pressure);
    }
    Ok(profile)
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: f64 = 0.1;

    #[test]
    fn exact_solution_against_itself_is_zero() {
        let scene = Scene::seed();
        let exact = exact_profile(&scene, T, 2000).unwrap();
        let all = compare(&scene, &exact, T, None).unwrap();
        assert_eq!(all.particles, 2000);
        assert_eq!(
            all.l1,
            L1Norms {
                rho: 0.0,
                v: 0.0,
                p: 0.0,
                u: 0.0
            }
        );
        // The profile is the exact solution, not a constant: the fans are in it.
        let rho = &exact.density;
        assert!(rho.iter().any(|&r| (r - 0.42632).abs() < 1e-4), "rho*L");
        assert!(rho.iter().any(|&r| (r - 0.26557).abs() < 1e-4), "rho*R");
    }

    #[test]
    fn known_perturbation_gives_its_l1() {
        let scene = Scene::seed();
        let n = 1000;
        let mut state = exact_profile(&scene, T, n).unwrap();
        let exact = state.clone();
        // Density up by 0.01 inside 0.6 < x < 0.7 (100 grid points), velocity ±0.02
        // everywhere, pressure down by 3 % everywhere, energy untouched.
        for i in 0..n {
            if (0.6..0.7).contains(&state.position[i]) {
                state.density[i] += 0.01;
            }
            state.velocity[i] += if i % 2 == 0 { 0.02 } else { -0.02 };
            state.pressure[i] *= 0.97;
        }
        let mean_pressure = exact.pressure.iter().sum::<f64>() / n as f64;
        let all = compare(&scene, &state, T, None).unwrap();
        assert!(
            (all.l1.rho - 0.01 * 100.0 / n as f64).abs() < 1e-12,
            "{all:?}"
        );
        assert!((all.l1.v - 0.02).abs() < 1e-12, "{all:?}");
        assert!((all.l1.p - 0.03 * mean_pressure).abs() < 1e-12, "{all:?}");
        assert_eq!(all.l1.u, 0.0);

        let inside = compare(&scene, &state, T, Some(Window::new(0.6, 0.7).unwrap())).unwrap();
        assert_eq!(inside.particles, 100);
        assert!((inside.l1.rho - 0.01).abs() < 1e-12, "{inside:?}");
        let outside = compare(&scene, &state, T, Some(Window::new(0.2, 0.3).unwrap())).unwrap();
        assert_eq!(outside.particles, 100);
        assert_eq!(outside.l1.rho, 0.0);
        // Between the rarefaction heads (c_L t = 0.1183 < x < 0.5 - c_L t) P = 1 exactly.
        assert!((outside.l1.p - 0.03).abs() < 1e-12, "{outside:?}");
    }

    #[test]
    fn bad_windows_and_times_are_errors() {
        let scene = Scene::seed();
        let state = exact_profile(&scene, T, 100).unwrap();
        let err = Window::new(0.5, 0.5).unwrap_err();
        assert!(err.to_string().contains("0.5 < x < 0.5"), "{err}");
        assert!(Window::new(f64::NAN, 1.0).is_err());
        let empty = Window::new(0.3001, 0.3049).unwrap();
        let err = compare(&scene, &state, T, Some(empty)).unwrap_err();
        assert!(
            matches!(err, DiagnosticsError::EmptyWindow { particles: 100, .. }),
            "{err}"
        );
        let err = compare(&scene, &state, 0.2, None).unwrap_err();
        assert!(matches!(
            err,
            DiagnosticsError::Exact(RiemannError::BeyondValidity { .. })
        ));
        assert!(exact_profile(&scene, 0.2, 100).is_err());
        assert!(exact_profile(&scene, T, 0).is_err());
        assert!(compare(&scene, &Particles::default(), T, None).is_err());
    }
}
