//! A snapshot is a starting state: [`crate::initial::file::read`] takes its columns bit
//! for bit, and refuses a damaged one with the fix.

use super::*;

/// The seed scene's state, with every column set, as a snapshot; rotated by `shift`
/// slots as the integrator leaves them after particles cross the wrap.
fn seed_snapshot(path: &Path, shift: usize, with_alpha: bool) -> Particles {
    let scene = Scene::seed();
    let mut particles = Particles::from_scene(&scene);
    let n = particles.len();
    for (i, h) in particles.smoothing_length.iter_mut().enumerate() {
        *h = 1e-3 * (1.0 + (i as f64 * 0.37).sin().abs());
    }
    particles.velocity[7] = -0.0;
    particles.density.iter_mut().for_each(|rho| *rho = 1.5);
    if with_alpha {
        particles.viscosity_alpha = (0..n).map(|i| 0.1 + i as f64 * 1e-4).collect();
    }
    for column in particles.float_fields_mut() {
        column.rotate_left(shift);
    }
    if with_alpha {
        particles.viscosity_alpha.rotate_left(shift);
    }
    particles.id.rotate_left(shift);
    let meta = SnapshotMeta {
        time: 0.05,
        step: 12,
        gamma: scene.gamma,
        length: scene.length,
        scene: scene.to_toml(),
    };
    write(path, &meta, &particles).unwrap();
    particles
}

#[test]
fn a_snapshot_reads_as_a_starting_state_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("snapshot_0001.npy");
    for (shift, with_alpha) in [(0, false), (1234, true)] {
        let particles = seed_snapshot(&path, shift, with_alpha);
        let read = crate::initial::file::read(&path, Scene::seed().length).unwrap();
        assert!(read.checked);
        assert_eq!(bits(&read.position), bits(&particles.position));
        assert_eq!(bits(&read.velocity), bits(&particles.velocity));
        assert_eq!(bits(&read.mass), bits(&particles.mass));
        assert_eq!(
            bits(&read.specific_energy),
            bits(&particles.specific_energy)
        );
        let h = read.smoothing_length.unwrap();
        assert_eq!(bits(&h), bits(&particles.smoothing_length));
        match with_alpha {
            true => assert_eq!(read.viscosity_alpha.unwrap(), particles.viscosity_alpha),
            false => assert_eq!(read.viscosity_alpha, None),
        }
        assert_eq!(read.id.unwrap(), particles.id);
    }
}

#[test]
fn a_damaged_snapshot_is_refused_as_a_starting_state_with_the_fix() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.npy");
    let particles = seed_snapshot(&path, 0, false);
    let mut bytes = std::fs::read(&path).unwrap();
    // The last byte of `rho`, the fifth column after the four scalars.
    let data = 10 + u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let rho_end = data + 32 + 5 * 8 * particles.len();
    bytes[rho_end - 1] ^= 1;
    std::fs::write(&path, &bytes).unwrap();
    let message = crate::initial::file::read(&path, 1.0)
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("the `rho` field does not match"),
        "{message}"
    );
    assert!(
        message.contains("drop_fields") && message.contains("zlib.crc32"),
        "{message}"
    );
    bytes[rho_end - 1] ^= 1;
    std::fs::write(&path, &bytes).unwrap();
    assert!(crate::initial::file::read(&path, 1.0).is_ok());
}

fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}
