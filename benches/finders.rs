//! Sort finder against grid finder: smoothing lengths of N particles on a Sod-like
//! 8:1 density contrast, k = 64.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use sph1d::particles::Particles;
use sph1d::scene::Scene;
use sph1d::sph::neighbors::{GridFinder, NeighborFinder, SortFinder};

fn sod_particles(n: usize) -> Particles {
    let mut scene = Scene::seed();
    scene.particles = n;
    Particles::from_scene(&scene)
}

fn finders(c: &mut Criterion) {
    let mut group = c.benchmark_group("finders");
    group.sample_size(10);
    let k = 64;
    for (name, sizes) in [
        ("sort", &[1_000usize, 3_000, 10_000][..]),
        ("grid", &[1_000, 10_000, 100_000, 1_000_000, 10_000_000][..]),
    ] {
        for &n in sizes {
            let p = sod_particles(n);
            let mut h = vec![0.0; n];
            group.throughput(Throughput::Elements(n as u64));
            group.bench_with_input(BenchmarkId::new(name, n), &n, |b, _| match name {
                "sort" => {
                    b.iter(|| SortFinder.smoothing_lengths_into(&p.position, &p.id, 1.0, k, &mut h))
                }
                _ => {
                    b.iter(|| GridFinder.smoothing_lengths_into(&p.position, &p.id, 1.0, k, &mut h))
                }
            });
        }
    }
    group.finish();
}

criterion_group!(benches, finders);
criterion_main!(benches);
