//! Error norms of a particle state against a reference state: a run of the same scene
//! at higher resolution, for scenes with no exact solution.
//!
//! The reference's particles, sorted by position once, $X_0 \le X_1 \le \dots \le
//! X_{M-1}$ in $[0, L)$ ($M \ge 2$), give each quantity $q \in \{\rho, v, P, u\}$ the
//! periodic piecewise-linear profile
//! $$q_{\rm ref}(x) = q_j + (q_{j+1} - q_j)\,\frac{x - X_j}{X_{j+1} - X_j},
//! \qquad X_j \le x < X_{j+1},$$
//! and across the wrap, for $x < X_0$ or $x \ge X_{M-1}$, the same line from
//! $(X_{M-1}, q_{M-1})$ to $(X_0 + L, q_0)$ at $X_{M-1} + ((x - X_{M-1}) \bmod L)$. The
//! L1 norms are then those of [`crate::exact::diagnostics`] with $q_{\rm ref}$ in place
//! of the exact solution: over the particles in the window $W = \{i : A < x_i < B\}$
//! (all particles when no window is given)
//! $$L_1(q) = \frac{1}{|W|} \sum_{i \in W} \big|q_i - q_{\rm ref}(x_i)\big|,$$
//! summed in storage order, so the norms are the same on any number of threads. An
//! empty window is an error, and so is a reference that is not a physical state to
//! interpolate: $\rho \le 0$, $P \le 0$ or $u < 0$ anywhere, or two particles at one
//! position (all at one position among them), between which no line is defined.

use crate::exact::diagnostics::{l1_against, Comparison, DiagnosticsError, Window};
use crate::particles::Particles;

/// Why a state could not be compared with a reference.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ReferenceError {
    /// The tube length is not a length.
    #[error("tube length {0}: must be finite and > 0")]
    Length(f64),
    /// The reference has fewer than two particles: no line to interpolate on.
    #[error("a reference needs at least 2 particles to interpolate between, it has {0}")]
    TooFewParticles(usize),
    /// A reference position is not in the tube $[0, L)$.
    #[error(
        "the reference's `x` is {position} in slot {slot}: must lie in the tube [0, {length})"
    )]
    Position {
        /// The reference's slot.
        slot: usize,
        /// Its position.
        position: f64,
        /// The tube's length $L$.
        length: f64,
    },
    /// A reference density or pressure is not $> 0$, or a specific energy not $\ge 0$.
    #[error("the reference's `{column}` is {value} in slot {slot}: must be {requirement}")]
    Unphysical {
        /// The column, `rho`, `p` or `u`.
        column: &'static str,
        /// The reference's slot.
        slot: usize,
        /// Its value.
        value: f64,
        /// `> 0` or `>= 0`.
        requirement: &'static str,
    },
    /// Two reference particles share a position.
    #[error(
        "the reference's slots {first} and {second} are both at x = {position}: a reference's \
         positions must be distinct to interpolate between"
    )]
    SharedPosition {
        /// One slot.
        first: usize,
        /// The other.
        second: usize,
        /// Their position.
        position: f64,
    },
    /// No particles to compare, or none in the window.
    #[error(transparent)]
    Diagnostics(#[from] DiagnosticsError),
}

/// Refuses a reference column `values` with a value that `admits` refuses: `column`
/// must be `requirement` in every slot.
fn physical(
    column: &'static str,
    values: &[f64],
    requirement: &'static str,
    admits: fn(f64) -> bool,
) -> Result<(), ReferenceError> {
    match values.iter().position(|&q| !admits(q)) {
        Some(slot) => Err(ReferenceError::Unphysical {
            column,
            slot,
            value: values[slot],
            requirement,
        }),
        None => Ok(()),
    }
}

/// The reference's columns sorted by position, for interpolation.
struct ReferenceProfile {
    /// The tube's length $L$.
    length: f64,
    /// Positions $X_j$, ascending.
    position: Vec<f64>,
    /// $(\rho, v, P, u)$ at $X_j$.
    state: Vec<[f64; 4]>,
}

impl ReferenceProfile {
    /// The profile of `reference` on a tube of length `length`.
    fn new(reference: &Particles, length: f64) -> Result<ReferenceProfile, ReferenceError> {
        if !(length > 0.0 && length.is_finite()) {
            return Err(ReferenceError::Length(length));
        }
        if reference.len() < 2 {
            return Err(ReferenceError::TooFewParticles(reference.len()));
        }
        if let Some(slot) = reference
            .position
            .iter()
            .position(|x| !(0.0..length).contains(x))
        {
            return Err(ReferenceError::Position {
                slot,
                position: reference.position[slot],
                length,
            });
        }
        physical("rho", &reference.density, "> 0", |q| q > 0.0)?;
        physical("p", &reference.pressure, "> 0", |q| q > 0.0)?;
        physical("u", &reference.specific_energy, ">= 0", |q| q >= 0.0)?;
        let mut order: Vec<usize> = (0..reference.len()).collect();
        order.sort_by(|&a, &b| reference.position[a].total_cmp(&reference.position[b]));
        if let Some(pair) = order
            .windows(2)
            .find(|pair| reference.position[pair[0]] == reference.position[pair[1]])
        {
            return Err(ReferenceError::SharedPosition {
                first: pair[0].min(pair[1]),
                second: pair[0].max(pair[1]),
                position: reference.position[pair[0]],
            });
        }
        Ok(ReferenceProfile {
            length,
            position: order.iter().map(|&j| reference.position[j]).collect(),
            state: order
                .iter()
                .map(|&j| {
                    [
                        reference.density[j],
                        reference.velocity[j],
                        reference.pressure[j],
                        reference.specific_energy[j],
                    ]
                })
                .collect(),
        })
    }

    /// $(\rho, v, P, u)$ of the reference at `x` (wrapped into $[0, L)$), interpolated
    /// linearly between its neighbours in position.
    fn sample(&self, x: f64) -> [f64; 4] {
        let x = x.rem_euclid(self.length);
        let last = self.position.len() - 1;
        // The last reference position at or before x, if any.
        let (left, right, offset, span) = match self.position.partition_point(|&p| p <= x) {
            0 => {
                let span = self.position[0] + self.length - self.position[last];
                (last, 0, x + self.length - self.position[last], span)
            }
            after if after > last => {
                let span = self.position[0] + self.length - self.position[last];
                (last, 0, x - self.position[last], span)
            }
            after => {
                let j = after - 1;
                (
                    j,
                    after,
                    x - self.position[j],
                    self.position[after] - self.position[j],
                )
            }
        };
        let weight = offset / span;
        let (a, b) = (self.state[left], self.state[right]);
        [0, 1, 2, 3].map(|q| a[q] + (b[q] - a[q]) * weight)
    }
}

/// L1 norms of `particles` at `time` against `reference` (the same scene at higher
/// resolution, at the same time) interpolated linearly in position on the periodic tube
/// of length `length`, over the particles inside `window` (all of them if `None`).
pub fn compare_with_reference(
    particles: &Particles,
    reference: &Particles,
    length: f64,
    time: f64,
    window: Option<Window>,
) -> Result<Comparison, ReferenceError> {
    if particles.is_empty() {
        return Err(DiagnosticsError::NoParticles.into());
    }
    let profile = ReferenceProfile::new(reference, length)?;
    l1_against(particles, time, window, |x| Ok(profile.sample(x)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exact::diagnostics::L1Norms;

    /// A state of `n` particles at `positions` with $\rho = a + b x$, $v = 2x - 1$,
    /// $P = 3 - x$ and $u = 0.5 x$: linear in $x$.
    fn linear(positions: &[f64]) -> Particles {
        let mut state = Particles::default();
        state.resize(positions.len());
        state.position = positions.to_vec();
        for (i, &x) in positions.iter().enumerate() {
            state.density[i] = 1.0 + 0.25 * x;
            state.velocity[i] = 2.0 * x - 1.0;
            state.pressure[i] = 3.0 - x;
            state.specific_energy[i] = 0.5 * x;
        }
        state
    }

    fn spaced(n: usize, length: f64, phase: f64) -> Vec<f64> {
        (0..n)
            .map(|i| (i as f64 + phase) * length / n as f64)
            .collect()
    }

    fn assert_zero(comparison: &Comparison, tolerance: f64) {
        let l1 = comparison.l1;
        for (q, value) in [("rho", l1.rho), ("v", l1.v), ("p", l1.p), ("u", l1.u)] {
            assert!(value.abs() <= tolerance, "{q}: {comparison:?}");
        }
    }

    #[test]
    fn a_linear_profile_is_reproduced_exactly() {
        // A reference linear in x everywhere but across the wrap, and an unsorted
        // (rotated) storage order; the particles lie between its points.
        let mut positions = spaced(37, 1.0, 0.5);
        positions.rotate_left(11);
        let reference = linear(&positions);
        let state = linear(&spaced(100, 1.0, 0.3));
        let window = Window::new(0.5 / 37.0, 1.0 - 0.5 / 37.0).unwrap();
        let inside = compare_with_reference(&state, &reference, 1.0, 0.1, Some(window)).unwrap();
        assert_eq!(inside.particles, 97);
        assert_eq!(inside.time, 0.1);
        assert_zero(&inside, 1e-14);
    }

    #[test]
    fn the_wrap_is_interpolated_between_the_last_and_the_first_point() {
        // A periodic profile, linear between X = 0.9 and X = 1.2 ≡ 0.2: ρ rises from 1
        // to 4 across the wrap, and from 4 back to 1 inside the tube.
        let mut reference = linear(&[0.2, 0.9]);
        reference.density = vec![4.0, 1.0];
        let profile = ReferenceProfile::new(&reference, 1.0).unwrap();
        for (x, rho) in [
            (0.9, 1.0),
            (1.0 - 1e-12, 2.0),
            (0.0, 2.0),
            (0.1, 3.0),
            (0.2, 4.0),
        ] {
            assert!((profile.sample(x)[0] - rho).abs() < 1e-10, "x = {x}");
        }
        assert!((profile.sample(0.55)[0] - 2.5).abs() < 1e-15);
        // Every particle across the wrap sees that line.
        let mut state = linear(&[0.95, 0.0, 0.05]);
        state.density = vec![1.5, 2.0, 2.5];
        state.velocity = [0.95, 0.0, 0.05].map(|x| profile.sample(x)[1]).to_vec();
        state.pressure = [0.95, 0.0, 0.05].map(|x| profile.sample(x)[2]).to_vec();
        state.specific_energy = [0.95, 0.0, 0.05].map(|x| profile.sample(x)[3]).to_vec();
        let all = compare_with_reference(&state, &reference, 1.0, 0.0, None).unwrap();
        assert_zero(&all, 1e-14);
    }

    #[test]
    fn a_reference_equal_to_the_state_gives_zero() {
        let mut state = linear(&spaced(64, 2.0, 0.5));
        for (i, rho) in state.density.iter_mut().enumerate() {
            *rho = 1.0 + (i as f64).sin();
        }
        for column in state.float_fields_mut() {
            column.rotate_left(5);
        }
        let same = compare_with_reference(&state, &state, 2.0, 0.2, None).unwrap();
        assert_eq!(same.particles, 64);
        assert_eq!(
            same.l1,
            L1Norms {
                rho: 0.0,
                v: 0.0,
                p: 0.0,
                u: 0.0
            }
        );
    }

    #[test]
    fn the_window_restricts_the_mean() {
        let reference = linear(&spaced(50, 1.0, 0.5));
        let mut state = linear(&spaced(100, 1.0, 0.5));
        // Density off by 0.01 inside 0.6 < x < 0.7 only (10 particles).
        for i in 0..100 {
            if 0.6 < state.position[i] && state.position[i] < 0.7 {
                state.density[i] += 0.01;
            }
        }
        let compare = |window| compare_with_reference(&state, &reference, 1.0, 0.1, window);
        let inside = compare(Some(Window::new(0.6, 0.7).unwrap())).unwrap();
        assert_eq!(inside.particles, 10);
        assert!((inside.l1.rho - 0.01).abs() < 1e-12, "{inside:?}");
        let outside = compare(Some(Window::new(0.2, 0.4).unwrap())).unwrap();
        assert_eq!(outside.particles, 20);
        assert!(outside.l1.rho < 1e-15, "{outside:?}");
        let empty = compare(Some(Window::new(0.2001, 0.2049).unwrap())).unwrap_err();
        assert!(
            matches!(
                empty,
                ReferenceError::Diagnostics(DiagnosticsError::EmptyWindow { particles: 100, .. })
            ),
            "{empty}"
        );
    }

    #[test]
    fn a_reference_must_be_two_particles_in_the_tube() {
        let state = linear(&[0.5]);
        let one = compare_with_reference(&state, &linear(&[0.5]), 1.0, 0.0, None);
        assert_eq!(one.unwrap_err(), ReferenceError::TooFewParticles(1));
        let outside = compare_with_reference(&state, &linear(&[0.5, 1.5]), 1.0, 0.0, None);
        let error = outside.unwrap_err();
        assert!(
            error.to_string().contains("`x` is 1.5 in slot 1"),
            "{error}"
        );
        let reference = linear(&[0.2, 0.4]);
        let none = compare_with_reference(&Particles::default(), &reference, 1.0, 0.0, None);
        assert!(none.is_err());
        let bad = compare_with_reference(&state, &reference, f64::NAN, 0.0, None);
        assert!(matches!(bad, Err(ReferenceError::Length(_))));
    }

    #[test]
    fn a_reference_must_be_physical_with_distinct_positions() {
        let state = linear(&[0.5]);
        let mut negative = linear(&[0.2, 0.4, 0.6]);
        negative.density[1] = -1.0;
        let error = compare_with_reference(&state, &negative, 1.0, 0.0, None).unwrap_err();
        assert!(
            error
                .to_string()
                .contains("`rho` is -1 in slot 1: must be > 0"),
            "{error}"
        );
        let shared = compare_with_reference(&state, &linear(&[0.4, 0.2, 0.4]), 1.0, 0.0, None);
        assert!(
            matches!(
                shared,
                Err(ReferenceError::SharedPosition {
                    first: 0,
                    second: 2,
                    ..
                })
            ),
            "{shared:?}"
        );
        let same = compare_with_reference(&state, &linear(&[0.3, 0.3]), 1.0, 0.0, None);
        assert!(matches!(same, Err(ReferenceError::SharedPosition { .. })));
    }
}
