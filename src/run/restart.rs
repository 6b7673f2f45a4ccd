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
//! A restart may change only what does not change the physics ([`Changes`],
//! [`RESTART_KEYS`]): the end time, the limits `max_steps` and `time_step_floor`, the
//! snapshot interval and the L1 window. The scene recorded in the restarted run's
//! snapshots is the effective one, exactly as a fresh `sph1d run SCENE --t-end T
//! --max-steps M` records it; so a run extended from a snapshot at a time the longer
//! run also lands on writes the longer run's snapshots byte for byte, and a run stopped
//! by `max_steps` and restarted from its last good state with a larger `--max-steps`
//! writes those of a run given that limit from the start. A new `snapshot_every` moves
//! the times the steps land on after the snapshot (the state is continued exactly, but
//! the later steps are not the original run's), and numbers the later snapshots by the
//! new interval.

use std::path::{Path, PathBuf};

use crate::particles::Particles;
use crate::scene::{Scene, SceneError, SphSettings, ViscosityKind};
use crate::snapshot::{self, Snapshot, SnapshotError};
use crate::step::stability::{check_particle, InstabilityReason};
use crate::step::Simulation;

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
        /// What is wrong, with the values.
        reason: RestartRefusal,
    },
}

/// Why a snapshot's state cannot be continued, with the offending values.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RestartRefusal {
    /// The stored time is negative or not finite.
    #[error("time {} is not finite and >= 0", crate::Shortest(*time))]
    Time {
        /// The stored time.
        time: f64,
    },
    /// The file holds an exact solution (`sph1d exact`), not a run's particles.
    #[error(
        "it holds an exact solution (written by `sph1d exact`), not a run's snapshot: \
         restart from a snapshot that a run wrote"
    )]
    ExactProfile,
    /// The end time is not after the snapshot's time.
    #[error(
        "the end time t_end = {} is not after the snapshot's time {}; give a later --t-end",
        crate::Shortest(*t_end),
        crate::Shortest(*time)
    )]
    EndTimeNotAfter {
        /// The (new or recorded) end time.
        t_end: f64,
        /// The snapshot's time.
        time: f64,
    },
    /// The stored $\gamma$ or $L$ is not the recorded scene's.
    #[error(
        "stored gamma = {gamma} and length = {length} differ from the recorded scene's \
         {scene_gamma} and {scene_length}"
    )]
    Constants {
        /// Stored $\gamma$.
        gamma: f64,
        /// Stored $L$.
        length: f64,
        /// The recorded scene's $\gamma$.
        scene_gamma: f64,
        /// The recorded scene's $L$.
        scene_length: f64,
    },
    /// The particle count is not the recorded scene's.
    #[error("{} stored, but the recorded scene has {scene}", crate::counted(.stored, "particle"))]
    ParticleCount {
        /// Particles in the snapshot.
        stored: usize,
        /// The recorded scene's `particles`.
        scene: usize,
    },
    /// The ids are not a permutation of $0..N$: `id` at `slot` is out of range or repeated.
    #[error("particle ids are not a permutation of 0..{particles} (slot {slot} has id {id})")]
    Ids {
        /// $N$.
        particles: usize,
        /// The first slot whose id is out of range or seen before.
        slot: usize,
        /// Its id.
        id: u32,
    },
    /// A value of a float column is NaN or infinite.
    #[error("`{column}` is {value} in slot {slot}")]
    NotFinite {
        /// The column's snapshot name.
        column: &'static str,
        /// The first slot with a non-finite value.
        slot: usize,
        /// The value.
        value: f64,
    },
    /// A value is outside the range the column allows.
    #[error("`{column}` = {value} in slot {slot} ({expected})")]
    OutOfRange {
        /// The column's snapshot name.
        column: &'static str,
        /// The first slot outside the range.
        slot: usize,
        /// The value.
        value: f64,
        /// The range.
        expected: Expected,
    },
    /// A particle's state fails the checks a step applies (density, pressure, or the
    /// kernel support reaching half the tube): a run would stop there as unstable.
    #[error("slot {slot}: {reason}")]
    Unstable {
        /// The first failing slot.
        slot: usize,
        /// What fails, with the values.
        reason: InstabilityReason,
    },
    /// The scene uses a viscosity switch but the snapshot has no `alpha` column.
    #[error(
        "the scene uses the {viscosity} viscosity switch, but the snapshot has no `alpha` \
         column (written by an older sph1d?); rerun from the start"
    )]
    MissingAlpha {
        /// The switch's scene name.
        viscosity: &'static str,
    },
    /// The snapshot has an `alpha` column but the scene uses constant viscosity.
    #[error("the snapshot has an `alpha` column, but its scene uses constant viscosity")]
    UnexpectedAlpha,
    /// The snapshot's step count is at the step limit already.
    #[error(
        "the snapshot is at step {step}, not below the limit max_steps = {max_steps}; \
         give a larger --max-steps"
    )]
    StepLimit {
        /// The snapshot's step count.
        step: u64,
        /// The (new or recorded) `max_steps`.
        max_steps: u64,
    },
}

/// The scene keys a restart may change with `--set`: none of them changes the physics.
pub const RESTART_KEYS: [&str; 5] = [
    "t_end",
    "snapshot_every",
    "max_steps",
    "time_step_floor",
    "l1_window",
];

/// What a restart changes in the recorded scene: the options `--t-end`,
/// `--snapshot-every`, `--max-steps`, `--time-step-floor`, then `--set KEY=VALUE` for
/// the [`RESTART_KEYS`] only.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Changes {
    /// New end time.
    pub t_end: Option<f64>,
    /// New snapshot interval.
    pub snapshot_every: Option<f64>,
    /// New step limit.
    pub max_steps: Option<u64>,
    /// New time-step floor.
    pub time_step_floor: Option<f64>,
    /// `KEY=VALUE` overrides, applied after the options.
    pub set: Vec<String>,
}

impl Changes {
    /// Only a new end time.
    pub fn t_end(t_end: f64) -> Changes {
        Changes {
            t_end: Some(t_end),
            ..Changes::default()
        }
    }

    /// `scene` with the changes applied and validated; a `--set` of a key outside
    /// [`RESTART_KEYS`] is refused.
    pub fn apply(&self, scene: &Scene) -> Result<Scene, SceneError> {
        for item in &self.set {
            let key = item
                .split_once('=')
                .map_or(item.as_str(), |(key, _)| key.trim());
            if !RESTART_KEYS.contains(&key) {
                return Err(SceneError::Invalid {
                    key: "--set".to_string(),
                    value: item.clone(),
                    expected: format!(
                        "a restart may change only {} (other keys change the physics)",
                        RESTART_KEYS.join(", ")
                    ),
                });
            }
        }
        let mut scene = scene.clone();
        if let Some(t_end) = self.t_end {
            scene.t_end = t_end;
        }
        if let Some(every) = self.snapshot_every {
            scene.snapshot_every = every;
        }
        if let Some(steps) = self.max_steps {
            scene.max_steps = steps;
        }
        if let Some(floor) = self.time_step_floor {
            scene.time_step_floor = floor;
        }
        if self.set.is_empty() {
            scene.validate()?;
            Ok(scene)
        } else {
            scene.with_overrides(&self.set)
        }
    }
}

/// The range a stored column must lie in.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum Expected {
    /// $[0, L)$.
    #[error("must lie in [0, length)")]
    InTube {
        /// $L$.
        length: f64,
    },
    /// $> 0$.
    #[error("must be > 0")]
    Positive,
    /// $\ge 0$.
    #[error("must be >= 0")]
    NonNegative,
    /// $[\alpha_{\min}, \alpha_{\max}]$.
    #[error("must lie in [alpha_min, alpha_max] = [{min}, {max}]")]
    Alpha {
        /// $\alpha_{\min}$.
        min: f64,
        /// $\alpha_{\max}$.
        max: f64,
    },
}

impl Expected {
    /// Whether `x` lies in the range.
    pub fn admits(self, x: f64) -> bool {
        match self {
            Expected::InTube { length } => (0.0..length).contains(&x),
            Expected::Positive => x > 0.0,
            Expected::NonNegative => x >= 0.0,
            Expected::Alpha { min, max } => (min..=max).contains(&x),
        }
    }
}

/// Reads `path` and sets up the simulation that continues from it, with `changes`
/// applied to the recorded scene (the end time must lie after the snapshot's time, the
/// step limit above its step).
pub fn load(path: &Path, changes: &Changes) -> Result<Simulation, RestartError> {
    let Snapshot {
        meta, particles, ..
    } = snapshot::read(path)?;
    let state = |reason: RestartRefusal| RestartError::State {
        path: path.to_path_buf(),
        reason,
    };
    let scene_error = |source| RestartError::Scene {
        path: path.to_path_buf(),
        source,
    };
    if crate::exact::solution::ExactSolution::is_profile(&particles) {
        return Err(state(RestartRefusal::ExactProfile));
    }
    let recorded =
        Scene::from_toml(&meta.scene, &path.display().to_string()).map_err(scene_error)?;
    let scene = changes.apply(&recorded).map_err(scene_error)?;
    if !(meta.time >= 0.0 && meta.time.is_finite()) {
        return Err(state(RestartRefusal::Time { time: meta.time }));
    }
    // Both are finite here: t_end was validated, time just above.
    if scene.t_end <= meta.time {
        return Err(state(RestartRefusal::EndTimeNotAfter {
            t_end: scene.t_end,
            time: meta.time,
        }));
    }
    if meta.step >= scene.max_steps {
        return Err(state(RestartRefusal::StepLimit {
            step: meta.step,
            max_steps: scene.max_steps,
        }));
    }
    if meta.gamma.to_bits() != scene.gamma.to_bits()
        || meta.length.to_bits() != scene.length.to_bits()
    {
        return Err(state(RestartRefusal::Constants {
            gamma: meta.gamma,
            length: meta.length,
            scene_gamma: scene.gamma,
            scene_length: scene.length,
        }));
    }
    if particles.len() != scene.particles {
        return Err(state(RestartRefusal::ParticleCount {
            stored: particles.len(),
            scene: scene.particles,
        }));
    }
    check_alpha(&particles, &scene.sph).map_err(state)?;
    check_state(&particles, scene.length).map_err(state)?;
    Ok(Simulation::resume(&scene, particles, meta.time, meta.step))
}

/// The stored state must be one this code could have written: ids a permutation of
/// $0..N$, positions in $[0, L)$, every value finite, $m, h, v^{\rm sig} > 0$, $u \ge 0$,
/// and each particle passing the checks of a step ($\rho, P > 0$, $2h < L/2$).
fn check_state(particles: &Particles, length: f64) -> Result<(), RestartRefusal> {
    let n = particles.len();
    let mut seen = vec![false; n];
    for (slot, &id) in particles.id.iter().enumerate() {
        match seen.get_mut(id as usize) {
            Some(s) if !*s => *s = true,
            _ => {
                return Err(RestartRefusal::Ids {
                    particles: n,
                    slot,
                    id,
                })
            }
        }
    }
    check_finite(particles, &Particles::FLOAT_FIELD_NAMES)?;
    let p = particles;
    require(&p.position, "x", Expected::InTube { length })?;
    require(&p.mass, "m", Expected::Positive)?;
    require(&p.smoothing_length, "h", Expected::Positive)?;
    require(&p.signal_velocity, "vsig", Expected::Positive)?;
    require(&p.specific_energy, "u", Expected::NonNegative)?;
    // The checks of a step: every particle's state, and the support 2h inside half
    // the tube (the largest h is the one a step checks).
    if let Some(slot) = (0..n).find(|&i| check_particle(p, i).is_err()) {
        if let Err(reason) = check_particle(p, slot) {
            return Err(RestartRefusal::Unstable { slot, reason });
        }
    }
    if let Some(slot) = p
        .smoothing_length
        .iter()
        .position(|&h| 2.0 * h >= 0.5 * length)
    {
        return Err(RestartRefusal::Unstable {
            slot,
            reason: InstabilityReason::SupportTooWide {
                smoothing_length: p.smoothing_length[slot],
                half_length: 0.5 * length,
            },
        });
    }
    Ok(())
}

/// The first NaN or infinite value of the float columns named in `columns` (snapshot
/// names, e.g. `"rho"`): a restart checks them all, `compare` those it reads.
pub fn check_finite(particles: &Particles, columns: &[&str]) -> Result<(), RestartRefusal> {
    for (column, name) in particles
        .float_fields()
        .into_iter()
        .zip(Particles::FLOAT_FIELD_NAMES)
        .filter(|(_, name)| columns.contains(name))
    {
        if let Some(slot) = column.iter().position(|x| !x.is_finite()) {
            return Err(RestartRefusal::NotFinite {
                column: name,
                slot,
                value: column[slot],
            });
        }
    }
    Ok(())
}

/// A scene with a viscosity switch needs the snapshot's `alpha` column, with every value
/// in $[\alpha_{\min}, \alpha_{\max}]$; a scene without one must not have it.
fn check_alpha(particles: &Particles, sph: &SphSettings) -> Result<(), RestartRefusal> {
    let alpha = &particles.viscosity_alpha;
    let switched = sph.viscosity != ViscosityKind::Constant;
    if switched && alpha.len() != particles.len() {
        return Err(RestartRefusal::MissingAlpha {
            viscosity: sph.viscosity.name(),
        });
    }
    if !switched && !alpha.is_empty() {
        return Err(RestartRefusal::UnexpectedAlpha);
    }
    let (min, max) = (sph.alpha_min, sph.alpha_max);
    require(alpha, "alpha", Expected::Alpha { min, max })
}

/// The first value of `column` outside `expected`, as a refusal naming it.
fn require(column: &[f64], name: &'static str, expected: Expected) -> Result<(), RestartRefusal> {
    match column.iter().position(|&x| !expected.admits(x)) {
        None => Ok(()),
        Some(slot) => Err(RestartRefusal::OutOfRange {
            column: name,
            slot,
            value: column[slot],
            expected,
        }),
    }
}

#[cfg(test)]
mod tests;
