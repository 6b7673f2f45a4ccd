//! The full kick-drift-kick step of the Sod scene (8:1 density contrast), and its passes.
//!
//! - `step`: one step for N = 3.6e3 … 3.6e6 at k = 8 and 64, on 1 and 2 threads
//!   (function `k{k}_t{threads}`, parameter N). The state advances from step to step and
//!   is reset to the initial state (untimed) before it reaches t = 0.05.
//! - `passes`: the smoothing lengths (grid finder), the density and the force pass alone
//!   at k = 64 on the default thread pool, to show what share of a step each takes.
//!
//! `cargo run --release --example scaling` prints the table and the fitted exponents.

use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use sph1d::scene::Scene;
use sph1d::sph::hydro::{self, ForceInput, ForceOutput, ForceWorkspace, Viscosity};
use sph1d::sph::kernel::CubicSpline;
use sph1d::sph::neighbors::{GridFinder, NeighborFinder, SupportCounts};
use sph1d::step::Simulation;

const SIZES: [usize; 4] = [3_600, 36_000, 360_000, 3_600_000];

fn sod(n: usize, k: usize) -> Scene {
    let mut scene = Scene::seed();
    scene.particles = n;
    scene.sph.neighbors = k;
    scene
}

fn step(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    group.sample_size(10);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(3));
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        for k in [8, 64] {
            for n in SIZES {
                let scene = sod(n, k);
                let initial = pool.install(|| Simulation::new(&scene)).unwrap();
                let start = initial.particles.clone();
                let mut simulation = initial;
                group.throughput(Throughput::Elements(n as u64));
                group.bench_with_input(
                    BenchmarkId::new(format!("k{k}_t{threads}"), n),
                    &n,
                    |b, _| {
                        b.iter_custom(|iters| {
                            let mut elapsed = Duration::ZERO;
                            for _ in 0..iters {
                                if simulation.time > 0.05 {
                                    simulation = pool
                                        .install(|| {
                                            Simulation::from_state(&scene, start.clone(), 0.0, 0)
                                        })
                                        .unwrap();
                                }
                                let dt = simulation.courant_time_step();
                                let clock = Instant::now();
                                pool.install(|| simulation.step(dt)).unwrap();
                                elapsed += clock.elapsed();
                            }
                            elapsed
                        })
                    },
                );
            }
        }
    }
    group.finish();
}

fn passes(c: &mut Criterion) {
    let mut group = c.benchmark_group("passes");
    group.sample_size(10);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(3));
    let k = 64;
    for n in [36_000, 3_600_000] {
        let scene = sod(n, k);
        let simulation = Simulation::new(&scene).unwrap();
        let mut p = simulation.particles;
        let length = scene.length;
        group.throughput(Throughput::Elements(n as u64));
        let mut counts = SupportCounts::default();
        group.bench_with_input(BenchmarkId::new("smoothing_lengths", n), &n, |b, _| {
            b.iter(|| {
                GridFinder.smoothing_lengths_and_counts_into(
                    &p.position,
                    &p.id,
                    length,
                    k,
                    &mut p.smoothing_length,
                    &mut counts,
                )
            })
        });
        group.bench_with_input(BenchmarkId::new("density", n), &n, |b, _| {
            b.iter(|| {
                hydro::density_within_into(
                    &CubicSpline,
                    &p.position,
                    &p.mass,
                    &p.smoothing_length,
                    length,
                    &counts,
                    &mut p.density,
                )
            })
        });
        let viscosity = Viscosity {
            alpha: scene.sph.alpha,
            beta: scene.sph.beta,
            epsilon: scene.sph.epsilon,
        };
        let mut workspace = ForceWorkspace::default();
        group.bench_with_input(BenchmarkId::new("forces", n), &n, |b, _| {
            b.iter(|| {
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
                    &sph1d::sph::hydro::ConstantViscosity,
                    &sph1d::sph::hydro::AveragedGradient,
                    &input,
                    hydro::Extras::default(),
                    &counts,
                    &mut workspace,
                    output,
                )
            })
        });
    }
    group.finish();
}

criterion_group!(benches, step, passes);
criterion_main!(benches);
