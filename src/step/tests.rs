//! The closing kick run inside the force tiles against the kick's own pass.

use super::Simulation;
use crate::scene::Scene;

/// `steps` steps of `scene` with the closing kick in the force tiles or in its own pass.
fn run(scene: &Scene, in_tiles: bool, steps: usize) -> Simulation {
    let mut simulation = Simulation::new(scene).unwrap();
    simulation.kick_in_tiles = in_tiles;
    for _ in 0..steps {
        let dt = simulation.next_time_step().unwrap();
        simulation.step(dt).unwrap();
    }
    simulation
}

/// The two ways of running the closing kick give the same state bit for bit: positions,
/// velocities, energies, rates, the time and the next time step; at k = 64, on short
/// supports (k = 4), with density smoothing and with a viscosity switch.
#[test]
fn kick_in_the_force_tiles_equals_its_own_pass() {
    let cases: [&[&str]; 4] = [
        &["particles=1200"],
        &["particles=1200", "sph.neighbors=4"],
        &["particles=1200", "sph.smoothing=density", "sph.eta=1.0"],
        &["particles=1200", "sph.viscosity=cullen-dehnen"],
    ];
    for overrides in cases {
        let scene = Scene::seed().with_overrides(overrides).unwrap();
        let mut tiles = run(&scene, true, 40);
        let mut pass = run(&scene, false, 40);
        assert_eq!(tiles.step, pass.step);
        assert_eq!(tiles.time.to_bits(), pass.time.to_bits(), "{overrides:?}");
        let (a, b) = (&tiles.particles, &pass.particles);
        assert_eq!(a.id, b.id, "{overrides:?}");
        for ((name, x), y) in crate::particles::Particles::FLOAT_FIELD_NAMES
            .iter()
            .zip(a.float_fields())
            .zip(b.float_fields())
        {
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert!(bits(x) == bits(y), "{overrides:?}: {name} differs");
        }
        let (a, b) = (
            tiles.next_time_step().unwrap(),
            pass.next_time_step().unwrap(),
        );
        assert_eq!(a.to_bits(), b.to_bits(), "{overrides:?}");
    }
}
