//! Tests of the initial conditions and of the structure of arrays.

use super::*;

#[test]
fn seed_initial_conditions() {
    let scene = Scene::seed();
    let p = Particles::from_scene(&scene);
    assert_eq!(p.len(), 3600);
    assert!(p.mass.iter().all(|&m| (m - 0.00015625).abs() < 1e-18));
    assert!((p.position[3199] - (0.5 - 0.5 / 6400.0)).abs() < 1e-15);
    assert!((p.position[3200] - (0.5 + 0.5 / 800.0)).abs() < 1e-15);
    assert!(p.position.windows(2).all(|w| w[0] < w[1]));
    assert!(*p.position.last().unwrap() < 1.0);
    assert!((p.specific_energy[0] - 2.5).abs() < 1e-15);
    assert!((p.specific_energy[3599] - 2.0).abs() < 1e-15);
}

#[test]
fn equal_spacing_initial_conditions() {
    let mut scene = Scene::seed();
    scene.placement = crate::scene::Placement::EqualSpacing;
    scene.right.as_mut().unwrap().density = 1e-5;
    let p = Particles::from_scene(&scene);
    let dx = 1.0 / 3600.0;
    assert!(p
        .position
        .windows(2)
        .all(|w| (w[1] - w[0] - dx).abs() < 1e-15));
    assert!(p.mass[..1800].iter().all(|&m| m == 1.0 * (0.5 / 1800.0)));
    assert!(p.mass[1800..].iter().all(|&m| m == 1e-5 * (0.5 / 1800.0)));
    assert!((p.specific_energy[3599] - 0.1 / (0.4 * 1e-5)).abs() < 1e-9);
}

/// Exact mass, momentum and total energy of a scene's initial state, and the scales
/// $\int \rho |v|$ and $\int \rho e$ to judge them against.
fn exact_integrals(scene: &Scene) -> [(f64, f64); 3] {
    let mut totals = [(0.0, 0.0); 3];
    for region in scene.regions() {
        let (state, length) = (region.state(), region.to - region.from);
        let energy = state.pressure / (scene.gamma - 1.0)
            + 0.5 * state.density * state.velocity * state.velocity;
        let values = [
            (state.density, state.density),
            (
                state.density * state.velocity,
                (state.density * state.velocity).abs(),
            ),
            (energy, energy),
        ];
        for (total, (value, scale)) in totals.iter_mut().zip(values) {
            total.0 += value * length;
            total.1 += scale * length;
        }
    }
    totals
}

/// Seeded uniform numbers in [0, 1) (xorshift64), so a failure can be replayed.
fn phases(seed: u64, count: usize) -> Vec<f64> {
    let mut state = seed;
    (0..count)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        })
        .collect()
}

#[test]
fn every_phase_gives_the_exact_initial_integrals() {
    for (name, _) in crate::scene::BUILT_IN {
        for placement in [Placement::EqualMass, Placement::EqualSpacing] {
            let mut scene = Scene::load(name).unwrap();
            let Some((interface, _, right)) = scene.two_states() else {
                continue; // regions: below
            };
            if placement == Placement::EqualMass && right.density < 1e-3 {
                // 1e-5 of the particles on the thin side: checked below at 1e5.
                continue;
            }
            scene.placement = placement;
            // Unshifted, the integrals are exact only when the left side holds a whole
            // number of cells (not toro5's 7363.56 of equal mass).
            let (n_left, _) = scene.part_counts();
            let (mass_left, mass_right) = scene.part_masses();
            let cells = match placement {
                Placement::EqualMass => {
                    scene.particles as f64 * mass_left / (mass_left + mass_right)
                }
                Placement::EqualSpacing => scene.particles as f64 * interface / scene.length,
            };
            let mut list = vec![0.25, 0.5, 0.75];
            if (cells - n_left as f64).abs() < 1e-6 {
                list.push(0.0);
            }
            list.extend(phases(26 + scene.particles as u64, 6));
            for phase in list {
                scene.interface_phase = phase;
                assert_exact_integrals(&scene);
            }
        }
    }
}

/// The particles of `scene` are in order inside the tube and hold its exact mass,
/// momentum and energy.
fn assert_exact_integrals(scene: &Scene) {
    let (name, placement, phase) = (&scene.name, scene.placement, scene.interface_phase);
    scene.validate().unwrap();
    let p = Particles::from_scene(scene);
    assert_eq!(p.len(), scene.particles);
    assert!(
        p.position.windows(2).all(|w| w[0] < w[1])
            && p.position[0] >= 0.0
            && p.position[p.len() - 1] < scene.length,
        "{name} {placement:?} phase {phase}: positions out of order"
    );
    assert!(p.id.iter().enumerate().all(|(i, &id)| id as usize == i));
    let totals = p.totals();
    let mass: f64 = p.mass.iter().sum();
    let [exact_mass, exact_momentum, exact_energy] = exact_integrals(scene);
    let tolerance = 8.0 * scene.particles as f64 * f64::EPSILON;
    for (what, got, (want, scale)) in [
        ("mass", mass, exact_mass),
        ("momentum", totals.momentum, exact_momentum),
        ("energy", totals.energy(), exact_energy),
    ] {
        assert!(
            (got - want).abs() <= tolerance * scale,
            "{name} {placement:?} phase {phase}: {what} {got} != {want}"
        );
    }
}

#[test]
fn regions_give_the_exact_initial_integrals_at_every_phase() {
    let moving = Scene::from_toml(
        r#"name = "four"
length = 2.0
particles = 1001
t_end = 0.1
snapshot_every = 0.1
[[region]]
from = 0.0
to = 0.3
density = 1.0
velocity = 0.5
pressure = 1.0
[[region]]
from = 0.3
to = 0.31
density = 4.0
velocity = -2.0
pressure = 10.0
[[region]]
from = 0.31
to = 1.7
density = 0.1
velocity = 0.0
pressure = 0.01
[[region]]
from = 1.7
to = 2.0
density = 2.0
velocity = 1.0
pressure = 3.0
"#,
        "four regions",
    )
    .unwrap();
    for mut scene in [moving, Scene::load("blast-waves").unwrap()] {
        for placement in [Placement::EqualMass, Placement::EqualSpacing] {
            scene.placement = placement;
            let mut list = vec![0.0, 0.25, 0.5, 0.75];
            list.extend(phases(27 + scene.particles as u64, 6));
            for phase in list {
                scene.interface_phase = phase;
                assert_exact_integrals(&scene);
            }
        }
    }
}

#[test]
fn two_regions_are_placed_as_two_states() {
    for name in ["sod", "sod-matched", "toro3"] {
        for phase in [0.0, 0.375] {
            let mut scene = Scene::load(name).unwrap();
            scene.interface_phase = phase;
            let states = Particles::from_scene(&scene);
            scene.region = scene.regions();
            (scene.interface, scene.left, scene.right) = (None, None, None);
            scene.validate().unwrap();
            let regions = Particles::from_scene(&scene);
            if phase != 0.0 {
                assert_eq!(regions, states, "{name}");
                continue;
            }
            // Unshifted, two states are placed side by side and regions on one lattice:
            // the same cells, to round-off.
            let spacing = scene.length / scene.particles as f64;
            for (a, b) in states.position.iter().zip(&regions.position) {
                assert!((a - b).abs() < 1e-9 * spacing, "{name}: {a} {b}");
            }
            for (a, b) in states.mass.iter().zip(&regions.mass) {
                assert!((a - b).abs() < 1e-12 * a, "{name}: {a} {b}");
            }
            for (a, b) in states.specific_energy.iter().zip(&regions.specific_energy) {
                assert!((a - b).abs() < 1e-12 * a, "{name}: {a} {b}");
            }
        }
    }
}

#[test]
fn a_sound_wave_is_placed_on_its_profile() {
    let mut scene = Scene::load("sound-wave").unwrap();
    let wave = scene.wave.unwrap();
    let exact = crate::exact::wave::SimpleWave::new(
        wave.background(),
        wave.amplitude,
        wave.wavelengths,
        scene.length,
        scene.gamma,
    );
    assert_eq!(
        exact,
        crate::exact::wave::SimpleWave::of_scene(&wave, scene.length, scene.gamma)
    );
    for placement in [Placement::EqualMass, Placement::EqualSpacing] {
        scene.placement = placement;
        let p = Particles::from_scene(&scene);
        let n = p.len();
        assert_eq!(n, scene.particles);
        assert!(p.position.windows(2).all(|w| w[0] < w[1]));
        let mass: f64 = p.mass.iter().sum();
        assert!((mass - wave.density * scene.length).abs() < 1e-12, "{mass}");
        for i in [0, n / 3, n / 2, n - 1] {
            let state = exact.initial(p.position[i]);
            assert_eq!(p.velocity[i], state.velocity);
            assert_eq!(p.specific_energy[i], state.specific_energy(scene.gamma));
        }
        // Equal mass: spacing m / rho; equal spacing: mass rho dx, to second order.
        let i = n / 4;
        let rho = exact.initial(p.position[i]).density;
        match placement {
            Placement::EqualMass => {
                let spacing = 0.5 * (p.position[i + 1] - p.position[i - 1]);
                assert!((spacing * rho / p.mass[i] - 1.0).abs() < 1e-6);
            }
            Placement::EqualSpacing => {
                assert!((p.mass[i] / (rho * scene.length / n as f64) - 1.0).abs() < 1e-6);
                assert!((p.position[1] - p.position[0] - scene.length / n as f64).abs() < 1e-15);
            }
        }
    }
}

#[test]
fn half_a_phase_puts_a_mixed_particle_on_each_interface() {
    let mut scene = Scene::seed();
    scene.interface_phase = 0.5;
    let p = Particles::from_scene(&scene);
    let m = 0.00015625;
    // The cell straddling 0 = L is centred on 0, the one straddling x0 on 0.5.
    assert!(p.position[0].abs() < 1e-15, "{}", p.position[0]);
    let on = p.position.iter().position(|&x| x > 0.5 - 1e-6).unwrap();
    assert!((p.position[on] - 0.5).abs() < 1e-15, "{}", p.position[on]);
    for i in [0, on] {
        assert!(
            (p.specific_energy[i] - 0.5 * (2.5 + 2.0)).abs() < 1e-11,
            "{i}: {}",
            p.specific_energy[i]
        );
        assert!((p.mass[i] - m).abs() < 1e-18);
    }
    // Either side, the seed's spacings.
    assert!((p.position[on] - p.position[on - 1] - 1.0 / 6400.0).abs() < 1e-15);
    assert!((p.position[on + 1] - p.position[on] - 1.0 / 800.0).abs() < 1e-15);
    assert!((p.position[2] - p.position[1] - 1.0 / 6400.0).abs() < 1e-15);
    let (energy_left, energy_right) = (
        scene.left.unwrap().specific_energy(scene.gamma),
        scene.right.unwrap().specific_energy(scene.gamma),
    );
    assert_eq!(p.specific_energy[1], energy_left);
    assert_eq!(p.specific_energy[on + 1], energy_right);

    // A quarter: the straddling cell holds a quarter of its mass on the left.
    scene.interface_phase = 0.25;
    let p = Particles::from_scene(&scene);
    let i = (1..p.len())
        .find(|&i| p.specific_energy[i] != energy_left)
        .unwrap();
    assert!((p.specific_energy[i] - (0.25 * 2.5 + 0.75 * 2.0)).abs() < 1e-11);
    // And the cell on 0 = L a quarter of the right state, three quarters of the left.
    assert!((p.specific_energy[0] - (0.25 * 2.0 + 0.75 * 2.5)).abs() < 1e-11);
    assert!(
        (p.position[0] - 0.25 * m).abs() < 1e-15,
        "{}",
        p.position[0]
    );
    let left_edge = 0.5 - 0.25 * m / 1.0;
    let midpoint = 0.5 + 0.25 * m / 0.125;
    assert!(
        (p.position[i] - midpoint).abs() < 1e-14,
        "{}",
        p.position[i]
    );
    assert!((p.position[i - 1] - (left_edge - 0.5 * m)).abs() < 1e-14);

    // Equal spacing: the cell on x0 weighs the mean of the two sides' masses.
    scene.placement = Placement::EqualSpacing;
    scene.interface_phase = 0.5;
    let p = Particles::from_scene(&scene);
    let dx = 1.0 / 3600.0;
    let on = p.position.iter().position(|&x| x > 0.5 - 1e-6).unwrap();
    assert!((p.position[on] - 0.5).abs() < 1e-15, "{}", p.position[on]);
    assert!((p.mass[on] - 0.5 * (1.0 + 0.125) * dx).abs() < 1e-15);
    assert!(p
        .position
        .windows(2)
        .all(|w| (w[1] - w[0] - dx).abs() < 1e-12));
}

#[test]
fn a_small_phase_is_close_to_the_unshifted_lattice() {
    for name in ["sod", "toro3", "ratio-1e5"] {
        let mut scene = Scene::load(name).unwrap();
        scene.interface_phase = 0.0;
        let unshifted = Particles::from_scene(&scene);
        scene.interface_phase = 1e-9;
        let shifted = Particles::from_scene(&scene);
        let spacing = scene.length / scene.particles as f64;
        for (a, b) in unshifted.position.iter().zip(&shifted.position) {
            assert!((a - b).abs() < 1e-6 * spacing, "{name}: {a} {b}");
        }
        let heaviest = unshifted.mass.iter().copied().fold(0.0, f64::max);
        for (a, b) in unshifted.mass.iter().zip(&shifted.mass) {
            assert!((a - b).abs() < 1e-6 * heaviest, "{name}: {a} {b}");
        }
    }
}

#[test]
fn permute_moves_every_field() {
    let mut p = Particles::from_scene(&Scene::seed());
    let n = p.len();
    let order: Vec<u32> = (0..n as u32).rev().collect();
    let before = p.clone();
    p.permute(&order, &mut Vec::new(), &mut Vec::new());
    assert_eq!(p.id[0], before.id[n - 1]);
    assert_eq!(p.position[0], before.position[n - 1]);
    assert_eq!(p.specific_energy[1], before.specific_energy[n - 2]);
    p.permute(&order, &mut Vec::new(), &mut Vec::new());
    assert_eq!(p, before);
}
