//! Optional dissipation switches: a time-dependent viscosity coefficient per particle
//! and artificial conductivity. Each is computed only when the scene asks for it.
//!
//! **Viscosity switch** (Morris & Monaghan 1997). Each particle carries its own
//! $\alpha_i \in [\alpha_{\min}, \alpha_{\max}]$, raised by compression and decaying
//! elsewhere:
//! $$\frac{d\alpha_i}{dt} = -\frac{\alpha_i - \alpha_{\min}}{\tau_i} +
//! S_i\,(\alpha_{\max} - \alpha_i), \qquad \tau_i = \frac{h_i}{\ell c_i}, \qquad
//! S_i = \max(-(\nabla\cdot v)_i, 0),$$
//! with the SPH divergence
//! $(\nabla\cdot v)_i = -\frac{1}{\rho_i}\sum_j m_j v_{ij}\,\partial_r W(r_{ij}, h_i)\,
//! x_{ij}/r_{ij}$. With the rates frozen over a step, the update
//! $$\alpha_i^{n+1} = \frac{\alpha_i^n + \Delta t\,(\alpha_{\min}/\tau_i + S_i\alpha_{\max})}
//! {1 + \Delta t\,(1/\tau_i + S_i)}$$
//! is the backward-Euler step of this linear equation: stable for any $\Delta t$ and
//! never leaving $[\alpha_{\min}, \alpha_{\max}]$. The pair $(i, j)$ then uses
//! $\Pi_{ij}$ of [`crate::hydro::Viscosity`] with $\alpha = \alpha_{\max}$ scaled by
//! $\bar\alpha_{ij}/\alpha_{\max}$, $\bar\alpha_{ij} = (\alpha_i + \alpha_j)/2$, so the
//! quadratic term keeps the scene's ratio $\beta/\alpha_{\max}$.
//!
//! **Artificial conductivity** (Price 2008), added to the energy equation:
//! $$\Big(\frac{du_i}{dt}\Big)_{\rm cond} = \sum_j \frac{m_j}{\bar\rho_{ij}}\,
//! \tfrac12\alpha_u v^u_{ij}\,(u_i - u_j)\,\partial_r \bar W_{ij}, \qquad
//! v^u_{ij} = \sqrt{|P_i - P_j|/\bar\rho_{ij}},$$
//! with $\partial_r \bar W_{ij}$ the kernel derivative averaged over $h_i$ and $h_j$
//! ($\le 0$, so heat flows from high to low $u$). The term is antisymmetric in
//! $(i, j)$ once multiplied by $m_i$, so it conserves total energy pair by pair.
//!
//! Both loops are parallel gathers over the slots within $k$ places and $2h_{\max}$ of
//! slot $i$, summing in a fixed order: bitwise identical on any thread count.

use rayon::prelude::*;

use crate::kernel::Kernel;
use crate::neighbors::periodic_separation;

/// The viscosity coefficient of a pair, relative to the constant one: how the force loop
/// sees the switch. The constant case is a separate type, so its loop multiplies by a
/// compile-time 1.
pub trait PairViscosityScale: Copy + Send + Sync {
    /// The factor multiplying $\Pi_{ij}$ for slots `i` and `j`.
    fn scale(&self, i: usize, j: usize) -> f64;
}

/// Constant $\alpha$, $\beta$: the factor is 1.
#[derive(Clone, Copy, Debug, Default)]
pub struct ConstantViscosity;

impl PairViscosityScale for ConstantViscosity {
    #[inline(always)]
    fn scale(&self, _i: usize, _j: usize) -> f64 {
        1.0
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
    fn scale(&self, i: usize, j: usize) -> f64 {
        (self.alpha[i] + self.alpha[j]) * self.half_inverse_alpha_max
    }
}

/// Settings of the Morris & Monaghan switch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViscositySwitch {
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
    /// Neighbour count $k$.
    pub neighbors: usize,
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
        let side = self.neighbors.min((n - 1) / 2);
        let x = self.position[i];
        for forward in [true, false] {
            let mut j = i;
            for _ in 0..side {
                j = match (forward, j) {
                    (true, j) if j + 1 == n => 0,
                    (true, j) => j + 1,
                    (false, 0) => n - 1,
                    (false, j) => j - 1,
                };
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

impl ViscositySwitch {
    /// Advances every $\alpha_i$ by `dt` with the backward-Euler step above, the source
    /// from the velocity divergence of the current state. `divergence` is scratch.
    #[allow(clippy::too_many_arguments)]
    pub fn evolve_into<K: Kernel>(
        &self,
        kernel: &K,
        around: &Neighbourhood,
        velocity: &[f64],
        mass: &[f64],
        density: &[f64],
        sound_speed: &[f64],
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
                let v = velocity[i];
                let mut sum = 0.0;
                around.for_each_pair(i, |j, dx, r| {
                    sum += mass[j] * (v - velocity[j]) * kernel.derivative(r, h) * dx / r;
                });
                let divergence = -sum / density[i];
                let source = (-divergence).max(0.0);
                let inverse_tau = decay * sound_speed[i] / h;
                *a = (*a + dt * (alpha_min * inverse_tau + source * alpha_max))
                    / (1.0 + dt * (inverse_tau + source));
            });
    }
}

/// Adds the Price (2008) conductivity term with coefficient `alpha_u` to `energy_rate`.
#[allow(clippy::too_many_arguments)]
pub fn add_conductivity<K: Kernel>(
    kernel: &K,
    alpha_u: f64,
    around: &Neighbourhood,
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
            let (rho, p, u) = (density[i], pressure[i], specific_energy[i]);
            let mut sum = 0.0;
            around.for_each_pair(i, |j, _dx, r| {
                let hj = around.smoothing_length[j];
                let dw = 0.5 * (kernel.derivative(r, h) + kernel.derivative(r, hj));
                let rho_mean = 0.5 * (rho + density[j]);
                let signal = ((p - pressure[j]).abs() / rho_mean).sqrt();
                sum += mass[j] / rho_mean * signal * (u - specific_energy[j]) * dw;
            });
            *dudt += 0.5 * alpha_u * sum;
        });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::CubicSpline;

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
            neighbors: 8,
            reach: 2.0 * h[0],
            length: 1.0,
        };
        let density = vec![1.0; n];
        let sound_speed = vec![1.0; n];
        let switch = ViscositySwitch {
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
            switch.evolve_into(
                &CubicSpline,
                &around,
                &velocity,
                &mass,
                &density,
                &sound_speed,
                1e-2,
                &mut alpha,
            );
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
            switch.evolve_into(
                &CubicSpline,
                &around,
                &rest,
                &mass,
                &density,
                &sound_speed,
                1e-2,
                &mut alpha,
            );
        }
        assert!(alpha.iter().all(|&a| (a - 0.1).abs() < 1e-6 && a >= 0.1));
    }

    #[test]
    fn conductivity_conserves_energy_and_flows_from_hot_to_cold() {
        let n = 300;
        let (position, mass, h) = lattice(n, 1.0);
        let around = Neighbourhood {
            position: &position,
            smoothing_length: &h,
            neighbors: 8,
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
            &around,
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
    }
}
