//! Particle state as a structure of arrays, and the initial conditions of a scene.
//!
//! Every field is a plain `Vec` of length $N$, indexed by storage slot. The integrator
//! keeps the slots in cyclic position order (see [`crate::sph::neighbors`]), so a particle's
//! neighbours are its slot neighbours; `id` is the particle's identity, fixed at start.
//!
//! Initial conditions of two states: $N_L$ particles evenly spaced on $[0, x_0)$ at
//! $x = (i + \tfrac12)\,x_0/N_L$ and $N_R$ on $[x_0, L)$ at
//! $x = x_0 + (i + \tfrac12)(L - x_0)/N_R$, with the mass of their side
//! ([`Scene::particle_masses`]: one mass $m = (M_L + M_R)/N$ for equal-mass placement,
//! $\rho\,\Delta x$ per side for equal spacing) and $u = P / ((\gamma - 1)\rho)$ of
//! their side. Both interfaces, $x_0$ and $0 \equiv L$, then fall between two cells.
//!
//! With `interface_phase` $\varphi > 0$ the lattice is shifted. Let $q$ be the
//! placement's coordinate: the mass coordinate $q(x) = \int_0^x \rho\,dx$ for equal
//! mass (total $Q = M_L + M_R$, interface at $Q_L = M_L$), $q = x$ for equal spacing
//! ($Q = L$, $Q_L = x_0$). The ring $[0, Q)$ is cut into $N$ cells of width $w = Q/N$
//! whose edges are $Q_L - \varphi w + k w \pmod Q$, so that $x_0$ lies the fraction
//! $\varphi$ into a cell. The same lattice continues through the wrap: $0 \equiv L$
//! lies the fraction $\varphi - Q_L/w \pmod 1$ into its cell, which is $\varphi$ too
//! when $Q_L/w$ (i.e. $N M_L/M$, or $N x_0/L$) is a whole number, as in every built-in
//! scene but `toro5` ($N M_L/M = 7363.56$). A particle sits at the position of its cell's midpoint in $q$ (so
//! $\varphi = \tfrac12$ puts one on each interface). A cell with $m_L$ of the left state
//! and $m_R$ of the right ($m_L = q$-overlap for equal mass, $\rho_L\times$ its length
//! for equal spacing) has $m = m_L + m_R$,
//! $v = (m_L v_L + m_R v_R)/m$ and
//! $u = (m_L u_L + m_R u_R)/m + \tfrac12 (m_L m_R/m^2)(v_L - v_R)^2$, the mass-weighted
//! $u$ plus the kinetic energy the averaging of $v$ removes: total mass, momentum and
//! energy are the exact integrals of the initial state. Slot 0 holds the leftmost
//! particle.
//!
//! `[[region]]`s are placed on the same lattice, always: its $Q_j$ are where the
//! regions start in $q$, the first interface $Q_1$ lies the fraction $\varphi$ into a
//! cell (between two cells for $\varphi = 0$), the others wherever they fall, and a cell
//! straddling several regions mixes them all: $m = \sum_j m_j$, $v = \sum_j m_j v_j/m$,
//! $u = \sum_j m_j u_j/m + \tfrac12 \sum_{i<j} (m_i m_j/m^2)(v_i - v_j)^2$ (the two-state
//! formula when two share it). Two regions give the two-state lattice bit for bit
//! when $\varphi > 0$, and to round-off when $\varphi = 0$.
//!
//! With `interface_width` $w > 0$ the two states are joined over $\pm w$ left spacings
//! by the cumulative cubic spline, on the same lattice, each particle taking its cell's
//! mass-weighted share of the smoothed profile (`src/particles/smoothed.rs`).
//!
//! A sound wave ([`crate::exact::wave`]) is placed in the same way without interfaces:
//! cell $i$ is centred on $q_i = (i + \tfrac12) w$, in the mass coordinate $M(x)$ for
//! equal mass ($w = M(L)/N$, $x_i = M^{-1}(q_i)$) or in $x$ for equal spacing
//! ($w = L/N$, mass $M(b) - M(a)$ of the cell $[a, b)$), and the particle has the
//! wave's exact initial $v$ and $u$ at $x_i$.

mod smoothed;

use rayon::prelude::*;

use crate::exact::wave::SimpleWave;
use crate::gas::FluidState;
use crate::scene::{Placement, Profile, Region, Scene, SoundWave};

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
    /// A scene whose particles come from a file (`initial`) gives none here: they are
    /// read by [`crate::run`].
    pub fn from_scene(scene: &Scene) -> Particles {
        match scene.profile() {
            Profile::TwoStates { .. } if scene.interface_width > 0.0 => smoothed::place(scene),
            Profile::TwoStates { .. } if scene.interface_phase == 0.0 => {
                Particles::on_two_sides(scene)
            }
            Profile::TwoStates { .. } | Profile::Regions(_) => {
                let regions = scene.regions();
                let lattice = Lattice::of(scene, &regions);
                Particles::placed(scene.particles, |i| lattice.cell(i))
            }
            Profile::Wave(wave) => Particles::on_wave(scene, &wave),
            Profile::File(_) => Particles::default(),
        }
    }

    /// The unshifted lattice of a two-state scene: $N_L$ and $N_R$ evenly spaced cells.
    fn on_two_sides(scene: &Scene) -> Particles {
        let Some((interface, left, right)) = scene.two_states() else {
            return Particles::default();
        };
        let (n_left, _) = scene.part_counts();
        let (mass_left, mass_right) = scene.particle_masses();
        let (spacing_left, spacing_right) = scene.part_spacings();
        let energy_left = left.specific_energy(scene.gamma);
        let energy_right = right.specific_energy(scene.gamma);
        Particles::placed(scene.particles, |i| {
            if i < n_left {
                let x = (i as f64 + 0.5) * spacing_left;
                (x, mass_left, left.velocity, energy_left)
            } else {
                let x = interface + ((i - n_left) as f64 + 0.5) * spacing_right;
                (x, mass_right, right.velocity, energy_right)
            }
        })
    }

    /// A sound wave: cell $i$ is $[q_i - w/2, q_i + w/2)$, $q_i = (i + \tfrac12) w$, in
    /// the mass coordinate (equal mass, $w = \rho_0 L/N$) or in $x$ (equal spacing,
    /// $w = L/N$, mass $M(b) - M(a)$ of the cell $[a, b)$); the particle has the exact
    /// initial state at its position.
    fn on_wave(scene: &Scene, wave: &SoundWave) -> Particles {
        let exact = SimpleWave::new(
            wave.background(),
            wave.amplitude,
            wave.wavelengths,
            scene.length,
            scene.gamma,
        );
        let n = scene.particles;
        let by_mass = scene.placement == Placement::EqualMass;
        let width = match by_mass {
            true => exact.mass_to(scene.length) / n as f64,
            false => scene.length / n as f64,
        };
        Particles::placed(n, |i| {
            let (x, mass) = if by_mass {
                let x = exact.position_of_mass((i as f64 + 0.5) * width);
                (x, width)
            } else {
                let a = i as f64 * width;
                let mass = exact.mass_to(a + width) - exact.mass_to(a);
                (a + 0.5 * width, mass)
            };
            let state = exact.initial(x);
            let x = x.clamp(0.0, scene.length * (1.0 - f64::EPSILON));
            (x, mass, state.velocity, state.specific_energy(scene.gamma))
        })
    }

    /// `n` particles in id order, particle `i` at $(x, m, v, u)$ = `cell(i)`.
    fn placed(n: usize, cell: impl Fn(usize) -> (f64, f64, f64, f64) + Sync) -> Particles {
        let mut particles = Particles::default();
        particles.resize(n);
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
                (*x, *m, *v, *u) = cell(i);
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

/// The fraction of a cell within which an interface counts as on the cell's edge.
const SLIVER: f64 = 1e-9;

/// The lattice of uniform regions in the placement's coordinate $q$, shifted by
/// `interface_phase` (see the module's documentation).
struct Lattice<'a> {
    scene: &'a Scene,
    regions: &'a [Region],
    /// $Q_j$: where region $j$ starts in $q$ ($Q_0 = 0$), and $Q$ last.
    starts: Vec<f64>,
    /// Cell width $w = Q/N$.
    width: f64,
    /// Lower edge of cell 0, in $[-w/2, w/2)$, so that its midpoint is the smallest in
    /// $[0, Q)$.
    start: f64,
    /// True for equal-mass placement ($q$ is the mass coordinate).
    by_mass: bool,
}

impl<'a> Lattice<'a> {
    fn of(scene: &'a Scene, regions: &'a [Region]) -> Lattice<'a> {
        let by_mass = scene.placement == Placement::EqualMass;
        let mut starts = vec![0.0];
        for region in regions {
            let size = match by_mass {
                true => region.density * (region.to - region.from),
                false => region.to - region.from,
            };
            // Two states: (rho_L x0, then + rho_R (L - x0)), as `Scene::part_masses`.
            let last = *starts.last().unwrap_or(&0.0);
            starts.push(if by_mass { last + size } else { region.to });
        }
        let total = *starts.last().unwrap_or(&0.0);
        let width = total / scene.particles as f64;
        // The first interface (the only one of two states) lies phi into a cell.
        let first = starts.get(1).copied().unwrap_or(0.0);
        let edge = (first - scene.interface_phase * width).rem_euclid(width);
        let start = if edge < 0.5 * width {
            edge
        } else {
            edge - width
        };
        Lattice {
            scene,
            regions,
            starts,
            width,
            start,
            by_mass,
        }
    }

    /// $Q$: total mass (equal mass) or length.
    fn total(&self) -> f64 {
        *self.starts.last().unwrap_or(&0.0)
    }

    /// The length of $[a, b]$ in region $j$, $\bigcup_k [kQ + Q_j, kQ + Q_{j+1}]$, in $q$.
    fn overlap(&self, j: usize, a: f64, b: f64) -> f64 {
        (-1..=1)
            .map(|k| {
                let lower = k as f64 * self.total() + self.starts[j];
                let upper = lower + (self.starts[j + 1] - self.starts[j]);
                (b.min(upper) - a.max(lower)).max(0.0)
            })
            .sum()
    }

    /// Whether an interface ($q = kQ + Q_j$) lies inside $(a, b)$, more than
    /// [`SLIVER`] of a cell from its edges: an interface closer than that to an edge is
    /// taken to lie on it (round-off of $a = a_0 + i w$ would otherwise mix a sliver of
    /// $10^{-11}$ of the next region into the cell, which shows in $u$ where $u$ jumps by
    /// $10^5$).
    fn straddles(&self, a: f64, b: f64) -> bool {
        let margin = SLIVER * self.width;
        (-1..=1).any(|k| {
            let lower = k as f64 * self.total();
            self.starts[..self.regions.len()]
                .iter()
                .any(|&q| a + margin < lower + q && lower + q < b - margin)
        })
    }

    /// The region holding the point $q \in [0, Q)$.
    fn region_of(&self, q: f64) -> usize {
        let after = self.starts[1..].partition_point(|&end| end <= q);
        after.min(self.regions.len() - 1)
    }

    /// Position of the point $q \in [0, Q)$.
    fn position(&self, q: f64) -> f64 {
        let scene = self.scene;
        let x = if self.by_mass {
            let j = self.region_of(q);
            let region = &self.regions[j];
            region.from + (q - self.starts[j]) / region.density
        } else {
            q
        };
        // Round-off must not carry the last particle onto the wrap.
        x.clamp(0.0, scene.length * (1.0 - f64::EPSILON))
    }

    /// Position, mass, velocity and specific energy of cell `i`.
    fn cell(&self, i: usize) -> (f64, f64, f64, f64) {
        let gamma = self.scene.gamma;
        let a = self.start + i as f64 * self.width;
        let b = a + self.width;
        let q = self.start + (i as f64 + 0.5) * self.width;
        let x = self.position(q);
        let density = |r: &Region| if self.by_mass { 1.0 } else { r.density };
        if !self.straddles(a, b) {
            let region = &self.regions[self.region_of(q.rem_euclid(self.total()))];
            let state = region.state();
            let mass = density(region) * self.width;
            return (x, mass, state.velocity, state.specific_energy(gamma));
        }
        // The last region's share is what the others leave, so that two states split
        // a cell as m_L and w - m_L exactly.
        let last = self.regions.len() - 1;
        let mut shares: Vec<(f64, FluidState)> = Vec::with_capacity(self.regions.len());
        let mut others = 0.0;
        for (j, region) in self.regions.iter().enumerate() {
            let inside = match j == last {
                true => self.width - others,
                false => self.overlap(j, a, b),
            };
            others += inside;
            shares.push((density(region) * inside, region.state()));
        }
        mixed_cell(x, &shares, gamma)
    }
}

/// A cell holding masses $m_j$ of states $j$: $m = \sum m_j$, $v = \sum m_j v_j / m$ and
/// $u = \sum m_j u_j / m + \tfrac12 \sum_{i<j} (m_i m_j/m^2)(v_i - v_j)^2$.
fn mixed_cell(x: f64, shares: &[(f64, FluidState)], gamma: f64) -> (f64, f64, f64, f64) {
    let mass: f64 = shares.iter().map(|(m, _)| m).sum();
    let momentum: f64 = shares.iter().map(|(m, s)| m * s.velocity).sum();
    let thermal: f64 = shares
        .iter()
        .map(|(m, s)| m * s.specific_energy(gamma))
        .sum();
    let mut mixing = 0.0;
    for (i, (m_i, s_i)) in shares.iter().enumerate() {
        for (m_j, s_j) in &shares[i + 1..] {
            let jump = s_i.velocity - s_j.velocity;
            mixing += 0.5 * (m_i * m_j / (mass * mass)) * jump * jump;
        }
    }
    (x, mass, momentum / mass, thermal / mass + mixing)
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
mod tests;
