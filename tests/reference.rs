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
        specific_energy: &s.specific_energy,
        mass: &s.mass,
        density: &s.density,
        pressure: &s.pressure,
        sound_speed: &s.sound_speed,
        smoothing_length: &s.smoothing_length,
        slots_per_side: s.slots_per_side(),
        length: s.length,
    };
    let output = ForceOutput {
        acceleration: &mut acceleration,
        energy_rate: &mut energy_rate,
        signal_velocity: &mut signal,
        gradient: &mut [],
        gradient_norm: &mut [],
    };
    fn run<K: Kernel, S: PairViscosityScale, G: PairPressure>(
        kernel: &K,
        viscosity: &Viscosity,
        scale: &S,
        pressure: &G,
        input: &ForceInput,
        counts: &SupportCounts,
        output: ForceOutput,
    ) {
        let mut workspace = ForceWorkspace::default();
        hydro::forces_into(
            kernel,
            viscosity,
            scale,
            pressure,
            input,
            hydro::Extras::default(),
            counts,
            &mut workspace,
            output,
        );
    }
    match form {
        Form::AveragedGradient => run(
            kernel,
            viscosity,
            scale,
            &AveragedGradient,
            &input,
            &counts,
            output,
        ),
        Form::GradH => run(
            kernel,
            viscosity,
            scale,
            &GradH { omega: &s.omega },
            &input,
            &counts,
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

mod matches;
