//! Particle state as a structure of arrays.
//!
//! Every field is a plain `Vec` of length $N$, indexed by storage slot. The integrator
//! keeps the slots in cyclic position order (see [`crate::sph::neighbors`]), so a particle's
//! neighbours are its slot neighbours; `id` is the particle's identity, fixed at start.
//!
//! [`Particles`] is the structure of arrays alone: the state of a scene at $t = 0$ is
//! built by [`crate::initial`] (`Particles::from_scene`), and the loops that advance
//! it are [`crate::sph`] and [`crate::step`].

use rayon::prelude::*;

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
    fn permute_moves_every_field() {
        let n = 100;
        let mut p = Particles::default();
        p.resize(n);
        for (k, field) in p.float_fields_mut().into_iter().enumerate() {
            for (i, value) in field.iter_mut().enumerate() {
                *value = (k * n + i) as f64;
            }
        }
        p.id = (0..n as u32).collect();
        p.interacting_pairs = (0..n as u32).map(|i| 2 * i).collect();
        p.viscosity_alpha = (0..n).map(|i| 0.5 + i as f64).collect();
        let order: Vec<u32> = (0..n as u32).rev().collect();
        let before = p.clone();
        p.permute(&order, &mut Vec::new(), &mut Vec::new());
        for (after, was) in p.float_fields().into_iter().zip(before.float_fields()) {
            assert_eq!(after[0], was[n - 1]);
            assert_eq!(after[1], was[n - 2]);
        }
        assert_eq!(p.id[0], before.id[n - 1]);
        assert_eq!(p.interacting_pairs[3], before.interacting_pairs[n - 4]);
        assert_eq!(p.viscosity_alpha[0], before.viscosity_alpha[n - 1]);
        p.permute(&order, &mut Vec::new(), &mut Vec::new());
        assert_eq!(p, before);
    }
}
