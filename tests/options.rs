//! The `[sph]` options in whole runs: every kernel, the viscosity switches and the
//! conductivity keep the runs deterministic and conservative, and the switch does what
//! it is for.

use crate::common::in_pool;

use sph1d::scene::{KernelKind, Scene, ViscosityKind};
use sph1d::step::Simulation;

fn small_scene(overrides: &[String]) -> Scene {
    let mut scene = Scene::seed();
    scene.particles = 1200;
    scene.sph.neighbors = 8;
    scene.t_end = 0.02;
    scene.with_overrides(overrides).unwrap()
}

/// Steps to the end time on `threads` threads; the final state.
fn final_state(scene: &Scene, threads: usize) -> Simulation {
    in_pool(threads, || {
        let mut simulation = Simulation::new(scene).unwrap();
        while simulation.time < scene.t_end {
            let dt = simulation
                .courant_time_step()
                .min(scene.t_end - simulation.time);
            simulation.step(dt).unwrap();
        }
        simulation
    })
}

#[test]
fn every_kernel_and_option_is_deterministic_and_conservative() {
    let kernels = [
        KernelKind::CubicSpline,
        KernelKind::QuinticSpline,
        KernelKind::WendlandC2,
        KernelKind::WendlandC4,
    ];
    let options = [
        vec![],
        vec!["sph.viscosity=morris-monaghan".to_string()],
        vec!["sph.viscosity=cullen-dehnen".to_string()],
        vec!["sph.conductivity=true".to_string()],
        vec![
            "sph.reconstruction=van-leer".to_string(),
            "sph.conductivity=true".to_string(),
            "sph.conductivity_signal=velocity".to_string(),
        ],
        vec![
            "sph.reconstruction=minmod".to_string(),
            "sph.reconstruction_eta_crit=1".to_string(),
            "sph.viscosity=cullen-dehnen".to_string(),
        ],
    ];
    for kernel in kernels {
        for option in &options {
            let mut overrides = option.clone();
            overrides.push(format!("sph.kernel={}", kernel.name()));
            let scene = small_scene(&overrides);
            let initial = sph1d::particles::Particles::from_scene(&scene).totals();
            let one = final_state(&scene, 1);
            let two = final_state(&scene, 2);
            assert_eq!(one.step, two.step, "{overrides:?}");
            assert!(
                one.particles == two.particles,
                "{overrides:?}: 1 vs 2 threads"
            );
            let totals = two.particles.totals();
            let momentum = (totals.momentum - initial.momentum) / totals.momentum_scale;
            assert!(momentum.abs() < 1e-12, "{overrides:?}: momentum {momentum}");
            let energy = (totals.energy() - initial.energy()) / initial.energy();
            assert!(energy.abs() < 1e-4, "{overrides:?}: energy {energy}");
        }
    }
}

#[test]
fn the_switch_is_high_at_the_shock_and_decays_to_the_floor_elsewhere() {
    let mut scene = small_scene(&[]);
    scene.t_end = 0.04;
    scene.sph.viscosity = ViscosityKind::MorrisMonaghan;
    scene.sph.alpha_min = 0.1;
    scene.sph.alpha_max = 1.0;
    let end = final_state(&scene, 2);
    let p = &end.particles;
    let alpha_at = |lower: f64, upper: f64| {
        (0..p.len())
            .filter(|&i| lower < p.position[i] && p.position[i] < upper)
            .map(|i| p.viscosity_alpha[i])
            .fold(0.0, f64::max)
    };
    // Undisturbed left state: the rarefaction has reached 0.45 and the wave from the
    // wrap at 0 = 1 has reached 0.07 by t = 0.04.
    let quiet = alpha_at(0.15, 0.4);
    assert!(quiet < 0.12, "alpha in the undisturbed gas: {quiet}");
    // The shock is near 0.5 + 1.75 t = 0.57.
    let shock = alpha_at(0.55, 0.6);
    assert!(shock > 0.5, "alpha at the shock: {shock}");
    assert!(p.viscosity_alpha.iter().all(|&a| (0.1..=1.0).contains(&a)));
}

#[test]
fn cullen_dehnen_rises_at_the_shock_and_sits_at_the_floor_elsewhere() {
    let mut scene = small_scene(&["sph.viscosity=cullen-dehnen".to_string()]);
    scene.t_end = 0.04;
    scene.sph.alpha_min = 0.1;
    scene.sph.alpha_max = 1.0;
    // A decay ten times faster than the default, so that the gas ahead of the shock has
    // decayed from the initial alpha_max before the shock reaches it (the right state's
    // tau = h / (l c) is 0.007 here): what remains at the shock is the switch's own.
    scene.sph.alpha_decay = 1.0;
    let end = final_state(&scene, 2);
    let p = &end.particles;
    let alpha_at = |lower: f64, upper: f64| {
        (0..p.len())
            .filter(|&i| lower < p.position[i] && p.position[i] < upper)
            .map(|i| p.viscosity_alpha[i])
            .fold(0.0, f64::max)
    };
    // Undisturbed gas on both sides (the shock is near 0.5 + 1.75 t = 0.57, the
    // rarefaction's head at 0.45, the waves from the wrap at 0 = 1 at 0.07 and 0.93).
    let quiet_left = alpha_at(0.15, 0.4);
    let quiet_right = alpha_at(0.6, 0.85);
    assert!(
        quiet_left == 0.1 && quiet_right == 0.1,
        "alpha in the undisturbed gas: {quiet_left}, {quiet_right}"
    );
    // At the shock alpha_loc reaches about 0.3 alpha_max (0.29 measured): the particle
    // crosses the shock in about H / v_shock, so H^2 A ~ dv v_shock is of the order of
    // v_sig^2, not much larger.
    let shock = alpha_at(0.54, 0.6);
    assert!(shock > 0.25, "alpha at the shock: {shock}");
    assert!(p.viscosity_alpha.iter().all(|&a| (0.1..=1.0).contains(&a)));
}

#[test]
fn a_sod_run_with_cullen_dehnen_is_physical_and_its_error_bounded() {
    let run = |viscosity: &str| {
        let mut scene = Scene::seed()
            .with_overrides(&[format!("sph.viscosity={viscosity}")])
            .unwrap();
        scene.particles = 1800;
        scene.sph.neighbors = 8;
        scene.snapshot_every = scene.t_end;
        let dir = tempfile::tempdir().unwrap();
        let summary =
            sph1d::run::run(&scene, dir.path(), &sph1d::run::RunOptions::default()).unwrap();
        let last = sph1d::snapshot::read(&dir.path().join(sph1d::run::snapshot_name(1))).unwrap();
        (summary, last.particles)
    };
    let (constant, _) = run("constant");
    let (switched, p) = run("cullen-dehnen");
    assert_eq!(switched.time, 0.1);
    for i in 0..p.len() {
        assert!(p.density[i] > 0.0 && p.pressure[i] > 0.0 && p.specific_energy[i] > 0.0);
    }
    assert!(p.viscosity_alpha.iter().all(|&a| (0.1..=1.0).contains(&a)));
    assert!(switched.momentum_relative_change.abs() < 1e-12);
    assert!(switched.energy_relative_change.abs() < 1e-4);
    // Measured 2.99e-3 against 1.95e-3 with the constant alpha = 1: at k = 8 the floor
    // alpha_min = 0.1 leaves particle noise in the rarefaction and at the contact
    // undamped (docs/accuracy.md). The bound keeps it within 1.6 times the constant's.
    let (l1_constant, l1_switched) = (constant.l1.unwrap().rho, switched.l1.unwrap().rho);
    assert!(
        l1_switched < 1.6 * l1_constant,
        "L1(rho): cullen-dehnen {l1_switched:.4e}, constant {l1_constant:.4e}"
    );
}
