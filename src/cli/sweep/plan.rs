//! What a sweep runs: the plan of combinations ([`SweepPlan`]), checked as a whole
//! before any run ([`SweepPlan::check`], [`SweepRefusal`]), one row per run
//! ([`SweepRow`]) with how it ended ([`SweepOutcome`]), and the loop that runs the rows
//! one after another ([`run_sweep`]).

use std::fmt::Write as _;
use std::path::Path;
use std::sync::Arc;

use crate::exact::diagnostics;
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
    #[error(transparent)]
    Unstable(Arc<RunError>),
    /// The run failed otherwise (memory, output).
    #[error(transparent)]
    Failed(Arc<RunError>),
}

impl SweepOutcome {
    /// The outcome of a run's result.
    pub fn of_run(result: Result<RunSummary, RunError>) -> SweepOutcome {
        match result {
            Ok(summary) => SweepOutcome::Finished(Box::new(summary)),
            Err(error @ (RunError::Unstable { .. } | RunError::InitialState(_))) => {
                SweepOutcome::Unstable(Arc::new(error))
            }
            Err(error) => SweepOutcome::Failed(Arc::new(error)),
        }
    }

    /// The summary of a finished run.
    pub fn summary(&self) -> Option<&RunSummary> {
        match self {
            SweepOutcome::Finished(summary) => Some(summary),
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
    pub(super) fn cost_and_error(&self) -> Option<(f64, f64)> {
        let summary = self.outcome.summary()?;
        Some((summary.wall_seconds, summary.l1?.rho))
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
    /// Checks every combination before anything runs: the scene must accept it and its
    /// exact solution must be valid at the end time, or the run would have no L1 norms.
    pub fn check(&self, base: &Scene) -> Result<(), SweepRefusal> {
        for row in self.combinations() {
            let (particles, smoothing, series) = (row.particles, row.smoothing, row.series());
            let scene = row_scene(base, &row).map_err(|source| SweepRefusal::Rejected {
                particles,
                smoothing,
                series: series.clone(),
                source,
            })?;
            let no_norms = |reason: String| SweepRefusal::NoNorms {
                particles,
                smoothing,
                series: series.clone(),
                t_end: scene.t_end,
                reason,
            };
            let tube = diagnostics::exact_tube(&scene).map_err(|e| no_norms(e.to_string()))?;
            if scene.t_end > tube.validity_time() {
                return Err(no_norms(format!(
                    "past the exact solution's validity time {:.6} (give --t-end <= it)",
                    tube.validity_time()
                )));
            }
        }
        Ok(())
    }
}

/// The scene of one row: `base` with the row's settings, snapshots only at the start and
/// the end.
fn row_scene(base: &Scene, row: &SweepRow) -> Result<Scene, SceneError> {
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

/// Runs every row of `plan` on `base` one after another, writing each run into
/// `out/runs/NNN`, and calls `progress` after each run.
pub fn run_sweep(
    base: &Scene,
    plan: &SweepPlan,
    out: &Path,
    mut progress: impl FnMut(usize, usize, &SweepRow),
) -> Vec<SweepRow> {
    let mut rows = plan.combinations();
    let total = rows.len();
    for (index, row) in rows.iter_mut().enumerate() {
        let folder = out.join("runs").join(format!("{index:03}"));
        row.outcome = match row_scene(base, row) {
            Ok(scene) => {
                row.smoothing = scene.sph.smoothing_scale();
                // runs/NNN is the sweep's own: a new sweep replaces whatever ran there.
                let options = run::RunOptions {
                    overwrite: true,
                    ..run::RunOptions::default()
                };
                SweepOutcome::of_run(run::run(&scene, &folder, &options))
            }
            Err(error) => SweepOutcome::Rejected(Arc::new(error)),
        };
        progress(index + 1, total, row);
    }
    rows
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
