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

/// A primitive state $(\rho, v, P)$.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Primitive {
    /// Density $\rho$.
    pub density: f64,
    /// Velocity $v$.
    pub velocity: f64,
    /// Pressure $P$.
    pub pressure: f64,
}

/// Mass, momentum and energy: a conserved state $(\rho, \rho v, E)$ or its flux.
pub type Conserved = [f64; 3];

impl Primitive {
    /// The conserved state $(\rho, \rho v, P/(\gamma - 1) + \tfrac12\rho v^2)$.
    #[inline]
    pub fn conserved(self, gamma: f64) -> Conserved {
        let momentum = self.density * self.velocity;
        [
            self.density,
            momentum,
            self.pressure / (gamma - 1.0) + 0.5 * momentum * self.velocity,
        ]
    }

    /// The primitive state of a conserved one.
    #[inline]
    pub fn of(state: Conserved, gamma: f64) -> Primitive {
        let [density, momentum, energy] = state;
        let velocity = momentum / density;
        Primitive {
            density,
            velocity,
            pressure: (gamma - 1.0) * (energy - 0.5 * momentum * velocity),
        }
    }

    /// Sound speed $c = \sqrt{\gamma P/\rho}$.
    #[inline]
    pub fn sound_speed(self, gamma: f64) -> f64 {
        (gamma * self.pressure / self.density).sqrt()
    }

    /// The Euler flux $(\rho v, \rho v^2 + P, (E + P) v)$ of the state, whose conserved
    /// form is `state`.
    #[inline]
    fn flux(self, state: Conserved) -> Conserved {
        let [_, momentum, energy] = state;
        [
            momentum,
            momentum * self.velocity + self.pressure,
            (energy + self.pressure) * self.velocity,
        ]
    }

    /// Whether the state is one the update can hold: $\rho > 0$, $P \ge 0$, finite.
    #[inline]
    pub fn is_physical(self) -> bool {
        self.density > 0.0
            && self.pressure >= 0.0
            && self.density.is_finite()
            && self.velocity.is_finite()
            && self.pressure.is_finite()
    }

    fn components(self) -> [f64; 3] {
        [self.density, self.velocity, self.pressure]
    }

    fn from_components([density, velocity, pressure]: [f64; 3]) -> Primitive {
        Primitive {
            density,
            velocity,
            pressure,
        }
    }
}

/// The van Leer slope of the differences `a` (backward) and `b` (forward).
#[inline]
fn van_leer(a: f64, b: f64) -> f64 {
    if a * b > 0.0 {
        2.0 * a * b / (a + b)
    } else {
        0.0
    }
}

/// The face states of cell `here` ($W_j$) between `before` ($W_{j-1}$) and `after`
/// ($W_{j+1}$), half a step `ratio` $= \Delta t/\Delta x$ on: $(\bar U^-_j, \bar U^+_j)$
/// as primitive states, or the cell's own state at both faces where those would not be
/// physical.
#[inline]
pub fn evolved_faces(
    before: Primitive,
    here: Primitive,
    after: Primitive,
    ratio: f64,
    gamma: f64,
) -> (Primitive, Primitive) {
    let (w0, w1, w2) = (before.components(), here.components(), after.components());
    let mut lower = [0.0; 3];
    let mut upper = [0.0; 3];
    for q in 0..3 {
        let half_slope = 0.5 * van_leer(w1[q] - w0[q], w2[q] - w1[q]);
        lower[q] = w1[q] - half_slope;
        upper[q] = w1[q] + half_slope;
    }
    let (lower, upper) = (
        Primitive::from_components(lower),
        Primitive::from_components(upper),
    );
    if lower.is_physical() && upper.is_physical() {
        let (u_lower, u_upper) = (lower.conserved(gamma), upper.conserved(gamma));
        let (f_lower, f_upper) = (lower.flux(u_lower), upper.flux(u_upper));
        let mut evolved_lower = [0.0; 3];
        let mut evolved_upper = [0.0; 3];
        for q in 0..3 {
            let change = 0.5 * ratio * (f_lower[q] - f_upper[q]);
            evolved_lower[q] = u_lower[q] + change;
            evolved_upper[q] = u_upper[q] + change;
        }
        let (lower, upper) = (
            Primitive::of(evolved_lower, gamma),
            Primitive::of(evolved_upper, gamma),
        );
        if lower.is_physical() && upper.is_physical() {
            return (lower, upper);
        }
    }
    (here, here)
}

/// The HLLC flux between the states `left` and `right` of a face.
#[inline]
pub fn hllc(left: Primitive, right: Primitive, gamma: f64) -> Conserved {
    let (u_left, u_right) = (left.conserved(gamma), right.conserved(gamma));
    let (c_left, c_right) = (left.sound_speed(gamma), right.sound_speed(gamma));
    // Roe averages, weights sqrt(rho).
    let (root_left, root_right) = (left.density.sqrt(), right.density.sqrt());
    let weight = 1.0 / (root_left + root_right);
    let velocity = (root_left * left.velocity + root_right * right.velocity) * weight;
    let enthalpy = |p: Primitive, u: Conserved| (u[2] + p.pressure) / p.density;
    let roe_enthalpy =
        (root_left * enthalpy(left, u_left) + root_right * enthalpy(right, u_right)) * weight;
    let roe_sound = ((gamma - 1.0) * (roe_enthalpy - 0.5 * velocity * velocity))
        .max(0.0)
        .sqrt();
    let s_left = (left.velocity - c_left).min(velocity - roe_sound);
    let s_right = (right.velocity + c_right).max(velocity + roe_sound);
    if s_left >= 0.0 {
        return left.flux(u_left);
    }
    if s_right <= 0.0 {
        return right.flux(u_right);
    }
    let mass_left = left.density * (s_left - left.velocity);
    let mass_right = right.density * (s_right - right.velocity);
    let s_star = (right.pressure - left.pressure + left.velocity * mass_left
        - right.velocity * mass_right)
        / (mass_left - mass_right);
    let star = |p: Primitive, u: Conserved, s: f64, mass: f64| -> Conserved {
        let factor = mass / (s - s_star);
        [
            factor,
            factor * s_star,
            factor * (u[2] / p.density + (s_star - p.velocity) * (s_star + p.pressure / mass)),
        ]
    };
    let (p, u, s, mass) = if s_star >= 0.0 {
        (left, u_left, s_left, mass_left)
    } else {
        (right, u_right, s_right, mass_right)
    };
    let outer = p.flux(u);
    let u_star = star(p, u, s, mass);
    [0, 1, 2].map(|q| outer[q] + s * (u_star[q] - u[q]))
}

#[cfg(test)]
mod tests {
    use super::*;

    const GAMMA: f64 = 1.4;

    fn state(density: f64, velocity: f64, pressure: f64) -> Primitive {
        Primitive {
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
            let expected = w.flux(w.conserved(GAMMA));
            let flux = hllc(w, w, GAMMA);
            for q in 0..3 {
                assert!((flux[q] - expected[q]).abs() <= 1e-14 * expected[q].abs().max(1.0));
            }
        }
    }

    #[test]
    fn a_stationary_contact_carries_no_mass() {
        let flux = hllc(state(1.0, 0.0, 1.0), state(0.125, 0.0, 1.0), GAMMA);
        assert_eq!(flux[0], 0.0);
        assert_eq!(flux[1], 1.0);
        assert_eq!(flux[2], 0.0);
    }

    #[test]
    fn mirrored_states_give_the_mirrored_flux() {
        let (left, right) = (state(1.0, 0.75, 1.0), state(0.125, 0.0, 0.1));
        let flux = hllc(left, right, GAMMA);
        let mirror = |w: Primitive| state(w.density, -w.velocity, w.pressure);
        let mirrored = hllc(mirror(right), mirror(left), GAMMA);
        for (q, sign) in [(0, -1.0), (1, 1.0), (2, -1.0)] {
            assert!((flux[q] - sign * mirrored[q]).abs() <= 1e-15 * flux[q].abs().max(1.0));
        }
    }

    #[test]
    fn conversions_round_trip() {
        let w = state(0.7, -1.3, 0.4);
        let back = Primitive::of(w.conserved(GAMMA), GAMMA);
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
            GAMMA,
        );
        assert_eq!(lower.density, 2.0);
        assert_eq!(upper.density, 2.0);
    }
}
