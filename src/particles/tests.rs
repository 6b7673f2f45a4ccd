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
    scene.right.density = 1e-5;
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
    let sides = [
        (&scene.left, scene.interface),
        (&scene.right, scene.length - scene.interface),
    ];
    let mut totals = [(0.0, 0.0); 3];
    for (state, length) in sides {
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
            if placement == Placement::EqualMass && scene.right.density < 1e-3 {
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
                Placement::EqualSpacing => scene.particles as f64 * scene.interface / scene.length,
            };
            let mut list = vec![0.25, 0.5, 0.75];
            if (cells - n_left as f64).abs() < 1e-6 {
                list.push(0.0);
            }
            list.extend(phases(26 + scene.particles as u64, 6));
            for phase in list {
                scene.interface_phase = phase;
                scene.validate().unwrap();
                let p = Particles::from_scene(&scene);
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
                let [exact_mass, exact_momentum, exact_energy] = exact_integrals(&scene);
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
        scene.left.specific_energy(scene.gamma),
        scene.right.specific_energy(scene.gamma),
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
