//! Extreme parameters (docs/limits.md): the fewest particles a neighbour count allows,
//! neighbour counts up to the periodic limit, several adiabatic indices, density and
//! pressure ratios of 1e5, and a long run through many wave crossings.

use sph1d::particles::Particles;
use sph1d::run::{run, RunOptions};
use sph1d::scene::Scene;
use sph1d::step::Simulation;

fn seed_with(particles: usize, neighbors: usize) -> Scene {
    let mut scene = Scene::seed();
    scene.particles = particles;
    scene.sph.neighbors = neighbors;
    scene.validate().unwrap();
    scene
}

fn assert_physical(what: &str, p: &Particles) {
    for i in 0..p.len() {
        let (rho, pressure, u) = (p.density[i], p.pressure[i], p.specific_energy[i]);
        assert!(rho > 0.0 && rho.is_finite(), "{what}: rho[{i}] = {rho}");
        assert!(
            pressure > 0.0 && pressure.is_finite(),
            "{what}: P[{i}] = {pressure}"
        );
        assert!(u > 0.0 && u.is_finite(), "{what}: u[{i}] = {u}");
    }
}

/// Takes `steps` Courant steps; every one must pass the instability checks.
fn steps(scene: &Scene, steps: usize) -> Simulation {
    let mut simulation = Simulation::new(scene).unwrap();
    for _ in 0..steps {
        let dt = simulation.next_time_step().unwrap();
        simulation.step(dt).unwrap_or_else(|e| panic!("{e}"));
    }
    simulation
}

#[test]
fn fewest_particles_for_each_neighbor_count_run() {
    for k in [2, 3, 8, 32, 64] {
        let n = 2 * k + 1;
        let scene = seed_with(n, k);
        let simulation = steps(&scene, 200);
        assert_physical(&format!("N = {n}, k = {k}"), &simulation.particles);
        let mut too_few = scene.clone();
        too_few.particles = n - 1;
        assert!(
            too_few.validate().is_err(),
            "N = {} accepted for k = {k}",
            n - 1
        );
    }
}

#[test]
fn neighbor_counts_up_to_the_periodic_limit_run() {
    let n = 401;
    for k in [2, 4, 16, 64, 150, 200] {
        let scene = seed_with(n, k);
        let simulation = steps(&scene, 100);
        assert_physical(&format!("k = {k}"), &simulation.particles);
        let totals = simulation.particles.totals();
        assert!(
            totals.momentum.abs() < 1e-13 * totals.momentum_scale.max(1e-300),
            "k = {k}"
        );
    }
    assert!(seed_with(n, 200).validate().is_ok());
    let mut beyond = seed_with(n, 200);
    beyond.sph.neighbors = 201;
    assert!(beyond.validate().is_err());
}

/// Mean |rho - rho_exact| over the particles.
fn l1_density(scene: &Scene, p: &Particles, t: f64) -> f64 {
    sph1d::exact::solution::ExactSolution::of(scene)
        .and_then(|exact| exact.compare(p, t, None))
        .unwrap()
        .l1
        .rho
}

#[test]
fn sod_runs_for_each_adiabatic_index() {
    for gamma in [1.4, 5.0 / 3.0, 3.0] {
        let mut scene = seed_with(900, 16);
        scene.gamma = gamma;
        scene.snapshot_every = scene.t_end;
        let dir = tempfile::tempdir().unwrap();
        let summary = run(&scene, dir.path(), &RunOptions::default()).unwrap();
        let last = sph1d::snapshot::read(&dir.path().join(sph1d::run::snapshot_name(1))).unwrap();
        assert_physical(&format!("gamma = {gamma}"), &last.particles);
        assert!(summary.energy_relative_change.abs() < 1e-4, "{summary:?}");
        assert!(
            summary.momentum_relative_change.abs() < 1e-12,
            "{summary:?}"
        );
        // Much closer to the exact solution than the initial state is.
        let initial = Particles::from_scene(&scene);
        let mut still = initial.clone();
        for i in 0..still.len() {
            still.density[i] = if i < scene.part_counts().0 {
                1.0
            } else {
                0.125
            };
        }
        let error = l1_density(&scene, &last.particles, scene.t_end);
        let standing = l1_density(&scene, &still, scene.t_end);
        assert!(
            error < 0.25 * standing,
            "gamma = {gamma}: L1 {error} vs {standing}"
        );
    }
}

#[test]
fn density_and_pressure_ratios_of_1e5_start_physically() {
    // Equal-mass particles: the thin side of a 1e5 density ratio gets 1e-5 of them, so
    // 400 000 particles leave 4 there. The dense side's spacing then sets a time step
    // 1e5 times shorter than the thin side's; 10 steps are taken here.
    let mut scene = seed_with(400_000, 16);
    scene.right.as_mut().unwrap().density = 1e-5;
    scene.right.as_mut().unwrap().pressure = 1e-5;
    scene.validate().unwrap();
    assert_eq!(scene.part_counts().1, 4);
    let simulation = steps(&scene, 10);
    assert_physical("rho, P ratios 1e5", &simulation.particles);
    let mut fewer = scene.clone();
    fewer.particles = 40_000;
    let message = fewer.validate().unwrap_err().to_string();
    assert!(message.contains("both sides"), "{message}");
}

#[test]
fn long_run_keeps_energy_and_momentum() {
    // A smaller seed to t = 1: the shocks (speed 1.75) cross the periodic tube and each
    // other several times.
    let mut scene = seed_with(900, 16);
    scene.t_end = 1.0;
    scene.snapshot_every = 1.0;
    let dir = tempfile::tempdir().unwrap();
    let summary = run(&scene, dir.path(), &RunOptions::default()).unwrap();
    assert!(summary.energy_relative_change.abs() < 1e-4, "{summary:?}");
    assert!(
        summary.momentum_relative_change.abs() < 1e-12,
        "{summary:?}"
    );
}

#[test]
fn density_ratio_of_1e5_with_equal_spacing_runs_to_its_end_with_the_energy_limit() {
    // The built-in `ratio-1e5` (rho = 1 | 1e-5, P = 1 | 1e-5, equal spacing) at a quarter
    // of its particles. Full resolution: docs/limits.md.
    let mut scene = Scene::load("ratio-1e5").unwrap();
    scene.particles /= 4;
    scene.snapshot_every = scene.t_end;
    scene.validate().unwrap();
    let t_end = scene.t_end;
    assert!(
        t_end
            <= sph1d::exact::solution::ExactSolution::of(&scene)
                .unwrap()
                .validity_time()
    );

    // Without the energy limit the thin-side particles at the interface cool below
    // u = 0 within a few Courant steps: a clear instability, the last good state kept.
    let mut courant_only = scene.clone();
    courant_only.sph.energy_cfl = 0.0;
    let dir = tempfile::tempdir().unwrap();
    match run(&courant_only, dir.path(), &RunOptions::default()) {
        Err(error @ sph1d::run::RunError::Unstable { .. }) => {
            let message = error.to_string();
            assert!(
                message.contains("specific internal energy u = -"),
                "{message}"
            );
            let sph1d::run::RunError::Unstable { last_good, .. } = error else {
                unreachable!()
            };
            let kept = sph1d::snapshot::read(&last_good).unwrap();
            assert_physical("last good state", &kept.particles);
        }
        other => panic!("expected an instability, got {other:?}"),
    }

    let dir = tempfile::tempdir().unwrap();
    let summary = run(&scene, dir.path(), &RunOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(summary.time, t_end);
    let last = sph1d::snapshot::read(&dir.path().join(sph1d::run::snapshot_name(1))).unwrap();
    let p = &last.particles;
    assert_physical("rho, P ratios 1e5, equal spacing", p);
    // The masses stay those of the placement: the ratio is the density ratio.
    let (m_left, m_right) = scene.particle_masses();
    assert!((m_left / m_right - 1e5).abs() < 1e-6);
    assert!(p.mass.iter().all(|&m| m == m_left || m == m_right));
    assert!(summary.energy_relative_change.abs() < 1e-6, "{summary:?}");
    assert!(
        summary.momentum_relative_change.abs() < 1e-12,
        "{summary:?}"
    );
    // Much closer to the exact solution than the initial state is.
    let l1 = sph1d::exact::solution::ExactSolution::of(&scene)
        .and_then(|exact| exact.compare(p, t_end, None))
        .unwrap()
        .l1;
    let mut still = Particles::from_scene(&scene);
    for i in 0..still.len() {
        let state = if still.position[i] < scene.interface.unwrap() {
            scene.left.unwrap()
        } else {
            scene.right.unwrap()
        };
        still.density[i] = state.density;
        still.pressure[i] = state.pressure;
    }
    let standing = sph1d::exact::solution::ExactSolution::of(&scene)
        .and_then(|exact| exact.compare(&still, t_end, None))
        .unwrap()
        .l1;
    println!(
        "ratio-1e5 at N = {}: {} steps, L1 rho {:.4e} (still {:.4e}), P {:.4e} (still {:.4e}), \
         energy change {:.2e}",
        scene.particles,
        summary.steps,
        l1.rho,
        standing.rho,
        l1.p,
        standing.p,
        summary.energy_relative_change
    );
    assert!(l1.rho < 0.25 * standing.rho, "{l1:?} vs {standing:?}");
    assert!(l1.p < 0.25 * standing.p, "{l1:?} vs {standing:?}");
}
