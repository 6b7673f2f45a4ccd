//! The gas: the ideal-gas equation of state and a uniform state of the gas, shared by
//! the scene (its initial states), the engine (its pressures and sound speeds) and the
//! exact solution (its wave states). It depends on nothing else here but the lane type
//! its formulas are generic over.
//!
//! $$P = (\gamma - 1)\,\rho\,u, \qquad c = \sqrt{\gamma P / \rho}, \qquad
//! u = \frac{P}{(\gamma - 1)\rho}.$$
//!
//! ```
//! let gas = sph1d::gas::IdealGas { gamma: 1.4 };
//! assert!((gas.pressure(1.0, 2.5) - 1.0).abs() < 1e-15);
//! ```

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::lanes::Real;

/// An ideal gas with adiabatic index $\gamma$.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IdealGas {
    /// Adiabatic index $\gamma > 1$.
    pub gamma: f64,
}

impl IdealGas {
    /// Pressure $P = (\gamma - 1)\rho u$ (of one particle, or of eight lane by lane,
    /// with the same bits).
    #[inline(always)]
    pub fn pressure<R: Real>(&self, density: R, specific_energy: R) -> R {
        R::splat(self.gamma - 1.0) * density * specific_energy
    }

    /// Sound speed $c = \sqrt{\gamma P / \rho}$.
    #[inline(always)]
    pub fn sound_speed<R: Real>(&self, density: R, pressure: R) -> R {
        (R::splat(self.gamma) * pressure / density).sqrt()
    }

    /// Specific internal energy $u = P / ((\gamma - 1)\rho)$.
    #[inline]
    pub fn specific_energy(&self, density: f64, pressure: f64) -> f64 {
        pressure / ((self.gamma - 1.0) * density)
    }

    /// Pressure and sound speed of every particle (a parallel gather).
    pub fn pressure_and_sound_speed_into(
        &self,
        density: &[f64],
        specific_energy: &[f64],
        pressure: &mut [f64],
        sound_speed: &mut [f64],
    ) {
        pressure
            .par_iter_mut()
            .zip(sound_speed.par_iter_mut())
            .zip(density.par_iter().zip(specific_energy.par_iter()))
            .with_min_len(crate::PAR_MIN_LEN)
            .for_each(|((p, c), (&rho, &u))| {
                *p = self.pressure(rho, u);
                *c = self.sound_speed(rho, *p);
            });
    }
}

/// One uniform ideal-gas state: a scene's left or right state, or a state of the exact
/// solution.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidState {
    /// Mass density $\rho$.
    pub density: f64,
    /// Velocity $v$.
    pub velocity: f64,
    /// Pressure $P$.
    pub pressure: f64,
}

impl FluidState {
    /// A state from density, velocity and pressure.
    pub const fn new(density: f64, velocity: f64, pressure: f64) -> Self {
        FluidState {
            density,
            velocity,
            pressure,
        }
    }

    /// Specific internal energy $u = P / ((\gamma - 1)\rho)$.
    pub fn specific_energy(&self, gamma: f64) -> f64 {
        IdealGas { gamma }.specific_energy(self.density, self.pressure)
    }

    /// Sound speed $c = \sqrt{\gamma P / \rho}$.
    pub fn sound_speed(&self, gamma: f64) -> f64 {
        IdealGas { gamma }.sound_speed(self.density, self.pressure)
    }

    /// The same state seen in the mirrored frame $x \to -x$.
    pub fn mirrored(self) -> Self {
        Self::new(self.density, -self.velocity, self.pressure)
    }
}
