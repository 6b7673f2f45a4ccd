//! SPH density, pressure forces and artificial viscosity.
//!
//! Slots are in cyclic position order, so the particles within reach of slot $i$ are the
//! slots next to it. Every loop is a parallel gather: slot $i$ writes only its own
//! entries, summing its neighbours in a fixed order, so results are bitwise identical
//! for any thread count.
//!
//! **Density** by summation over the particle's own support, self included:
//! $$\rho_i = \sum_j m_j W(|x_{ij}|, h_i).$$
//!
//! **Forces**, in the symmetric pairwise form with the kernel gradient averaged over
//! $h_i$ and $h_j$, $\nabla_i \bar W_{ij} = \tfrac12[\partial_r W(r_{ij}, h_i) +
//! \partial_r W(r_{ij}, h_j)]\,x_{ij}/r_{ij}$:
//! $$\frac{dv_i}{dt} = -\sum_j m_j \Bigl(\frac{P_i}{\rho_i^2} + \frac{P_j}{\rho_j^2} +
//! \Pi_{ij}\Bigr) \nabla_i \bar W_{ij}, \qquad
//! \frac{du_i}{dt} = \frac12 \sum_j m_j \Bigl(\frac{P_i}{\rho_i^2} + \frac{P_j}{\rho_j^2} +
//! \Pi_{ij}\Bigr) v_{ij} \nabla_i \bar W_{ij},$$
//! which conserve total momentum and total energy $\sum_i m_i(\tfrac12 v_i^2 + u_i)$
//! pair by pair. Monaghan (1992) viscosity, for approaching pairs ($v_{ij} x_{ij} < 0$):
//! $$\Pi_{ij} = \frac{-\alpha \bar c_{ij} \mu_{ij} + \beta \mu_{ij}^2}{\bar\rho_{ij}},
//! \qquad \mu_{ij} = \frac{\bar h_{ij} v_{ij} x_{ij}}{r_{ij}^2 + \epsilon \bar h_{ij}^2},$$
//! with bars for arithmetic means; $\Pi_{ij} = 0$ otherwise.
//!
//! The pair $(i, j)$ interacts when $r_{ij} < 2\max(h_i, h_j)$. Since $2h_j$ is the
//! distance from $j$ to its $k$-th nearest, a particle with $k$ or more others between
//! it and $i$ lies outside both supports, so slot $i$ looks at most $k$ slots to each
//! side, and stops earlier once $r_{ij} \ge 2 h_{\max}$.
//!
//! The loop also records each particle's largest signal velocity
//! $v^{\rm sig}_i = \max_j (c_i + c_j - 3\min(0, v_{ij} x_{ij}/r_{ij}))$ for the time step.

use rayon::prelude::*;

use crate::kernel::{Kernel, SUPPORT};
use crate::neighbors::periodic_separation;

/// Summed density of every slot. Slots must be in cyclic position order and every
/// support shorter than half the domain.
pub fn density_into<K: Kernel>(
    kernel: &K,
    position: &[f64],
    mass: &[f64],
    smoothing_length: &[f64],
    length: f64,
    density: &mut [f64],
) {
    let n = position.len();
    density
        .par_iter_mut()
        .enumerate()
        .with_min_len(crate::PAR_MIN_LEN)
        .for_each(|(i, rho)| {
            let h = smoothing_length[i];
            let reach = SUPPORT * h;
            let x = position[i];
            let mut sum = mass[i] * kernel.value(0.0, h);
            let mut j = i;
            for _ in 1..n {
                j = if j + 1 == n { 0 } else { j + 1 };
                let r = periodic_separation(x, position[j], length).abs();
                if r >= reach {
                    break;
                }
                sum += mass[j] * kernel.value(r, h);
            }
            let mut j = i;
            for _ in 1..n {
                j = if j == 0 { n - 1 } else { j - 1 };
                let r = periodic_separation(x, position[j], length).abs();
                if r >= reach {
                    break;
                }
                sum += mass[j] * kernel.value(r, h);
            }
            *rho = sum;
        });
}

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
    #[inline]
    pub fn pi(&self, approach: f64, r: f64, h_mean: f64, c_mean: f64, rho_mean: f64) -> f64 {
        if approach >= 0.0 {
            return 0.0;
        }
        let mu = h_mean * approach / (r * r + self.epsilon * h_mean * h_mean);
        (-self.alpha * c_mean * mu + self.beta * mu * mu) / rho_mean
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
    /// Largest smoothing length.
    pub max_smoothing_length: f64,
    /// Neighbour count $k$ that set the smoothing lengths.
    pub neighbors: usize,
    /// Domain length $L$.
    pub length: f64,
}

/// What the force loop writes, one entry per slot.
#[derive(Debug)]
pub struct ForceOutput<'a> {
    /// $dv_i/dt$.
    pub acceleration: &'a mut [f64],
    /// $du_i/dt$.
    pub energy_rate: &'a mut [f64],
    /// Largest signal velocity over the particle's pairs.
    pub signal_velocity: &'a mut [f64],
    /// Number of interacting pairs.
    pub neighbors: &'a mut [u32],
}

/// Accelerations, energy rates, signal velocities and pair counts of every slot.
pub fn forces_into<K: Kernel>(
    kernel: &K,
    viscosity: &Viscosity,
    input: &ForceInput,
    output: ForceOutput,
) {
    let n = input.position.len();
    let side = input.neighbors.min((n - 1) / 2);
    let max_reach = SUPPORT * input.max_smoothing_length;
    output
        .acceleration
        .par_iter_mut()
        .zip(output.energy_rate.par_iter_mut())
        .zip(output.signal_velocity.par_iter_mut())
        .zip(output.neighbors.par_iter_mut())
        .enumerate()
        .with_min_len(crate::PAR_MIN_LEN)
        .for_each(|(i, (((acc, dudt), vsig), count))| {
            let x = input.position[i];
            let v = input.velocity[i];
            let h = input.smoothing_length[i];
            let rho = input.density[i];
            let c = input.sound_speed[i];
            let pressure_term = input.pressure[i] / (rho * rho);
            let mut a_sum = 0.0;
            let mut du_sum = 0.0;
            let mut vsig_max = 2.0 * c;
            let mut pairs = 0u32;
            for forward in [true, false] {
                let mut j = i;
                for _ in 0..side {
                    j = match (forward, j) {
                        (true, j) if j + 1 == n => 0,
                        (true, j) => j + 1,
                        (false, 0) => n - 1,
                        (false, j) => j - 1,
                    };
                    let dx = periodic_separation(x, input.position[j], input.length);
                    let r = dx.abs();
                    if r >= max_reach {
                        break;
                    }
                    let hj = input.smoothing_length[j];
                    let dw = 0.5 * (kernel.derivative(r, h) + kernel.derivative(r, hj));
                    if dw == 0.0 || r == 0.0 {
                        continue;
                    }
                    pairs += 1;
                    let grad = dw * dx / r;
                    let rhoj = input.density[j];
                    let cj = input.sound_speed[j];
                    let vij = v - input.velocity[j];
                    let approach = vij * dx;
                    let pi = viscosity.pi(
                        approach,
                        r,
                        0.5 * (h + hj),
                        0.5 * (c + cj),
                        0.5 * (rho + rhoj),
                    );
                    let f = input.mass[j]
                        * (pressure_term + input.pressure[j] / (rhoj * rhoj) + pi)
                        * grad;
                    a_sum -= f;
                    du_sum += 0.5 * f * vij;
                    let w = (approach / r).min(0.0);
                    vsig_max = vsig_max.max(c + cj - 3.0 * w);
                }
            }
            *acc = a_sum;
            *dudt = du_sum;
            *vsig = vsig_max;
            *count = pairs;
        });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::CubicSpline;

    /// On a lattice of spacing $\Delta x$ the summed cubic spline is exactly 1 when
    /// $h/\Delta x$ is an integer (Poisson summation: its Fourier transform,
    /// $\mathrm{sinc}^4(kh/2)$, vanishes at every $k = 2\pi m/\Delta x$). With $h$ from
    /// $k$ neighbours, $h = (k/4)\Delta x$, so $k = 4, 8, 64$ give exact densities.
    #[test]
    fn uniform_lattice_density_is_exact() {
        let n = 1000;
        let length = 2.0;
        let rho0 = 1.7;
        let dx = length / n as f64;
        let position: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) * dx).collect();
        let mass = vec![rho0 * dx; n];
        for h in [1.0 * dx, 2.0 * dx, 16.0 * dx] {
            let smoothing_length = vec![h; n];
            let mut density = vec![0.0; n];
            density_into(
                &CubicSpline,
                &position,
                &mass,
                &smoothing_length,
                length,
                &mut density,
            );
            for &rho in &density {
                assert!((rho - rho0).abs() < 1e-10 * rho0, "h = {h}: {rho}");
            }
        }
    }

    #[test]
    fn viscosity_only_for_approaching_pairs() {
        let visc = Viscosity {
            alpha: 1.0,
            beta: 2.0,
            epsilon: 0.01,
        };
        assert_eq!(visc.pi(0.1, 0.1, 0.1, 1.0, 1.0), 0.0);
        assert!(visc.pi(-0.1, 0.1, 0.1, 1.0, 1.0) > 0.0);
    }
}
