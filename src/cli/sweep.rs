//! Parameter sweeps: the speed/accuracy trade of a scene, `sph1d sweep`.
//!
//! A sweep runs every combination of the lists it is given — particle counts $N$,
//! neighbour counts $k$, kernels, finders, and any scene key with `--vary KEY=V1,V2,...`
//! (or, in density mode, $\eta$ through `--vary sph.eta=...`)
//! — one run after another, each on all worker threads, so that each run's step-loop
//! wall time $t_{\rm wall}$ is its own. Every run writes only its first and last
//! snapshot (`snapshot_every = t_end`) into `DIR/runs/`; its cost is the step loop's
//! wall time and its accuracy the L1 norms of [`crate::exact::diagnostics`] at the end time,
//! over the scene's `l1_window` or the sweep's `--window`.
//!
//! A run is on the Pareto front when no other run is both at least as fast and at least
//! as accurate in $L_1(\rho)$, and strictly better in one of them ([`pareto_front`]);
//! this module computes the front, and [`crate::plot::plot_sweep`] draws the front it is
//! given. `DIR/sweep.csv` holds one row per run (a run that failed — a combination the
//! scene rejects, or an instability — is a row with its error), and `DIR/sweep.png` draws
//! $L_1(\rho)$ against wall time, log-log, one series per combination of kernel, finder
//! and varied keys, the front marked. Both are written atomically ([`crate::atomic`]).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{bail, Context};
use clap::Args;

use crate::atomic;
use crate::plot::{self, SweepPoint, SweepSeries};
use crate::run::{self, RunError, RunSummary};
use crate::scene::{FinderKind, KernelKind, Scene, SceneError, SmoothingScale};
use crate::step::stability::Instability;

/// Options of `sph1d sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// A built-in scene name or a path to a scene TOML file.
    pub scene: String,
    /// Particle counts, comma-separated [default: the scene's].
    #[arg(long, value_delimiter = ',')]
    pub particles: Vec<usize>,
    /// Neighbour counts, comma-separated [default: the scene's]; refused in density
    /// mode, where `--vary sph.eta=...` sweeps the smoothing scale.
    #[arg(long, value_delimiter = ',')]
    pub neighbors: Vec<usize>,
    /// Kernels, comma-separated [default: the scene's].
    #[arg(long, value_enum, value_delimiter = ',')]
    pub kernel: Vec<KernelKind>,
    /// Neighbour finders, comma-separated [default: the scene's].
    #[arg(long, value_enum, value_delimiter = ',')]
    pub finder: Vec<FinderKind>,
    /// A scene key to sweep over, `KEY=V1,V2,...` (repeatable), e.g.
    /// `--vary sph.viscosity=constant,morris-monaghan,cullen-dehnen`.
    #[arg(long = "vary", value_name = "KEY=V1,V2")]
    pub vary: Vec<String>,
    /// Override a scene key in every run, `KEY=VALUE` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// End time [default: the scene's].
    #[arg(long)]
    pub t_end: Option<f64>,
    /// L1 norms over the particles with A < x < B only [default: the scene's
    /// `l1_window`, or all particles].
    #[arg(long, num_args = 2, value_names = ["A", "B"], allow_negative_numbers = true)]
    pub window: Option<Vec<f64>>,
    /// Worker threads of every run [default: all cores].
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,
    /// Output folder: sweep.csv, sweep.png and runs/.
    #[arg(long)]
    pub out: PathBuf,
}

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
    fn cost_and_error(&self) -> Option<(f64, f64)> {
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
                SweepOutcome::of_run(run::run(&scene, &folder, &run::RunOptions::default()))
            }
            Err(error) => SweepOutcome::Rejected(Arc::new(error)),
        };
        progress(index + 1, total, row);
    }
    rows
}

/// Indices `(series, point)` of the Pareto front over all series, sorted by
/// wall time (ties by error, then by index).
///
/// A point is on the front if no other point is at least as fast *and* at
/// least as accurate while being strictly better in one of the two. Points
/// with a non-finite time or error are ignored. Exact duplicates do not
/// dominate each other, so both are kept.
pub fn pareto_front(series: &[SweepSeries]) -> Vec<(usize, usize)> {
    let pts: Vec<(usize, usize, f64, f64)> = series
        .iter()
        .enumerate()
        .flat_map(|(si, s)| {
            s.points
                .iter()
                .enumerate()
                .map(move |(pi, p)| (si, pi, p.wall_seconds, p.l1_density))
        })
        .filter(|&(_, _, t, e)| t.is_finite() && e.is_finite())
        .collect();
    let mut front: Vec<(usize, usize, f64, f64)> = pts
        .iter()
        .copied()
        .filter(|&(_, _, t, e)| {
            !pts.iter()
                .any(|&(_, _, t2, e2)| t2 <= t && e2 <= e && (t2 < t || e2 < e))
        })
        .collect();
    front.sort_by(|a, b| {
        a.2.total_cmp(&b.2)
            .then(a.3.total_cmp(&b.3))
            .then((a.0, a.1).cmp(&(b.0, b.1)))
    });
    front.into_iter().map(|(s, p, _, _)| (s, p)).collect()
}

/// Indices of the rows on the Pareto front of wall time against $L_1(\rho)$.
pub fn pareto_rows(rows: &[SweepRow]) -> Vec<usize> {
    let (indices, points): (Vec<usize>, Vec<SweepPoint>) = rows
        .iter()
        .enumerate()
        .filter_map(|(i, row)| {
            let (wall_seconds, l1_density) = row.cost_and_error()?;
            Some((
                i,
                SweepPoint {
                    wall_seconds,
                    l1_density,
                    label: String::new(),
                },
            ))
        })
        .unzip();
    let series = [SweepSeries {
        name: String::new(),
        points,
    }];
    let mut front: Vec<usize> = pareto_front(&series)
        .into_iter()
        .map(|(_, p)| indices[p])
        .collect();
    front.sort_unstable();
    front
}

fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// The sweep as CSV: one row per run, the varied keys as extra columns after `finder`.
/// The smoothing scale is a `neighbors` column ($k$) for neighbour-mode runs and an `eta`
/// column for density-mode runs (both, each row filling its own, when the sweep varies
/// `sph.smoothing`).
pub fn to_csv(rows: &[SweepRow]) -> String {
    let front = pareto_rows(rows);
    let is_eta = |row: &SweepRow| matches!(row.smoothing, SmoothingScale::Eta(_));
    let eta_column = rows.iter().any(is_eta);
    let k_column = rows.is_empty() || !rows.iter().all(is_eta);
    let mut text = String::from("particles");
    if k_column {
        text.push_str(",neighbors");
    }
    if eta_column {
        text.push_str(",eta");
    }
    text.push_str(",kernel,finder");
    if let Some(first) = rows.first() {
        for (key, _) in &first.varied {
            text.push(',');
            text.push_str(&csv_field(key));
        }
    }
    text.push_str(
        ",steps,wall_seconds,total_wall_seconds,particle_updates_per_second,\
         l1_rho,l1_v,l1_p,l1_u,pareto,error\n",
    );
    for (i, row) in rows.iter().enumerate() {
        let _ = write!(text, "{}", row.particles);
        let (k, eta) = match row.smoothing {
            SmoothingScale::Neighbors(k) => (k.to_string(), String::new()),
            SmoothingScale::Eta(eta) => (String::new(), eta.to_string()),
        };
        if k_column {
            let _ = write!(text, ",{k}");
        }
        if eta_column {
            let _ = write!(text, ",{eta}");
        }
        let _ = write!(text, ",{},{}", row.kernel.name(), row.finder.name());
        for (_, value) in &row.varied {
            text.push(',');
            text.push_str(&csv_field(value));
        }
        match row.outcome.summary() {
            Some(s) => {
                let _ = write!(
                    text,
                    ",{},{:.6},{:.6},{:.6e}",
                    s.steps, s.wall_seconds, s.total_wall_seconds, s.particle_updates_per_second
                );
                match s.l1 {
                    Some(l1) => {
                        let _ = write!(
                            text,
                            ",{:.6e},{:.6e},{:.6e},{:.6e}",
                            l1.rho, l1.v, l1.p, l1.u
                        );
                    }
                    None => text.push_str(",,,,"),
                }
                let note = s.l1_note.as_deref().unwrap_or("");
                let _ = writeln!(
                    text,
                    ",{},{}",
                    front.binary_search(&i).is_ok(),
                    csv_field(note)
                );
            }
            None => {
                let error = row.outcome.to_string();
                let _ = writeln!(text, ",,,,,,,,,false,{}", csv_field(&error));
            }
        }
    }
    text
}

/// What the sweep figure draws: $L_1(\rho)$ against wall time, one series per kernel,
/// finder and varied values, points labelled with $N$ and $k$ (or $\eta$ in density mode), and the Pareto front over
/// all of them as `(series, point)` indices (runs without L1 norms are left out).
pub fn figure_series(rows: &[SweepRow]) -> (Vec<SweepSeries>, Vec<(usize, usize)>) {
    let mut series: Vec<SweepSeries> = Vec::new();
    // The legend names only what differs between the series, the keys without `sph.`.
    let kernels_vary = rows.iter().any(|r| r.kernel != rows[0].kernel);
    let finders_vary = rows.iter().any(|r| r.finder != rows[0].finder);
    for row in rows {
        let Some((wall_seconds, l1_density)) = row.cost_and_error() else {
            continue;
        };
        let mut parts: Vec<String> = Vec::new();
        if kernels_vary || row.varied.is_empty() {
            parts.push(row.kernel.name().to_string());
        }
        if finders_vary {
            parts.push(row.finder.name().to_string());
        }
        for (key, value) in &row.varied {
            let key = key.strip_prefix("sph.").unwrap_or(key);
            parts.push(format!("{key}={value}"));
        }
        let name = parts.join(", ");
        let point = SweepPoint {
            wall_seconds,
            l1_density,
            label: format!("N={} {}", row.particles, row.smoothing.label()),
        };
        match series.iter_mut().find(|s| s.name == name) {
            Some(s) => s.points.push(point),
            None => series.push(SweepSeries {
                name,
                points: vec![point],
            }),
        }
    }
    let front = pareto_front(&series);
    (series, front)
}

/// `--vary KEY=V1,V2,...` as a key and its values.
fn parse_vary(item: &str) -> anyhow::Result<(String, Vec<String>)> {
    let Some((key, values)) = item.split_once('=') else {
        bail!("--vary {item:?}: must be KEY=V1,V2,..., e.g. sph.alpha=0.5,1");
    };
    let values: Vec<String> = values.split(',').map(|v| v.trim().to_string()).collect();
    if key.trim().is_empty() || values.iter().any(String::is_empty) {
        bail!("--vary {item:?}: needs a key and non-empty values");
    }
    Ok((key.trim().to_string(), values))
}

/// `sph1d sweep`: runs the sweep, prints a line per run and the Pareto front, and writes
/// `sweep.csv` and `sweep.png`.
pub fn sweep(args: &SweepArgs) -> anyhow::Result<()> {
    let mut base = Scene::load(&args.scene)?.with_overrides(&args.set)?;
    if let Some(t) = args.t_end {
        base.t_end = t;
    }
    if let Some(window) = &args.window {
        base.l1_window = Some([window[0], window[1]]);
    }
    base.validate()?;
    let or_scene = |given: &[usize], scene: usize| match given.is_empty() {
        true => vec![scene],
        false => given.to_vec(),
    };
    if let Some(k) = args.neighbors.first() {
        base.refuse_neighbors_in_density_mode(k)
            .context("--neighbors")?;
    }
    let smoothing = match base.sph.smoothing_scale() {
        SmoothingScale::Neighbors(k) => or_scene(&args.neighbors, k)
            .into_iter()
            .map(SmoothingScale::Neighbors)
            .collect(),
        eta => vec![eta],
    };
    let plan = SweepPlan {
        particles: or_scene(&args.particles, base.particles),
        smoothing,
        kernels: match args.kernel.is_empty() {
            true => vec![base.sph.kernel],
            false => args.kernel.clone(),
        },
        finders: match args.finder.is_empty() {
            true => vec![base.sph.finder],
            false => args.finder.clone(),
        },
        varied: args
            .vary
            .iter()
            .map(|item| parse_vary(item))
            .collect::<anyhow::Result<_>>()?,
    };
    run::prepare_output(&args.out)?;
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(threads) = args.threads {
        pool = pool.num_threads(threads as usize);
    }
    let pool = pool.build().context("cannot start the worker threads")?;
    let threads = pool.current_num_threads();
    let rows = pool.install(|| {
        run_sweep(&base, &plan, &args.out, |index, total, row| {
            let what = match row.outcome.summary() {
                Some(s) => format!(
                    "{:.3} s, {} steps, {:.3e} updates/s, L1(rho) {}",
                    s.wall_seconds,
                    s.steps,
                    s.particle_updates_per_second,
                    s.l1.map_or("-".to_string(), |l1| format!("{:.4e}", l1.rho))
                ),
                None => format!("failed: {}", row.outcome),
            };
            eprintln!(
                "[{index}/{total}] N = {}, {}, {}: {what}",
                row.particles,
                row.smoothing,
                row.series()
            );
        })
    });
    let csv = args.out.join("sweep.csv");
    atomic::write_atomically(&csv, to_csv(&rows).as_bytes())
        .with_context(|| format!("cannot write {}", csv.display()))?;
    let window = base
        .l1_window
        .map(|[a, b]| format!(", {a} < x < {b}"))
        .unwrap_or_default();
    let title = format!(
        "{}: L1(rho) at t = {}{window} against step-loop wall time, {threads} threads",
        base.name, base.t_end
    );
    let png = args.out.join("sweep.png");
    let (series, front) = figure_series(&rows);
    match plot::plot_sweep(&png, &title, &series, &front) {
        Ok(()) => crate::say!("wrote {} and {}", csv.display(), png.display()),
        Err(error) => crate::say!("wrote {}; no figure: {error}", csv.display()),
    }
    crate::say!("Pareto front (fastest first):");
    let mut front = pareto_rows(&rows);
    front.sort_by(|&a, &b| {
        let (ta, tb) = (rows[a].cost_and_error(), rows[b].cost_and_error());
        ta.map(|t| t.0)
            .partial_cmp(&tb.map(|t| t.0))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    for i in front {
        let row = &rows[i];
        if let Some((wall, l1)) = row.cost_and_error() {
            crate::say!(
                "  {wall:.3} s  L1(rho) {l1:.4e}  N = {}, {}, {}",
                row.particles,
                row.smoothing,
                row.series()
            );
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combinations_cover_every_value_and_failures_are_rows() {
        let mut base = Scene::seed();
        base.particles = 400;
        base.t_end = 0.004;
        let plan = SweepPlan {
            particles: vec![400],
            smoothing: vec![SmoothingScale::Neighbors(8), SmoothingScale::Neighbors(300)],
            kernels: vec![KernelKind::CubicSpline, KernelKind::WendlandC4],
            finders: vec![FinderKind::Grid],
            varied: vec![("sph.cfl".to_string(), vec!["0.2".into(), "0.3".into()])],
        };
        assert_eq!(plan.combinations().len(), 8);
        let dir = tempfile::tempdir().unwrap();
        let mut seen = 0;
        let rows = run_sweep(&base, &plan, dir.path(), |_, total, _| {
            seen += 1;
            assert_eq!(total, 8);
        });
        assert_eq!(seen, 8);
        // k = 300 needs at least 601 particles: a row with its error, not a stop.
        for row in &rows {
            match row.smoothing {
                SmoothingScale::Neighbors(8) => {
                    assert!(row.outcome.summary().is_some_and(|s| s.l1.is_some()))
                }
                _ => match &row.outcome {
                    SweepOutcome::Rejected(error) => match error.as_ref() {
                        SceneError::Invalid { key, value, .. } => {
                            assert_eq!((key.as_str(), value.as_str()), ("particles", "400"));
                            assert!(row.outcome.to_string().contains("particles"));
                        }
                        other => panic!("{other}"),
                    },
                    other => panic!("{other:?}"),
                },
            }
        }
        let csv = to_csv(&rows);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 9);
        assert!(lines[0].starts_with("particles,neighbors,kernel,finder,sph.cfl,steps"));
        assert!(lines.iter().any(|l| l.contains("wendland-c4")));
        // At least one finished run is on the front, and no failed one.
        let front = pareto_rows(&rows);
        assert!(!front.is_empty());
        assert!(front.iter().all(|&i| rows[i].outcome.summary().is_some()));
        let (series, front) = figure_series(&rows);
        // The figure's front is the CSV's: one point per run on it.
        assert_eq!(front.len(), pareto_rows(&rows).len());
        plot::plot_sweep(&dir.path().join("sweep.png"), "test", &series, &front).unwrap();
        assert!(dir.path().join("sweep.png").exists());
    }

    fn pt(t: f64, e: f64) -> SweepPoint {
        SweepPoint {
            wall_seconds: t,
            l1_density: e,
            label: format!("t={t} e={e}"),
        }
    }

    #[test]
    fn pareto_front_hand_made() {
        let series = vec![
            SweepSeries {
                name: "a".into(),
                points: vec![pt(1.0, 0.10), pt(2.0, 0.05), pt(4.0, 0.06), pt(8.0, 0.01)],
            },
            SweepSeries {
                name: "b".into(),
                points: vec![
                    pt(0.5, 0.20),
                    pt(2.0, 0.05), // duplicate of (0,1): kept
                    pt(3.0, 0.05), // same error, slower: dominated
                    pt(8.0, 0.02), // same time, worse: dominated
                    pt(f64::NAN, 0.0001),
                    pt(16.0, 0.005),
                ],
            },
            SweepSeries {
                name: "empty".into(),
                points: vec![],
            },
        ];
        assert_eq!(
            pareto_front(&series),
            vec![(1, 0), (0, 0), (0, 1), (1, 1), (0, 3), (1, 5)]
        );
        assert!(pareto_front(&[]).is_empty());
    }

    #[test]
    fn density_mode_rows_name_eta_not_k() {
        let mut base = Scene::seed();
        base.particles = 400;
        base.t_end = 0.002;
        base.sph.smoothing = crate::scene::SmoothingKind::Density;
        base.validate().unwrap();
        let plan = SweepPlan {
            particles: vec![400],
            smoothing: vec![base.sph.smoothing_scale()],
            kernels: vec![KernelKind::CubicSpline],
            finders: vec![FinderKind::Grid],
            varied: vec![("sph.eta".to_string(), vec!["1.0".into(), "1.5".into()])],
        };
        let dir = tempfile::tempdir().unwrap();
        let rows = run_sweep(&base, &plan, dir.path(), |_, _, _| {});
        let scales: Vec<SmoothingScale> = rows.iter().map(|r| r.smoothing).collect();
        assert_eq!(scales, [SmoothingScale::Eta(1.0), SmoothingScale::Eta(1.5)]);
        assert!(rows.iter().all(|r| r.outcome.summary().is_some()));
        let summary = rows[1].outcome.summary().unwrap();
        assert_eq!(summary.smoothing, SmoothingScale::Eta(1.5));
        let json = serde_json::to_string(summary).unwrap();
        assert!(
            json.contains("\"eta\":1.5") && !json.contains("neighbors"),
            "{json}"
        );
        let csv = to_csv(&rows);
        let lines: Vec<&str> = csv.lines().collect();
        assert!(
            lines[0].starts_with("particles,eta,kernel,finder,sph.eta,steps"),
            "{csv}"
        );
        assert!(
            lines[2].starts_with("400,1.5,cubic-spline,grid,1.5,"),
            "{csv}"
        );
        // A sweep over both modes has both columns, each row filling its own.
        let mut mixed = rows[..1].to_vec();
        mixed.push(SweepRow {
            smoothing: SmoothingScale::Neighbors(8),
            ..rows[0].clone()
        });
        let csv = to_csv(&mixed);
        let lines: Vec<&str> = csv.lines().collect();
        assert!(
            lines[0].starts_with("particles,neighbors,eta,kernel"),
            "{csv}"
        );
        assert!(lines[1].starts_with("400,,1,cubic-spline"), "{csv}");
        assert!(lines[2].starts_with("400,8,,cubic-spline"), "{csv}");
    }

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

    #[test]
    fn vary_needs_a_key_and_values() {
        assert!(parse_vary("sph.alpha=0.5,1").is_ok());
        assert!(parse_vary("sph.alpha").is_err());
        assert!(parse_vary("=1").is_err());
        assert!(parse_vary("sph.alpha=1,").is_err());
    }
}
