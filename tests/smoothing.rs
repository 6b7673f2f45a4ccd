//! Whole runs with `smoothing = "density"` ($h = \eta m/\rho$ and the grad-h terms):
//! the constraint holds every step, energy and momentum are conserved pair by pair, and
//! the runs are bitwise the same on one and two threads.

use crate::common::in_pool;

use sph1d::particles::Particles;
use sph1d::scene::{Scene, SmoothingKind};
use sph1d::scheme::TOLERANCE;
use sph1d::step::Simulation;

/// The seed's Sod tube with fewer particles, in density mode.
fn density_scene(particles: usize, eta: f64, t_end: f64) -> Scene {
    let mut scene = Scene::seed();
    scene.particles = particles;
    scene.sph.smoothing = SmoothingKind::Density;
    scene.sph.eta = eta;
    scene.t_end = t_end;
    scene.snapshot_every = t_end;
    scene.validate().unwrap();
    scene
}

/// Steps to the end time; checks $\rho_i h_i = \eta m_i$ after every force pass.
fn run_to_end(scene: &Scene) -> Simulation {
    let mut simulation = Simulation::new(scene).unwrap();
    let mut passes = 1;
    let mut iterations = simulation.smoothing.iterations;
    while simulation.time < scene.t_end {
        let dt = simulation
            .courant_time_step()
            .min(scene.t_end - simulation.time);
        simulation.step(dt).unwrap();
        let p = &simulation.particles;
        for i in 0..p.len() {
            let residual =
                (p.density[i] * p.smoothing_length[i] / (scene.sph.eta * p.mass[i]) - 1.0).abs();
            assert!(
                residual <= TOLERANCE,
                "step {}: {residual}",
                simulation.step
            );
        }
        passes += 1;
        iterations += simulation.smoothing.iterations;
    }
    // Newton from the previous step's h: about two evaluations per particle and pass.
    let per_particle = iterations as f64 / (passes * scene.particles) as f64;
    assert!(
        per_particle < 3.0,
        "{per_particle} evaluations per particle"
    );
    simulation
}

#[test]
fn a_density_mode_sod_run_conserves_energy_and_momentum() {
    for eta in [1.2, 1.5] {
        let mut scene = density_scene(1200, eta, 0.05);
        scene.left.as_mut().unwrap().velocity = 0.3;
        let initial = Particles::from_scene(&scene).totals();
        let end = in_pool(2, || run_to_end(&scene));
        let totals = end.particles.totals();
        let momentum = (totals.momentum - initial.momentum) / totals.momentum_scale;
        assert!(momentum.abs() < 1e-12, "eta {eta}: momentum {momentum}");
        let energy = (totals.energy() - initial.energy()) / initial.energy();
        assert!(energy.abs() < 1e-4, "eta {eta}: energy {energy}");
    }
}

/// The force pass alone: $\sum_i m_i (v_i a_i + \dot u_i) = 0$ and $\sum_i m_i a_i = 0$
/// to round-off at any state, here Sod's with a velocity field on it.
#[test]
fn the_grad_h_terms_conserve_energy_pair_by_pair() {
    let scene = density_scene(1200, 1.2, 0.05);
    let mut particles = Particles::from_scene(&scene);
    for (i, v) in particles.velocity.iter_mut().enumerate() {
        *v = 0.5 * (i as f64 * 0.37).sin();
    }
    let simulation = Simulation::from_state(&scene, particles, 0.0, 0).unwrap();
    let p = &simulation.particles;
    let (mut power, mut power_scale, mut force, mut force_scale) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..p.len() {
        let (kinetic, thermal) = (p.velocity[i] * p.acceleration[i], p.energy_rate[i]);
        power += p.mass[i] * (kinetic + thermal);
        power_scale += p.mass[i] * (kinetic.abs() + thermal.abs());
        force += p.mass[i] * p.acceleration[i];
        force_scale += p.mass[i] * p.acceleration[i].abs();
    }
    assert!(power_scale > 0.0 && force_scale > 0.0);
    assert!(
        power.abs() < 1e-13 * power_scale,
        "{power} of {power_scale}"
    );
    assert!(
        force.abs() < 1e-13 * force_scale,
        "{force} of {force_scale}"
    );
}

#[test]
fn density_mode_runs_are_bitwise_identical_on_one_and_two_threads() {
    let scene = density_scene(3600, 1.2, 0.01);
    let one = in_pool(1, || run_to_end(&scene));
    let two = in_pool(2, || run_to_end(&scene));
    assert_eq!(one.step, two.step);
    assert!(one.particles == two.particles, "1 vs 2 threads differ");
}

/// Without viscosity the grad-h forces are minus the gradient of the thermal energy
/// $E = \sum_j m_j u_j(\rho_j)$ at fixed entropies ($u = A\rho^{\gamma-1}/(\gamma-1)$,
/// so $du/d\rho = P/\rho^2$), with every $\rho_j$ and $h_j$ solved together:
/// $m_i a_i = -\partial E/\partial x_i$, checked by centred differences on a perturbed
/// lattice. The averaged-gradient form, which ignores $\partial h/\partial x$, misses by
/// four orders of magnitude more.
#[test]
fn grad_h_forces_are_minus_the_gradient_of_the_thermal_energy() {
    use sph1d::sph::hydro::{self, ForceInput, ForceOutput, ForceWorkspace, Viscosity};
    use sph1d::sph::hydro::{AveragedGradient, GradH, PairPressure};
    use sph1d::sph::kernel::CubicSpline;
    use sph1d::sph::neighbors::SupportCounts;
    use sph1d::sph::smoothing::{solve_into, Solved};

    let (n, length, gamma, eta) = (200, 1.0, 1.4, 1.2);
    let dx = length / n as f64;
    let tau = 2.0 * std::f64::consts::PI;
    let base: Vec<f64> = (0..n)
        .map(|i| {
            let x = (i as f64 + 0.5) * dx;
            x + 0.2 * dx * (3.0 * tau * x).sin()
        })
        .collect();
    let mass = vec![dx; n];
    let entropy: Vec<f64> = base.iter().map(|&x| 1.0 + 0.3 * (tau * x).cos()).collect();
    let solve = |position: &[f64]| {
        let (mut h, mut rho, mut omega) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut counts = SupportCounts::default();
        solve_into(
            &CubicSpline,
            sph1d::scheme::Constraint::new(eta),
            position,
            &mass,
            length,
            Solved {
                smoothing_length: &mut h,
                density: &mut rho,
                omega: &mut omega,
                counts: &mut counts,
            },
        )
        .map(|summary| (h, rho, omega, summary.slots_per_side, counts))
        .unwrap()
    };
    let thermal_energy = |position: &[f64]| {
        let (_, rho, _, _, _) = solve(position);
        (0..n)
            .map(|j| mass[j] * entropy[j] * rho[j].powf(gamma - 1.0) / (gamma - 1.0))
            .sum::<f64>()
    };
    let (h, rho, omega, slots, counts) = solve(&base);
    let pressure: Vec<f64> = (0..n).map(|j| entropy[j] * rho[j].powf(gamma)).collect();
    let sound_speed: Vec<f64> = (0..n)
        .map(|j| (gamma * pressure[j] / rho[j]).sqrt())
        .collect();
    let velocity = vec![0.0; n];
    let accelerations = |pressure_form: &dyn Fn(&ForceInput, ForceOutput)| {
        let input = ForceInput {
            position: &base,
            velocity: &velocity,
            specific_energy: &velocity,
            mass: &mass,
            density: &rho,
            pressure: &pressure,
            sound_speed: &sound_speed,
            smoothing_length: &h,
            slots_per_side: slots,
            length,
        };
        let (mut a, mut dudt, mut vsig) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        pressure_form(
            &input,
            ForceOutput {
                acceleration: &mut a,
                energy_rate: &mut dudt,
                signal_velocity: &mut vsig,
                gradient: &mut [],
                gradient_norm: &mut [],
            },
        );
        a
    };
    fn forces<G: PairPressure>(
        pressure: &G,
        input: &ForceInput,
        counts: &SupportCounts,
        output: ForceOutput,
    ) {
        let inviscid = Viscosity {
            alpha: 0.0,
            beta: 0.0,
            epsilon: 0.01,
        };
        hydro::forces_into(
            &CubicSpline,
            &inviscid,
            &sph1d::sph::hydro::ConstantViscosity,
            pressure,
            input,
            sph1d::sph::hydro::Extras::default(),
            counts,
            &mut ForceWorkspace::default(),
            output,
        );
    }
    let grad_h =
        accelerations(&|input, output| forces(&GradH { omega: &omega }, input, &counts, output));
    let averaged =
        accelerations(&|input, output| forces(&AveragedGradient, input, &counts, output));
    let (mut worst_grad_h, mut worst_averaged) = (0.0f64, 0.0f64);
    let delta = 1e-3 * dx;
    for i in (0..n).step_by(7) {
        let mut moved = base.clone();
        moved[i] = base[i] + delta;
        let plus = thermal_energy(&moved);
        moved[i] = base[i] - delta;
        let minus = thermal_energy(&moved);
        let force = -(plus - minus) / (2.0 * delta);
        let scale = mass[i] * pressure[i] / (rho[i] * dx);
        worst_grad_h = worst_grad_h.max((mass[i] * grad_h[i] - force).abs() / scale);
        worst_averaged = worst_averaged.max((mass[i] * averaged[i] - force).abs() / scale);
    }
    // Measured: 1.4e-8 (the differences' truncation and the solver's tolerance) and
    // 2.4e-4.
    assert!(worst_grad_h < 1e-6, "grad-h: {worst_grad_h}");
    assert!(worst_averaged > 1e-5, "averaged: {worst_averaged}");
}

/// A restart continues from the snapshot's $h$ (the Newton iteration's starting point),
/// so it writes the uninterrupted run's bytes.
#[test]
fn a_density_mode_restart_writes_the_uninterrupted_bytes() {
    use sph1d::run::{self, snapshot_name, RunOptions};
    let every = 1.0 / 512.0;
    let mut scene = density_scene(900, 1.2, 4.0 * every);
    scene.snapshot_every = every;
    let full = tempfile::tempdir().unwrap();
    in_pool(2, || run::run(&scene, full.path(), &RunOptions::default())).unwrap();
    let other = tempfile::tempdir().unwrap();
    let snapshot = full.path().join(snapshot_name(1));
    in_pool(1, || {
        run::resume(
            &snapshot,
            &Default::default(),
            other.path(),
            &RunOptions::default(),
        )
    })
    .unwrap();
    for index in 2..=4 {
        let name = snapshot_name(index);
        let read = |dir: &std::path::Path| crate::common::state_bytes(&dir.join(&name));
        assert!(
            read(full.path()) == read(other.path()),
            "{name} differs after a restart"
        );
    }
}

/// A failed step puts back the state the previous step ended with, bit for bit: the
/// kept $h$ (the Newton iteration's result) and the $\rho$, $P$, $c$ recomputed from it.
#[test]
fn a_failed_density_mode_step_restores_the_previous_state_exactly() {
    let scene = density_scene(900, 1.2, 0.05);
    let mut simulation = Simulation::new(&scene).unwrap();
    for _ in 0..5 {
        simulation.step(simulation.courant_time_step()).unwrap();
    }
    simulation.prepare_output();
    let before = simulation.particles.clone();
    let error = simulation
        .step(1e3 * simulation.courant_time_step())
        .unwrap_err();
    assert_eq!(error.step, 6);
    assert_ne!(simulation.particles, before);
    simulation.restore_last_good();
    assert_eq!(simulation.step, 5);
    assert!(
        simulation.particles == before,
        "the restored state differs from the one step 5 ended with"
    );
}
