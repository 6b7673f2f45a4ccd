//! A smoothed start (`interface_width` $w > 0$): the two states of a scene joined across
//! both interfaces by the cumulative cubic spline instead of a jump.
//!
//! **Profile.** Each jump, at $x_c = x_0$ from the left state to the right one and at
//! $x_c = 0 \equiv L$ from the right state to the left one, becomes
//! $$q(x) = q_A + (q_B - q_A)\,S\big((x - x_c)/h_s\big), \qquad 2 h_s = R = w\,\Delta x_L,$$
//! for $q = \rho, v, P$, with $A$ the state below $x_c$, $B$ the one above,
//! $S(\xi) = \int_{-\infty}^{\xi} W(s, 1)\,ds$ the cumulative M4 spline
//! ([`CubicSpline::cumulative`], support $\pm 2$) and $\Delta x_L$ the left spacing of the
//! scene's placement ([`Scene::part_spacings`]). Each jump spans exactly $x_c \pm R$ (the
//! support radius $2h_s$ is $w$ left spacings); elsewhere the state is uniform, as the
//! scene checks that $2R \le \min(x_0, L - x_0)$.
//!
//! **Mass coordinate.** $S - H$ is odd ($H$ the unit step), so a smoothed jump moves no
//! mass past its support: $\int_{x_c - R}^{x} (\rho - \rho_{\rm sharp})\,dx =
//! (\rho_B - \rho_A)\,h_s E\big((x - x_c)/h_s\big)$ with $E(\xi) = \int_{-\infty}^{\xi}
//! (S - H)\,ds$ ([`CubicSpline::cumulative_excess`]), which vanishes beyond $\pm R$. The
//! total mass is the sharp start's, and the placement coordinate is the sharp start's
//! mass coordinate with that excess added near each jump,
//! $$M(x) = M_{\rm sharp}(x) + (\rho_B - \rho_A)\,h_s\,E\big((x - x_c)/h_s\big),$$
//! an antiderivative of $\rho$ that equals $M_{\rm sharp}$ wherever the state is uniform
//! (it is $\int_0^x \rho\,dx$ plus the constant $(\rho_L - \rho_R)\,h_s E(0)$, the mass the
//! wrap's jump moves across $x = 0$).
//!
//! **Lattice.** The cells are those of the sharp start's lattice in the placement's
//! coordinate, `interface_phase` $\varphi$ included (so the phase is an offset of the mass
//! lattice, as for a sharp start): cell $i$ is $[a_i, a_i + w_q)$ with
//! $a_i = a_0 + i\,w_q$, $w_q = Q/N$. For equal mass its edges and particle lie at
//! $M^{-1}(a_i)$, $M^{-1}(a_{i+1})$ and $x_i = M^{-1}(a_i + w_q/2)$, i.e.
//! $x_i = M^{-1}((i + \tfrac12)\,m + a_0)$ with $m = w_q$, found by Newton's method on the
//! piecewise polynomial $M(x)$ inside the bracket $x_c \pm R$, with bisection when a step
//! leaves it. For equal spacing $w_q = L/N$ in $x$, and the cell's mass is $\int \rho\,dx$.
//! Slot 0 holds the leftmost particle: when the wrap's jump carries a cell's midpoint
//! across $x = 0$, the cells are counted from the first one to the right of it.
//!
//! **States.** A cell clear of both jumps is the sharp lattice's cell bit for bit. A cell
//! that reaches into a jump takes its mass-weighted state: $m v = \int \rho v\,dx$ and
//! $m u = \int P/(\gamma - 1)\,dx + \big(\int \tfrac12 \rho v^2\,dx - \tfrac12 m v^2\big)$
//! over the cell, integrated exactly (seven-point Gauss–Legendre between the spline's
//! knots $x_c + k h_s$, exact for the degree-12 polynomials $\tfrac12 \rho v^2$). Total
//! mass, momentum and energy are then the exact integrals of the smoothed profile, as
//! the sharp lattice's are of the sharp one; where cells are narrow against $R$, $v$ and
//! $u$ approach the profile's values at $x_i$.

use super::Lattice;
use crate::gas::FluidState;
use crate::particles::Particles;
use crate::scene::{Region, Scene};
use crate::sph::kernel::CubicSpline;

/// The particles of a smoothed two-state start.
pub(super) fn place(scene: &Scene) -> Particles {
    let regions = scene.regions();
    let start = SmoothedStart::of(scene, &regions);
    Particles::placed(scene.particles, |slot| start.cell(slot))
}

/// Newton steps (or bisections, which halve the bracket) of the solve for $M^{-1}$: 60
/// bisections shrink $2R$ below the round-off of $R$.
const MAX_ITERATIONS: usize = 100;

/// Nodes and weights of seven-point Gauss–Legendre quadrature on $[-1, 1]$, exact for
/// polynomials of degree 13.
pub(super) const GAUSS_LEGENDRE_7: [(f64, f64); 7] = [
    (-0.949_107_912_342_758_5, 0.129_484_966_168_869_7),
    (-0.741_531_185_599_394_4, 0.279_705_391_489_276_7),
    (-0.405_845_151_377_397_2, 0.381_830_050_505_118_9),
    (0.0, 0.417_959_183_673_469_4),
    (0.405_845_151_377_397_2, 0.381_830_050_505_118_9),
    (0.741_531_185_599_394_4, 0.279_705_391_489_276_7),
    (0.949_107_912_342_758_5, 0.129_484_966_168_869_7),
];

/// One smoothed jump, from state `below` to state `above` across `centre`.
#[derive(Clone, Copy, Debug)]
struct Jump {
    /// $x_c$: 0, $x_0$ or $L$ (the wrap seen from both ends of the tube).
    centre: f64,
    /// The placement coordinate of $x_c$ in the sharp start: $0$, $Q_L$, $Q$.
    coordinate: f64,
    /// State $A$ below $x_c$.
    below: FluidState,
    /// State $B$ above $x_c$.
    above: FluidState,
}

impl Jump {
    /// $A + (B - A)\,s$ in $\rho$, $v$ and $P$.
    fn blend(&self, s: f64) -> FluidState {
        let (a, b) = (self.below, self.above);
        FluidState::new(
            a.density + (b.density - a.density) * s,
            a.velocity + (b.velocity - a.velocity) * s,
            a.pressure + (b.pressure - a.pressure) * s,
        )
    }
}

/// The smoothed profile on the sharp start's lattice (see the module's documentation).
pub(super) struct SmoothedStart<'a> {
    lattice: Lattice<'a>,
    /// The jumps at 0, $x_0$ and $L$, in that order.
    jumps: [Jump; 3],
    /// $R = w\,\Delta x_L$.
    radius: f64,
    /// $h_s = R/2$.
    scale: f64,
    /// The sharp lattice's index of the cell in slot 0.
    first: i64,
}

impl<'a> SmoothedStart<'a> {
    pub(super) fn of(scene: &'a Scene, regions: &'a [Region]) -> SmoothedStart<'a> {
        let lattice = Lattice::of(scene, regions);
        let (left, right) = match regions {
            [left, right] => (left.state(), right.state()),
            _ => {
                let nan = FluidState::new(f64::NAN, f64::NAN, f64::NAN);
                (nan, nan)
            }
        };
        let interface = regions.first().map_or(f64::NAN, |r| r.to);
        let coordinate = |j: usize| lattice.starts.get(j).copied().unwrap_or(f64::NAN);
        let jumps = [
            (0.0, coordinate(0), right, left),
            (interface, coordinate(1), left, right),
            (scene.length, lattice.total(), right, left),
        ]
        .map(|(centre, coordinate, below, above)| Jump {
            centre,
            coordinate,
            below,
            above,
        });
        let radius = scene.interface_radius();
        let mut start = SmoothedStart {
            lattice,
            jumps,
            radius,
            scale: 0.5 * radius,
            first: 0,
        };
        start.first = start.first_cell();
        start
    }

    /// The smallest sharp index whose cell's midpoint lies at $x \ge 0$: its
    /// coordinate is at least that of $x = 0$, $(\rho_L - \rho_R) h_s E(0)$ for equal mass.
    fn first_cell(&self) -> i64 {
        let origin = self.local_coordinate(&self.jumps[0], 0.0);
        let (start, width) = (self.lattice.start, self.lattice.width);
        let midpoint = |i: i64| start + (i as f64 + 0.5) * width;
        let mut first = ((origin - start) / width - 0.5).ceil() as i64;
        for _ in 0..4 {
            if midpoint(first) < origin {
                first += 1;
            } else if midpoint(first - 1) >= origin {
                first -= 1;
            }
        }
        first
    }

    /// The placement coordinate at $x_c + y$, $|y| \le R$, relative to the jump's
    /// sharp coordinate: $M - M(x_c)_{\rm sharp}$ for equal mass, $y$ for equal spacing.
    fn local_coordinate(&self, jump: &Jump, y: f64) -> f64 {
        if !self.lattice.by_mass {
            return y;
        }
        let side = if y < 0.0 { jump.below } else { jump.above };
        let excess = (jump.above.density - jump.below.density)
            * self.scale
            * CubicSpline::cumulative_excess(y / self.scale);
        side.density * y + excess
    }

    /// The range of the placement coordinate that `jump` covers, $x_c \pm R$.
    fn covers(&self, jump: &Jump) -> (f64, f64) {
        let (lower, upper) = match self.lattice.by_mass {
            true => (jump.below.density, jump.above.density),
            false => (1.0, 1.0),
        };
        (
            jump.coordinate - lower * self.radius,
            jump.coordinate + upper * self.radius,
        )
    }

    /// The state at `x` (unwrapped: $-R \le x \le L + R$ and a cell beyond).
    fn state(&self, x: f64) -> FluidState {
        for jump in &self.jumps {
            let offset = x - jump.centre;
            if offset.abs() < self.radius {
                return jump.blend(CubicSpline::cumulative(offset / self.scale));
            }
        }
        // Uniform: the right state left of 0 and on [x0, L), the left one elsewhere.
        let [wrap, interface, end] = &self.jumps;
        if x < wrap.centre || (x >= interface.centre && x < end.centre) {
            interface.above
        } else {
            interface.below
        }
    }

    /// The position of the placement coordinate `q` (unwrapped, as the state).
    fn position_of(&self, q: f64) -> f64 {
        if !self.lattice.by_mass {
            return q;
        }
        for jump in &self.jumps {
            let (lower, upper) = self.covers(jump);
            if lower <= q && q <= upper {
                return jump.centre + self.solve(jump, q - jump.coordinate);
            }
        }
        // Uniform: the sharp start's positions, continued across the wrap.
        let (total, length) = (self.lattice.total(), self.lattice.scene.length);
        if q < 0.0 {
            self.lattice.position(q + total) - length
        } else if q >= total {
            self.lattice.position(q - total) + length
        } else {
            self.lattice.position(q)
        }
    }

    /// The offset $y \in [-R, R]$ from the jump's centre where the local coordinate is
    /// `target`: bracketed Newton steps on $M$, whose slope is $\rho > 0$, bisecting
    /// whenever a step would leave the bracket.
    fn solve(&self, jump: &Jump, target: f64) -> f64 {
        let (mut lower, mut upper) = (-self.radius, self.radius);
        let sharp = match target < 0.0 {
            true => target / jump.below.density,
            false => target / jump.above.density,
        };
        let mut y = sharp.clamp(lower, upper);
        let tolerance = 4.0 * f64::EPSILON * self.radius;
        for _ in 0..MAX_ITERATIONS {
            let residual = self.local_coordinate(jump, y) - target;
            if residual == 0.0 {
                break;
            }
            if residual < 0.0 {
                lower = y;
            } else {
                upper = y;
            }
            let density = jump.blend(CubicSpline::cumulative(y / self.scale)).density;
            let mut next = y - residual / density;
            if !(next > lower && next < upper) {
                next = 0.5 * (lower + upper);
            }
            let step = (next - y).abs();
            y = next;
            if step <= tolerance || upper - lower <= tolerance {
                break;
            }
        }
        y
    }

    /// Position, mass, velocity and specific energy of the particle in `slot`.
    fn cell(&self, slot: usize) -> (f64, f64, f64, f64) {
        let lattice = &self.lattice;
        let i = self.first + slot as i64;
        let a = lattice.start + i as f64 * lattice.width;
        let b = a + lattice.width;
        let clear = self.jumps.iter().all(|jump| {
            let (lower, upper) = self.covers(jump);
            b <= lower || a >= upper
        });
        if clear && i >= 0 && (i as usize) < lattice.scene.particles {
            return lattice.cell(i as usize);
        }
        let q = lattice.start + (i as f64 + 0.5) * lattice.width;
        let [mass, momentum, thermal, kinetic] =
            self.integrals(self.position_of(a), self.position_of(b));
        let mass = if lattice.by_mass { lattice.width } else { mass };
        let velocity = momentum / mass;
        let energy = thermal / mass + (kinetic / mass - 0.5 * velocity * velocity);
        let length = lattice.scene.length;
        let x = self
            .position_of(q)
            .clamp(0.0, length * (1.0 - f64::EPSILON));
        (x, mass, velocity, energy)
    }

    /// $\int \rho$, $\int \rho v$, $\int P/(\gamma - 1)$ and $\int \tfrac12 \rho v^2$ over
    /// $[a, b]$, by Gauss–Legendre quadrature between the spline's knots.
    pub(super) fn integrals(&self, a: f64, b: f64) -> [f64; 4] {
        let mut totals = [0.0; 4];
        let mut from = a;
        for jump in &self.jumps {
            for k in -2..=2 {
                let knot = jump.centre + k as f64 * self.scale;
                if knot > from && knot < b {
                    self.add_piece(from, knot, &mut totals);
                    from = knot;
                }
            }
        }
        self.add_piece(from, b, &mut totals);
        totals
    }

    /// Adds the integrals over one polynomial piece $[a, b]$.
    fn add_piece(&self, a: f64, b: f64, totals: &mut [f64; 4]) {
        let gamma = self.lattice.scene.gamma;
        let (middle, half) = (0.5 * (a + b), 0.5 * (b - a));
        for (node, weight) in GAUSS_LEGENDRE_7 {
            let state = self.state(middle + half * node);
            let density = state.density;
            let thermal = density * state.specific_energy(gamma);
            let momentum = density * state.velocity;
            let values = [density, momentum, thermal, 0.5 * momentum * state.velocity];
            for (total, value) in totals.iter_mut().zip(values) {
                *total += weight * half * value;
            }
        }
    }
}

#[cfg(test)]
mod tests;
