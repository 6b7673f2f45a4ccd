use super::*;
use crate::sph::hydro::ConstantViscosity;
use crate::sph::kernel::CubicSpline;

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
        slots_per_side: 8,
        reach: 2.0 * h[0],
        length: 1.0,
    };
    let density = vec![1.0; n];
    let sound_speed = vec![1.0; n];
    let (zero, signal_velocity) = (vec![0.0; n], vec![2.0; n]);
    let switch = ViscositySwitch {
        rule: SwitchRule::MorrisMonaghan,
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
        let state = SwitchInput {
            velocity: &velocity,
            acceleration: &zero,
            mass: &mass,
            density: &density,
            sound_speed: &sound_speed,
            signal_velocity: &signal_velocity,
        };
        switch.evolve_into(&CubicSpline, &around, &state, 1e-2, &mut alpha);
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
        let state = SwitchInput {
            velocity: &rest,
            acceleration: &zero,
            mass: &mass,
            density: &density,
            sound_speed: &sound_speed,
            signal_velocity: &signal_velocity,
        };
        switch.evolve_into(&CubicSpline, &around, &state, 1e-2, &mut alpha);
    }
    assert!(alpha.iter().all(|&a| (a - 0.1).abs() < 1e-6 && a >= 0.1));
}

#[test]
fn cullen_dehnen_jumps_to_the_local_alpha_of_a_linear_flow() {
    // On a lattice, v = g (x - 1/2) and a = q (x - 1/2) around the middle: the
    // gradient estimate is exact for linear fields, so d(div v)/dt = q - g^2 and, with
    // H = 2h = 0.02, v_sig/2 = c = 1, A = g^2 - q = 4000:
    // alpha_loc = alpha_max H^2 A / (1 + H^2 A).
    let n = 200;
    let (position, mass, h) = lattice(n, 1.0);
    let around = Neighbourhood {
        position: &position,
        smoothing_length: &h,
        slots_per_side: 8,
        reach: 2.0 * h[0],
        length: 1.0,
    };
    let (g, q) = (-20.0, -3600.0);
    let velocity: Vec<f64> = position.iter().map(|&x| g * (x - 0.5)).collect();
    let acceleration: Vec<f64> = position.iter().map(|&x| q * (x - 0.5)).collect();
    let (density, sound_speed, signal_velocity) = (vec![1.0; n], vec![1.0; n], vec![2.0; n]);
    let state = SwitchInput {
        velocity: &velocity,
        acceleration: &acceleration,
        mass: &mass,
        density: &density,
        sound_speed: &sound_speed,
        signal_velocity: &signal_velocity,
    };
    let switch = ViscositySwitch {
        rule: SwitchRule::CullenDehnen,
        alpha_min: 0.1,
        alpha_max: 1.5,
        decay: 0.1,
    };
    let mut alpha = vec![0.1; n];
    switch.evolve_into(&CubicSpline, &around, &state, 1e-3, &mut alpha);
    let h2a = 4.0 * h[0] * h[0] * (g * g - q);
    let expected = 1.5 * h2a / (1.0 + h2a);
    let middle = alpha[n / 2];
    assert!(
        (middle - expected).abs() < 1e-12 * expected,
        "{middle} vs {expected}"
    );
    // Steady (a = 0) expansion: d(div v)/dt = -g^2 < 0 as well, but small at this h:
    // alpha_loc = 1.5 * 0.16 / 1.16 = 0.21; from alpha = 0.5 it decays towards that.

    let expanding: Vec<f64> = velocity.iter().map(|v| -v).collect();
    let zero = vec![0.0; n];
    let state = SwitchInput {
        velocity: &expanding,
        acceleration: &zero,
        ..state
    };
    let mut alpha = vec![0.5; n];
    let dt = 1e-3;
    switch.evolve_into(&CubicSpline, &around, &state, dt, &mut alpha);
    let local = 1.5 * 0.16 / 1.16;
    let expected = local + (0.5 - local) * (-dt * 0.1 / h[0]).exp();
    let middle = alpha[n / 2];
    assert!((middle - expected).abs() < 1e-12, "{middle} vs {expected}");
}

#[test]
fn cullen_dehnen_decays_to_the_floor_in_a_uniform_flow() {
    let n = 200;
    let (position, mass, h) = lattice(n, 1.0);
    let around = Neighbourhood {
        position: &position,
        smoothing_length: &h,
        slots_per_side: 8,
        reach: 2.0 * h[0],
        length: 1.0,
    };
    let (velocity, acceleration) = (vec![0.7; n], vec![0.0; n]);
    let (density, sound_speed, signal_velocity) = (vec![1.0; n], vec![1.0; n], vec![2.0; n]);
    let state = SwitchInput {
        velocity: &velocity,
        acceleration: &acceleration,
        mass: &mass,
        density: &density,
        sound_speed: &sound_speed,
        signal_velocity: &signal_velocity,
    };
    let switch = ViscositySwitch {
        rule: SwitchRule::CullenDehnen,
        alpha_min: 0.1,
        alpha_max: 1.0,
        decay: 0.1,
    };
    // One step: alpha_loc = 0, so alpha = exp(-dt l c / h) = exp(-0.1).
    let mut alpha = vec![1.0; n];
    let dt = 1e-2;
    switch.evolve_into(&CubicSpline, &around, &state, dt, &mut alpha);
    let once = (-dt * 0.1 / h[0]).exp();
    assert!(
        alpha.iter().all(|&a| (a - once).abs() < 1e-15),
        "{}",
        alpha[0]
    );
    // After ln(10) / 0.1 = 23 steps it reaches the floor exactly and stays there.
    for _ in 0..30 {
        switch.evolve_into(&CubicSpline, &around, &state, dt, &mut alpha);
        assert!(alpha.iter().all(|&a| (0.1..=1.0).contains(&a)));
    }
    assert!(alpha.iter().all(|&a| a == 0.1));
}

const LIMITERS: [SlopeLimiter; 2] = [SlopeLimiter::VanLeer, SlopeLimiter::Minmod];

fn reconstruction(limiter: SlopeLimiter, eta_crit: f64) -> Reconstruction {
    Reconstruction {
        limiter,
        eta_crit,
        eta_fold: 0.2,
    }
}

fn geometry(dx: f64, h_i: f64, h_j: f64) -> PairGeometry<f64> {
    PairGeometry {
        dx,
        r: dx.abs(),
        h_i,
        h_j,
    }
}

#[test]
fn the_limiters_vanish_for_slopes_of_opposite_sign_and_are_symmetric() {
    let pair = geometry(0.01, 0.01, 0.012);
    for limiter in LIMITERS {
        let rec = reconstruction(limiter, 0.0);
        assert_eq!(rec.pair_slope(3.0, -2.0, &pair), 0.0);
        assert_eq!(rec.pair_slope(-3.0, 2.0, &pair), 0.0);
        assert_eq!(rec.pair_slope(0.0, 2.0, &pair), 0.0);
        for (a, b) in [(3.0, 2.0), (-0.5, -7.0), (1e-3, 4.0), (2.0, 2.0)] {
            let slope = rec.pair_slope(a, b, &pair);
            assert_eq!(slope, rec.pair_slope(b, a, &pair), "{limiter:?}");
            // Between the two slopes, of their sign; equal slopes are kept.
            assert!(slope.abs() >= f64::min(a.abs(), b.abs()) * (1.0 - 1e-15));
            assert!(slope.abs() <= f64::max(a.abs(), b.abs()) && slope * a > 0.0);
        }
        assert_eq!(rec.pair_slope(2.0, 2.0, &pair), 2.0);
    }
    // Minmod keeps the smaller; van Leer is the papers' Phi(A) (s_i + s_j) / 2.
    let minmod = reconstruction(SlopeLimiter::Minmod, 0.0);
    assert_eq!(minmod.pair_slope(-0.5, -7.0, &pair), -0.5);
    let van_leer = reconstruction(SlopeLimiter::VanLeer, 0.0);
    let (a, b) = (3.0, 0.7);
    let ratio: f64 = a / b;
    let phi = (4.0 * ratio / ((1.0 + ratio) * (1.0 + ratio))).clamp(0.0, 1.0);
    let papers = 0.5 * phi * (a + b);
    assert!((van_leer.pair_slope(a, b, &pair) - papers).abs() < 1e-15 * papers);
}

#[test]
fn the_reconstructed_viscosity_vanishes_in_a_linear_flow_and_is_symmetric() {
    // v = g x on a lattice (away from the periodic wrap): the gradients are exactly
    // g, so the reconstructed velocities meet at each midpoint and Pi = 0, where
    // the plain v_ij gives a compressive Pi > 0.
    let n = 200;
    let (position, mass, h) = lattice(n, 1.0);
    let around = Neighbourhood {
        position: &position,
        smoothing_length: &h,
        slots_per_side: 8,
        reach: 2.0 * h[0],
        length: 1.0,
    };
    let g = -3.0;
    let velocity: Vec<f64> = position.iter().map(|&x| g * x).collect();
    let mut gradient = vec![0.0; n];
    velocity_gradients_into(&CubicSpline, &around, &mass, &velocity, &mut gradient);
    let viscosity = crate::sph::hydro::Viscosity {
        alpha: 1.0,
        beta: 2.0,
        epsilon: 0.01,
    };
    for limiter in LIMITERS {
        let scale = Reconstructed {
            inner: ConstantViscosity,
            velocity_gradient: &gradient,
            reconstruction: reconstruction(limiter, 0.0),
        };
        for i in 20..n - 20 {
            assert!((gradient[i] - g).abs() < 1e-12, "{}", gradient[i]);
            let j = i + 1;
            let dx = position[i] - position[j];
            let pair = geometry(dx, h[i], h[j]);
            let vij = velocity[i] - velocity[j];
            let reconstructed = scale.viscous_velocity_difference(i, j, vij, &pair);
            assert!(reconstructed.abs() < 1e-12 * vij.abs(), "{reconstructed}");
            let pi = |v: f64| viscosity.pi(v * dx, dx.abs(), h[i], 1.0, 1.0);
            assert!(pi(vij) > 0.0);
            assert!(pi(reconstructed).abs() < 1e-9 * pi(vij));
        }
    }
    // Any slopes: the pair's reconstructed difference is antisymmetric, so Pi_ij
    // (a function of v_ij x_ij) is symmetric in (i, j).
    let slopes = [40.0, -5.0, 12.0, 13.0, -1.0];
    let v = [0.3, -0.2, 0.1, 0.5, 0.0];
    for limiter in LIMITERS {
        let scale = Reconstructed {
            inner: ConstantViscosity,
            velocity_gradient: &slopes,
            reconstruction: reconstruction(limiter, 1.0),
        };
        for i in 0..5 {
            for j in 0..5 {
                let dx = 0.01 * (i as f64 - j as f64);
                let ij =
                    scale.viscous_velocity_difference(i, j, v[i] - v[j], &geometry(dx, 0.01, 0.02));
                let ji = scale.viscous_velocity_difference(
                    j,
                    i,
                    v[j] - v[i],
                    &geometry(-dx, 0.02, 0.01),
                );
                assert_eq!(ij, -ji, "{limiter:?} {i} {j}");
            }
        }
    }
}

#[test]
fn close_pairs_fade_out_the_reconstruction() {
    let rec = reconstruction(SlopeLimiter::VanLeer, 1.0);
    let h = 0.01;
    // At or beyond eta_c = 1 (r >= h) the slope is the limiter's; below, it fades as
    // exp(-((eta - 1) / 0.2)^2).
    assert_eq!(rec.pair_slope(2.0, 2.0, &geometry(0.015, h, h)), 2.0);
    assert_eq!(rec.pair_slope(2.0, 2.0, &geometry(0.01, h, h)), 2.0);
    let faded = rec.pair_slope(2.0, 2.0, &geometry(-0.008, h, 0.5 * h));
    let expected = 2.0 * (-1.0f64).exp();
    assert!((faded - expected).abs() < 1e-9 * expected, "{faded}");
    assert!(rec.pair_slope(2.0, 2.0, &geometry(0.001, h, h)) < 1e-8);
}

#[test]
fn the_lane_gaussian_is_exp_of_minus_z_squared() {
    for k in 0..=600 {
        let z = k as f64 * 0.01;
        let exact = (-z * z).exp();
        let lanes = gaussian(z);
        assert!(
            (lanes - exact).abs() <= 1e-9 * exact,
            "z = {z}: {lanes} vs {exact}"
        );
    }
    assert!(gaussian(100.0) < 1e-17);
}

#[test]
fn conductivity_conserves_energy_and_flows_from_hot_to_cold() {
    let n = 300;
    let (position, mass, h) = lattice(n, 1.0);
    let around = Neighbourhood {
        position: &position,
        smoothing_length: &h,
        slots_per_side: 8,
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
        ConductivitySignal::Pressure,
        &around,
        &ConductivityInput {
            velocity: &vec![0.0; n],
            mass: &mass,
            density: &density,
            pressure: &pressure,
            specific_energy: &specific_energy,
        },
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
    // The velocity signal: nothing where the gas moves as one (the jump is a
    // contact), heat flow where it converges, and energy conserved again.
    let uniform = vec![0.3; n];
    let converging: Vec<f64> = position.iter().map(|&x| 0.5 - x).collect();
    for (velocity, on) in [(&uniform, false), (&converging, true)] {
        let mut energy_rate = vec![0.0; n];
        add_conductivity(
            &CubicSpline,
            1.0,
            ConductivitySignal::Velocity,
            &around,
            &ConductivityInput {
                velocity,
                mass: &mass,
                density: &density,
                pressure: &pressure,
                specific_energy: &specific_energy,
            },
            &mut energy_rate,
        );
        if on {
            assert!(energy_rate[n / 2 - 1] < 0.0 && energy_rate[n / 2] > 0.0);
            let total: f64 = mass.iter().zip(&energy_rate).map(|(m, r)| m * r).sum();
            let scale: f64 = mass
                .iter()
                .zip(&energy_rate)
                .map(|(m, r)| (m * r).abs())
                .sum();
            assert!(total.abs() < 1e-12 * scale, "{total} of {scale}");
        } else {
            assert!(energy_rate.iter().all(|&r| r == 0.0));
        }
    }
}
