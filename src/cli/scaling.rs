//! `sph1d scaling`: the options and the loop over thread counts, finders and $N$ of the
//! scaling measurement ([`crate::study::scaling`]), with its progress bar, its stop on
//! SIGINT or SIGTERM, and the printed table, `scaling.csv` and `scaling.png`.
//!
//! Every point runs on a pool of its thread count; an $N$ over the budget (`--budget`,
//! 10 s) or the memory is not started, nor any larger one of its finder, and once a
//! measured step (the warm-up's or the median) exceeds the budget no larger $N$ of that
//! finder is run. `scaling.csv` and `scaling.png` (log-log time against $N$, the fits
//! dashed, $p$ in the legend) are written atomically.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use clap::Args;

use super::values::{self, whole};
use super::WriteFailure;
use crate::atomic;
use crate::plot;
use crate::progress;
use crate::run;
use crate::scene::{FinderKind, Scene, SmoothingKind};
use crate::study::scaling::{
    default_particles, fit_name, fits, measure, panel, point_scene, refusal, to_csv, ScalingRow,
    DEFAULT_MAX_PARTICLES,
};

/// Options of `sph1d scaling`.
#[derive(Debug, Args)]
pub struct ScalingArgs {
    /// A built-in scene name or a path to a scene TOML file (neighbour-count smoothing).
    #[arg(value_name = "SCENE", default_value = "sod", value_parser = values::SceneName)]
    pub scene: String,
    /// Particle counts, comma-separated [default: 1000, 2000, 5000, 10000, ... up to
    /// 10^7, cut by the budget and the memory check].
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true, value_parser = whole::<usize>(1, u64::MAX))]
    pub particles: Vec<usize>,
    /// Neighbour finders, comma-separated [default: sort,grid].
    #[arg(long, value_delimiter = ',', value_parser = values::choice::<FinderKind>())]
    pub finder: Vec<FinderKind>,
    /// Neighbour count k [default: the scene's].
    #[arg(long, allow_negative_numbers = true, value_parser = whole::<usize>(2, u64::MAX))]
    pub neighbors: Option<usize>,
    /// Timed steps (and finder calls) per point, after one warm-up step; the medians are
    /// reported.
    #[arg(long, default_value_t = 5, allow_negative_numbers = true, value_parser = whole::<usize>(1, 1000))]
    pub steps: usize,
    /// Thread counts, comma-separated [default: all cores].
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true, value_parser = whole::<u16>(1, u16::MAX as u64))]
    pub threads: Vec<u16>,
    /// Seconds per step beyond which a finder goes to no larger N (and an N whose
    /// estimate exceeds it is not started).
    #[arg(long, value_name = "SECONDS", default_value_t = 10.0, allow_negative_numbers = true, value_parser = values::positive)]
    pub budget: f64,
    /// Override a scene key, `KEY=VALUE` (repeatable; `sph1d keys` lists them).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// No progress: no bar, no line per point on stderr (warnings and the results
    /// stay).
    #[arg(short, long)]
    pub quiet: bool,
    /// Output folder: scaling.csv and scaling.png [default: output/SCENE-NAME-scaling].
    #[arg(short, long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// `sph1d scaling`.
pub fn scaling(args: &ScalingArgs) -> anyhow::Result<()> {
    super::repeated::refuse_repeated_keys(&[("--set", &args.set)])?;
    let mut base = super::load_scene(&args.scene)?.with_overrides(&args.set)?;
    if let Some(file) = &base.initial {
        return Err(super::BadInput(format!(
            "scaling places N particles of its own; scene `{}` takes its particles from the file {file}",
            base.name
        ))
        .into());
    }
    if base.sph.smoothing != SmoothingKind::Neighbors {
        bail!(
            "scene `{}` sets h from the density (`sph.smoothing = \"density\"`), where the \
             neighbour finder does not run each step; time it with neighbour-count \
             smoothing: --set sph.smoothing=neighbors",
            base.name
        );
    }
    if let Some(k) = args.neighbors {
        base.sph.neighbors = k;
    }
    let finders = match args.finder.is_empty() {
        true => vec![FinderKind::Sort, FinderKind::Grid],
        false => dedup(&args.finder),
    };
    let mut particles = match args.particles.is_empty() {
        true => default_particles(DEFAULT_MAX_PARTICLES),
        false => args.particles.clone(),
    };
    particles.sort_unstable();
    particles.dedup();
    for &finder in &finders {
        for &n in &particles {
            point_scene(&base, finder, n)
                .with_context(|| format!("N = {n}, finder {}", finder.name()))?;
        }
    }
    let pools = match args.threads.is_empty() {
        true => vec![None],
        false => dedup(&args.threads).into_iter().map(Some).collect(),
    };
    let pools = pools
        .into_iter()
        .map(super::thread_pool)
        .collect::<anyhow::Result<Vec<_>>>()?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("output").join(format!("{}-scaling", base.name)));
    let _lock = run::folder::lock_folder(&out)?;
    let interrupt = run::Interrupt::on_termination_signals()
        .context("cannot install the SIGINT and SIGTERM handlers")?;
    let total = pools.len() * finders.len() * particles.len();
    let bar = progress::bar(!args.quiet, total as u64, progress::Counting::Items);
    let note = |text: String| match &bar {
        Some(bar) => bar.println(text),
        None => crate::note!("{text}"),
    };
    let mut rows = Vec::new();
    let mut stopped = None;
    'points: for pool in &pools {
        let threads = pool.current_num_threads();
        let on_threads = crate::counted(threads, "thread");
        for &finder in &finders {
            for (i, &n) in particles.iter().enumerate() {
                if let Some(signal) = interrupt.signal() {
                    stopped = Some((signal, finder, n, threads));
                    break 'points;
                }
                if let Some(reason) = refusal(finder, n, threads, args.budget) {
                    note(format!(
                        "{} finder, {on_threads}: not started at N = {n} or above: \
                         {reason}",
                        finder.name()
                    ));
                    if let Some(bar) = &bar {
                        bar.inc((particles.len() - i) as u64);
                    }
                    break;
                }
                if let Some(bar) = &bar {
                    bar.set_message(format!("{} N = {n}, {on_threads}", finder.name()));
                }
                let scene = point_scene(&base, finder, n)
                    .with_context(|| format!("N = {n}, finder {}", finder.name()))?;
                let (row, warm_up) = pool.install(|| measure(&scene, args.steps))?;
                let over = row.seconds_per_step.max(warm_up) > args.budget;
                let line = format!(
                    "{} N = {n}, k = {}, {on_threads}: step {:.4e} s, search {:.4e} s, \
                     {:.3e} particle-updates/s",
                    finder.name(),
                    row.neighbors,
                    row.seconds_per_step,
                    row.search_seconds_per_step,
                    row.particle_updates_per_second()
                );
                match &bar {
                    Some(bar) => bar.inc(1),
                    None if !args.quiet => crate::note!("{line}"),
                    None => {}
                }
                rows.push(row);
                if over && i + 1 < particles.len() {
                    note(format!(
                        "{} finder, {on_threads}: a step at N = {n} took over the \
                         budget of {} s (--budget); no larger N",
                        finder.name(),
                        args.budget
                    ));
                    if let Some(bar) = &bar {
                        bar.inc((particles.len() - i - 1) as u64);
                    }
                    break;
                }
            }
        }
    }
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    if let Some((signal, finder, n, threads)) = stopped {
        let written = match rows.is_empty() {
            true => "nothing measured, nothing written".to_string(),
            false => {
                write_results(&out, &base, &rows)?;
                format!(
                    "scaling.csv and scaling.png hold the {} measured",
                    crate::counted(rows.len(), "point")
                )
            }
        };
        return Err(super::Stopped {
            signal,
            message: format!(
                "scaling interrupted by {} before the {} finder at N = {n} on {}; \
                 {written}\nmeasure them all again with: {}",
                run::interrupt::signal_name(signal),
                finder.name(),
                crate::counted(threads, "thread"),
                super::shell_command()
            ),
        }
        .into());
    }
    if rows.is_empty() {
        bail!("nothing measured: every point is over the budget or the memory (see above)");
    }
    write_results(&out, &base, &rows)
}

/// Writes `scaling.csv` and `scaling.png` and prints the table and the exponents.
fn write_results(out: &Path, base: &Scene, rows: &[ScalingRow]) -> anyhow::Result<()> {
    let csv_path = out.join("scaling.csv");
    atomic::write_atomically(&csv_path, to_csv(rows).as_bytes())
        .map_err(|e| WriteFailure::new(&csv_path, e))?;
    let fits = fits(rows);
    let threads_vary = rows.iter().any(|r| r.threads != rows[0].threads);
    crate::say!("| finder | N | k | threads | s per step | search s | particle-updates/s |");
    crate::say!("|---|---:|---:|---:|---:|---:|---:|");
    for row in rows {
        crate::say!(
            "| {} | {} | {} | {} | {:.4e} | {:.4e} | {:.3e} |",
            row.finder.name(),
            row.particles,
            row.neighbors,
            row.threads,
            row.seconds_per_step,
            row.search_seconds_per_step,
            row.particle_updates_per_second()
        );
    }
    crate::say!("fitted exponents p of t ∝ N^p (least squares of log t against log N):");
    for fit in &fits {
        let (lo, hi) = (fit.points[0].0, fit.points[fit.points.len() - 1].0);
        match fit.points.len() {
            1 => crate::say!("  {} (one N, {lo}: no fit)", fit_name(fit, true)),
            count => crate::say!(
                "  {} (N = {lo} … {hi}, {count} points)",
                fit_name(fit, true)
            ),
        }
    }
    let panel = panel(&fits, threads_vary);
    let threads = match threads_vary {
        true => String::new(),
        false => format!(", {}", crate::counted(rows[0].threads, "thread")),
    };
    let title = format!(
        "{}: time per step and neighbour search against N, k = {}{threads}",
        base.name, rows[0].neighbors
    );
    let png = out.join("scaling.png");
    match plot::plot_power_laws(&png, &title, &[panel]) {
        Ok(()) => crate::note!("wrote {} and {}", csv_path.display(), png.display()),
        // A figure that cannot be written is a failed output (exit 1); one that
        // cannot be drawn (nothing to draw) is said and skipped.
        Err(error @ plot::PlotError::Io { .. }) => {
            return Err(anyhow::Error::new(error)
                .context(format!("wrote {}, but not the figure", csv_path.display())))
        }
        Err(error) => crate::note!("wrote {}; no figure: {error}", csv_path.display()),
    }
    Ok(())
}

/// `items` without repeats, in order.
fn dedup<T: PartialEq + Copy>(items: &[T]) -> Vec<T> {
    let mut kept = Vec::new();
    for &item in items {
        if !kept.contains(&item) {
            kept.push(item);
        }
    }
    kept
}
