//! The force loop's conductivity and gradient sums, and the switches' step from them,
//! against the separate walks of [`super::super`] on a disordered state.

use super::*;
use crate::sph::dissipation::{
    add_conductivity, ConductivityInput, ConductivitySignal, Neighbourhood, SwitchInput,
};
use crate::sph::hydro::{
    forces_into, AveragedGradient, ConstantViscosity, Extras, ForceInput, ForceOutput,
    ForceWorkspace, GradientSums, Viscosity,
};
use crate::sph::kernel::{CubicSpline, WendlandC4};
use crate::sph::neighbors::{GridFinder, NeighborFinder, SupportCounts};

/// A periodic state with random spacings over a factor of 4, a density jump of 8 in
/// the middle, and random velocities, energies and accelerations (seeded xorshift).
struct State {
    position: Vec<f64>,
    id: Vec<u32>,
    velocity: Vec<f64>,
    specific_energy: Vec<f64>,
    mass: Vec<f64>,
    density: Vec<f64>,
    pressure: Vec<f64>,
    sound_speed: Vec<f64>,
    smoothing_length: Vec<f64>,
    acceleration: Vec<f64>,
    counts: SupportCounts,
}

fn state(n: usize, k: usize) -> State {
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut uniform = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let gaps: Vec<f64> = (0..n)
        .map(|i| (if i < n / 2 { 1.0 } else { 8.0 }) * (0.5 + 1.5 * uniform()))
        .collect();
    let total: f64 = gaps.iter().sum();
    let mut x = 0.0;
    let position: Vec<f64> = gaps
        .iter()
        .map(|g| {
            x += g / total;
            x - g / total
        })
        .collect();
    let mut random = |scale: f64| -> Vec<f64> { (0..n).map(|_| scale * uniform()).collect() };
    let velocity: Vec<f64> = random(2.0).iter().map(|v| v - 1.0).collect();
    let specific_energy = random(1.0).iter().map(|u| 0.5 + u).collect::<Vec<_>>();
    let density = random(1.0).iter().map(|r| 0.2 + r).collect::<Vec<_>>();
    let acceleration: Vec<f64> = random(20.0).iter().map(|a| a - 10.0).collect();
    let pressure: Vec<f64> = density
        .iter()
        .zip(&specific_energy)
        .map(|(r, u)| 0.4 * r * u)
        .collect();
    let sound_speed = pressure
        .iter()
        .zip(&density)
        .map(|(p, r)| (1.4 * p / r).sqrt())
        .collect();
    let id: Vec<u32> = (0..n as u32).collect();
    let mut smoothing_length = vec![0.0; n];
    let mut counts = SupportCounts::default();
    GridFinder.smoothing_lengths_and_counts_into(
        &position,
        &id,
        1.0,
        k,
        &mut smoothing_length,
        &mut counts,
    );
    State {
        position,
        id,
        velocity,
        specific_energy,
        mass: vec![1.0 / n as f64; n],
        density,
        pressure,
        sound_speed,
        smoothing_length,
        acceleration,
        counts,
    }
}

/// The force loop on `s` with `extras`: $du/dt$, $G$, $D$ and the signal velocities.
fn force_loop<K: Kernel>(kernel: &K, s: &State, k: usize, extras: Extras) -> [Vec<f64>; 4] {
    let n = s.position.len();
    let input = ForceInput {
        position: &s.position,
        velocity: &s.velocity,
        specific_energy: &s.specific_energy,
        mass: &s.mass,
        density: &s.density,
        pressure: &s.pressure,
        sound_speed: &s.sound_speed,
        smoothing_length: &s.smoothing_length,
        slots_per_side: k,
        length: 1.0,
    };
    let [mut a, mut dudt, mut vsig, mut gradient, mut norm] = std::array::from_fn(|_| vec![0.0; n]);
    let output = ForceOutput {
        acceleration: &mut a,
        energy_rate: &mut dudt,
        signal_velocity: &mut vsig,
        gradient: &mut gradient,
        gradient_norm: &mut norm,
    };
    let viscosity = Viscosity {
        alpha: 1.0,
        beta: 2.0,
        epsilon: 0.01,
    };
    let mut workspace = ForceWorkspace::default();
    let (scale, form) = (&ConstantViscosity, &AveragedGradient);
    forces_into(
        kernel,
        &viscosity,
        scale,
        form,
        &input,
        extras,
        &s.counts,
        &mut workspace,
        output,
    );
    [dudt, gradient, norm, vsig]
}

/// `got` against `expected` slot by slot, to `tolerance` of the largest magnitude.
fn close(what: &str, got: &[f64], expected: &[f64], tolerance: f64) {
    let scale = expected.iter().fold(0.0f64, |m, e| m.max(e.abs()));
    assert!(scale > 0.0, "{what}: all zero");
    for (i, (g, e)) in got.iter().zip(expected).enumerate() {
        assert!(
            (g - e).abs() <= tolerance * scale,
            "{what}, slot {i}: {g} against {e}"
        );
    }
}

/// The conduction the force loop folds into $du/dt$ is [`add_conductivity`]'s, for
/// both signals and two kernels, at round-off; without conductivity nothing is added.
#[test]
fn the_force_loops_conduction_is_the_conductivity_walks() {
    for k in [8, 40] {
        let s = state(500, k);
        let plain = force_loop(&CubicSpline, &s, k, Extras::default());
        for signal in [ConductivitySignal::Pressure, ConductivitySignal::Velocity] {
            let alpha_u = 0.7;
            let extras = Extras {
                conductivity: Some((0.5 * alpha_u, signal)),
                gradient: GradientSums::None,
            };
            let fused = force_loop(&WendlandC4, &s, k, extras);
            let mut expected = force_loop(&WendlandC4, &s, k, Extras::default())[0].clone();
            let around = Neighbourhood {
                position: &s.position,
                smoothing_length: &s.smoothing_length,
                slots_per_side: k,
                reach: 2.0 * s.smoothing_length.iter().fold(0.0, |m: f64, &h| m.max(h)),
                length: 1.0,
            };
            let conducted = ConductivityInput {
                velocity: &s.velocity,
                mass: &s.mass,
                density: &s.density,
                pressure: &s.pressure,
                specific_energy: &s.specific_energy,
            };
            add_conductivity(
                &WendlandC4,
                alpha_u,
                signal,
                &around,
                &conducted,
                &mut expected,
            );
            close(&format!("k {k}, {signal:?}"), &fused[0], &expected, 1e-12);
            assert!(fused[1].iter().all(|&g| g == 0.0));
        }
        let again = force_loop(&CubicSpline, &s, k, Extras::default());
        assert_eq!(plain, again);
    }
}

/// The switches' step from the force loop's sums, and for Cullen & Dehnen the gather of
/// the accelerations' gradient, gives the $\alpha_i$ of [`ViscositySwitch::evolve_into`]
/// at round-off.
#[test]
fn the_switch_step_from_the_sums_is_evolve_into() {
    for (k, rule, gradient) in [
        (8, SwitchRule::MorrisMonaghan, GradientSums::Numerator),
        (40, SwitchRule::MorrisMonaghan, GradientSums::Numerator),
        (8, SwitchRule::CullenDehnen, GradientSums::WithNorm),
        (40, SwitchRule::CullenDehnen, GradientSums::WithNorm),
    ] {
        let s = state(600, k);
        let n = s.position.len();
        let extras = Extras {
            conductivity: None,
            gradient,
        };
        let [_, g, d, vsig] = force_loop(&CubicSpline, &s, k, extras);
        let switch = ViscositySwitch {
            rule,
            alpha_min: 0.05,
            alpha_max: 1.5,
            decay: 0.2,
        };
        let dt = 2e-3;
        let start: Vec<f64> = (0..n)
            .map(|i| 0.05 + 1.4 * ((i * 37) % 101) as f64 / 100.0)
            .collect();
        let mut expected = start.clone();
        let around = Neighbourhood {
            position: &s.position,
            smoothing_length: &s.smoothing_length,
            slots_per_side: k,
            reach: 2.0 * s.smoothing_length.iter().fold(0.0, |m: f64, &h| m.max(h)),
            length: 1.0,
        };
        let input = SwitchInput {
            velocity: &s.velocity,
            acceleration: &s.acceleration,
            mass: &s.mass,
            density: &s.density,
            sound_speed: &s.sound_speed,
            signal_velocity: &vsig,
        };
        switch.evolve_into(&CubicSpline, &around, &input, dt, &mut expected);
        let mut sums_a = vec![0.0; n];
        if rule == SwitchRule::CullenDehnen {
            let own = (
                &s.smoothing_length[..],
                &s.counts.before[..],
                &s.counts.after[..],
            );
            let columns = (&s.position[..], &s.mass[..], &s.acceleration[..]);
            acceleration_gradient_sums_of::<crate::lanes::portable::F64x8, _>(
                &CubicSpline,
                columns,
                1.0,
                0,
                own,
                &mut sums_a,
            );
        }
        let sums = SwitchSums {
            gradient: &g,
            gradient_norm: &d,
            acceleration_gradient: &sums_a,
            density: &s.density,
            sound_speed: &s.sound_speed,
            smoothing_length: &s.smoothing_length,
            signal_velocity: &vsig,
        };
        let mut alpha = start.clone();
        switch.advance_from_sums(&sums, dt, &mut alpha);
        close(&format!("{rule:?} at k = {k}"), &alpha, &expected, 1e-11);
        assert!(
            alpha.iter().zip(&start).any(|(a, b)| a != b),
            "{rule:?}: alpha moved"
        );
        let _ = &s.id;
    }
}
