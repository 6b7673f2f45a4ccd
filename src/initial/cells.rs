//! A scene's state at $t = 0$ as cell averages, the start of a finite-volume solve
//! ([`crate::finite_volume`]).
//!
//! The tube $[0, L)$ is cut into $M$ cells $C_j = [j\,\Delta x, (j + 1)\,\Delta x)$,
//! $\Delta x = L/M$, and each cell holds the averages of the conserved densities,
//! $$\bar\rho_j = \frac{1}{\Delta x}\int_{C_j} \rho\,dx, \qquad
//! \overline{\rho v}_j = \frac{1}{\Delta x}\int_{C_j} \rho v\,dx, \qquad
//! \bar E_j = \frac{1}{\Delta x}\int_{C_j} \Big(\frac{P}{\gamma - 1} + \tfrac12 \rho v^2\Big)dx,$$
//! so that the cells hold exactly the mass, momentum and energy of the initial state:
//! - two states and `[[region]]`s are uniform between their interfaces, and a cell an
//!   interface cuts takes each state's share by length, exactly (the continuum's
//!   interfaces, not the particle lattice's, so `interface_phase` does not apply);
//! - a smoothed start (`interface_width`) is integrated by seven-point Gauss–Legendre
//!   quadrature between the spline's knots, exact for its polynomial pieces
//!   (`initial/smoothed.rs`);
//! - a sound wave by seven-point Gauss–Legendre quadrature in each cell (the wave is
//!   smooth: the error is of order $\Delta x^{14}$);
//! - particles from a file share their mass $m_i$, momentum $m_i v_i$ and energy
//!   $m_i (u_i + \tfrac12 v_i^2)$ evenly over their own interval, from the midpoint
//!   between them and the particle before to the midpoint between them and the one
//!   after (periodically): these intervals tile the tube, so each cell takes the parts
//!   of them it overlaps, and the totals are the particles'.

use std::path::Path;

use super::file;
use super::smoothed::{SmoothedStart, GAUSS_LEGENDRE_7};
use super::InitialStateError;
use crate::exact::wave::SimpleWave;
use crate::gas::FluidState;
use crate::scene::{Profile, Region, Scene};

/// Conserved cell averages: $\bar\rho_j$, $\overline{\rho v}_j$, $\bar E_j$ of cell $j$.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CellAverages {
    /// Mass density $\bar\rho_j$.
    pub density: Vec<f64>,
    /// Momentum density $\overline{\rho v}_j$.
    pub momentum: Vec<f64>,
    /// Total energy density $\bar E_j$.
    pub energy: Vec<f64>,
}

impl CellAverages {
    /// `cells` cells of zero.
    pub fn zeros(cells: usize) -> CellAverages {
        CellAverages {
            density: vec![0.0; cells],
            momentum: vec![0.0; cells],
            energy: vec![0.0; cells],
        }
    }

    /// The number of cells.
    pub fn len(&self) -> usize {
        self.density.len()
    }

    /// Whether there are no cells.
    pub fn is_empty(&self) -> bool {
        self.density.is_empty()
    }

    /// Adds `amount` ($\int \rho$, $\int \rho v$, $\int E$ over part of cell `j`) to the
    /// cell, as averages over its width `spacing`.
    fn add(&mut self, j: usize, amount: [f64; 3], spacing: f64) {
        self.density[j] += amount[0] / spacing;
        self.momentum[j] += amount[1] / spacing;
        self.energy[j] += amount[2] / spacing;
    }
}

/// The cell averages of `scene`'s initial state on `cells` cells ($M \ge 1$). A file's
/// particles are read (and checked) as a run reads them.
pub fn cell_averages(scene: &Scene, cells: usize) -> Result<CellAverages, InitialStateError> {
    let spacing = scene.length / cells as f64;
    let edge = |j: usize| j as f64 * spacing;
    let mut averages = CellAverages::zeros(cells);
    match scene.profile() {
        Profile::TwoStates { .. } if scene.interface_width > 0.0 => {
            let regions = scene.regions();
            let start = SmoothedStart::of(scene, &regions);
            for j in 0..cells {
                let [mass, momentum, thermal, kinetic] = start.integrals(edge(j), edge(j + 1));
                averages.add(j, [mass, momentum, thermal + kinetic], spacing);
            }
        }
        Profile::TwoStates { .. } | Profile::Regions(_) => {
            for region in scene.regions() {
                add_region(&mut averages, &region, scene.gamma, spacing);
            }
        }
        Profile::Wave(wave) => {
            let wave = SimpleWave::of_scene(&wave, scene.length, scene.gamma);
            for j in 0..cells {
                let amount = integral(edge(j), edge(j + 1), |x| {
                    conserved(wave.initial(x), scene.gamma)
                });
                averages.add(j, amount, spacing);
            }
        }
        Profile::File(path) => add_particles(&mut averages, path, scene.length, spacing)?,
    }
    Ok(averages)
}

/// $(\rho, \rho v, E)$ of a state.
fn conserved(state: FluidState, gamma: f64) -> [f64; 3] {
    let momentum = state.density * state.velocity;
    let energy = state.pressure / (gamma - 1.0) + 0.5 * momentum * state.velocity;
    [state.density, momentum, energy]
}

/// $\int_a^b f\,dx$ of each component, by seven-point Gauss–Legendre quadrature.
fn integral(a: f64, b: f64, f: impl Fn(f64) -> [f64; 3]) -> [f64; 3] {
    let (middle, half) = (0.5 * (a + b), 0.5 * (b - a));
    let mut total = [0.0; 3];
    for (node, weight) in GAUSS_LEGENDRE_7 {
        for (sum, value) in total.iter_mut().zip(f(middle + half * node)) {
            *sum += weight * half * value;
        }
    }
    total
}

/// Adds the uniform `region` $[a, b)$ to the cells it overlaps, each by its overlap.
fn add_region(averages: &mut CellAverages, region: &Region, gamma: f64, spacing: f64) {
    let density = conserved(region.state(), gamma);
    add_uniform(averages, region.from, region.to, density, spacing);
}

/// Adds `density` (per unit length) over $[a, b) \subset [0, L]$ to the cells.
fn add_uniform(averages: &mut CellAverages, a: f64, b: f64, density: [f64; 3], spacing: f64) {
    let cells = averages.len();
    if b <= a {
        return;
    }
    let first = ((a / spacing).floor().max(0.0) as usize).min(cells - 1);
    let last = (((b / spacing).ceil() as usize).max(first + 1)).min(cells);
    for j in first..last {
        let (from, to) = (j as f64 * spacing, (j + 1) as f64 * spacing);
        if from >= a && to <= b {
            // A cell the interval covers holds its density exactly.
            averages.density[j] += density[0];
            averages.momentum[j] += density[1];
            averages.energy[j] += density[2];
            continue;
        }
        let overlap = to.min(b) - from.max(a);
        if overlap > 0.0 {
            averages.add(j, density.map(|q| q * overlap), spacing);
        }
    }
}

/// Adds the particles of the NPY file `path`, each spread evenly over the interval
/// between the midpoints to its neighbours (periodically).
fn add_particles(
    averages: &mut CellAverages,
    path: &Path,
    length: f64,
    spacing: f64,
) -> Result<(), InitialStateError> {
    let columns = file::read(path, length)?;
    let n = columns.position.len();
    // The file's slots are in cyclic order: start from the leftmost.
    let first = (0..n)
        .min_by(|&a, &b| columns.position[a].total_cmp(&columns.position[b]))
        .unwrap_or(0);
    let slot = |k: usize| (first + k) % n;
    let unwrapped = |k: isize| {
        let wraps = k.div_euclid(n as isize);
        columns.position[slot(k.rem_euclid(n as isize) as usize)] + wraps as f64 * length
    };
    for k in 0..n {
        let i = slot(k);
        let (before, here, after) = (
            unwrapped(k as isize - 1),
            unwrapped(k as isize),
            unwrapped(k as isize + 1),
        );
        let (a, b) = (0.5 * (before + here), 0.5 * (here + after));
        let (m, v) = (columns.mass[i], columns.velocity[i]);
        let amount = [m, m * v, m * (columns.specific_energy[i] + 0.5 * v * v)];
        let density = amount.map(|q| q / (b - a));
        // [a, b) may reach across 0 or L: add its parts inside [0, L).
        for shift in [-length, 0.0, length] {
            add_uniform(averages, a + shift, b + shift, density, spacing);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::BUILT_IN;

    fn scene(name: &str) -> Scene {
        Scene::load(name).unwrap()
    }

    fn totals(averages: &CellAverages, spacing: f64) -> [f64; 3] {
        [&averages.density, &averages.momentum, &averages.energy]
            .map(|column| column.iter().sum::<f64>() * spacing)
    }

    #[test]
    fn two_states_hold_the_exact_totals_and_cut_the_interface_by_length() {
        let sod = scene("sod");
        let cells = 7;
        let averages = cell_averages(&sod, cells).unwrap();
        let spacing = sod.length / cells as f64;
        let [mass, momentum, energy] = totals(&averages, spacing);
        assert!((mass - (0.5 + 0.5 * 0.125)).abs() < 1e-15, "{mass}");
        assert_eq!(momentum, 0.0);
        assert!(
            (energy - (0.5 / 0.4 + 0.5 * 0.1 / 0.4)).abs() < 1e-14,
            "{energy}"
        );
        // Cell 3 = [3/7, 4/7) holds 0.5 - 3/7 of the left state.
        let left = 0.5 - 3.0 / 7.0;
        let expected = (left + (spacing - left) * 0.125) / spacing;
        assert!((averages.density[3] - expected).abs() < 1e-14);
        assert_eq!(averages.density[0], 1.0);
        assert_eq!(averages.density[6], 0.125);
    }

    #[test]
    fn a_wave_is_averaged_to_high_order() {
        let wave = scene("sound-wave");
        let cells = 64;
        let averages = cell_averages(&wave, cells).unwrap();
        let spacing = wave.length / cells as f64;
        let Profile::Wave(form) = wave.profile() else {
            panic!("not a wave")
        };
        let exact = SimpleWave::of_scene(&form, wave.length, wave.gamma);
        let [mass, ..] = totals(&averages, spacing);
        assert!((mass - exact.mass_to(wave.length)).abs() < 1e-14 * mass);
    }

    #[test]
    fn every_built_in_scene_has_positive_cells() {
        for name in BUILT_IN.iter().map(|(name, _)| *name) {
            let scene = scene(name);
            let averages = cell_averages(&scene, 100).unwrap();
            assert!(averages.density.iter().all(|&rho| rho > 0.0), "{name}");
            assert!(averages.energy.iter().all(|&e| e > 0.0), "{name}");
        }
    }
}
