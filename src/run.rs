//! The run loop: steps to the end time, snapshots on schedule, and the run summary.
//!
//! Snapshots are taken at $t = 0$, at every multiple of `snapshot_every` and at
//! `t_end`; a step that would pass one of these times is shortened to land on it. The
//! summary reports the step loop's own wall time (start-up and output excluded) and the
//! throughput $N \times \text{steps} / t_{\rm wall}$ in particle-updates per second,
//! with the relative change of total energy and of total momentum; the latter is judged
//! against $\sum_i m_i |v_i|$, since the total momentum of a shock tube is often zero.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;

use crate::diagnostics::{self, L1Norms};
use crate::integrate::{Instability, Simulation};
use crate::particles::Totals;
use crate::scene::Scene;
use crate::snapshot::{self, SnapshotError, SnapshotMeta};

/// Why a run stopped early.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The simulation became unphysical.
    #[error(transparent)]
    Unstable(#[from] Instability),
    /// A snapshot could not be written.
    #[error(transparent)]
    Snapshot(#[from] SnapshotError),
    /// The output folder could not be used.
    #[error("output folder {path}: {message}")]
    Output {
        /// The folder.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}

/// What a finished run reports; written as `summary.json`.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct RunSummary {
    /// Scene name.
    pub scene: String,
    /// Particle count.
    pub particles: usize,
    /// Neighbour count $k$.
    pub neighbors: usize,
    /// Neighbour finder.
    pub finder: String,
    /// Worker threads.
    pub threads: usize,
    /// Steps taken.
    pub steps: u64,
    /// Final simulation time.
    pub time: f64,
    /// Wall time of the step loop alone, in seconds.
    pub wall_seconds: f64,
    /// Wall time of the whole run including set-up and output, in seconds.
    pub total_wall_seconds: f64,
    /// Particles times steps divided by `wall_seconds`.
    pub particle_updates_per_second: f64,
    /// Snapshots written.
    pub snapshots: usize,
    /// Times the counting sort had to restore position order.
    pub reorders: u64,
    /// Total energy at the start.
    pub energy_initial: f64,
    /// Total energy at the end.
    pub energy_final: f64,
    /// $(E_{\rm end} - E_0)/E_0$.
    pub energy_relative_change: f64,
    /// Total momentum at the start.
    pub momentum_initial: f64,
    /// Total momentum at the end.
    pub momentum_final: f64,
    /// $(p_{\rm end} - p_0) / \sum_i m_i |v_i|$ at the end (0 if nothing moves).
    pub momentum_relative_change: f64,
    /// L1 norms of the final state against the exact solution, when it is valid then.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub l1: Option<L1Norms>,
    /// Why `l1` is missing (the end time is past the exact solution's validity, or the
    /// scene has no exact solution).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub l1_note: Option<String>,
}

/// The file name of snapshot number `index`.
pub fn snapshot_name(index: usize) -> String {
    format!("snapshot_{index:04}.npy")
}

/// Runs `scene` to its end time, writing snapshots and `summary.json` into `out`.
pub fn run(scene: &Scene, out: &Path, progress: bool) -> Result<RunSummary, RunError> {
    let started = Instant::now();
    prepare_output(out)?;
    let mut simulation = Simulation::new(scene)?;
    let initial = simulation.particles.totals();
    let meta = |simulation: &Simulation| SnapshotMeta {
        time: simulation.time,
        step: simulation.step,
        gamma: scene.gamma,
        length: scene.length,
        scene: scene.to_toml(),
    };
    snapshot::write(
        &out.join(snapshot_name(0)),
        &meta(&simulation),
        &simulation.particles,
    )?;
    let mut snapshots = 1;
    let bar = progress_bar(progress);
    let mut step_seconds = 0.0;
    let mut index = 1;
    while simulation.time < scene.t_end {
        let mut target = index as f64 * scene.snapshot_every;
        if target > scene.t_end || scene.t_end - target < 1e-9 * scene.t_end {
            target = scene.t_end;
        }
        let mut dt = simulation.courant_time_step();
        let lands = simulation.time + dt >= target;
        if lands {
            dt = target - simulation.time;
        }
        let clock = Instant::now();
        simulation.step(dt)?;
        step_seconds += clock.elapsed().as_secs_f64();
        if lands {
            simulation.time = target;
            snapshot::write(
                &out.join(snapshot_name(index)),
                &meta(&simulation),
                &simulation.particles,
            )?;
            snapshots += 1;
            index += 1;
        }
        if let Some(bar) = &bar {
            bar.set_position((1000.0 * simulation.time / scene.t_end) as u64);
            bar.set_message(format!(
                "t = {:.4e}, step {}",
                simulation.time, simulation.step
            ));
        }
    }
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    let finals = simulation.particles.totals();
    let summary = summarise(
        scene,
        &simulation,
        initial,
        finals,
        step_seconds,
        started,
        snapshots,
    );
    let json = serde_json::to_string_pretty(&summary).unwrap_or_default();
    std::fs::write(out.join("summary.json"), json + "\n").map_err(|e| RunError::Output {
        path: out.to_path_buf(),
        message: format!("cannot write summary.json: {e}"),
    })?;
    Ok(summary)
}

fn summarise(
    scene: &Scene,
    simulation: &Simulation,
    initial: Totals,
    finals: Totals,
    step_seconds: f64,
    started: Instant,
    snapshots: usize,
) -> RunSummary {
    let n = simulation.particles.len();
    let (l1, l1_note) =
        match diagnostics::compare(scene, &simulation.particles, simulation.time, None) {
            Ok(comparison) => (Some(comparison.l1), None),
            Err(error) => (None, Some(format!("no L1 norms: {error}"))),
        };
    let momentum_scale = finals.momentum_scale.max(initial.momentum_scale);
    RunSummary {
        scene: scene.name.clone(),
        particles: n,
        neighbors: scene.sph.neighbors,
        finder: scene.sph.finder.name().to_string(),
        threads: rayon::current_num_threads(),
        steps: simulation.step,
        time: simulation.time,
        wall_seconds: step_seconds,
        total_wall_seconds: started.elapsed().as_secs_f64(),
        particle_updates_per_second: if step_seconds > 0.0 {
            n as f64 * simulation.step as f64 / step_seconds
        } else {
            0.0
        },
        snapshots,
        reorders: simulation.reorders,
        energy_initial: initial.energy(),
        energy_final: finals.energy(),
        energy_relative_change: (finals.energy() - initial.energy()) / initial.energy(),
        momentum_initial: initial.momentum,
        momentum_final: finals.momentum,
        momentum_relative_change: if momentum_scale > 0.0 {
            (finals.momentum - initial.momentum) / momentum_scale
        } else {
            0.0
        },
        l1,
        l1_note,
    }
}

/// Creates the output folder; refuses a path that is a file.
pub fn prepare_output(out: &Path) -> Result<(), RunError> {
    if out.exists() && !out.is_dir() {
        return Err(RunError::Output {
            path: out.to_path_buf(),
            message: "exists and is not a folder".to_string(),
        });
    }
    std::fs::create_dir_all(out).map_err(|e| RunError::Output {
        path: out.to_path_buf(),
        message: format!("cannot create: {e}"),
    })
}

fn progress_bar(wanted: bool) -> Option<indicatif::ProgressBar> {
    if !wanted || !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(1000);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{bar:40} {percent:>3}% {elapsed_precise} {msg}")
    {
        bar.set_style(style);
    }
    Some(bar)
}
