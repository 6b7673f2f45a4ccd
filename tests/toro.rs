//! Toro's five tests (Riemann Solvers, table 4.1) as built-in scenes: each tube is long
//! enough for its exact solution to hold at Toro's end time, and each runs to that time
//! with finite, positive density, pressure and energy, close to the exact solution.
//!
//! The scene files hold the full resolution (left spacing 1/6400); here they run at an
//! eighth of the particles to keep the suite fast. The errors at full resolution are in
//! docs/accuracy.md.

use sph1d::exact::solution::ExactSolution;
use sph1d::run::{run, snapshot_name, RunOptions};
use sph1d::scene::Scene;
use sph1d::snapshot;

const TORO: [(&str, f64); 5] = [
    ("toro1", 0.25),
    ("toro2", 0.15),
    ("toro3", 0.012),
    ("toro4", 0.035),
    ("toro5", 0.035),
];

#[test]
fn toro_tubes_hold_the_exact_solution_to_toros_end_time() {
    for (name, t_end) in TORO {
        let scene = Scene::load(name).unwrap();
        assert_eq!(scene.t_end, t_end, "{name}");
        assert_eq!(scene.gamma, 1.4, "{name}");
        let validity = ExactSolution::of(&scene).unwrap().validity_time();
        assert!(
            t_end <= validity,
            "{name}: t_end {t_end} > validity {validity}"
        );
        // Left spacing 1/6400, as in the seed scene.
        let (left, _) = scene.part_counts();
        let spacing = scene.interface.unwrap() / left as f64;
        assert!(
            (spacing * 6400.0 - 1.0).abs() < 1e-3,
            "{name}: spacing {spacing}"
        );
    }
}

/// L1 norms (mean over the particles) of density and pressure at `t`.
fn l1_density_pressure(scene: &Scene, p: &sph1d::particles::Particles, t: f64) -> (f64, f64) {
    let l1 = ExactSolution::of(scene)
        .and_then(|exact| exact.compare(p, t, None))
        .unwrap()
        .l1;
    (l1.rho, l1.p)
}

#[test]
fn toro_scenes_run_to_their_end_physically_at_reduced_resolution() {
    check_toro_scenes_at_reduced_resolution(|_| Vec::new());
}

/// The settings the sweeps found best for `sod-matched` (docs/accuracy.md), except
/// for toro2: at C = 0.8 its near-vacuum centre ends with L1(rho) 0.56, more than half
/// of the unevolved state's 1.0 (7.2e-2 at full resolution, with an energy drift of
/// 1.8 %), so it runs at the nearest setting that works, C = 0.3.
#[test]
fn toro_scenes_run_to_their_end_physically_with_the_sweeps_best_settings() {
    check_toro_scenes_at_reduced_resolution(|name| {
        let cfl = if name == "toro2" { "0.3" } else { "0.8" };
        vec![
            "sph.neighbors=3".to_string(),
            "sph.alpha=0.5".to_string(),
            "sph.beta=4".to_string(),
            format!("sph.cfl={cfl}"),
        ]
    });
}

fn check_toro_scenes_at_reduced_resolution(settings_for: impl Fn(&str) -> Vec<String>) {
    for (name, t_end) in TORO {
        let settings = settings_for(name);
        let mut scene = Scene::load(name)
            .unwrap()
            .with_overrides(&settings)
            .unwrap();
        scene.particles /= 8;
        scene.snapshot_every = t_end;
        scene.validate().unwrap();
        let dir = tempfile::tempdir().unwrap();
        let summary = run(&scene, dir.path(), &RunOptions::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(summary.time, t_end, "{name}");
        let last = snapshot::read(&dir.path().join(snapshot_name(1))).unwrap();
        let p = &last.particles;
        for i in 0..p.len() {
            let (rho, pressure, u) = (p.density[i], p.pressure[i], p.specific_energy[i]);
            assert!(rho > 0.0 && rho.is_finite(), "{name}: rho[{i}] = {rho}");
            assert!(
                pressure > 0.0 && pressure.is_finite(),
                "{name}: P[{i}] = {pressure}"
            );
            assert!(u > 0.0 && u.is_finite(), "{name}: u[{i}] = {u}");
            assert!(p.velocity[i].is_finite(), "{name}: v[{i}]");
        }
        assert!(
            summary.momentum_relative_change.abs() < 1e-11,
            "{name}: {summary:?}"
        );
        let (l1_rho, l1_p) = l1_density_pressure(&scene, p, t_end);
        // The initial state, left as it was, scores this against the exact solution at
        // t_end: the run must do much better than standing still.
        let mut still = sph1d::particles::Particles::from_scene(&scene);
        for i in 0..still.len() {
            let state = if still.position[i] < scene.interface.unwrap() {
                scene.left.unwrap()
            } else {
                scene.right.unwrap()
            };
            still.density[i] = state.density;
            still.pressure[i] = state.pressure;
        }
        let (still_rho, still_p) = l1_density_pressure(&scene, &still, t_end);
        assert!(
            l1_rho < 0.5 * still_rho,
            "{name}: L1(rho) {l1_rho} vs standing still {still_rho}"
        );
        assert!(
            l1_p < 0.5 * still_p,
            "{name}: L1(P) {l1_p} vs standing still {still_p}"
        );
        let rho_scale = scene
            .left
            .unwrap()
            .density
            .max(scene.right.unwrap().density);
        let p_scale = scene
            .left
            .unwrap()
            .pressure
            .max(scene.right.unwrap().pressure);
        println!(
            "{name} {settings:?}: N = {}, {} steps, L1(rho) = {l1_rho:.4e} ({:.2e} of max rho), \
             L1(P) = {l1_p:.4e} ({:.2e} of max P), energy change {:.2e}; \
             standing still: L1(rho) = {still_rho:.4e}, L1(P) = {still_p:.4e}",
            scene.particles,
            summary.steps,
            l1_rho / rho_scale,
            l1_p / p_scale,
            summary.energy_relative_change
        );
    }
}
