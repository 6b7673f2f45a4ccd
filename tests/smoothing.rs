//! Whole runs with `smoothing = "density"` ($h = \eta m/\rho$ and the grad-h terms):
//! the constraint holds every step, energy and momentum are conserved pair by pair, and
//! the runs are bitwise the same on one and two threads.

use sph1d::integrate::Simulation;
use sph1d::particles::Particles;
use sph1d::scene::{Scene, SmoothingKind};
use sph1d::smoothing::TOLERANCE;

/// The seed's Sod tube with fewer particles, in density mode.
fn density_scene(particles: usize, eta: f64, t_end: f64) -> Scene {
    let mut scene = Scene::seed();
    scene.particles = particles;
    scene.sph.neighbors = 8;
    scene.sph.smoothing = SmoothingKind::Density;
    scene.sph.eta = eta;
    scene.t_end = t_end;
    scene.snapshot_every = t_end;
    scene.validate().unwrap();
    scene
}

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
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
        scene.left.velocity = 0.3;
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
