use super::*;

#[test]
fn the_state_check_flags_each_bad_field_with_its_value() {
    use InstabilityReason as R;
    let scene = Scene::seed();
    let mut p = Particles::from_scene(&scene);
    p.density.fill(1.0);
    p.pressure.fill(1.0);
    assert_eq!(check_particle(&p, 0), Ok(()));
    type Spoil = fn(&mut Particles);
    let u = p.specific_energy[0];
    let cases: [(Spoil, InstabilityReason, &str); 7] = [
        (
            |p| p.position[0] = f64::INFINITY,
            R::Position { x: f64::INFINITY },
            "position x = inf",
        ),
        (
            |p| p.velocity[0] = f64::NEG_INFINITY,
            R::Velocity {
                v: f64::NEG_INFINITY,
            },
            "velocity v = -inf",
        ),
        (
            |p| p.density[0] = 0.0,
            R::Density { rho: 0.0 },
            "density rho = 0",
        ),
        (
            |p| p.density[0] = f64::INFINITY,
            R::Density { rho: f64::INFINITY },
            "density rho = inf",
        ),
        (
            |p| p.specific_energy[0] = -1e-3,
            R::Energy { u: -1e-3 },
            "specific internal energy u = -0.001",
        ),
        (
            |p| p.pressure[0] = 0.0,
            R::Pressure {
                pressure: 0.0,
                u,
                rho: 1.0,
            },
            "pressure P = 0 (u = ",
        ),
        (
            |p| p.pressure[0] = f64::INFINITY,
            R::Pressure {
                pressure: f64::INFINITY,
                u,
                rho: 1.0,
            },
            "pressure P = inf",
        ),
    ];
    for (spoil, reason, text) in cases {
        let mut bad = p.clone();
        spoil(&mut bad);
        assert_eq!(check_particle(&bad, 0), Err(reason), "{text}");
        assert!(reason.to_string().starts_with(text), "{reason}");
    }
    // NaN compares unequal, so match on the variant.
    let mut bad = p.clone();
    bad.position[0] = f64::NAN;
    assert!(matches!(check_particle(&bad, 0), Err(R::Position { x }) if x.is_nan()));
    bad.position[0] = 0.5;
    bad.pressure[0] = f64::NAN;
    assert!(
        matches!(check_particle(&bad, 0), Err(R::Pressure { pressure, .. }) if pressure.is_nan())
    );
    // The first failing quantity in check order is reported.
    bad.density[0] = -1.0;
    assert_eq!(check_particle(&bad, 0), Err(R::Density { rho: -1.0 }));
}

#[test]
fn every_reason_names_its_quantity_and_values() {
    use InstabilityReason as R;
    let cases = [
        (
            R::SupportTooWide {
                smoothing_length: 2.5,
                half_length: 0.5,
            },
            &[
                "smoothing length h = 2.500000e0",
                "half the domain",
                "L/2 = 5.000000e-1",
            ][..],
        ),
        (
            R::SmoothingLengthNotFinite {
                smoothing_length: f64::NAN,
            },
            &["smoothing length h = NaN", "not finite"][..],
        ),
        (
            R::Smoothing(SmoothingError::Omega(-0.5)),
            &["Omega = -5.000000e-1", "not > 0"][..],
        ),
        (
            R::TimeStepBelowFloor {
                dt: 1e-12,
                time_step_floor: 1e-9,
                t_end: 0.1,
                floor: 1e-10,
            },
            &[
                "time step dt = 1.000000e-12",
                "time_step_floor * t_end = 1e-9 * 1e-1",
                "= 1.000000e-10",
            ][..],
        ),
        (
            R::StepLimit {
                steps: 5,
                max_steps: 5,
                t_end: 0.2,
                dt: 1e-4,
            },
            &[
                "step count: 5 steps",
                "t_end = 2e-1",
                "max_steps = 5",
                "dt = 1.000000e-4",
            ][..],
        ),
    ];
    for (reason, parts) in cases {
        let text = reason.to_string();
        for part in parts {
            assert!(text.contains(part), "{text} lacks {part}");
        }
    }
    let instability = Instability {
        step: 3,
        time: 0.5,
        id: 7,
        position: 0.25,
        reason: R::Energy { u: -2.0 },
    };
    assert_eq!(
        instability.to_string(),
        "unstable at step 3, t = 5.000000e-1: particle id 7 at x = 2.500000e-1: \
         specific internal energy u = -2"
    );
}

#[test]
fn time_step_checks() {
    use InstabilityReason as R;
    let mut scene = Scene::seed();
    assert_eq!(time_step_problem(&scene, 0, 1e-4), None);
    let floor = scene.time_step_floor * scene.t_end;
    assert_eq!(
        time_step_problem(&scene, 0, 1e-12),
        Some(R::TimeStepBelowFloor {
            dt: 1e-12,
            time_step_floor: scene.time_step_floor,
            t_end: scene.t_end,
            floor,
        })
    );
    let what = time_step_problem(&scene, 0, 1e-12).unwrap().to_string();
    assert!(
        what.contains("time_step_floor") && what.contains("1.000000e-10"),
        "{what}"
    );
    assert!(matches!(
        time_step_problem(&scene, 0, f64::NAN),
        Some(R::TimeStepBelowFloor { dt, .. }) if dt.is_nan()
    ));
    scene.max_steps = 5;
    assert_eq!(
        time_step_problem(&scene, 5, 1e-4),
        Some(R::StepLimit {
            steps: 5,
            max_steps: 5,
            t_end: scene.t_end,
            dt: 1e-4
        })
    );
    let what = time_step_problem(&scene, 5, 1e-4).unwrap().to_string();
    assert!(what.contains("max_steps = 5"), "{what}");
    assert_eq!(time_step_problem(&scene, 4, 1e-4), None);
}

/// The lane-wise check agrees with [`check_state_of`] on every mix of special
/// values, one particle at a time and eight at once, on every lane form.
#[test]
fn the_lane_check_agrees_with_the_state_check() {
    struct Check;
    impl crate::lanes::Lanewise for Check {
        type Output = ();
        #[inline(always)]
        fn run<W: crate::lanes::Wide>(self) {
            lane_check_agrees::<W>()
        }
    }
    for form in crate::lanes::LaneForm::supported() {
        form.run(Check);
    }
}

#[inline(always)]
fn lane_check_agrees<F64x8: crate::lanes::Wide>() {
    use crate::lanes::LANES;
    let lane = F64x8::lane;
    let values = [
        1.0,
        0.0,
        -0.0,
        -1.0,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
    ];
    let mut states = Vec::new();
    for &x in &[0.5, f64::NAN, f64::INFINITY] {
        for &v in &values {
            for &rho in &values {
                for &pressure in &values {
                    for &u in &values {
                        states.push([x, v, rho, pressure, u]);
                    }
                }
            }
        }
    }
    for chunk in states.chunks_exact(LANES) {
        let field = |k: usize| -> [f64; LANES] { std::array::from_fn(|l| chunk[l][k]) };
        let load = |k: usize| F64x8::load(&field(k));
        let good = state_is_good(load(0), load(1), load(2), load(3), load(4));
        for (l, &[x, v, rho, pressure, u]) in chunk.iter().enumerate() {
            let expected = check_state_of(x, v, rho, pressure, u).is_ok();
            assert_eq!(
                state_is_good(x, v, rho, pressure, u),
                expected,
                "{:?}",
                chunk[l]
            );
            assert_eq!(lane(good, l), expected, "{:?}", chunk[l]);
        }
    }
}

#[test]
fn last_good_keeps_what_a_step_cannot_recompute() {
    let mut p = Particles::from_scene(&Scene::seed());
    p.acceleration.fill(2.0);
    p.viscosity_alpha = vec![0.3; p.len()];
    let mut kept = LastGood::default();
    let mut back = p.clone();
    assert!(!kept.restore_into(&mut back));
    let saved = p.clone();
    kept.take(&mut p, 0.5, 7);
    let previous = kept.previous();
    assert_eq!(previous.position, &saved.position[..]);
    assert_eq!(previous.acceleration, &saved.acceleration[..]);
    // What a failed step may leave: every field spoilt, and a reordering.
    for order_changes in [false, true] {
        if order_changes {
            kept.keep_order(&p);
        }
        for field in p.float_fields_mut() {
            field.fill(-1.0);
        }
        if order_changes {
            p.id.reverse();
        } else {
            // Only a reordering changes the masses.
            p.mass.clone_from(&saved.mass);
        }
        p.viscosity_alpha.fill(-1.0);
        assert!(kept.restore_into(&mut p));
        assert_eq!((kept.time, kept.step), (0.5, 7));
        for (name, (a, b)) in Particles::FLOAT_FIELD_NAMES
            .iter()
            .zip(p.float_fields().into_iter().zip(saved.float_fields()))
        {
            let recomputed = ["rho", "p", "c", "h"].contains(name);
            assert_eq!(
                a == b,
                !recomputed,
                "{name}, order changes: {order_changes}"
            );
        }
        assert_eq!(p.id, saved.id);
        assert_eq!(p.viscosity_alpha, saved.viscosity_alpha);
    }
}
