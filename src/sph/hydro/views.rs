//! What the force loop reads and writes, as column slices, and the viscosity settings
//! it applies.

use crate::lanes::Real;

/// Monaghan (1992) artificial viscosity settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Viscosity {
    /// Linear coefficient $\alpha$.
    pub alpha: f64,
    /// Quadratic coefficient $\beta$.
    pub beta: f64,
    /// Softening $\epsilon$ of $\mu_{ij}$.
    pub epsilon: f64,
}

impl Viscosity {
    /// $\Pi_{ij}$ for a pair with $v_{ij} x_{ij}$ = `approach` (negative when
    /// approaching), separation `r`, and mean smoothing length, sound speed and density.
    /// Generic over [`Real`], so that the force loop evaluates it on one pair or on a
    /// chunk of eight.
    #[inline(always)]
    pub fn pi<R: Real>(&self, approach: R, r: R, h_mean: R, c_mean: R, rho_mean: R) -> R {
        // Receding pairs feel no viscosity: skip the division when none approaches.
        let receding = approach.ge(R::splat(0.0));
        if R::all(receding) {
            return R::splat(0.0);
        }
        // mu (beta mu - alpha c) / rho with mu = h a / D, over one division.
        let softened = r * r + R::splat(self.epsilon) * h_mean * h_mean;
        let ha = h_mean * approach;
        let pi = ha * (R::splat(self.beta) * ha - R::splat(self.alpha) * c_mean * softened)
            / (softened * softened * rho_mean);
        R::select(receding, R::splat(0.0), pi)
    }
}

/// The state the force loop reads.
#[derive(Clone, Copy, Debug)]
pub struct ForceInput<'a> {
    /// Positions, in cyclic order.
    pub position: &'a [f64],
    /// Velocities.
    pub velocity: &'a [f64],
    /// Specific energies (read only with conductivity).
    pub specific_energy: &'a [f64],
    /// Masses.
    pub mass: &'a [f64],
    /// Densities.
    pub density: &'a [f64],
    /// Pressures.
    pub pressure: &'a [f64],
    /// Sound speeds.
    pub sound_speed: &'a [f64],
    /// Smoothing lengths.
    pub smoothing_length: &'a [f64],
    /// The most slots between two particles that interact (how far forward a slot looks
    /// for partners): the neighbour count $k$ that set the smoothing lengths, or the most
    /// slots any support spans on one side
    /// ([`crate::sph::smoothing::Summary::slots_per_side`]).
    pub slots_per_side: usize,
    /// Domain length $L$.
    pub length: f64,
}

/// What the force loop writes, one entry per slot of the slots it sums.
#[derive(Debug)]
pub struct ForceOutput<'a> {
    /// $dv_i/dt$.
    pub acceleration: &'a mut [f64],
    /// $du_i/dt$.
    pub energy_rate: &'a mut [f64],
    /// Largest signal velocity over the particle's pairs.
    pub signal_velocity: &'a mut [f64],
    /// $G_i$ of the velocity gradient, with [`super::GradientSums::Numerator`] or
    /// [`super::GradientSums::WithNorm`] (empty otherwise).
    pub gradient: &'a mut [f64],
    /// $D_i$ of the velocity gradient, with [`super::GradientSums::WithNorm`] (empty
    /// otherwise).
    pub gradient_norm: &'a mut [f64],
}
