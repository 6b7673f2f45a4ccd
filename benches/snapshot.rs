//! Snapshot output: is writing (and reading) a snapshot limited by the disk?
//!
//! Writes a snapshot of N particles (96 bytes each, plus the header and scene) with
//! [`sph1d::snapshot::write`]: memory map, copy, flush, fsync, rename. Throughput is in
//! bytes, so criterion reports GB/s to compare with the disk's own write speed (e.g.
//! `dd if=/dev/zero of=target/ddtest bs=1M count=1000 conv=fdatasync`).

use criterion::{
    criterion_group, criterion_main, BenchmarkId, Criterion, SamplingMode, Throughput,
};
use sph1d::particles::Particles;
use sph1d::scene::Scene;
use sph1d::snapshot::{self, SnapshotMeta};

fn state(n: usize) -> (SnapshotMeta, Particles) {
    let mut scene = Scene::seed();
    scene.particles = n;
    let mut particles = Particles::from_scene(&scene);
    for (k, column) in particles.float_fields_mut().into_iter().enumerate() {
        column
            .iter_mut()
            .enumerate()
            .for_each(|(i, x)| *x += (k + i) as f64);
    }
    let meta = SnapshotMeta {
        time: 0.0,
        step: 0,
        gamma: scene.gamma,
        length: scene.length,
        scene: scene.to_toml(),
    };
    (meta, particles)
}

fn snapshot_io(c: &mut Criterion) {
    let dir = tempfile::tempdir_in(env!("CARGO_TARGET_TMPDIR")).unwrap();
    let path = dir.path().join("snapshot_0000.npy");
    let mut group = c.benchmark_group("snapshot");
    group.sample_size(10).sampling_mode(SamplingMode::Flat);
    for n in [36_000, 3_600_000] {
        let (meta, particles) = state(n);
        let bytes = snapshot::file_bytes(n, meta.scene.len(), false) as u64;
        group.throughput(Throughput::Bytes(bytes));
        group.bench_with_input(BenchmarkId::new("write", n), &n, |b, _| {
            b.iter(|| snapshot::write(&path, &meta, &particles).unwrap())
        });
        group.bench_with_input(BenchmarkId::new("read", n), &n, |b, _| {
            b.iter(|| snapshot::read(&path).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, snapshot_io);
criterion_main!(benches);
