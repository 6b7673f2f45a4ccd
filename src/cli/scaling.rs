//! `sph1d scaling`: how the time per step grows with the particle count $N$, for each
//! neighbour finder, measured on the scene's initial state.
//!
//! For every thread count, finder and $N$ (ascending) the command builds the scene's
//! initial state, takes one warm-up step, then times `--steps` steps and as many calls
//! of the finder alone (the smoothing lengths from the $k$ nearest neighbours, on the
//! state the steps left) and reports the medians: `seconds_per_step`,
//! `search_seconds_per_step`, and $N$ / `seconds_per_step` as
//! `particle_updates_per_second`. For each finder, part (step, search) and thread
//! count the exponent $p$ of $t \propto N^p$ is the least-squares slope of
//! [`crate::cli::fit::power_law`]. It writes `scaling.csv` and `scaling.png` (log-log
//! time against $N$, the fits dashed, $p$ in the legend) atomically and prints the
//! table and the exponents.
//!
//! Two rules keep the defaults (1-2-5 steps from $10^3$ to $10^7$ for both finders)
//! finite. The budget: an $N$ whose estimated step exceeds `--budget` (10 s) is not
//! started, nor any larger one of that finder — the sort finder's estimate is
//! [`crate::cli::run::sort_step_seconds`], $6 \times 10^{-9}\,N^2 \log_2 N$ / threads
//! s, the grid finder has none — and once a measured step (the warm-up's or the median)
//! exceeds the budget, no larger $N$ of that finder is run. The memory: an $N$ the memory
//! check of [`crate::run::memory`] refuses is not started, nor any larger one.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context};
use clap::Args;

use super::fit::{power_law, PowerLaw};
use super::run::sort_step_seconds;
use super::values::{self, whole};
use super::WriteFailure;
use crate::atomic;
use crate::plot::{self, PowerLawLine, PowerLawPanel};
use crate::progress;
use crate::run::{self, memory};
use crate::scene::{FinderKind, Scene, SmoothingKind};
use crate::sph::neighbors;
use crate::step::Simulation;

/// The largest particle count of the default lists.
pub const DEFAULT_MAX_PARTICLES: usize = 10_000_000;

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
    /// Output folder: scaling.csv and scaling.png.
    #[arg(short, long, value_name = "DIR")]
    pub out: PathBuf,
}

/// One measured point.
#[derive(Clone, Debug, PartialEq)]
pub struct ScalingRow {
    /// Finder.
    pub finder: FinderKind,
    /// Particle count $N$.
    pub particles: usize,
    /// Neighbour count $k$.
    pub neighbors: usize,
    /// Worker threads.
    pub threads: usize,
    /// Median wall time of a full step.
    pub seconds_per_step: f64,
    /// Median wall time of the finder alone.
    pub search_seconds_per_step: f64,
}

impl ScalingRow {
    /// $N$ / `seconds_per_step`.
    pub fn particle_updates_per_second(&self) -> f64 {
        self.particles as f64 / self.seconds_per_step
    }
}

/// The fit of one finder, part and thread count.
#[derive(Clone, Debug)]
pub struct ScalingFit {
    /// Finder.
    pub finder: FinderKind,
    /// `"step"` or `"search"`.
    pub part: &'static str,
    /// Worker threads.
    pub threads: usize,
    /// The points $(N, t)$.
    pub points: Vec<(f64, f64)>,
    /// $t = c N^p$, with two $N$ or more.
    pub fit: Option<PowerLaw>,
}

/// The 1-2-5 sequence from $10^3$ to `max`.
pub fn default_particles(max: usize) -> Vec<usize> {
    let mut list = Vec::new();
    let mut decade = 1000usize;
    while decade <= max {
        for m in [1, 2, 5] {
            let n = m * decade;
            if n <= max {
                list.push(n);
            }
        }
        decade = decade.saturating_mul(10);
    }
    list
}

/// The median of `values` (not empty).
fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    let m = values.len() / 2;
    match values.len() % 2 {
        1 => values[m],
        _ => 0.5 * (values[m - 1] + values[m]),
    }
}

/// Why an $N$ is not started.
fn refusal(finder: FinderKind, n: usize, threads: usize, budget: f64) -> Option<String> {
    if finder == FinderKind::Sort {
        let estimate = sort_step_seconds(n, threads);
        if estimate > budget {
            return Some(format!(
                "the sort finder's estimated step at N = {n} on {} is {estimate:.3e} s, \
                 over the budget of {budget} s (--budget)",
                crate::counted(threads, "thread")
            ));
        }
    }
    memory::check(n, memory::available_bytes())
        .err()
        .map(|error| error.to_string())
}

/// Times one point: a warm-up step, then `steps` steps and `steps` finder calls.
/// Returns the row and the warm-up step's seconds.
fn measure(scene: &Scene, steps: usize) -> anyhow::Result<(ScalingRow, f64)> {
    let mut simulation = Simulation::new(scene)?;
    let step = |simulation: &mut Simulation| -> anyhow::Result<f64> {
        let dt = simulation.next_time_step()?;
        let clock = Instant::now();
        simulation.step(dt)?;
        Ok(clock.elapsed().as_secs_f64())
    };
    let warm_up = step(&mut simulation)?;
    let mut step_seconds = Vec::with_capacity(steps);
    for _ in 0..steps {
        step_seconds.push(step(&mut simulation)?);
    }
    let mut finder: Box<dyn neighbors::NeighborFinder> = scene.sph.finder.into();
    let p = &simulation.particles;
    let mut smoothing_length = vec![0.0; p.len()];
    let mut search_seconds = Vec::with_capacity(steps);
    for _ in 0..steps {
        let clock = Instant::now();
        finder.smoothing_lengths_into(
            &p.position,
            &p.id,
            scene.length,
            scene.sph.neighbors,
            &mut smoothing_length,
        );
        search_seconds.push(clock.elapsed().as_secs_f64());
    }
    let row = ScalingRow {
        finder: scene.sph.finder,
        particles: scene.particles,
        neighbors: scene.sph.neighbors,
        threads: rayon::current_num_threads(),
        seconds_per_step: median(&mut step_seconds),
        search_seconds_per_step: median(&mut search_seconds),
    };
    Ok((row, warm_up))
}

/// The scene of one point.
fn point_scene(base: &Scene, finder: FinderKind, n: usize) -> anyhow::Result<Scene> {
    let mut scene = base.clone();
    scene.particles = n;
    scene.sph.finder = finder;
    scene
        .validate()
        .with_context(|| format!("N = {n}, finder {}", finder.name()))?;
    Ok(scene)
}

/// The rows as `scaling.csv`.
pub fn to_csv(rows: &[ScalingRow]) -> String {
    let mut csv = csv::Writer::from_writer(Vec::new());
    let mut write = || -> csv::Result<()> {
        csv.write_record([
            "finder",
            "particles",
            "neighbors",
            "threads",
            "seconds_per_step",
            "search_seconds_per_step",
            "particle_updates_per_second",
        ])?;
        for row in rows {
            csv.write_record([
                row.finder.name().to_string(),
                row.particles.to_string(),
                row.neighbors.to_string(),
                row.threads.to_string(),
                format!("{:.6e}", row.seconds_per_step),
                format!("{:.6e}", row.search_seconds_per_step),
                format!("{:.6e}", row.particle_updates_per_second()),
            ])?;
        }
        Ok(())
    };
    // Writing into memory cannot fail.
    let _ = write();
    csv.into_inner()
        .map(|bytes| String::from_utf8_lossy(&bytes).into_owned())
        .unwrap_or_default()
}

/// The fits: one per finder, part and thread count, in the rows' order.
pub fn fits(rows: &[ScalingRow]) -> Vec<ScalingFit> {
    let mut fits: Vec<ScalingFit> = Vec::new();
    for row in rows {
        for (part, seconds) in [
            ("step", row.seconds_per_step),
            ("search", row.search_seconds_per_step),
        ] {
            let point = (row.particles as f64, seconds);
            match fits
                .iter_mut()
                .find(|f| (f.finder, f.part, f.threads) == (row.finder, part, row.threads))
            {
                Some(fit) => fit.points.push(point),
                None => fits.push(ScalingFit {
                    finder: row.finder,
                    part,
                    threads: row.threads,
                    points: vec![point],
                    fit: None,
                }),
            }
        }
    }
    for fit in &mut fits {
        fit.fit = power_law(&fit.points);
    }
    fits
}

/// A fit's name in the table and the legend.
fn fit_name(fit: &ScalingFit, threads_vary: bool) -> String {
    let threads = match threads_vary {
        true => format!(", {}", crate::counted(fit.threads, "thread")),
        false => String::new(),
    };
    let p = fit
        .fit
        .map_or("p = -".to_string(), |f| format!("p = {:.2}", f.exponent));
    format!("{} {}{threads}: {p}", fit.finder.name(), fit.part)
}

/// `sph1d scaling`.
pub fn scaling(args: &ScalingArgs) -> anyhow::Result<()> {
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
            point_scene(&base, finder, n)?;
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
    let _lock = run::folder::lock_folder(&args.out)?;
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
                let scene = point_scene(&base, finder, n)?;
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
                write_results(&args.out, &base, &rows)?;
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
    write_results(&args.out, &base, &rows)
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
    let panel = PowerLawPanel {
        x_desc: "particles N".to_string(),
        x_log: true,
        y_desc: "wall time per step or search [s]".to_string(),
        lines: fits
            .iter()
            .map(|fit| PowerLawLine {
                name: fit_name(fit, threads_vary),
                points: fit.points.clone(),
                fit: fit.fit.map(|f| (f.exponent, f.prefactor)),
            })
            .collect(),
    };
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_lists_and_the_budget() {
        assert_eq!(
            default_particles(100_000),
            [1000, 2000, 5000, 10_000, 20_000, 50_000, 100_000]
        );
        assert_eq!(default_particles(DEFAULT_MAX_PARTICLES).len(), 13);
        // The default budget of 10 s stops the sort finder after N = 10^4 on 2 threads.
        assert!(refusal(FinderKind::Sort, 10_000, 2, 10.0).is_none());
        let why = refusal(FinderKind::Sort, 20_000, 2, 10.0).unwrap();
        assert!(why.contains("budget of 10 s"), "{why}");
        assert!(refusal(FinderKind::Grid, 20_000, 2, 1e-9).is_none());
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 3.0, 2.0]), 2.5);
    }

    #[test]
    fn rows_fit_per_finder_part_and_threads() {
        let row = |finder, particles: usize, threads, scale: f64| ScalingRow {
            finder,
            particles,
            neighbors: 8,
            threads,
            seconds_per_step: scale * particles as f64,
            search_seconds_per_step: 0.5 * scale * (particles as f64).powi(2),
        };
        let rows = [
            row(FinderKind::Grid, 1000, 1, 1e-7),
            row(FinderKind::Grid, 4000, 1, 1e-7),
            row(FinderKind::Grid, 1000, 2, 5e-8),
        ];
        let fits = fits(&rows);
        assert_eq!(fits.len(), 4);
        assert!((fits[0].fit.unwrap().exponent - 1.0).abs() < 1e-12);
        assert!((fits[1].fit.unwrap().exponent - 2.0).abs() < 1e-12);
        assert!(fits[2].fit.is_none() && fits[2].threads == 2);
        let csv = to_csv(&rows);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(
            lines[0],
            "finder,particles,neighbors,threads,seconds_per_step,search_seconds_per_step,\
             particle_updates_per_second"
        );
        assert_eq!(lines[1], "grid,1000,8,1,1.000000e-4,5.000000e-2,1.000000e7");
        assert_eq!(lines.len(), 4);
    }
}
