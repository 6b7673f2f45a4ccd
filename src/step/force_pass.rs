//! The force pass of a step: smoothing lengths (from the neighbour finder, or solved
//! with the density, $h = \eta m/\rho$), density and the equation of state
//! ([`super::eos`]), the velocity gradients of the reconstruction, the force loop, then
//! conductivity and the viscosity switch's $\alpha_i$. The one dispatch from the scene's
//! settings to the loops of [`crate::sph::hydro`]: [`with_kernel`] picks the kernel
//! and `force_loop` the pressure form and viscosity scale, so each loop is compiled for
//! one combination.

use std::time::Instant;

use super::kick::{KickOutcome, TileKick};
use super::stability::{Instability, InstabilityReason};
use super::Simulation;
use crate::scene::SmoothingKind;
use crate::sph::dissipation::{
    self, Neighbourhood, Reconstructed, Reconstruction, SwitchInput, ViscositySwitch,
};
use crate::sph::hydro::{
    self, AveragedGradient, ConstantViscosity, ForceInput, ForceOutput, GradH, PairPressure,
    SwitchedViscosity, Then, Viscosity,
};
use crate::sph::kernel::{Kernel, SUPPORT};
use crate::sph::smoothing;

/// Runs `$body` with `$kernel` bound to the kernel `$kind` names, so that each loop is
/// compiled for one kernel.
macro_rules! with_kernel {
    ($kind:expr, $kernel:ident => $body:expr) => {
        match $kind {
            $crate::scene::KernelKind::CubicSpline => {
                let $kernel = &$crate::sph::kernel::CubicSpline;
                $body
            }
            $crate::scene::KernelKind::QuinticSpline => {
                let $kernel = &$crate::sph::kernel::QuinticSpline;
                $body
            }
            $crate::scene::KernelKind::WendlandC2 => {
                let $kernel = &$crate::sph::kernel::WendlandC2;
                $body
            }
            $crate::scene::KernelKind::WendlandC4 => {
                let $kernel = &$crate::sph::kernel::WendlandC4;
                $body
            }
        }
    };
}
pub(super) use with_kernel;

/// The force loop with the viscosity's constant or switched coefficients ($\alpha_i$ of
/// `alpha`), on $v_{ij}$ or, with `reconstruction`, on the velocities reconstructed with
/// the slopes it holds; the outcome of the tiles' closing kick, if `output` asks for it.
#[allow(clippy::too_many_arguments)]
fn force_loop<K: Kernel, G: PairPressure>(
    kernel: &K,
    viscosity: &Viscosity,
    switch: Option<ViscositySwitch>,
    alpha: &[f64],
    reconstruction: Option<(Reconstruction, &[f64])>,
    pressure: &G,
    input: &ForceInput,
    workspace: &mut hydro::ForceWorkspace,
    output: ForceOutput<'_, KickOutcome>,
) -> Option<KickOutcome> {
    /// [`hydro::forces_into`] with the viscosity scale `$scale`, reconstructed or not.
    macro_rules! with_scale {
        ($scale:expr) => {
            match reconstruction {
                None => hydro::forces_into(
                    kernel, viscosity, &$scale, pressure, input, workspace, output,
                ),
                Some((reconstruction, velocity_gradient)) => {
                    let scale = Reconstructed {
                        inner: $scale,
                        velocity_gradient,
                        reconstruction,
                    };
                    hydro::forces_into(
                        kernel, viscosity, &scale, pressure, input, workspace, output,
                    )
                }
            }
        };
    }
    match switch {
        None => with_scale!(ConstantViscosity),
        Some(switch) => with_scale!(SwitchedViscosity {
            alpha,
            half_inverse_alpha_max: 0.5 / switch.alpha_max,
        }),
    }
}

impl Simulation {
    /// Smoothing lengths, density, EOS and forces at the current positions, which the
    /// callers have put in cyclic position order (`from_state` once, `step` after each
    /// drift); with
    /// the viscosity switch, then advances each $\alpha_i$ by `dt` (the step just taken).
    /// With `closing` ($\Delta t/2$), the force tiles also run the step's closing kick
    /// where the scene adds nothing to the rates after the force loop (no
    /// conductivity): then it returns the kick's outcome, and leaves its $v$, $u$ in the
    /// workspace.
    pub(super) fn force_pass(
        &mut self,
        dt: f64,
        closing: Option<f64>,
    ) -> Result<Option<KickOutcome>, Instability> {
        let start = Instant::now();
        let max_smoothing_length = match self.scene.sph.smoothing {
            SmoothingKind::Neighbors => Some(self.smoothing_lengths_from_neighbors()?),
            SmoothingKind::Density => None,
        };
        self.pass_times.smoothing = start.elapsed().as_secs_f64();
        with_kernel!(self.scene.sph.kernel, kernel => {
            self.density_and_forces(kernel, max_smoothing_length, dt, closing)
        })
    }

    /// $h_i$ and their support counts from the neighbour finder; returns the largest
    /// $h_i$, checked against $L/4$.
    pub(super) fn smoothing_lengths_from_neighbors(&mut self) -> Result<f64, Instability> {
        let length = self.scene.length;
        let k = self.scene.sph.neighbors;
        let p = &mut self.particles;
        let max_smoothing_length = self.finder.smoothing_lengths_and_counts_into(
            &p.position,
            &p.id,
            length,
            k,
            &mut p.smoothing_length,
            &mut self.workspace.counts,
        );
        let reach = SUPPORT * max_smoothing_length;
        if reach.is_nan() || reach >= 0.5 * length {
            let slot = p
                .smoothing_length
                .iter()
                .position(|&h| h == max_smoothing_length || h.is_nan())
                .unwrap_or(0);
            let reason = if max_smoothing_length.is_finite() {
                InstabilityReason::SupportTooWide {
                    smoothing_length: max_smoothing_length,
                    half_length: 0.5 * length,
                }
            } else {
                InstabilityReason::SmoothingLengthNotFinite {
                    smoothing_length: max_smoothing_length,
                }
            };
            return Err(self.instability(slot, reason));
        }
        Ok(max_smoothing_length)
    }

    /// Density by summation at the current positions and smoothing lengths, with the
    /// same loop as the force pass's, by the support counts that
    /// [`Simulation::smoothing_lengths_from_neighbors`] left.
    pub(super) fn density<K: Kernel>(&mut self, kernel: &K) {
        let p = &mut self.particles;
        let (x, m, h, length) = (&p.position, &p.mass, &p.smoothing_length, self.scene.length);
        let counts = &self.workspace.counts;
        hydro::density_within_into(kernel, x, m, h, length, counts, &mut p.density);
    }

    /// Density, EOS and forces with one kernel: the kernel is chosen once per pass, and
    /// each loop is compiled for it. With `max_smoothing_length` the $h_i$ are set (from
    /// the neighbour count); without, they are solved with the density
    /// ([`smoothing::solve_into`], starting from the previous step's).
    pub(super) fn density_and_forces<K: Kernel>(
        &mut self,
        kernel: &K,
        max_smoothing_length: Option<f64>,
        dt: f64,
        closing: Option<f64>,
    ) -> Result<Option<KickOutcome>, Instability> {
        let length = self.scene.length;
        let max_smoothing_length_given = max_smoothing_length.is_some();
        // Slots to look at on each side, and the largest h.
        let (slots_per_side, max_smoothing_length) = match max_smoothing_length {
            Some(max_smoothing_length) => {
                let start = Instant::now();
                self.density_equation_of_state_and_check(kernel)?;
                self.pass_times.density = start.elapsed().as_secs_f64();
                (self.scene.sph.neighbors, max_smoothing_length)
            }
            None => {
                let p = &mut self.particles;
                let ws = &mut self.workspace;
                ws.omega.resize(p.len(), 0.0);
                let start = Instant::now();
                let solved = smoothing::solve_into(
                    kernel,
                    self.scene.sph.constraint(),
                    &p.position,
                    &p.mass,
                    length,
                    smoothing::Solved {
                        smoothing_length: &mut p.smoothing_length,
                        density: &mut p.density,
                        omega: &mut ws.omega,
                        counts: &mut ws.counts,
                    },
                );
                match solved {
                    Ok(summary) => {
                        self.smoothing = summary;
                        self.pass_times.smoothing += start.elapsed().as_secs_f64();
                        let start = Instant::now();
                        self.equation_of_state_and_check()?;
                        self.pass_times.density = start.elapsed().as_secs_f64();
                        (summary.slots_per_side, summary.max_smoothing_length)
                    }
                    Err(failure) => {
                        return Err(self.instability(failure.slot, failure.error.into()))
                    }
                }
            }
        };
        if self.reconstruction.is_some() {
            let p = &self.particles;
            let around = Neighbourhood {
                position: &p.position,
                smoothing_length: &p.smoothing_length,
                slots_per_side,
                reach: SUPPORT * max_smoothing_length,
                length,
            };
            dissipation::velocity_gradients_into(
                kernel,
                &around,
                &p.mass,
                &p.velocity,
                &mut self.workspace.velocity_gradient,
            );
        }
        let reconstruction = self
            .reconstruction
            .map(|r| (r, self.workspace.velocity_gradient.as_slice()));
        let views = hydro::force_views(
            &mut self.particles,
            &self.workspace.counts,
            slots_per_side,
            length,
        );
        let (input, mut output, alpha) = (views.input, views.output, views.viscosity_alpha);
        // The closing kick in the tiles, unless conductivity changes du/dt after them.
        let tile_kick = closing
            .filter(|_| self.kick_in_tiles && !self.scene.sph.conductivity)
            .map(|half| TileKick {
                sph: &self.scene.sph,
                half,
                velocity_half: &self.workspace.velocity_half,
                energy_half: &self.workspace.energy_half,
                position: input.position,
                density: input.density,
                pressure: input.pressure,
                smoothing_length: input.smoothing_length,
            });
        if let Some(kick) = &tile_kick {
            output.then = Some(Then {
                finish: kick,
                velocity: &mut self.workspace.velocity_next,
                specific_energy: &mut self.workspace.energy_next,
            });
        }
        let omega = &self.workspace.omega;
        let forces = &mut self.workspace.forces;
        let kicked = if max_smoothing_length_given {
            force_loop(
                kernel,
                &self.viscosity,
                self.switch,
                alpha,
                reconstruction,
                &AveragedGradient,
                &input,
                forces,
                output,
            )
        } else {
            force_loop(
                kernel,
                &self.viscosity,
                self.switch,
                alpha,
                reconstruction,
                &GradH { omega },
                &input,
                forces,
                output,
            )
        };
        let sph = &self.scene.sph;
        if !sph.conductivity && self.switch.is_none() {
            return Ok(kicked);
        }
        let p = &mut self.particles;
        let around = Neighbourhood {
            position: &p.position,
            smoothing_length: &p.smoothing_length,
            slots_per_side,
            reach: SUPPORT * max_smoothing_length,
            length,
        };
        if sph.conductivity {
            let signal = sph.conductivity_signal;
            dissipation::add_conductivity(
                kernel,
                sph.alpha_u,
                signal,
                &around,
                &p.velocity,
                &p.mass,
                &p.density,
                &p.pressure,
                &p.specific_energy,
                &mut p.energy_rate,
            );
        }
        if let Some(switch) = self.switch.filter(|_| dt > 0.0) {
            let state = SwitchInput {
                velocity: &p.velocity,
                acceleration: &p.acceleration,
                mass: &p.mass,
                density: &p.density,
                sound_speed: &p.sound_speed,
                signal_velocity: &p.signal_velocity,
            };
            switch.evolve_into(kernel, &around, &state, dt, &mut p.viscosity_alpha);
        }
        Ok(kicked)
    }
}
