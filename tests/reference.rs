//! The fast loops against slow, obvious all-pairs sums.
//!
//! Every pass that sums over pairs (the density, both force forms, the viscosity
//! switches' inputs, the conductivity term and the density-mode $\Omega$) is compared
//! with a reference that visits all $N - 1$ other particles of each particle, with no
//! chunks, lanes, reaches or early exits, on disordered states: random spacings with
//! the seed's density jump (spacing ratio 8), Toro's pressure jump ($10^5$) and colliding
//! streams, random $h$ over a factor 10 and random velocities. A fast value may differ
//! from its reference only by rounding: by at most [`TOLERANCE`] times the sum of the
//! absolute values of its terms (the scale of the rounding of any order of summation);
//! pair counts must be equal. `checker_sees_one_missing_pair` shows that the comparison
//! catches a sum that drops one pair.

use sph1d::scheme::ConductivitySignal;
use sph1d::sph::dissipation::{
    self, Neighbourhood, Reconstructed, Reconstruction, SlopeLimiter, SwitchInput,
};
use sph1d::sph::hydro::{
    self, AveragedGradient, ConstantViscosity, ForceInput, ForceOutput, ForceWorkspace, GradH,
    PairPressure, PairViscosityScale, SwitchedViscosity, Viscosity,
};
use sph1d::sph::kernel::{CubicSpline, Kernel, QuinticSpline, WendlandC2, WendlandC4, SUPPORT};
use sph1d::sph::neighbors::{periodic_separation, SupportCounts};
use sph1d::sph::smoothing;

/// Largest difference from the reference, relative to the sum of the absolute values of
/// the terms.
const TOLERANCE: f64 = 1e-13;

/// A seeded generator (SplitMix64), so that a failure can be replayed.
struct Random(u64);

impl Random {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform on `[a, b)`.
    fn between(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
}

/// The two sides of a tube: the seed's density jump, Toro's test 3 pressure jump, and
/// Toro's test 4 colliding shocks.
#[derive(Clone, Copy, Debug)]
enum Jump {
    Seed,
    Toro3,
    Toro4,
}

impl Jump {
    /// (density, pressure, velocity) left and right.
    fn states(self) -> [(f64, f64, f64); 2] {
        match self {
            Jump::Seed => [(1.0, 1.0, 0.0), (0.125, 0.1, 0.0)],
            Jump::Toro3 => [(1.0, 1000.0, 0.0), (1.0, 0.01, 0.0)],
            Jump::Toro4 => [(5.99924, 460.894, 19.5975), (5.99242, 46.095, -6.19633)],
        }
    }
}

/// A disordered state in cyclic position order on a tube of length 1.
struct Disordered {
    position: Vec<f64>,
    velocity: Vec<f64>,
    acceleration: Vec<f64>,
    mass: Vec<f64>,
    density: Vec<f64>,
    pressure: Vec<f64>,
    sound_speed: Vec<f64>,
    specific_energy: Vec<f64>,
    smoothing_length: Vec<f64>,
    omega: Vec<f64>,
    alpha: Vec<f64>,
    length: f64,
}

impl Disordered {
    /// About `n` particles of equal mass, their spacings set by the jump's densities and
    /// then each scaled by a random factor in [0.5, 1.5); $h$ of 1 to 10 local spacings;
    /// density, pressure and velocity of the side, each scaled by a random factor (the
    /// velocity also gets a random part of the sound speed's size).
    fn new(jump: Jump, n: usize, seed: u64) -> Disordered {
        let mut random = Random(seed);
        let length = 1.0;
        let [left, right] = jump.states();
        let left_count = (n as f64 * left.0 / (left.0 + right.0)).round() as usize;
        let mut gaps = Vec::with_capacity(n);
        let mut side = Vec::with_capacity(n);
        for i in 0..n {
            let state = if i < left_count { left } else { right };
            gaps.push(random.between(0.5, 1.5) / state.0);
            side.push(state);
        }
        let total: f64 = gaps.iter().sum();
        let mut position = Vec::with_capacity(n);
        let mut x = 0.1 * gaps[0] / total;
        for gap in &gaps {
            position.push(x);
            x += gap / total * length;
        }
        let spacing: Vec<f64> = gaps.iter().map(|g| g / total * length).collect();
        let mass = vec![length / total; n];
        let gamma = 1.4;
        let mut state = Disordered {
            position,
            velocity: Vec::with_capacity(n),
            acceleration: Vec::with_capacity(n),
            mass,
            density: Vec::with_capacity(n),
            pressure: Vec::with_capacity(n),
            sound_speed: Vec::with_capacity(n),
            specific_energy: Vec::with_capacity(n),
            smoothing_length: Vec::with_capacity(n),
            omega: Vec::with_capacity(n),
            alpha: Vec::with_capacity(n),
            length,
        };
        for i in 0..n {
            let (rho, p, v) = side[i];
            let rho = rho * random.between(0.8, 1.25);
            let p = p * random.between(0.8, 1.25);
            let c = (gamma * p / rho).sqrt();
            state.density.push(rho);
            state.pressure.push(p);
            state.sound_speed.push(c);
            state.specific_energy.push(p / ((gamma - 1.0) * rho));
            state.velocity.push(v + c * random.between(-0.5, 0.5));
            state
                .acceleration
                .push(random.between(-1.0, 1.0) * p / rho / spacing[i]);
            state
                .smoothing_length
                .push(spacing[i] * 10f64.powf(random.next()));
            state.omega.push(random.between(0.7, 1.3));
            state.alpha.push(random.between(0.1, 1.0));
        }
        state
    }

    /// A state of [`Disordered::new`] with supports of at most a few slots a side: $h$
    /// of 0.5 to 1.2 local spacings, the first draw from `seed` on whose supports span
    /// fewer than eight slots a side (shorter than one chunk of the force loop).
    fn with_short_supports(jump: Jump, n: usize, seed: u64) -> Disordered {
        for attempt in 0.. {
            let mut s = Disordered::new(jump, n, seed + 1000 * attempt);
            let mut random = Random(seed + 1000 * attempt + 1);
            for i in 0..n {
                let spacing = 0.5
                    * periodic_separation(
                        s.position[(i + 1) % n],
                        s.position[(i + n - 1) % n],
                        s.length,
                    )
                    .abs();
                s.smoothing_length[i] = spacing * random.between(0.5, 1.2);
            }
            if s.slots_per_side() < 8 {
                return s;
            }
        }
        unreachable!()
    }

    /// The same particles with slot `by` first: the positions then drop from near $L$
    /// to near 0 in the middle of the slot array (as after particles wrapped round
    /// $0 \equiv L$), instead of at its end.
    fn rotated(mut self, by: usize) -> Disordered {
        for field in [
            &mut self.position,
            &mut self.velocity,
            &mut self.acceleration,
            &mut self.mass,
            &mut self.density,
            &mut self.pressure,
            &mut self.sound_speed,
            &mut self.specific_energy,
            &mut self.smoothing_length,
            &mut self.omega,
            &mut self.alpha,
        ] {
            field.rotate_left(by);
        }
        self
    }

    fn len(&self) -> usize {
        self.position.len()
    }

    /// The most slots between two particles that interact, $r_{ij} < 2\max(h_i, h_j)$:
    /// how far the fast loops must look on each side.
    fn slots_per_side(&self) -> usize {
        let n = self.len();
        let mut most = 0;
        for i in 0..n {
            for j in 0..n {
                let r = periodic_separation(self.position[i], self.position[j], self.length).abs();
                let h = self.smoothing_length[i].max(self.smoothing_length[j]);
                if j != i && r < SUPPORT * h {
                    let apart = i.abs_diff(j);
                    most = most.max(apart.min(n - apart));
                }
            }
        }
        most
    }

    fn largest_smoothing_length(&self) -> f64 {
        self.smoothing_length.iter().copied().fold(0.0, f64::max)
    }

    fn neighbourhood(&self) -> Neighbourhood<'_> {
        Neighbourhood {
            position: &self.position,
            smoothing_length: &self.smoothing_length,
            slots_per_side: self.slots_per_side(),
            reach: SUPPORT * self.largest_smoothing_length(),
            length: self.length,
        }
    }

    fn switch_input<'a>(&'a self, signal_velocity: &'a [f64]) -> SwitchInput<'a> {
        SwitchInput {
            velocity: &self.velocity,
            acceleration: &self.acceleration,
            mass: &self.mass,
            density: &self.density,
            sound_speed: &self.sound_speed,
            signal_velocity,
        }
    }

    /// Calls `pair(j, x_ij, r_ij)` for every other particle, in slot order.
    fn for_all_others(&self, i: usize, mut pair: impl FnMut(usize, f64, f64)) {
        for j in 0..self.len() {
            if j != i {
                let dx = periodic_separation(self.position[i], self.position[j], self.length);
                pair(j, dx, dx.abs());
            }
        }
    }
}

/// A value and the sum of the absolute values of its terms.
#[derive(Clone, Copy, Debug, Default)]
struct Sum {
    value: f64,
    scale: f64,
}

impl Sum {
    fn add(&mut self, term: f64) {
        self.value += term;
        self.scale += term.abs();
    }
}

/// Ok when `fast` is within the tolerance of `reference`, otherwise what differs.
fn check(what: &str, i: usize, fast: f64, reference: Sum) -> Result<(), String> {
    let difference = (fast - reference.value).abs();
    if difference <= TOLERANCE * reference.scale {
        Ok(())
    } else {
        Err(format!(
            "{what} of slot {i}: fast {fast:e}, all pairs {:e} (difference {difference:e}, \
             allowed {:e})",
            reference.value,
            TOLERANCE * reference.scale
        ))
    }
}

/// Checks every slot; panics with the first difference.
fn check_all(what: &str, fast: &[f64], reference: &[Sum]) {
    for (i, (&f, &r)) in fast.iter().zip(reference).enumerate() {
        if let Err(message) = check(what, i, f, r) {
            panic!("{message}");
        }
    }
}

/// $\rho_i = \sum_j m_j W(r_{ij}, h_i)$ over every particle, self included.
fn density_all_pairs<K: Kernel>(kernel: &K, s: &Disordered) -> Vec<Sum> {
    (0..s.len())
        .map(|i| {
            let h = s.smoothing_length[i];
            let mut sum = Sum::default();
            sum.add(s.mass[i] * kernel.value(0.0, h));
            s.for_all_others(i, |j, _dx, r| sum.add(s.mass[j] * kernel.value(r, h)));
            sum
        })
        .collect()
}

/// The velocities of a pair reconstructed to its midpoint with the van Leer limiter in
/// the papers' form (Frontiere et al. 2017, Rosswog 2020): $\tilde v_i - \tilde v_j$.
fn reconstructed_difference(s: &Disordered, gradient: &[f64], i: usize, j: usize, dx: f64) -> f64 {
    let ratio = gradient[i] / gradient[j];
    let limiter = (4.0 * ratio / ((1.0 + ratio) * (1.0 + ratio))).clamp(0.0, 1.0);
    let limiter = if limiter.is_nan() { 0.0 } else { limiter };
    let v_i = s.velocity[i] - 0.5 * limiter * gradient[i] * dx;
    let v_j = s.velocity[j] + 0.5 * limiter * gradient[j] * dx;
    v_i - v_j
}

/// Monaghan's $\Pi_{ij}$, written as in the papers, on $v_{ij}$ or, with `gradient`, on
/// the reconstructed velocities.
fn monaghan_pi(
    v: &Viscosity,
    s: &Disordered,
    gradient: Option<&[f64]>,
    (i, j): (usize, usize),
    dx: f64,
    r: f64,
) -> f64 {
    let vij = match gradient {
        None => s.velocity[i] - s.velocity[j],
        Some(gradient) => reconstructed_difference(s, gradient, i, j, dx),
    };
    let approach = vij * dx;
    if approach >= 0.0 {
        return 0.0;
    }
    let h_mean = 0.5 * (s.smoothing_length[i] + s.smoothing_length[j]);
    let c_mean = 0.5 * (s.sound_speed[i] + s.sound_speed[j]);
    let rho_mean = 0.5 * (s.density[i] + s.density[j]);
    let mu = h_mean * approach / (r * r + v.epsilon * h_mean * h_mean);
    (-v.alpha * c_mean * mu + v.beta * mu * mu) / rho_mean
}

/// Which pressure terms the reference uses.
#[derive(Clone, Copy, Debug)]
enum Form {
    AveragedGradient,
    GradH,
}

/// $(dv/dt, du/dt, v^{\rm sig}, \text{pairs})$ of every slot from all pairs with
/// $0 < r_{ij} < 2\max(h_i, h_j)$; `skip` drops one pair of one slot.
fn forces_all_pairs<K: Kernel>(
    kernel: &K,
    viscosity: &Viscosity,
    scale: &impl PairViscosityScale,
    form: Form,
    s: &Disordered,
    skip: Option<(usize, usize)>,
    gradient: Option<&[f64]>,
) -> (Vec<Sum>, Vec<Sum>, Vec<f64>, Vec<u32>) {
    let n = s.len();
    let (mut acceleration, mut energy_rate) = (vec![Sum::default(); n], vec![Sum::default(); n]);
    let (mut signal, mut pairs) = (vec![0.0; n], vec![0; n]);
    let omega = |i: usize| match form {
        Form::AveragedGradient => 1.0,
        Form::GradH => s.omega[i],
    };
    for i in 0..n {
        let (hi, rhoi) = (s.smoothing_length[i], s.density[i]);
        let pressure_i = s.pressure[i] / (omega(i) * rhoi * rhoi);
        signal[i] = 2.0 * s.sound_speed[i];
        s.for_all_others(i, |j, dx, r| {
            let (hj, rhoj) = (s.smoothing_length[j], s.density[j]);
            if r == 0.0 || r >= SUPPORT * hi.max(hj) || skip == Some((i, j)) {
                return;
            }
            let pressure_j = s.pressure[j] / (omega(j) * rhoj * rhoj);
            let (grad_i, grad_j) = (
                kernel.derivative(r, hi) * dx / r,
                kernel.derivative(r, hj) * dx / r,
            );
            let grad = 0.5 * (grad_i + grad_j);
            let pi = scale.scale::<f64, usize>(i, j)
                * monaghan_pi(viscosity, s, gradient, (i, j), dx, r);
            let vij = s.velocity[i] - s.velocity[j];
            let mj = s.mass[j];
            let (force, heating) = match form {
                Form::AveragedGradient => (
                    mj * (pressure_i + pressure_j + pi) * grad,
                    mj * (pressure_i + 0.5 * pi) * grad * vij,
                ),
                Form::GradH => (
                    mj * (pressure_i * grad_i + pressure_j * grad_j + pi * grad),
                    mj * (pressure_i * grad_i + 0.5 * pi * grad) * vij,
                ),
            };
            acceleration[i].add(-force);
            energy_rate[i].add(heating);
            let towards = (vij * dx / r).min(0.0);
            signal[i] = f64::max(
                signal[i],
                s.sound_speed[i] + s.sound_speed[j] - 3.0 * towards,
            );
            pairs[i] += 1;
        });
    }
    (acceleration, energy_rate, signal, pairs)
}

/// The force loop on `s`, its walks ending at the support counts.
fn forces_fast<K: Kernel, S: PairViscosityScale>(
    kernel: &K,
    viscosity: &Viscosity,
    scale: &S,
    form: Form,
    s: &Disordered,
) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<u32>) {
    let n = s.len();
    let (mut acceleration, mut energy_rate) = (vec![0.0; n], vec![0.0; n]);
    let mut signal = vec![0.0; n];
    let mut counts = SupportCounts::default();
    counts.count_into(&s.position, &s.smoothing_length, s.length);
    let input = ForceInput {
        position: &s.position,
        velocity: &s.velocity,
        mass: &s.mass,
        density: &s.density,
        pressure: &s.pressure,
        sound_speed: &s.sound_speed,
        smoothing_length: &s.smoothing_length,
        slots_per_side: s.slots_per_side(),
        counts: &counts,
        length: s.length,
    };
    let output = ForceOutput {
        acceleration: &mut acceleration,
        energy_rate: &mut energy_rate,
        signal_velocity: &mut signal,
        then: None,
    };
    fn run<K: Kernel, S: PairViscosityScale, G: PairPressure>(
        kernel: &K,
        viscosity: &Viscosity,
        scale: &S,
        pressure: &G,
        input: &ForceInput,
        output: ForceOutput,
    ) {
        let mut workspace = ForceWorkspace::default();
        let _: Option<()> = hydro::forces_into(
            kernel,
            viscosity,
            scale,
            pressure,
            input,
            &mut workspace,
            output,
        );
    }
    match form {
        Form::AveragedGradient => run(kernel, viscosity, scale, &AveragedGradient, &input, output),
        Form::GradH => run(
            kernel,
            viscosity,
            scale,
            &GradH { omega: &s.omega },
            &input,
            output,
        ),
    }
    // The pair counts, which the loops leave to output.
    (acceleration, energy_rate, signal, pair_counts(s))
}

/// The pair counts snapshots show, [`hydro::interacting_pairs_into`].
fn pair_counts(s: &Disordered) -> Vec<u32> {
    let mut pairs = vec![u32::MAX; s.len()];
    hydro::interacting_pairs_into(
        &s.position,
        &s.smoothing_length,
        s.slots_per_side(),
        s.length,
        &mut pairs,
    );
    pairs
}

const JUMPS: [Jump; 3] = [Jump::Seed, Jump::Toro3, Jump::Toro4];
const PARTICLES: usize = 360;

/// Runs `body` with each of the four kernels.
macro_rules! each_kernel {
    ($kernel:ident => $body:expr) => {{
        {
            let $kernel = CubicSpline;
            $body
        }
        {
            let $kernel = QuinticSpline;
            $body
        }
        {
            let $kernel = WendlandC2;
            $body
        }
        {
            let $kernel = WendlandC4;
            $body
        }
    }};
}

fn viscosity() -> Viscosity {
    Viscosity {
        alpha: 1.0,
        beta: 2.0,
        epsilon: 0.01,
    }
}

#[test]
fn density_matches_all_pairs() {
    // With the positions' drop at the end of the slot array and in its middle: the walks
    // take plain separations where no drop lies between, the periodic wrap elsewhere.
    for rotation in [0, PARTICLES / 3] {
        for (seed, jump) in JUMPS.into_iter().enumerate() {
            let s = Disordered::new(jump, PARTICLES, seed as u64).rotated(rotation);
            each_kernel!(kernel => {
                let mut density = vec![0.0; s.len()];
                let what = format!("{jump:?} {kernel:?} density, rotated by {rotation}");
                let reference = density_all_pairs(&kernel, &s);
                // Side by side in chunks, as far as each chunk's widest support.
                let mut counts = SupportCounts::default();
                counts.count_into(&s.position, &s.smoothing_length, s.length);
                hydro::density_within_into(&kernel, &s.position, &s.mass, &s.smoothing_length, s.length, &counts, &mut density);
                check_all(&what, &density, &reference);
            });
        }
    }
}

/// The pair counts snapshots show ([`hydro::interacting_pairs_into`], counted apart from
/// the force loops) against all pairs, with the positions' drop at the end of the slot
/// array and in its middle.
#[test]
fn pair_counts_match_all_pairs() {
    for rotation in [0, PARTICLES / 3, PARTICLES - 5] {
        for (seed, jump) in JUMPS.into_iter().enumerate() {
            let s = Disordered::new(jump, PARTICLES, 20 + seed as u64).rotated(rotation);
            let pairs = pair_counts(&s);
            let form = Form::AveragedGradient;
            let reference = forces_all_pairs(
                &CubicSpline,
                &viscosity(),
                &ConstantViscosity,
                form,
                &s,
                None,
                None,
            );
            assert_eq!(pairs, reference.3, "{jump:?} rotated by {rotation}");
            assert!(
                pairs.iter().any(|&p| p > 16),
                "{jump:?}: too few pairs to test"
            );
        }
    }
}

/// Compares the fast force loop with the reference for one form and viscosity scale.
fn forces_match(form: Form, switched: bool) {
    let viscosity = viscosity();
    for (seed, jump) in JUMPS.into_iter().enumerate() {
        each_kernel!(kernel => {
            let what = format!("{jump:?} {kernel:?} {form:?} switched {switched}");
            // The pair-once walks, side by side where they can, also with the
            // positions' drop mid-array.
            for rotation in [0, PARTICLES / 3] {
                let s = Disordered::new(jump, PARTICLES, 10 + seed as u64).rotated(rotation);
                let switch = SwitchedViscosity {
                    alpha: &s.alpha,
                    half_inverse_alpha_max: 0.5 / viscosity.alpha,
                };
                let (fast, reference) = if switched {
                    (
                        forces_fast(&kernel, &viscosity, &switch, form, &s),
                        forces_all_pairs(&kernel, &viscosity, &switch, form, &s, None, None),
                    )
                } else {
                    (
                        forces_fast(&kernel, &viscosity, &ConstantViscosity, form, &s),
                        forces_all_pairs(&kernel, &viscosity, &ConstantViscosity, form, &s, None, None),
                    )
                };
                let what = format!("{what}, rotated by {rotation}");
                check_all(&format!("{what}: dv/dt"), &fast.0, &reference.0);
                check_all(&format!("{what}: du/dt"), &fast.1, &reference.1);
                let signal: Vec<Sum> =
                    reference.2.iter().map(|&v| Sum { value: v, scale: v }).collect();
                check_all(&format!("{what}: signal velocity"), &fast.2, &signal);
                assert_eq!(fast.3, reference.3, "{what}: pair counts");
                assert!(reference.3.iter().any(|&p| p > 16), "{what}: too few pairs to test");
            }
        });
    }
}

#[test]
fn averaged_gradient_forces_match_all_pairs() {
    forces_match(Form::AveragedGradient, false);
}

#[test]
fn grad_h_forces_match_all_pairs() {
    forces_match(Form::GradH, false);
}

#[test]
fn switched_viscosity_forces_match_all_pairs() {
    forces_match(Form::AveragedGradient, true);
    forces_match(Form::GradH, true);
}

/// The force loop on reconstructed velocities (van Leer) against the papers' form of the
/// limiter, with random slopes of both signs, constant and switched coefficients.
#[test]
fn reconstructed_viscosity_forces_match_all_pairs() {
    let viscosity = viscosity();
    let reconstruction = Reconstruction {
        limiter: SlopeLimiter::VanLeer,
        eta_crit: 0.0,
        eta_fold: 0.2,
    };
    for (seed, jump) in JUMPS.into_iter().enumerate() {
        // The states of `forces_match`. (Seed 60 draws a state whose supports span 180
        // slots on one side, more than the (n - 1) / 2 = 179 a run allows, where the
        // solve of h refuses the state: pairs whose shorter path is more than 179 slots
        // long are then found by neither slot, with or without this option.)
        let s = Disordered::new(jump, PARTICLES, 10 + seed as u64);
        let mut random = Random(70 + seed as u64);
        // Slopes of the size of the velocity over the spacing, 1 in 4 of the other sign.
        let gradient: Vec<f64> = (0..s.len())
            .map(|i| {
                let sign = if random.next() < 0.25 { -1.0 } else { 1.0 };
                sign * random.between(0.1, 2.0) * s.sound_speed[i] / s.smoothing_length[i]
            })
            .collect();
        let switch = SwitchedViscosity {
            alpha: &s.alpha,
            half_inverse_alpha_max: 0.5 / viscosity.alpha,
        };
        for form in [Form::AveragedGradient, Form::GradH] {
            each_kernel!(kernel => {
                let what = format!("{jump:?} {kernel:?} {form:?} reconstructed");
                let constant = Reconstructed { inner: ConstantViscosity, velocity_gradient: &gradient, reconstruction };
                let switched = Reconstructed { inner: switch, velocity_gradient: &gradient, reconstruction };
                for (fast, reference) in [
                    (
                        forces_fast(&kernel, &viscosity, &constant, form, &s),
                        forces_all_pairs(&kernel, &viscosity, &ConstantViscosity, form, &s, None, Some(&gradient)),
                    ),
                    (
                        forces_fast(&kernel, &viscosity, &switched, form, &s),
                        forces_all_pairs(&kernel, &viscosity, &switch, form, &s, None, Some(&gradient)),
                    ),
                    (
                        forces_fast(&kernel, &viscosity, &switched, form, &s),
                        forces_all_pairs(&kernel, &viscosity, &switch, form, &s, None, Some(&gradient)),
                    ),
                ] {
                    check_all(&format!("{what}: dv/dt"), &fast.0, &reference.0);
                    check_all(&format!("{what}: du/dt"), &fast.1, &reference.1);
                    assert_eq!(fast.3, reference.3, "{what}: pair counts");
                }
                // The reconstruction changes the forces: it is not the plain loop.
                let plain = forces_fast(&kernel, &viscosity, &ConstantViscosity, form, &s);
                let constant = forces_fast(&kernel, &viscosity, &constant, form, &s);
                assert!(plain.0.iter().zip(&constant.0).any(|(a, b)| a != b), "{what}");
            });
        }
    }
}

/// The force loop on supports of under eight slots a side (shorter than one of its
/// chunks) against the reference: both force forms, constant, switched and
/// reconstructed coefficients, every kernel.
#[test]
fn short_support_forces_match_all_pairs() {
    let viscosity = viscosity();
    // The reference's limiter (van Leer, without the close-pair factor).
    let reconstruction = Reconstruction {
        limiter: SlopeLimiter::VanLeer,
        eta_crit: 0.0,
        eta_fold: 0.2,
    };
    for (seed, jump) in [Jump::Toro3, Jump::Toro4].into_iter().enumerate() {
        let s = Disordered::with_short_supports(jump, PARTICLES, 80 + seed as u64);
        let switch = SwitchedViscosity {
            alpha: &s.alpha,
            half_inverse_alpha_max: 0.5 / viscosity.alpha,
        };
        let mut random = Random(90 + seed as u64);
        let gradient: Vec<f64> = (0..s.len())
            .map(|i| random.between(-2.0, 2.0) * s.sound_speed[i] / s.smoothing_length[i])
            .collect();
        let reconstructed = Reconstructed {
            inner: ConstantViscosity,
            velocity_gradient: &gradient,
            reconstruction,
        };
        for form in [Form::AveragedGradient, Form::GradH] {
            each_kernel!(kernel => {
                let what = format!("{jump:?} {kernel:?} {form:?} short supports");
                let runs = [
                    (
                        forces_fast(&kernel, &viscosity, &ConstantViscosity, form, &s),
                        forces_all_pairs(&kernel, &viscosity, &ConstantViscosity, form, &s, None, None),
                    ),
                    (
                        forces_fast(&kernel, &viscosity, &switch, form, &s),
                        forces_all_pairs(&kernel, &viscosity, &switch, form, &s, None, None),
                    ),
                    (
                        forces_fast(&kernel, &viscosity, &reconstructed, form, &s),
                        forces_all_pairs(&kernel, &viscosity, &ConstantViscosity, form, &s, None, Some(&gradient)),
                    ),
                ];
                for ((fast, reference), scale) in runs.into_iter().zip(["constant", "switched", "reconstructed"]) {
                    let what = format!("{what} {scale}");
                    check_all(&format!("{what}: dv/dt"), &fast.0, &reference.0);
                    check_all(&format!("{what}: du/dt"), &fast.1, &reference.1);
                    let signal: Vec<Sum> = reference.2.iter().map(|&v| Sum { value: v, scale: v }).collect();
                    check_all(&format!("{what}: signal velocity"), &fast.2, &signal);
                    assert_eq!(fast.3, reference.3, "{what}: pair counts");
                    assert!(reference.3.iter().any(|&p| p >= 3), "{what}: too few pairs to test");
                }
            });
        }
    }
}

#[test]
fn switch_inputs_match_all_pairs() {
    for (seed, jump) in JUMPS.into_iter().enumerate() {
        let s = Disordered::new(jump, PARTICLES, 20 + seed as u64);
        let around = s.neighbourhood();
        let signal = vec![1.0; s.len()];
        let state = s.switch_input(&signal);
        each_kernel!(kernel => {
            let what = format!("{jump:?} {kernel:?}");
            let mut velocity_gradient = vec![0.0; s.len()];
            dissipation::velocity_gradients_into(&kernel, &around, &s.mass, &s.velocity, &mut velocity_gradient);
            for (i, &fast_gradient) in velocity_gradient.iter().enumerate() {
                let h = s.smoothing_length[i];
                // Morris & Monaghan: -(1/rho_i) sum_j m_j v_ij W'(r_ij, h_i) x_ij / r_ij.
                let mut divergence = Sum::default();
                // Cullen & Dehnen: sums of m_j W' times r, v_ij x/r and a_ij x/r.
                let (mut norm, mut velocity_sum, mut acceleration_sum) =
                    (Sum::default(), Sum::default(), Sum::default());
                s.for_all_others(i, |j, dx, r| {
                    if r == 0.0 {
                        return;
                    }
                    let weight = s.mass[j] * kernel.derivative(r, h);
                    divergence.add(-weight * (s.velocity[i] - s.velocity[j]) * dx / r / s.density[i]);
                    norm.add(weight * r);
                    velocity_sum.add(weight * (s.velocity[i] - s.velocity[j]) * dx / r);
                    acceleration_sum.add(weight * (s.acceleration[i] - s.acceleration[j]) * dx / r);
                });
                let fast = dissipation::velocity_divergence(&kernel, &around, &state, i);
                check(&format!("{what}: divergence"), i, fast, divergence).unwrap();
                let gradient = velocity_sum.value / norm.value;
                let rate = acceleration_sum.value / norm.value - gradient * gradient;
                // The rounding of each sum, carried through the quotients.
                let rate_scale = acceleration_sum.scale / norm.value.abs()
                    + 2.0 * gradient.abs() * velocity_sum.scale / norm.value.abs()
                    + (acceleration_sum.value / norm.value).abs() * norm.scale / norm.value.abs()
                    + 2.0 * gradient * gradient * norm.scale / norm.value.abs();
                let fast = dissipation::divergence_rate(&kernel, &around, &state, i);
                let reference = Sum { value: rate, scale: rate_scale };
                check(&format!("{what}: divergence rate"), i, fast, reference).unwrap();
                let fast = fast_gradient;
                let gradient_scale = velocity_sum.scale / norm.value.abs()
                    + gradient.abs() * norm.scale / norm.value.abs();
                let reference = Sum { value: gradient, scale: gradient_scale };
                check(&format!("{what}: velocity gradient"), i, fast, reference).unwrap();
            }
        });
    }
}

#[test]
fn conductivity_matches_all_pairs() {
    let alpha_u = 0.7;
    for (seed, jump) in JUMPS.into_iter().enumerate() {
        let s = Disordered::new(jump, PARTICLES, 30 + seed as u64);
        let around = s.neighbourhood();
        for signal in [ConductivitySignal::Pressure, ConductivitySignal::Velocity] {
            each_kernel!(kernel => {
                let mut energy_rate = vec![0.0; s.len()];
                dissipation::add_conductivity(
                    &kernel,
                    alpha_u,
                    signal,
                    &around,
                    &s.velocity,
                    &s.mass,
                    &s.density,
                    &s.pressure,
                    &s.specific_energy,
                    &mut energy_rate,
                );
                let reference: Vec<Sum> = (0..s.len())
                    .map(|i| {
                        let mut sum = Sum::default();
                        let hi = s.smoothing_length[i];
                        s.for_all_others(i, |j, dx, r| {
                            let hj = s.smoothing_length[j];
                            if r == 0.0 || r >= SUPPORT * hi.max(hj) {
                                return;
                            }
                            let rho_mean = 0.5 * (s.density[i] + s.density[j]);
                            let v_signal = match signal {
                                ConductivitySignal::Pressure => {
                                    ((s.pressure[i] - s.pressure[j]).abs() / rho_mean).sqrt()
                                }
                                // Approaching pairs only: v_ij x_ij < 0.
                                ConductivitySignal::Velocity => {
                                    let approach = (s.velocity[i] - s.velocity[j]) * dx / r;
                                    if approach < 0.0 { -approach } else { 0.0 }
                                }
                            };
                            let dw = 0.5 * (kernel.derivative(r, hi) + kernel.derivative(r, hj));
                            let u_ij = s.specific_energy[i] - s.specific_energy[j];
                            sum.add(0.5 * alpha_u * s.mass[j] / rho_mean * v_signal * u_ij * dw);
                        });
                        sum
                    })
                    .collect();
                check_all(&format!("{jump:?} {kernel:?} {signal:?} conductivity"), &energy_rate, &reference);
            });
        }
    }
}

#[test]
fn density_mode_density_and_omega_match_all_pairs() {
    for (seed, jump) in JUMPS.into_iter().enumerate() {
        let s = Disordered::new(jump, PARTICLES, 40 + seed as u64);
        each_kernel!(kernel => {
            let n = s.len();
            let mut h = vec![0.0; n];
            let (mut density, mut omega) = (vec![0.0; n], vec![0.0; n]);
            smoothing::solve_into(&kernel, sph1d::scheme::Constraint::new(1.2), &s.position, &s.mass, s.length, smoothing::Solved {
                smoothing_length: &mut h,
                density: &mut density,
                omega: &mut omega,
                counts: &mut SupportCounts::default(),
            })
                .unwrap();
            let mut solved = Disordered::new(jump, PARTICLES, 40 + seed as u64);
            solved.smoothing_length.clone_from(&h);
            let reference = density_all_pairs(&kernel, &solved);
            check_all(&format!("{jump:?} {kernel:?} density at the solved h"), &density, &reference);
            for i in 0..n {
                // Omega_i = 1 + h_i / rho_i sum_j m_j dW/dh, dW/dh = -(W + r W') / h.
                let mut sum = Sum::default();
                let dw_dh = |r: f64| -(kernel.value(r, h[i]) + r * kernel.derivative(r, h[i])) / h[i];
                sum.add(h[i] / density[i] * s.mass[i] * dw_dh(0.0));
                solved.for_all_others(i, |j, _dx, r| sum.add(h[i] / density[i] * s.mass[j] * dw_dh(r)));
                let reference = Sum { value: 1.0 + sum.value, scale: 1.0 + sum.scale };
                check(&format!("{jump:?} {kernel:?} Omega"), i, omega[i], reference).unwrap();
            }
        });
    }
}

/// The comparison is sharp enough to see a sum that misses one pair: the reference with
/// one pair dropped disagrees with the fast loop.
#[test]
fn checker_sees_one_missing_pair() {
    let viscosity = viscosity();
    let s = Disordered::new(Jump::Seed, PARTICLES, 50);
    let fast = forces_fast(
        &CubicSpline,
        &viscosity,
        &ConstantViscosity,
        Form::AveragedGradient,
        &s,
    );
    // The pair of slot i where the cubic spline's gradient is steepest, r = h_i.
    let i = PARTICLES / 3;
    let steepest = |j: usize| {
        let r = periodic_separation(s.position[i], s.position[j], s.length).abs();
        (r - s.smoothing_length[i]).abs()
    };
    let j = (0..PARTICLES)
        .filter(|&j| j != i)
        .min_by(|&a, &b| steepest(a).total_cmp(&steepest(b)))
        .unwrap();
    let dropped = forces_all_pairs(
        &CubicSpline,
        &viscosity,
        &ConstantViscosity,
        Form::AveragedGradient,
        &s,
        Some((i, j)),
        None,
    );
    assert!(check("dv/dt", i, fast.0[i], dropped.0[i]).is_err());
    assert_eq!(fast.3[i], dropped.3[i] + 1);
    for other in (0..PARTICLES).filter(|&k| k != i) {
        check("dv/dt", other, fast.0[other], dropped.0[other]).unwrap();
    }
}
