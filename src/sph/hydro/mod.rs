//! SPH density, pressure forces and artificial viscosity.
//!
//! Slots are in cyclic position order, so the particles within reach of slot $i$ are the
//! slots next to it. Every loop is a parallel gather: the density loop's slot $i$, and the
//! force loop's tile of slots, write only their own entries, summing in an order fixed by
//! the slots (and the tile size) alone, so results are bitwise identical for any thread
//! count.
//!
//! **Density** by summation over the particle's own support, self included:
//! $$\rho_i = \sum_j m_j W(|x_{ij}|, h_i).$$
//!
//! **Forces**, in the symmetric pairwise form with the kernel gradient averaged over
//! $h_i$ and $h_j$, $\nabla_i \bar W_{ij} = \tfrac12[\partial_r W(r_{ij}, h_i) +
//! \partial_r W(r_{ij}, h_j)]\,x_{ij}/r_{ij}$:
//! $$\frac{dv_i}{dt} = -\sum_j m_j \Bigl(\frac{P_i}{\rho_i^2} + \frac{P_j}{\rho_j^2} +
//! \Pi_{ij}\Bigr) \nabla_i \bar W_{ij}, \qquad
//! \frac{du_i}{dt} = \sum_j m_j \Bigl(\frac{P_i}{\rho_i^2} + \frac12\Pi_{ij}\Bigr)
//! v_{ij} \nabla_i \bar W_{ij},$$
//! which conserve total momentum and total energy $\sum_i m_i(\tfrac12 v_i^2 + u_i)$
//! pair by pair (the pair's $P_i/\rho_i^2$ and $P_j/\rho_j^2$ terms go to $u_i$ and
//! $u_j$ respectively). The adiabatic part of $du_i/dt$ is proportional to $P_i \propto
//! u_i$, so $u_i$ cannot be driven below zero by a neighbour's pressure; the symmetric
//! split $\tfrac12(P_i/\rho_i^2 + P_j/\rho_j^2)$, which also conserves energy, sent the
//! low-pressure side of Toro's tests 3 to 5 ($P_L/P_R = 10^5$) to $u < 0$ in the first
//! step. Monaghan (1992) viscosity, for approaching pairs ($v_{ij} x_{ij} < 0$):
//! $$\Pi_{ij} = \frac{-\alpha \bar c_{ij} \mu_{ij} + \beta \mu_{ij}^2}{\bar\rho_{ij}},
//! \qquad \mu_{ij} = \frac{\bar h_{ij} v_{ij} x_{ij}}{r_{ij}^2 + \epsilon \bar h_{ij}^2},$$
//! with bars for arithmetic means; $\Pi_{ij} = 0$ otherwise. With `reconstruction`,
//! $v_{ij}$ in $\mu_{ij}$ and in the approach test is replaced by the velocities
//! reconstructed to the pair's midpoint, $\tilde v_{ij}$ ([`crate::sph::dissipation`]);
//! the energy equation keeps $v_{ij}$.
//!
//! The pair $(i, j)$ interacts when $r_{ij} < 2\max(h_i, h_j)$. Since $2h_j$ is the
//! distance from $j$ to its $k$-th nearest, a particle with $k$ or more others between
//! it and $i$ lies outside both supports. Both loops know where each support ends from
//! its support counts ([`crate::sph::neighbors::SupportCounts`]: the neighbour finder
//! gives them with $h$ from the neighbour count, the $h$ solve with $h = \eta m/\rho$).
//! The density loop sums eight slots side by side, each over the steps that the chunk's
//! widest support spans ([`densities_within`]). The force loop evaluates each pair once,
//! from its earlier slot: slot $i$ looks forward exactly as far as its last possible
//! partner, eight slots side by side (each over the steps of the chunk's widest forward
//! extent) where the steps stay inside the slot array. The pair's terms go to both
//! particles, summed in a fixed order per tile of slots ([`forces_into`]).
//! With $h = \eta m/\rho$ ([`crate::sph::smoothing`]) $k$ is the most slots any support spans
//! on one side, and the pressure terms take their grad-h form ([`crate::sph::hydro::GradH`]).
//!
//! The loop also records each particle's largest signal velocity
//! $v^{\rm sig}_i = \max_j (c_i + c_j - 3\min(0, v_{ij} x_{ij}/r_{ij}))$ for the time step.

mod density;
mod forces;
mod interacting;
mod pair;
mod pressure;
mod views;
mod viscosity;

pub use density::{densities_of, densities_within, density_within_into, widest};
pub use forces::{forces_into, forces_of_tiles, TILE};
pub use interacting::interacting_pairs_into;
pub use pair::{
    extent_block, pressure_terms_of, Extras, ForceFactors, ForceWorkspace, GradientSums,
    EXTENT_BLOCK,
};
pub use pressure::{AveragedGradient, GradH, PairPressure};
pub use views::{ForceInput, ForceOutput, Viscosity};
pub use viscosity::{ConstantViscosity, PairGeometry, PairViscosityScale, SwitchedViscosity};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::kernel::CubicSpline;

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
            let mut counts = crate::sph::neighbors::SupportCounts::default();
            counts.count_into(&position, &smoothing_length, length);
            let mut density = vec![0.0; n];
            density_within_into(
                &CubicSpline,
                &position,
                &mass,
                &smoothing_length,
                length,
                &counts,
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
