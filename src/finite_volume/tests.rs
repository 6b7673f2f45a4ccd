use super::*;
use crate::exact::solution::ExactSolution;
use crate::lanes::LaneForm;

fn scene(name: &str) -> Scene {
    Scene::load(name).unwrap()
}

/// The solve of `scene` on `cells` cells at its end time.
fn solved(scene: &Scene, cells: usize) -> FiniteVolume {
    let mut solve = FiniteVolume::new(scene, cells).unwrap();
    solve.advance_to(scene.t_end).unwrap();
    solve
}

/// L1 norms of (rho, v, P, u) of `solve` against the exact solution at its cell centres.
fn l1_exact(scene: &Scene, solve: &FiniteVolume) -> [f64; 4] {
    let exact = ExactSolution::of(scene).unwrap();
    let spacing = solve.spacing();
    let states: Vec<Primitive> = (0..solve.cells())
        .map(|j| {
            let s = exact
                .sample((j as f64 + 0.5) * spacing, solve.time)
                .unwrap();
            Primitive {
                density: s.density,
                velocity: s.velocity,
                pressure: s.pressure,
            }
        })
        .collect();
    l1_distance(
        &solve.primitives(),
        &states,
        solve.length,
        solve.gamma,
        None,
    )
    .unwrap()
}

/// The order $p$ of the fit $L_1 \propto M^{-p}$ through the first and last points.
fn order(cells: &[usize], errors: &[f64]) -> f64 {
    let (m0, m1) = (cells[0] as f64, cells[cells.len() - 1] as f64);
    let (e0, e1) = (errors[0], errors[errors.len() - 1]);
    -(e1 / e0).ln() / (m1 / m0).ln()
}

#[test]
fn sod_converges_at_first_order_towards_the_exact_solution() {
    let sod = scene("sod");
    let cells = [200, 400, 800, 1600];
    let errors: Vec<[f64; 4]> = cells
        .iter()
        .map(|&m| l1_exact(&sod, &solved(&sod, m)))
        .collect();
    for q in 0..4 {
        let series: Vec<f64> = errors.iter().map(|e| e[q]).collect();
        assert!(
            series.windows(2).all(|w| w[1] < w[0]),
            "quantity {q}: {series:?}"
        );
        let p = order(&cells, &series);
        assert!(
            (0.6..1.3).contains(&p),
            "quantity {q}: order {p}, {series:?}"
        );
    }
    // At 1600 cells the density is well resolved: L1(rho) about 1e-3.
    assert!(errors[3][0] < 2e-3, "{:?}", errors[3]);
}

#[test]
fn the_sound_wave_converges_at_second_order() {
    let wave = scene("sound-wave");
    let cells = [64, 128, 256, 512];
    let errors: Vec<f64> = cells
        .iter()
        .map(|&m| l1_exact(&wave, &solved(&wave, m))[1])
        .collect();
    let p = order(&cells, &errors);
    assert!(p > 1.8, "order {p}: {errors:?}");
}

#[test]
fn toro_tests_converge() {
    for name in ["toro1", "toro2", "toro3", "toro4", "toro5"] {
        let toro = scene(name);
        let coarse = l1_exact(&toro, &solved(&toro, 400))[0];
        let fine = l1_exact(&toro, &solved(&toro, 1600))[0];
        let p = order(&[400, 1600], &[coarse, fine]);
        assert!(
            (0.5..1.5).contains(&p),
            "{name}: order {p} ({coarse} -> {fine})"
        );
    }
}

#[test]
fn mass_momentum_and_energy_are_conserved_to_round_off() {
    let blast = scene("blast-waves");
    let start = FiniteVolume::new(&blast, 1000).unwrap();
    let before = start.totals();
    let after = solved(&blast, 1000).totals();
    let scale = [before[0], before[0] * 30.0, before[2]];
    for q in 0..3 {
        assert!(
            (after[q] - before[q]).abs() <= 1e-12 * scale[q],
            "{q}: {} -> {}",
            before[q],
            after[q]
        );
    }
}

#[test]
fn the_solution_is_the_same_on_any_number_of_threads() {
    let blast = scene("blast-waves");
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let mut solve = FiniteVolume::new(&blast, 3 * BLOCK + 17).unwrap();
                solve.advance_to(0.004).unwrap();
                solve
            })
    };
    let (one, three) = (on(1), on(3));
    assert_eq!(one.steps, three.steps);
    for (a, b) in one.primitives().iter().zip(three.primitives().iter()) {
        assert_eq!(a.density.to_bits(), b.density.to_bits());
        assert_eq!(a.velocity.to_bits(), b.velocity.to_bits());
        assert_eq!(a.pressure.to_bits(), b.pressure.to_bits());
    }
}

#[test]
fn a_solve_ends_on_the_time_asked() {
    let sod = scene("sod");
    let mut solve = FiniteVolume::new(&sod, 100).unwrap();
    solve.advance_to(0.0123).unwrap();
    assert_eq!(solve.time, 0.0123);
    assert!(solve.steps > 1);
}

#[test]
fn too_few_cells_and_bad_times_are_refused() {
    let sod = scene("sod");
    assert!(matches!(
        FiniteVolume::new(&sod, 3),
        Err(FiniteVolumeError::Cells(3))
    ));
    let mut solve = FiniteVolume::new(&sod, 8).unwrap();
    assert!(matches!(
        solve.advance_to(f64::NAN),
        Err(FiniteVolumeError::Time(_))
    ));
}

#[test]
fn halving_keeps_the_totals() {
    let blast = scene("blast-waves");
    let solve = solved(&blast, 200);
    let halved = solve.halved().unwrap();
    let mass: f64 = halved.iter().map(|w| w.density).sum::<f64>() * 2.0 * solve.spacing();
    assert!((mass - solve.totals()[0]).abs() < 1e-13);
    let odd = FiniteVolume::new(&blast, 201).unwrap();
    assert!(odd.halved().is_none());
}

#[test]
fn the_solution_is_the_same_on_every_lane_form() {
    let blast = scene("blast-waves");
    let solves: Vec<Vec<Primitive>> = LaneForm::supported()
        .map(|form| {
            let mut solve = FiniteVolume::new(&blast, 2 * BLOCK + 13)
                .unwrap()
                .on_lanes(form);
            solve.advance_to(0.004).unwrap();
            solve.primitives()
        })
        .collect();
    let bits = |states: &[Primitive]| -> Vec<[u64; 3]> {
        states
            .iter()
            .map(|w| {
                [
                    w.density.to_bits(),
                    w.velocity.to_bits(),
                    w.pressure.to_bits(),
                ]
            })
            .collect()
    };
    for other in &solves[1..] {
        assert!(bits(other) == bits(&solves[0]));
    }
}
