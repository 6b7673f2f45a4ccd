//! Restart: a simulation continued from one of its own snapshots.
//!
//! A snapshot holds the complete state the next step needs: positions, velocities and
//! energies, and the accelerations $a^n$, energy rates $\dot u^n$, smoothing lengths and
//! signal velocities of the force pass at those positions, with the time, the step count
//! and the scene's TOML. The next kick uses the stored $a^n, \dot u^n$ and the next time
//! step $C \min_i h_i / v^{\rm sig}_i$ comes from the stored $h, v^{\rm sig}$, so nothing is
//! recomputed and the restarted run is bitwise the uninterrupted one
//! ([`Simulation::resume`]). With a viscosity switch the snapshot also holds each
//! particle's $\alpha_i$ (the `alpha` column), the switch's only state: both switches
//! compute their rates from the force pass of the step they advance, so nothing else is
//! carried from one step to the next.
//!
//! The only setting a restart may change is the end time. The scene recorded in the
//! restarted run's snapshots is the effective one, with the new `t_end`, exactly as a
//! fresh `sph1d run SCENE --t-end T` records it; so a run extended from a snapshot at a
//! time the longer run also lands on writes the longer run's snapshots byte for byte.

use std::path::{Path, PathBuf};

use crate::particles::Particles;
use crate::scene::{Scene, SceneError, SphSettings, ViscosityKind};
use crate::snapshot::{self, Snapshot, SnapshotError};
use crate::step::integrate::Simulation;

/// Why a snapshot cannot be restarted from.
#[derive(Debug, thiserror::Error)]
pub enum RestartError {
    /// The file is not a readable snapshot.
    #[error(transparent)]
    Snapshot(#[from] SnapshotError),
    /// The scene text recorded in the snapshot (or the new end time) is not valid.
    #[error("{path}: cannot restart: {source}")]
    Scene {
        /// The snapshot.
        path: PathBuf,
        /// What is wrong with the scene.
        source: SceneError,
    },
    /// The snapshot's state cannot be continued.
    #[error("{path}: cannot restart: {reason}")]
    State {
        /// The snapshot.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
}

/// Reads `path` and sets up the simulation that continues from it, with the end time
/// replaced by `t_end` if given (it must lie after the snapshot's time).
pub fn load(path: &Path, t_end: Option<f64>) -> Result<Simulation, RestartError> {
    let Snapshot { meta, particles } = snapshot::read(path)?;
    let state = |reason: String| RestartError::State {
        path: path.to_path_buf(),
        reason,
    };
    let scene_error = |source| RestartError::Scene {
        path: path.to_path_buf(),
        source,
    };
    let mut scene =
        Scene::from_toml(&meta.scene, &path.display().to_string()).map_err(scene_error)?;
    if let Some(t_end) = t_end {
        scene.t_end = t_end;
        scene.validate().map_err(scene_error)?;
    }
    if !(meta.time >= 0.0 && meta.time.is_finite()) {
        return Err(state(format!("time {} is not finite and >= 0", meta.time)));
    }
    // Both are finite here: t_end was validated, time just above.
    if scene.t_end <= meta.time {
        return Err(state(format!(
            "the end time t_end = {} is not after the snapshot's time {}; give a later --t-end",
            scene.t_end, meta.time
        )));
    }
    if meta.gamma.to_bits() != scene.gamma.to_bits()
        || meta.length.to_bits() != scene.length.to_bits()
    {
        return Err(state(format!(
            "stored gamma = {} and length = {} differ from the recorded scene's {} and {}",
            meta.gamma, meta.length, scene.gamma, scene.length
        )));
    }
    if particles.len() != scene.particles {
        return Err(state(format!(
            "{} particles stored, but the recorded scene has {}",
            particles.len(),
            scene.particles
        )));
    }
    check_alpha(&particles, &scene.sph).map_err(state)?;
    check_state(&particles, scene.length).map_err(state)?;
    Ok(Simulation::resume(&scene, particles, meta.time, meta.step))
}

/// The stored state must be one this code could have written: ids a permutation of
/// $0..N$, positions in $[0, L)$, every value finite, $m, h, v^{\rm sig} > 0$, $u \ge 0$.
fn check_state(particles: &Particles, length: f64) -> Result<(), String> {
    let n = particles.len();
    let mut seen = vec![false; n];
    for (slot, &id) in particles.id.iter().enumerate() {
        match seen.get_mut(id as usize) {
            Some(s) if !*s => *s = true,
            _ => {
                return Err(format!(
                    "particle ids are not a permutation of 0..{n} (slot {slot} has id {id})"
                ))
            }
        }
    }
    for (column, name) in particles
        .float_fields()
        .into_iter()
        .zip(Particles::FLOAT_FIELD_NAMES)
    {
        if let Some(slot) = column.iter().position(|x| !x.is_finite()) {
            return Err(format!("`{name}` is {} in slot {slot}", column[slot]));
        }
    }
    let p = particles;
    require(
        &p.position,
        "x",
        |x| (0.0..length).contains(&x),
        "must lie in [0, length)",
    )?;
    require(&p.mass, "m", |x| x > 0.0, "must be > 0")?;
    require(&p.smoothing_length, "h", |x| x > 0.0, "must be > 0")?;
    require(&p.signal_velocity, "vsig", |x| x > 0.0, "must be > 0")?;
    require(&p.specific_energy, "u", |x| x >= 0.0, "must be >= 0")?;
    Ok(())
}

/// A scene with a viscosity switch needs the snapshot's `alpha` column, with every value
/// in $[\alpha_{\min}, \alpha_{\max}]$; a scene without one must not have it.
fn check_alpha(particles: &Particles, sph: &SphSettings) -> Result<(), String> {
    let alpha = &particles.viscosity_alpha;
    let switched = sph.viscosity != ViscosityKind::Constant;
    if switched && alpha.len() != particles.len() {
        return Err(format!(
            "the scene uses the {} viscosity switch, but the snapshot has no `alpha` \
             column (written by an older sph1d?); rerun from the start",
            sph.viscosity.name()
        ));
    }
    if !switched && !alpha.is_empty() {
        return Err(
            "the snapshot has an `alpha` column, but its scene uses constant viscosity".to_string(),
        );
    }
    let (low, high) = (sph.alpha_min, sph.alpha_max);
    require(
        alpha,
        "alpha",
        |a| (low..=high).contains(&a),
        &format!("must lie in [alpha_min, alpha_max] = [{low}, {high}]"),
    )
}

/// The first value of `column` that is not `valid`, as an error naming it.
fn require(
    column: &[f64],
    name: &str,
    valid: impl Fn(f64) -> bool,
    expected: &str,
) -> Result<(), String> {
    match column.iter().position(|&x| !valid(x)) {
        None => Ok(()),
        Some(slot) => Err(format!(
            "`{name}` = {} in slot {slot} ({expected})",
            column[slot]
        )),
    }
}
