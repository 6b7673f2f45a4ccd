//! Particle state as a structure of arrays, and the initial conditions of a scene.
//!
//! Every field is a plain `Vec` of length $N$, indexed by storage slot. The integrator
//! keeps the slots in cyclic position order (see [`crate::sph::neighbors`]), so a particle's
//! neighbours are its slot neighbours; `id` is the particle's identity, fixed at start.
//!
//! Initial conditions: $N_L$ particles evenly spaced on $[0, x_0)$ at
//! $x = (i + \tfrac12)\,x_0/N_L$ and $N_R$ on $[x_0, L)$ at
//! $x = x_0 + (i + \tfrac12)(L - x_0)/N_R$, with the mass of their side
//! ([`Scene::particle_masses`]: one mass $m = (M_L + M_R)/N$ for equal-mass placement,
//! $\rho\,\Delta x$ per side for equal spacing) and $u = P / ((\gamma - 1)\rho)$ of
//! their side.

use rayon::prelude::*;

use crate::scene::Scene;

/// Particle state, structure of arrays.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Particles {
    /// Identity, fixed at creation (0 is the leftmost particle at $t = 0$).
    pub id: Vec<u32>,
    /// Position in $[0, L)$.
    pub position: Vec<f64>,
    /// Velocity.
    pub velocity: Vec<f64>,
    /// Specific internal energy $u$.
    pub specific_energy: Vec<f64>,
    /// Mass.
    pub mass: Vec<f64>,
    /// Density by summation.
    pub density: Vec<f64>,
    /// Pressure from the equation of state.
    pub pressure: Vec<f64>,
    /// Sound speed.
    pub sound_speed: Vec<f64>,
    /// Smoothing length $h$ (the kernel reaches $2h$).
    pub smoothing_length: Vec<f64>,
    /// Acceleration $dv/dt$.
    pub acceleration: Vec<f64>,
    /// Rate of change of specific internal energy $du/dt$.
    pub energy_rate: Vec<f64>,
    /// Largest signal velocity over this particle's pairs (sets the time step).
    pub signal_velocity: Vec<f64>,
    /// Number of other particles that interact with this one in the force loop (the
    /// snapshot column `neighbors`): counted for output only, by
    /// [`crate::step::Simulation::prepare_output`], and stale between outputs.
    pub interacting_pairs: Vec<u32>,
    /// Per-particle viscosity coefficient $\alpha_i$ of the viscosity switch
    /// ([`crate::sph::dissipation`]); empty when the scene does not use a switch. Snapshots
    /// store it as the optional `alpha` column, so a restart continues it.
    pub viscosity_alpha: Vec<f64>,
}

impl Particles {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Resizes every field to `n`, filling new slots with zeros.
    pub fn resize(&mut self, n: usize) {
        self.id.resize(n, 0);
        self.interacting_pairs.resize(n, 0);
        for field in self.float_fields_mut() {
            field.resize(n, 0.0);
        }
    }

    /// Removes every particle, keeping the allocations.
    pub fn clear(&mut self) {
        self.resize(0);
    }

    /// All `f64` fields, in the order of [`Particles::FLOAT_FIELD_NAMES`].
    pub fn float_fields(&self) -> [&Vec<f64>; 11] {
        [
            &self.position,
            &self.velocity,
            &self.specific_energy,
            &self.mass,
            &self.density,
            &self.pressure,
            &self.sound_speed,
            &self.smoothing_length,
            &self.acceleration,
            &self.energy_rate,
            &self.signal_velocity,
        ]
    }

    /// Short names of the `f64` fields, as in snapshots.
    pub const FLOAT_FIELD_NAMES: [&'static str; 11] = [
        "x", "v", "u", "m", "rho", "p", "c", "h", "a", "dudt", "vsig",
    ];

    /// All `f64` fields, mutable, in the order of [`Particles::FLOAT_FIELD_NAMES`].
    pub fn float_fields_mut(&mut self) -> [&mut Vec<f64>; 11] {
        [
            &mut self.position,
            &mut self.velocity,
            &mut self.specific_energy,
            &mut self.mass,
            &mut self.density,
            &mut self.pressure,
            &mut self.sound_speed,
            &mut self.smoothing_length,
            &mut self.acceleration,
            &mut self.energy_rate,
            &mut self.signal_velocity,
        ]
    }

    /// The initial conditions of `scene`: positions, velocities, masses and energies.
    /// Derived fields (density, pressure, h, forces) are zero until the first force pass.
    pub fn from_scene(scene: &Scene) -> Particles {
        let (n_left, _) = scene.part_counts();
        let (mass_left, mass_right) = scene.particle_masses();
        let (spacing_left, spacing_right) = scene.part_spacings();
        let mut particles = Particles::default();
        particles.resize(scene.particles);
        let energy_left = scene.left.specific_energy(scene.gamma);
        let energy_right = scene.right.specific_energy(scene.gamma);
        particles
            .position
            .par_iter_mut()
            .zip(particles.velocity.par_iter_mut())
            .zip(particles.specific_energy.par_iter_mut())
            .zip(particles.mass.par_iter_mut())
            .zip(particles.id.par_iter_mut())
            .enumerate()
            .with_min_len(crate::PAR_MIN_LEN)
            .for_each(|(i, ((((x, v), u), m), id))| {
                *id = i as u32;
                if i < n_left {
                    *m = mass_left;
                    *x = (i as f64 + 0.5) * spacing_left;
                    *v = scene.left.velocity;
                    *u = energy_left;
                } else {
                    *m = mass_right;
                    *x = scene.interface + ((i - n_left) as f64 + 0.5) * spacing_right;
                    *v = scene.right.velocity;
                    *u = energy_right;
                }
            });
        particles
    }

    /// Reorders every field so that slot `s` takes what was in slot `order[s]`,
    /// using `scratch` (resized to `len`) as the only temporary.
    pub fn permute(&mut self, order: &[u32], scratch: &mut Vec<f64>, scratch_u32: &mut Vec<u32>) {
        let n = self.len();
        scratch.resize(n, 0.0);
        scratch_u32.resize(n, 0);
        for field in self.float_fields_mut() {
            gather_into(field, order, scratch);
            std::mem::swap(field, scratch);
        }
        for field in [&mut self.id, &mut self.interacting_pairs] {
            gather_into(field, order, scratch_u32);
            std::mem::swap(field, scratch_u32);
        }
        if self.viscosity_alpha.len() == n {
            gather_into(&self.viscosity_alpha, order, scratch);
            std::mem::swap(&mut self.viscosity_alpha, scratch);
        }
    }

    /// Total kinetic energy, internal energy and momentum, summed in a fixed order.
    pub fn totals(&self) -> Totals {
        let mut totals = Totals::default();
        for ((&m, &v), &u) in self
            .mass
            .iter()
            .zip(&self.velocity)
            .zip(&self.specific_energy)
        {
            totals.kinetic_energy += 0.5 * m * v * v;
            totals.internal_energy += m * u;
            totals.momentum += m * v;
            totals.momentum_scale += m * v.abs();
        }
        totals
    }
}

/// `out[s] = source[order[s]]`, in parallel.
fn gather_into<T: Copy + Send + Sync>(source: &[T], order: &[u32], out: &mut [T]) {
    out.par_iter_mut()
        .zip(order.par_iter())
        .with_min_len(crate::PAR_MIN_LEN)
        .for_each(|(o, &from)| *o = source[from as usize]);
}

/// Conserved totals of a particle set.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Totals {
    /// $\sum_i \tfrac12 m_i v_i^2$.
    pub kinetic_energy: f64,
    /// $\sum_i m_i u_i$.
    pub internal_energy: f64,
    /// $\sum_i m_i v_i$.
    pub momentum: f64,
    /// $\sum_i m_i |v_i|$: the scale against which momentum errors are judged.
    pub momentum_scale: f64,
}

impl Totals {
    /// Kinetic plus internal energy.
    pub fn energy(&self) -> f64 {
        self.kinetic_energy + self.internal_energy
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_initial_conditions() {
        let scene = Scene::seed();
        let p = Particles::from_scene(&scene);
        assert_eq!(p.len(), 3600);
        assert!(p.mass.iter().all(|&m| (m - 0.00015625).abs() < 1e-18));
        assert!((p.position[3199] - (0.5 - 0.5 / 6400.0)).abs() < 1e-15);
        assert!((p.position[3200] - (0.5 + 0.5 / 800.0)).abs() < 1e-15);
        assert!(p.position.windows(2).all(|w| w[0] < w[1]));
        assert!(*p.position.last().unwrap() < 1.0);
        assert!((p.specific_energy[0] - 2.5).abs() < 1e-15);
        assert!((p.specific_energy[3599] - 2.0).abs() < 1e-15);
    }

    #[test]
    fn equal_spacing_initial_conditions() {
        let mut scene = Scene::seed();
        scene.placement = crate::scene::Placement::EqualSpacing;
        scene.right.density = 1e-5;
        let p = Particles::from_scene(&scene);
        let dx = 1.0 / 3600.0;
        assert!(p
            .position
            .windows(2)
            .all(|w| (w[1] - w[0] - dx).abs() < 1e-15));
        assert!(p.mass[..1800].iter().all(|&m| m == 1.0 * (0.5 / 1800.0)));
        assert!(p.mass[1800..].iter().all(|&m| m == 1e-5 * (0.5 / 1800.0)));
        assert!((p.specific_energy[3599] - 0.1 / (0.4 * 1e-5)).abs() < 1e-9);
    }

    #[test]
    fn permute_moves_every_field() {
        let mut p = Particles::from_scene(&Scene::seed());
        let n = p.len();
        let order: Vec<u32> = (0..n as u32).rev().collect();
        let before = p.clone();
        p.permute(&order, &mut Vec::new(), &mut Vec::new());
        assert_eq!(p.id[0], before.id[n - 1]);
        assert_eq!(p.position[0], before.position[n - 1]);
        assert_eq!(p.specific_energy[1], before.specific_energy[n - 2]);
        p.permute(&order, &mut Vec::new(), &mut Vec::new());
        assert_eq!(p, before);
    }
}
