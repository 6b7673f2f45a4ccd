//! The particles of a scene whose initial state is a file (`initial = "state.npy"`):
//! the columns [`crate::snapshot::read_initial`] reads and checks, as the particle state
//! at $t = 0$. Ids are the file's (0 … N − 1 in file order without an `id` column); `h`,
//! when given, is the first guess of the density-mode solve (neighbour mode takes h
//! from the positions); `alpha` starts the viscosity switch (its ceiling without one).
//! Densities and forces come from the first force pass, as for any scene.

use std::path::Path;

use crate::particles::Particles;
use crate::scene::{Scene, SceneError};
use crate::snapshot::{read_initial, InitialColumns, InitialError};

/// Why an `initial` scene cannot start.
#[derive(Debug, thiserror::Error)]
pub enum InitialStateError {
    /// The file is not a valid state.
    #[error(transparent)]
    File(#[from] InitialError),
    /// The scene's settings do not fit the file.
    #[error("{path}: {source}")]
    Scene {
        /// The file.
        path: String,
        /// What does not fit.
        source: SceneError,
    },
}

/// `scene` with `particles` set to the file's count (refused when the scene gives
/// another), validated again with it, and the file's particles: one read of the file.
/// A scene without `initial` is returned as it is, with no particles.
pub fn load(scene: &Scene) -> Result<(Scene, Option<Particles>), InitialStateError> {
    let Some(path) = scene.initial.clone() else {
        return Ok((scene.clone(), None));
    };
    let columns = read_initial(Path::new(&path), scene.length)?;
    let n = columns.position.len();
    let refuse = |source| InitialStateError::Scene {
        path: path.clone(),
        source,
    };
    if scene.particles != 0 && scene.particles != n {
        return Err(refuse(SceneError::Invalid {
            key: "particles".to_string(),
            value: scene.particles.to_string(),
            expected: format!("the file holds {}: leave `particles` out", n),
        }));
    }
    let mut counted = scene.clone();
    counted.particles = n;
    counted.validate().map_err(refuse)?;
    Ok((counted, Some(from_columns(columns))))
}

/// [`load`] without the particles: what `sph1d` checks before a run starts.
pub fn counted(scene: &Scene) -> Result<Scene, InitialStateError> {
    load(scene).map(|(scene, _)| scene)
}

/// The state of the columns at $t = 0$.
fn from_columns(columns: InitialColumns) -> Particles {
    let n = columns.position.len();
    let mut particles = Particles::default();
    particles.resize(n);
    particles.position = columns.position;
    particles.velocity = columns.velocity;
    particles.mass = columns.mass;
    particles.specific_energy = columns.specific_energy;
    if let Some(h) = columns.smoothing_length {
        particles.smoothing_length = h;
    }
    if let Some(alpha) = columns.viscosity_alpha {
        particles.viscosity_alpha = alpha;
    }
    particles.id = columns.id.unwrap_or_else(|| (0..n as u32).collect());
    particles
}
