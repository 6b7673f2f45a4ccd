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

use rayon::prelude::*;

use crate::sph::kernel::{Kernel, SUPPORT};
use crate::sph::lanes::{Real, SlotIndex};
use crate::sph::neighbors::{periodic_separation, ring_slot};

/// The viscosity coefficient of a pair, relative to the constant one: how the force loop
/// sees the switch. The constant case is a separate type, so its loop multiplies by a
/// compile-time 1.
pub trait PairViscosityScale: Copy + Send + Sync {
    /// The factor multiplying $\Pi_{ij}$ for slots `i` and `j`.
    /// Generic over [`Real`]: for eight lanes, slots `j .. j + 8` (and `i` one slot or,
    /// as [`crate::sph::lanes::Lanes`], eight).
    fn scale<R: Real, I: SlotIndex>(&self, i: I, j: usize) -> R;

    /// The velocity difference $\Pi_{ij}$ is evaluated on: $v_{ij}$ itself, or the
    /// reconstructed $\tilde v_{ij}$ of [`Reconstructed`].
    #[inline(always)]
    fn viscous_velocity_difference<R: Real, I: SlotIndex>(
        &self,
        _i: I,
        _j: usize,
        vij: R,
        _pair: &PairGeometry<R>,
    ) -> R {
        vij
    }
}

/// What the reconstruction needs of a pair besides its slots: $x_{ij}$, $r_{ij}$, $h_i$
/// and $h_j$ (one pair, or eight lane by lane).
#[derive(Clone, Copy, Debug)]
pub struct PairGeometry<R> {
    /// $x_{ij} = x_i - x_j$, periodic.
    pub dx: R,
    /// $r_{ij} = |x_{ij}|$.
    pub r: R,
    /// $h_i$.
    pub h_i: R,
    /// $h_j$.
    pub h_j: R,
}

/// Constant $\alpha$, $\beta$: the factor is 1.
#[derive(Clone, Copy, Debug, Default)]
pub struct ConstantViscosity;

impl PairViscosityScale for ConstantViscosity {
    #[inline(always)]
    fn scale<R: Real, I: SlotIndex>(&self, _i: I, _j: usize) -> R {
        R::splat(1.0)
    }
}

/// Per-particle $\alpha_i$ of the switch: the factor is $\bar\alpha_{ij}/\alpha_{\max}$.
#[derive(Clone, Copy, Debug)]
pub struct SwitchedViscosity<'a> {
    /// $\alpha_i$ of every slot.
    pub alpha: &'a [f64],
    /// $1 / (2\alpha_{\max})$.
    pub half_inverse_alpha_max: f64,
}

impl PairViscosityScale for SwitchedViscosity<'_> {
    #[inline(always)]
    fn scale<R: Real, I: SlotIndex>(&self, i: I, j: usize) -> R {
        (i.value_in::<R>(self.alpha) + R::load_from(self.alpha, j))
            * R::splat(self.half_inverse_alpha_max)
    }
}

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
        match self.rule {
            SwitchRule::MorrisMonaghan => {
                self.morris_monaghan_into(kernel, around, state, dt, alpha)
            }
            SwitchRule::CullenDehnen => self.cullen_dehnen_into(kernel, around, state, dt, alpha),
        }
    }

    /// The Morris & Monaghan backward-Euler step.
    fn morris_monaghan_into<K: Kernel>(
        &self,
        kernel: &K,
        around: &Neighbourhood,
        state: &SwitchInput,
        dt: f64,
        alpha: &mut [f64],
    ) {
        let (alpha_min, alpha_max, decay) = (self.alpha_min, self.alpha_max, self.decay);
        alpha
            .par_iter_mut()
            .enumerate()
            .with_min_len(crate::PAR_MIN_LEN)
            .for_each(|(i, a)| {
                let h = around.smoothing_length[i];
                let divergence = velocity_divergence(kernel, around, state, i);
                let source = (-divergence).max(0.0);
                let inverse_tau = decay * state.sound_speed[i] / h;
                *a = (*a + dt * (alpha_min * inverse_tau + source * alpha_max))
                    / (1.0 + dt * (inverse_tau + source));
            });
    }

    /// The Cullen & Dehnen step: $\alpha_{\rm loc}$ from the rate of change of the
    /// divergence, a jump up to it or an exponential decay towards it.
    fn cullen_dehnen_into<K: Kernel>(
        &self,
        kernel: &K,
        around: &Neighbourhood,
        state: &SwitchInput,
        dt: f64,
        alpha: &mut [f64],
    ) {
        let (alpha_min, alpha_max, decay) = (self.alpha_min, self.alpha_max, self.decay);
        alpha
            .par_iter_mut()
            .enumerate()
            .with_min_len(crate::PAR_MIN_LEN)
            .for_each(|(i, a)| {
                let h = around.smoothing_length[i];
                let divergence_rate = divergence_rate(kernel, around, state, i);
                let shock = (-divergence_rate).max(0.0);
                let signal = 0.5 * state.signal_velocity[i];
                let support = SUPPORT * h;
                let h2_shock = support * support * shock;
                let alpha_local = if h2_shock > 0.0 {
                    alpha_max * h2_shock / (signal * signal + h2_shock)
                } else {
                    0.0
                };
                let next = if *a < alpha_local {
                    alpha_local
                } else {
                    let inverse_tau = decay * state.sound_speed[i] / h;
                    alpha_local + (*a - alpha_local) * (-dt * inverse_tau).exp()
                };
                *a = next.clamp(alpha_min, alpha_max);
            });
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
    gradient
        .par_iter_mut()
        .enumerate()
        .with_min_len(crate::PAR_MIN_LEN)
        .for_each(|(i, g)| {
            [*g] = linear_gradients(kernel, around, mass, [velocity], i);
        });
}

/// The signal velocity $v^u_{ij}$ of the conductivity (module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConductivitySignal {
    /// Price (2008): $\sqrt{|P_i - P_j|/\bar\rho_{ij}}$.
    Pressure,
    /// Approaching pairs: $\max(0, -v_{ij}x_{ij}/r_{ij})$.
    Velocity,
}

/// Adds the conductivity term with coefficient `alpha_u` and the signal velocity
/// `signal` to `energy_rate`.
#[allow(clippy::too_many_arguments)]
pub fn add_conductivity<K: Kernel>(
    kernel: &K,
    alpha_u: f64,
    signal: ConductivitySignal,
    around: &Neighbourhood,
    velocity: &[f64],
    mass: &[f64],
    density: &[f64],
    pressure: &[f64],
    specific_energy: &[f64],
    energy_rate: &mut [f64],
) {
    energy_rate
        .par_iter_mut()
        .enumerate()
        .with_min_len(crate::PAR_MIN_LEN)
        .for_each(|(i, dudt)| {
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
        });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::kernel::CubicSpline;

    fn lattice(n: usize, length: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let dx = length / n as f64;
        let position = (0..n).map(|i| (i as f64 + 0.5) * dx).collect();
        (position, vec![dx; n], vec![2.0 * dx; n])
    }

    #[test]
    fn alpha_rises_under_compression_and_decays_to_the_floor() {
        let n = 200;
        let (position, mass, h) = lattice(n, 1.0);
        let around = Neighbourhood {
            position: &position,
            smoothing_length: &h,
            slots_per_side: 8,
            reach: 2.0 * h[0],
            length: 1.0,
        };
        let density = vec![1.0; n];
        let sound_speed = vec![1.0; n];
        let (zero, signal_velocity) = (vec![0.0; n], vec![2.0; n]);
        let switch = ViscositySwitch {
            rule: SwitchRule::MorrisMonaghan,
            alpha_min: 0.1,
            alpha_max: 1.0,
            decay: 0.2,
        };
        // v = -10 sin(2 pi x): converging flow around x = 0 (and 1), diverging at 0.5.
        // At x = 0, S = 20 pi and 1/tau = 0.2 c / h = 20, so alpha settles at
        // (0.1 * 20 + 20 pi) / (20 + 20 pi) = 0.78.
        let velocity: Vec<f64> = position
            .iter()
            .map(|&x| -10.0 * (2.0 * std::f64::consts::PI * x).sin())
            .collect();
        let mut alpha = vec![0.1; n];
        for _ in 0..50 {
            let state = SwitchInput {
                velocity: &velocity,
                acceleration: &zero,
                mass: &mass,
                density: &density,
                sound_speed: &sound_speed,
                signal_velocity: &signal_velocity,
            };
            switch.evolve_into(&CubicSpline, &around, &state, 1e-2, &mut alpha);
        }
        assert!(alpha.iter().all(|&a| (0.1..=1.0).contains(&a)));
        let pi = std::f64::consts::PI;
        let settled = (2.0 + 20.0 * pi) / (20.0 + 20.0 * pi);
        assert!(
            (alpha[0] - settled).abs() < 0.01,
            "compressed: {}",
            alpha[0]
        );
        assert!(
            (alpha[n / 2] - 0.1).abs() < 1e-12,
            "expanding: {}",
            alpha[n / 2]
        );
        // At rest every alpha decays back to the floor, and never below it.
        let rest = vec![0.0; n];
        for _ in 0..2000 {
            let state = SwitchInput {
                velocity: &rest,
                acceleration: &zero,
                mass: &mass,
                density: &density,
                sound_speed: &sound_speed,
                signal_velocity: &signal_velocity,
            };
            switch.evolve_into(&CubicSpline, &around, &state, 1e-2, &mut alpha);
        }
        assert!(alpha.iter().all(|&a| (a - 0.1).abs() < 1e-6 && a >= 0.1));
    }

    #[test]
    fn cullen_dehnen_jumps_to_the_local_alpha_of_a_linear_flow() {
        // On a lattice, v = g (x - 1/2) and a = q (x - 1/2) around the middle: the
        // gradient estimate is exact for linear fields, so d(div v)/dt = q - g^2 and, with
        // H = 2h = 0.02, v_sig/2 = c = 1, A = g^2 - q = 4000:
        // alpha_loc = alpha_max H^2 A / (1 + H^2 A).
        let n = 200;
        let (position, mass, h) = lattice(n, 1.0);
        let around = Neighbourhood {
            position: &position,
            smoothing_length: &h,
            slots_per_side: 8,
            reach: 2.0 * h[0],
            length: 1.0,
        };
        let (g, q) = (-20.0, -3600.0);
        let velocity: Vec<f64> = position.iter().map(|&x| g * (x - 0.5)).collect();
        let acceleration: Vec<f64> = position.iter().map(|&x| q * (x - 0.5)).collect();
        let (density, sound_speed, signal_velocity) = (vec![1.0; n], vec![1.0; n], vec![2.0; n]);
        let state = SwitchInput {
            velocity: &velocity,
            acceleration: &acceleration,
            mass: &mass,
            density: &density,
            sound_speed: &sound_speed,
            signal_velocity: &signal_velocity,
        };
        let switch = ViscositySwitch {
            rule: SwitchRule::CullenDehnen,
            alpha_min: 0.1,
            alpha_max: 1.5,
            decay: 0.1,
        };
        let mut alpha = vec![0.1; n];
        switch.evolve_into(&CubicSpline, &around, &state, 1e-3, &mut alpha);
        let h2a = 4.0 * h[0] * h[0] * (g * g - q);
        let expected = 1.5 * h2a / (1.0 + h2a);
        let middle = alpha[n / 2];
        assert!(
            (middle - expected).abs() < 1e-12 * expected,
            "{middle} vs {expected}"
        );
        // Steady (a = 0) expansion: d(div v)/dt = -g^2 < 0 as well, but small at this h:
        // alpha_loc = 1.5 * 0.16 / 1.16 = 0.21; from alpha = 0.5 it decays towards that.

        let expanding: Vec<f64> = velocity.iter().map(|v| -v).collect();
        let zero = vec![0.0; n];
        let state = SwitchInput {
            velocity: &expanding,
            acceleration: &zero,
            ..state
        };
        let mut alpha = vec![0.5; n];
        let dt = 1e-3;
        switch.evolve_into(&CubicSpline, &around, &state, dt, &mut alpha);
        let local = 1.5 * 0.16 / 1.16;
        let expected = local + (0.5 - local) * (-dt * 0.1 / h[0]).exp();
        let middle = alpha[n / 2];
        assert!((middle - expected).abs() < 1e-12, "{middle} vs {expected}");
    }

    #[test]
    fn cullen_dehnen_decays_to_the_floor_in_a_uniform_flow() {
        let n = 200;
        let (position, mass, h) = lattice(n, 1.0);
        let around = Neighbourhood {
            position: &position,
            smoothing_length: &h,
            slots_per_side: 8,
            reach: 2.0 * h[0],
            length: 1.0,
        };
        let (velocity, acceleration) = (vec![0.7; n], vec![0.0; n]);
        let (density, sound_speed, signal_velocity) = (vec![1.0; n], vec![1.0; n], vec![2.0; n]);
        let state = SwitchInput {
            velocity: &velocity,
            acceleration: &acceleration,
            mass: &mass,
            density: &density,
            sound_speed: &sound_speed,
            signal_velocity: &signal_velocity,
        };
        let switch = ViscositySwitch {
            rule: SwitchRule::CullenDehnen,
            alpha_min: 0.1,
            alpha_max: 1.0,
            decay: 0.1,
        };
        // One step: alpha_loc = 0, so alpha = exp(-dt l c / h) = exp(-0.1).
        let mut alpha = vec![1.0; n];
        let dt = 1e-2;
        switch.evolve_into(&CubicSpline, &around, &state, dt, &mut alpha);
        let once = (-dt * 0.1 / h[0]).exp();
        assert!(
            alpha.iter().all(|&a| (a - once).abs() < 1e-15),
            "{}",
            alpha[0]
        );
        // After ln(10) / 0.1 = 23 steps it reaches the floor exactly and stays there.
        for _ in 0..30 {
            switch.evolve_into(&CubicSpline, &around, &state, dt, &mut alpha);
            assert!(alpha.iter().all(|&a| (0.1..=1.0).contains(&a)));
        }
        assert!(alpha.iter().all(|&a| a == 0.1));
    }

    const LIMITERS: [SlopeLimiter; 2] = [SlopeLimiter::VanLeer, SlopeLimiter::Minmod];

    fn reconstruction(limiter: SlopeLimiter, eta_crit: f64) -> Reconstruction {
        Reconstruction {
            limiter,
            eta_crit,
            eta_fold: 0.2,
        }
    }

    fn geometry(dx: f64, h_i: f64, h_j: f64) -> PairGeometry<f64> {
        PairGeometry {
            dx,
            r: dx.abs(),
            h_i,
            h_j,
        }
    }

    #[test]
    fn the_limiters_vanish_for_slopes_of_opposite_sign_and_are_symmetric() {
        let pair = geometry(0.01, 0.01, 0.012);
        for limiter in LIMITERS {
            let rec = reconstruction(limiter, 0.0);
            assert_eq!(rec.pair_slope(3.0, -2.0, &pair), 0.0);
            assert_eq!(rec.pair_slope(-3.0, 2.0, &pair), 0.0);
            assert_eq!(rec.pair_slope(0.0, 2.0, &pair), 0.0);
            for (a, b) in [(3.0, 2.0), (-0.5, -7.0), (1e-3, 4.0), (2.0, 2.0)] {
                let slope = rec.pair_slope(a, b, &pair);
                assert_eq!(slope, rec.pair_slope(b, a, &pair), "{limiter:?}");
                // Between the two slopes, of their sign; equal slopes are kept.
                assert!(slope.abs() >= f64::min(a.abs(), b.abs()) * (1.0 - 1e-15));
                assert!(slope.abs() <= f64::max(a.abs(), b.abs()) && slope * a > 0.0);
            }
            assert_eq!(rec.pair_slope(2.0, 2.0, &pair), 2.0);
        }
        // Minmod keeps the smaller; van Leer is the papers' Phi(A) (s_i + s_j) / 2.
        let minmod = reconstruction(SlopeLimiter::Minmod, 0.0);
        assert_eq!(minmod.pair_slope(-0.5, -7.0, &pair), -0.5);
        let van_leer = reconstruction(SlopeLimiter::VanLeer, 0.0);
        let (a, b) = (3.0, 0.7);
        let ratio: f64 = a / b;
        let phi = (4.0 * ratio / ((1.0 + ratio) * (1.0 + ratio))).clamp(0.0, 1.0);
        let papers = 0.5 * phi * (a + b);
        assert!((van_leer.pair_slope(a, b, &pair) - papers).abs() < 1e-15 * papers);
    }

    #[test]
    fn the_reconstructed_viscosity_vanishes_in_a_linear_flow_and_is_symmetric() {
        // v = g x on a lattice (away from the periodic wrap): the gradients are exactly
        // g, so the reconstructed velocities meet at each midpoint and Pi = 0, where
        // the plain v_ij gives a compressive Pi > 0.
        let n = 200;
        let (position, mass, h) = lattice(n, 1.0);
        let around = Neighbourhood {
            position: &position,
            smoothing_length: &h,
            slots_per_side: 8,
            reach: 2.0 * h[0],
            length: 1.0,
        };
        let g = -3.0;
        let velocity: Vec<f64> = position.iter().map(|&x| g * x).collect();
        let mut gradient = vec![0.0; n];
        velocity_gradients_into(&CubicSpline, &around, &mass, &velocity, &mut gradient);
        let viscosity = crate::sph::hydro::Viscosity {
            alpha: 1.0,
            beta: 2.0,
            epsilon: 0.01,
        };
        for limiter in LIMITERS {
            let scale = Reconstructed {
                inner: ConstantViscosity,
                velocity_gradient: &gradient,
                reconstruction: reconstruction(limiter, 0.0),
            };
            for i in 20..n - 20 {
                assert!((gradient[i] - g).abs() < 1e-12, "{}", gradient[i]);
                let j = i + 1;
                let dx = position[i] - position[j];
                let pair = geometry(dx, h[i], h[j]);
                let vij = velocity[i] - velocity[j];
                let reconstructed = scale.viscous_velocity_difference(i, j, vij, &pair);
                assert!(reconstructed.abs() < 1e-12 * vij.abs(), "{reconstructed}");
                let pi = |v: f64| viscosity.pi(v * dx, dx.abs(), h[i], 1.0, 1.0);
                assert!(pi(vij) > 0.0);
                assert!(pi(reconstructed).abs() < 1e-9 * pi(vij));
            }
        }
        // Any slopes: the pair's reconstructed difference is antisymmetric, so Pi_ij
        // (a function of v_ij x_ij) is symmetric in (i, j).
        let slopes = [40.0, -5.0, 12.0, 13.0, -1.0];
        let v = [0.3, -0.2, 0.1, 0.5, 0.0];
        for limiter in LIMITERS {
            let scale = Reconstructed {
                inner: ConstantViscosity,
                velocity_gradient: &slopes,
                reconstruction: reconstruction(limiter, 1.0),
            };
            for i in 0..5 {
                for j in 0..5 {
                    let dx = 0.01 * (i as f64 - j as f64);
                    let ij = scale.viscous_velocity_difference(
                        i,
                        j,
                        v[i] - v[j],
                        &geometry(dx, 0.01, 0.02),
                    );
                    let ji = scale.viscous_velocity_difference(
                        j,
                        i,
                        v[j] - v[i],
                        &geometry(-dx, 0.02, 0.01),
                    );
                    assert_eq!(ij, -ji, "{limiter:?} {i} {j}");
                }
            }
        }
    }

    #[test]
    fn close_pairs_fade_out_the_reconstruction() {
        let rec = reconstruction(SlopeLimiter::VanLeer, 1.0);
        let h = 0.01;
        // At or beyond eta_c = 1 (r >= h) the slope is the limiter's; below, it fades as
        // exp(-((eta - 1) / 0.2)^2).
        assert_eq!(rec.pair_slope(2.0, 2.0, &geometry(0.015, h, h)), 2.0);
        assert_eq!(rec.pair_slope(2.0, 2.0, &geometry(0.01, h, h)), 2.0);
        let faded = rec.pair_slope(2.0, 2.0, &geometry(-0.008, h, 0.5 * h));
        let expected = 2.0 * (-1.0f64).exp();
        assert!((faded - expected).abs() < 1e-9 * expected, "{faded}");
        assert!(rec.pair_slope(2.0, 2.0, &geometry(0.001, h, h)) < 1e-8);
    }

    #[test]
    fn the_lane_gaussian_is_exp_of_minus_z_squared() {
        for k in 0..=600 {
            let z = k as f64 * 0.01;
            let exact = (-z * z).exp();
            let lanes = gaussian(z);
            assert!(
                (lanes - exact).abs() <= 1e-9 * exact,
                "z = {z}: {lanes} vs {exact}"
            );
        }
        assert!(gaussian(100.0) < 1e-17);
    }

    #[test]
    fn conductivity_conserves_energy_and_flows_from_hot_to_cold() {
        let n = 300;
        let (position, mass, h) = lattice(n, 1.0);
        let around = Neighbourhood {
            position: &position,
            smoothing_length: &h,
            slots_per_side: 8,
            reach: 2.0 * h[0],
            length: 1.0,
        };
        let density: Vec<f64> = position.iter().map(|&x| 1.0 + 0.3 * x).collect();
        let specific_energy: Vec<f64> = position
            .iter()
            .map(|&x| if x < 0.5 { 2.5 } else { 1.0 })
            .collect();
        let pressure: Vec<f64> = density
            .iter()
            .zip(&specific_energy)
            .map(|(rho, u)| 0.4 * rho * u)
            .collect();
        let mut energy_rate = vec![0.0; n];
        add_conductivity(
            &CubicSpline,
            1.0,
            ConductivitySignal::Pressure,
            &around,
            &vec![0.0; n],
            &mass,
            &density,
            &pressure,
            &specific_energy,
            &mut energy_rate,
        );
        let total: f64 = mass.iter().zip(&energy_rate).map(|(m, r)| m * r).sum();
        let scale: f64 = mass
            .iter()
            .zip(&energy_rate)
            .map(|(m, r)| (m * r).abs())
            .sum();
        assert!(scale > 0.0);
        assert!(total.abs() < 1e-12 * scale, "{total} of {scale}");
        // The hot side of the jump at 0.5 cools, the cold side heats.
        assert!(energy_rate[n / 2 - 1] < 0.0 && energy_rate[n / 2] > 0.0);
        assert_eq!(energy_rate[n / 4], 0.0);
        // The velocity signal: nothing where the gas moves as one (the jump is a
        // contact), heat flow where it converges, and energy conserved again.
        let uniform = vec![0.3; n];
        let converging: Vec<f64> = position.iter().map(|&x| 0.5 - x).collect();
        for (velocity, on) in [(&uniform, false), (&converging, true)] {
            let mut energy_rate = vec![0.0; n];
            add_conductivity(
                &CubicSpline,
                1.0,
                ConductivitySignal::Velocity,
                &around,
                velocity,
                &mass,
                &density,
                &pressure,
                &specific_energy,
                &mut energy_rate,
            );
            if on {
                assert!(energy_rate[n / 2 - 1] < 0.0 && energy_rate[n / 2] > 0.0);
                let total: f64 = mass.iter().zip(&energy_rate).map(|(m, r)| m * r).sum();
                let scale: f64 = mass
                    .iter()
                    .zip(&energy_rate)
                    .map(|(m, r)| (m * r).abs())
                    .sum();
                assert!(total.abs() < 1e-12 * scale, "{total} of {scale}");
            } else {
                assert!(energy_rate.iter().all(|&r| r == 0.0));
            }
        }
    }
}
