//! Exact Riemann solver for the 1D ideal-gas Euler equations (Toro, *Riemann Solvers and
//! Numerical Methods for Fluid Dynamics*, ch. 4) and its periodic two-problem superposition.
//!
//! **Pressure function.** With $c_K = \sqrt{\gamma p_K/\rho_K}$, $A_K = 2/((\gamma+1)\rho_K)$
//! and $B_K = p_K(\gamma-1)/(\gamma+1)$, the star pressure $p^*$ is the root of
//! $$f(p) = f_L(p) + f_R(p) + (u_R - u_L) = 0,$$
//! $$f_K(p) = (p - p_K)\sqrt{A_K/(p + B_K)} \quad (p > p_K,\ \text{shock}),$$
//! $$f_K(p) = \frac{2c_K}{\gamma-1}\Big[(p/p_K)^{(\gamma-1)/(2\gamma)} - 1\Big]
//!   \quad (p \le p_K,\ \text{rarefaction}).$$
//!
//! **Newton iteration.** $p_{n+1} = p_n - f(p_n)/f'(p_n)$, started from Toro's adaptive
//! PVRS / two-rarefaction / two-shock guess, kept positive, and stopped once
//! $2|p_{n+1}-p_n|/(p_{n+1}+p_n) < 10^{-12}$. Then
//! $u^* = \tfrac12(u_L+u_R) + \tfrac12(f_R(p^*) - f_L(p^*))$, and the star densities follow
//! from the shock (Rankine–Hugoniot) or isentropic relation. A positive-pressure solution
//! exists only if $2(c_L + c_R)/(\gamma-1) > u_R - u_L$; otherwise vacuum forms and
//! [`RiemannError::Vacuum`] is returned.
//!
//! **Sampling.** The solution is self-similar in $\xi = (x - x_0)/t$: left state; left shock
//! (speed $S_L = u_L - c_L\sqrt{\frac{\gamma+1}{2\gamma}\frac{p^*}{p_L} + \frac{\gamma-1}{2\gamma}}$)
//! or rarefaction fan (head $u_L - c_L$, tail $u^* - c_L(p^*/p_L)^{(\gamma-1)/(2\gamma)}$);
//! left star state; contact at $\xi = u^*$; right star state; right wave (mirror image);
//! right state.
//!
//! **Superposition.** [`PeriodicTube`] holds fan A (left|right, centred at the interface
//! $x_0$) and fan B (right|left, centred at $0 \equiv L$); between the fans the undisturbed
//! states hold. This is exact until the fans first touch, at the validity time
//! $$t_v = \min\Big(\frac{x_0}{s_{B,\max} - s_{A,\min}},\
//!   \frac{L - x_0}{s_{A,\max} - s_{B,\min}}\Big),$$
//! where a non-positive denominator means that pair never meets.
//!
//! ```
//! use sph1d::riemann::{ExactRiemann, State};
//! let left = State { density: 1.0, velocity: 0.0, pressure: 1.0 };
//! let right = State { density: 0.125, velocity: 0.0, pressure: 0.1 };
//! let sod = ExactRiemann::new(left, right, 1.4).unwrap();
//! assert!((sod.star_pressure() - 0.30313).abs() < 1e-5);
//! ```

use thiserror::Error;

/// Errors from constructing or sampling an exact Riemann solution.
#[derive(Clone, Copy, Debug, PartialEq, Error)]
pub enum RiemannError {
    /// An input is non-finite or outside its admissible range.
    #[error("invalid {name} = {value}: must be {requirement}")]
    InvalidInput {
        /// Name of the offending input.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// What the value must satisfy.
        requirement: &'static str,
    },
    /// The data generate vacuum: $u_R - u_L \ge 2(c_L + c_R)/(\gamma - 1)$.
    #[error("vacuum: velocity jump {velocity_jump} >= critical jump {critical_velocity_jump}")]
    Vacuum {
        /// $2(c_L + c_R)/(\gamma - 1)$.
        critical_velocity_jump: f64,
        /// $u_R - u_L$.
        velocity_jump: f64,
    },
    /// Newton iteration for the star pressure did not converge.
    #[error("star pressure not converged after {iterations} iterations (last p = {pressure})")]
    NoConvergence {
        /// Iterations performed.
        iterations: usize,
        /// Last pressure iterate.
        pressure: f64,
    },
    /// The requested time is past the moment the two fans of a periodic tube meet.
    #[error(
        "time {time} is beyond the validity time {validity_time} of the periodic tube's exact \
         solution (the waves of its two Riemann problems meet then)"
    )]
    BeyondValidity {
        /// Requested time.
        time: f64,
        /// Time at which the fans first meet.
        validity_time: f64,
    },
}

type Fallible<T> = Result<T, RiemannError>;

/// `Ok` if `ok`, else [`RiemannError::InvalidInput`] carrying `value`.
fn require(ok: bool, name: &'static str, value: f64, requirement: &'static str) -> Fallible<()> {
    if ok {
        return Ok(());
    }
    Err(RiemannError::InvalidInput {
        name,
        value,
        requirement,
    })
}

const POSITIVE: &str = "finite and > 0";

/// Primitive state of an ideal gas: the scene's state type.
pub use crate::scene::FluidState as State;

impl State {
    fn sound_speed(&self, gamma: f64) -> f64 {
        crate::sph::eos::IdealGas { gamma }.sound_speed(self.density, self.pressure)
    }

    /// The same state seen in the mirrored frame $x \to -x$.
    fn mirrored(self) -> Self {
        Self::new(self.density, -self.velocity, self.pressure)
    }

    fn validate(&self, names: [&'static str; 3]) -> Fallible<()> {
        let (d, u, p) = (self.density, self.velocity, self.pressure);
        require(d > 0.0 && d.is_finite(), names[0], d, POSITIVE)?;
        require(u.is_finite(), names[1], u, "finite")?;
        require(p > 0.0 && p.is_finite(), names[2], p, POSITIVE)
    }
}

/// Outer wave of one side, with speeds as seen from that side's (possibly mirrored) frame.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Wave {
    Shock { speed: f64 },
    Rarefaction { head: f64, tail: f64 },
}

/// One side of the fan written as a *left* side: the right side is stored mirrored ($x \to -x$).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Side {
    outer: State,
    star: State,
    wave: Wave,
}

impl Side {
    fn new(outer: State, p: f64, u: f64, gamma: f64) -> Self {
        let c = outer.sound_speed(gamma);
        let ratio = p / outer.pressure;
        let (g1, g3) = ((gamma - 1.0) / (gamma + 1.0), (gamma - 1.0) / (2.0 * gamma));
        let (density, wave) = if ratio > 1.0 {
            let speed = outer.velocity - c * ((gamma + 1.0) / (2.0 * gamma) * ratio + g3).sqrt();
            let density = outer.density * (ratio + g1) / (g1 * ratio + 1.0);
            (density, Wave::Shock { speed })
        } else {
            let (head, tail) = (outer.velocity - c, u - c * ratio.powf(g3));
            let density = outer.density * ratio.powf(1.0 / gamma);
            (density, Wave::Rarefaction { head, tail })
        };
        let star = State::new(density, u, p);
        Self { outer, star, wave }
    }

    fn outer_speed(&self) -> f64 {
        match self.wave {
            Wave::Shock { speed } => speed,
            Wave::Rarefaction { head, .. } => head,
        }
    }

    /// Sample at `xi` on this side of the contact (`xi <= u*` in the side's frame).
    fn sample(&self, xi: f64, g: f64) -> State {
        match self.wave {
            Wave::Shock { speed } if xi < speed => self.outer,
            Wave::Rarefaction { head, .. } if xi < head => self.outer,
            Wave::Rarefaction { tail, .. } if xi < tail => {
                let (k, c) = (self.outer, self.outer.sound_speed(g));
                let ratio = 2.0 / (g + 1.0) + (g - 1.0) / ((g + 1.0) * c) * (k.velocity - xi);
                State {
                    density: k.density * ratio.powf(2.0 / (g - 1.0)),
                    velocity: 2.0 / (g + 1.0) * (c + 0.5 * (g - 1.0) * k.velocity + xi),
                    pressure: k.pressure * ratio.powf(2.0 * g / (g - 1.0)),
                }
            }
            _ => self.star,
        }
    }
}

/// Toro's $f_K(p)$ and its derivative $f_K'(p)$.
fn pressure_function(p: f64, k: &State, gamma: f64) -> (f64, f64) {
    if p > k.pressure {
        let a = 2.0 / ((gamma + 1.0) * k.density);
        let b = (gamma - 1.0) / (gamma + 1.0) * k.pressure;
        let q = (a / (p + b)).sqrt();
        let dp = p - k.pressure;
        (dp * q, q * (1.0 - 0.5 * dp / (b + p)))
    } else {
        let c = k.sound_speed(gamma);
        let r = p / k.pressure;
        let f = 2.0 * c / (gamma - 1.0) * (r.powf((gamma - 1.0) / (2.0 * gamma)) - 1.0);
        (f, r.powf(-(gamma + 1.0) / (2.0 * gamma)) / (k.density * c))
    }
}

/// Star pressure by Newton–Raphson from Toro's adaptive initial guess (section 9.5.1).
fn solve_star_pressure(l: &State, r: &State, gamma: f64) -> Fallible<f64> {
    const MAX_ITERATIONS: usize = 100;
    let (cl, cr) = (l.sound_speed(gamma), r.sound_speed(gamma));
    let du = r.velocity - l.velocity;
    let (p_min, p_max) = (l.pressure.min(r.pressure), l.pressure.max(r.pressure));
    let p_pv = 0.5 * (l.pressure + r.pressure) - 0.125 * du * (l.density + r.density) * (cl + cr);
    let mut p = if p_max / p_min < 2.0 && (p_min..=p_max).contains(&p_pv) {
        p_pv
    } else if p_pv < p_min {
        let z = (gamma - 1.0) / (2.0 * gamma);
        let den = cl / l.pressure.powf(z) + cr / r.pressure.powf(z);
        ((cl + cr - 0.5 * (gamma - 1.0) * du) / den).powf(1.0 / z)
    } else {
        let a = |k: &State| 2.0 / ((gamma + 1.0) * k.density);
        let b = |k: &State| (gamma - 1.0) / (gamma + 1.0) * k.pressure;
        let (gl, gr) = ((a(l) / (p_pv + b(l))).sqrt(), (a(r) / (p_pv + b(r))).sqrt());
        (gl * l.pressure + gr * r.pressure - du) / (gl + gr)
    }
    .max(1e-8 * p_min);
    for _ in 0..MAX_ITERATIONS {
        let (fl, dl) = pressure_function(p, l, gamma);
        let (fr, dr) = pressure_function(p, r, gamma);
        let newton = p - (fl + fr + du) / (dl + dr);
        // Keep the iterate positive without pinning it to a fixed floor.
        let next = if newton > 0.0 { newton } else { 1e-3 * p };
        let change = 2.0 * (next - p).abs() / (next + p);
        p = next;
        if change < 1e-12 {
            return Ok(p);
        }
    }
    Err(RiemannError::NoConvergence {
        iterations: MAX_ITERATIONS,
        pressure: p,
    })
}

/// Exact solution of one Riemann problem, sampled in the similarity variable $\xi = (x-x_0)/t$.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactRiemann {
    gamma: f64,
    left: Side,
    /// The right side, stored mirrored ($x \to -x$) so it can be treated as a left side.
    right: Side,
}

impl ExactRiemann {
    /// Solve the Riemann problem `left | right` for an ideal gas with adiabatic index `gamma`.
    pub fn new(left: State, right: State, gamma: f64) -> Result<Self, RiemannError> {
        left.validate(["left density", "left velocity", "left pressure"])?;
        right.validate(["right density", "right velocity", "right pressure"])?;
        let ok = gamma > 1.0 && gamma.is_finite();
        require(ok, "gamma", gamma, "finite and > 1")?;
        let critical = 2.0 * (left.sound_speed(gamma) + right.sound_speed(gamma)) / (gamma - 1.0);
        let jump = right.velocity - left.velocity;
        if critical <= jump {
            let (critical_velocity_jump, velocity_jump) = (critical, jump);
            return Err(RiemannError::Vacuum {
                critical_velocity_jump,
                velocity_jump,
            });
        }
        let p = solve_star_pressure(&left, &right, gamma)?;
        let fl = pressure_function(p, &left, gamma).0;
        let fr = pressure_function(p, &right, gamma).0;
        let u = 0.5 * (left.velocity + right.velocity) + 0.5 * (fr - fl);
        Ok(Self {
            gamma,
            left: Side::new(left, p, u, gamma),
            right: Side::new(right.mirrored(), p, -u, gamma),
        })
    }

    /// Pressure $p^*$ in the star region.
    pub fn star_pressure(&self) -> f64 {
        self.left.star.pressure
    }

    /// Velocity $u^*$ in the star region (the contact speed).
    pub fn star_velocity(&self) -> f64 {
        self.left.star.velocity
    }

    /// Density $\rho^*_L$ between the left wave and the contact.
    pub fn star_density_left(&self) -> f64 {
        self.left.star.density
    }

    /// Density $\rho^*_R$ between the contact and the right wave.
    pub fn star_density_right(&self) -> f64 {
        self.right.star.density
    }

    /// Slowest and fastest signal speeds of the fan (left shock speed or left rarefaction HEAD
    /// speed; right likewise).
    pub fn wave_speed_bounds(&self) -> (f64, f64) {
        (self.left.outer_speed(), -self.right.outer_speed())
    }

    /// State at similarity coordinate `xi` $= (x - x_0)/t$; a NaN `xi` gives all-NaN fields.
    pub fn sample(&self, xi: f64) -> State {
        if xi.is_nan() {
            State::new(f64::NAN, f64::NAN, f64::NAN)
        } else if xi <= self.star_velocity() {
            self.left.sample(xi, self.gamma)
        } else {
            self.right.sample(-xi, self.gamma).mirrored()
        }
    }
}

/// The periodic tube [0, L): left state on [0, interface), right on [interface, L).
/// It holds two Riemann problems: left|right at x = interface, and right|left at x = 0 ≡ L.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PeriodicTube {
    length: f64,
    interface: f64,
    left: State,
    right: State,
    fan_a: ExactRiemann,
    fan_b: ExactRiemann,
    validity_time: f64,
}

impl PeriodicTube {
    /// Tube of `length` L with the left|right discontinuity at `interface` (0 < x0 < L).
    pub fn new(
        length: f64,
        interface: f64,
        left: State,
        right: State,
        gamma: f64,
    ) -> Result<Self, RiemannError> {
        let ok = length > 0.0 && length.is_finite();
        require(ok, "length", length, POSITIVE)?;
        let ok = interface > 0.0 && interface < length;
        require(ok, "interface", interface, "inside (0, length)")?;
        let fan_a = ExactRiemann::new(left, right, gamma)?;
        let fan_b = ExactRiemann::new(right, left, gamma)?;
        let (a_min, a_max) = fan_a.wave_speed_bounds();
        let (b_min, b_max) = fan_b.wave_speed_bounds();
        let meet = |gap: f64, closing: f64| match closing > 0.0 {
            true => gap / closing,
            false => f64::INFINITY,
        };
        let first = meet(interface, b_max - a_min);
        let validity_time = first.min(meet(length - interface, a_max - b_min));
        Ok(Self {
            length,
            interface,
            left,
            right,
            fan_a,
            fan_b,
            validity_time,
        })
    }

    /// Time at which the fans of the two problems first meet (could be f64::INFINITY if they
    /// never do).
    pub fn validity_time(&self) -> f64 {
        self.validity_time
    }

    /// Exact state at position x (any real x, wrapped periodically) and time t >= 0.
    /// Err(RiemannError::BeyondValidity { time, validity_time }) if t > validity_time.
    pub fn sample(&self, x: f64, t: f64) -> Result<State, RiemannError> {
        require(x.is_finite(), "position", x, "finite")?;
        require(t >= 0.0 && t.is_finite(), "time", t, "finite and >= 0")?;
        let validity_time = self.validity_time;
        if t > validity_time {
            return Err(RiemannError::BeyondValidity {
                time: t,
                validity_time,
            });
        }
        let (l, x0) = (self.length, self.interface);
        if t == 0.0 {
            let w = x.rem_euclid(l);
            return Ok(if w < x0 { self.left } else { self.right });
        }
        // Walk the circle from fan B's right edge: left gap, fan A, right gap, fan B.
        let (a_min, a_max) = self.fan_a.wave_speed_bounds();
        let (b_min, b_max) = self.fan_b.wave_speed_bounds();
        let s = (x - b_max * t).rem_euclid(l);
        let left_gap_end = x0 + (a_min - b_max) * t;
        let fan_a_end = left_gap_end + (a_max - a_min) * t;
        let right_gap_end = l + (b_min - b_max) * t;
        Ok(if s < left_gap_end {
            self.left
        } else if s < fan_a_end {
            self.fan_a.sample(a_min + (s - left_gap_end) / t)
        } else if s < right_gap_end {
            self.right
        } else {
            self.fan_b.sample(b_min + (s - right_gap_end) / t)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GAMMA: f64 = 1.4;

    fn st(density: f64, velocity: f64, pressure: f64) -> State {
        State::new(density, velocity, pressure)
    }

    fn sod() -> (State, State) {
        (st(1.0, 0.0, 1.0), st(0.125, 0.0, 0.1))
    }

    /// Largest absolute difference between the fields of two states.
    fn diff(a: State, b: State) -> f64 {
        let dd = (a.density - b.density).abs();
        dd.max((a.velocity - b.velocity).abs())
            .max((a.pressure - b.pressure).abs())
    }

    /// `actual` must round to Toro's `printed` value at its printed decimals (plus slack).
    fn assert_printed(what: &str, actual: f64, printed: &str) {
        let decimals = printed.split_once('.').map_or(0, |(_, frac)| frac.len()) as i32;
        let value: f64 = printed.parse().unwrap();
        let ok = (actual - value).abs() <= 0.5 * 10f64.powi(-decimals) * 1.001;
        assert!(ok, "{what}: {actual} vs printed {printed}");
    }

    fn star(rp: &ExactRiemann) -> [f64; 4] {
        let (p, u) = (rp.star_pressure(), rp.star_velocity());
        [p, u, rp.star_density_left(), rp.star_density_right()]
    }

    #[test]
    fn toro_table_4_2_star_states() {
        // Toro tables 4.1/4.2: left, right, printed [p*, u*, rho*L, rho*R].
        #[rustfmt::skip]
        let cases = [
            (st(1.0, 0.0, 1.0), st(0.125, 0.0, 0.1), ["0.30313", "0.92745", "0.42632", "0.26557"]),
            (st(1.0, -2.0, 0.4), st(1.0, 2.0, 0.4), ["0.00189", "0.00000", "0.02185", "0.02185"]),
            (st(1.0, 0.0, 1000.0), st(1.0, 0.0, 0.01), ["460.894", "19.5975", "0.57506", "5.99924"]),
            (st(1.0, 0.0, 0.01), st(1.0, 0.0, 100.0), ["46.0950", "-6.19633", "5.99242", "0.57511"]),
        ];
        let test5 = ["1691.64", "8.68975", "14.2823", "31.0426"];
        let names = ["p*", "u*", "rho*L", "rho*R"];
        let mut solved = Vec::new();
        for (i, (l, r, expect)) in cases.into_iter().enumerate() {
            let rp = ExactRiemann::new(l, r, GAMMA).expect("Toro test solves");
            for ((name, got), printed) in names.iter().zip(star(&rp)).zip(expect) {
                assert_printed(&format!("test {} {name}", i + 1), got, printed);
            }
            solved.push(rp);
        }
        // Test 5 collides the shocked states of tests 3 and 4. From the unrounded states it
        // reproduces every printed digit; from the 6-digit inputs of table 4.1 it is within 5e-6.
        let (a, b) = (solved[2], solved[3]);
        let left = st(a.star_density_right(), a.star_velocity(), a.star_pressure());
        let right = st(b.star_density_left(), b.star_velocity(), b.star_pressure());
        let chained = star(&ExactRiemann::new(left, right, GAMMA).unwrap());
        let l5 = st(5.99924, 19.5975, 460.894);
        let rounded = star(&ExactRiemann::new(l5, st(5.99242, -6.19633, 46.0950), GAMMA).unwrap());
        for (i, printed) in test5.into_iter().enumerate() {
            assert_printed(
                &format!("test 5 (chained) {}", names[i]),
                chained[i],
                printed,
            );
            let (name, got, e) = (names[i], rounded[i], printed.parse::<f64>().unwrap());
            assert!(((got - e) / e).abs() < 5e-6, "test 5 {name}: {got}");
        }
    }

    #[test]
    fn sampled_profile_conserves_mass_momentum_energy() {
        let (sod_l, sod_r) = sod();
        let blast = (st(1.0, 0.0, 1000.0), st(1.0, 0.0, 0.01), 40.0, 16_000_000);
        for (l, r, h, n) in [(sod_l, sod_r, 2.0, 4_000_000), blast] {
            let rp = ExactRiemann::new(l, r, GAMMA).unwrap();
            // Midpoint rule on [-h, h] at t = 1 (x = xi); the far states stay untouched.
            let dx = 2.0 * h / n as f64;
            let (mut mass, mut momentum, mut energy) = (0.0, 0.0, 0.0);
            for i in 0..n {
                let s = rp.sample(-h + (i as f64 + 0.5) * dx);
                let e = s.specific_energy(GAMMA) + 0.5 * s.velocity * s.velocity;
                mass += s.density * dx;
                momentum += s.density * s.velocity * dx;
                energy += s.density * e * dx;
            }
            // Far velocities vanish: mass and energy fluxes cancel, momentum gains (p_L - p_R) t.
            let e = |s: State| s.density * s.specific_energy(GAMMA);
            let m0 = h * (l.density + r.density);
            let (p0, e0) = (l.pressure - r.pressure, h * (e(l) + e(r)));
            assert!(((mass - m0) / m0).abs() < 1e-6, "mass {mass} vs {m0}");
            let ok = ((momentum - p0) / p0).abs() < 1e-6;
            assert!(ok, "momentum {momentum} vs {p0}");
            assert!(((energy - e0) / e0).abs() < 1e-6, "energy {energy} vs {e0}");
        }
    }

    #[test]
    fn sod_shock_satisfies_rankine_hugoniot() {
        let (l, r) = sod();
        let rp = ExactRiemann::new(l, r, GAMMA).unwrap();
        let s = rp.wave_speed_bounds().1;
        assert!((s - 1.75216).abs() < 5e-6, "Sod shock speed {s}");
        let (behind, ahead) = (rp.sample(s - 1e-9), rp.sample(s + 1e-9));
        assert_eq!(ahead, r);
        assert!(behind.pressure > 2.0 * ahead.pressure);
        // Mass, momentum and energy fluxes in the shock frame.
        let flux = |q: State| {
            let w = q.velocity - s;
            let h = q.specific_energy(GAMMA) + q.pressure / q.density;
            let m = q.density * w;
            [m, m * w + q.pressure, m * (h + 0.5 * w * w)]
        };
        for (a, b) in flux(behind).into_iter().zip(flux(ahead)) {
            assert!((a - b).abs() < 1e-12 * (1.0 + a.abs()), "{a} vs {b}");
        }
    }

    #[test]
    fn rarefaction_fan_is_continuous_at_head_and_tail() {
        let (l, r) = sod();
        let rp = ExactRiemann::new(l, r, GAMMA).unwrap();
        let Wave::Rarefaction { head, tail } = rp.left.wave else {
            panic!("Sod has a left rarefaction")
        };
        assert!((head + GAMMA.sqrt()).abs() < 1e-15);
        assert!(diff(rp.sample(head + 1e-9), l) < 1e-6);
        assert!(diff(rp.sample(tail - 1e-9), rp.sample(tail + 1e-9)) < 1e-6);
        assert!((rp.sample(tail + 1e-9).density - rp.star_density_left()).abs() < 1e-12);
        // Test 2 is symmetric: two mirror-image rarefactions.
        let rp2 = ExactRiemann::new(st(1.0, -2.0, 0.4), st(1.0, 2.0, 0.4), GAMMA).unwrap();
        for xi in [0.3, 1.0, 2.5] {
            assert!(diff(rp2.sample(xi), rp2.sample(-xi).mirrored()) < 1e-12);
        }
    }

    #[test]
    fn double_rarefaction_matches_closed_form_up_to_near_vacuum() {
        // Symmetric two-rarefaction: p* = p (1 - (gamma-1) du / (4 c))^(2 gamma / (gamma-1)).
        let c = GAMMA.sqrt();
        for du in [4.0, 11.0, 11.8] {
            let rp = ExactRiemann::new(st(1.0, -du / 2.0, 1.0), st(1.0, du / 2.0, 1.0), GAMMA);
            let rp = rp.unwrap();
            let want = (1.0 - (GAMMA - 1.0) * du / (4.0 * c)).powf(2.0 * GAMMA / (GAMMA - 1.0));
            let p = rp.star_pressure();
            assert!(((p - want) / want).abs() < 1e-9, "du = {du}: {p} vs {want}");
            assert!(rp.star_velocity().abs() < 1e-12);
        }
    }

    #[test]
    fn vacuum_generating_states_are_rejected() {
        match ExactRiemann::new(st(1.0, -20.0, 1.0), st(1.0, 20.0, 1.0), GAMMA) {
            Err(RiemannError::Vacuum {
                critical_velocity_jump: c,
                velocity_jump: j,
            }) => {
                assert!((c - 10.0 * GAMMA.sqrt()).abs() < 1e-12);
                assert_eq!(j, 40.0);
            }
            other => panic!("expected vacuum, got {other:?}"),
        }
    }

    #[test]
    fn invalid_inputs_give_errors() {
        let (l, r) = sod();
        let (nan, inf) = (f64::NAN, f64::INFINITY);
        #[rustfmt::skip]
        let cases = [
            ((st(0.0, 0.0, 1.0), r, GAMMA), "left density"),
            ((st(inf, 0.0, 1.0), r, GAMMA), "left density"),
            ((l, st(0.125, nan, 0.1), GAMMA), "right velocity"),
            ((l, st(0.125, 0.0, -0.1), GAMMA), "right pressure"),
            ((l, r, 1.0), "gamma"),
            ((l, r, nan), "gamma"),
        ];
        for ((left, right, gamma), want) in cases {
            match ExactRiemann::new(left, right, gamma) {
                Err(RiemannError::InvalidInput { name, .. }) => assert_eq!(name, want),
                other => panic!("expected invalid {want}, got {other:?}"),
            }
        }
        let err = PeriodicTube::new(1.0, 1.0, l, r, GAMMA).unwrap_err();
        let msg = "invalid interface = 1: must be inside (0, length)";
        assert_eq!(err.to_string(), msg);
        assert!(PeriodicTube::new(f64::NAN, 0.5, l, r, GAMMA).is_err());
        let tube = PeriodicTube::new(1.0, 0.5, l, r, GAMMA).unwrap();
        let name_of = |res: Result<State, RiemannError>| match res {
            Err(RiemannError::InvalidInput { name, .. }) => name,
            _ => "",
        };
        assert_eq!(name_of(tube.sample(f64::NAN, 0.0)), "position");
        assert_eq!(name_of(tube.sample(0.1, -1e-3)), "time");
        assert_eq!(name_of(tube.sample(0.1, f64::NAN)), "time");
    }

    #[test]
    fn sod_tube_validity_and_superposition() {
        let (l, r) = sod();
        let tube = PeriodicTube::new(1.0, 0.5, l, r, GAMMA).unwrap();
        let tv = tube.validity_time();
        assert!((tv - 0.14268).abs() < 5e-6, "validity {tv}");
        match tube.sample(0.3, 0.2) {
            Err(e @ RiemannError::BeyondValidity { .. }) => {
                let want = RiemannError::BeyondValidity {
                    time: 0.2,
                    validity_time: tv,
                };
                assert_eq!(e, want);
                let msg = e.to_string();
                assert!(msg.contains("0.2 ") && msg.contains("0.14268"), "{msg}");
            }
            other => panic!("expected BeyondValidity, got {other:?}"),
        }
        assert_eq!(tube.sample(0.0, 0.0), Ok(l));
        assert_eq!(tube.sample(0.5, 0.0), Ok(r));
        assert_eq!(tube.sample(-0.25, 0.0), Ok(r));
        for x in [0.03, 0.31, 0.52, 0.77, 0.99] {
            let a = tube.sample(x, 0.1).unwrap();
            assert!(diff(a, tube.sample(x + 1.0, 0.1).unwrap()) < 1e-9);
            assert!(diff(a, tube.sample(x - 3.0, 0.1).unwrap()) < 1e-9);
        }
        assert_eq!(tube.sample(0.25, 0.01), Ok(l));
        assert_eq!(tube.sample(0.75, 0.01), Ok(r));
        let fan_a = ExactRiemann::new(l, r, GAMMA).unwrap();
        let fan_b = ExactRiemann::new(r, l, GAMMA).unwrap();
        let t = 0.05;
        // (x, xi of x in its fan, fan): just right of 0 in B's star region (B's rarefaction
        // spans xi in [0.0702, 1.1832]), inside B's rarefaction, just left of L between B's
        // shock and contact, and inside A's rarefaction.
        let probes = [
            (1e-3, 0.02, fan_b),
            (0.03, 0.6, fan_b),
            (-0.08, -1.6, fan_b),
        ];
        for (x, xi, fan) in probes.into_iter().chain([(0.47, -0.6, fan_a)]) {
            let (got, want) = (tube.sample(x, t).unwrap(), fan.sample(xi));
            assert!(diff(got, want) < 1e-12, "x = {x}: {got:?} vs {want:?}");
        }
        assert!(
            diff(fan_b.sample(0.6), fan_b.sample(0.5)) > 1e-3,
            "probe is inside the fan"
        );
        // Off-centre interface: the left rarefaction heads (speed c_L each way) meet first.
        let off = PeriodicTube::new(1.0, 0.3, l, r, GAMMA).unwrap();
        let expect = 0.3 / (2.0 * GAMMA.sqrt());
        assert!((off.validity_time() - expect).abs() < 1e-12);
    }

    #[test]
    fn supersonic_contact_is_advected_around_the_tube() {
        // Pure contact moving at u = 5 (faster than sound): exact solution is rho0(x - u t).
        let (l, r) = (st(1.0, 5.0, 1.0), st(0.5, 5.0, 1.0));
        let tube = PeriodicTube::new(1.0, 0.5, l, r, GAMMA).unwrap();
        let t = 0.1;
        assert!(tube.validity_time() > t);
        for x in [0.1, 0.45, 0.52, 0.7, 0.98, 1.3] {
            let shifted = (x - 5.0 * t).rem_euclid(1.0);
            let want = if shifted < 0.5 { l } else { r };
            assert!(diff(tube.sample(x, t).unwrap(), want) < 1e-9, "x = {x}");
        }
    }
}
