//! Each fast pass against its all-pairs reference ([`super`]): density, pair counts,
//! both force forms with constant, switched and reconstructed viscosity, short
//! supports, the switches' inputs, the conductivity and the density-mode $\Omega$; and
//! the check's own test, that a missing pair shows.

use super::*;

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
                    &dissipation::ConductivityInput {
                        velocity: &s.velocity,
                        mass: &s.mass,
                        density: &s.density,
                        pressure: &s.pressure,
                        specific_energy: &s.specific_energy,
                    },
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
