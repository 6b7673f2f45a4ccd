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
//! given. The command refuses, with exit 2 and before any run, a plan with a
//! combination the scene rejects or one without L1 norms at its end time (no exact
//! solution, or past its validity) ([`SweepPlan::check`]). `DIR/sweep.csv` holds one
//! row per run (a run that failed — an instability, or in [`run_sweep`] a combination
//! the scene rejects — is a row with its error), and `DIR/sweep.png` draws
//! $L_1(\rho)$ against wall time, log-log, one series per combination of kernel, finder
//! and varied keys, the front marked. Both are written atomically ([`crate::atomic`]).
//!
//! When the sweep varies the particle count, the convergence orders $p$ of
//! $L_1 \propto N^{-p}$ of each series are printed and written to `convergence.csv` and
//! `convergence.png` ([`convergence`]). With `--shard I/N` a sweep runs only every N-th
//! combination and writes `shard.json`; `sph1d sweep merge DIR... --out DIR` combines
//! the shards into the outputs of the whole sweep ([`shard`]).
//!
//! The plan and its rows are in `plan`, the front and the figure's series in `pareto`, the
//! CSV text in `csv`; this module holds the command's options and its driver.

mod convergence;
mod csv;
mod pareto;
mod plan;
pub mod shard;

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use clap::{Args, Subcommand};

pub use convergence::{convergence, ConvergenceSeries};
pub use csv::{convergence_csv, to_csv};
pub use pareto::{figure_series, pareto_front, pareto_rows};
pub use plan::{
    run_sweep, run_sweep_indices, RunRecord, SweepOutcome, SweepPlan, SweepRefusal, SweepRow,
};
pub use shard::Shard;

use crate::atomic;
use crate::cli::values::{self, whole};
use crate::cli::WriteFailure;
use crate::plot;
use crate::run;
use crate::scene::{FinderKind, KernelKind, Scene, SmoothingScale};

/// `sph1d sweep`: a sweep, or `sph1d sweep merge`.
#[derive(Debug, Args)]
#[command(
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true,
    after_help = "`sph1d sweep merge DIR... --out DIR` combines the shards of a sweep run \
                  with --shard."
)]
pub struct SweepCommand {
    /// `merge`, or none for a sweep.
    #[command(subcommand)]
    pub command: Option<SweepSubcommand>,
    /// The sweep's options.
    #[command(flatten)]
    pub sweep: SweepArgs,
}

/// Subcommands of `sph1d sweep`.
#[derive(Debug, Subcommand)]
pub enum SweepSubcommand {
    /// Combine the shards of one sweep (run with --shard) into sweep.csv, sweep.png,
    /// the Pareto front and the convergence orders.
    Merge(MergeArgs),
}

/// Options of `sph1d sweep merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The shards' output folders (each holding shard.json).
    #[arg(required = true, value_name = "DIR")]
    pub shards: Vec<PathBuf>,
    /// Output folder: sweep.csv, sweep.png, convergence.csv and .png.
    #[arg(long)]
    pub out: PathBuf,
}

/// Options of `sph1d sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// A built-in scene name or a path to a scene TOML file.
    #[arg(required = true)]
    pub scene: Option<String>,
    /// Particle counts, comma-separated [default: the scene's].
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true, value_parser = whole::<usize>(1, u64::MAX))]
    pub particles: Vec<usize>,
    /// Neighbour counts, comma-separated [default: the scene's]; refused in density
    /// mode, where `--vary sph.eta=...` sweeps the smoothing scale.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true, value_parser = whole::<usize>(2, u64::MAX))]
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
    #[arg(long, allow_negative_numbers = true, value_parser = values::positive)]
    pub t_end: Option<f64>,
    /// L1 norms over the particles with A < x < B only [default: the scene's
    /// `l1_window`, or all particles].
    #[arg(long, num_args = 2, value_names = ["A", "B"], allow_negative_numbers = true)]
    pub window: Option<Vec<f64>>,
    /// Worker threads of every run [default: all cores].
    #[arg(long, allow_negative_numbers = true, value_parser = whole::<u16>(1, u16::MAX as u64))]
    pub threads: Option<u16>,
    /// Run only the combinations whose index i has i mod N = I, and write shard.json
    /// for `sph1d sweep merge` (instead of sweep.csv and sweep.png).
    #[arg(long, value_name = "I/N", value_parser = Shard::parse)]
    pub shard: Option<Shard>,
    /// Output folder: sweep.csv, sweep.png and runs/ (shard.json with --shard).
    #[arg(long, required = true)]
    pub out: Option<PathBuf>,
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

/// `sph1d sweep` or `sph1d sweep merge`.
pub fn command(command: &SweepCommand) -> anyhow::Result<()> {
    match &command.command {
        Some(SweepSubcommand::Merge(args)) => merge(args),
        None => sweep(&command.sweep),
    }
}

/// The base scene and plan of a sweep's options.
pub fn sweep_plan(args: &SweepArgs) -> anyhow::Result<(Scene, SweepPlan)> {
    let Some(scene) = &args.scene else {
        bail!("sph1d sweep needs a scene");
    };
    let mut base = Scene::load(scene)?.with_overrides(&args.set)?;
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
    plan.check(&base)?;
    Ok((base, plan))
}

/// What the outputs' titles say of a sweep.
struct Described {
    scene: String,
    t_end: f64,
    window: Option<[f64; 2]>,
    threads: String,
}

/// `sph1d sweep`: runs the sweep (or its shard), prints a line per run, and writes
/// `sweep.csv`, `sweep.png` and the convergence files (or `shard.json`).
pub fn sweep(args: &SweepArgs) -> anyhow::Result<()> {
    let (base, plan) = sweep_plan(args)?;
    let Some(out) = &args.out else {
        bail!("sph1d sweep needs --out DIR");
    };
    run::prepare_output(out)?;
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(threads) = args.threads {
        pool = pool.num_threads(threads as usize);
    }
    let pool = pool.build().context("cannot start the worker threads")?;
    let threads = pool.current_num_threads();
    let shard = args.shard;
    let keep = |i: usize| shard.is_none_or(|s| s.holds(i));
    let indexed = pool.install(|| {
        run_sweep_indices(&base, &plan, out, keep, |done, total, index, row| {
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
            let which = match shard {
                Some(_) => format!(" #{index}"),
                None => String::new(),
            };
            eprintln!(
                "[{done}/{total}]{which} N = {}, {}, {}: {what}",
                row.particles,
                row.smoothing,
                row.series()
            );
        })
    });
    if let Some(shard) = shard {
        let text = shard::plan_text(&base, &plan);
        let file = shard::ShardFile {
            format: shard::FORMAT.to_string(),
            digest: shard::digest(&text),
            plan: text,
            shard: shard.to_string(),
            combinations: plan.combinations().len(),
            scene: base.name.clone(),
            t_end: base.t_end,
            window: base.l1_window,
            threads,
            rows: indexed
                .iter()
                .map(|(index, row)| shard::ShardRow::of(*index, row))
                .collect(),
        };
        let path = out.join(shard::FILE_NAME);
        let json = serde_json::to_string_pretty(&file).context("cannot encode the shard")?;
        atomic::write_atomically(&path, (json + "\n").as_bytes())
            .map_err(|e| WriteFailure::new(&path, e))?;
        crate::say!(
            "wrote {} (shard {shard}: {} of {} combinations, plan digest {}); combine the \
             shards with sph1d sweep merge DIR... --out DIR",
            path.display(),
            file.rows.len(),
            file.combinations,
            file.digest
        );
        return Ok(());
    }
    let rows: Vec<SweepRow> = indexed.into_iter().map(|(_, row)| row).collect();
    let described = Described {
        scene: base.name.clone(),
        t_end: base.t_end,
        window: base.l1_window,
        threads: threads_text(threads),
    };
    write_outputs(out, &described, &rows)
}

/// "1 thread", "2 threads".
fn threads_text(threads: usize) -> String {
    match threads {
        1 => "1 thread".to_string(),
        n => format!("{n} threads"),
    }
}

/// `sph1d sweep merge`: the shards' rows, then the files of an unsharded sweep.
pub fn merge(args: &MergeArgs) -> anyhow::Result<()> {
    let merged = shard::merge_shards(&args.shards)?;
    run::prepare_output(&args.out)?;
    let threads = match merged.threads {
        (lo, hi) if lo == hi => threads_text(lo),
        (lo, hi) => format!("{lo}-{hi} threads"),
    };
    crate::say!(
        "merged {} shards: {} combinations",
        args.shards.len(),
        merged.rows.len()
    );
    let described = Described {
        scene: merged.scene,
        t_end: merged.t_end,
        window: merged.window,
        threads,
    };
    write_outputs(&args.out, &described, &merged.rows)
}

/// Writes `sweep.csv` and `sweep.png`, prints the Pareto front, and, when the rows have
/// two particle counts or more, prints the convergence orders and writes
/// `convergence.csv` and `convergence.png`.
fn write_outputs(out: &Path, described: &Described, rows: &[SweepRow]) -> anyhow::Result<()> {
    let csv = out.join("sweep.csv");
    atomic::write_atomically(&csv, to_csv(rows).as_bytes())
        .map_err(|e| WriteFailure::new(&csv, e))?;
    let window = described
        .window
        .map(|[a, b]| format!(", {a} < x < {b}"))
        .unwrap_or_default();
    let title = format!(
        "{}: L₁(ρ) at t = {}{window} against step-loop wall time, {}",
        described.scene, described.t_end, described.threads
    );
    let png = out.join("sweep.png");
    let (series, front) = figure_series(rows);
    match plot::plot_sweep(&png, &title, &series, &front) {
        Ok(()) => crate::say!("wrote {} and {}", csv.display(), png.display()),
        Err(error) => crate::say!("wrote {}; no figure: {error}", csv.display()),
    }
    crate::say!("Pareto front (fastest first):");
    let mut front = pareto_rows(rows);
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
    let mut counts: Vec<usize> = rows.iter().map(|r| r.particles).collect();
    counts.sort_unstable();
    counts.dedup();
    if counts.len() < 2 {
        return Ok(());
    }
    let series = convergence(rows);
    if series.is_empty() {
        crate::say!("no convergence orders: no series has L1 norms at two particle counts");
        return Ok(());
    }
    crate::say!("convergence orders p of L1 ∝ N^-p (least squares of log L1 against log N):");
    for line in convergence::summary_lines(&series) {
        crate::say!("{line}");
    }
    let csv = out.join("convergence.csv");
    atomic::write_atomically(&csv, convergence_csv(&series).as_bytes())
        .map_err(|e| WriteFailure::new(&csv, e))?;
    let title = format!(
        "{}: L1 at t = {}{window} against N, with the fitted orders p of L1 ∝ N^-p",
        described.scene, described.t_end
    );
    let png = out.join("convergence.png");
    match plot::plot_power_laws(&png, &title, &convergence::panels(&series)) {
        Ok(()) => crate::say!("wrote {} and {}", csv.display(), png.display()),
        Err(error) => crate::say!("wrote {}; no figure: {error}", csv.display()),
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::SceneError;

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
    fn vary_needs_a_key_and_values() {
        assert!(parse_vary("sph.alpha=0.5,1").is_ok());
        assert!(parse_vary("sph.alpha").is_err());
        assert!(parse_vary("=1").is_err());
        assert!(parse_vary("sph.alpha=1,").is_err());
    }
}
