//! The exact solution of a scene, built by [`ExactSolution::of`] alone: the superposed
//! solution of the periodic tube's two Riemann problems
//! ([`crate::exact::riemann::PeriodicTube`]) for two states (or two regions), the
//! uniform state for one region, the simple wave of [`crate::exact::wave`] for a sound
//! wave; three regions or more, or particles from a file, have none
//! ([`DiagnosticsError::NoExact`]). Energies are
//! $u_{\rm exact} = P_{\rm exact}/((\gamma - 1)\rho_{\rm exact})$.
//!
//! [`ExactSolution::compare`] gives the L1 norms of a particle state against it
//! ([`crate::exact::diagnostics`]), and [`ExactSolution::profile`] samples it on the
//! uniform grid $x_j = (j + \tfrac12) L / M$, $j = 0, \dots, M - 1$, as particle
//! columns.

use crate::exact::diagnostics::{l1_against, Comparison, DiagnosticsError, Window};
use crate::exact::riemann::PeriodicTube;
use crate::exact::wave::SimpleWave;
use crate::gas::{FluidState, IdealGas};
use crate::particles::Particles;
use crate::scene::{Profile, Scene};

/// The exact solution of a scene: its form, and the tube and gas it lives in.
#[derive(Clone, Debug, PartialEq)]
pub struct ExactSolution {
    /// What the solution is.
    pub form: ExactForm,
    /// The tube's length $L$.
    pub length: f64,
    /// The gas's $\gamma$.
    pub gamma: f64,
}

/// The forms of exact solution.
#[derive(Clone, Debug, PartialEq)]
pub enum ExactForm {
    /// Two states: the periodic tube's two Riemann problems.
    Tube(Box<PeriodicTube>),
    /// One region: the state stays.
    Uniform(FluidState),
    /// A sound wave.
    Wave(SimpleWave),
}

impl ExactSolution {
    /// The exact solution of `scene`, or why it has none.
    pub fn of(scene: &Scene) -> Result<ExactSolution, DiagnosticsError> {
        let none = |reason: String| DiagnosticsError::NoExact {
            scene: scene.name.clone(),
            reason,
        };
        let tube = |interface, left, right| {
            PeriodicTube::new(scene.length, interface, left, right, scene.gamma)
                .map(|tube| ExactForm::Tube(Box::new(tube)))
                .map_err(DiagnosticsError::from)
        };
        let form = match scene.profile() {
            Profile::TwoStates {
                interface,
                left,
                right,
            } => tube(interface, left, right)?,
            Profile::Regions([only]) => ExactForm::Uniform(only.state()),
            Profile::Regions([left, right]) => tube(right.from, left.state(), right.state())?,
            Profile::Regions(regions) => return Err(none(format!("{} regions", regions.len()))),
            Profile::Wave(wave) => {
                ExactForm::Wave(SimpleWave::of_scene(&wave, scene.length, scene.gamma))
            }
            Profile::File(path) => return Err(none(format!("particles from {}", path.display()))),
        };
        Ok(ExactSolution {
            form,
            length: scene.length,
            gamma: scene.gamma,
        })
    }

    /// The exact state at `x` (any real, wrapped periodically) and time `t` ≥ 0.
    pub fn sample(&self, x: f64, t: f64) -> Result<FluidState, DiagnosticsError> {
        Ok(match &self.form {
            ExactForm::Tube(tube) => tube.sample(x, t)?,
            ExactForm::Uniform(state) => *state,
            ExactForm::Wave(wave) => wave.sample(x, t)?,
        })
    }

    /// The last time the solution holds (infinite if it always does).
    pub fn validity_time(&self) -> f64 {
        match &self.form {
            ExactForm::Tube(tube) => tube.validity_time(),
            ExactForm::Uniform(_) => f64::INFINITY,
            ExactForm::Wave(wave) => wave.break_time,
        }
    }

    /// L1 norms of `particles` at `time` against the solution, over the particles
    /// inside `window` (all of them if `None`).
    pub fn compare(
        &self,
        particles: &Particles,
        time: f64,
        window: Option<Window>,
    ) -> Result<Comparison, DiagnosticsError> {
        if particles.is_empty() {
            return Err(DiagnosticsError::NoParticles);
        }
        let eos = IdealGas { gamma: self.gamma };
        l1_against(particles, time, window, |x| {
            let state = self.sample(x, time)?;
            let energy = eos.specific_energy(state.density, state.pressure);
            Ok([state.density, state.velocity, state.pressure, energy])
        })
    }

    /// The solution at `time` on `points` uniform grid points, as particle columns:
    /// `position`, `density`, `velocity`, `pressure`, `specific_energy` and
    /// `sound_speed` hold the exact values and `id` the grid index $j$; `mass`,
    /// `smoothing_length`, `acceleration`, `energy_rate` and `signal_velocity` have no
    /// meaning for an exact profile and are NaN; `interacting_pairs` is 0.
    pub fn profile(&self, time: f64, points: usize) -> Result<Particles, DiagnosticsError> {
        // `is_profile` tells a profile by these NaN masses.
        if points == 0 {
            return Err(DiagnosticsError::NoPoints(points));
        }
        let eos = IdealGas { gamma: self.gamma };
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
        let spacing = self.length / points as f64;
        for j in 0..points {
            let x = (j as f64 + 0.5) * spacing;
            let state = self.sample(x, time)?;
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

    /// Whether `particles` are an exact profile ([`ExactSolution::profile`], as `sph1d
    /// exact` writes it) rather than a run's particles: every mass is NaN, where a run's
    /// are positive.
    pub fn is_profile(particles: &Particles) -> bool {
        !particles.is_empty() && particles.mass.iter().all(|m| m.is_nan())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exact::diagnostics::L1Norms;
    use crate::exact::riemann::RiemannError;

    const T: f64 = 0.1;

    fn seed() -> ExactSolution {
        ExactSolution::of(&Scene::seed()).unwrap()
    }

    #[test]
    fn exact_solution_against_itself_is_zero() {
        let exact = seed().profile(T, 2000).unwrap();
        let all = seed().compare(&exact, T, None).unwrap();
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
        let n = 1000;
        let mut state = seed().profile(T, n).unwrap();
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
        let all = seed().compare(&state, T, None).unwrap();
        assert!(
            (all.l1.rho - 0.01 * 100.0 / n as f64).abs() < 1e-12,
            "{all:?}"
        );
        assert!((all.l1.v - 0.02).abs() < 1e-12, "{all:?}");
        assert!((all.l1.p - 0.03 * mean_pressure).abs() < 1e-12, "{all:?}");
        assert_eq!(all.l1.u, 0.0);

        let inside = seed()
            .compare(&state, T, Some(Window::new(0.6, 0.7).unwrap()))
            .unwrap();
        assert_eq!(inside.particles, 100);
        assert!((inside.l1.rho - 0.01).abs() < 1e-12, "{inside:?}");
        let outside = seed()
            .compare(&state, T, Some(Window::new(0.2, 0.3).unwrap()))
            .unwrap();
        assert_eq!(outside.particles, 100);
        assert_eq!(outside.l1.rho, 0.0);
        // Between the rarefaction heads (c_L t = 0.1183 < x < 0.5 - c_L t) P = 1 exactly.
        assert!((outside.l1.p - 0.03).abs() < 1e-12, "{outside:?}");
    }

    #[test]
    fn bad_windows_and_times_are_errors() {
        let state = seed().profile(T, 100).unwrap();
        let err = Window::new(0.5, 0.5).unwrap_err();
        assert!(err.to_string().contains("0.5 < x < 0.5"), "{err}");
        assert!(Window::new(f64::NAN, 1.0).is_err());
        let empty = Window::new(0.3001, 0.3049).unwrap();
        let err = seed().compare(&state, T, Some(empty)).unwrap_err();
        assert!(
            matches!(err, DiagnosticsError::EmptyWindow { particles: 100, .. }),
            "{err}"
        );
        let err = seed().compare(&state, 0.2, None).unwrap_err();
        assert!(matches!(
            err,
            DiagnosticsError::Exact(RiemannError::BeyondValidity { .. })
        ));
        assert!(seed().profile(0.2, 100).is_err());
        assert!(seed().profile(T, 0).is_err());
        assert!(seed().compare(&Particles::default(), T, None).is_err());
        // The star state of the interface is Toro's.
        let ExactForm::Tube(tube) = seed().form else {
            panic!("the seed is a tube");
        };
        assert!((tube.interface().star_pressure() - 0.30313).abs() < 1e-5);
    }
}
