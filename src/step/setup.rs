//! A simulation set up from a scene: the initial conditions and the first force pass,
//! or a complete stored state resumed as it is; the scene's settings become the
//! engine's types here, in one place (the viscosity switch, the reconstruction, the
//! lanes, the gas; the conductivity's signal is the engine's own type in the scene).

use super::pass::Plan;
use super::simulation::Workspace;
use super::stability::{Instability, LastGood};
use super::{Simulation, StepTimes};
use crate::gas::IdealGas;
use crate::lanes::LaneForm;
use crate::particles::Particles;
use crate::scene::{ReconstructionKind, Scene, SphSettings, ViscosityKind};
use crate::sph::dissipation::{Reconstruction, SlopeLimiter, SwitchRule, ViscositySwitch};
use crate::sph::hydro::Viscosity;
use crate::sph::neighbors::grid::{cyclic_descents, CellGrid};
use crate::sph::smoothing;

/// The viscosity switch the settings ask for, if any.
impl From<&SphSettings> for Option<ViscositySwitch> {
    fn from(sph: &SphSettings) -> Self {
        let rule = match sph.viscosity {
            ViscosityKind::Constant => return None,
            ViscosityKind::MorrisMonaghan => SwitchRule::MorrisMonaghan,
            ViscosityKind::CullenDehnen => SwitchRule::CullenDehnen,
        };
        Some(ViscositySwitch {
            rule,
            alpha_min: sph.alpha_min,
            alpha_max: sph.alpha_max,
            decay: sph.alpha_decay,
        })
    }
}

/// The reconstruction of the viscosity's velocities the settings ask for, if any.
impl From<&SphSettings> for Option<Reconstruction> {
    fn from(sph: &SphSettings) -> Self {
        let limiter = match sph.reconstruction {
            ReconstructionKind::None => return None,
            ReconstructionKind::VanLeer => SlopeLimiter::VanLeer,
            ReconstructionKind::Minmod => SlopeLimiter::Minmod,
        };
        Some(Reconstruction {
            limiter,
            eta_crit: sph.reconstruction_eta_crit,
            eta_fold: sph.reconstruction_eta_fold,
        })
    }
}

impl Simulation {
    /// Sets up the scene's initial conditions and the first force pass.
    pub fn new(scene: &Scene) -> Result<Simulation, Instability> {
        let particles = Particles::from_scene(scene);
        Simulation::from_state(scene, particles, 0.0, 0)
    }

    /// Starts from positions, velocities, energies and masses at `time` after `step`
    /// steps; densities and forces are computed from them.
    pub fn from_state(
        scene: &Scene,
        particles: Particles,
        time: f64,
        step: u64,
    ) -> Result<Simulation, Instability> {
        let mut simulation = Simulation::resume(scene, particles, time, step);
        let p = &mut simulation.particles;
        if cyclic_descents(&p.position, &p.id) > 1 {
            let order = simulation
                .grid
                .position_order(&p.position, &p.id, scene.length);
            p.permute(
                order,
                &mut simulation.workspace.scratch,
                &mut simulation.workspace.scratch_u32,
            );
            simulation.reorders += 1;
        }
        let plan = Plan {
            drift: None,
            forces: true,
            kick: None,
            switch_dt: 0.0,
        };
        simulation.run_pass(plan)?;
        simulation.prepare_output();
        Ok(simulation)
    }

    /// Continues from a complete state (a snapshot written by this code) as it is: the
    /// stored forces and signal velocities are those the next step uses, so the run
    /// goes on exactly as if it had never stopped.
    pub fn resume(scene: &Scene, particles: Particles, time: f64, step: u64) -> Simulation {
        let n = particles.len();
        let sph = &scene.sph;
        let switch = Option::<ViscositySwitch>::from(sph);
        let reconstruction = Option::<Reconstruction>::from(sph);
        let mut particles = particles;
        match switch {
            Some(switch) if particles.viscosity_alpha.len() != n => {
                particles.viscosity_alpha = vec![switch.alpha_max; n];
            }
            Some(_) => {}
            None => particles.viscosity_alpha.clear(),
        }
        let mut simulation = Simulation {
            scene: scene.clone(),
            particles,
            time,
            step,
            reorders: 0,
            smoothing: smoothing::Summary::default(),
            gas: IdealGas { gamma: scene.gamma },
            viscosity: Viscosity {
                alpha: switch.map_or(sph.alpha, |s| s.alpha_max),
                beta: sph.beta,
                epsilon: sph.epsilon,
            },
            switch,
            reconstruction,
            grid: CellGrid::default(),
            lanes: LaneForm::chosen(),
            workspace: Workspace::default(),
            last_good: LastGood::default(),
            courant: None,
            step_times: StepTimes::default(),
        };
        let ws = &mut simulation.workspace;
        ws.ensure(n, sph.smoothing, reconstruction.is_some(), switch);
        ws.scratch.resize(n, 0.0);
        ws.scratch_u32.resize(n, 0);
        simulation
    }
}
