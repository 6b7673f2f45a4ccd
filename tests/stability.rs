//! Each instability check, provoked: the run stops with a message naming the step, the
//! time, the particle and the quantity, the snapshots already written stay readable,
//! and the state before the failed step is written as `last_good_step_NNNNNN.npy`.

use sph1d::particles::Particles;
use sph1d::run::{last_good_name, run, snapshot_name, RunError, RunOptions};
use sph1d::scene::Scene;
use sph1d::snapshot;
use sph1d::step::stability::InstabilityReason;
use sph1d::step::Simulation;

fn small_seed() -> Scene {
    let mut scene = Scene::seed();
    scene.particles = 400;
    scene.sph.neighbors = 16;
    scene.validate().unwrap();
    scene
}

/// Two streams colliding at |v| = 1e200: the viscosity overflows in the first step.
fn colliding_streams() -> Scene {
    let mut scene = small_seed();
    scene.left.as_mut().unwrap().velocity = 1e200;
    scene.right.as_mut().unwrap().velocity = -1e200;
    scene.validate().unwrap();
    scene
}

fn unstable(result: Result<sph1d::run::RunSummary, RunError>) -> (String, std::path::PathBuf, u64) {
    match result {
        Err(error @ RunError::Unstable { .. }) => {
            let message = error.to_string();
            let RunError::Unstable {
                last_good, step, ..
            } = error
            else {
                unreachable!()
            };
            (message, last_good, step)
        }
        other => panic!("expected an instability, got {other:?}"),
    }
}

#[test]
fn max_steps_stops_the_run_and_keeps_the_last_good_state() {
    let dir = tempfile::tempdir().unwrap();
    let mut scene = small_seed();
    scene.max_steps = 7;
    let error = run(&scene, dir.path(), &RunOptions::default()).unwrap_err();
    let message = error.to_string();
    let RunError::StepLimit {
        snapshot: last_good,
        max_steps,
        ..
    } = error
    else {
        panic!("expected the step limit, got {message}");
    };
    assert!(
        message.starts_with("reached the step limit max_steps = 7 at t = "),
        "{message}"
    );
    assert_eq!(max_steps, 7);
    assert_eq!(last_good, dir.path().join(last_good_name(7)));
    assert!(message.contains("last_good_step_000007.npy"), "{message}");
    // The first snapshot is intact; the last good state is the one 7 steps produce.
    let first = snapshot::read(&dir.path().join(snapshot_name(0))).unwrap();
    assert_eq!(first.meta.step, 0);
    let kept = snapshot::read(&last_good).unwrap();
    assert_eq!(kept.meta.step, 7);
    let mut simulation = Simulation::new(&scene).unwrap();
    for _ in 0..7 {
        simulation.step(simulation.courant_time_step()).unwrap();
    }
    assert_eq!(kept.meta.time, simulation.time);
    // As in every snapshot, P and c are those of the stored rho and u.
    simulation.prepare_output();
    assert!(
        kept.particles == simulation.particles,
        "the last good state differs"
    );
}

#[test]
fn time_step_floor_stops_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let mut scene = small_seed();
    scene.time_step_floor = 0.01; // the Courant step is about 1e-3 of t_end here
    let (message, last_good, step) = unstable(run(&scene, dir.path(), &RunOptions::default()));
    assert!(
        message.starts_with("unstable at step 0, t = 0"),
        "{message}"
    );
    assert!(
        message.contains("time step dt = ") && message.contains("time_step_floor"),
        "{message}"
    );
    assert_eq!(step, 0);
    assert_eq!(snapshot::read(&last_good).unwrap().meta.step, 0);
}

#[test]
fn collapsing_time_step_is_caught_by_the_default_floor() {
    let dir = tempfile::tempdir().unwrap();
    let (message, _, _) = unstable(run(
        &colliding_streams(),
        dir.path(),
        &RunOptions::default(),
    ));
    assert!(
        message.starts_with("unstable at step 0") && message.contains("below the floor"),
        "{message}"
    );
}

#[test]
fn non_finite_state_in_a_step_is_caught_and_the_state_before_it_restored() {
    let mut scene = colliding_streams();
    scene.time_step_floor = 0.0;
    let mut simulation = Simulation::new(&scene).unwrap();
    let before = simulation.particles.clone();
    let error = simulation.step(simulation.courant_time_step()).unwrap_err();
    assert_eq!(error.step, 1);
    let message = error.to_string();
    assert!(message.starts_with("unstable at step 1, t = "), "{message}");
    assert!(
        message.contains("x = -inf") || message.contains("x = inf"),
        "{message}"
    );
    assert!(message.contains("not finite"), "{message}");
    simulation.restore_last_good();
    assert_eq!((simulation.time, simulation.step), (0.0, 0));
    assert_eq!(simulation.particles, before);

    let dir = tempfile::tempdir().unwrap();
    let (message, last_good, step) = unstable(run(&scene, dir.path(), &RunOptions::default()));
    assert!(message.contains("last_good_step_000000.npy"), "{message}");
    assert_eq!(step, 0);
    assert_eq!(snapshot::read(&last_good).unwrap().particles, before);
}

/// A state handed to the simulation (as a restart would), spoiled at slot 5.
fn spoiled(spoil: impl Fn(&mut Particles)) -> sph1d::step::stability::Instability {
    let scene = small_seed();
    let mut particles = Particles::from_scene(&scene);
    spoil(&mut particles);
    let error = Simulation::from_state(&scene, particles, 0.25, 40)
        .err()
        .unwrap();
    assert_eq!((error.step, error.time), (40, 0.25), "{error}");
    error
}

fn spoiled_slot_5(spoil: impl Fn(&mut Particles)) -> String {
    let error = spoiled(spoil);
    assert_eq!(error.id, 5, "{error}");
    error.to_string()
}

#[test]
fn each_quantity_check_names_the_quantity() {
    assert_eq!(
        spoiled(|p| p.specific_energy[5] = -0.5).reason,
        InstabilityReason::Energy { u: -0.5 }
    );
    let message = spoiled_slot_5(|p| p.specific_energy[5] = -0.5);
    assert!(
        message.contains("particle id 5") && message.contains("specific internal energy u = -0.5"),
        "{message}"
    );
    let message = spoiled_slot_5(|p| p.specific_energy[5] = 0.0);
    assert!(message.contains("pressure P = 0"), "{message}");
    let message = spoiled_slot_5(|p| p.specific_energy[5] = f64::INFINITY);
    assert!(
        message.contains("specific internal energy u = inf"),
        "{message}"
    );
    assert!(matches!(
        spoiled(|p| p.specific_energy[5] = 0.0).reason,
        InstabilityReason::Pressure { pressure, u, .. } if pressure == 0.0 && u == 0.0
    ));
    assert!(matches!(
        spoiled(|p| p.velocity[5] = f64::NAN).reason,
        InstabilityReason::Velocity { v } if v.is_nan()
    ));
    let message = spoiled_slot_5(|p| p.velocity[5] = f64::NAN);
    assert!(message.contains("velocity v = NaN"), "{message}");
    // Density by summation is a sum of positive terms, so rho <= 0 needs a bad mass.
    // (it reaches every neighbour of slot 5: the first slot reported is slot 0).
    assert!(matches!(
        spoiled(|p| p.mass[5] = -1.0).reason,
        InstabilityReason::Density { rho } if rho < 0.0
    ));
    let message = spoiled(|p| p.mass[5] = -1.0).to_string();
    assert!(message.contains("density rho = -"), "{message}");
}

#[test]
fn kernel_support_reaching_half_the_domain_is_caught() {
    // Two clumps half a tube apart: the k-th nearest of each particle is at L/2.
    let mut scene = small_seed();
    scene.particles = 5;
    scene.sph.neighbors = 2;
    scene.validate().unwrap();
    let mut particles = Particles::from_scene(&scene);
    particles
        .position
        .copy_from_slice(&[0.0, 0.0, 0.5, 0.5, 0.5]);
    let error = Simulation::from_state(&scene, particles, 0.0, 0)
        .err()
        .unwrap();
    assert_eq!(
        error.reason,
        InstabilityReason::SupportTooWide {
            smoothing_length: 0.25,
            half_length: 0.5,
        }
    );
    let message = error.to_string();
    assert!(
        message.contains("smoothing length h = 2.5") && message.contains("half the domain"),
        "{message}"
    );
}

#[test]
fn unphysical_initial_state_is_bad_input_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let mut scene = small_seed();
    scene.left.as_mut().unwrap().pressure = 1e-320; // u = P / (0.4 rho) underflows: P = 0 after the EOS
    scene.left.as_mut().unwrap().density = 1e300;
    let result = run(&scene, &out, &RunOptions::default());
    assert!(
        matches!(result, Err(RunError::InitialState(_))),
        "{result:?}"
    );
    assert!(!out.exists());
}

/// A step that fails after the run has moved: the state put back (and written as the
/// last good snapshot) is the one the previous step ended with, including the smoothing
/// lengths, densities, pressures and sound speeds recomputed from the kept columns.
#[test]
fn failed_step_after_several_restores_the_previous_state_exactly() {
    let mut simulation = Simulation::new(&small_seed()).unwrap();
    for _ in 0..5 {
        simulation.step(simulation.courant_time_step()).unwrap();
    }
    simulation.prepare_output();
    let before = simulation.particles.clone();
    let (time, step) = (simulation.time, simulation.step);
    // A thousand Courant steps at once drives some energy negative.
    let error = simulation
        .step(1e3 * simulation.courant_time_step())
        .unwrap_err();
    assert_eq!(error.step, 6);
    assert_ne!(simulation.particles, before);
    simulation.restore_last_good();
    assert_eq!((simulation.time, simulation.step), (time, step));
    assert!(
        simulation.particles == before,
        "the restored state differs from the one step 5 ended with"
    );
}
