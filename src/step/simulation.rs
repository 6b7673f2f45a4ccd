//! The simulation: the scene, the particle state, the time, and one kick-drift-kick
//! step ([`Simulation::step`]), a partitioned pass ([`super::pass`]) of the opening kick
//! and drift, the force pass and the closing kick with the next Courant step, the slots
//! reordered in between where particles overtook each other.

use std::sync::Mutex;
use std::time::Instant;

use rayon::prelude::*;

use super::pass::{Plan, Report};
use super::stability::{self, particle_time_step, Instability, InstabilityReason, LastGood};
use super::StepTimes;
use crate::gas::IdealGas;
use crate::lanes::{LaneForm, LaneFormError};
use crate::particles::Particles;
use crate::scene::{Scene, SmoothingKind};
use crate::sph::dissipation::{Reconstruction, SwitchRule, ViscositySwitch};
use crate::sph::hydro::{self, Viscosity};
use crate::sph::neighbors::grid::CellGrid;
use crate::sph::neighbors::SupportCounts;
use crate::sph::smoothing;

/// Scratch space owned by the simulation: sized once, reused every step.
#[derive(Debug, Default)]
pub(super) struct Workspace {
    pub(super) velocity_half: Vec<f64>,
    pub(super) energy_half: Vec<f64>,
    /// $v^{n+1}$ and $u^{n+1}$ of the closing kick (the force loop still reads the
    /// predicted $v$ and $u$), swapped into the particles after the step.
    pub(super) velocity_next: Vec<f64>,
    pub(super) energy_next: Vec<f64>,
    pub(super) scratch: Vec<f64>,
    pub(super) scratch_u32: Vec<u32>,
    /// The support counts of the $h_i$, from the neighbour finder or the $h$ solve,
    /// which end the density and force loops' walks.
    pub(super) counts: SupportCounts,
    /// The force loop's per-slot factors: $P_i/\rho_i^2$ (or its grad-h form), $1/h_i$
    /// and the forward extents of the walks.
    pub(super) pressure_term: Vec<f64>,
    pub(super) inverse_smoothing_length: Vec<f64>,
    pub(super) forward_extent: Vec<u32>,
    /// $\Omega_i$ of the grad-h terms (density smoothing only).
    pub(super) omega: Vec<f64>,
    /// $(\partial_x v)_i$ of the reconstructed viscosity (with `reconstruction` only).
    pub(super) velocity_gradient: Vec<f64>,
    /// The switch's sums $G_i$ and, for Cullen & Dehnen, $D_i$ and $A_i$
    /// ([`crate::sph::dissipation::SwitchSums`]; with a switch only).
    pub(super) gradient: Vec<f64>,
    pub(super) gradient_norm: Vec<f64>,
    pub(super) acceleration_gradient: Vec<f64>,
    /// $h_i$ at the start of the step (density smoothing only): the one field of the
    /// last good state that density smoothing cannot recompute from the others, being
    /// the Newton iteration's result from the step before.
    pub(super) last_good_smoothing_length: Vec<f64>,
    /// What each thread found in the current pass.
    pub(super) reports: Vec<Mutex<Report>>,
}

impl Workspace {
    /// Every column sized for `n` slots (those of the options not asked for empty).
    pub(super) fn ensure(
        &mut self,
        n: usize,
        smoothing: SmoothingKind,
        reconstruction: bool,
        switch: Option<ViscositySwitch>,
    ) {
        for buffer in [
            &mut self.velocity_half,
            &mut self.energy_half,
            &mut self.velocity_next,
            &mut self.energy_next,
            &mut self.pressure_term,
            &mut self.inverse_smoothing_length,
        ] {
            buffer.resize(n, 0.0);
        }
        self.counts.resize(n);
        self.forward_extent.resize(n, 0);
        let density = smoothing == SmoothingKind::Density;
        self.omega.resize(if density { n } else { 0 }, 0.0);
        self.velocity_gradient
            .resize(if reconstruction { n } else { 0 }, 0.0);
        let rule = switch.map(|s| s.rule);
        let cullen_dehnen = rule == Some(SwitchRule::CullenDehnen);
        self.gradient
            .resize(if rule.is_some() { n } else { 0 }, 0.0);
        for column in [&mut self.gradient_norm, &mut self.acceleration_gradient] {
            column.resize(if cullen_dehnen { n } else { 0 }, 0.0);
        }
    }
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
    /// What the last force pass's solve of $h = \eta m/\rho$ found (density smoothing
    /// only; zero otherwise).
    pub smoothing: smoothing::Summary,
    pub(super) gas: IdealGas,
    pub(super) viscosity: Viscosity,
    pub(super) switch: Option<ViscositySwitch>,
    pub(super) reconstruction: Option<Reconstruction>,
    pub(super) grid: CellGrid,
    /// The form of the lanes the loops run on ([`LaneForm::chosen`] unless set).
    pub(super) lanes: LaneForm,
    pub(super) workspace: Workspace,
    pub(super) last_good: LastGood,
    /// The Courant step of the state the last [`Simulation::step`] left, from its closing
    /// kick, until [`Simulation::next_time_step`] takes it.
    pub(super) courant: Option<f64>,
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

    /// The form of the lanes the step's loops run on.
    pub fn lane_form(&self) -> LaneForm {
        self.lanes
    }

    /// Runs the steps on the lanes of `form` instead (the results are the same bit for
    /// bit); refused when the processor lacks it.
    pub fn set_lane_form(&mut self, form: LaneForm) -> Result<(), LaneFormError> {
        if !form.is_supported() {
            return Err(LaneFormError::Unsupported(form));
        }
        self.lanes = form;
        Ok(())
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
        // them (same positions, same loops): with density smoothing the kept h solves
        // rho h = eta m at the kept positions, so the solve stops at its first
        // evaluation, with the pass's rho bit for bit.
        if self.scene.sph.smoothing == SmoothingKind::Density {
            let kept = &self.workspace.last_good_smoothing_length;
            self.particles.smoothing_length.clone_from(kept);
        }
        let summary = self.smoothing;
        let plan = Plan {
            drift: None,
            forces: false,
            kick: None,
            switch_dt: 0.0,
        };
        let restored = self.run_pass(plan);
        debug_assert!(restored.is_ok(), "the kept state passed before");
        self.smoothing = summary;
        self.prepare_output();
    }

    /// Advances by one kick-drift-kick step of length `dt`, one partitioned pass on the
    /// current rayon pool (module docs of [`crate::step`]). On an error `particles` holds a partly
    /// computed state (fields the step had not yet written hold stale numbers), and the
    /// state at the start of the step can be put back with
    /// [`Simulation::restore_last_good`].
    pub fn step(&mut self, dt: f64) -> Result<(), Instability> {
        let start = Instant::now();
        self.courant = None;
        if self.scene.sph.smoothing == SmoothingKind::Density {
            self.workspace
                .last_good_smoothing_length
                .clone_from(&self.particles.smoothing_length);
        }
        self.last_good
            .take(&mut self.particles, self.time, self.step);
        self.time += dt;
        self.step += 1;
        let half = 0.5 * dt;
        let plan = Plan {
            drift: Some((half, dt)),
            forces: true,
            kick: Some(half),
            switch_dt: dt,
        };
        let outcome = self.run_pass(plan)?;
        let p = &mut self.particles;
        let ws = &mut self.workspace;
        std::mem::swap(&mut p.velocity, &mut ws.velocity_next);
        std::mem::swap(&mut p.specific_energy, &mut ws.energy_next);
        let end = Instant::now();
        // Thread 0's phase ends split the step's wall time into its parts, which add
        // up to it.
        let t = outcome.times;
        let drifted = outcome.reordered.or(t.drifted).unwrap_or(start).max(start);
        let densities = t.densities.unwrap_or(drifted).max(drifted);
        let kicked = t.kicked.unwrap_or(densities).max(densities);
        let switched = t.switched.unwrap_or(kicked).max(kicked);
        let seconds = |from: Instant, to: Instant| (to - from).as_secs_f64();
        // The parts the chunks interleave: thread 0's own time in them, at most the
        // phase's wall time.
        let phase_2 = seconds(drifted, densities);
        let smoothing = t.smoothing.as_secs_f64().min(phase_2);
        let phase_4 = seconds(densities, kicked);
        let kick = t.kick.as_secs_f64().min(phase_4);
        let times = &mut self.step_times;
        times.drift += seconds(start, drifted);
        times.smoothing += smoothing;
        times.density += phase_2 - smoothing;
        times.forces += phase_4 - kick + seconds(kicked, switched);
        times.kick += kick + seconds(switched, end.max(switched));
        let (bad, courant) = outcome.kick.unwrap_or((None, f64::INFINITY));
        match bad {
            None => {
                self.courant = Some(courant);
                Ok(())
            }
            Some((i, reason)) => Err(self.instability(i, reason)),
        }
    }
}
