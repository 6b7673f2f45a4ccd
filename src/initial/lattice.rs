//! The lattice of uniform regions in the placement's coordinate $q$, shifted by
//! `interface_phase` (the module documentation of [`crate::initial`]): each cell's
//! position, mass, velocity and energy, mixed where a cell straddles an interface.

use crate::gas::FluidState;
use crate::scene::{Placement, Region, Scene};

/// The fraction of a cell within which an interface counts as on the cell's edge.
const SLIVER: f64 = 1e-9;

/// The lattice of uniform regions in the placement's coordinate $q$, shifted by
/// `interface_phase` (see the module's documentation).
pub(super) struct Lattice<'a> {
    pub(super) scene: &'a Scene,
    pub(super) regions: &'a [Region],
    /// $Q_j$: where region $j$ starts in $q$ ($Q_0 = 0$), and $Q$ last.
    pub(super) starts: Vec<f64>,
    /// Cell width $w = Q/N$.
    pub(super) width: f64,
    /// Lower edge of cell 0, in $[-w/2, w/2)$, so that its midpoint is the smallest in
    /// $[0, Q)$.
    pub(super) start: f64,
    /// True for equal-mass placement ($q$ is the mass coordinate).
    pub(super) by_mass: bool,
}

impl<'a> Lattice<'a> {
    pub(super) fn of(scene: &'a Scene, regions: &'a [Region]) -> Lattice<'a> {
        let by_mass = scene.placement == Placement::EqualMass;
        let mut starts = vec![0.0];
        for region in regions {
            let size = match by_mass {
                true => region.density * (region.to - region.from),
                false => region.to - region.from,
            };
            // Two states: (rho_L x0, then + rho_R (L - x0)), as `Scene::part_masses`.
            let last = *starts.last().unwrap_or(&0.0);
            starts.push(if by_mass { last + size } else { region.to });
        }
        let total = *starts.last().unwrap_or(&0.0);
        let width = total / scene.particles as f64;
        // The first interface (the only one of two states) lies phi into a cell.
        let first = starts.get(1).copied().unwrap_or(0.0);
        let edge = (first - scene.interface_phase * width).rem_euclid(width);
        let start = if edge < 0.5 * width {
            edge
        } else {
            edge - width
        };
        Lattice {
            scene,
            regions,
            starts,
            width,
            start,
            by_mass,
        }
    }

    /// $Q$: total mass (equal mass) or length.
    pub(super) fn total(&self) -> f64 {
        *self.starts.last().unwrap_or(&0.0)
    }

    /// The length of $[a, b]$ in region $j$, $\bigcup_k [kQ + Q_j, kQ + Q_{j+1}]$, in $q$.
    fn overlap(&self, j: usize, a: f64, b: f64) -> f64 {
        (-1..=1)
            .map(|k| {
                let lower = k as f64 * self.total() + self.starts[j];
                let upper = lower + (self.starts[j + 1] - self.starts[j]);
                (b.min(upper) - a.max(lower)).max(0.0)
            })
            .sum()
    }

    /// Whether an interface ($q = kQ + Q_j$) lies inside $(a, b)$, more than
    /// [`SLIVER`] of a cell from its edges: an interface closer than that to an edge is
    /// taken to lie on it (round-off of $a = a_0 + i w$ would otherwise mix a sliver of
    /// $10^{-11}$ of the next region into the cell, which shows in $u$ where $u$ jumps by
    /// $10^5$).
    fn straddles(&self, a: f64, b: f64) -> bool {
        let margin = SLIVER * self.width;
        (-1..=1).any(|k| {
            let lower = k as f64 * self.total();
            self.starts[..self.regions.len()]
                .iter()
                .any(|&q| a + margin < lower + q && lower + q < b - margin)
        })
    }

    /// The region holding the point $q \in [0, Q)$.
    fn region_of(&self, q: f64) -> usize {
        let after = self.starts[1..].partition_point(|&end| end <= q);
        after.min(self.regions.len() - 1)
    }

    /// Position of the point $q \in [0, Q)$.
    pub(super) fn position(&self, q: f64) -> f64 {
        let scene = self.scene;
        let x = if self.by_mass {
            let j = self.region_of(q);
            let region = &self.regions[j];
            region.from + (q - self.starts[j]) / region.density
        } else {
            q
        };
        // Round-off must not carry the last particle onto the wrap.
        x.clamp(0.0, scene.length * (1.0 - f64::EPSILON))
    }

    /// Position, mass, velocity and specific energy of cell `i`.
    pub(super) fn cell(&self, i: usize) -> (f64, f64, f64, f64) {
        let gamma = self.scene.gamma;
        let a = self.start + i as f64 * self.width;
        let b = a + self.width;
        let q = self.start + (i as f64 + 0.5) * self.width;
        let x = self.position(q);
        let density = |r: &Region| if self.by_mass { 1.0 } else { r.density };
        if !self.straddles(a, b) {
            let region = &self.regions[self.region_of(q.rem_euclid(self.total()))];
            let state = region.state();
            let mass = density(region) * self.width;
            return (x, mass, state.velocity, state.specific_energy(gamma));
        }
        // The last region's share is what the others leave, so that two states split
        // a cell as m_L and w - m_L exactly.
        let last = self.regions.len() - 1;
        let mut shares: Vec<(f64, FluidState)> = Vec::with_capacity(self.regions.len());
        let mut others = 0.0;
        for (j, region) in self.regions.iter().enumerate() {
            let inside = match j == last {
                true => self.width - others,
                false => self.overlap(j, a, b),
            };
            others += inside;
            shares.push((density(region) * inside, region.state()));
        }
        mixed_cell(x, &shares, gamma)
    }
}

/// A cell holding masses $m_j$ of states $j$: $m = \sum m_j$, $v = \sum m_j v_j / m$ and
/// $u = \sum m_j u_j / m + \tfrac12 \sum_{i<j} (m_i m_j/m^2)(v_i - v_j)^2$.
fn mixed_cell(x: f64, shares: &[(f64, FluidState)], gamma: f64) -> (f64, f64, f64, f64) {
    let mass: f64 = shares.iter().map(|(m, _)| m).sum();
    let momentum: f64 = shares.iter().map(|(m, s)| m * s.velocity).sum();
    let thermal: f64 = shares
        .iter()
        .map(|(m, s)| m * s.specific_energy(gamma))
        .sum();
    let mut mixing = 0.0;
    for (i, (m_i, s_i)) in shares.iter().enumerate() {
        for (m_j, s_j) in &shares[i + 1..] {
            let jump = s_i.velocity - s_j.velocity;
            mixing += 0.5 * (m_i * m_j / (mass * mass)) * jump * jump;
        }
    }
    (x, mass, momentum / mass, thermal / mass + mixing)
}
