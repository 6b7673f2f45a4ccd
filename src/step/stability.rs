//! Instability checks and the last good state.
//!
//! After every force pass the integrator checks each particle (one fused parallel
//! pass, [`state_problem`]): position $x$, velocity $v$, density $\rho$, pressure $P$
//! and specific energy $u$ finite, $\rho > 0$, $P > 0$ and $u \ge 0$ (a negative $u$ is
//! reported, never clamped); and that the largest kernel support stays inside half the
//! domain, $2h_{\max} < L/2$, so that no particle sees its own periodic image. Before
//! every step it checks the Courant step against the floor,
//! $$\Delta t \ge f_{\rm floor}\, t_{\rm end},$$
//! and the step count against `max_steps` ([`time_step_problem`]); both cost O(1) on
//! top of the reduction that computes $\Delta t$.
//!
//! [`LastGood`] keeps a copy of the state at the start of the step being taken, in
//! buffers sized once and refilled by `memcpy` each step, so that when a step fails the
//! state before it can be written out exactly as the run had it: the columns a step
//! cannot recompute (64 bytes per particle, [`crate::run::memory`]); $h$, $\rho$, $P$ and
//! $c$ are recomputed from them on restore.

use crate::particles::Particles;
use crate::scene::{Scene, SphSettings};

/// A run that left the physical regime, found by the checks after every force pass.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("unstable at step {step}, t = {time:.6e}: particle id {id} at x = {position:.6e}: {what}")]
pub struct Instability {
    /// Step number at which the check failed.
    pub step: u64,
    /// Simulation time.
    pub time: f64,
    /// Id of the first offending particle (by slot).
    pub id: u32,
    /// Its position.
    pub position: f64,
    /// The quantity and its value.
    pub what: String,
}

/// The time step particle `i` allows: $C h_i / v^{\rm sig}_i$, and, when they are on,
/// $C_u u_i / |\dot u_i|$ and $C_a \sqrt{h_i / |a_i|}$ (module docs).
#[inline]
pub fn particle_time_step(sph: &SphSettings, p: &Particles, i: usize) -> f64 {
    let h = p.smoothing_length[i];
    let mut dt = sph.cfl * h / p.signal_velocity[i];
    if sph.energy_cfl > 0.0 {
        dt = dt.min(sph.energy_cfl * p.specific_energy[i] / p.energy_rate[i].abs());
    }
    if sph.force_cfl > 0.0 {
        dt = dt.min(sph.force_cfl * (h / p.acceleration[i].abs()).sqrt());
    }
    dt
}

/// What is wrong with particle `i`'s state after a force pass, if anything.
#[inline]
pub fn state_problem(p: &Particles, i: usize) -> Option<String> {
    let (x, v) = (p.position[i], p.velocity[i]);
    let (rho, pressure, u) = (p.density[i], p.pressure[i], p.specific_energy[i]);
    if !x.is_finite() {
        Some(format!("position x = {x}"))
    } else if !v.is_finite() {
        Some(format!("velocity v = {v}"))
    } else if !(rho > 0.0 && rho.is_finite()) {
        Some(format!("density rho = {rho}"))
    } else if !(u >= 0.0 && u.is_finite()) {
        Some(format!("specific internal energy u = {u}"))
    } else if !(pressure > 0.0 && pressure.is_finite()) {
        Some(format!("pressure P = {pressure} (u = {u}, rho = {rho})"))
    } else {
        None
    }
}

/// Whether particle `i`'s state passes every check of [`state_problem`]; the
/// allocation-free test used in the per-step pass.
#[inline]
pub fn state_is_physical(p: &Particles, i: usize) -> bool {
    let (rho, pressure, u) = (p.density[i], p.pressure[i], p.specific_energy[i]);
    p.position[i].is_finite()
        && p.velocity[i].is_finite()
        && rho > 0.0
        && rho.is_finite()
        && u >= 0.0
        && u.is_finite()
        && pressure > 0.0
        && pressure.is_finite()
}

/// What is wrong with taking a step of Courant length `dt` after `step` steps.
pub fn time_step_problem(scene: &Scene, step: u64, dt: f64) -> Option<String> {
    if step >= scene.max_steps {
        return Some(format!(
            "step count: {step} steps taken before t_end = {:e}, the limit max_steps = {} \
             (this particle sets the time step, dt = {dt:.6e})",
            scene.t_end, scene.max_steps
        ));
    }
    let floor = scene.time_step_floor * scene.t_end;
    if !(dt > 0.0 && dt.is_finite() && dt >= floor) {
        return Some(format!(
            "time step dt = {dt:.6e} (the limit of this particle) is below the floor \
             time_step_floor * t_end = {:e} * {:e} = {floor:.6e}",
            scene.time_step_floor, scene.t_end
        ));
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

/// A copy of the state at the start of the current step, with its time and step count:
/// the fields the step cannot recompute (positions, velocities, energies, masses, ids,
/// the forces and signal velocities of the pass that ended the previous step, the
/// pair counts and the switch's $\alpha_i$). Smoothing lengths, densities, pressures and
/// sound speeds follow from those and are recomputed on restore
/// ([`crate::step::integrate::Simulation::restore_last_good`]), which keeps the copy at 64 of
/// the state's 96 bytes per particle.
#[derive(Clone, Debug, Default)]
pub struct LastGood {
    id: Vec<u32>,
    position: Vec<f64>,
    velocity: Vec<f64>,
    specific_energy: Vec<f64>,
    mass: Vec<f64>,
    acceleration: Vec<f64>,
    energy_rate: Vec<f64>,
    signal_velocity: Vec<f64>,
    neighbors: Vec<u32>,
    viscosity_alpha: Vec<f64>,
    /// Simulation time of the copy.
    pub time: f64,
    /// Steps taken when the copy was made.
    pub step: u64,
}

impl LastGood {
    /// Copies the kept fields of `particles` (no allocation once they have reached
    /// their size).
    pub fn save(&mut self, particles: &Particles, time: f64, step: u64) {
        let p = particles;
        self.id.clone_from(&p.id);
        self.neighbors.clone_from(&p.neighbors);
        for (to, from) in self.float_fields_mut().into_iter().zip([
            &p.position,
            &p.velocity,
            &p.specific_energy,
            &p.mass,
            &p.acceleration,
            &p.energy_rate,
            &p.signal_velocity,
            &p.viscosity_alpha,
        ]) {
            to.clone_from(from);
        }
        self.time = time;
        self.step = step;
    }

    /// Puts the kept fields back into `particles`; false (and nothing changed) if
    /// nothing was saved yet. The caller recomputes $h$, $\rho$, $P$ and $c$.
    pub fn restore_into(&self, particles: &mut Particles) -> bool {
        if self.position.is_empty() {
            return false;
        }
        let p = particles;
        p.id.clone_from(&self.id);
        p.neighbors.clone_from(&self.neighbors);
        for (from, to) in self.float_fields().into_iter().zip([
            &mut p.position,
            &mut p.velocity,
            &mut p.specific_energy,
            &mut p.mass,
            &mut p.acceleration,
            &mut p.energy_rate,
            &mut p.signal_velocity,
            &mut p.viscosity_alpha,
        ]) {
            to.clone_from(from);
        }
        true
    }

    fn float_fields(&self) -> [&Vec<f64>; 8] {
        [
            &self.position,
            &self.velocity,
            &self.specific_energy,
            &self.mass,
            &self.acceleration,
            &self.energy_rate,
            &self.signal_velocity,
            &self.viscosity_alpha,
        ]
    }

    fn float_fields_mut(&mut self) -> [&mut Vec<f64>; 8] {
        [
            &mut self.position,
            &mut self.velocity,
            &mut self.specific_energy,
            &mut self.mass,
            &mut self.acceleration,
            &mut self.energy_rate,
            &mut self.signal_velocity,
            &mut self.viscosity_alpha,
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn state_checks_agree_and_name_the_quantity() {
        let scene = Scene::seed();
        let mut p = Particles::from_scene(&scene);
        p.density.fill(1.0);
        p.pressure.fill(1.0);
        assert!(state_is_physical(&p, 0) && state_problem(&p, 0).is_none());
        type Spoil = fn(&mut Particles);
        let cases: [(Spoil, &str); 6] = [
            (|p| p.position[0] = f64::NAN, "position"),
            (|p| p.velocity[0] = f64::INFINITY, "velocity"),
            (|p| p.density[0] = 0.0, "density"),
            (|p| p.specific_energy[0] = -1e-3, "specific internal energy"),
            (|p| p.pressure[0] = f64::NAN, "pressure"),
            (|p| p.pressure[0] = 0.0, "pressure"),
        ];
        for (spoil, name) in cases {
            let mut bad = p.clone();
            spoil(&mut bad);
            assert!(!state_is_physical(&bad, 0), "{name}");
            let what = state_problem(&bad, 0).unwrap();
            assert!(what.starts_with(name), "{what}");
        }
    }

    #[test]
    fn time_step_checks() {
        let mut scene = Scene::seed();
        assert!(time_step_problem(&scene, 0, 1e-4).is_none());
        let what = time_step_problem(&scene, 0, 1e-12).unwrap();
        assert!(
            what.contains("time_step_floor") && what.contains("1.000000e-10"),
            "{what}"
        );
        assert!(time_step_problem(&scene, 0, f64::NAN).is_some());
        scene.max_steps = 5;
        let what = time_step_problem(&scene, 5, 1e-4).unwrap();
        assert!(what.contains("max_steps = 5"), "{what}");
        assert!(time_step_problem(&scene, 4, 1e-4).is_none());
    }

    #[test]
    fn last_good_keeps_what_a_step_cannot_recompute() {
        let mut p = Particles::from_scene(&Scene::seed());
        p.acceleration.fill(2.0);
        p.neighbors.fill(5);
        p.viscosity_alpha = vec![0.3; p.len()];
        let mut kept = LastGood::default();
        let mut back = p.clone();
        assert!(!kept.restore_into(&mut back));
        kept.save(&p, 0.5, 7);
        let saved = p.clone();
        for field in p.float_fields_mut() {
            field.fill(-1.0);
        }
        p.id.fill(0);
        p.neighbors.fill(0);
        p.viscosity_alpha.fill(-1.0);
        assert!(kept.restore_into(&mut p));
        assert_eq!((kept.time, kept.step), (0.5, 7));
        for (name, (a, b)) in Particles::FLOAT_FIELD_NAMES
            .iter()
            .zip(p.float_fields().into_iter().zip(saved.float_fields()))
        {
            let recomputed = ["rho", "p", "c", "h"].contains(name);
            assert_eq!(a == b, !recomputed, "{name}");
        }
        assert_eq!((&p.id, &p.neighbors), (&saved.id, &saved.neighbors));
        assert_eq!(p.viscosity_alpha, saved.viscosity_alpha);
    }
}
