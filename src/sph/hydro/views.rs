//! What the force loop reads and writes, and the viscosity settings it applies.

use crate::lanes::Real;
use crate::particles::Particles;
use crate::sph::neighbors::SupportCounts;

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
    /// The support counts of the smoothing lengths
    /// ([`crate::sph::neighbors::SupportCounts`]): each slot's walk ends at the last
    /// slot it can interact with.
    pub counts: &'a SupportCounts,
    /// Domain length $L$.
    pub length: f64,
}

/// What the force loop writes, one entry per slot; `O` is what its tile work finds
/// ([`TileFinish::Outcome`]).
pub struct ForceOutput<'a, O = ()> {
    /// $dv_i/dt$.
    pub acceleration: &'a mut [f64],
    /// $du_i/dt$.
    pub energy_rate: &'a mut [f64],
    /// Largest signal velocity over the particle's pairs.
    pub signal_velocity: &'a mut [f64],
    /// Work to do on each tile's slots as soon as their terms are final, and the two
    /// buffers it writes (the integrator's closing kick: [`TileFinish`]).
    pub then: Option<Then<'a, O>>,
}

impl<O> std::fmt::Debug for ForceOutput<'_, O> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ForceOutput")
            .field("slots", &self.acceleration.len())
            .field("then", &self.then.is_some())
            .finish()
    }
}

/// What a force pass does with each tile of slots once their terms are final, on the
/// thread that computed them: the integrator's closing kick, which so needs no pass of
/// its own. It must not change anything the force loop reads. Each tile returns what it
/// found, and the force loop returns the tiles' outcomes combined (a map and a reduce:
/// no state is shared between tiles).
pub trait TileFinish: Sync {
    /// What one tile's work finds.
    type Outcome: Send;

    /// The slots `first .. first + tile.acceleration.len()`, with their terms and their
    /// entries of [`Then`]'s buffers.
    fn finish(&self, first: usize, tile: FinishedTile<'_>) -> Self::Outcome;

    /// The outcome of two sets of tiles. It must not depend on how the tiles are
    /// grouped (associative and commutative), so that the result is the same for any
    /// thread count.
    fn combine(&self, a: Self::Outcome, b: Self::Outcome) -> Self::Outcome;
}

/// A tile's final terms, and its entries of the buffers its [`TileFinish`] writes.
pub struct FinishedTile<'a> {
    /// $dv_i/dt$ of the tile's slots.
    pub acceleration: &'a [f64],
    /// $du_i/dt$.
    pub energy_rate: &'a [f64],
    /// Largest signal velocities.
    pub signal_velocity: &'a [f64],
    /// The tile's entries of [`Then::velocity`].
    pub velocity: &'a mut [f64],
    /// The tile's entries of [`Then::specific_energy`].
    pub specific_energy: &'a mut [f64],
}

/// The work of [`TileFinish`] and the buffers it writes, one entry per slot: not the
/// particles' own velocities and energies, which the force loop reads.
pub struct Then<'a, O> {
    /// What to do with each finished tile.
    pub finish: &'a dyn TileFinish<Outcome = O>,
    /// A buffer of one entry per slot (the kick's $v^{n+1}$).
    pub velocity: &'a mut [f64],
    /// Another (the kick's $u^{n+1}$).
    pub specific_energy: &'a mut [f64],
}

/// The force loop's views of a particle state: what it reads, what it writes, and the
/// switch's $\alpha_i$ (empty without a switch), borrowed at once from one
/// [`Particles`].
#[derive(Debug)]
pub struct ForceViews<'a, O = ()> {
    /// What the force loop reads.
    pub input: ForceInput<'a>,
    /// What it writes.
    pub output: ForceOutput<'a, O>,
    /// $\alpha_i$ of the viscosity switch.
    pub viscosity_alpha: &'a [f64],
}

/// The views of `particles` for a force pass looking `slots_per_side` slots each way on
/// a tube of length `length`, with the support counts `counts` of its smoothing lengths.
pub fn force_views<'a, O>(
    particles: &'a mut Particles,
    counts: &'a SupportCounts,
    slots_per_side: usize,
    length: f64,
) -> ForceViews<'a, O> {
    let p = particles;
    ForceViews {
        input: ForceInput {
            position: &p.position,
            velocity: &p.velocity,
            mass: &p.mass,
            density: &p.density,
            pressure: &p.pressure,
            sound_speed: &p.sound_speed,
            smoothing_length: &p.smoothing_length,
            slots_per_side,
            counts,
            length,
        },
        output: ForceOutput {
            acceleration: &mut p.acceleration,
            energy_rate: &mut p.energy_rate,
            signal_velocity: &mut p.signal_velocity,
            then: None,
        },
        viscosity_alpha: &p.viscosity_alpha,
    }
}
