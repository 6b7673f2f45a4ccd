//! The pressure forms of the force loop: how a pair's pressure terms use the kernel
//! gradient, chosen at compile time so that each form has its own loop. With
//! $g_i = \partial_r W(r_{ij}, h_i)\,\mathrm{sign}(x_{ij})$, $g_j$ likewise and
//! $\bar g = (g_i + g_j)/2$, the pair adds $-m_j F$ to $dv_i/dt$ and $m_j H v_{ij}$ to
//! $du_i/dt$: [`AveragedGradient`] with $h$ from a neighbour count, [`GradH`] with
//! $h = \eta m/\rho$ ([`crate::sph::smoothing`]).

use crate::lanes::Real;

/// How a pair's pressure terms use the kernel gradient, chosen at compile time so that
/// each form has its own loop. With $g_i = \partial_r W(r_{ij}, h_i)\,\mathrm{sign}(x_{ij})$,
/// $g_j$ likewise and $\bar g = (g_i + g_j)/2$, the pair adds $-m_j F$ to $dv_i/dt$ and
/// $m_j H v_{ij}$ to $du_i/dt$.
pub trait PairPressure: Copy + Send + Sync {
    /// The per-particle factor of the pressure terms, $P_i/\rho_i^2$ or
    /// $P_i/(\Omega_i\rho_i^2)$, of slot `i`.
    fn pressure_term(&self, i: usize, pressure: f64, density: f64) -> f64;

    /// $(m_j F, m_j H v_{ij})$ of a pair, from the two pressure terms, $\Pi_{ij}$, the
    /// kernel derivatives at $h_i$ and $h_j$, $\mathrm{sign}(x_{ij})$ and $v_{ij}$.
    #[allow(clippy::too_many_arguments)]
    fn pair<R: Real>(
        mj: R,
        pressure_term_i: R,
        pressure_term_j: R,
        pi: R,
        dw_i: R,
        dw_j: R,
        direction: R,
        vij: R,
    ) -> (R, R);
}

/// Smoothing lengths from the neighbour count: the averaged gradient of
/// [`crate::sph::hydro`], $F = (P_i/\rho_i^2 + P_j/\rho_j^2 + \Pi_{ij})\,\bar g$,
/// $H = (P_i/\rho_i^2 + \tfrac12\Pi_{ij})\,\bar g$.
#[derive(Clone, Copy, Debug, Default)]
pub struct AveragedGradient;

impl PairPressure for AveragedGradient {
    #[inline(always)]
    fn pressure_term(&self, _i: usize, pressure: f64, density: f64) -> f64 {
        pressure / (density * density)
    }

    #[inline(always)]
    fn pair<R: Real>(
        mj: R,
        pressure_term_i: R,
        pressure_term_j: R,
        pi: R,
        dw_i: R,
        dw_j: R,
        direction: R,
        vij: R,
    ) -> (R, R) {
        let grad = R::splat(0.5) * (dw_i + dw_j) * direction;
        (
            mj * (pressure_term_i + pressure_term_j + pi) * grad,
            mj * (pressure_term_i + R::splat(0.5) * pi) * grad * vij,
        )
    }
}

/// $h = \eta m/\rho$: the grad-h terms (Springel & Hernquist 2002, Price 2012),
/// $$F = \frac{P_i}{\Omega_i\rho_i^2}\,g_i + \frac{P_j}{\Omega_j\rho_j^2}\,g_j +
/// \Pi_{ij}\,\bar g, \qquad H = \frac{P_i}{\Omega_i\rho_i^2}\,g_i + \tfrac12\Pi_{ij}\,\bar g,$$
/// the equations of motion of the Lagrangian $\sum_i m_i(\tfrac12 v_i^2 - u_i(\rho_i))$
/// with $\rho_i$ and $h_i$ tied together, plus the viscosity with the averaged gradient.
/// The pair's $F$ is antisymmetric and its two $H$ add up to $F v_{ij}$, so momentum and
/// energy are conserved pair by pair.
#[derive(Clone, Copy, Debug)]
pub struct GradH<'a> {
    /// $\Omega_i$ of every slot.
    pub omega: &'a [f64],
}

impl PairPressure for GradH<'_> {
    #[inline(always)]
    fn pressure_term(&self, i: usize, pressure: f64, density: f64) -> f64 {
        pressure / (self.omega[i] * density * density)
    }

    #[inline(always)]
    fn pair<R: Real>(
        mj: R,
        pressure_term_i: R,
        pressure_term_j: R,
        pi: R,
        dw_i: R,
        dw_j: R,
        direction: R,
        vij: R,
    ) -> (R, R) {
        let (grad_i, grad_j) = (dw_i * direction, dw_j * direction);
        let grad = R::splat(0.5) * (grad_i + grad_j);
        let own = pressure_term_i * grad_i;
        (
            mj * (own + pressure_term_j * grad_j + pi * grad),
            mj * (own + R::splat(0.5) * pi * grad) * vij,
        )
    }
}
