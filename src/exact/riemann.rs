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
//! use sph1d::exact::riemann::ExactRiemann;
//! use sph1d::gas::FluidState;
//! let left = FluidState { density: 1.0, velocity: 0.0, pressure: 1.0 };
//! let right = FluidState { density: 0.125, velocity: 0.0, pressure: 0.1 };
//! let sod = ExactRiemann::new(left, right, 1.4).unwrap();
//! assert!((sod.star_pressure() - 0.30313).abs() < 1e-5);
//! ```

use thiserror::Error;

use crate::gas::FluidState;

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
        "time {} is beyond the validity time {} of the periodic tube's exact solution (the \
         waves of its two Riemann problems meet then)",
        crate::Shortest(*time),
        crate::Shortest(*validity_time)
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

/// Checks that a state of the problem is physical, naming its fields in `names`.
fn validate(state: &FluidState, names: [&'static str; 3]) -> Fallible<()> {
    let (d, u, p) = (state.density, state.velocity, state.pressure);
    require(d > 0.0 && d.is_finite(), names[0], d, POSITIVE)?;
    require(u.is_finite(), names[1], u, "finite")?;
    require(p > 0.0 && p.is_finite(), names[2], p, POSITIVE)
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
    outer: FluidState,
    star: FluidState,
    wave: Wave,
}

impl Side {
    fn new(outer: FluidState, p: f64, u: f64, gamma: f64) -> Self {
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
        let star = FluidState::new(density, u, p);
        Self { outer, star, wave }
    }

    fn outer_speed(&self) -> f64 {
        match self.wave {
            Wave::Shock { speed } => speed,
            Wave::Rarefaction { head, .. } => head,
        }
    }

    /// Sample at `xi` on this side of the contact (`xi <= u*` in the side's frame).
    fn sample(&self, xi: f64, g: f64) -> FluidState {
        match self.wave {
            Wave::Shock { speed } if xi < speed => self.outer,
            Wave::Rarefaction { head, .. } if xi < head => self.outer,
            Wave::Rarefaction { tail, .. } if xi < tail => {
                let (k, c) = (self.outer, self.outer.sound_speed(g));
                let ratio = 2.0 / (g + 1.0) + (g - 1.0) / ((g + 1.0) * c) * (k.velocity - xi);
                FluidState {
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
fn pressure_function(p: f64, k: &FluidState, gamma: f64) -> (f64, f64) {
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
fn solve_star_pressure(l: &FluidState, r: &FluidState, gamma: f64) -> Fallible<f64> {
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
        let a = |k: &FluidState| 2.0 / ((gamma + 1.0) * k.density);
        let b = |k: &FluidState| (gamma - 1.0) / (gamma + 1.0) * k.pressure;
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
    pub fn new(left: FluidState, right: FluidState, gamma: f64) -> Result<Self, RiemannError> {
        validate(&left, ["left density", "left velocity", "left pressure"])?;
        validate(
            &right,
            ["right density", "right velocity", "right pressure"],
        )?;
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

    /// FluidState at similarity coordinate `xi` $= (x - x_0)/t$; a NaN `xi` gives all-NaN fields.
    pub fn sample(&self, xi: f64) -> FluidState {
        if xi.is_nan() {
            FluidState::new(f64::NAN, f64::NAN, f64::NAN)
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
    left: FluidState,
    right: FluidState,
    fan_a: ExactRiemann,
    fan_b: ExactRiemann,
    validity_time: f64,
}

impl PeriodicTube {
    /// Tube of `length` L with the left|right discontinuity at `interface` (0 < x0 < L).
    pub fn new(
        length: f64,
        interface: f64,
        left: FluidState,
        right: FluidState,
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

    /// The Riemann problem at the interface $x_0$, left | right.
    pub fn interface(&self) -> &ExactRiemann {
        &self.fan_a
    }

    /// Time at which the fans of the two problems first meet (could be f64::INFINITY if they
    /// never do).
    pub fn validity_time(&self) -> f64 {
        self.validity_time
    }

    /// Exact state at position x (any real x, wrapped periodically) and time t >= 0.
    /// Err(RiemannError::BeyondValidity { time, validity_time }) if t > validity_time.
    pub fn sample(&self, x: f64, t: f64) -> Result<FluidState, RiemannError> {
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
mod tests;
