//! A second-order finite-volume solution of a scene's Euler problem: the converged
//! reference that SPH runs of scenes without an exact solution are measured against
//! (`sph1d reference`).
//!
//! The tube $[0, L)$ is cut into $M$ periodic cells of width $\Delta x = L/M$, started
//! from the scene's cell averages ([`crate::initial::cells`]: two states, regions, a
//! smoothed start, a wave or a file's particles), with the scene's $\gamma$. Each step
//! of the MUSCL–Hancock scheme ([`flux`]: van Leer slopes in primitive variables, a
//! half-step predictor, the HLLC flux) updates the conserved averages
//! $U_j = (\rho, \rho v, E)_j$ in flux form,
//! $$U_j^{n+1} = U_j^n - \frac{\Delta t}{\Delta x}\big(F_{j+1/2} - F_{j-1/2}\big),$$
//! so mass, momentum and energy are conserved to round-off (the fluxes telescope round
//! the ring). The step is the Courant step
//! $$\Delta t = C\,\frac{\Delta x}{\max_j\,(|v_j| + c_j)}, \qquad C = 0.9,$$
//! cut so that the solve ends on $t_{\rm end}$ exactly. The scheme is second order
//! where the flow is smooth and first order at shocks and contacts.
//!
//! A step runs in three passes (`finite_volume/passes.rs`), each parallel over fixed blocks of cells and
//! eight cells at a time on the lanes of the form chosen at run time: the face states,
//! the fluxes, then the update with the primitive states and the largest signal speed.
//! Every number is computed by the same operations whatever the lanes, the block or the
//! thread, so the solution is the same bit for bit on any number of threads and any
//! lane form.
//!
//! A cell that leaves the states the gas can hold ($\rho > 0$, $P \ge 0$, finite)
//! stops the solve with [`FiniteVolumeError::Unphysical`], naming the cell and time.

pub mod flux;
mod passes;

use crate::initial::cells::cell_averages;
use crate::initial::InitialStateError;
use crate::lanes::LaneForm;
use crate::particles::Particles;
use crate::scene::Scene;
use flux::{Conserved, Primitive};
use passes::Columns;
pub use passes::BLOCK;

/// The Courant number $C$ of the time step: MUSCL–Hancock is stable up to 1.
pub const COURANT: f64 = 0.9;

/// Fewest cells a solve takes: the reconstruction reaches two cells to each side.
pub const MIN_CELLS: usize = 4;

/// Why a finite-volume solve cannot start or went wrong.
#[derive(Debug, thiserror::Error)]
pub enum FiniteVolumeError {
    /// Too few cells.
    #[error("{0} cells: a solve needs at least {MIN_CELLS}")]
    Cells(usize),
    /// The time to solve to is not a time.
    #[error("time {0}: must be finite and >= 0")]
    Time(f64),
    /// The scene's initial state cannot be cut into cells.
    #[error(transparent)]
    Initial(#[from] InitialStateError),
    /// A cell's state became one the gas cannot hold.
    #[error(
        "cell {cell} at x = {position} became unphysical at t = {time} (step {step}): \
         rho = {density}, P = {pressure}"
    )]
    Unphysical {
        /// The cell.
        cell: usize,
        /// Its centre.
        position: f64,
        /// The time reached.
        time: f64,
        /// The step.
        step: u64,
        /// Its density.
        density: f64,
        /// Its pressure.
        pressure: f64,
    },
    /// The time step fell below $10^{-12}$ of the time to solve to.
    #[error("the time step collapsed to {step_size} at t = {time} (step {step})")]
    StepCollapse {
        /// The step size.
        step_size: f64,
        /// The time reached.
        time: f64,
        /// The step.
        step: u64,
    },
}

/// A finite-volume solve of one scene: the cells' conserved and primitive states.
#[derive(Clone, Debug)]
pub struct FiniteVolume {
    /// The gas's $\gamma$.
    pub gamma: f64,
    /// The tube's length $L$.
    pub length: f64,
    /// The time reached.
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// The lanes the passes run on.
    lanes: LaneForm,
    /// The conserved averages $(\rho, \rho v, E)$ of each cell.
    conserved: Columns,
    /// The primitive states $(\rho, v, P)$, with the periodic ghosts ([`passes`]).
    primitive: Columns,
    /// The lower face states of each cell.
    lower: Columns,
    /// The upper face states of each cell, one place on.
    upper: Columns,
    /// The flux through face $j - \tfrac12$, the left face of cell $j$, and through
    /// the last face again.
    flux: Columns,
    /// $\max_j (|v_j| + c_j)$ of the current state.
    signal_speed: f64,
}

impl FiniteVolume {
    /// `scene`'s initial state on `cells` cells.
    pub fn new(scene: &Scene, cells: usize) -> Result<FiniteVolume, FiniteVolumeError> {
        if cells < MIN_CELLS {
            return Err(FiniteVolumeError::Cells(cells));
        }
        let averages = cell_averages(scene, cells)?;
        let columns = |len: usize| [vec![0.0; len], vec![0.0; len], vec![0.0; len]];
        let mut solve = FiniteVolume {
            gamma: scene.gamma,
            length: scene.length,
            time: 0.0,
            steps: 0,
            lanes: LaneForm::chosen(),
            conserved: [averages.density, averages.momentum, averages.energy],
            primitive: columns(cells + 2),
            lower: columns(cells),
            upper: columns(cells + 1),
            flux: columns(cells + 1),
            signal_speed: 0.0,
        };
        // With no flux, the update only sets the primitive states.
        solve.signal_speed = solve.update(0.0)?;
        Ok(solve)
    }

    /// The solve with its passes on `lanes` (the form chosen at run time otherwise).
    pub fn on_lanes(mut self, lanes: LaneForm) -> FiniteVolume {
        self.lanes = lanes.checked();
        self
    }

    /// The number of cells $M$.
    pub fn cells(&self) -> usize {
        self.conserved[0].len()
    }

    /// The cell width $\Delta x$.
    pub fn spacing(&self) -> f64 {
        self.length / self.cells() as f64
    }

    /// The primitive state of each cell.
    pub fn primitives(&self) -> Vec<Primitive> {
        let [density, velocity, pressure] = &self.primitive;
        (1..=self.cells())
            .map(|i| Primitive {
                density: density[i],
                velocity: velocity[i],
                pressure: pressure[i],
            })
            .collect()
    }

    /// Total mass, momentum and energy, $\Delta x \sum_j U_j$ (summed in cell order).
    pub fn totals(&self) -> Conserved {
        let spacing = self.spacing();
        [0, 1, 2].map(|q| self.conserved[q].iter().sum::<f64>() * spacing)
    }

    /// Steps on until `time` (at or after the time reached).
    pub fn advance_to(&mut self, time: f64) -> Result<(), FiniteVolumeError> {
        if !(time.is_finite() && time >= 0.0) {
            return Err(FiniteVolumeError::Time(time));
        }
        while self.time < time {
            let remaining = time - self.time;
            let courant = COURANT * self.spacing() / self.signal_speed;
            let step_size = if courant >= remaining {
                remaining
            } else {
                courant
            };
            if step_size.is_nan() || step_size <= 1e-12 * time {
                return Err(FiniteVolumeError::StepCollapse {
                    step_size,
                    time: self.time,
                    step: self.steps,
                });
            }
            self.step(step_size)?;
            self.time = if step_size == remaining {
                time
            } else {
                self.time + step_size
            };
        }
        Ok(())
    }

    /// One step of `step_size`: the face states, the fluxes, then the update of each
    /// cell with its primitive state.
    fn step(&mut self, step_size: f64) -> Result<(), FiniteVolumeError> {
        let (gamma, ratio) = (self.gamma, step_size / self.spacing());
        let faces = (&mut self.lower, &mut self.upper);
        passes::faces(self.lanes, &self.primitive, faces, ratio, gamma);
        let faces = (&self.lower, &self.upper);
        passes::fluxes(self.lanes, faces, &mut self.flux, gamma);
        self.steps += 1;
        self.signal_speed = self.update(ratio)?;
        Ok(())
    }

    /// The update of every cell by its fluxes times `ratio` ([`passes::update`]).
    fn update(&mut self, ratio: f64) -> Result<f64, FiniteVolumeError> {
        let cells = (&mut self.conserved, &mut self.primitive);
        passes::update(self.lanes, &self.flux, cells, ratio, self.gamma)
            .map_err(|cell| self.unphysical(cell))
    }

    /// The error of a cell that is not physical.
    fn unphysical(&self, cell: usize) -> FiniteVolumeError {
        let [density, _, pressure] = &self.primitive;
        FiniteVolumeError::Unphysical {
            cell,
            position: (cell as f64 + 0.5) * self.spacing(),
            time: self.time,
            step: self.steps,
            density: density[cell + 1],
            pressure: pressure[cell + 1],
        }
    }

    /// The cells as particle columns at their centres $x_j = (j + \tfrac12)\Delta x$, as
    /// an exact profile holds them: `position`, `density`, `velocity`, `pressure`,
    /// `specific_energy` and `sound_speed`, `mass` $= \rho_j \Delta x$ and `id` $= j$;
    /// `smoothing_length`, `acceleration`, `energy_rate` and `signal_velocity` are NaN.
    pub fn profile(&self) -> Particles {
        let mut profile = Particles::default();
        profile.resize(self.cells());
        for field in [
            &mut profile.smoothing_length,
            &mut profile.acceleration,
            &mut profile.energy_rate,
            &mut profile.signal_velocity,
        ] {
            field.fill(f64::NAN);
        }
        let spacing = self.spacing();
        for (j, state) in self.primitives().into_iter().enumerate() {
            profile.id[j] = j as u32;
            profile.position[j] = (j as f64 + 0.5) * spacing;
            profile.density[j] = state.density;
            profile.velocity[j] = state.velocity;
            profile.pressure[j] = state.pressure;
            profile.specific_energy[j] = state.pressure / ((self.gamma - 1.0) * state.density);
            profile.sound_speed[j] = state.sound_speed(self.gamma);
            profile.mass[j] = state.density * spacing;
        }
        profile
    }

    /// The solve restricted to half as many cells: each pair of cells $(2k, 2k + 1)$
    /// averaged into one, conservatively. `None` for an odd number of cells.
    pub fn halved(&self) -> Option<Vec<Primitive>> {
        if !self.cells().is_multiple_of(2) {
            return None;
        }
        let c = &self.conserved;
        let pair = |q: usize, k: usize| 0.5 * (c[q][2 * k] + c[q][2 * k + 1]);
        let adiabatic = self.gamma - 1.0;
        Some(
            (0..self.cells() / 2)
                .map(|k| Primitive::of([pair(0, k), pair(1, k), pair(2, k)], adiabatic))
                .collect(),
        )
    }
}

/// L1 distances $\frac{1}{M'}\sum_k |q_k - q'_k|$ of $\rho$, $v$, $P$ and
/// $u = P/((\gamma - 1)\rho)$ between two solves on the same $M'$ cells, over the cells
/// whose centres lie in `window` $(A, B)$ (all when `None`); `None` if none does.
pub fn l1_distance(
    a: &[Primitive],
    b: &[Primitive],
    length: f64,
    gamma: f64,
    window: Option<(f64, f64)>,
) -> Option<[f64; 4]> {
    let spacing = length / a.len() as f64;
    let energy = |w: &Primitive| w.pressure / ((gamma - 1.0) * w.density);
    let mut sums = [0.0; 4];
    let mut count = 0usize;
    for (k, (p, q)) in a.iter().zip(b).enumerate() {
        let x = (k as f64 + 0.5) * spacing;
        if window.is_some_and(|(from, to)| !(x > from && x < to)) {
            continue;
        }
        count += 1;
        sums[0] += (p.density - q.density).abs();
        sums[1] += (p.velocity - q.velocity).abs();
        sums[2] += (p.pressure - q.pressure).abs();
        sums[3] += (energy(p) - energy(q)).abs();
    }
    (count > 0).then(|| sums.map(|s| s / count as f64))
}

#[cfg(test)]
mod tests;
