use super::*;
use crate::lanes::portable::F64x8;
use crate::lanes::Real;
use crate::scheme::TOLERANCE;
use crate::sph::kernel::{CubicSpline, QuinticSpline, WendlandC2, WendlandC4};

/// The outputs of [`solve_into`].
fn solved<'a>(
    smoothing_length: &'a mut [f64],
    density: &'a mut [f64],
    omega: &'a mut [f64],
    counts: &'a mut SupportCounts,
) -> Solved<'a> {
    Solved {
        smoothing_length,
        density,
        omega,
        counts,
    }
}

fn lattice(n: usize, length: f64, rho0: f64) -> (Vec<f64>, Vec<f64>) {
    let dx = length / n as f64;
    let position = (0..n).map(|i| (i as f64 + 0.5) * dx).collect();
    (position, vec![rho0 * dx; n])
}

/// The summed density of slot `i` at `h`.
fn density_at<K: Kernel>(kernel: &K, position: &[f64], mass: &[f64], i: usize, h: f64) -> f64 {
    sums_at(kernel, position, mass, 1.0, i, h).unwrap().density
}

fn converges_on_a_lattice<K: Kernel>(kernel: K, name: &str) {
    let (n, rho0) = (400, 1.3);
    let (position, mass) = lattice(n, 1.0, rho0);
    for eta in [1.0, 1.2, 1.5, 2.0] {
        let mut h = vec![0.0; n];
        let (mut rho, mut omega) = (vec![0.0; n], vec![0.0; n]);
        let mut counts = SupportCounts::default();
        let summary = solve_into(
            &kernel,
            Constraint::new(eta),
            &position,
            &mass,
            1.0,
            solved(&mut h, &mut rho, &mut omega, &mut counts),
        )
        .unwrap();
        for i in 0..n {
            let residual = (rho[i] * h[i] / (eta * mass[i]) - 1.0).abs();
            assert!(residual <= TOLERANCE, "{name}, eta {eta}: {residual}");
            // Omega against a centred difference of rho(h).
            let d = 1e-6 * h[i];
            let slope = (density_at(&kernel, &position, &mass, i, h[i] + d)
                - density_at(&kernel, &position, &mass, i, h[i] - d))
                / (2.0 * d);
            let expected = 1.0 + h[i] / rho[i] * slope;
            assert!(
                (omega[i] - expected).abs() < 1e-6,
                "{name}, eta {eta}: Omega {} vs {expected}",
                omega[i]
            );
        }
        // h is about eta spacings, and the support 2 eta spacings to either side.
        let spacing = 1.0 / n as f64;
        assert!(
            (summary.max_smoothing_length / (eta * spacing) - 1.0).abs() < 0.05,
            "{name}, eta {eta}: {summary:?}"
        );
        let reach = (2.0 * eta).ceil() as usize;
        assert!(
            summary.slots_per_side == reach || summary.slots_per_side == reach - 1,
            "{name}, eta {eta}: {summary:?}"
        );
    }
}

#[test]
fn every_kernel_converges_on_a_lattice_with_omega_from_finite_differences() {
    converges_on_a_lattice(CubicSpline, "cubic spline");
    converges_on_a_lattice(QuinticSpline, "quintic spline");
    converges_on_a_lattice(WendlandC2, "Wendland C2");
    converges_on_a_lattice(WendlandC4, "Wendland C4");
}

/// The summed cubic spline is exact on a lattice when $h/\Delta x$ is an integer,
/// and stationary in $h$ there (its Fourier transform $\mathrm{sinc}^4(kh/2)$ has a
/// fourth-order zero at every $k = 2\pi m/\Delta x$): so at $\eta = 1$ and 2 the
/// solution is $h = \eta\Delta x$, $\rho = \rho_0$ and $\Omega = 1$.
#[test]
fn cubic_spline_lattice_at_integer_eta_has_omega_one() {
    let (n, rho0) = (300, 0.7);
    let (position, mass) = lattice(n, 1.0, rho0);
    let dx = 1.0 / n as f64;
    for eta in [1.0, 2.0] {
        let s = solve(
            &CubicSpline,
            Constraint::new(eta),
            &position,
            &mass,
            1.0,
            17,
            0.0,
        )
        .unwrap();
        assert!(
            (s.smoothing_length / (eta * dx) - 1.0).abs() < 1e-10,
            "{s:?}"
        );
        assert!((s.density / rho0 - 1.0).abs() < 1e-10, "{s:?}");
        assert!((s.omega - 1.0).abs() < 1e-9, "{s:?}");
        // Neighbours at 1, ..., 2 eta - 1 spacings, and the one at 2 eta on the edge
        // (W = 0 there) counted or not as h rounds.
        let edge = (2.0 * eta) as u32;
        for side in [s.support.0, s.support.1] {
            assert!(side == edge || side == edge - 1, "{s:?}");
        }
    }
}

/// Equal masses across Sod's contact (spacings 1/6400 | 1/800): every particle
/// converges, and h follows the spacing, eta of it far from the jump.
#[test]
fn converges_across_a_density_jump() {
    let (left, right) = (640, 80);
    let length = 0.2;
    let dx_left = 0.5 * length / left as f64;
    let dx_right = 0.5 * length / right as f64;
    let position: Vec<f64> = (0..left)
        .map(|i| (i as f64 + 0.5) * dx_left)
        .chain((0..right).map(|i| 0.5 * length + (i as f64 + 0.5) * dx_right))
        .collect();
    let n = position.len();
    let mass = vec![dx_left; n];
    let eta = 1.2;
    let mut h = vec![0.0; n];
    let (mut rho, mut omega) = (vec![0.0; n], vec![0.0; n]);
    let mut counts = SupportCounts::default();
    let summary = solve_into(
        &CubicSpline,
        Constraint::new(eta),
        &position,
        &mass,
        length,
        solved(&mut h, &mut rho, &mut omega, &mut counts),
    )
    .unwrap();
    for i in 0..n {
        let residual = (rho[i] * h[i] / (eta * mass[i]) - 1.0).abs();
        assert!(residual <= TOLERANCE, "slot {i}: {residual}");
        assert!(omega[i] > 0.0);
    }
    assert!((h[left / 2] / (eta * dx_left) - 1.0).abs() < 1e-2);
    assert!((h[left + right / 2] / (eta * dx_right) - 1.0).abs() < 1e-2);
    assert!((rho[left / 2] - 1.0).abs() < 1e-2);
    assert!((rho[left + right / 2] - 0.125).abs() < 1e-2 * 0.125);
    // Right of the contact a support of 2.4 spacings of 1/800 reaches 19 spacings
    // of 1/6400 into the left state.
    assert!(
        summary.slots_per_side > 4 && summary.slots_per_side < 40,
        "{summary:?}"
    );
}

/// From three times the solution, a Newton step lands at $h \le 0$, outside the
/// bracket: the solve bisects, then converges to the same $h$ as from the lattice
/// guess.
#[test]
fn newton_outside_the_bracket_falls_back_to_bisection() {
    let (n, rho0) = (500, 1.0);
    let (position, mass) = lattice(n, 1.0, rho0);
    let dx = 1.0 / n as f64;
    let eta = 1.2;
    let near = solve(
        &CubicSpline,
        Constraint::new(eta),
        &position,
        &mass,
        1.0,
        3,
        0.0,
    )
    .unwrap();
    assert_eq!(near.bisections, 0, "{near:?}");
    let far = solve(
        &CubicSpline,
        Constraint::new(eta),
        &position,
        &mass,
        1.0,
        3,
        3.0 * eta * dx,
    )
    .unwrap();
    assert!(far.bisections > 0, "{far:?}");
    assert!(
        (far.smoothing_length / near.smoothing_length - 1.0).abs() < 1e-9,
        "{far:?} vs {near:?}"
    );
    // From far too small a guess the iteration still converges.
    let tiny = solve(
        &CubicSpline,
        Constraint::new(eta),
        &position,
        &mass,
        1.0,
        3,
        1e-6 * dx,
    )
    .unwrap();
    assert!((tiny.smoothing_length / near.smoothing_length - 1.0).abs() < 1e-9);
}

/// [`solve_into`] from `guesses` against [`solve`] slot by slot, bit for bit, with
/// the summary's counts; the solutions, and how many groups went through the lanes.
fn grouped_against_one_particle<K: Kernel>(
    kernel: K,
    eta: f64,
    position: &[f64],
    mass: &[f64],
    length: f64,
    guesses: &[f64],
) -> (Vec<f64>, usize) {
    let n = position.len();
    let mut h = guesses.to_vec();
    let (mut rho, mut omega) = (vec![0.0; n], vec![0.0; n]);
    let mut counts = SupportCounts::default();
    let summary = solve_into(
        &kernel,
        Constraint::new(eta),
        position,
        mass,
        length,
        solved(&mut h, &mut rho, &mut omega, &mut counts),
    )
    .unwrap();
    // The support counts of the solved h, as a walk out from each slot finds them.
    let mut walked = SupportCounts::default();
    walked.count_into(position, &h, length);
    assert_eq!(counts, walked, "eta {eta}");
    let (mut iterations, mut bisections) = (0, 0);
    for i in 0..n {
        let s = solve(
            &kernel,
            Constraint::new(eta),
            position,
            mass,
            length,
            i,
            guesses[i],
        )
        .unwrap();
        assert_eq!(
            h[i].to_bits(),
            s.smoothing_length.to_bits(),
            "eta {eta}, h {i}"
        );
        assert_eq!(rho[i].to_bits(), s.density.to_bits(), "eta {eta}, rho {i}");
        assert_eq!(
            omega[i].to_bits(),
            s.omega.to_bits(),
            "eta {eta}, Omega {i}"
        );
        assert_eq!(
            (counts.before[i], counts.after[i]),
            s.support,
            "eta {eta}, counts {i}"
        );
        iterations += u64::from(s.iterations);
        bisections += u64::from(s.bisections);
    }
    assert_eq!(summary.iterations, iterations, "eta {eta}");
    assert_eq!(summary.bisections, bisections, "eta {eta}");
    let together = (0..n / LANES)
        .filter(|&g| {
            let guess = F64x8::load_from(guesses, g * LANES);
            solve_group::<F64x8, _>(
                &kernel,
                Constraint::new(eta),
                position,
                mass,
                length,
                g * LANES,
                guess,
            )
            .is_some()
        })
        .count();
    (h, together)
}

/// Random spacings over a factor of 20 with a density jump of 8, random masses and
/// guesses from none to three times the solution: every slot of the grouped
/// [`solve_into`] holds the bits of the one-particle [`solve`] from the same guess,
/// whether its group went through the lanes (most do from near guesses) or fell
/// back (all do with no guesses).
#[test]
fn grouped_solve_matches_the_one_particle_solve_bit_for_bit() {
    let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
    let mut uniform = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let n = 397;
    let mut position = vec![0.0; n];
    for i in 1..n {
        let jump = if i < n / 2 { 1.0 } else { 8.0 };
        position[i] = position[i - 1] + jump * (0.2 + 3.8 * uniform());
    }
    let length = position[n - 1] * (1.0 + 1.0 / n as f64);
    let mass: Vec<f64> = (0..n).map(|_| 0.5 + uniform()).collect();
    let groups = n / LANES;
    for eta in [1.0, 1.3, 2.2] {
        let none = vec![0.0; n];
        let (solved, together) =
            grouped_against_one_particle(CubicSpline, eta, &position, &mass, length, &none);
        assert_eq!(together, 0);
        let near: Vec<f64> = solved
            .iter()
            .map(|h| h * (1.0 + 0.02 * (uniform() - 0.5)))
            .collect();
        let (_, together) =
            grouped_against_one_particle(CubicSpline, eta, &position, &mass, length, &near);
        assert!(together > groups / 2, "eta {eta}: {together} of {groups}");
        let far: Vec<f64> = solved.iter().map(|h| h * (0.3 + 2.7 * uniform())).collect();
        grouped_against_one_particle(CubicSpline, eta, &position, &mass, length, &far);
        grouped_against_one_particle(WendlandC4, eta, &position, &mass, length, &near);
    }
}

#[test]
fn an_isolated_particle_is_an_error_not_a_panic() {
    // Two clusters far apart: no support below L/4 holds eta m around slot 0 when
    // eta is large enough that half the particles are needed.
    let position = vec![0.0, 0.001, 0.002, 0.5, 0.501];
    let mass = vec![1.0; 5];
    let err = solve(
        &CubicSpline,
        Constraint::new(8.0),
        &position,
        &mass,
        1.0,
        0,
        0.0,
    )
    .unwrap_err();
    assert!(
        matches!(err, SmoothingError::SupportTooWide { .. }),
        "{err:?}"
    );
    let mut h = vec![0.0; 5];
    let (mut rho, mut omega) = (vec![0.0; 5], vec![0.0; 5]);
    let mut counts = SupportCounts::default();
    let failure = solve_into(
        &CubicSpline,
        Constraint::new(8.0),
        &position,
        &mass,
        1.0,
        solved(&mut h, &mut rho, &mut omega, &mut counts),
    )
    .unwrap_err();
    assert_eq!(failure.slot, 0);
    let nan = vec![0.0, f64::NAN, 0.5];
    assert!(solve(
        &CubicSpline,
        Constraint::new(1.2),
        &nan,
        &[1.0; 3],
        1.0,
        0,
        0.0
    )
    .is_err());
}
