//! What a finished run reports, `summary.json`: the scene and settings, the build and
//! thread count that ran it ([`Provenance`]), steps and
//! timings (particle updates per second $= N \times$ steps / step-loop wall time), the
//! relative change of total energy and momentum, and the L1 norms against the exact
//! solution over the scene's window where it exists.

use std::path::Path;
use std::time::Instant;

use serde::Serialize;

use crate::exact::diagnostics::{L1Norms, Window};
use crate::exact::solution::ExactSolution;
use crate::particles::Totals;
use crate::provenance::Provenance;
use crate::scene::SmoothingScale;
use crate::step::{Simulation, StepTimes};

/// What a finished run reports; written as `summary.json`.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct RunSummary {
    /// Scene name.
    pub scene: String,
    /// Particle count.
    pub particles: usize,
    /// What sets the smoothing lengths: `"neighbors": k` in neighbour mode, `"eta": eta`
    /// in density mode, where $k$ has no effect.
    #[serde(flatten)]
    pub smoothing: SmoothingScale,
    /// Neighbour finder.
    pub finder: String,
    /// The build that ran it and its worker threads.
    pub provenance: Provenance,
    /// Steps taken.
    pub steps: u64,
    /// Final simulation time.
    pub time: f64,
    /// Wall time of the step loop alone, in seconds.
    pub wall_seconds: f64,
    /// Wall time of the whole run including set-up and output, in seconds.
    pub total_wall_seconds: f64,
    /// Particles times the steps of this run divided by `wall_seconds`.
    pub particle_updates_per_second: f64,
    /// `wall_seconds` by part of the step: opening kick and drift (with any reorder),
    /// smoothing lengths, density with the equation of state and checks, forces, closing
    /// kick; what is left of `wall_seconds` is the step's own overhead.
    pub step_seconds: StepTimes,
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
    /// The window $A < x < B$ of `l1` (the scene's `l1_window`); all particles if absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub l1_window: Option<Window>,
    /// Why `l1` is missing (the end time is past the exact solution's validity, or the
    /// scene has no exact solution), or, with `l1`, that it is against another problem
    /// than the run's ([`Scene::l1_note`]: a smoothed start).
    ///
    /// [`Scene::l1_note`]: crate::scene::Scene::l1_note
    #[serde(skip_serializing_if = "Option::is_none")]
    pub l1_note: Option<String>,
    /// The snapshot this run was restarted from, if any; the initial values above are
    /// then those of that snapshot.
    pub restarted_from: Option<String>,
    /// Simulation time at which this run started.
    pub start_time: f64,
    /// Step count at which this run started (`steps` counts from the original start).
    pub start_step: u64,
    /// Wall time of the snapshot writes, in seconds (on the writer thread, overlapping
    /// the steps).
    pub snapshot_seconds: f64,
    /// Bytes of snapshots written.
    pub snapshot_bytes: u64,
    /// `snapshot_bytes` / `snapshot_seconds`, in GB/s (10^9 bytes).
    pub snapshot_gigabytes_per_second: f64,
    /// Wall time the run loop was held up by snapshots (copying the state for the
    /// writer thread, waiting for the previous write), in seconds.
    pub snapshot_wait_seconds: f64,
    /// Wall time spent on the conservation log (totals, formatting, writing), in seconds.
    pub log_seconds: f64,
}

/// Wall time and volume of the output, kept out of the step loop's timing.
#[derive(Default)]
pub(super) struct OutputCost {
    pub(super) snapshot_seconds: f64,
    pub(super) snapshot_bytes: usize,
    pub(super) snapshot_wait_seconds: f64,
    pub(super) log_seconds: f64,
}

/// Where a run started, what it cost, and how it ended: everything the summary needs.
pub(super) struct Record<'a> {
    pub(super) restarted_from: Option<&'a Path>,
    pub(super) start_time: f64,
    pub(super) start_step: u64,
    pub(super) initial: Totals,
    pub(super) step_seconds: f64,
    pub(super) cost: OutputCost,
    pub(super) snapshots: usize,
    pub(super) started: Instant,
}

pub(super) fn summarise(simulation: &Simulation, record: Record) -> RunSummary {
    let scene = &simulation.scene;
    let n = simulation.particles.len();
    let window = scene
        .l1_window
        .and_then(|[lower, upper]| Window::new(lower, upper).ok());
    let compared = ExactSolution::of(scene)
        .and_then(|exact| exact.compare(&simulation.particles, simulation.time, window));
    let (l1, l1_note) = match compared {
        Ok(comparison) => (Some(comparison.l1), scene.l1_note()),
        Err(error) => (None, Some(format!("no L1 norms: {error}"))),
    };
    let (initial, finals) = (record.initial, simulation.particles.totals());
    let momentum_scale = finals.momentum_scale.max(initial.momentum_scale);
    let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { 0.0 };
    let steps_taken = simulation.step - record.start_step;
    let cost = &record.cost;
    RunSummary {
        scene: scene.name.clone(),
        particles: n,
        smoothing: scene.sph.smoothing_scale(),
        finder: scene.sph.finder.name().to_string(),
        provenance: Provenance::current(),
        steps: simulation.step,
        time: simulation.time,
        wall_seconds: record.step_seconds,
        total_wall_seconds: record.started.elapsed().as_secs_f64(),
        particle_updates_per_second: ratio(n as f64 * steps_taken as f64, record.step_seconds),
        step_seconds: simulation.step_times,
        snapshots: record.snapshots,
        reorders: simulation.reorders,
        energy_initial: initial.energy(),
        energy_final: finals.energy(),
        energy_relative_change: (finals.energy() - initial.energy()) / initial.energy(),
        momentum_initial: initial.momentum,
        momentum_final: finals.momentum,
        momentum_relative_change: ratio(finals.momentum - initial.momentum, momentum_scale),
        l1,
        l1_window: window,
        l1_note,
        restarted_from: record.restarted_from.map(|p| p.display().to_string()),
        start_time: record.start_time,
        start_step: record.start_step,
        snapshot_seconds: cost.snapshot_seconds,
        snapshot_bytes: cost.snapshot_bytes as u64,
        snapshot_gigabytes_per_second: ratio(
            cost.snapshot_bytes as f64 / 1e9,
            cost.snapshot_seconds,
        ),
        snapshot_wait_seconds: cost.snapshot_wait_seconds,
        log_seconds: cost.log_seconds,
    }
}
