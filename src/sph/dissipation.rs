//! Optional dissipation switches: a time-dependent viscosity coefficient per particle
//! and artificial conductivity. Each is computed only when the scene asks for it.
//!
//! **Viscosity switches.** Each particle carries its own
//! $\alpha_i \in [\alpha_{\min}, \alpha_{\max}]$, starting at $\alpha_{\max}$. The pair
//! $(i, j)$ uses $\Pi_{ij}$ of [`crate::sph::hydro::Viscosity`] with $\alpha = \alpha_{\max}$
//! scaled by $\bar\alpha_{ij}/\alpha_{\max}$, $\bar\alpha_{ij} = (\alpha_i + \alpha_j)/2$,
//! so the quadratic term keeps the scene's ratio $\beta/\alpha_{\max}$. After each step's
//! force pass, $\alpha_i$ is advanced by that step's $\Delta t$ by one of two rules.
//!
//! *Morris & Monaghan (1997)*: raised by compression, decaying elsewhere,
//! $$\frac{d\alpha_i}{dt} = -\frac{\alpha_i - \alpha_{\min}}{\tau_i} +
//! S_i\,(\alpha_{\max} - \alpha_i), \qquad \tau_i = \frac{h_i}{\ell c_i}, \qquad
//! S_i = \max(-(\nabla\cdot v)_i, 0),$$
//! with the SPH divergence
//! $(\nabla\cdot v)_i = -\frac{1}{\rho_i}\sum_j m_j v_{ij}\,\partial_r W(r_{ij}, h_i)\,
//! x_{ij}/r_{ij}$. With the rates frozen over a step, the update
//! $$\alpha_i^{n+1} = \frac{\alpha_i^n + \Delta t\,(\alpha_{\min}/\tau_i + S_i\alpha_{\max})}
//! {1 + \Delta t\,(1/\tau_i + S_i)}$$
//! is the backward-Euler step of this linear equation: stable for any $\Delta t$ and
//! never leaving $[\alpha_{\min}, \alpha_{\max}]$.
//!
//! *Cullen & Dehnen (2010)*: driven by the rate of change of the velocity divergence,
//! which tells a forming shock ($\dot{(\nabla\cdot v)} \ll 0$) from a steady compression.
//! In 1D, $d(\partial_x v)/dt = \partial_x a - (\partial_x v)^2$ exactly, and both
//! gradients come from the estimate that is exact for linear fields (their matrix
//! $\mathbf D_i$ is a scalar in 1D),
//! $$(\partial_x f)_i = \frac{\sum_j m_j f_{ij}\,\partial_r W(r_{ij}, h_i)\,x_{ij}/r_{ij}}
//! {\sum_j m_j\,\partial_r W(r_{ij}, h_i)\,r_{ij}}, \qquad f = v, a,$$
//! with $a$ the accelerations of the same force pass, so the rate needs no divergence
//! of the previous step: the switch's whole state is $\alpha_i$. Then
//! $$A_i = \xi_i \max(-\dot{(\nabla\cdot v)}_i, 0), \qquad
//! \alpha_{{\rm loc},i} = \alpha_{\max}\frac{H_i^2 A_i}{v_{{\rm sig},i}^2 + H_i^2 A_i},$$
//! $$\alpha_i^{n+1} = \begin{cases} \alpha_{{\rm loc},i} & \alpha_i^n < \alpha_{{\rm loc},i} \\
//! \alpha_{{\rm loc},i} + (\alpha_i^n - \alpha_{{\rm loc},i})\,e^{-\Delta t/\tau_i} &
//! \text{otherwise,} \end{cases}$$
//! clamped to $[\alpha_{\min}, \alpha_{\max}]$. Cullen & Dehnen's "$h$" is the radius of
//! the kernel's support, here $H_i = 2h_i$, so it is $H_i$ in $\alpha_{\rm loc}$. The decay
//! time is the same $\tau_i = h_i/(\ell c_i)$ as above: theirs is
//! $H_i/(2\ell v_{{\rm sig},i}) = h_i/(\ell v_{{\rm sig},i})$, and away from compression,
//! where the decay acts, $v_{\rm sig} \approx c$; so one key $\ell$ keeps one meaning.
//! $v_{{\rm sig},i}$ is half the force loop's signal velocity,
//! $\max_j(\bar c_{ij} - \tfrac32\min(0, v_{ij}x_{ij}/r_{ij}))$ and at least $c_i$
//! ([`crate::sph::hydro`]), so the formula lives in one place.
//! The limiter: Cullen & Dehnen's
//! $\xi_i = |2(1 - R_i)^4 (\nabla\cdot v)_i|^2 / (|2(1 - R_i)^4 (\nabla\cdot v)_i|^2 +
//! {\rm tr}(\mathbf S_i \mathbf S_i^{\rm T}))$ weighs compression against shear, with
//! $\mathbf S_i$ the traceless symmetric part of $\nabla v$. In 1D that part is
//! $\partial_x v - \nabla\cdot v = 0$ (and there is no vorticity, so a Balsara factor is 1
//! too): $\xi_i = 1$ wherever the numerator is non-zero, and $\xi_i = 1$ is also its limit
//! where it vanishes, so $\xi_i = 1$ is used and $R_i$ is not computed. Expansion cannot
//! raise $\alpha$ much: a rarefaction fan's $-\dot{(\nabla\cdot v)} \sim 1/t^2$ gives
//! $H^2A/c^2 \sim (H/ct)^2 \ll 1$, while a shock's is $\sim c^2/H^2$.
//!
//! **Artificial conductivity** (Price 2008), added to the energy equation:
//! $$\Big(\frac{du_i}{dt}\Big)_{\rm cond} = \sum_j \frac{m_j}{\bar\rho_{ij}}\,
//! \tfrac12\alpha_u v^u_{ij}\,(u_i - u_j)\,\partial_r \bar W_{ij}, \qquad
//! v^u_{ij} = \sqrt{|P_i - P_j|/\bar\rho_{ij}},$$
//! with $\partial_r \bar W_{ij}$ the kernel derivative averaged over $h_i$ and $h_j$
//! ($\le 0$, so heat flows from high to low $u$). With `conductivity_signal =
//! "velocity"` the signal is that of approaching pairs instead,
//! $v^u_{ij} = \max(0, -v_{ij}x_{ij}/r_{ij})$ (after Wadsley, Veeravalli & Couchman
//! 2008): zero at a contact that moves as one and in expansions, so the term acts only
//! where the flow converges. The term is antisymmetric in
//! $(i, j)$ once multiplied by $m_i$, so it conserves total energy pair by pair.
//!
//! **Reconstructed viscosity** (Frontiere, Raskin & Owen 2017; Rosswog 2020). With
//! `reconstruction` set, $\Pi_{ij}$ is evaluated not on $v_{ij} = v_i - v_j$ but on the
//! velocities of the two particles extrapolated to the pair's midpoint,
//! $$\tilde v_i = v_i - \tfrac12 \sigma_{ij} x_{ij}, \qquad
//! \tilde v_j = v_j + \tfrac12 \sigma_{ij} x_{ij}, \qquad
//! \tilde v_{ij} = v_{ij} - \sigma_{ij} x_{ij},$$
//! both with one limited slope $\sigma_{ij}$ of the pair from the particles' gradients
//! $s_i = (\partial_x v)_i$ (the linear-exact estimate above, computed from the force
//! pass's velocities in a pass before it):
//! $$\sigma_{ij} = \Phi_{ij}\,\tfrac12(s_i + s_j), \qquad
//! \Phi_{ij} = \max\Big[0, \min\Big(1, \frac{4A_{ij}}{(1 + A_{ij})^2}\Big)\Big],
//! \qquad A_{ij} = \frac{s_i}{s_j}$$
//! for van Leer's limiter in the form of both papers (in 1D the projections on $x_{ij}$
//! cancel in $A_{ij}$). Since $4A/(1+A)^2 \le 1$, this is van Leer's harmonic mean,
//! $\sigma_{ij} = 2 s_i s_j/(s_i + s_j)$ for $s_i s_j > 0$ and 0 otherwise, which is how
//! it is evaluated; `minmod` uses $\sigma_{ij} = \mathrm{sign}(s_i)\min(|s_i|, |s_j|)$
//! for $s_i s_j > 0$, else 0. Where the velocity is linear ($s_i = s_j = s$, $v_{ij} = s
//! x_{ij}$), $\tilde v_{ij} = 0$ and the viscosity vanishes; where the slopes differ
//! (the edges of a shock) $\sigma_{ij}$ leans to the smaller and part of $v_{ij}$
//! remains, and where they differ in sign (an extremum, particle noise) $\sigma_{ij} = 0$
//! and $\Pi_{ij}$ is the usual one.
//! Rosswog's (2020) factor (`reconstruction_eta_crit` $= \eta_c > 0$) switches the
//! reconstruction off for pairs closer than $\eta_c$ smoothing lengths, so that
//! particles that come too close feel the full viscosity:
//! $\Phi_{ij} \to \Phi_{ij}\,e^{-[(\eta_{ij} - \eta_c)/\eta_f]^2}$ for
//! $\eta_{ij} = \min(r_{ij}/h_i, r_{ij}/h_j) < \eta_c$, with $\eta_f$ =
//! `reconstruction_eta_fold`. $\sigma_{ij}$ is symmetric in $(i, j)$, so $\tilde
//! v_{ij}$, and with it $\Pi_{ij}$, is antisymmetric and symmetric as before:
//! momentum is conserved pair by pair; the energy equation keeps $\tfrac12 \Pi_{ij}
//! v_{ij}$ with the true $v_{ij}$, so the pair's heating is still exactly its work.
//!
//! All loops are parallel gathers over the slots within $k$ places and $2h_{\max}$ of
//! slot $i$, summing in a fixed order: bitwise identical on any thread count.

mod switch;

pub use switch::{acceleration_gradient_sums_of, SwitchSums};

use rayon::prelude::*;

use crate::lanes::{Real, SlotIndex};
use crate::scheme::ConductivitySignal;
use crate::sph::hydro::{PairGeometry, PairViscosityScale};
use crate::sph::kernel::{Kernel, SUPPORT};
use crate::sph::neighbors::{periodic_separation, ring_slot};

/// The slope limiter of the reconstruction (module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SlopeLimiter {
    /// Van Leer: the harmonic mean $2 s_i s_j/(s_i + s_j)$ of slopes of one sign.
    VanLeer,
    /// Minmod: the smaller slope of slopes of one sign.
    Minmod,
}

/// Settings of the reconstructed viscosity (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reconstruction {
    /// The limiter.
    pub limiter: SlopeLimiter,
    /// $\eta_c$ of Rosswog's factor; 0 turns it off.
    pub eta_crit: f64,
    /// $\eta_f$ of Rosswog's factor.
    pub eta_fold: f64,
}

/// $e^{-z^2}$ in lanes ([`Real`] has no `exp`): $e^{-y}$ with $y = \min(z^2, 40)$ as
/// $(e^{-y/256})^{256}$, the inner one by its Taylor series to $y^8$ (relative error below
/// $10^{-10}$ after the eight squarings), the same on one lane and eight.
#[inline(always)]
pub fn gaussian<R: Real>(z: R) -> R {
    let y = (z * z).min(R::splat(40.0)) * R::splat(1.0 / 256.0);
    let one = R::splat(1.0);
    let mut e = one - y * R::splat(1.0 / 8.0);
    for d in [7.0, 6.0, 5.0, 4.0, 3.0, 2.0, 1.0] {
        e = one - y * e * R::splat(1.0 / d);
    }
    for _ in 0..8 {
        e = e * e;
    }
    e
}

impl Reconstruction {
    /// The pair's limited slope $\sigma_{ij}$ from the two particles' slopes: symmetric
    /// in $(i, j)$, 0 unless both have the same sign.
    #[inline(always)]
    pub fn pair_slope<R: Real>(&self, slope_i: R, slope_j: R, pair: &PairGeometry<R>) -> R {
        let zero = R::splat(0.0);
        let product = slope_i * slope_j;
        let limited = match self.limiter {
            SlopeLimiter::VanLeer => R::splat(2.0) * product / (slope_i + slope_j),
            SlopeLimiter::Minmod => slope_i.abs().min(slope_j.abs()).copysign(slope_i),
        };
        let limited = R::select(product.gt(zero), limited, zero);
        if self.eta_crit > 0.0 {
            let eta = pair.r / pair.h_i.max(pair.h_j);
            let close = eta.lt(R::splat(self.eta_crit));
            let z = (eta - R::splat(self.eta_crit)) * R::splat(1.0 / self.eta_fold);
            R::select(close, limited * gaussian(z), limited)
        } else {
            limited
        }
    }
}

/// $\Pi_{ij}$ on the reconstructed $\tilde v_{ij}$, with the coefficients of `inner`
/// (constant or switched).
#[derive(Clone, Copy, Debug)]
pub struct Reconstructed<'a, S> {
    /// The coefficients' scale.
    pub inner: S,
    /// $(\partial_x v)_i$ of every slot ([`velocity_gradients_into`]).
    pub velocity_gradient: &'a [f64],
    /// The limiter and Rosswog's factor.
    pub reconstruction: Reconstruction,
}

impl<S: PairViscosityScale> PairViscosityScale for Reconstructed<'_, S> {
    #[inline(always)]
    fn scale<R: Real, I: SlotIndex>(&self, i: I, j: usize) -> R {
        self.inner.scale(i, j)
    }

    #[inline(always)]
    fn viscous_velocity_difference<R: Real, I: SlotIndex>(
        &self,
        i: I,
        j: usize,
        vij: R,
        pair: &PairGeometry<R>,
    ) -> R {
        let slope = self.reconstruction.pair_slope(
            i.value_in::<R>(self.velocity_gradient),
            R::load_from(self.velocity_gradient, j),
            pair,
        );
        vij - slope * pair.dx
    }
}

/// Which rule evolves the per-particle $\alpha_i$.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SwitchRule {
    /// Morris & Monaghan (1997): source $\max(-\nabla\cdot v, 0)$, backward Euler.
    MorrisMonaghan,
    /// Cullen & Dehnen (2010): $\alpha_{\rm loc}$ from $\dot{(\nabla\cdot v)}$, jump up or
    /// decay.
    CullenDehnen,
}

/// Settings of a viscosity switch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViscositySwitch {
    /// The rule.
    pub rule: SwitchRule,
    /// Floor $\alpha_{\min}$.
    pub alpha_min: f64,
    /// Ceiling $\alpha_{\max}$.
    pub alpha_max: f64,
    /// $\ell$ in the decay time $\tau = h/(\ell c)$.
    pub decay: f64,
}

/// The neighbourhood shared by both loops: slots in cyclic position order, at most
/// `side` places each way, and pairs closer than `reach`.
#[derive(Clone, Copy, Debug)]
pub struct Neighbourhood<'a> {
    /// Positions, in cyclic order.
    pub position: &'a [f64],
    /// Smoothing lengths.
    pub smoothing_length: &'a [f64],
    /// Slots to look at on each side (the force loop's
    /// [`crate::sph::hydro::ForceInput::slots_per_side`]).
    pub slots_per_side: usize,
    /// $2 h_{\max}$.
    pub reach: f64,
    /// Domain length $L$.
    pub length: f64,
}

impl Neighbourhood<'_> {
    /// Calls `pair(j, dx, r)` for every other slot within reach of slot `i`, nearest
    /// first on the right, then on the left.
    #[inline(always)]
    fn for_each_pair(&self, i: usize, mut pair: impl FnMut(usize, f64, f64)) {
        let n = self.position.len();
        let side = self.slots_per_side.min((n - 1) / 2);
        let x = self.position[i];
        for forward in [true, false] {
            let mut j = i;
            for _ in 0..side {
                j = ring_slot(n, j, 1, forward);
                let dx = periodic_separation(x, self.position[j], self.length);
                let r = dx.abs();
                if r >= self.reach {
                    break;
                }
                if r > 0.0 {
                    pair(j, dx, r);
                }
            }
        }
    }
}

/// The state a switch reads: that of the force pass just done.
#[derive(Clone, Copy, Debug)]
pub struct SwitchInput<'a> {
    /// Velocities.
    pub velocity: &'a [f64],
    /// Accelerations of the force pass.
    pub acceleration: &'a [f64],
    /// Masses.
    pub mass: &'a [f64],
    /// Densities.
    pub density: &'a [f64],
    /// Sound speeds.
    pub sound_speed: &'a [f64],
    /// The force loop's signal velocities.
    pub signal_velocity: &'a [f64],
}

/// The Morris & Monaghan switch's input: the SPH velocity divergence of slot `i`,
/// $(\nabla\cdot v)_i = -\frac{1}{\rho_i}\sum_j m_j v_{ij}\,\partial_r W(r_{ij}, h_i)\,
/// x_{ij}/r_{ij}$.
#[inline(always)]
pub fn velocity_divergence<K: Kernel>(
    kernel: &K,
    around: &Neighbourhood,
    state: &SwitchInput,
    i: usize,
) -> f64 {
    let (velocity, mass) = (state.velocity, state.mass);
    let h = around.smoothing_length[i];
    let v = velocity[i];
    let inverse_h = 1.0 / h;
    let mut sum = 0.0;
    around.for_each_pair(i, |j, dx, r| {
        let dw = kernel.derivative_at(r, h, inverse_h);
        sum += mass[j] * (v - velocity[j]) * dw * dx / r;
    });
    -sum / state.density[i]
}

/// The linear-exact gradient estimate of the module docs,
/// $(\partial_x f)_i = \sum_j m_j f_{ij}\,\partial_r W(r_{ij}, h_i)\,x_{ij}/r_{ij} \big/
/// \sum_j m_j\,\partial_r W(r_{ij}, h_i)\,r_{ij}$, of each of the `F` fields at slot `i`,
/// in one walk over its pairs; 0 when no neighbour lies inside the support. The one place
/// of this formula: the Cullen & Dehnen switch and the reconstruction both use it.
#[inline(always)]
pub fn linear_gradients<K: Kernel, const F: usize>(
    kernel: &K,
    around: &Neighbourhood,
    mass: &[f64],
    fields: [&[f64]; F],
    i: usize,
) -> [f64; F] {
    let h = around.smoothing_length[i];
    let own = fields.map(|field| field[i]);
    // Sums of m_j W'(r_ij, h_i) times r_ij, and times f_ij x_ij / r_ij for each field.
    let mut norm = 0.0;
    let mut sums = [0.0; F];
    let inverse_h = 1.0 / h;
    around.for_each_pair(i, |j, dx, r| {
        let weight = mass[j] * kernel.derivative_at(r, h, inverse_h);
        norm += weight * r;
        let along = weight * dx / r;
        for f in 0..F {
            sums[f] += (own[f] - fields[f][j]) * along;
        }
    });
    // norm < 0 unless no neighbour lies inside the support.
    if norm < 0.0 {
        sums.map(|sum| sum / norm)
    } else {
        [0.0; F]
    }
}

/// The Cullen & Dehnen switch's input: $\dot{(\nabla\cdot v)}_i = (\partial_x a)_i -
/// (\partial_x v)_i^2$ of slot `i`, both gradients from the linear-exact estimate
/// ([`linear_gradients`]); 0 when no neighbour lies inside the support.
#[inline(always)]
pub fn divergence_rate<K: Kernel>(
    kernel: &K,
    around: &Neighbourhood,
    state: &SwitchInput,
    i: usize,
) -> f64 {
    let [velocity_gradient, acceleration_gradient] = linear_gradients(
        kernel,
        around,
        state.mass,
        [state.velocity, state.acceleration],
        i,
    );
    acceleration_gradient - velocity_gradient * velocity_gradient
}

impl ViscositySwitch {
    /// Advances every $\alpha_i$ by `dt` with the scene's rule, from the state of the
    /// force pass just done.
    pub fn evolve_into<K: Kernel>(
        &self,
        kernel: &K,
        around: &Neighbourhood,
        state: &SwitchInput,
        dt: f64,
        alpha: &mut [f64],
    ) {
        let block = crate::PAR_MIN_LEN;
        alpha
            .par_chunks_mut(block)
            .enumerate()
            .for_each(|(b, alpha)| self.evolve_of(kernel, around, state, dt, b * block, alpha));
    }

    /// [`ViscositySwitch::evolve_into`] of the slots `first .. first + alpha.len()`,
    /// whose $\alpha_i$ are `alpha`.
    #[inline(always)]
    pub fn evolve_of<K: Kernel>(
        &self,
        kernel: &K,
        around: &Neighbourhood,
        state: &SwitchInput,
        dt: f64,
        first: usize,
        alpha: &mut [f64],
    ) {
        let decay = self.decay;
        match self.rule {
            // The backward-Euler step.
            SwitchRule::MorrisMonaghan => {
                for (s, a) in alpha.iter_mut().enumerate() {
                    let i = first + s;
                    let h = around.smoothing_length[i];
                    let divergence = velocity_divergence(kernel, around, state, i);
                    let inverse_tau = decay * state.sound_speed[i] / h;
                    *a = self.morris_monaghan_step(*a, dt, divergence, inverse_tau);
                }
            }
            // alpha_loc from the rate of change of the divergence, a jump up to it or an
            // exponential decay towards it.
            SwitchRule::CullenDehnen => {
                for (s, a) in alpha.iter_mut().enumerate() {
                    let i = first + s;
                    let h = around.smoothing_length[i];
                    let rate = divergence_rate(kernel, around, state, i);
                    let signal = state.signal_velocity[i];
                    let inverse_tau = decay * state.sound_speed[i] / h;
                    *a = self.cullen_dehnen_step(*a, dt, (rate, signal, h), inverse_tau);
                }
            }
        }
    }

    /// Morris & Monaghan's backward-Euler step of $\alpha$ by `dt`, from the velocity
    /// divergence and $1/\tau = \ell c/h$: the one place of the formula.
    #[inline(always)]
    pub(crate) fn morris_monaghan_step(
        &self,
        alpha: f64,
        dt: f64,
        divergence: f64,
        inverse_tau: f64,
    ) -> f64 {
        let (alpha_min, alpha_max) = (self.alpha_min, self.alpha_max);
        let source = (-divergence).max(0.0);
        (alpha + dt * (alpha_min * inverse_tau + source * alpha_max))
            / (1.0 + dt * (inverse_tau + source))
    }

    /// Cullen & Dehnen's step of $\alpha$ by `dt`, from the rate of change of the
    /// divergence, the signal velocity and $h$ (`(rate, signal, h)`) and $1/\tau$:
    /// $\alpha_\text{loc}$, a jump up to it or an exponential decay towards it, within
    /// [`alpha_min`, `alpha_max`]. The one place of the formula.
    #[inline(always)]
    pub(crate) fn cullen_dehnen_step(
        &self,
        alpha: f64,
        dt: f64,
        (rate, signal_velocity, h): (f64, f64, f64),
        inverse_tau: f64,
    ) -> f64 {
        let (alpha_min, alpha_max) = (self.alpha_min, self.alpha_max);
        let shock = (-rate).max(0.0);
        let signal = 0.5 * signal_velocity;
        let support = SUPPORT * h;
        let h2_shock = support * support * shock;
        let alpha_local = if h2_shock > 0.0 {
            alpha_max * h2_shock / (signal * signal + h2_shock)
        } else {
            0.0
        };
        let next = if alpha < alpha_local {
            alpha_local
        } else {
            alpha_local + (alpha - alpha_local) * (-dt * inverse_tau).exp()
        };
        next.clamp(alpha_min, alpha_max)
    }
}

/// $(\partial_x v)_i$ of every slot ([`linear_gradients`]), for the reconstruction.
pub fn velocity_gradients_into<K: Kernel>(
    kernel: &K,
    around: &Neighbourhood,
    mass: &[f64],
    velocity: &[f64],
    gradient: &mut [f64],
) {
    let block = crate::PAR_MIN_LEN;
    gradient
        .par_chunks_mut(block)
        .enumerate()
        .for_each(|(b, g)| velocity_gradients_of(kernel, around, mass, velocity, b * block, g));
}

/// [`velocity_gradients_into`] of the slots `first .. first + gradient.len()`.
#[inline(always)]
pub fn velocity_gradients_of<K: Kernel>(
    kernel: &K,
    around: &Neighbourhood,
    mass: &[f64],
    velocity: &[f64],
    first: usize,
    gradient: &mut [f64],
) {
    for (s, g) in gradient.iter_mut().enumerate() {
        [*g] = linear_gradients(kernel, around, mass, [velocity], first + s);
    }
}

/// What the conductivity reads of every slot.
#[derive(Clone, Copy, Debug)]
pub struct ConductivityInput<'a> {
    /// Velocities.
    pub velocity: &'a [f64],
    /// Masses.
    pub mass: &'a [f64],
    /// Densities.
    pub density: &'a [f64],
    /// Pressures.
    pub pressure: &'a [f64],
    /// Specific energies.
    pub specific_energy: &'a [f64],
}

/// Adds the conductivity term with coefficient `alpha_u` and the signal velocity
/// `signal` to `energy_rate`.
pub fn add_conductivity<K: Kernel>(
    kernel: &K,
    alpha_u: f64,
    signal: ConductivitySignal,
    around: &Neighbourhood,
    state: &ConductivityInput,
    energy_rate: &mut [f64],
) {
    let block = crate::PAR_MIN_LEN;
    energy_rate
        .par_chunks_mut(block)
        .enumerate()
        .for_each(|(b, dudt)| {
            add_conductivity_of(kernel, alpha_u, signal, around, state, b * block, dudt)
        });
}

/// [`add_conductivity`] for the slots `first .. first + energy_rate.len()`, whose
/// $du/dt$ are `energy_rate`.
#[inline(always)]
pub fn add_conductivity_of<K: Kernel>(
    kernel: &K,
    alpha_u: f64,
    signal: ConductivitySignal,
    around: &Neighbourhood,
    state: &ConductivityInput,
    first: usize,
    energy_rate: &mut [f64],
) {
    let ConductivityInput {
        velocity,
        mass,
        density,
        pressure,
        specific_energy,
    } = *state;
    for (s, dudt) in energy_rate.iter_mut().enumerate() {
        let i = first + s;
        let h = around.smoothing_length[i];
        let (rho, p, u, v) = (density[i], pressure[i], specific_energy[i], velocity[i]);
        let mut sum = 0.0;
        around.for_each_pair(i, |j, dx, r| {
            let hj = around.smoothing_length[j];
            let dw = 0.5 * (kernel.derivative(r, h) + kernel.derivative(r, hj));
            let rho_mean = 0.5 * (rho + density[j]);
            let signal = match signal {
                ConductivitySignal::Pressure => ((p - pressure[j]).abs() / rho_mean).sqrt(),
                ConductivitySignal::Velocity => (-(v - velocity[j]) * dx / r).max(0.0),
            };
            sum += mass[j] / rho_mean * signal * (u - specific_energy[j]) * dw;
        });
        *dudt += 0.5 * alpha_u * sum;
    }
}

#[cfg(test)]
mod tests;
