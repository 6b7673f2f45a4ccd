//! Property tests (proptest, fixed seed, so a failure replays): random scene files,
//! random command lines and random small runs give a result or a clear error, never a
//! panic.

use std::cell::Cell;

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

use clap::Parser;
use sph1d::cli::{Cli, Command};
use sph1d::scene::Scene;
use sph1d::step::Simulation;

fn runner(cases: u32, seed: u8) -> TestRunner {
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    TestRunner::new_with_rng(
        config,
        TestRng::from_seed(RngAlgorithm::ChaCha, &[seed; 32]),
    )
}

/// A TOML value: sensible, out of range, non-finite, or of the wrong type.
fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        (-1e3..1e3f64).prop_map(|x| format!("{x:?}")),
        (0.0..2.0f64).prop_map(|x| format!("{x:?}")),
        (0u64..5000).prop_map(|n| n.to_string()),
        Just("0".to_string()),
        Just("-1".to_string()),
        Just("nan".to_string()),
        Just("-inf".to_string()),
        Just("1e308".to_string()),
        Just("18446744073709551615".to_string()),
        Just("\"grid\"".to_string()),
        Just("\"cubic-spline\"".to_string()),
        Just("\"equal-spacing\"".to_string()),
        Just("\"x\"".to_string()),
        Just("true".to_string()),
        Just("[1, 2]".to_string()),
        Just("{ a = 1 }".to_string()),
    ]
}

const TOP_KEYS: [&str; 11] = [
    "name",
    "placement",
    "length",
    "interface",
    "particles",
    "gamma",
    "t_end",
    "snapshot_every",
    "max_steps",
    "time_step_floor",
    "colour",
];
const STATE_KEYS: [&str; 4] = ["density", "velocity", "pressure", "temperature"];
const SPH_KEYS: [&str; 9] = [
    "energy_cfl",
    "kernel",
    "neighbors",
    "finder",
    "alpha",
    "beta",
    "epsilon",
    "cfl",
    "order",
];

/// Lines `key = value` for a random subset of `keys`, with the seed's value as the
/// most likely choice so that many scenes get past the parser to the checks.
fn table(keys: &'static [&'static str]) -> impl Strategy<Value = String> {
    proptest::collection::vec((0..keys.len(), value(), any::<bool>()), 0..keys.len() + 2).prop_map(
        move |entries| {
            let mut seen = Vec::new();
            let mut text = String::new();
            for (k, v, keep_name) in entries {
                if seen.contains(&k) {
                    continue;
                }
                seen.push(k);
                let v = if keys[k] == "name" && keep_name {
                    "\"p\"".to_string()
                } else {
                    v
                };
                text.push_str(&format!("{} = {v}\n", keys[k]));
            }
            text
        },
    )
}

fn scene_text() -> impl Strategy<Value = String> {
    let seed = Scene::seed().to_toml();
    prop_oneof![
        // The seed with one line's value replaced.
        (0..seed.lines().count(), value()).prop_map(move |(line, v)| {
            seed.lines()
                .enumerate()
                .map(|(i, l)| match (i == line, l.split_once(" = ")) {
                    (true, Some((key, _))) => format!("{key} = {v}\n"),
                    _ => format!("{l}\n"),
                })
                .collect()
        }),
        // Random tables.
        (
            table(&TOP_KEYS),
            table(&STATE_KEYS),
            table(&STATE_KEYS),
            table(&SPH_KEYS)
        )
            .prop_map(|(top, left, right, sph)| format!(
                "{top}[left]\n{left}[right]\n{right}[sph]\n{sph}"
            )),
        // Arbitrary text.
        ".{0,200}",
    ]
}

#[test]
fn random_scene_files_never_panic() {
    let (valid, invalid) = (Cell::new(0), Cell::new(0));
    runner(300, 1)
        .run(&scene_text(), |text| {
            match Scene::from_toml(&text, "random") {
                Ok(scene) => {
                    valid.set(valid.get() + 1);
                    prop_assert!(scene.validate().is_ok());
                }
                Err(error) => {
                    invalid.set(invalid.get() + 1);
                    prop_assert!(!error.to_string().is_empty());
                }
            }
            Ok(())
        })
        .unwrap();
    // Both outcomes occur, so the checks past the parser are exercised too.
    assert!(
        valid.get() > 10 && invalid.get() > 10,
        "{valid:?} {invalid:?}"
    );
}

fn cli_args() -> impl Strategy<Value = Vec<String>> {
    let flag = prop_oneof![
        Just("--particles"),
        Just("--neighbors"),
        Just("--finder"),
        Just("--t-end"),
        Just("--snapshot-every"),
        Just("--max-steps"),
        Just("--time-step-floor"),
        Just("--threads"),
        Just("--out"),
        Just("--quiet"),
        Just("--colour"),
    ];
    let word = prop_oneof![
        (0u64..100_000).prop_map(|n| n.to_string()),
        (-1e3..1e3f64).prop_map(|x| x.to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-0".to_string()),
        Just("99999999999999999999".to_string()),
        Just("sort".to_string()),
        Just("grid".to_string()),
        Just("toro3".to_string()),
        "[a-z]{0,6}",
    ];
    let scene = prop_oneof![
        Just("sod"),
        Just("toro1"),
        Just("toro5"),
        Just("nope"),
        Just("/")
    ];
    (scene, proptest::collection::vec((flag, word), 0..6)).prop_map(|(scene, pairs)| {
        let mut args = vec!["sph1d".to_string(), "run".to_string(), scene.to_string()];
        for (flag, word) in pairs {
            args.push(flag.to_string());
            args.push(word);
        }
        args
    })
}

#[test]
fn random_command_lines_never_panic() {
    runner(300, 2)
        .run(&cli_args(), |args| {
            if let Ok(Cli {
                command: Some(Command::Run(run)),
                ..
            }) = Cli::try_parse_from(&args)
            {
                if let Ok(scene) = run.scene() {
                    prop_assert!(scene.validate().is_ok());
                }
            }
            Ok(())
        })
        .unwrap();
}

/// A valid scene with random, often extreme, states and settings, and few particles.
fn small_scene() -> impl Strategy<Value = Scene> {
    let state = || (-3.0..3.0f64, -10.0..10.0f64, -3.0..3.0f64);
    (
        (5usize..300, 2usize..40, 1.01..5.0f64, 0.05..0.95f64),
        (state(), state()),
        (0.0..3.0f64, 0.0..4.0f64, 0.01..1.0f64, any::<bool>()),
        (any::<bool>(), prop_oneof![Just(0.0), 0.01..1.0f64]),
    )
        .prop_map(
            |(
                (n, k, gamma, interface),
                (l, r),
                (alpha, beta, cfl, sort),
                (spacing, energy_cfl),
            )| {
                let mut scene = Scene::seed();
                scene.particles = n;
                scene.sph.neighbors = k.min((n - 1) / 2);
                scene.gamma = gamma;
                scene.interface = Some(interface);
                scene.left.as_mut().unwrap().density = 10f64.powf(l.0);
                scene.left.as_mut().unwrap().velocity = l.1;
                scene.left.as_mut().unwrap().pressure = 10f64.powf(l.2);
                scene.right.as_mut().unwrap().density = 10f64.powf(r.0);
                scene.right.as_mut().unwrap().velocity = r.1;
                scene.right.as_mut().unwrap().pressure = 10f64.powf(r.2);
                scene.sph.alpha = alpha;
                scene.sph.beta = beta;
                scene.sph.cfl = cfl;
                if sort {
                    scene.sph.finder = sph1d::scene::FinderKind::Sort;
                }
                if spacing {
                    scene.placement = sph1d::scene::Placement::EqualSpacing;
                }
                scene.sph.energy_cfl = energy_cfl;
                scene.max_steps = 30;
                scene
            },
        )
}

#[test]
fn random_small_runs_never_panic() {
    let steps = Cell::new(0u64);
    runner(100, 3)
        .run(&small_scene(), |scene| {
            if scene.validate().is_err() {
                return Ok(()); // e.g. a split that leaves one side empty
            }
            let Ok(mut simulation) = Simulation::new(&scene) else {
                return Ok(());
            };
            while simulation.time < scene.t_end {
                let Ok(dt) = simulation.next_time_step() else {
                    break;
                };
                if simulation
                    .step(dt.min(scene.t_end - simulation.time))
                    .is_err()
                {
                    simulation.restore_last_good();
                    break;
                }
            }
            prop_assert!(simulation.time <= scene.t_end);
            steps.set(steps.get() + simulation.step);
            Ok(())
        })
        .unwrap();
    assert!(steps.get() > 1000, "only {} steps in all", steps.get());
}
