use super::*;

#[test]
fn refusals_name_the_quantity_and_values() {
    let cases = [
        (
            RestartRefusal::Time { time: -1.0 },
            "time -1 is not finite and >= 0",
        ),
        (
            RestartRefusal::EndTimeNotAfter {
                t_end: 0.1,
                time: 0.2,
            },
            "t_end = 0.1 is not after the snapshot's time 0.2",
        ),
        (
            RestartRefusal::Constants {
                gamma: 1.4,
                length: 2.0,
                scene_gamma: 1.6,
                scene_length: 1.0,
            },
            "gamma = 1.4 and length = 2 differ from the recorded scene's 1.6 and 1",
        ),
        (
            RestartRefusal::ParticleCount {
                stored: 10,
                scene: 12,
            },
            "10 particles stored, but the recorded scene has 12",
        ),
        (
            RestartRefusal::Ids {
                particles: 4,
                slot: 2,
                id: 9,
            },
            "not a permutation of 0..4 (slot 2 has id 9)",
        ),
        (
            RestartRefusal::NotFinite {
                column: "rho",
                slot: 3,
                value: f64::NAN,
            },
            "`rho` is NaN in slot 3",
        ),
        (
            RestartRefusal::OutOfRange {
                column: "alpha",
                slot: 5,
                value: 2.0,
                expected: Expected::Alpha { min: 0.1, max: 1.0 },
            },
            "`alpha` = 2 in slot 5 (must lie in [alpha_min, alpha_max] = [0.1, 1])",
        ),
        (
            RestartRefusal::MissingAlpha {
                viscosity: "cullen-dehnen",
            },
            "the cullen-dehnen viscosity switch, but the snapshot has no `alpha`",
        ),
        (RestartRefusal::UnexpectedAlpha, "constant viscosity"),
        (
            RestartRefusal::StepLimit {
                step: 20,
                max_steps: 20,
            },
            "at step 20, not below the limit max_steps = 20; give a larger --max-steps",
        ),
    ];
    for (refusal, text) in cases {
        let message = refusal.to_string();
        assert!(message.contains(text), "{message}");
    }
}

#[test]
fn a_restart_changes_limits_and_cadence_only() {
    let scene = Scene::seed();
    let changes = Changes {
        t_end: Some(0.2),
        snapshot_every: Some(0.05),
        max_steps: Some(99),
        time_step_floor: Some(0.0),
        set: vec![
            "l1_window=[0.2, 0.8]".to_string(),
            "max_steps=100".to_string(),
        ],
    };
    let changed = changes.apply(&scene).unwrap();
    assert_eq!(
        (changed.t_end, changed.snapshot_every, changed.max_steps),
        (0.2, 0.05, 100)
    );
    assert_eq!(
        (changed.time_step_floor, changed.l1_window),
        (0.0, Some([0.2, 0.8]))
    );
    assert_eq!(Changes::default().apply(&scene).unwrap(), scene);
    for item in ["sph.cfl=0.2", "particles=100", "gamma"] {
        let changes = Changes {
            set: vec![item.to_string()],
            ..Changes::default()
        };
        let error = changes.apply(&scene).unwrap_err().to_string();
        assert!(
            error.contains(item) && error.contains("may change only t_end"),
            "{error}"
        );
    }
    let error = Changes::t_end(-1.0).apply(&scene).unwrap_err().to_string();
    assert!(error.contains("`t_end` = -1"), "{error}");
}

#[test]
fn stored_columns_are_checked_against_their_ranges() {
    let scene = Scene::seed();
    let length = scene.length;
    let mut particles = Particles::from_scene(&scene);
    particles.smoothing_length.fill(0.01);
    particles.signal_velocity.fill(1.0);
    particles.density.fill(1.0);
    particles.pressure.fill(1.0);
    particles.sound_speed.fill(1.0);
    assert_eq!(check_state(&particles, length), Ok(()));
    let mut bad = particles.clone();
    bad.position[3] = length;
    assert_eq!(
        check_state(&bad, length),
        Err(RestartRefusal::OutOfRange {
            column: "x",
            slot: 3,
            value: length,
            expected: Expected::InTube { length },
        })
    );
    let mut bad = particles.clone();
    bad.specific_energy[7] = -1.0;
    assert!(matches!(
        check_state(&bad, length),
        Err(RestartRefusal::OutOfRange {
            column: "u",
            slot: 7,
            expected: Expected::NonNegative,
            ..
        })
    ));
    let mut bad = particles.clone();
    bad.id[1] = bad.id[0];
    assert!(matches!(
        check_state(&bad, length),
        Err(RestartRefusal::Ids { slot: 1, .. })
    ));
    let mut bad = particles;
    bad.mass[2] = f64::INFINITY;
    assert!(matches!(
        check_state(&bad, length),
        Err(RestartRefusal::NotFinite {
            column: "m",
            slot: 2,
            ..
        })
    ));
}
