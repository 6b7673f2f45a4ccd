//! What a sweep runs: the plan of combinations ([`SweepPlan`]), checked as a whole
//! before any run ([`SweepPlan::check`], [`SweepRefusal`]), and one row per run
//! ([`SweepRow`]) with how it ended ([`SweepOutcome`]; [`RunRecord`] is what the CSV,
//! the front and the convergence fit read of a finished run, and what a shard keeps).
//! [`super::execute`] runs the rows.

use std::fmt::Write as _;
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::exact::diagnostics::{DiagnosticsError, L1Norms};
use crate::exact::solution::ExactSolution;
use crate::provenance::Provenance;
use crate::run::{self, RunError, RunSummary};
use crate::scene::{FinderKind, KernelKind, Scene, SceneError, SmoothingScale};
use crate::step::stability::Instability;

/// One run of a sweep: its settings and its summary, or why it failed.
#[derive(Clone, Debug)]
pub struct SweepRow {
    /// Particle count $N$.
    pub particles: usize,
    /// What sets the smoothing lengths: $k$, or $\eta$ in density mode (the run's
    /// effective value once its scene is built).
    pub smoothing: SmoothingScale,
    /// Kernel.
    pub kernel: KernelKind,
    /// Neighbour finder.
    pub finder: FinderKind,
    /// The `--vary` keys and this run's values, in the order given.
    pub varied: Vec<(String, String)>,
    /// How the run ended.
    pub outcome: SweepOutcome,
}

/// How one run of a sweep ended: the data, formatted only when printed or written to
/// `sweep.csv` (the `error` column is the Display text).
#[derive(Clone, Debug, thiserror::Error)]
pub enum SweepOutcome {
    /// Not run (yet).
    #[error("not run")]
    NotRun,
    /// The run finished: its summary.
    #[error("finished")]
    Finished(Box<RunSummary>),
    /// The scene rejects the combination (e.g. too few particles for `k`); nothing ran.
    #[error(transparent)]
    Rejected(Arc<SceneError>),
    /// The run became unstable, or its initial state failed the checks
    /// ([`RunError::Unstable`], [`RunError::InitialState`]).
    #[error("{}", crate::message_of(.0.as_ref()))]
    Unstable(Arc<RunError>),
    /// The run failed otherwise (memory, output), with the causes of its error (the
    /// operating system's, for an output error).
    #[error("{}", crate::message_of(.0.as_ref()))]
    Failed(Arc<RunError>),
    /// A termination signal stopped the run at a step; its state is in `state`, from
    /// which the sweep given again continues it.
    #[error(
        "interrupted at step {step}, t = {time:.6e}: the state is in {}; the sweep given \
         again continues it",
        state.display()
    )]
    Interrupted {
        /// The `interrupted_step_NNNNNN.npy` written.
        state: std::path::PathBuf,
        /// Its step.
        step: u64,
        /// Its time.
        time: f64,
    },
    /// A finished run read back from a shard (`sph1d sweep merge`).
    #[error("finished")]
    Recorded(Box<RunRecord>),
    /// A failed run read back from a shard: its error message.
    #[error("{0}")]
    RecordedFailure(String),
}

/// What a sweep keeps of a finished run: its cost and accuracy, exactly (a shard stores
/// it as JSON with round-trip floats, so a merged sweep has the same L1 norms bit for
/// bit).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Steps taken.
    pub steps: u64,
    /// Wall time of the step loop.
    pub wall_seconds: f64,
    /// Wall time of the whole run.
    pub total_wall_seconds: f64,
    /// $N$ × steps / `wall_seconds`.
    pub particle_updates_per_second: f64,
    /// L1 norms at the end time, if there is an exact solution.
    pub l1: Option<L1Norms>,
    /// Why there are no L1 norms, or what restricts them.
    pub l1_note: Option<String>,
    /// The build and thread count of the run.
    pub provenance: Provenance,
}

impl RunRecord {
    /// The record of a run's summary.
    pub fn of_summary(summary: &RunSummary) -> RunRecord {
        RunRecord {
            steps: summary.steps,
            wall_seconds: summary.wall_seconds,
            total_wall_seconds: summary.total_wall_seconds,
            particle_updates_per_second: summary.particle_updates_per_second,
            l1: summary.l1,
            l1_note: summary.l1_note.clone(),
            provenance: summary.provenance.clone(),
        }
    }
}

impl SweepOutcome {
    /// The outcome of a run's result.
    pub fn of_run(result: Result<RunSummary, RunError>) -> SweepOutcome {
        match result {
            Ok(summary) => SweepOutcome::Finished(Box::new(summary)),
            Err(RunError::Interrupted {
                snapshot,
                step,
                time,
                ..
            }) => SweepOutcome::Interrupted {
                state: snapshot,
                step,
                time,
            },
            Err(error @ (RunError::Unstable { .. } | RunError::InitialState(_))) => {
                SweepOutcome::Unstable(Arc::new(error))
            }
            Err(error) => SweepOutcome::Failed(Arc::new(error)),
        }
    }

    /// Whether the run is still to be done: not run, or stopped by a signal.
    pub fn is_unfinished(&self) -> bool {
        matches!(
            self,
            SweepOutcome::NotRun | SweepOutcome::Interrupted { .. }
        )
    }

    /// The summary of a finished run.
    pub fn summary(&self) -> Option<&RunSummary> {
        match self {
            SweepOutcome::Finished(summary) => Some(summary),
            _ => None,
        }
    }

    /// The record of a finished run, live or read back from a shard.
    pub fn record(&self) -> Option<RunRecord> {
        match self {
            SweepOutcome::Finished(summary) => Some(RunRecord::of_summary(summary)),
            SweepOutcome::Recorded(record) => Some(record.as_ref().clone()),
            _ => None,
        }
    }

    /// The instability that stopped an unstable run.
    pub fn instability(&self) -> Option<&Instability> {
        match self {
            SweepOutcome::Unstable(error) => match error.as_ref() {
                RunError::Unstable { instability, .. } | RunError::InitialState(instability) => {
                    Some(instability)
                }
                _ => None,
            },
            _ => None,
        }
    }
}

impl SweepRow {
    /// The series this run belongs to: kernel, finder and the varied values.
    pub fn series(&self) -> String {
        let mut name = format!("{} / {}", self.kernel.name(), self.finder.name());
        for (key, value) in &self.varied {
            let _ = write!(name, " / {key}={value}");
        }
        name
    }

    /// $(t_{\rm wall}, L_1(\rho))$ of a run that finished with L1 norms.
    pub fn cost_and_error(&self) -> Option<(f64, f64)> {
        let record = self.outcome.record()?;
        Some((record.wall_seconds, record.l1?.rho))
    }
}

/// The combinations a sweep runs, in order: particles outermost, varied keys innermost.
#[derive(Clone, Debug)]
pub struct SweepPlan {
    /// Particle counts.
    pub particles: Vec<usize>,
    /// Neighbour counts $k$, or the one $\eta$ of a density-mode scene.
    pub smoothing: Vec<SmoothingScale>,
    /// Kernels.
    pub kernels: Vec<KernelKind>,
    /// Finders.
    pub finders: Vec<FinderKind>,
    /// Varied keys with their values.
    pub varied: Vec<(String, Vec<String>)>,
}

impl SweepPlan {
    /// Every combination: `(N, k or eta, kernel, finder, [(key, value)])`.
    pub fn combinations(&self) -> Vec<SweepRow> {
        let mut varied: Vec<Vec<(String, String)>> = vec![Vec::new()];
        for (key, values) in &self.varied {
            varied = varied
                .iter()
                .flat_map(|done| {
                    values.iter().map(move |value| {
                        let mut next = done.clone();
                        next.push((key.clone(), value.clone()));
                        next
                    })
                })
                .collect();
        }
        let mut rows = Vec::new();
        for &particles in &self.particles {
            for &smoothing in &self.smoothing {
                for &kernel in &self.kernels {
                    for &finder in &self.finders {
                        for values in &varied {
                            rows.push(SweepRow {
                                particles,
                                smoothing,
                                kernel,
                                finder,
                                varied: values.clone(),
                                outcome: SweepOutcome::NotRun,
                            });
                        }
                    }
                }
            }
        }
        rows
    }
}

/// Why a sweep is refused before any run.
#[derive(Debug, thiserror::Error)]
pub enum SweepRefusal {
    /// The scene rejects a combination.
    #[error("combination N = {particles}, {smoothing}, {series}: {source}")]
    Rejected {
        /// Its $N$.
        particles: usize,
        /// Its $k$ or $\eta$.
        smoothing: SmoothingScale,
        /// Its kernel, finder and varied values.
        series: String,
        /// What the scene says.
        source: SceneError,
    },
    /// A combination's particle count does not fit in memory.
    #[error("combination N = {particles}, {smoothing}, {series}: {source}")]
    Memory {
        /// Its $N$.
        particles: usize,
        /// Its $k$ or $\eta$.
        smoothing: SmoothingScale,
        /// Its kernel, finder and varied values.
        series: String,
        /// What the memory check says.
        source: run::memory::MemoryError,
    },
    /// A combination has no exact solution at its end time, so no L1 norms.
    #[error(
        "combination N = {particles}, {smoothing}, {series}: no L1 norms at t_end = {t_end}: \
         {reason}"
    )]
    NoNorms {
        /// Its $N$.
        particles: usize,
        /// Its $k$ or $\eta$.
        smoothing: SmoothingScale,
        /// Its kernel, finder and varied values.
        series: String,
        /// Its end time.
        t_end: f64,
        /// Why: no exact solution, or the end time is past its validity.
        reason: String,
    },
}

impl SweepPlan {
    /// Checks every combination before anything runs: the scene must accept it, it must
    /// fit in memory ([`run::memory::check`]), and its exact solution, if it has one,
    /// must exist and be valid at the end time, or the run would have no L1 norms. A
    /// scene with no exact solution at all ([`DiagnosticsError::NoExact`]) is swept for
    /// its cost only.
    pub fn check(&self, base: &Scene) -> Result<(), SweepRefusal> {
        let available = run::memory::available_bytes();
        let mut cost_only = false;
        for row in self.combinations() {
            let (particles, smoothing, series) = (row.particles, row.smoothing, row.series());
            if base.initial.is_some() && particles != base.particles {
                let source = SceneError::Invalid {
                    key: "--particles".to_string(),
                    value: particles.to_string(),
                    expected: format!("the scene's particles come from a file: {}", base.particles),
                };
                return Err(SweepRefusal::Rejected {
                    particles,
                    smoothing,
                    series,
                    source,
                });
            }
            let scene = row_scene(base, &row).map_err(|source| SweepRefusal::Rejected {
                particles,
                smoothing,
                series: series.clone(),
                source,
            })?;
            run::memory::check(scene.particles, available).map_err(|source| {
                SweepRefusal::Memory {
                    particles,
                    smoothing,
                    series: series.clone(),
                    source,
                }
            })?;
            let no_norms = |reason: String| SweepRefusal::NoNorms {
                particles,
                smoothing,
                series: series.clone(),
                t_end: scene.t_end,
                reason,
            };
            // No exact solution at all (three regions, a file): the sweep reports cost
            // only, or L1 against a reference.
            let solution = match ExactSolution::of(&scene) {
                Ok(solution) => solution,
                Err(reason @ DiagnosticsError::NoExact { .. }) => {
                    if !cost_only {
                        crate::note!("{reason}; the sweep reports cost only");
                        cost_only = true;
                    }
                    continue;
                }
                Err(error) => return Err(no_norms(error.to_string())),
            };
            if scene.t_end > solution.validity_time() {
                return Err(no_norms(format!(
                    "past the exact solution's validity time {:.6} (give --t-end <= it)",
                    solution.validity_time()
                )));
            }
        }
        Ok(())
    }
}

/// The scene of one row: `base` with the row's settings, snapshots only at the start and
/// the end.
pub(super) fn row_scene(base: &Scene, row: &SweepRow) -> Result<Scene, SceneError> {
    let mut scene = base.clone();
    scene.particles = row.particles;
    match row.smoothing {
        SmoothingScale::Neighbors(k) => scene.sph.neighbors = k,
        SmoothingScale::Eta(eta) => scene.sph.eta = eta,
    }
    scene.sph.kernel = row.kernel;
    scene.sph.finder = row.finder;
    scene.snapshot_every = scene.t_end;
    let overrides: Vec<String> = row
        .varied
        .iter()
        .map(|(key, value)| format!("{key}={value}"))
        .collect();
    scene.with_overrides(&overrides)
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use super::*;

    #[test]
    fn outcomes_keep_the_error_data() {
        use crate::step::stability::InstabilityReason;
        let instability = Instability {
            step: 0,
            time: 0.0,
            id: 3,
            position: 0.5,
            reason: InstabilityReason::Energy { u: -1.0 },
        };
        let unstable = SweepOutcome::of_run(Err(RunError::InitialState(instability.clone())));
        assert!(matches!(unstable, SweepOutcome::Unstable(_)));
        assert_eq!(unstable.instability(), Some(&instability));
        assert!(unstable.summary().is_none());
        assert!(unstable
            .to_string()
            .contains("specific internal energy u = -1"));
        let failed = SweepOutcome::of_run(Err(RunError::Output {
            path: PathBuf::from("out"),
            problem: run::OutputProblem::NotAFolder,
        }));
        assert!(matches!(failed, SweepOutcome::Failed(_)) && failed.instability().is_none());
        assert_eq!(SweepOutcome::NotRun.to_string(), "not run");
    }
}
