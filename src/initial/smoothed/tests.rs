//! Tests of the smoothed start: exact integrals against an independent quadrature of
//! the profile, the sharp lattice away from the jumps, the solve for $M^{-1}$.

use super::*;
use crate::scene::Placement;

/// The scenes with two states whose smoothed starts are checked.
const SCENES: [&str; 7] = [
    "sod",
    "sod-matched",
    "toro1",
    "toro2",
    "toro3",
    "toro4",
    "toro5",
];

fn smoothed(name: &str, width: f64, phase: f64, placement: Placement) -> Scene {
    let mut scene = Scene::load(name).unwrap();
    scene.placement = placement;
    scene.interface_phase = phase;
    scene.interface_width = width;
    scene.validate().unwrap();
    scene
}

/// Nodes and weights of `n`-point Gauss–Legendre quadrature on [-1, 1], by Newton's
/// method on the Legendre polynomial (independent of the module's table).
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (1..=n)
        .map(|i| {
            let mut x = (std::f64::consts::PI * (i as f64 - 0.25) / (n as f64 + 0.5)).cos();
            let mut slope = 1.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let k = k as f64;
                    (p0, p1) = (p1, ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k);
                }
                slope = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let step = p1 / slope;
                x -= step;
                if step.abs() < 1e-17 {
                    break;
                }
            }
            (x, 2.0 / ((1.0 - x * x) * slope * slope))
        })
        .collect()
}

/// Mass, momentum and energy densities of a state, and the scales of the last two.
fn densities(state: FluidState, gamma: f64) -> [(f64, f64); 3] {
    let momentum = state.density * state.velocity;
    let energy = state.pressure / (gamma - 1.0) + 0.5 * momentum * state.velocity;
    [
        (state.density, state.density),
        (momentum, momentum.abs()),
        (energy, energy),
    ]
}

/// The exact mass, momentum and energy of the smoothed profile, with their scales: the
/// sharp start's, plus per jump $h_s \int_{-2}^{2} [f(S(\xi)) - f(H(\xi))]\,d\xi$ by
/// 20-point Gauss–Legendre on each of the spline's four pieces. Also returns the
/// mass the smoothing adds, which must vanish.
fn exact_integrals(scene: &Scene) -> ([(f64, f64); 3], f64) {
    let (interface, left, right) = scene.two_states().unwrap();
    let gamma = scene.gamma;
    let mut totals = [(0.0, 0.0); 3];
    for (state, length) in [(left, interface), (right, scene.length - interface)] {
        for (total, (value, scale)) in totals.iter_mut().zip(densities(state, gamma)) {
            total.0 += value * length;
            total.1 += scale * length;
        }
    }
    let scale = 0.5 * scene.interface_width * scene.part_spacings().0;
    let rule = gauss_legendre(20);
    let mut added_mass = 0.0;
    for (below, above) in [(left, right), (right, left)] {
        let profile = |xi: f64| {
            let s = CubicSpline::cumulative(xi);
            let mix = |a: f64, b: f64| a + (b - a) * s;
            FluidState::new(
                mix(below.density, above.density),
                mix(below.velocity, above.velocity),
                mix(below.pressure, above.pressure),
            )
        };
        for piece in [-2.0, -1.0, 0.0, 1.0] {
            for &(node, weight) in &rule {
                let xi = piece + 0.5 + 0.5 * node;
                let sharp = if xi < 0.0 { below } else { above };
                let smooth = densities(profile(xi), gamma);
                for (j, (total, (value, _))) in totals.iter_mut().zip(smooth).enumerate() {
                    let change = 0.5 * weight * scale * (value - densities(sharp, gamma)[j].0);
                    total.0 += change;
                    if j == 0 {
                        added_mass += change;
                    }
                }
            }
        }
    }
    (totals, added_mass)
}

/// Positions in order inside the tube, ids in slot order.
fn assert_ordered(p: &Particles, scene: &Scene, what: &str) {
    assert_eq!(p.len(), scene.particles, "{what}");
    assert!(
        p.position.windows(2).all(|w| w[0] < w[1])
            && p.position[0] >= 0.0
            && p.position[p.len() - 1] < scene.length,
        "{what}: positions out of order"
    );
    assert!(p.id.iter().enumerate().all(|(i, &id)| id as usize == i));
}

#[test]
fn gauss_legendre_7_is_exact_to_degree_13() {
    for degree in 0..=13 {
        let sum: f64 = GAUSS_LEGENDRE_7
            .iter()
            .map(|&(x, w)| w * x.powi(degree))
            .sum();
        let exact = if degree % 2 == 0 {
            2.0 / (degree as f64 + 1.0)
        } else {
            0.0
        };
        assert!((sum - exact).abs() < 1e-15, "x^{degree}: {sum} != {exact}");
    }
}

#[test]
fn smoothed_starts_hold_the_exact_integrals_of_their_profile() {
    for name in SCENES {
        for placement in [Placement::EqualMass, Placement::EqualSpacing] {
            for (width, phase) in [(0.5, 0.0), (1.0, 0.5), (1.5, 0.3), (2.0, 0.0), (7.3, 0.8)] {
                let scene = smoothed(name, width, phase, placement);
                let what = format!("{name} {placement:?} w = {width} phase {phase}");
                let p = Particles::from_scene(&scene);
                assert_ordered(&p, &scene, &what);
                let ([mass, momentum, energy], added_mass) = exact_integrals(&scene);
                // The smoothing moves mass but adds none (S - H is odd).
                assert!(added_mass.abs() <= 1e-15 * mass.1, "{what}: {added_mass}");
                let totals = p.totals();
                let placed_mass: f64 = p.mass.iter().sum();
                let tolerance = 8.0 * scene.particles as f64 * f64::EPSILON;
                for (quantity, got, (want, scale)) in [
                    ("mass", placed_mass, mass),
                    ("momentum", totals.momentum, momentum),
                    ("energy", totals.energy(), energy),
                ] {
                    assert!(
                        (got - want).abs() <= tolerance * scale,
                        "{what}: {quantity} {got} != {want} ({:e} of its scale)",
                        (got - want).abs() / scale
                    );
                }
                assert!(p.specific_energy.iter().all(|&u| u > 0.0), "{what}");
            }
        }
    }
}

#[test]
fn a_zero_width_is_the_sharp_start_bit_for_bit() {
    for (name, _) in crate::scene::BUILT_IN {
        let scene = Scene::load(name).unwrap();
        if scene.two_states().is_none() {
            continue;
        }
        let zero = scene.with_overrides(&["interface_width=0"]).unwrap();
        assert_eq!(zero, scene, "{name}");
        assert_eq!(zero.to_toml(), scene.to_toml(), "{name}");
        assert!(zero.to_toml().contains("interface_width = 0.0"), "{name}");
        assert_eq!(
            Particles::from_scene(&zero),
            Particles::from_scene(&scene),
            "{name}"
        );
    }
}

#[test]
fn cells_clear_of_the_jumps_are_the_sharp_lattice_s() {
    for (name, phase) in [("sod-matched", 0.3), ("toro5", 0.5), ("sod", 0.75)] {
        for placement in [Placement::EqualMass, Placement::EqualSpacing] {
            let scene = smoothed(name, 2.0, phase, placement);
            let mut sharp = scene.clone();
            sharp.interface_width = 0.0;
            let (p, q) = (Particles::from_scene(&scene), Particles::from_scene(&sharp));
            let radius = scene.interface_radius();
            let (spacing_left, spacing_right) = scene.part_spacings();
            let reach = radius + 2.0 * spacing_left.max(spacing_right);
            let interface = scene.interface.unwrap();
            let mut changed = 0;
            for i in 0..p.len() {
                let x = p.position[i];
                let far = [0.0, interface, scene.length]
                    .iter()
                    .all(|c| (x - c).abs() > reach);
                let j = q.position.partition_point(|&y| y < x);
                let same = j < q.len()
                    && [
                        q.position[j],
                        q.mass[j],
                        q.velocity[j],
                        q.specific_energy[j],
                    ] == [x, p.mass[i], p.velocity[i], p.specific_energy[i]];
                assert!(same || !far, "{name} {placement:?}: particle {i} at {x}");
                changed += usize::from(!same);
            }
            // A few cells per jump change: 2R spans 4 left spacings.
            assert!(
                (1..=24).contains(&changed),
                "{name} {placement:?}: {changed}"
            );
        }
    }
}

#[test]
fn a_tiny_width_is_close_to_the_sharp_lattice() {
    for (name, phase) in [("sod", 0.3), ("toro3", 0.7), ("toro2", 0.3)] {
        let scene = smoothed(name, 1e-6, phase, Placement::EqualMass);
        let mut sharp = scene.clone();
        sharp.interface_width = 0.0;
        let (p, q) = (Particles::from_scene(&scene), Particles::from_scene(&sharp));
        let spacing = scene.part_spacings().0;
        for i in 0..p.len() {
            let (a, b) = (p.position[i], q.position[i]);
            assert!((a - b).abs() < 1e-5 * spacing, "{name} {i}: {a} {b}");
            let (u, v) = (p.specific_energy[i], q.specific_energy[i]);
            assert!((u - v).abs() < 1e-5 * v, "{name} {i}: u {u} {v}");
            let (u, v) = (p.velocity[i], q.velocity[i]);
            assert!(
                (u - v).abs() < 1e-5 * (1.0 + v.abs()),
                "{name} {i}: v {u} {v}"
            );
        }
    }
}

#[test]
fn a_wide_jump_is_sampled_on_its_profile() {
    let scene = smoothed("sod-matched", 40.0, 0.0, Placement::EqualMass);
    let p = Particles::from_scene(&scene);
    let regions = scene.regions();
    let start = SmoothedStart::of(&scene, &regions);
    let (radius, interface) = (scene.interface_radius(), scene.interface.unwrap());
    let mut inside = 0;
    for i in 1..p.len() - 1 {
        let x = p.position[i];
        if (x - interface).abs() > radius {
            continue;
        }
        inside += 1;
        let state = start.state(x);
        // Equal masses m, spaced m / rho (to second order in spacing / h_s, 8 / 20 on
        // the right), with the profile's u.
        let spacing = 0.5 * (p.position[i + 1] - p.position[i - 1]);
        assert!(
            (spacing * state.density / p.mass[i] - 1.0).abs() < 0.05,
            "{i}"
        );
        let u = state.specific_energy(scene.gamma);
        assert!((p.specific_energy[i] / u - 1.0).abs() < 0.005, "{i}");
    }
    // 40 left spacings on one side, 5 right spacings on the other.
    assert!(inside > 40, "{inside}");
}

#[test]
fn the_inverse_mass_coordinate_is_exact_and_monotone_at_any_density_ratio() {
    let text = "name = \"ratio\"\nlength = 1.0\ninterface = 0.5\nparticles = 300000\n\
                t_end = 0.1\nsnapshot_every = 0.1\n[left]\ndensity = 1.0\nvelocity = 0.0\n\
                pressure = 1.0\n[right]\ndensity = 1e-5\nvelocity = 0.0\npressure = 1e-5\n";
    for (scene, width) in [
        (Scene::from_toml(text, "ratio").unwrap(), 1000.0),
        (Scene::load("toro5").unwrap(), 3.0),
        (Scene::load("sod").unwrap(), 0.7),
    ] {
        let mut scene = scene;
        scene.interface_width = width;
        scene.validate().unwrap();
        let regions = scene.regions();
        let start = SmoothedStart::of(&scene, &regions);
        let radius = start.radius;
        for jump in &start.jumps {
            let mut last = f64::NEG_INFINITY;
            for k in -1000..=1000 {
                let y = radius * k as f64 / 1000.0;
                let q = jump.coordinate + start.local_coordinate(jump, y);
                let x = start.position_of(q);
                assert!(
                    x.is_finite() && x >= last,
                    "{}: {x} after {last}",
                    scene.name
                );
                // To the round-off of q, which a small density magnifies in x.
                let density = start.state(jump.centre + y).density;
                let resolution = 4.0 * f64::EPSILON * q.abs().max(1.0) / density;
                assert!(
                    (x - jump.centre - y).abs() <= 1e-12 * (radius + jump.centre) + resolution,
                    "{}: y = {y}, x = {x}",
                    scene.name
                );
                last = x;
            }
        }
        let p = Particles::from_scene(&scene);
        assert_ordered(&p, &scene, &scene.name);
    }
}
