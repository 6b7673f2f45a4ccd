//! The exact solution of a smooth periodic sound wave: an isentropic simple wave moving
//! to the right, exact until it steepens into a shock, and its linear limit.
//!
//! **Initial state.** On the periodic tube $[0, L)$ with $n$ whole wavelengths,
//! $k = 2\pi n / L$, background $\rho_0, P_0, v_0$, $c_0 = \sqrt{\gamma P_0/\rho_0}$ and
//! amplitude $A \in (0, 1)$:
//! $$\rho(x) = \rho_0 (1 + A \sin kx),\quad P = P_0 (\rho/\rho_0)^\gamma,\quad
//!   c = c_0 (\rho/\rho_0)^{(\gamma-1)/2},\quad v = v_0 + \frac{2 (c - c_0)}{\gamma - 1},$$
//! so the entropy and the left-moving Riemann invariant $v - 2c/(\gamma-1)$ are uniform:
//! the wave is a simple wave that moves only to the right. To first order in $A$ this is
//! the linear travelling wave $\rho_0 (1 + A \sin\theta)$, $v = v_0 + c_0 A \sin\theta$,
//! $P = P_0 + \rho_0 c_0^2 A \sin\theta$, $\theta = k (x - (v_0 + c_0) t)$
//! ([`SimpleWave::linear`]).
//!
//! **Exact solution.** Each point $\xi$ of the initial profile moves with the
//! characteristic speed $s(\xi) = v(\xi) + c(\xi)$, carrying its state: the state at
//! $(x, t)$ is the initial state at the root $\xi$ of $\xi + s(\xi)\,t = x$. The root is
//! unique while $1 + s'(\xi)\,t > 0$ everywhere, that is before the break time
//! $$t_b = \Big[\max_\xi \big(-s'(\xi)\big)\Big]^{-1},\quad
//!   s'(\xi) = \tfrac{\gamma+1}{2}\, c_0 A k\, (\rho/\rho_0)^{(\gamma-3)/2} \cos k\xi,$$
//! when the first shock forms, about $2/((\gamma+1) c_0 A k)$. Past it there is no
//! smooth solution and [`SimpleWave::sample`] refuses. The root is found by Newton's
//! method on $d = \xi - (x - s_0 t)$, $s_0 = v_0 + c_0$, kept inside the bracket
//! $|d| \le t \max|s - s_0|$.
//!
//! **Placement.** The mass on $[0, x)$ is
//! $M(x) = \rho_0 \big(x + (1 - \cos kx)\,A/k\big)$, which [`SimpleWave::mass_to`]
//! gives and [`SimpleWave::position_of_mass`] inverts (Newton, $M' = \rho > 0$).

use crate::gas::FluidState;

/// A right-moving isentropic sound wave on a periodic tube (see the module's
/// documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimpleWave {
    /// Adiabatic index $\gamma$.
    pub gamma: f64,
    /// Background density $\rho_0$.
    pub density: f64,
    /// Background pressure $P_0$.
    pub pressure: f64,
    /// Background velocity $v_0$.
    pub velocity: f64,
    /// Relative density amplitude $A$.
    pub amplitude: f64,
    /// Wavenumber $k = 2\pi n / L$.
    pub wavenumber: f64,
    /// Background sound speed $c_0$.
    pub sound_speed: f64,
    /// Break time $t_b$ (infinite for $A = 0$).
    pub break_time: f64,
}

/// The wave has steepened into a shock: no smooth exact solution exists past $t_b$.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error(
    "time {} is past the break time {break_time:.6} of the sound wave (a shock forms \
     then, and the smooth exact solution ends)",
    crate::Shortest(*time)
)]
pub struct WaveBreaks {
    /// Requested time.
    pub time: f64,
    /// The break time $t_b$.
    pub break_time: f64,
}

impl SimpleWave {
    /// The wave of background `background`, amplitude `amplitude` and `wavelengths`
    /// wavelengths on a tube of `length`.
    pub fn new(
        background: FluidState,
        amplitude: f64,
        wavelengths: u32,
        length: f64,
        gamma: f64,
    ) -> SimpleWave {
        let mut wave = SimpleWave {
            gamma,
            density: background.density,
            pressure: background.pressure,
            velocity: background.velocity,
            amplitude,
            wavenumber: std::f64::consts::TAU * wavelengths as f64 / length,
            sound_speed: background.sound_speed(gamma),
            break_time: f64::INFINITY,
        };
        wave.break_time = wave.steepest_compression().recip();
        wave
    }

    /// The wave of a scene's `[wave]` table on its tube.
    pub fn of_scene(wave: &crate::scene::SoundWave, length: f64, gamma: f64) -> SimpleWave {
        SimpleWave::new(
            wave.background(),
            wave.amplitude,
            wave.wavelengths,
            length,
            gamma,
        )
    }

    /// $\max_\xi (-s'(\xi))$: sampled on 4096 phases, then refined by golden section.
    fn steepest_compression(&self) -> f64 {
        if self.amplitude == 0.0 {
            return 0.0;
        }
        let k = self.wavenumber;
        let slope = |theta: f64| -self.speed(theta / k).1;
        let count = 4096;
        let step = std::f64::consts::TAU / count as f64;
        let best = (0..count)
            .map(|j| j as f64 * step)
            .max_by(|x, y| slope(*x).total_cmp(&slope(*y)))
            .unwrap_or(std::f64::consts::PI);
        let (mut lo, mut hi) = (best - step, best + step);
        let ratio = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..80 {
            let (x1, x2) = (hi - ratio * (hi - lo), lo + ratio * (hi - lo));
            if slope(x1) > slope(x2) {
                hi = x2;
            } else {
                lo = x1;
            }
        }
        slope(0.5 * (lo + hi))
    }

    /// The initial state at `x`.
    pub fn initial(&self, x: f64) -> FluidState {
        let ratio = 1.0 + self.amplitude * (self.wavenumber * x).sin();
        let g = self.gamma;
        let c = self.sound_speed * ratio.powf(0.5 * (g - 1.0));
        FluidState {
            density: self.density * ratio,
            velocity: self.velocity + 2.0 * (c - self.sound_speed) / (g - 1.0),
            pressure: self.pressure * ratio.powf(g),
        }
    }

    /// The characteristic speed $s = v + c$ of the initial state at `x`, and its
    /// derivative $s'$.
    fn speed(&self, x: f64) -> (f64, f64) {
        let (a, g, k) = (self.amplitude, self.gamma, self.wavenumber);
        let (sin, cos) = (k * x).sin_cos();
        let ratio = 1.0 + a * sin;
        let c = self.sound_speed * ratio.powf(0.5 * (g - 1.0));
        let speed =
            self.velocity + self.sound_speed + (g + 1.0) / (g - 1.0) * (c - self.sound_speed);
        let slope = 0.5 * (g + 1.0) * self.sound_speed * ratio.powf(0.5 * (g - 3.0)) * a * k * cos;
        (speed, slope)
    }

    /// The exact state at `x` and time `t` ≥ 0, before the break time.
    pub fn sample(&self, x: f64, t: f64) -> Result<FluidState, WaveBreaks> {
        if t > self.break_time {
            return Err(WaveBreaks {
                time: t,
                break_time: self.break_time,
            });
        }
        if t == 0.0 {
            return Ok(self.initial(x));
        }
        let base = self.velocity + self.sound_speed;
        let origin = x - base * t;
        // |s - s0| is largest where the density is: c - c0 at ratio 1 ± A.
        let g = self.gamma;
        let spread = (g + 1.0) / (g - 1.0)
            * self.sound_speed
            * ((1.0 - self.amplitude).powf(0.5 * (g - 1.0)) - 1.0)
                .abs()
                .max((1.0 + self.amplitude).powf(0.5 * (g - 1.0)) - 1.0);
        let (mut lo, mut hi) = (-spread * t, spread * t);
        let mut d = 0.0;
        for _ in 0..200 {
            let (speed, slope) = self.speed(origin + d);
            let residual = d + (speed - base) * t;
            if residual > 0.0 {
                hi = d;
            } else {
                lo = d;
            }
            let newton = d - residual / (1.0 + slope * t);
            let next = if newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            let converged = (next - d).abs() <= 4.0 * f64::EPSILON * (1.0 + x.abs());
            d = next;
            if converged || lo == hi {
                break;
            }
        }
        Ok(self.initial(origin + d))
    }

    /// The linear travelling wave at `x` and `t`: the first order in $A$ of the exact
    /// wave.
    pub fn linear(&self, x: f64, t: f64) -> FluidState {
        let c0 = self.sound_speed;
        let wave = self.amplitude * (self.wavenumber * (x - (self.velocity + c0) * t)).sin();
        FluidState {
            density: self.density * (1.0 + wave),
            velocity: self.velocity + c0 * wave,
            pressure: self.pressure + self.density * c0 * c0 * wave,
        }
    }

    /// The mass $M(x)$ on $[0, x)$ at $t = 0$.
    pub fn mass_to(&self, x: f64) -> f64 {
        let k = self.wavenumber;
        self.density * (x + (1.0 - (k * x).cos()) * self.amplitude / k)
    }

    /// The position $x$ with $M(x) = q$, for $q$ in $[0, M(L)]$.
    pub fn position_of_mass(&self, q: f64) -> f64 {
        let mut x = q / self.density;
        for _ in 0..100 {
            let step = (self.mass_to(x) - q) / self.initial(x).density;
            x -= step;
            if step.abs() <= 2.0 * f64::EPSILON * (1.0 + x.abs()) {
                break;
            }
        }
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wave(amplitude: f64) -> SimpleWave {
        SimpleWave::new(FluidState::new(1.0, 0.0, 0.6), amplitude, 1, 1.0, 5.0 / 3.0)
    }

    #[test]
    fn the_initial_state_is_isentropic_and_has_one_riemann_invariant() {
        let w = wave(1e-2);
        assert!((w.sound_speed - 1.0).abs() < 1e-15);
        for j in 0..64 {
            let x = j as f64 / 64.0;
            let s = w.initial(x);
            let entropy = s.pressure / s.density.powf(w.gamma);
            assert!((entropy - 0.6).abs() < 1e-14, "{x}: {entropy}");
            let c = s.sound_speed(w.gamma);
            let invariant = s.velocity - 2.0 * c / (w.gamma - 1.0);
            assert!((invariant + 3.0).abs() < 1e-13, "{x}: {invariant}");
        }
    }

    #[test]
    fn characteristics_carry_the_initial_state() {
        let w = wave(1e-2);
        let t = 0.5 * w.break_time;
        for j in 0..97 {
            let xi = j as f64 / 97.0;
            let (speed, _) = w.speed(xi);
            let x = xi + speed * t;
            let got = w.sample(x, t).unwrap();
            let want = w.initial(xi);
            assert!((got.density - want.density).abs() < 1e-13, "{xi}");
            assert!((got.velocity - want.velocity).abs() < 1e-13, "{xi}");
        }
    }

    #[test]
    fn the_break_time_is_that_of_the_steepest_characteristics() {
        let w = wave(1e-2);
        let estimate = 2.0 / ((w.gamma + 1.0) * w.sound_speed * 1e-2 * w.wavenumber);
        assert!(
            (w.break_time / estimate - 1.0).abs() < 2e-2,
            "{}",
            w.break_time
        );
        assert!(w.sample(0.3, 0.999 * w.break_time).is_ok());
        assert!(w.sample(0.3, 1.001 * w.break_time).is_err());
        assert_eq!(wave(0.0).break_time, f64::INFINITY);
    }

    #[test]
    fn a_small_wave_is_the_linear_wave() {
        let w = wave(1e-4);
        let t = 0.7;
        for j in 0..50 {
            let x = j as f64 / 50.0;
            let (exact, linear) = (w.sample(x, t).unwrap(), w.linear(x, t));
            // The difference is second order: A^2 (k c t) at most.
            let bound = 1e-8 * (1.0 + w.wavenumber * t);
            assert!((exact.velocity - linear.velocity).abs() < bound, "{x}");
            assert!((exact.density - linear.density).abs() < bound, "{x}");
        }
    }

    #[test]
    fn the_mass_coordinate_is_inverted() {
        let w = wave(0.3);
        assert!((w.mass_to(1.0) - 1.0).abs() < 1e-15);
        for j in 0..=40 {
            let q = j as f64 / 40.0;
            let x = w.position_of_mass(q);
            assert!((w.mass_to(x) - q).abs() < 1e-15, "{q}: {x}");
        }
    }
}
