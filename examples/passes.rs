//! Times the density and force passes alone, and the pair counts of a snapshot, many
//! times over, and prints the minimum and median cost per particle: the minimum is what
//! a noisy machine distorts least.
//!
//! `cargo run --release --example passes -- [N] [K] [STEPS]` (defaults 36000 64 20):
//! the seed scene at N particles and K neighbours, advanced STEPS steps first so that
//! the shock has formed, timed on the current rayon pool (`RAYON_NUM_THREADS`).

use std::time::Instant;

use sph1d::scene::Scene;
use sph1d::sph::hydro::{self, ForceInput, ForceOutput, ForceWorkspace, Viscosity};
use sph1d::sph::hydro::{AveragedGradient, ConstantViscosity};
use sph1d::sph::kernel::CubicSpline;
use sph1d::sph::neighbors::SupportCounts;
use sph1d::step::Simulation;

fn report(name: &str, n: usize, mut times: Vec<f64>) {
    times.sort_by(f64::total_cmp);
    let per = |t: f64| t / n as f64 * 1e9;
    println!(
        "{name:>14}: min {:7.1} ns/particle, median {:7.1} ns/particle ({} runs)",
        per(times[0]),
        per(times[times.len() / 2]),
        times.len()
    );
}

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("arguments are N K STEPS, whole numbers"))
        .collect();
    let (n, k, steps) = (
        args.first().copied().unwrap_or(36_000),
        args.get(1).copied().unwrap_or(64),
        args.get(2).copied().unwrap_or(20),
    );
    let mut scene = Scene::load("sod").expect("the seed scene");
    scene.particles = n;
    scene.sph.neighbors = k;
    let mut simulation = Simulation::new(&scene).expect("a physical start");
    for _ in 0..steps {
        let dt = simulation.next_time_step().expect("a stable step");
        simulation.step(dt).expect("a stable step");
    }
    let mut p = simulation.particles;
    let length = scene.length;
    let repeats = (2e8 / (n * k) as f64).clamp(5.0, 2000.0) as usize;
    let mut counts = SupportCounts::default();
    counts.count_into(&p.position, &p.smoothing_length, length);
    let mut times = Vec::with_capacity(repeats);
    for _ in 0..repeats {
        let start = Instant::now();
        let (x, m, h) = (&p.position, &p.mass, &p.smoothing_length);
        hydro::density_within_into(&CubicSpline, x, m, h, length, &counts, &mut p.density);
        times.push(start.elapsed().as_secs_f64());
    }
    report("density", n, times);
    let viscosity = Viscosity {
        alpha: scene.sph.alpha,
        beta: scene.sph.beta,
        epsilon: scene.sph.epsilon,
    };
    let mut workspace = ForceWorkspace::default();
    let mut times = Vec::with_capacity(repeats);
    for _ in 0..repeats {
        let start = Instant::now();
        let input = ForceInput {
            position: &p.position,
            velocity: &p.velocity,
            specific_energy: &p.specific_energy,
            mass: &p.mass,
            density: &p.density,
            pressure: &p.pressure,
            sound_speed: &p.sound_speed,
            smoothing_length: &p.smoothing_length,
            slots_per_side: k,
            length,
        };
        let output = ForceOutput {
            acceleration: &mut p.acceleration,
            energy_rate: &mut p.energy_rate,
            signal_velocity: &mut p.signal_velocity,
            gradient: &mut [],
            gradient_norm: &mut [],
        };
        hydro::forces_into(
            &CubicSpline,
            &viscosity,
            &ConstantViscosity,
            &AveragedGradient,
            &input,
            hydro::Extras::default(),
            &counts,
            &mut workspace,
            output,
        );
        times.push(start.elapsed().as_secs_f64());
    }
    report("forces", n, times);
    // Counted at output times only, not every step.
    let mut times = Vec::with_capacity(repeats);
    for _ in 0..repeats {
        let start = Instant::now();
        hydro::interacting_pairs_into(
            &p.position,
            &p.smoothing_length,
            k,
            length,
            &mut p.interacting_pairs,
        );
        times.push(start.elapsed().as_secs_f64());
    }
    report("pair counts", n, times);
}
