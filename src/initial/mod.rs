//! The initial state of a scene, built in one place: its particles at $t = 0$ from the
//! scene's form of initial state ([`crate::scene::Profile`]) — two states, uniform
//! regions, a sound wave ([`crate::exact::wave`]), a smoothed start (`smoothed`) — or
//! read from an NPY file ([`mod@file`]). [`load`] gives the particles of any scene;
//! `Particles::from_scene` places those of the forms that are placed.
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
//! mass-weighted share of the smoothed profile (`initial/smoothed.rs`).
//!
//! A sound wave ([`crate::exact::wave`]) is placed in the same way without interfaces:
//! cell $i$ is centred on $q_i = (i + \tfrac12) w$, in the mass coordinate $M(x)$ for
//! equal mass ($w = M(L)/N$, $x_i = M^{-1}(q_i)$) or in $x$ for equal spacing
//! ($w = L/N$, mass $M(b) - M(a)$ of the cell $[a, b)$), and the particle has the
//! wave's exact initial $v$ and $u$ at $x_i$.

//!
//! The particles of a scene whose initial state is a file (`initial = "state.npy"`) are
//! the columns [`file::read`] reads and checks, as the particle state at $t = 0$. Ids are
//! the file's (0 … N − 1 in file order without an `id` column); `h`, when given, is the
//! first guess of the density-mode solve (neighbour mode takes h from the positions);
//! `alpha` starts the viscosity switch (its ceiling without one). Densities and forces
//! come from the first force pass, as for any scene.

pub mod cells;
pub mod file;
mod lattice;
mod smoothed;

use std::path::Path;

use rayon::prelude::*;

use crate::exact::wave::SimpleWave;
use crate::particles::Particles;
use crate::scene::{Placement, Profile, Scene, SceneError, SoundWave};
use file::{InitialColumns, InitialError};
use lattice::Lattice;

/// Why an `initial` scene cannot start.
#[derive(Debug, thiserror::Error)]
pub enum InitialStateError {
    /// The file is not a valid state.
    #[error(transparent)]
    File(#[from] InitialError),
    /// The scene's settings do not fit the file.
    #[error("{path}: {source}")]
    Scene {
        /// The file.
        path: String,
        /// What does not fit.
        source: SceneError,
    },
}

/// `scene` ready to run and its particles at $t = 0$: placed on the scene's lattice
/// (`Particles::from_scene`), or, with `initial`, read from the file, `particles` set to
/// the file's count (refused when the scene gives another) and the scene validated
/// again with it: one read of the file.
pub fn load(scene: &Scene) -> Result<(Scene, Particles), InitialStateError> {
    let Some(path) = scene.initial.clone() else {
        return Ok((scene.clone(), Particles::from_scene(scene)));
    };
    let columns = file::read(Path::new(&path), scene.length)?;
    let n = columns.position.len();
    let refuse = |source| InitialStateError::Scene {
        path: path.clone(),
        source,
    };
    if scene.particles != 0 && scene.particles != n {
        return Err(refuse(SceneError::Invalid {
            key: "particles".to_string(),
            value: scene.particles.to_string(),
            expected: format!("the file holds {}: leave `particles` out", n),
        }));
    }
    let mut counted = scene.clone();
    counted.particles = n;
    counted.validate().map_err(refuse)?;
    Ok((counted, from_columns(columns)))
}

/// `scene` with the particle count of its `initial` file, checked as [`load`] checks
/// it, without building the particles: what `sph1d` checks before a run starts.
pub fn counted(scene: &Scene) -> Result<Scene, InitialStateError> {
    match scene.initial {
        Some(_) => load(scene).map(|(scene, _)| scene),
        None => Ok(scene.clone()),
    }
}

/// The state of the columns at $t = 0$.
fn from_columns(columns: InitialColumns) -> Particles {
    let n = columns.position.len();
    let mut particles = Particles::default();
    particles.resize(n);
    particles.position = columns.position;
    particles.velocity = columns.velocity;
    particles.mass = columns.mass;
    particles.specific_energy = columns.specific_energy;
    if let Some(h) = columns.smoothing_length {
        particles.smoothing_length = h;
    }
    if let Some(alpha) = columns.viscosity_alpha {
        particles.viscosity_alpha = alpha;
    }
    particles.id = columns.id.unwrap_or_else(|| (0..n as u32).collect());
    particles
}

impl Particles {
    /// The initial conditions of `scene` placed on its lattice: positions, velocities,
    /// masses and energies. Derived fields (density, pressure, h, forces) are zero until
    /// the first force pass. A scene whose particles come from a file (`initial`) gives
    /// none here: [`load`] reads them.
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
        let exact = SimpleWave::of_scene(wave, scene.length, scene.gamma);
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
    pub(crate) fn placed(
        n: usize,
        cell: impl Fn(usize) -> (f64, f64, f64, f64) + Sync,
    ) -> Particles {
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
}

#[cfg(test)]
mod tests;
