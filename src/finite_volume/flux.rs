//! The pieces of one MUSCL–Hancock step at a face (Toro, *Riemann Solvers and Numerical
//! Methods for Fluid Dynamics*, 3rd ed., §14.4 and §10.4).
//!
//! **Reconstruction.** Cell $j$'s primitive state $W_j = (\rho, v, P)_j$ gets, component
//! by component, the van Leer slope
//! $$\Delta_j = \frac{2ab}{a + b}\ \text{if}\ ab > 0,\ \text{else}\ 0,
//! \qquad a = W_j - W_{j-1},\quad b = W_{j+1} - W_j,$$
//! a harmonic mean that is second order where the state is smooth and zero at extrema
//! (total variation diminishing). Its face values $W^\mp_j = W_j \mp \tfrac12\Delta_j$,
//! as conserved states $U^\mp_j$, move half a step:
//! $$\bar U^\mp_j = U^\mp_j + \frac{\Delta t}{2\Delta x}\big(F(U^-_j) - F(U^+_j)\big).$$
//! A cell whose evolved face values would have $\rho \le 0$ or $P < 0$ (near vacuum)
//! falls back to its own state at both faces, first order, which keeps the update
//! positive.
//!
//! **Flux.** The face between $\bar U^+_{j-1}$ (left, L) and $\bar U^-_j$ (right, R)
//! takes the HLLC flux. Its outer wave speeds are Einfeldt's, with Roe averages
//! $\tilde v$ and $\tilde c$ (weights $\sqrt{\rho}$, through the enthalpy
//! $H = (E + P)/\rho$), $S_L = \min(v_L - c_L, \tilde v - \tilde c)$ and
//! $S_R = \max(v_R + c_R, \tilde v + \tilde c)$, which keep HLLC positive (Batten et
//! al. 1997); the contact moves at
//! $$S_* = \frac{P_R - P_L + \rho_L v_L (S_L - v_L) - \rho_R v_R (S_R - v_R)}
//! {\rho_L (S_L - v_L) - \rho_R (S_R - v_R)},$$
//! and the flux is $F_L$, $F_L + S_L(U_{*L} - U_L)$, $F_R + S_R(U_{*R} - U_R)$ or $F_R$
//! as $0$ lies left of $S_L$, between $S_L$ and $S_*$, between $S_*$ and $S_R$, or
//! right of $S_R$, with
//! $$U_{*K} = \rho_K\frac{S_K - v_K}{S_K - S_*}\Big(1,\ S_*,\ \frac{E_K}{\rho_K} +
//! (S_* - v_K)\Big(S_* + \frac{P_K}{\rho_K (S_K - v_K)}\Big)\Big).$$

use crate::lanes::Real;

/// A primitive state $(\rho, v, P)$ of one cell (`R = f64`) or of eight side by side.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State<R> {
    /// Density $\rho$.
    pub density: R,
    /// Velocity $v$.
    pub velocity: R,
    /// Pressure $P$.
    pub pressure: R,
}

/// The primitive state of one cell.
pub type Primitive = State<f64>;

/// Mass, momentum and energy: a conserved state $(\rho, \rho v, E)$ or its flux.
pub type Conserved<R = f64> = [R; 3];

impl<R: Real> State<R> {
    /// The conserved state $(\rho, \rho v, P/(\gamma - 1) + \tfrac12\rho v^2)$;
    /// `thermal` is $1/(\gamma - 1)$.
    #[inline(always)]
    pub fn conserved(self, thermal: R) -> Conserved<R> {
        let momentum = self.density * self.velocity;
        [
            self.density,
            momentum,
            self.pressure * thermal + R::splat(0.5) * momentum * self.velocity,
        ]
    }

    /// The primitive state of a conserved one; `adiabatic` is $\gamma - 1$.
    #[inline(always)]
    pub fn of(state: Conserved<R>, adiabatic: R) -> State<R> {
        let [density, momentum, energy] = state;
        let velocity = momentum / density;
        State {
            density,
            velocity,
            pressure: adiabatic * (energy - R::splat(0.5) * momentum * velocity),
        }
    }

    /// Sound speed $c = \sqrt{\gamma P/\rho}$.
    #[inline(always)]
    pub fn sound_speed(self, gamma: R) -> R {
        (gamma * self.pressure / self.density).sqrt()
    }

    /// The Euler flux $(\rho v, \rho v^2 + P, (E + P) v)$ of the state, whose conserved
    /// form is `state`.
    #[inline(always)]
    fn flux(self, state: Conserved<R>) -> Conserved<R> {
        let [_, momentum, energy] = state;
        [
            momentum,
            momentum * self.velocity + self.pressure,
            (energy + self.pressure) * self.velocity,
        ]
    }

    /// Where the state is one the update can hold: $\rho > 0$, $P \ge 0$, all finite.
    #[inline(always)]
    pub fn physical(self) -> R::Mask {
        let (zero, infinity) = (R::splat(0.0), R::splat(f64::INFINITY));
        self.density.gt(zero)
            & self.density.lt(infinity)
            & self.pressure.ge(zero)
            & self.pressure.lt(infinity)
            & self.velocity.abs().lt(infinity)
    }

    /// `yes` where `mask` holds, `no` elsewhere.
    #[inline(always)]
    fn select(mask: R::Mask, yes: State<R>, no: State<R>) -> State<R> {
        State {
            density: R::select(mask, yes.density, no.density),
            velocity: R::select(mask, yes.velocity, no.velocity),
            pressure: R::select(mask, yes.pressure, no.pressure),
        }
    }
}

/// The gas's constants as the formulas take them: $\gamma$, $\gamma - 1$ and
/// $1/(\gamma - 1)$.
#[derive(Clone, Copy, Debug)]
pub struct Gas<R> {
    /// $\gamma$.
    pub gamma: R,
    /// $\gamma - 1$.
    pub adiabatic: R,
    /// $1/(\gamma - 1)$.
    pub thermal: R,
}

impl<R: Real> Gas<R> {
    /// The constants of $\gamma$.
    #[inline(always)]
    pub fn of(gamma: f64) -> Gas<R> {
        Gas {
            gamma: R::splat(gamma),
            adiabatic: R::splat(gamma - 1.0),
            thermal: R::splat(1.0 / (gamma - 1.0)),
        }
    }
}

/// The van Leer slope of the differences `a` (backward) and `b` (forward).
#[inline(always)]
fn van_leer<R: Real>(a: R, b: R) -> R {
    let product = a * b;
    R::select(
        product.gt(R::splat(0.0)),
        R::splat(2.0) * product / (a + b),
        R::splat(0.0),
    )
}

/// The face states of cell `here` ($W_j$) between `before` ($W_{j-1}$) and `after`
/// ($W_{j+1}$), half a step `ratio` $= \Delta t/\Delta x$ on: $(\bar U^-_j, \bar U^+_j)$
/// as primitive states, or the cell's own state at both faces where those would not be
/// physical.
#[inline(always)]
pub fn evolved_faces<R: Real>(
    before: State<R>,
    here: State<R>,
    after: State<R>,
    ratio: R,
    gas: Gas<R>,
) -> (State<R>, State<R>) {
    let half = R::splat(0.5);
    let half_slope = [
        half * van_leer(here.density - before.density, after.density - here.density),
        half * van_leer(
            here.velocity - before.velocity,
            after.velocity - here.velocity,
        ),
        half * van_leer(
            here.pressure - before.pressure,
            after.pressure - here.pressure,
        ),
    ];
    let lower = State {
        density: here.density - half_slope[0],
        velocity: here.velocity - half_slope[1],
        pressure: here.pressure - half_slope[2],
    };
    let upper = State {
        density: here.density + half_slope[0],
        velocity: here.velocity + half_slope[1],
        pressure: here.pressure + half_slope[2],
    };
    let (u_lower, u_upper) = (lower.conserved(gas.thermal), upper.conserved(gas.thermal));
    let (f_lower, f_upper) = (lower.flux(u_lower), upper.flux(u_upper));
    let change = [
        half * ratio * (f_lower[0] - f_upper[0]),
        half * ratio * (f_lower[1] - f_upper[1]),
        half * ratio * (f_lower[2] - f_upper[2]),
    ];
    let evolved_lower = State::of(
        [
            u_lower[0] + change[0],
            u_lower[1] + change[1],
            u_lower[2] + change[2],
        ],
        gas.adiabatic,
    );
    let evolved_upper = State::of(
        [
            u_upper[0] + change[0],
            u_upper[1] + change[1],
            u_upper[2] + change[2],
        ],
        gas.adiabatic,
    );
    let usable =
        lower.physical() & upper.physical() & evolved_lower.physical() & evolved_upper.physical();
    (
        State::select(usable, evolved_lower, here),
        State::select(usable, evolved_upper, here),
    )
}

/// The HLLC flux between the states `left` and `right` of a face.
#[inline(always)]
pub fn hllc<R: Real>(left: State<R>, right: State<R>, gas: Gas<R>) -> Conserved<R> {
    let (u_left, u_right) = (left.conserved(gas.thermal), right.conserved(gas.thermal));
    let (c_left, c_right) = (left.sound_speed(gas.gamma), right.sound_speed(gas.gamma));
    // Roe averages, weights sqrt(rho).
    let (root_left, root_right) = (left.density.sqrt(), right.density.sqrt());
    let weight = R::splat(1.0) / (root_left + root_right);
    let velocity = (root_left * left.velocity + root_right * right.velocity) * weight;
    let enthalpy_left = (u_left[2] + left.pressure) / left.density;
    let enthalpy_right = (u_right[2] + right.pressure) / right.density;
    let roe_enthalpy = (root_left * enthalpy_left + root_right * enthalpy_right) * weight;
    let roe_sound = (gas.adiabatic * (roe_enthalpy - R::splat(0.5) * velocity * velocity))
        .max(R::splat(0.0))
        .sqrt();
    let s_left = (left.velocity - c_left).min(velocity - roe_sound);
    let s_right = (right.velocity + c_right).max(velocity + roe_sound);
    let mass_left = left.density * (s_left - left.velocity);
    let mass_right = right.density * (s_right - right.velocity);
    let s_star = (right.pressure - left.pressure + left.velocity * mass_left
        - right.velocity * mass_right)
        / (mass_left - mass_right);
    // The side of the contact the face lies on.
    let on_left = s_star.ge(R::splat(0.0));
    let side = State::select(on_left, left, right);
    let u = [
        R::select(on_left, u_left[0], u_right[0]),
        R::select(on_left, u_left[1], u_right[1]),
        R::select(on_left, u_left[2], u_right[2]),
    ];
    let s = R::select(on_left, s_left, s_right);
    let mass = R::select(on_left, mass_left, mass_right);
    let factor = mass / (s - s_star);
    let u_star = [
        factor,
        factor * s_star,
        factor * (u[2] / side.density + (s_star - side.velocity) * (s_star + side.pressure / mass)),
    ];
    let outer = side.flux(u);
    let starred = [
        outer[0] + s * (u_star[0] - u[0]),
        outer[1] + s * (u_star[1] - u[1]),
        outer[2] + s * (u_star[2] - u[2]),
    ];
    let (f_left, f_right) = (left.flux(u_left), right.flux(u_right));
    let supersonic_left = s_left.ge(R::splat(0.0));
    let supersonic_right = R::splat(0.0).ge(s_right);
    [
        R::select(
            supersonic_left,
            f_left[0],
            R::select(supersonic_right, f_right[0], starred[0]),
        ),
        R::select(
            supersonic_left,
            f_left[1],
            R::select(supersonic_right, f_right[1], starred[1]),
        ),
        R::select(
            supersonic_left,
            f_left[2],
            R::select(supersonic_right, f_right[2], starred[2]),
        ),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    const GAMMA: f64 = 1.4;

    fn gas() -> Gas<f64> {
        Gas::of(GAMMA)
    }

    fn state(density: f64, velocity: f64, pressure: f64) -> Primitive {
        State {
            density,
            velocity,
            pressure,
        }
    }

    #[test]
    fn the_flux_of_equal_states_is_the_euler_flux() {
        for w in [
            state(1.0, 0.3, 2.0),
            state(0.1, -5.0, 1e-3),
            state(2.0, 0.0, 1.0),
        ] {
            let expected = w.flux(w.conserved(gas().thermal));
            let flux = hllc(w, w, gas());
            for q in 0..3 {
                assert!((flux[q] - expected[q]).abs() <= 1e-14 * expected[q].abs().max(1.0));
            }
        }
    }

    #[test]
    fn a_stationary_contact_carries_no_mass() {
        let flux = hllc(state(1.0, 0.0, 1.0), state(0.125, 0.0, 1.0), gas());
        assert_eq!(flux[0], 0.0);
        assert_eq!(flux[1], 1.0);
        assert_eq!(flux[2], 0.0);
    }

    #[test]
    fn mirrored_states_give_the_mirrored_flux() {
        let (left, right) = (state(1.0, 0.75, 1.0), state(0.125, 0.0, 0.1));
        let flux = hllc(left, right, gas());
        let mirror = |w: Primitive| state(w.density, -w.velocity, w.pressure);
        let mirrored = hllc(mirror(right), mirror(left), gas());
        for (q, sign) in [(0, -1.0), (1, 1.0), (2, -1.0)] {
            assert!((flux[q] - sign * mirrored[q]).abs() <= 1e-15 * flux[q].abs().max(1.0));
        }
    }

    #[test]
    fn conversions_round_trip() {
        let w = state(0.7, -1.3, 0.4);
        let back = Primitive::of(w.conserved(gas().thermal), gas().adiabatic);
        assert!((back.velocity - w.velocity).abs() < 1e-15);
        assert!((back.pressure - w.pressure).abs() < 1e-15);
    }

    #[test]
    fn slopes_vanish_at_extrema_and_keep_linear_profiles() {
        assert_eq!(van_leer(1.0, -1.0), 0.0);
        assert_eq!(van_leer(0.5, 0.5), 0.5);
        let (lower, upper) = evolved_faces(
            state(1.0, 0.0, 1.0),
            state(2.0, 0.0, 1.0),
            state(1.0, 0.0, 1.0),
            0.0,
            gas(),
        );
        assert_eq!(lower.density, 2.0);
        assert_eq!(upper.density, 2.0);
    }
}
