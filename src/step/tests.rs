//! The partitioned step on different thread counts, against one thread.

use super::Simulation;
use crate::scene::Scene;

/// `steps` steps of `scene` on a pool of `threads` threads.
fn run(scene: &Scene, threads: usize, steps: usize) -> Simulation {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut simulation = Simulation::new(scene).unwrap();
        for _ in 0..steps {
            let dt = simulation.next_time_step().unwrap();
            simulation.step(dt).unwrap();
        }
        simulation
    })
}

/// Any number of threads, and so any sharing of the chunks between them (chunks of one
/// tile on 2, 3 and 5 threads, taken in whatever order the threads come), gives the
/// state of one thread bit for bit: positions, velocities, energies, rates, the time and
/// the next time step; at k = 64, on short supports (k = 4), with density smoothing, a
/// viscosity switch, and conductivity with the reconstruction.
#[test]
fn every_thread_count_gives_the_state_of_one() {
    let cases: [&[&str]; 5] = [
        &["particles=1200"],
        &["particles=1200", "sph.neighbors=4"],
        &["particles=1200", "sph.smoothing=density", "sph.eta=1.0"],
        &["particles=1200", "sph.viscosity=cullen-dehnen"],
        &[
            "particles=1200",
            "sph.conductivity=true",
            "sph.reconstruction=van-leer",
            "sph.viscosity=morris-monaghan",
        ],
    ];
    for overrides in cases {
        let scene = Scene::seed().with_overrides(overrides).unwrap();
        let mut one = run(&scene, 1, 40);
        for threads in [2, 3, 5] {
            let mut many = run(&scene, threads, 40);
            let at = format!("{overrides:?} on {threads} threads");
            assert_eq!(one.step, many.step);
            assert_eq!(one.time.to_bits(), many.time.to_bits(), "{at}");
            let (a, b) = (&one.particles, &many.particles);
            assert_eq!(a.id, b.id, "{at}");
            for ((name, x), y) in crate::particles::Particles::FLOAT_FIELD_NAMES
                .iter()
                .zip(a.float_fields())
                .zip(b.float_fields())
            {
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert!(bits(x) == bits(y), "{at}: {name} differs");
            }
            let (a, b) = (
                one.next_time_step().unwrap(),
                many.next_time_step().unwrap(),
            );
            assert_eq!(a.to_bits(), b.to_bits(), "{at}");
        }
    }
}
