//! The simulation: the scene, the particle state, the time, and one kick-drift-kick
//! step ([`Simulation::step`]): the opening kick and drift ([`super::kick`]), the
//! counting sort back into cyclic position order where particles overtook each other,
//! the force pass ([`super::force_pass`]), and the closing kick with the next Courant
//! step, in the force tiles or in a pass of its own.

use std::time::Instant;

use rayon::prelude::*;

use super::force_pass::with_kernel;
use super::kick::{combine_outcomes, kick_and_drift_chunk, Kick};
use super::spin;
use super::stability::{self, particle_time_step, Instability, InstabilityReason, LastGood};
use super::StepTimes;
use crate::gas::IdealGas;
use crate::lanes::LANES;
use crate::particles::Particles;
use crate::scene::{Scene, SmoothingKind};
use crate::sph::dissipation::{Reconstruction, ViscositySwitch};
use crate::sph::hydro::{self, Viscosity};
use crate::sph::neighbors::grid::CellGrid;
use crate::sph::neighbors::{NeighborFinder, SupportCounts};
use crate::sph::smoothing;

/// Scratch space owned by the simulation: sized once, reused every step.
#[derive(Clone, Debug, Default)]
pub(super) struct Workspace {
    pub(super) velocity_half: Vec<f64>,
    pub(super) energy_half: Vec<f64>,
    /// $v^{n+1}$ and $u^{n+1}$ of a closing kick run in the force tiles ([`TileKick`]),
    /// swapped into the particles after the force pass.
    pub(super) velocity_next: Vec<f64>,
    pub(super) energy_next: Vec<f64>,
    pub(super) scratch: Vec<f64>,
    pub(super) scratch_u32: Vec<u32>,
    pub(super) forces: hydro::ForceWorkspace,
    /// The support counts of the $h_i$, from the neighbour finder or the $h$ solve,
    /// which end the density and force loops' walks.
    pub(super) counts: SupportCounts,
    /// $\Omega_i$ of the grad-h terms (density smoothing only).
    pub(super) omega: Vec<f64>,
    /// $(\partial_x v)_i$ of the reconstructed viscosity (with `reconstruction` only).
    pub(super) velocity_gradient: Vec<f64>,
    /// $h_i$ at the start of the step (density smoothing only): the one field of the
    /// last good state that density smoothing cannot recompute from the others, being
    /// the Newton iteration's result from the step before.
    pub(super) last_good_smoothing_length: Vec<f64>,
}

/// A simulation: the scene, the particles and the time.
pub struct Simulation {
    /// The scene being run.
    pub scene: Scene,
    /// The particle state; forces are always those of the current positions.
    pub particles: Particles,
    /// Simulation time.
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// Number of times the counting sort reordered the slots.
    pub reorders: u64,
    /// Where the time of the steps taken went.
    pub step_times: StepTimes,
    /// The smoothing and density parts of the last force pass.
    pub(super) pass_times: StepTimes,
    /// What the last force pass's solve of $h = \eta m/\rho$ found (density smoothing
    /// only; zero otherwise).
    pub smoothing: smoothing::Summary,
    pub(super) gas: IdealGas,
    pub(super) viscosity: Viscosity,
    pub(super) switch: Option<ViscositySwitch>,
    pub(super) reconstruction: Option<Reconstruction>,
    pub(super) grid: CellGrid,
    pub(super) finder: Box<dyn NeighborFinder>,
    pub(super) workspace: Workspace,
    pub(super) last_good: LastGood,
    /// The Courant step of the state the last [`Simulation::step`] left, from its closing
    /// kick, until [`Simulation::next_time_step`] takes it.
    pub(super) courant: Option<f64>,
    /// Whether the force tiles run the closing kick where the scene allows it (always,
    /// but in the test that compares it with the kick's own pass).
    pub(super) kick_in_tiles: bool,
}

impl Simulation {
    /// `Ok` without a failing slot, else the instability of the first one.
    pub(super) fn first_failure(
        &self,
        bad: Option<(usize, InstabilityReason)>,
    ) -> Result<(), Instability> {
        match bad {
            None => Ok(()),
            Some((i, reason)) => Err(self.instability(i, reason)),
        }
    }

    pub(super) fn instability(&self, slot: usize, reason: InstabilityReason) -> Instability {
        Instability {
            step: self.step,
            time: self.time,
            id: self.particles.id.get(slot).copied().unwrap_or(0),
            position: self
                .particles
                .position
                .get(slot)
                .copied()
                .unwrap_or(f64::NAN),
            reason,
        }
    }

    /// Pressure and sound speed of the current density and energy. The force pass
    /// evaluates them with the predicted energies $\tilde u$, which the closing kick
    /// replaces by $u^{n+1}$; output calls this ([`Simulation::prepare_output`]) so that a snapshot's $P$ and $c$ are
    /// those of its own $\rho$ and $u$. The next force pass recomputes both, so the run
    /// itself does not change.
    pub fn refresh_equation_of_state(&mut self) {
        let p = &mut self.particles;
        self.gas.pressure_and_sound_speed_into(
            &p.density,
            &p.specific_energy,
            &mut p.pressure,
            &mut p.sound_speed,
        );
    }

    /// The columns a snapshot shows that the steps leave stale: pressure and sound
    /// speed of the current $\rho$ and $u$ ([`Simulation::refresh_equation_of_state`])
    /// and the pair counts of the current positions and $h$
    /// ([`hydro::interacting_pairs_into`]). Output calls this before each snapshot; the
    /// run itself does not change.
    pub fn prepare_output(&mut self) {
        self.refresh_equation_of_state();
        let p = &mut self.particles;
        // How far out pairs can interact: k slots with h from the k nearest, the widest
        // support's slots on one side with h = eta m / rho.
        let slots_per_side = match self.scene.sph.smoothing {
            SmoothingKind::Neighbors => self.scene.sph.neighbors,
            SmoothingKind::Density => {
                let counts = &mut self.workspace.counts;
                counts.count_into(&p.position, &p.smoothing_length, self.scene.length);
                let widest = counts.before.iter().chain(&counts.after).max();
                widest.map_or(0, |&s| s as usize)
            }
        };
        hydro::interacting_pairs_into(
            &p.position,
            &p.smoothing_length,
            slots_per_side,
            self.scene.length,
            &mut p.interacting_pairs,
        );
    }

    /// The largest stable time step of the current state: the minimum over the
    /// particles of [`particle_time_step`].
    pub fn courant_time_step(&self) -> f64 {
        let p = &self.particles;
        let sph = &self.scene.sph;
        (0..p.len())
            .into_par_iter()
            .with_min_len(crate::PAR_MIN_LEN)
            .map(|i| particle_time_step(sph, p, i))
            .reduce(|| f64::INFINITY, f64::min)
    }

    /// The Courant time step, checked against the scene's floor and step limit: after a
    /// [`Simulation::step`], the Courant step its closing kick computed in the same pass
    /// (the number [`Simulation::courant_time_step`] would give, since the state is the
    /// same), so that the run loop needs no pass of its own; computed afresh otherwise. The caller must
    /// not have changed `particles` since the step.
    pub fn next_time_step(&mut self) -> Result<f64, Instability> {
        let dt = match self.courant.take() {
            Some(dt) => dt,
            None => self.courant_time_step(),
        };
        self.checked_time_step(dt)
    }

    /// `dt` checked against the scene's floor and step limit.
    pub(super) fn checked_time_step(&self, dt: f64) -> Result<f64, Instability> {
        match stability::time_step_problem(&self.scene, self.step, dt) {
            None => Ok(dt),
            Some(reason) => {
                let slot = stability::time_step_slot(&self.scene.sph, &self.particles);
                Err(self.instability(slot, reason))
            }
        }
    }

    /// After a failed [`Simulation::step`]: puts back the state from the start of that
    /// step, exactly as the run had it (a no-op if no step was taken).
    pub fn restore_last_good(&mut self) {
        self.courant = None;
        if !self.last_good.restore_into(&mut self.particles) {
            return;
        }
        self.time = self.last_good.time;
        self.step = self.last_good.step;
        // h and rho of the kept positions, as the pass that ended the kept step had
        // them (same positions, same loops), and P, c of the kept energies.
        let p = &mut self.particles;
        match self.scene.sph.smoothing {
            SmoothingKind::Neighbors => {
                // The kept state passed the support check in its own step.
                let checked = self.smoothing_lengths_from_neighbors();
                debug_assert!(checked.is_ok(), "the kept state passed before: {checked:?}");
                with_kernel!(self.scene.sph.kernel, kernel => self.density(kernel));
            }
            SmoothingKind::Density => {
                // The kept h solves rho h = eta m at the kept positions: the solve
                // stops at its first evaluation, with the pass's rho bit for bit.
                let ws = &mut self.workspace;
                p.smoothing_length
                    .clone_from(&ws.last_good_smoothing_length);
                ws.omega.resize(p.len(), 0.0);
                let solved = with_kernel!(self.scene.sph.kernel, kernel => {
                    smoothing::solve_into(
                        kernel,
                        self.scene.sph.constraint(),
                        &p.position,
                        &p.mass,
                        self.scene.length,
                        smoothing::Solved {
                            smoothing_length: &mut p.smoothing_length,
                            density: &mut p.density,
                            omega: &mut ws.omega,
                            counts: &mut ws.counts,
                        },
                    )
                });
                debug_assert!(solved.is_ok(), "the kept state solved before: {solved:?}");
            }
        }
        self.prepare_output();
    }

    /// Advances by one kick-drift-kick step of length `dt`. On an error `particles`
    /// holds a partly computed state (fields the step had not yet written hold stale
    /// numbers), and the state at the start of the step can be put back with
    /// [`Simulation::restore_last_good`]. The pool's other workers spin through the step ([`spin::with_workers_spinning`]).
    pub fn step(&mut self, dt: f64) -> Result<(), Instability> {
        spin::with_workers_spinning(|| self.advance(dt))
    }

    /// [`Simulation::step`] itself.
    pub(super) fn advance(&mut self, dt: f64) -> Result<(), Instability> {
        let start = Instant::now();
        self.courant = None;
        if self.scene.sph.smoothing == SmoothingKind::Density {
            self.workspace
                .last_good_smoothing_length
                .clone_from(&self.particles.smoothing_length);
        }
        self.last_good
            .take(&mut self.particles, self.time, self.step);
        let length = self.scene.length;
        let half = 0.5 * dt;
        let p = &mut self.particles;
        let ws = &mut self.workspace;
        let previous = self.last_good.previous();
        let id = &p.id;
        // The opening kick and the drift, from the kept state into the particles,
        // counting where the cyclic order of (x, id) descends.
        let descents: usize = p
            .position
            .par_chunks_mut(LANES)
            .zip(p.velocity.par_chunks_mut(LANES))
            .zip(p.specific_energy.par_chunks_mut(LANES))
            .zip(ws.velocity_half.par_chunks_mut(LANES))
            .zip(ws.energy_half.par_chunks_mut(LANES))
            .enumerate()
            .with_min_len(crate::PAR_MIN_LEN / LANES)
            .map(|(chunk, ((((x, v), u), v_half), u_half))| {
                let out = [x, v, u, v_half, u_half];
                kick_and_drift_chunk(&previous, id, (half, dt, length), chunk * LANES, out)
            })
            .sum();
        self.time += dt;
        self.step += 1;
        // The force pass may reorder slots: carry the half-step values along.
        if descents > 1 {
            self.last_good.keep_order(p);
            let order = self.grid.position_order(&p.position, &p.id, length);
            p.permute(order, &mut ws.scratch, &mut ws.scratch_u32);
            for field in [&mut ws.velocity_half, &mut ws.energy_half] {
                ws.scratch
                    .par_iter_mut()
                    .zip(order.par_iter())
                    .with_min_len(crate::PAR_MIN_LEN)
                    .for_each(|(o, &from)| *o = field[from as usize]);
                std::mem::swap(field, &mut ws.scratch);
            }
            self.reorders += 1;
        }
        let drifted = Instant::now();
        let kicked = self.force_pass(dt, Some(half))?;
        let forced = Instant::now();
        // The closing kick, the checks and the next Courant step in one pass, unless the
        // force tiles ran it: then its v and u are swapped in.
        let p = &mut self.particles;
        let ws = &mut self.workspace;
        let (bad, courant) = match kicked {
            Some(outcome) => {
                std::mem::swap(&mut p.velocity, &mut ws.velocity_next);
                std::mem::swap(&mut p.specific_energy, &mut ws.energy_next);
                outcome
            }
            None => {
                let kick = Kick {
                    half,
                    velocity_half: &ws.velocity_half,
                    energy_half: &ws.energy_half,
                    acceleration: &p.acceleration,
                    energy_rate: &p.energy_rate,
                    position: &p.position,
                    density: &p.density,
                    pressure: &p.pressure,
                    smoothing_length: &p.smoothing_length,
                    signal_velocity: &p.signal_velocity,
                };
                let sph = &self.scene.sph;
                p.velocity
                    .par_chunks_mut(LANES)
                    .zip(p.specific_energy.par_chunks_mut(LANES))
                    .enumerate()
                    .with_min_len(crate::PAR_MIN_LEN / LANES)
                    .map(|(chunk, (v, u))| kick.chunk(sph, chunk * LANES, v, u))
                    .reduce(|| (None, f64::INFINITY), combine_outcomes)
            }
        };
        let pass = self.pass_times;
        let times = &mut self.step_times;
        times.drift += (drifted - start).as_secs_f64();
        times.smoothing += pass.smoothing;
        times.density += pass.density;
        times.forces += (forced - drifted).as_secs_f64() - pass.smoothing - pass.density;
        times.kick += forced.elapsed().as_secs_f64();
        match bad {
            None => {
                self.courant = Some(courant);
                Ok(())
            }
            Some((i, reason)) => Err(self.instability(i, reason)),
        }
    }
}
